//! The data files an FMU ships (its `resources/` folder), for Rust code that reads them as the
//! FMU does: the drive cycle, the engine's maps.

use cosim::simulate::RunError;
use std::io::Read;
use std::path::Path;

/// Copies the `resources/` files of the FMU at `fmu` into `dir`.
pub fn unpack_resources(fmu: &Path, dir: &Path) -> Result<(), String> {
    let fail = |e: &dyn std::fmt::Display| format!("{}: {e}", fmu.display());
    let file = std::fs::File::open(fmu).map_err(|e| fail(&e))?;
    let mut zip = zip::ZipArchive::new(file).map_err(|e| fail(&e))?;
    std::fs::create_dir_all(dir).map_err(|e| fail(&e))?;
    for i in 0..zip.len() {
        let mut entry = zip.by_index(i).map_err(|e| fail(&e))?;
        let Some(name) = entry
            .enclosed_name()
            .and_then(|p| p.strip_prefix("resources").ok().map(Path::to_owned))
        else {
            continue;
        };
        if entry.is_dir() || name.as_os_str().is_empty() {
            continue;
        }
        let mut bytes = Vec::new();
        entry.read_to_end(&mut bytes).map_err(|e| fail(&e))?;
        let path = dir.join(&name);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).map_err(|e| fail(&e))?;
        }
        std::fs::write(&path, bytes).map_err(|e| fail(&e))?;
    }
    Ok(())
}

/// The drive cycle `cycle` (a built-in name or a CSV path) as the controller FMU in
/// `fmu_dir` reads it, with the data files that FMU ships.
pub fn load_cycle(fmu_dir: &Path, cycle: &str) -> Result<fmu_controller::DriveCycle, RunError> {
    let resources = tempfile::tempdir().map_err(|e| RunError::Invalid(e.to_string()))?;
    unpack_resources(&fmu_dir.join("controller.fmu"), resources.path())
        .map_err(RunError::Invalid)?;
    fmu_controller::DriveCycle::load(cycle, resources.path()).map_err(RunError::Invalid)
}
