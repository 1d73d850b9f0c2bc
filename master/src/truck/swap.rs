//! Units a user brings: any of the truck's six components swapped for another FMU.
//!
//! `--fmu battery=my_pack.fmu` (or `battery=li_ion`, a unit of the FMU folder by name) is
//! checked before anything runs (an FMI 2.0 Co-Simulation FMU
//! with this machine's binary, holding to the truck's contract, [`crate::truck::contract`]), then
//! staged: the truck's units are a folder, so the swapped set is a folder too, the built-in
//! FMUs beside the swapped files under their components' names, with a manifest naming what
//! was swapped. Every command that takes an FMU folder runs it unchanged, and the folder's
//! name is a hash of its contents, so the same swap reuses it and a sweep's stored results
//! know which units made them.

use crate::truck::contract::{self, Contract, COMPONENTS};
use crate::truck::Truck;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

/// The manifest of a staged folder: which components are not the built-in units.
pub const MANIFEST: &str = "swapped.json";

/// A component whose unit is not the built-in one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Swapped {
    pub component: String,
    /// The FMU file as given.
    pub file: PathBuf,
    pub model_name: String,
    pub guid: String,
}

/// `COMPONENT=FILE` as the command line gives it.
pub fn parse(arg: &str) -> Result<(String, PathBuf), String> {
    let (component, file) = arg
        .split_once('=')
        .filter(|(c, f)| !c.is_empty() && !f.is_empty())
        .ok_or_else(|| format!("--fmu \"{arg}\": give COMPONENT=FILE, e.g. battery=my_pack.fmu"))?;
    let component = component.trim();
    if !COMPONENTS.contains(&component) {
        return Err(format!(
            "--fmu {arg}: {}",
            contract::unknown_component(component)
        ));
    }
    Ok((component.to_owned(), PathBuf::from(file)))
}

/// The swapped units of the folder `dir`: none for a folder without a manifest (the built-in
/// units, or a user's own folder, whose units [`builtin_only`] checks by GUID); a manifest that
/// is there but cannot be read is refused, never taken for "nothing swapped".
pub fn swapped(dir: &Path) -> Result<Vec<Swapped>, String> {
    let file = dir.join(MANIFEST);
    let bytes = match std::fs::read(&file) {
        Ok(bytes) => bytes,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => {
            return Err(format!(
                "{}: cannot read the swap manifest: {e}",
                file.display()
            ))
        }
    };
    serde_json::from_slice(&bytes).map_err(|e| {
        format!(
            "{}: the swap manifest is corrupt ({e}); delete {} and stage the units again (--fmu)",
            file.display(),
            dir.display()
        )
    })
}

/// `component` as messages name it: `battery`, or `battery (my_pack.fmu)` when it is swapped
/// (a manifest that cannot be read names no file: the run has refused it already).
pub fn label(dir: &Path, component: &str) -> String {
    match swapped(dir)
        .unwrap_or_default()
        .iter()
        .find(|s| s.component == component)
    {
        Some(s) => format!(
            "{component} ({})",
            s.file.file_name().unwrap_or_default().to_string_lossy()
        ),
        None => component.to_owned(),
    }
}

/// What staging found: the folder to run, and the warnings its units run with.
#[derive(Debug)]
pub struct Staged {
    pub dir: PathBuf,
    pub warnings: Vec<String>,
}

/// The units of `base` with `swaps` (`COMPONENT=FILE`) in place of the built-in ones, for
/// runs of `trucks`: every swap checked first, every mismatch of every unit said at once.
pub fn stage(base: &Path, swaps: &[String], trucks: &[Truck]) -> Result<Staged, String> {
    if swaps.is_empty() {
        return Ok(Staged {
            dir: base.to_owned(),
            warnings: Vec::new(),
        });
    }
    let mut chosen: Vec<(String, PathBuf)> = Vec::new();
    for arg in swaps {
        let (component, mut file) = parse(arg)?;
        // A bare name is a unit of the FMU folder: `battery=li_ion` is `<folder>/li_ion.fmu`.
        let bare = file.components().count() == 1 && file.extension().is_none();
        if bare && !file.is_file() {
            file = base.join(&file).with_extension("fmu");
        }
        if let Some((_, first)) = chosen.iter().find(|(c, _)| *c == component) {
            return Err(format!(
                "two units for the {component}: {} and {}; give one --fmu {component}=FILE",
                first.display(),
                file.display()
            ));
        }
        chosen.push((component, file));
    }
    let contract = Contract::get()?;
    let (mut refused, mut warnings, mut manifest) = (Vec::new(), Vec::new(), Vec::new());
    for (component, file) in &chosen {
        let name = file.file_name().unwrap_or_default().to_string_lossy();
        let label = format!("{component} ({name})");
        let md = cosim::importer::inspect(file).map_err(|e| format!("--fmu {component}: {e}"))?;
        let with: Vec<Truck> = trucks
            .iter()
            .copied()
            .filter(|t| *t == Truck::Hybrid || !matches!(component.as_str(), "motor" | "battery"))
            .collect();
        if with.is_empty() {
            return Err(format!(
                "--fmu {component}: the conventional truck has no {component}"
            ));
        }
        let verdict = contract::check(contract, component, &label, &md, &with);
        refused.extend(verdict.refused);
        warnings.extend(verdict.warnings);
        manifest.push(Swapped {
            component: component.clone(),
            file: std::path::absolute(file).unwrap_or_else(|_| file.clone()),
            model_name: md.model_name.clone(),
            guid: md.guid.clone(),
        });
    }
    if !refused.is_empty() {
        return Err(format!(
            "{} breaks the truck's contract (`hevesim contract` lists it):\n  - {}",
            if chosen.len() == 1 {
                "the unit"
            } else {
                "a unit"
            },
            refused.join("\n  - ")
        ));
    }
    let dir = write(base, &chosen, &manifest)?;
    Ok(Staged { dir, warnings })
}

/// The staged folder of `chosen` over `base`, written once: its name hashes every file in it.
fn write(
    base: &Path,
    chosen: &[(String, PathBuf)],
    manifest: &[Swapped],
) -> Result<PathBuf, String> {
    let source = |component: &str| {
        chosen
            .iter()
            .find(|(c, _)| c == component)
            .map_or_else(|| base.join(format!("{component}.fmu")), |(_, f)| f.clone())
    };
    let read = |p: &Path| std::fs::read(p).map_err(|e| format!("{}: {e}", p.display()));
    let mut hash = Sha256::new();
    for component in COMPONENTS {
        hash.update(component.as_bytes());
        hash.update(read(&source(component))?);
    }
    let id: String = hash.finalize()[..8]
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    let cache = crate::truck::embedded::cache_dir();
    let dir = cache.join(format!("units-{id}"));
    if dir.join(MANIFEST).is_file() {
        return Ok(dir);
    }
    let fail = |e: std::io::Error| format!("staging the units in {}: {e}", cache.display());
    std::fs::create_dir_all(&cache).map_err(fail)?;
    // Written beside and renamed into place, as the embedded FMUs are.
    let staging = tempfile::Builder::new()
        .prefix(".units-")
        .tempdir_in(&cache)
        .map_err(fail)?;
    for component in COMPONENTS {
        let to = staging.path().join(format!("{component}.fmu"));
        std::fs::copy(source(component), &to).map_err(fail)?;
    }
    let json = serde_json::to_vec_pretty(manifest).map_err(|e| e.to_string())?;
    std::fs::write(staging.path().join(MANIFEST), json).map_err(fail)?;
    match std::fs::rename(staging.path(), &dir) {
        Ok(()) => {
            let _ = staging.keep();
            Ok(dir)
        }
        Err(_) if dir.join(MANIFEST).is_file() => Ok(dir),
        Err(e) => Err(fail(e)),
    }
}

/// `overrides` with the mass of a swapped battery unit that reports its `mass` (`truck`'s
/// sprung mass with that pack in place of the paper's), unless `overrides` set the truck's mass
/// by hand: resolved before the truck is assembled, so the vehicle, the controller's copies
/// and the DP's model all carry the one truck.
pub fn fitted_overrides(
    truck: crate::truck::Truck,
    dir: &Path,
    overrides: &[String],
) -> Result<Vec<String>, String> {
    let mut out = overrides.to_vec();
    let battery_swapped = swapped(dir)?.iter().any(|s| s.component == "battery");
    if truck != crate::truck::Truck::Hybrid
        || !battery_swapped
        || crate::truck::linked::mass_set(overrides)
    {
        return Ok(out);
    }
    let (ssd, _) = crate::truck::assemble(truck, truck.paper_strategy(), "udds", 0.6, overrides)?;
    if let Some(mass) = pack_mass(&ssd, dir)? {
        let scale = crate::truck::real_value("motor.scale", truck, overrides, dir)?;
        let sprung = crate::truck::linked::sprung_mass_with_pack(mass, scale);
        out.push(format!("vehicle.sprung_mass={sprung:?}"));
    }
    Ok(out)
}

/// Fits the assembled truck `ssd` to the swapped units in `dir`: drops the bindings the linked
/// rules made for parameters a unit does not have (staging warned of each; a parameter set by
/// hand stays, so the system's own error names it). The mass of a swapped pack is not fitted
/// here but before assembly ([`fitted_overrides`]).
pub fn fit(ssd: &mut cosim::ssp::Ssd, dir: &Path) -> Result<(), String> {
    let swapped = swapped(dir)?;
    if swapped.is_empty() {
        return Ok(());
    }
    let contract = Contract::get()?;
    for s in &swapped {
        let md = cosim::importer::read_description(&dir.join(format!("{}.fmu", s.component)))
            .map_err(|e| e.to_string())?;
        // What the rules may set: the contract's linked parameters, every rule of
        // crate::truck::linked, and (of a controller) every copy of a plant parameter.
        let own = |name: &'static str| name.strip_prefix(&format!("{}.", s.component));
        let linked: Vec<&str> = contract
            .needs
            .iter()
            .filter(|n| n.component == s.component)
            .filter(|n| matches!(n.missing, contract::Missing::Skipped { .. }))
            .map(|n| n.variable.as_str())
            .chain(
                crate::truck::linked::RULES
                    .iter()
                    .filter_map(|(n, _)| own(n)),
            )
            .chain(
                fmu_controller::PLANT_COPIES
                    .iter()
                    .filter(|_| s.component == "controller")
                    .map(|c| c.name),
            )
            .collect();
        if let Some(c) = ssd.components.iter_mut().find(|c| c.name == s.component) {
            c.parameters
                .retain(|(p, _)| md.variable(p).is_some() || !linked.contains(&p.as_str()));
        }
    }
    Ok(())
}

/// The mass [kg] the battery unit of `ssd` reports after initialization with its parameters,
/// if it reports one (`battery.mass`).
fn pack_mass(ssd: &cosim::ssp::Ssd, dir: &Path) -> Result<Option<f64>, String> {
    let Some(def) = ssd.components.iter().find(|c| c.name == "battery") else {
        return Ok(None);
    };
    let md =
        cosim::importer::read_description(&dir.join(&def.source)).map_err(|e| e.to_string())?;
    let (_, variable) = crate::truck::reads::PACK_MASS
        .split_once('.')
        .unwrap_or_default();
    if md.variable(variable).is_none() {
        return Ok(None);
    }
    let alone = cosim::ssp::Ssd {
        name: "pack".into(),
        system: "pack".into(),
        components: vec![def.clone()],
        connections: Vec::new(),
        default_experiment: None,
        default_step: None,
    };
    let why = |e: &dyn std::fmt::Display| format!("the mass of {}: {e}", label(dir, "battery"));
    let system = cosim::system::System::build(&alone, dir, false).map_err(|e| why(&e))?;
    let mut sim = cosim::simulate::Simulation::new(system, 0.0, 0.01).map_err(|e| why(&e))?;
    let probe = sim
        .probe(crate::truck::reads::PACK_MASS)
        .map_err(|e| why(&e))?;
    sim.initialize(None).map_err(|e| why(&e))?;
    let mass = sim.value(probe);
    if !(mass > 0.0 && mass.is_finite()) {
        return Err(why(&format!("it reports {mass} kg")));
    }
    Ok(Some(mass))
}

/// Whether the battery of `dir` is the project's lithium-ion unit (by its GUID), whose Rust
/// model the DP then plans on.
pub fn li_ion_battery(dir: &Path) -> Result<bool, String> {
    let guid = &fmi_export::Catalog::<fmu_li_ion::LiIonFmu>::get()?.guid;
    Ok(swapped(dir)?
        .iter()
        .any(|s| s.component == "battery" && s.guid == *guid))
}

/// Refuses, naming what, a run of `what` on the models compiled into this hevesim when the units
/// in `dir` are not those models: a swapped unit it has no model of (the Li-ion battery, when
/// `li_ion`, it has), or a unit of another build (its GUID is not the compiled model's), whether
/// the swap manifest says so or not.
pub fn builtin_only(dir: &Path, what: &str, li_ion: bool) -> Result<(), String> {
    let swapped: Vec<Swapped> = swapped(dir)?
        .into_iter()
        .filter(|s| !(li_ion && s.component == "battery"))
        .collect();
    if !swapped.is_empty() {
        let names: Vec<String> = swapped.iter().map(|s| label(dir, &s.component)).collect();
        return Err(format!(
            "{what} runs the built-in units' own Rust models, and {} {} swapped: it has no model of {}",
            names.join(", "),
            if names.len() == 1 { "is" } else { "are" },
            if names.len() == 1 { "it" } else { "them" }
        ));
    }
    use fmi_export::Catalog;
    let compiled = [
        (
            "engine",
            Catalog::<fmu_engine::EngineFmu>::get()?.guid.clone(),
        ),
        (
            "driveline",
            Catalog::<fmu_driveline::DrivelineFmu>::get()?.guid.clone(),
        ),
        (
            "vehicle",
            Catalog::<fmu_vehicle::VehicleFmu>::get()?.guid.clone(),
        ),
        ("motor", Catalog::<fmu_motor::MotorFmu>::get()?.guid.clone()),
        (
            "battery",
            if li_ion {
                Catalog::<fmu_li_ion::LiIonFmu>::get()?.guid.clone()
            } else {
                Catalog::<fmu_battery::BatteryFmu>::get()?.guid.clone()
            },
        ),
        (
            "controller",
            Catalog::<fmu_controller::ControllerFmu>::get()?
                .guid
                .clone(),
        ),
    ];
    for (name, guid) in compiled {
        let file = dir.join(format!("{name}.fmu"));
        if !file.is_file() {
            continue;
        }
        let md = cosim::importer::read_description(&file).map_err(|e| e.to_string())?;
        if md.guid != guid {
            return Err(format!(
                "{what} runs the models compiled into this hevesim, and {} is another build of the {name} (GUID {}, this hevesim's {guid}): pack the FMUs with this hevesim (cargo xtask fmus), or give it their folder",
                file.display(),
                md.guid
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_swap_names_a_component_of_the_truck() {
        assert_eq!(
            parse("battery=pack.fmu").unwrap(),
            ("battery".to_owned(), PathBuf::from("pack.fmu"))
        );
        let e = parse("batery=pack.fmu").unwrap_err();
        assert!(e.contains("did you mean battery?"), "{e}");
        assert!(parse("battery").unwrap_err().contains("COMPONENT=FILE"));
        assert!(parse("=pack.fmu").unwrap_err().contains("COMPONENT=FILE"));
    }

    #[test]
    fn two_units_for_one_component_are_refused() {
        let e = stage(
            Path::new("target/fmu"),
            &["battery=a.fmu".into(), "battery=b.fmu".into()],
            &[Truck::Hybrid],
        )
        .unwrap_err();
        assert!(e.contains("two units for the battery"), "{e}");
    }

    #[test]
    fn a_corrupt_manifest_is_refused_not_read_as_nothing_swapped() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join(MANIFEST), b"[{\"component\": \"battery\"").unwrap();
        let e = swapped(dir.path()).unwrap_err();
        assert!(e.contains("swap manifest is corrupt"), "{e}");
        let e = builtin_only(dir.path(), "the DP", false).unwrap_err();
        assert!(e.contains("swap manifest is corrupt"), "{e}");
    }

    #[test]
    fn nothing_swapped_is_the_folder_itself() {
        let s = stage(Path::new("somewhere"), &[], &[Truck::Hybrid]).unwrap();
        assert_eq!(s.dir, Path::new("somewhere"));
        assert!(swapped(Path::new("somewhere")).unwrap().is_empty());
        assert_eq!(label(Path::new("somewhere"), "battery"), "battery");
    }
}
