//! Embeds the FMUs that `cargo xtask fmus` packed into `target/fmu` (or the folder
//! `$HEVESIM_EMBED_FMUS` names): the six truck units and any other unit (the Li-ion pack), so
//! that an installed `hevesim` runs from any folder and `--fmu battery=li_ion` finds its unit.
//! Without the six the binary is built all the same and looks for FMUs at run time.

use std::fmt::Write as _;
use std::path::PathBuf;

/// The truck's units, which must all be there for any to be embedded.
const TRUCK: [&str; 6] = [
    "engine",
    "driveline",
    "vehicle",
    "motor",
    "battery",
    "controller",
];

/// The source folders whose code shapes a result beside the FMUs' (the master, its importer,
/// the DP, the tables, and the models the DP and in-process runs compile in).
const SOURCES: [&str; 11] = [
    "src",
    "cosim/src",
    "../dp/src",
    "../lookup/src",
    "../fmi-export/src",
    "../fmu-engine/src",
    "../fmu-driveline/src",
    "../fmu-vehicle/src",
    "../fmu-motor/src",
    "../fmu-battery/src",
    "../fmu-controller/src",
];

/// FNV-1a of `bytes` onto `id`.
fn fnv(id: u64, bytes: &[u8]) -> u64 {
    bytes
        .iter()
        .fold(id, |h, &b| (h ^ b as u64).wrapping_mul(0x100_0000_01b3))
}

/// Every file under `dir`, sorted.
fn files_under(dir: &std::path::Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut paths: Vec<PathBuf> = entries.filter_map(|e| Some(e.ok()?.path())).collect();
    paths.sort();
    for p in paths {
        if p.is_dir() {
            files_under(&p, out);
        } else {
            out.push(p);
        }
    }
}

/// `HEVESIM_SOURCE_ID`: FNV-1a over the names and bytes of [`SOURCES`], so a stored result
/// (a sweep's task) names the code that made it; two builds of one tree agree.
fn source_id(manifest: &std::path::Path) {
    let mut id: u64 = 0xcbf2_9ce4_8422_2325;
    for folder in SOURCES {
        let dir = manifest.join(folder);
        println!("cargo:rerun-if-changed={}", dir.display());
        let mut files = Vec::new();
        files_under(&dir, &mut files);
        for f in files {
            let name = f
                .strip_prefix(manifest)
                .unwrap_or(&f)
                .to_string_lossy()
                .into_owned();
            id = fnv(id, name.as_bytes());
            id = fnv(id, &std::fs::read(&f).unwrap_or_default());
        }
    }
    println!("cargo:rustc-env=HEVESIM_SOURCE_ID={id:016x}");
}

fn main() {
    println!("cargo:rerun-if-env-changed=HEVESIM_EMBED_FMUS");
    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets it"));
    source_id(&manifest);
    let dir = std::env::var_os("HEVESIM_EMBED_FMUS")
        .map(PathBuf::from)
        .unwrap_or_else(|| manifest.join("../target/fmu"));
    println!("cargo:rerun-if-changed={}", dir.display());
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .map(|entries| {
            entries
                .filter_map(|e| {
                    let path = e.ok()?.path();
                    let stem = path.file_stem()?.to_str()?.to_owned();
                    (path.extension()? == "fmu").then_some(stem)
                })
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    let files: Vec<PathBuf> = names.iter().map(|n| dir.join(format!("{n}.fmu"))).collect();
    let complete = TRUCK.iter().all(|t| names.iter().any(|n| n == t));
    let mut code = String::from(
        "/// The truck FMUs embedded at build time: (file name, bytes); empty when none were built.\n\
         pub const FMUS: &[(&str, &[u8])] = &[\n",
    );
    // FNV-1a over the files: names the folder they are unpacked to, so a new build never
    // reuses another build's FMUs.
    let mut id: u64 = 0xcbf2_9ce4_8422_2325;
    if complete {
        for (name, file) in names.iter().zip(&files) {
            println!("cargo:rerun-if-changed={}", file.display());
            let bytes = std::fs::read(file).expect("a readable FMU");
            id = fnv(id, &bytes);
            let path = file.canonicalize().expect("an FMU path");
            writeln!(code, "    (\"{name}.fmu\", include_bytes!({:?})),", path).unwrap();
        }
    } else {
        println!(
            "cargo:warning=no FMUs in {} to embed: this hevesim will need --fmu-dir or $HEVESIM_FMU_DIR (run `cargo xtask fmus` first to embed them)",
            dir.display()
        );
    }
    code.push_str("];\n");
    writeln!(
        code,
        "/// Identifies the embedded FMUs.\npub const ID: u64 = {id:#x};"
    )
    .unwrap();
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets it")).join("embedded.rs");
    std::fs::write(out, code).expect("OUT_DIR is writable");
}
