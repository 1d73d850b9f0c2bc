//! Unpacking and loading an FMU.

use super::binary::Functions;
use model_description::ModelDescription;
use std::path::{Path, PathBuf};

/// Why an FMU could not be imported; every variant names the FMU.
#[derive(Debug, thiserror::Error)]
pub enum ImportError {
    #[error("{fmu}: cannot read the file: {source}")]
    Io {
        fmu: PathBuf,
        source: std::io::Error,
    },
    #[error("{fmu}: not an FMU (not a zip archive): {source}")]
    NotZip {
        fmu: PathBuf,
        source: zip::result::ZipError,
    },
    #[error("{fmu}: {what}")]
    Invalid { fmu: PathBuf, what: String },
    #[error("{fmu}: {source}")]
    Description {
        fmu: PathBuf,
        source: model_description::Error,
    },
    #[error("{fmu}: cannot load {binary}: {source}")]
    Load {
        fmu: PathBuf,
        binary: PathBuf,
        source: libloading::Error,
    },
}

/// An unpacked, loaded FMU: its description, its functions and its private folder.
pub struct Fmu {
    pub path: PathBuf,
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

/// The model description in `xml`, read from the FMU at `path`.
fn parse_description(path: &Path, xml: &str) -> Result<ModelDescription, ImportError> {
    ModelDescription::from_xml(xml).map_err(|source| ImportError::Description {
        fmu: path.to_owned(),
        source,
    })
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
        archive
            .extract(dir.path())
            .map_err(|source| ImportError::NotZip {
                fmu: fmu.clone(),
                source,
            })?;
        let xml = std::fs::read_to_string(dir.path().join("modelDescription.xml"))
            .map_err(|e| invalid(format!("no readable modelDescription.xml ({e})")))?;
        let description = parse_description(path, &xml)?;
        let identifier = description
            .co_simulation_identifier()
            .ok_or_else(|| invalid("the FMU has no Co-Simulation interface".into()))?
            .to_owned();
        let (platform, extension) = PLATFORM.ok_or_else(|| {
            invalid(format!(
                "this master runs on {}-{}, for which FMI 2.0 names no binaries folder it loads",
                std::env::consts::OS,
                std::env::consts::ARCH
            ))
        })?;
        let binary = dir
            .path()
            .join("binaries")
            .join(platform)
            .join(format!("{identifier}.{extension}"));
        if !binary.is_file() {
            let has: Vec<String> = std::fs::read_dir(dir.path().join("binaries"))
                .map(|entries| {
                    entries
                        .filter_map(|e| e.ok())
                        .map(|e| e.file_name().to_string_lossy().into_owned())
                        .collect()
                })
                .unwrap_or_default();
            let has = if has.is_empty() {
                "no binaries at all".to_owned()
            } else {
                format!("binaries for {}", has.join(", "))
            };
            return Err(invalid(format!(
                "no binary binaries/{platform}/{identifier}.{extension} for this machine (it has {has})"
            )));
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
