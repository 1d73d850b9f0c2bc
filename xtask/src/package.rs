//! Writes one .fmu archive.

use crate::FmuCrate;
use anyhow::{anyhow, Context, Result};
use std::io::Write;
use std::path::{Path, PathBuf};
use zip::write::SimpleFileOptions;

/// Provenance and licence files every FMU's resources carry beside its data tables.
const NOTICES: &[&str] = &["SOURCES.md", "ADVISOR-LICENSE.txt"];

/// The licence texts in `documentation/licenses/`: ours (repository root) and the data's.
const LICENSES: &[(&str, &str)] = &[
    ("LICENSE-MIT", "LICENSE-MIT"),
    ("LICENSE-APACHE", "LICENSE-APACHE"),
    ("data/ADVISOR-LICENSE.txt", "ADVISOR-LICENSE.txt"),
];

/// Packs the model description, each platform's library (`binaries`: the FMI platform folder
/// and the library file, packed as `binaries/<platform>/<modelIdentifier>.<extension>`), the
/// data files, the licences and the documentation into `path`. Entries carry a fixed timestamp
/// so the same inputs give the same archive.
pub fn write_fmu(
    path: &Path,
    fmu: &FmuCrate,
    binaries: &[(String, PathBuf)],
    data: &Path,
) -> Result<()> {
    let xml = (fmu.model_description)().map_err(|e| anyhow!("{}: {e}", fmu.package))?;
    let file =
        std::fs::File::create(path).with_context(|| format!("cannot create {}", path.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let deflated =
        SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    // Libraries are stored, not deflated: every load unpacks them, and inflating a 1.3 MB
    // library took 3.7 of the 4.8 ms an FMU took to load (a copy takes 1.1 ms), for 0.8 MB
    // more on disk per FMU.
    let stored = SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
    let mut add = |name: String, bytes: &[u8]| -> Result<()> {
        let binary = name.starts_with("binaries/");
        zip.start_file(name.as_str(), if binary { stored } else { deflated })?;
        zip.write_all(bytes)?;
        Ok(())
    };
    add("modelDescription.xml".into(), xml.as_bytes())?;
    for (platform, library) in binaries {
        let extension = library
            .extension()
            .and_then(|e| e.to_str())
            .with_context(|| format!("{}: a library without extension", library.display()))?;
        let bytes =
            std::fs::read(library).with_context(|| format!("cannot read {}", library.display()))?;
        let id = fmu.info.model_identifier;
        add(format!("binaries/{platform}/{id}.{extension}"), &bytes)?;
    }
    for name in fmu.info.resources.iter().chain(NOTICES) {
        let file = data.join(name);
        let bytes =
            std::fs::read(&file).with_context(|| format!("cannot read {}", file.display()))?;
        add(format!("resources/{name}"), &bytes)?;
    }
    let root = data.parent().unwrap_or(Path::new("."));
    for (source, name) in LICENSES {
        let file = root.join(source);
        let bytes =
            std::fs::read(&file).with_context(|| format!("cannot read {}", file.display()))?;
        add(format!("documentation/licenses/{name}"), &bytes)?;
    }
    let md = model_description::ModelDescription::from_xml(&xml)
        .map_err(|e| anyhow!("{}: its own model description: {e}", fmu.package))?;
    add(
        "documentation/index.html".into(),
        crate::documentation::index_html(&md).as_bytes(),
    )?;
    zip.finish()?;
    Ok(())
}
