//! `hevesim table1`: the paper's Table 1: the conventional truck, the rule-based and the DP hybrids
//! over FUDS, charge-balanced, for the public-data model and the model calibrated on the
//! conventional truck, beside the paper.

use super::args::UnitArgs;
use super::print::spinner;
use super::Global;
use anyhow::Result;
use cosim::output::write_atomically;
use master::run::charge_balance::ChargeBalance;
use master::run::Summary;
use master::run::{checks, DEFAULT_STEP};
use master::studies::comparison::{
    Comparison, DpPlan, PAPER_CONVENTIONAL, PAPER_DP, PAPER_GAINS, PAPER_RULE_BASED,
};
use master::truck::params::ParamFile;
use master::truck::Truck;
use std::path::{Path, PathBuf};

/// The paper's Table 1: the conventional truck, the rule-based and the DP hybrids over FUDS,
/// charge-balanced, for the public-data model and the model calibrated on the conventional
/// truck, beside the paper.
#[derive(clap::Args)]
pub struct Args {
    /// Communication step [s].
    #[arg(long, default_value_t = DEFAULT_STEP, value_parser = super::args::step_seconds)]
    pub step: f64,
    /// The calibrated column's parameter file; default: the calibration shipped in
    /// data/calibration.json (`hevesim calibrate` makes one).
    #[arg(long)]
    pub params: Option<PathBuf>,
    /// Folder for the JSON summary and the results CSVs.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    #[command(flatten)]
    pub units: UnitArgs,
}

/// Runs `hevesim table1`.
pub fn run(args: Args, global: Global) -> Result<()> {
    let Args {
        step,
        params,
        out,
        units,
    } = args;
    let calibrated = match params {
        Some(p) => master::truck::params::ParamFile::read(&p).map_err(anyhow::Error::msg)?,
        None => master::studies::comparison::shipped_calibration()?,
    };
    table1(
        &units.dir(&[Truck::Conventional, Truck::Hybrid])?,
        step,
        &out,
        global.strict,
        &calibrated,
    )
}

/// Table 1: the public-data model, the model calibrated on the conventional truck alone (the
/// hybrids' columns then predictions, not fits), and the paper; then the public model's details.
fn table1(dir: &Path, step: f64, out: &Path, strict: bool, calibrated: &ParamFile) -> Result<()> {
    let bar = spinner(
        "Table 1: two columns side by side, each the three trucks over FUDS through the FMUs (the hybrids charge-balanced) and a DP",
    );
    let table = master::studies::comparison::table1(dir, step, out, calibrated, true);
    bar.finish_and_clear();
    let table = table?;
    let (public, fitted) = (&table.public, &table.calibrated);
    let mut w = csv::Writer::from_writer(Vec::new());
    for stage in &public.planned {
        w.serialize(stage)?;
    }
    write_atomically(&out.join("dp_plan.csv"), &w.into_inner()?)?;

    print_three_columns(public, fitted, calibrated);
    println!();
    print_details(public);

    let json = table.json();
    let path = out.join("table1.json");
    write_atomically(&path, serde_json::to_string_pretty(&json)?.as_bytes())?;
    println!("summary: {}", path.display());
    let launches = master::studies::launch::launches(dir, out, step)?;
    let figures = master::report::figures::report(dir, out, &launches)?;
    println!(
        "report: {} ({} figures in {})",
        out.join("report.md").display(),
        figures.len(),
        out.join("figures").display()
    );
    let label = |c: &'static str, kind: &str| format!("{kind} {c}");
    let labels: Vec<(String, &Summary)> = public
        .results()
        .into_iter()
        .map(|(l, s)| (label(l, "public"), s))
        .chain(
            fitted
                .results()
                .into_iter()
                .map(|(l, s)| (label(l, "calibrated"), s)),
        )
        .collect();
    Ok(checks::verdict(
        strict,
        labels.iter().map(|(l, s)| (l.as_str(), *s)),
    )?)
}

/// Table 1 in three columns: public data, calibrated on the conventional truck, the paper.
fn print_three_columns(public: &Comparison, fitted: &Comparison, calibrated: &ParamFile) {
    println!("Table 1 — FUDS fuel economy; hybrids charge-balanced per SAE J2711");
    let row = |label: &str, a: String, b: String, c: String| {
        println!("{label:<30} {a:>16} {b:>16} {c:>10}")
    };
    row(
        "",
        "public data".into(),
        "calibrated (*)".into(),
        "paper".into(),
    );
    let mpg = |s: &Summary| format!("{:.2}", s.reported_mpg());
    let checked = |s: &Summary| if s.trusted { "" } else { " (!)" };
    for (label, p, f, paper) in [
        (
            "conventional MPG",
            &public.conventional,
            &fitted.conventional,
            PAPER_CONVENTIONAL.0,
        ),
        (
            "rule-based MPG",
            &public.rule_based,
            &fitted.rule_based,
            PAPER_RULE_BASED.0,
        ),
        ("DP MPG", &public.dp, &fitted.dp, PAPER_DP.0),
    ] {
        row(
            label,
            format!("{}{}", mpg(p), checked(p)),
            format!("{}{}", mpg(f), checked(f)),
            format!("{paper:.2}"),
        );
    }
    let twin = |c: &Comparison| {
        c.conventional_v6
            .as_ref()
            .map_or("—".into(), |s| format!("{}{}", mpg(s), checked(s)))
    };
    row(
        "conventional with the V6 MPG",
        twin(public),
        twin(fitted),
        "—".into(),
    );
    let gain = |c: &Comparison, s: &Summary| format!("{:+.1} %", c.gain(s));
    let parts = |c: &Comparison, s: &Summary| {
        c.decomposition(s)
            .map_or("—".into(), |(d, h)| format!("{d:+.1} / {h:+.1} %"))
    };
    for (label, p, f, paper) in [
        (
            "rule-based gain",
            &public.rule_based,
            &fitted.rule_based,
            PAPER_GAINS.0,
        ),
        ("DP gain", &public.dp, &fitted.dp, PAPER_GAINS.1),
    ] {
        row(
            label,
            gain(public, p),
            gain(fitted, f),
            format!("{paper:+.1} %"),
        );
        row(
            "  V6 / hybrid system",
            parts(public, p),
            parts(fitted, f),
            "—".into(),
        );
    }
    // Beyond the paper: adaptive ECMS (causal) and the rules learned from the DP.
    for (mpg_label, gain_label, p, f) in [
        (
            "ECMS MPG (beyond the paper)",
            "ECMS gain",
            &public.ecms,
            &fitted.ecms,
        ),
        (
            "learned rules MPG (beyond)",
            "learned rules gain",
            &public.learned,
            &fitted.learned,
        ),
    ] {
        let with_check = |s: &Summary| format!("{}{}", mpg(s), checked(s));
        row(mpg_label, with_check(p), with_check(f), "—".into());
        row(gain_label, gain(public, p), gain(fitted, f), "—".into());
    }
    println!(
        "(*) calibrated on the conventional truck alone ({}): its hybrid columns are predictions, not fits.",
        calibrated.overrides().join(", ")
    );
    if public
        .results()
        .iter()
        .chain(fitted.results().iter())
        .any(|(_, s)| !s.trusted)
    {
        println!("(!) failed its own checks: see the warnings");
    }
}

/// The public model's runs in detail.
/// The DP column's rows of the simplified model's plans and of the plan on the truck.
fn dp_rows(c: &Comparison, row: &impl Fn(&str, String, String, String)) {
    if let DpPlan::Study(study) = &c.dp_plan {
        row(
            "simplified model, from 0.6 [MPG]",
            "".into(),
            "".into(),
            format!("{:.2} (end {:.4})", study.dp.mpg, study.dp.soc_end),
        );
        row(
            "simplified model, at the rules' SOC",
            "".into(),
            format!(
                "{:.2} ({:.4} -> {:.4})",
                study.rules.mpg, study.rules.soc_start, study.rules.soc_end
            ),
            format!(
                "{:.2} (end {:.4})",
                study.dp_at_rules_soc.mpg, study.dp_at_rules_soc.soc_end
            ),
        );
    }
    if let Some(t) = c.dp_plan.on_truck() {
        row(
            "the plan on the truck [kg], raw",
            "".into(),
            "".into(),
            format!("{:.4} (end {:.4})", t.fuel_kg, t.soc_end),
        );
    }
}

fn print_details(c: &Comparison) {
    let (conv, rb, dpr) = (&c.conventional, &c.rule_based, &c.dp);
    println!("Public-data model in detail (paper values in brackets)");
    let row = |label: &str, c: String, r: String, d: String| {
        println!("{label:<38} {c:>18} {r:>20} {d:>20}")
    };
    row("", "conventional".into(), "rule-based".into(), "DP".into());
    row(
        "MPG",
        format!("{:.2} [{:.2}]", conv.mpg, PAPER_CONVENTIONAL.0),
        format!("{:.2} [{:.2}]", rb.reported_mpg(), PAPER_RULE_BASED.0),
        format!("{:.2} [{:.2}]", dpr.reported_mpg(), PAPER_DP.0),
    );
    fn balance(s: &Summary) -> &ChargeBalance {
        s.charge_balance.as_ref().expect("a hybrid is balanced")
    }
    row(
        "fuel [gal]",
        format!("{:.4} [{:.4}]", conv.fuel_gal, PAPER_CONVENTIONAL.1),
        format!("{:.4} [{:.4}]", balance(rb).fuel_gal, PAPER_RULE_BASED.1),
        format!("{:.4} [{:.4}]", balance(dpr).fuel_gal, PAPER_DP.1),
    );
    row(
        "gain over conventional [%]",
        "—".into(),
        format!("{:+.1} [{:+.1}]", c.gain(rb), PAPER_GAINS.0),
        format!("{:+.1} [{:+.1}]", c.gain(dpr), PAPER_GAINS.1),
    );
    let raw = |s: &Summary| {
        format!(
            "{:.2} ({:+.2} %)",
            s.mpg,
            100.0 * balance(s).raw_net_energy_fraction
        )
    };
    row(
        "raw run from SOC 0.6: MPG (NEC/fuel)",
        "—".into(),
        raw(rb),
        raw(dpr),
    );
    let fit = |s: &Summary| {
        let b = balance(s);
        format!("{}, {} runs", b.method.label(), b.points.len())
    };
    row("charge balance", "—".into(), fit(rb), fit(dpr));
    let residual = |s: &Summary| {
        let b = balance(s);
        format!(
            "{:.2} g; {:+.2} %",
            1e3 * b.fit_rms_kg,
            100.0 * b.nearest_net_energy_fraction
        )
    };
    row(
        "fit RMS; nearest run's NEC/fuel",
        "—".into(),
        residual(rb),
        residual(dpr),
    );
    row(
        "miles driven / in the trace",
        format!("{:.3} / {:.3}", conv.miles, conv.cycle_miles),
        format!("{:.3} / {:.3}", rb.miles, rb.cycle_miles),
        format!("{:.3} / {:.3}", dpr.miles, dpr.cycle_miles),
    );
    let err = |s: &Summary| {
        format!(
            "{:.2} / {:.2}",
            s.max_speed_error_mph, s.rms_speed_error_mph
        )
    };
    row("max / RMS speed error [mph]", err(conv), err(rb), err(dpr));
    dp_rows(c, &row);
    let audit = |s: &Summary| s.audit.residual_percent(3).replace(" %", "");
    row(
        "energy audit residual [% fuel]",
        audit(conv),
        audit(rb),
        audit(dpr),
    );
    let trusted = |s: &Summary| if s.trusted { "yes" } else { "NO" }.to_string();
    row(
        "passes its own checks",
        trusted(conv),
        trusted(rb),
        trusted(dpr),
    );
    row(
        "wall time [s]",
        format!("{:.2}", conv.wall_seconds),
        format!("{:.2} per run", rb.wall_seconds),
        format!(
            "{:.2} per run + DP {:.2} + rollout {:.2}",
            dpr.wall_seconds,
            c.dp_plan.plan().solve_seconds,
            c.dp_plan.on_truck().map_or(0.0, |t| t.seconds)
        ),
    );
    println!("DP: solved on the simplified model (1001 SOC points x modes: the engine off, or in gear 1-4 starting, held on by its minimum on time or running; x 41 torque levels) built from the FMUs' own models, carried onto the truck by a rollout over the six models (each stage's best decisions tried on them), and that plan replayed in closed loop through the six FMUs.");
}
