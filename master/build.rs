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

fn main() {
    println!("cargo:rerun-if-env-changed=HEVESIM_EMBED_FMUS");
    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets it"));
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
            for b in bytes {
                id = (id ^ b as u64).wrapping_mul(0x100_0000_01b3);
            }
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
