//! Unpacking and loading an FMU.

use super::binary::Functions;
use model_description::ModelDescription;
use std::path::{Path, PathBuf};

/// Why an FMU could not be imported; every variant names the FMU.
#[derive(Debug, thiserror::Error)]
pub enum ImportError {
    #[error("{fmu}: cannot read the file: {source}")]
    /// The file could not be read.
    Io {
        /// The FMU's path.
        fmu: PathBuf,
        /// Why it could not be read.
        source: std::io::Error,
    },
    #[error("{fmu}: not an FMU (not a zip archive): {source}")]
    /// The file is not a zip archive.
    NotZip {
        /// The FMU's path.
        fmu: PathBuf,
        /// What the zip reader found.
        source: zip::result::ZipError,
    },
    #[error("{fmu}: {what}")]
    /// The FMU breaks a rule of the standard, or has no binary for this machine; `what` says which.
    Invalid {
        /// The FMU's path.
        fmu: PathBuf,
        /// What is wrong.
        what: String,
    },
    #[error("{fmu}: {source}")]
    /// Its modelDescription.xml could not be read.
    Description {
        /// The FMU's path.
        fmu: PathBuf,
        /// What the description's reader found.
        source: model_description::Error,
    },
    #[error("{fmu}: cannot load {binary}: {source}")]
    /// Its binary could not be loaded.
    Load {
        /// The FMU's path.
        fmu: PathBuf,
        /// The shared library that failed to load.
        binary: PathBuf,
        /// What the loader said.
        source: libloading::Error,
    },
}

/// An unpacked, loaded FMU: its description, its functions and its private folder.
pub struct Fmu {
    /// The `.fmu` file it came from.
    pub path: PathBuf,
    /// Its model description.
    pub description: ModelDescription,
    pub(super) functions: Functions,
    /// Keeps the library loaded while instances exist; dropped before the folder.
    _library: libloading::Library,
    dir: tempfile::TempDir,
}

/// The FMU file at `path` as a zip archive.
fn open_archive(path: &Path) -> Result<zip::ZipArchive<std::fs::File>, ImportError> {
    let file = std::fs::File::open(path).map_err(|source| ImportError::Io {
        fmu: path.to_owned(),
        source,
    })?;
    zip::ZipArchive::new(file).map_err(|source| ImportError::NotZip {
        fmu: path.to_owned(),
        source,
    })
}

/// Unpacks every entry but other platforms' binaries: a multi-platform FMU's foreign libraries
/// (a release FMU's win64 DLL is three quarters of its bytes) are never loaded here, and
/// writing them out at every load would cost more than the load itself.
fn extract_for_this_platform(
    archive: &mut zip::ZipArchive<std::fs::File>,
    dir: &Path,
) -> zip::result::ZipResult<()> {
    let ours = PLATFORM.map(|(platform, _)| format!("binaries/{platform}/"));
    for i in 0..archive.len() {
        let mut entry = archive.by_index(i)?;
        let name = entry.name();
        let platform_binary = name.starts_with("binaries/") && name.matches('/').count() >= 2;
        if platform_binary && !ours.as_deref().is_some_and(|o| name.starts_with(o)) {
            continue;
        }
        let Some(relative) = entry.enclosed_name() else {
            return Err(zip::result::ZipError::InvalidArchive(
                "an entry's path leads out of the archive's folder".into(),
            ));
        };
        let path = dir.join(relative);
        if entry.is_dir() {
            std::fs::create_dir_all(&path)?;
            continue;
        }
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent)?;
        }
        let mut file = std::fs::File::create(&path)?;
        std::io::copy(&mut entry, &mut file)?;
        #[cfg(unix)]
        if let Some(mode) = entry.unix_mode() {
            use std::os::unix::fs::PermissionsExt;
            std::fs::set_permissions(&path, std::fs::Permissions::from_mode(mode & 0o777))?;
        }
    }
    Ok(())
}

/// The model description in `xml`, read from the FMU at `path`.
fn parse_description(path: &Path, xml: &str) -> Result<ModelDescription, ImportError> {
    ModelDescription::from_xml(xml).map_err(|source| ImportError::Description {
        fmu: path.to_owned(),
        source,
    })
}

/// The binary this machine loads from an FMU described by `description`:
/// `binaries/<platform>/<modelIdentifier>.<so|dll>` ([`PLATFORM`]); an error if the FMU has no
/// Co-Simulation interface or FMI 2.0 names no binaries folder for this machine.
fn binary_path(path: &Path, description: &ModelDescription) -> Result<PathBuf, ImportError> {
    let invalid = |what: String| ImportError::Invalid {
        fmu: path.to_owned(),
        what,
    };
    let identifier = description.co_simulation_identifier().ok_or_else(|| {
        invalid(if description.model_exchange.is_some() {
            "the FMU is for Model Exchange only: this master runs Co-Simulation FMUs".into()
        } else {
            "the FMU has no Co-Simulation interface".into()
        })
    })?;
    let (platform, extension) = PLATFORM.ok_or_else(|| {
        invalid(format!(
            "this master runs on {}-{}, for which FMI 2.0 names no binaries folder it loads",
            std::env::consts::OS,
            std::env::consts::ARCH
        ))
    })?;
    Ok(Path::new("binaries")
        .join(platform)
        .join(format!("{identifier}.{extension}")))
}

/// The error for an FMU whose archive lacks this machine's binary, naming the platforms it has.
fn missing_binary(
    path: &Path,
    binary: &Path,
    archive: &zip::ZipArchive<std::fs::File>,
) -> ImportError {
    let mut has: Vec<&str> = archive
        .file_names()
        .filter_map(|n| n.strip_prefix("binaries/")?.split_once('/'))
        .map(|(platform, _)| platform)
        .filter(|p| !p.is_empty())
        .collect();
    has.sort_unstable();
    has.dedup();
    let has = if has.is_empty() {
        "no binaries at all".to_owned()
    } else {
        format!("binaries for {}", has.join(", "))
    };
    ImportError::Invalid {
        fmu: path.to_owned(),
        what: format!(
            "no binary {} for this machine (it has {has})",
            binary.to_string_lossy().replace('\\', "/")
        ),
    }
}

/// The model description of an FMU this master can run, read and checked without unpacking
/// it: an FMI 2.0 description with a Co-Simulation interface and this machine's binary in the
/// archive. A tool assembling a system checks each FMU so, before anything runs.
pub fn inspect(path: &Path) -> Result<ModelDescription, ImportError> {
    let description = read_description(path)?;
    let binary = binary_path(path, &description)?;
    let archive = open_archive(path)?;
    let name = binary.to_string_lossy().replace('\\', "/");
    if archive.index_for_name(&name).is_none() {
        return Err(missing_binary(path, &binary, &archive));
    }
    Ok(description)
}

/// The model description of the FMU at `path`, read from the archive without unpacking it.
pub fn read_description(path: &Path) -> Result<ModelDescription, ImportError> {
    let mut archive = open_archive(path)?;
    let mut xml = String::new();
    std::io::Read::read_to_string(
        &mut archive
            .by_name("modelDescription.xml")
            .map_err(|source| ImportError::NotZip {
                fmu: path.to_owned(),
                source,
            })?,
        &mut xml,
    )
    .map_err(|e| ImportError::Invalid {
        fmu: path.to_owned(),
        what: format!("no readable modelDescription.xml ({e})"),
    })?;
    parse_description(path, &xml)
}

impl Fmu {
    /// Unpacks `path` into a private temporary folder, reads its modelDescription.xml and
    /// loads this machine's binary, `binaries/<platform>/<modelIdentifier>.<so|dll>`
    /// ([`Unpacked::new`] then [`Unpacked::load`]).
    pub fn load(path: &Path) -> Result<Fmu, ImportError> {
        Unpacked::new(path)?.load()
    }

    /// The `file:` URI of the unpacked resources folder.
    pub fn resource_uri(&self) -> String {
        let resources = self.dir.path().join("resources");
        url::Url::from_directory_path(&resources)
            .map(String::from)
            .unwrap_or_else(|_| format!("file://{}/", resources.display()))
    }

    /// The library's raw FMI entry points, for callers that must step outside [`Instance`]'s
    /// state machine: the misuse suite drives FMUs into forbidden calls through them.
    ///
    /// [`Instance`]: super::Instance
    pub fn functions(&self) -> &Functions {
        &self.functions
    }

    /// The model name, for messages.
    pub fn name(&self) -> &str {
        &self.description.model_name
    }
}

/// The binaries folder and library extension this master loads (FMI 2.0 section 2.1: linux64,
/// win64; `aarch64-linux` as fmpy and FMI 3.0 name it); `None` on a machine no FMU names.
pub const PLATFORM: Option<(&str, &str)> = if cfg!(all(target_os = "linux", target_arch = "x86_64"))
{
    Some(("linux64", "so"))
} else if cfg!(all(target_os = "windows", target_arch = "x86_64")) {
    Some(("win64", "dll"))
} else if cfg!(all(target_os = "linux", target_arch = "aarch64")) {
    Some(("aarch64-linux", "so"))
} else {
    None
};

/// An FMU unpacked into its private folder and its model description read, its library not
/// yet loaded: unpacking is file work that may run on any thread (several FMUs side by side),
/// loading runs the library's initializers, which some exporters (an embedded Python) only
/// allow one at a time.
pub struct Unpacked {
    path: std::path::PathBuf,
    description: ModelDescription,
    binary: std::path::PathBuf,
    dir: tempfile::TempDir,
}

impl Unpacked {
    /// Unpacks `path` into a private temporary folder, reads its modelDescription.xml and
    /// finds the binary for this machine ([`PLATFORM`]).
    pub fn new(path: &Path) -> Result<Unpacked, ImportError> {
        let fmu = path.to_owned();
        let invalid = |what: String| ImportError::Invalid {
            fmu: fmu.clone(),
            what,
        };
        let mut archive = open_archive(path)?;
        let dir = tempfile::Builder::new()
            .prefix("hevesim-fmu-")
            .tempdir()
            .map_err(|source| ImportError::Io {
                fmu: fmu.clone(),
                source,
            })?;
        extract_for_this_platform(&mut archive, dir.path()).map_err(|source| {
            ImportError::NotZip {
                fmu: fmu.clone(),
                source,
            }
        })?;
        let xml = std::fs::read_to_string(dir.path().join("modelDescription.xml"))
            .map_err(|e| invalid(format!("no readable modelDescription.xml ({e})")))?;
        let description = parse_description(path, &xml)?;
        let relative = binary_path(path, &description)?;
        let binary = dir.path().join(&relative);
        if !binary.is_file() {
            return Err(missing_binary(path, &relative, &archive));
        }
        Ok(Unpacked {
            path: fmu,
            description,
            binary,
            dir,
        })
    }

    /// Loads the library and resolves its FMI functions.
    pub fn load(self) -> Result<Fmu, ImportError> {
        let (fmu, binary) = (self.path, self.binary);
        let invalid = |what: String| ImportError::Invalid {
            fmu: fmu.clone(),
            what,
        };
        // SAFETY: loading runs the library's initializers; an FMU is trusted code by design.
        let library =
            unsafe { libloading::Library::new(&binary) }.map_err(|source| ImportError::Load {
                fmu: fmu.clone(),
                binary: binary.clone(),
                source,
            })?;
        let functions = unsafe { Functions::resolve(&library) }.map_err(invalid)?;
        Ok(Fmu {
            path: fmu,
            description: self.description,
            functions,
            _library: library,
            dir: self.dir,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    fn archive(dir: &Path, entries: &[&str]) -> PathBuf {
        let path = dir.join("test.fmu");
        let mut zip = zip::ZipWriter::new(std::fs::File::create(&path).unwrap());
        for name in entries {
            zip.start_file(*name, zip::write::SimpleFileOptions::default())
                .unwrap();
            zip.write_all(b"x").unwrap();
        }
        zip.finish().unwrap();
        path
    }

    #[test]
    fn only_this_platforms_binaries_are_unpacked_and_nothing_outside_the_folder() {
        let dir = tempfile::tempdir().unwrap();
        let (ours, _) = PLATFORM.unwrap();
        let fmu = archive(
            dir.path(),
            &[
                "modelDescription.xml",
                &format!("binaries/{ours}/m.so"),
                "binaries/darwin64/m.dylib",
                "binaries/win32/m.dll",
                "resources/table.csv",
            ],
        );
        let out = dir.path().join("out");
        extract_for_this_platform(&mut open_archive(&fmu).unwrap(), &out).unwrap();
        assert!(out.join("binaries").join(ours).join("m.so").is_file());
        assert!(out.join("resources/table.csv").is_file());
        assert!(!out.join("binaries/darwin64").exists() && !out.join("binaries/win32").exists());

        let evil = archive(dir.path(), &["../evil.txt"]);
        let e = extract_for_this_platform(&mut open_archive(&evil).unwrap(), &out).unwrap_err();
        assert!(e.to_string().contains("leads out"), "{e}");
        assert!(!dir.path().join("evil.txt").exists());
    }
}
