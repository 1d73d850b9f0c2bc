//! `hevesim sensitivity`'s report: the study ([`master::studies::sensitivity`]) as JSON,
//! Markdown and its tornado figure.

pub use master::studies::sensitivity::*;

use anyhow::{Context, Result};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Writes `sensitivity.json`, `report.md` and the tornado figure into `out`.
pub fn write(study: &Study, out: &Path) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    cosim::output::write_atomically(
        &out.join("sensitivity.json"),
        serde_json::to_string_pretty(study)?.as_bytes(),
    )?;
    let figures = crate::figures::tornado(&out.join("tornado"), study)?;
    let mut md =
        String::from("# Sensitivity of Table 1 to the numbers the paper does not give\n\n");
    writeln!(
        md,
        "Each parameter at the low and the high end of its range, one at a time; every point runs the conventional truck, the rules and the DP (re-solved), the hybrids charge-balanced per SAE J2711, at a {} s step.\n",
        study.step
    )?;
    let b = study.base;
    writeln!(
        md,
        "Base: conventional {:.2} MPG, rule-based {:.2} MPG ({:+.1} %), DP {:.2} MPG ({:+.1} %){}.\n",
        b.conventional_mpg,
        b.rule_based_mpg,
        b.rule_based_gain,
        b.dp_mpg,
        b.dp_gain,
        if study.base_parameters.is_empty() {
            String::new()
        } else {
            format!(" with {}", study.base_parameters.join(", "))
        }
    )?;
    writeln!(md, "![tornado](tornado.png)\n")?;
    writeln!(md, "| parameter | range (SI) | conventional MPG | rule-based MPG | DP MPG | rule-based gain | DP gain | ECMS MPG | learned rules MPG | why this range |\n|---|---|---|---|---|---|---|---|---|---|")?;
    let mut sorted: Vec<&Swing> = study.swings.iter().collect();
    sorted.sort_by(|a, b| {
        b.swing(0)
            .max(b.swing(1))
            .total_cmp(&a.swing(0).max(a.swing(1)))
    });
    for s in sorted {
        let cell = |k: usize| {
            let (l, h) = (s.low.figures()[k].1, s.high.figures()[k].1);
            format!("{l:.2} → {h:.2}")
        };
        writeln!(
            md,
            "| `{}` | {:.4} → {:.4} (base {:.4}) | {} | {} | {} | {} | {} | {} | {} | {}{} |",
            s.name,
            s.low_value,
            s.high_value,
            s.base_value,
            cell(0),
            cell(1),
            cell(2),
            cell(3),
            cell(4),
            cell(5),
            cell(6),
            s.why,
            if s.low.trusted && s.high.trusted {
                ""
            } else {
                " (a point failed its own checks)"
            }
        )?;
    }
    let report = out.join("report.md");
    cosim::output::write_atomically(&report, md.as_bytes())?;
    let mut files = vec![out.join("sensitivity.json"), report];
    files.extend(figures);
    Ok(files)
}
