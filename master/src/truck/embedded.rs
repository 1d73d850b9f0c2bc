//! The six truck FMUs carried inside the `hevesim` binary (embedded by `master/build.rs` from
//! what `cargo xtask fmus` packed), unpacked once into the user's cache folder so that the
//! program runs from any folder.

use cosim::simulate::RunError;
use std::path::{Path, PathBuf};

mod files {
    include!(concat!(env!("OUT_DIR"), "/embedded.rs"));
}

/// Whether this binary carries FMUs.
pub fn available() -> bool {
    !files::FMUS.is_empty()
}

/// The folder holding the embedded FMUs, unpacked on first use into
/// `$XDG_CACHE_HOME/hevesim/fmus-<id>` (else `~/.cache/…`, else the temporary folder); `None`
/// when the binary carries none.
pub fn dir() -> Option<Result<PathBuf, String>> {
    if !available() {
        return None;
    }
    Some(unpack())
}

/// hevesim's cache folder: `$XDG_CACHE_HOME/hevesim`, else `~/.cache/hevesim`, else the
/// temporary folder's `hevesim`.
pub fn cache_dir() -> PathBuf {
    std::env::var_os("XDG_CACHE_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache")))
        .unwrap_or_else(std::env::temp_dir)
        .join("hevesim")
}

fn unpack() -> Result<PathBuf, String> {
    let cache = cache_dir();
    let dir = cache.join(format!("fmus-{:016x}", files::ID));
    let complete = |d: &std::path::Path| files::FMUS.iter().all(|(n, _)| d.join(n).is_file());
    if complete(&dir) {
        return Ok(dir);
    }
    let fail =
        |e: std::io::Error| format!("unpacking the embedded FMUs into {}: {e}", cache.display());
    std::fs::create_dir_all(&cache).map_err(fail)?;
    // Written beside and renamed into place: another hevesim starting at the same moment sees
    // all six or none.
    let staging = tempfile::Builder::new()
        .prefix(".fmus-")
        .tempdir_in(&cache)
        .map_err(fail)?;
    for (name, bytes) in files::FMUS {
        std::fs::write(staging.path().join(name), bytes).map_err(fail)?;
    }
    match std::fs::rename(staging.path(), &dir) {
        Ok(()) => {
            // The staging folder is now `dir`; nothing is left to remove.
            let _ = staging.keep();
            Ok(dir)
        }
        Err(_) if complete(&dir) => Ok(dir),
        Err(e) => Err(fail(e)),
    }
}

/// The FMU folder: `--fmu-dir`, else `$HEVESIM_FMU_DIR`, else the FMUs this binary carries
/// (unpacked once into the cache folder), else `target/fmu`; it must hold the FMUs.
pub fn fmu_dir(given: Option<&Path>) -> Result<PathBuf, RunError> {
    let (dir, from) = match (given, std::env::var_os("HEVESIM_FMU_DIR")) {
        (Some(d), _) => (d.to_owned(), "--fmu-dir"),
        (None, Some(d)) => (PathBuf::from(d), "$HEVESIM_FMU_DIR"),
        (None, None) => match dir() {
            Some(d) => (
                d.map_err(RunError::Invalid)?,
                "the FMUs this hevesim carries",
            ),
            None => (PathBuf::from("target/fmu"), "the default target/fmu"),
        },
    };
    if !dir.join("engine.fmu").is_file() {
        return Err(RunError::Invalid(format!(
            "no FMUs in {} ({from}): give the folder that holds engine.fmu and the other five with --fmu-dir or $HEVESIM_FMU_DIR, or build them with `cargo xtask fmus` in the repository{}",
            dir.display(),
            if available() {
                ""
            } else {
                " (this hevesim was built without them; `cargo xtask fmus && cargo install --path master` makes one that carries them)"
            }
        )));
    }
    Ok(dir)
}
