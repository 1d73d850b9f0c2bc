//! The units a study compares: each design runs one combination of the units its components
//! may run (`[design.units]`), named in tables and staged as a folder of FMUs.

use crate::truck::Truck;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// One design's units: component → the unit it runs (its own name for the built-in one); empty
/// when the study compares no units.
pub type Units = BTreeMap<String, String>;

/// Every combination of the unit choices `units` (component → the units to compare), the last
/// component varying fastest; one empty combination when there are none.
pub fn combinations(units: &BTreeMap<String, Vec<String>>) -> Vec<Units> {
    units
        .iter()
        .fold(vec![Units::new()], |sets, (component, choices)| {
            sets.iter()
                .flat_map(|set| {
                    choices.iter().map(move |choice| {
                        let mut set = set.clone();
                        set.insert(component.clone(), choice.clone());
                        set
                    })
                })
                .collect()
        })
}

/// A unit combination as text: `battery = li_ion, motor = motor`.
pub fn label(units: &Units) -> String {
    units
        .iter()
        .map(|(c, u)| format!("{c} = {u}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The folder of the units `set` (component → unit) over `fmu_dir`: the folder itself when
/// every unit is the built-in one, else the swapped set staged ([`crate::truck::swap::stage`]).
pub fn dir(fmu_dir: &Path, set: &Units, truck: Truck) -> Result<PathBuf, String> {
    let swaps: Vec<String> = set
        .iter()
        .filter(|(component, unit)| component != unit)
        .map(|(component, unit)| format!("{component}={unit}"))
        .collect();
    crate::truck::swap::stage(fmu_dir, &swaps, &[truck]).map(|s| s.dir)
}
