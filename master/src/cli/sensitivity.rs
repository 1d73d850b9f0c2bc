//! `hevesim sensitivity`: how much each number the paper does not give moves Table 1: every such
//! parameter at the low and high end of its range, one at a time, on every core; writes
//! sensitivity.json, report.md and a tornado figure (PNG, SVG).

use super::args::FmuDirArg;
use anyhow::Result;
use master::run::DEFAULT_STEP;
use std::path::PathBuf;

/// How much each number the paper does not give moves Table 1: every such parameter at the
/// low and high end of its range, one at a time, on every core; writes sensitivity.json,
/// report.md and a tornado figure (PNG, SVG).
#[derive(clap::Args)]
pub struct Args {
    /// Communication step [s].
    #[arg(long, default_value_t = DEFAULT_STEP, value_parser = super::args::step_seconds)]
    pub step: f64,
    /// Study only these parameters (comma-separated); default: all (see --list).
    #[arg(long, value_delimiter = ',')]
    pub only: Vec<String>,
    /// List the studied parameters with their ranges and why, then exit.
    #[arg(long)]
    pub list: bool,
    /// A parameter file every point starts from (e.g. a calibration).
    #[arg(long)]
    pub params: Option<PathBuf>,
    #[arg(long, default_value = "sensitivity")]
    pub out: PathBuf,
    /// Threads; 0 = one per core.
    #[arg(long, default_value_t = 0)]
    pub jobs: usize,
    #[command(flatten)]
    pub fmu_dir: FmuDirArg,
}

/// Runs `hevesim sensitivity`.
pub fn run(args: Args) -> Result<()> {
    let Args {
        step,
        only,
        list,
        params,
        out,
        jobs,
        fmu_dir,
    } = args;
    if list {
        for u in master::studies::sensitivity::UNCERTAIN {
            println!("{:<38} {:<26} {}", u.name, u.range.to_string(), u.why);
        }
        return Ok(());
    }
    let chosen = master::studies::sensitivity::select(&only)?;
    let base =
        master::truck::params::file_overrides(params.as_deref()).map_err(anyhow::Error::msg)?;
    let dir = fmu_dir.dir()?;
    eprintln!(
        "{} parameters at two ends each: {} comparisons (conventional; rules, DP, ECMS and learned rules charge-balanced)",
        chosen.len(),
        1 + 2 * chosen.len()
    );
    let study = master::studies::sensitivity::run(&dir, step, &base, &chosen, jobs)?;
    let files = master::report::tornado::write(&study, &out)?;
    print_sensitivity(&study);
    for f in files {
        println!("{}", f.display());
    }
    Ok(())
}

/// The sensitivity study's five largest swings of each Table 1 figure.
fn print_sensitivity(study: &master::studies::sensitivity::Study) {
    let b = study.base;
    println!(
        "base: conventional {:.2} MPG, rule-based {:.2} ({:+.1} %), DP {:.2} ({:+.1} %), ECMS {:.2}, learned rules {:.2}",
        b.conventional_mpg, b.rule_based_mpg, b.rule_based_gain, b.dp_mpg, b.dp_gain, b.ecms_mpg, b.learned_mpg
    );
    for (k, (figure, _)) in b.figures().iter().enumerate() {
        let mut swings: Vec<&master::studies::sensitivity::Swing> = study.swings.iter().collect();
        swings.sort_by(|x, y| y.swing(k).total_cmp(&x.swing(k)));
        println!("{figure}: largest swings");
        for s in swings.iter().take(5) {
            println!(
                "  {:<38} {:.2} -> {:.2}  (swing {:.2})",
                s.name,
                s.low.figures()[k].1,
                s.high.figures()[k].1,
                s.swing(k)
            );
        }
    }
}
