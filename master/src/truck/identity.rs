//! What a truck is, for a DP policy's provenance: the units it is made of (each component's
//! GUID) and every parameter set on them. A policy is solved for one truck; a run replaying it
//! on another (another mass, the calibrated engine, a swapped pack) is refused, naming what
//! differs, rather than replaying an optimum of another truck without a word.

use crate::truck::contract::COMPONENTS;
use std::collections::BTreeMap;
use std::path::Path;

/// Parameters that say how the controller replays, not what the truck is: its strategy, its
/// cycle (a policy names its cycle by content, which the controller checks), the policy's own
/// settings, and the start SOC (a replay from another parts from the plan, and says so).
fn is_not_the_truck(name: &str) -> bool {
    name == "controller.strategy"
        || name == "controller.cycle"
        || name.starts_with("controller.dp_")
        || name == "battery.soc_initial"
}

/// The truck of the units in `fmu_dir` with `overrides` (`component.name=value`, the last of
/// a name winning): `component guid=…` for each unit, then each parameter set, sorted.
pub fn identity(fmu_dir: &Path, overrides: &[String]) -> Result<Vec<String>, String> {
    let mut out = Vec::new();
    for component in COMPONENTS {
        let file = fmu_dir.join(format!("{component}.fmu"));
        if file.is_file() {
            let md = cosim::importer::read_description(&file).map_err(|e| e.to_string())?;
            out.push(format!("{component} guid={}", md.guid));
        }
    }
    let set: BTreeMap<&str, &str> = overrides
        .iter()
        .filter_map(|o| o.split_once('='))
        .map(|(n, v)| (n.trim(), v.trim()))
        .filter(|(n, _)| !is_not_the_truck(n))
        .collect();
    out.extend(set.iter().map(|(n, v)| format!("{n}={v}")));
    Ok(out)
}

/// What differs between the truck a policy was solved for (`planned`) and the one a run drives
/// (`driven`), said as a user reads it; `None` when they are one truck.
pub fn differences(planned: &[String], driven: &[String]) -> Option<String> {
    let only = |a: &[String], b: &[String]| -> Vec<String> {
        a.iter().filter(|x| !b.contains(x)).cloned().collect()
    };
    let (was, now) = (only(planned, driven), only(driven, planned));
    if was.is_empty() && now.is_empty() {
        return None;
    }
    let list = |v: &[String]| {
        if v.is_empty() {
            "nothing".to_owned()
        } else {
            v.join(", ")
        }
    };
    Some(format!(
        "the policy's truck has {} where this run's has {}",
        list(&was),
        list(&now)
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_truck_is_its_units_and_its_parameters_not_how_it_replays() {
        let dir = tempfile::tempdir().unwrap();
        let a = identity(
            dir.path(),
            &[
                "vehicle.total_mass=9000".into(),
                "controller.dp_policy_file=p.bin".into(),
                "engine.fuel_map_scale=0.9".into(),
                "engine.fuel_map_scale=0.8".into(),
            ],
        )
        .unwrap();
        assert_eq!(a, ["engine.fuel_map_scale=0.8", "vehicle.total_mass=9000"]);
        let b = identity(dir.path(), &["engine.fuel_map_scale=0.8".into()]).unwrap();
        assert_eq!(
            differences(&a, &b).unwrap(),
            "the policy's truck has vehicle.total_mass=9000 where this run's has nothing"
        );
        assert_eq!(differences(&b, &b), None);
    }
}
