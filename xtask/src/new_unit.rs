//! `cargo xtask new-unit NAME`: a new unit crate in the house style, ready to build into an FMU.
//!
//! It writes `fmu-NAME/` from `xtask/templates/unit/` (model.rs the physics with a unit test,
//! fmu.rs the variables declared once, lib.rs exporting it) and adds the crate to the
//! workspace's dependencies and to xtask's, from which the packager and every FMU suite find
//! it. The template is a first-order lag: it builds into an FMU that passes the suites as it
//! is, and is there to be replaced by the unit's physics.

use anyhow::{bail, Context, Result};
use std::path::Path;

/// The template's files: (path in the crate, contents).
const TEMPLATE: &[(&str, &str)] = &[
    (
        "Cargo.toml",
        include_str!("../templates/unit/Cargo.toml.template"),
    ),
    ("src/lib.rs", include_str!("../templates/unit/src/lib.rs")),
    (
        "src/model.rs",
        include_str!("../templates/unit/src/model.rs"),
    ),
    ("src/fmu.rs", include_str!("../templates/unit/src/fmu.rs")),
];

/// The names a unit goes by, from its NAME (`li_ion`): package `fmu-li-ion`, FMU file
/// `li_ion.fmu`, model identifier `hevesim_li_ion`, types `LiIon` and `LiIonFmu`.
struct Names {
    name: String,
    package: String,
    identifier: String,
    camel: String,
}

impl Names {
    fn new(name: &str) -> Result<Names> {
        let valid = name.starts_with(|c: char| c.is_ascii_lowercase())
            && name
                .chars()
                .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
            && !name.ends_with('_')
            && !name.contains("__");
        if !valid {
            bail!(
                "\"{name}\" is not a unit name: lowercase letters, digits and single underscores, starting with a letter (e.g. li_ion)"
            );
        }
        let camel = name
            .split('_')
            .map(|w| {
                let mut c = w.chars();
                c.next()
                    .map(|f| f.to_ascii_uppercase().to_string() + c.as_str())
                    .unwrap_or_default()
            })
            .collect();
        Ok(Names {
            name: name.to_owned(),
            package: format!("fmu-{}", name.replace('_', "-")),
            identifier: format!("hevesim_{name}"),
            camel,
        })
    }

    fn fill(&self, text: &str, description: &str) -> String {
        text.replace("{{package}}", &self.package)
            .replace("{{identifier}}", &self.identifier)
            .replace("{{description}}", description)
            .replace("{{Name}}", &self.camel)
            .replace("{{name}}", &self.name)
    }
}

/// Writes the unit crate `NAME` into the workspace at `root`, with `description`.
pub fn new_unit(root: &Path, name: &str, description: &str) -> Result<()> {
    let names = Names::new(name)?;
    if description.contains(['"', '\\', '\n']) {
        bail!("--description: no quotes, backslashes or line breaks (it goes into Rust strings and XML)");
    }
    let dir = root.join(&names.package);
    if dir.exists() {
        bail!("{} exists already: choose another name", dir.display());
    }
    let workspace = root.join("Cargo.toml");
    let xtask = root.join("xtask").join("Cargo.toml");
    let mut workspace_doc = read_toml(&workspace)?;
    let mut xtask_doc = read_toml(&xtask)?;
    let mut dependency = toml_edit::InlineTable::new();
    dependency.insert("path", names.package.as_str().into());
    workspace_doc["workspace"]["dependencies"][&names.package] = toml_edit::value(dependency);
    let mut inherited = toml_edit::InlineTable::new();
    inherited.insert("workspace", true.into());
    xtask_doc["dependencies"][&names.package] = toml_edit::value(inherited);
    for (path, text) in TEMPLATE {
        let file = dir.join(path);
        if let Some(parent) = file.parent() {
            std::fs::create_dir_all(parent)
                .with_context(|| format!("cannot create {}", parent.display()))?;
        }
        std::fs::write(&file, names.fill(text, description))
            .with_context(|| format!("cannot write {}", file.display()))?;
    }
    std::fs::write(&workspace, workspace_doc.to_string())
        .with_context(|| format!("cannot write {}", workspace.display()))?;
    std::fs::write(&xtask, xtask_doc.to_string())
        .with_context(|| format!("cannot write {}", xtask.display()))?;
    // The template is written for any name; rustfmt lays it out for this one.
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let formatted = std::process::Command::new(cargo)
        .current_dir(root)
        .args(["fmt", "-p", &names.package])
        .status();
    if !formatted.is_ok_and(|s| s.success()) {
        eprintln!(
            "warning: `cargo fmt -p {}` failed: the crate is written, not formatted",
            names.package
        );
    }
    println!(
        "{}: the unit {} ({}, model identifier {}); `cargo xtask fmus` packs it as {}.fmu",
        dir.display(),
        names.camel,
        names.package,
        names.identifier,
        names.name
    );
    Ok(())
}

fn read_toml(path: &Path) -> Result<toml_edit::DocumentMut> {
    std::fs::read_to_string(path)
        .with_context(|| format!("cannot read {}", path.display()))?
        .parse()
        .with_context(|| format!("{} is not TOML", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_name_gives_the_unit_its_names() {
        let n = Names::new("li_ion").unwrap();
        assert_eq!(
            (n.package.as_str(), n.identifier.as_str(), n.camel.as_str()),
            ("fmu-li-ion", "hevesim_li_ion", "LiIon")
        );
        for bad in ["LiIon", "li-ion", "1pack", "pack_", "li__ion", ""] {
            assert!(Names::new(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn the_template_leaves_no_placeholder() {
        let n = Names::new("lag").unwrap();
        for (path, text) in TEMPLATE {
            let filled = n.fill(text, "A lag");
            assert!(!filled.contains("{{"), "{path}: {filled}");
        }
    }

    #[test]
    fn every_unit_crate_of_the_workspace_is_packed() {
        let root = crate::workspace_root();
        let packed: Vec<String> = crate::crates()
            .iter()
            .map(|c| c.package.to_owned())
            .collect();
        for entry in std::fs::read_dir(&root).unwrap() {
            let dir = entry.unwrap().path();
            let name = dir.file_name().unwrap().to_string_lossy().into_owned();
            if name.starts_with("fmu-") && dir.join("Cargo.toml").is_file() {
                assert!(
                    packed.contains(&name),
                    "{name} is a unit crate xtask does not pack: add `{name}.workspace = true` to xtask's [dependencies]"
                );
            }
        }
        assert!(packed.len() >= 6, "{packed:?}");
    }
}
