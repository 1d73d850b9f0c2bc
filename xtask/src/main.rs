//! Project tasks. `cargo xtask fmus` builds every FMU crate's cdylib with its FMI exports on,
//! and packs each into `target/fmu/<name>.fmu`: modelDescription.xml (generated from the
//! crate's variable declaration), binaries/linux64/<modelIdentifier>.so, and resources/ with
//! the data tables, their provenance (SOURCES.md) and the ADVISOR licence notice.
//! `cargo xtask dist` writes the release folder for other machines (linux64 and win64; see
//! dist.rs).

mod dist;
mod documentation;
mod new_unit;
mod package;

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};
use std::path::{Path, PathBuf};
use std::process::Command;

#[derive(Parser)]
#[command(about = "hevesim project tasks")]
struct Cli {
    #[command(subcommand)]
    task: Task,
}

#[derive(Subcommand)]
enum Task {
    /// Build and pack every FMU into target/fmu/ (or --out).
    Fmus {
        /// Output folder for the .fmu files.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Link the linux64 binaries against this glibc (e.g. 2.17, as manylinux2014), so they
        /// load on older systems; needs cargo-zigbuild (`pip install cargo-zigbuild`). Default:
        /// the building machine's glibc.
        #[arg(long)]
        glibc: Option<String>,
        /// Binaries built elsewhere for another platform, as PLATFORM=FOLDER (win64, darwin64,
        /// linux32, …) with one <modelIdentifier>.dll/.dylib/.so per FMU in the folder (repeatable).
        #[arg(long = "binaries", value_name = "PLATFORM=FOLDER")]
        binaries: Vec<String>,
        /// Only these units (their FMU file names without .fmu, e.g. battery), comma-separated.
        #[arg(long, value_delimiter = ',')]
        only: Vec<String>,
    },
    /// The main job: pack the FMUs, then run `hevesim table1` (the paper's Table 1).
    Table1 {
        /// Arguments passed on to `hevesim table1`.
        #[arg(trailing_var_arg = true)]
        args: Vec<String>,
    },
    /// The release folder (default target/dist): FMUs with linux64 (glibc 2.17) and win64
    /// binaries, `hevesim` for both with them embedded, the trucks as .ssp, SHA256SUMS and a
    /// README.txt. Cross-builds win64 with Debian's rustc-web, rust-web-src and mingw-w64.
    Dist {
        /// Output folder.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// A new unit crate, fmu-NAME, in the house style (model.rs the physics with a unit test,
    /// fmu.rs its variables, lib.rs its export), added to the workspace and to what `fmus`
    /// packs: it builds into NAME.fmu as it is (a first-order lag, to be replaced by your
    /// physics). docs/new-unit.md walks through it.
    NewUnit {
        /// The unit's name: lowercase letters, digits and underscores (e.g. li_ion).
        name: String,
        /// What the unit is, for its crate, documentation and model description.
        #[arg(long, default_value = "A unit made with cargo xtask new-unit")]
        description: String,
    },
    /// Pack the FMUs, then run `hevesim bench`, which writes BENCHMARKS.md.
    Bench {
        /// Also build this commit (a git revision) in target/baseline/REV and measure it beside
        /// this build, for a speed issue's "× faster" targets.
        #[arg(long)]
        baseline: Option<String>,
        /// Arguments passed on to `hevesim bench`.
        #[arg(trailing_var_arg = true)]
        args: Vec<String>,
    },
}

/// Packs the FMUs, then runs `hevesim <command> --fmu-dir target/fmu <args>` in release.
fn hevesim(command: &str, args: &[String]) -> Result<()> {
    let dir = pack_all(None, None, &[])?;
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let status = Command::new(cargo)
        .current_dir(workspace_root())
        .args(["run", "--quiet", "--release", "-p", "master", "--", command])
        .arg("--fmu-dir")
        .arg(&dir)
        .args(args)
        .status()
        .context("cannot run cargo")?;
    if !status.success() {
        bail!("hevesim {command} failed ({status})");
    }
    Ok(())
}

/// A checkout of `rev` in target/baseline/REV (a git worktree) with its master built in
/// release and its FMUs packed, as `hevesim bench --baseline` wants it; reused when there.
fn baseline_build(rev: &str) -> Result<PathBuf> {
    let root = workspace_root();
    let dir = target_dir(&root).join("baseline").join(rev);
    let run = |what: &str, cmd: &mut Command| -> Result<()> {
        let status = cmd.status().with_context(|| format!("cannot run {what}"))?;
        if !status.success() {
            bail!("{what} failed ({status})");
        }
        Ok(())
    };
    if !dir.join("Cargo.toml").is_file() {
        run(
            "git worktree add",
            Command::new("git")
                .current_dir(&root)
                .args(["worktree", "add", "--detach"])
                .arg(&dir)
                .arg(rev),
        )?;
    }
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    for args in [
        &["build", "--release", "-p", "master"][..],
        &["xtask", "fmus"],
    ] {
        run(
            &format!("cargo {} (baseline {rev})", args.join(" ")),
            Command::new(&cargo)
                .current_dir(&dir)
                .env_remove("CARGO_TARGET_DIR")
                .args(args),
        )?;
    }
    Ok(dir)
}

/// One FMU crate: its package name, .fmu file name, identifier and model description.
pub struct FmuCrate {
    pub package: &'static str,
    pub file_stem: &'static str,
    pub info: fmi_export::ModelInfo,
    pub model_description: fn() -> Result<String, String>,
}

mod units {
    include!(concat!(env!("OUT_DIR"), "/units.rs"));
}
use units::crates;

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives in the workspace")
        .to_owned()
}

fn target_dir(root: &Path) -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target"))
}

/// Builds each FMU crate's cdylib with its exports on, one cargo call per crate: an FMU crate
/// may use another's model as a library, and that library must then be linked without exports.
/// Builds every FMU's library, natively or with cargo-zigbuild against `glibc`; returns the
/// folder the libraries are in.
fn build(root: &Path, fmus: &[FmuCrate], glibc: Option<&str>) -> Result<PathBuf> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let target = target_dir(root);
    for f in fmus {
        let mut command = Command::new(&cargo);
        command.current_dir(root);
        match glibc {
            Some(version) => command.args([
                "zigbuild",
                "--target",
                &format!("x86_64-unknown-linux-gnu.{version}"),
            ]),
            None => command.arg("build"),
        };
        let status = command
            .args(["--release", "--lib", "-p", f.package, "--features"])
            .arg(format!("{}/fmi-export", f.package))
            .status()
            .context("cannot run cargo")?;
        if !status.success() {
            let hint = if glibc.is_some() {
                " (is cargo-zigbuild installed and on PATH? pip install cargo-zigbuild)"
            } else {
                ""
            };
            bail!("building {} failed ({status}){hint}", f.package);
        }
    }
    Ok(match glibc {
        Some(_) => target.join("x86_64-unknown-linux-gnu").join("release"),
        None => target.join("release"),
    })
}

/// The `--binaries PLATFORM=FOLDER` arguments, checked: each platform and its folder.
fn extra_binaries(args: &[String]) -> Result<Vec<(String, PathBuf)>> {
    args.iter()
        .map(|a| {
            let (platform, folder) = a
                .split_once('=')
                .with_context(|| format!("--binaries \"{a}\" is not PLATFORM=FOLDER"))?;
            let folder = PathBuf::from(folder);
            if !folder.is_dir() {
                bail!(
                    "--binaries {platform}: {} is not a folder",
                    folder.display()
                );
            }
            Ok((platform.to_owned(), folder))
        })
        .collect()
}

/// The library for `id` in a `--binaries` folder: `<id>.dll`, `.dylib` or `.so`.
fn library_in(platform: &str, folder: &Path, id: &str) -> Result<PathBuf> {
    ["dll", "dylib", "so"]
        .iter()
        .map(|ext| folder.join(format!("{id}.{ext}")))
        .find(|p| p.is_file())
        .with_context(|| {
            format!(
                "--binaries {platform}: {} has no {id}.dll, {id}.dylib or {id}.so",
                folder.display()
            )
        })
}

/// Builds and packs every FMU into `out` (default target/fmu).
fn pack_all(out: Option<PathBuf>, glibc: Option<&str>, binaries: &[String]) -> Result<PathBuf> {
    pack(out, glibc, binaries, &[])
}

/// Builds and packs the units named in `only` (every unit if empty) into `out`.
fn pack(
    out: Option<PathBuf>,
    glibc: Option<&str>,
    binaries: &[String],
    only: &[String],
) -> Result<PathBuf> {
    if !(cfg!(target_os = "linux") && cfg!(target_arch = "x86_64")) {
        bail!("packaging supports linux64 binaries only");
    }
    let root = workspace_root();
    let target = target_dir(&root);
    let out = out.unwrap_or_else(|| target.join("fmu"));
    let mut fmus = crates();
    if let Some(unknown) = only
        .iter()
        .find(|o| !fmus.iter().any(|f| f.file_stem == *o))
    {
        let known: Vec<&str> = fmus.iter().map(|f| f.file_stem).collect();
        bail!(
            "--only {unknown}: no such unit (the units are {})",
            known.join(", ")
        );
    }
    fmus.retain(|f| only.is_empty() || only.iter().any(|o| o == f.file_stem));
    let extra = extra_binaries(binaries)?;
    let built = build(&root, &fmus, glibc)?;
    std::fs::create_dir_all(&out).with_context(|| format!("cannot create {}", out.display()))?;
    for f in &fmus {
        let library = built.join(format!("lib{}.so", f.package.replace('-', "_")));
        let mut binaries = vec![("linux64".to_owned(), library)];
        for (platform, folder) in &extra {
            let file = library_in(platform, folder, f.info.model_identifier)?;
            binaries.push((platform.clone(), file));
        }
        let path = out.join(format!("{}.fmu", f.file_stem));
        package::write_fmu(&path, f, &binaries, &root.join("data"))?;
        println!("{}", path.display());
    }
    Ok(out)
}

fn main() -> Result<()> {
    let cli = Cli::parse();
    match cli.task {
        Task::Fmus {
            out,
            glibc,
            binaries,
            only,
        } => pack(out, glibc.as_deref(), &binaries, &only).map(|_| ()),
        Task::Dist { out } => dist::dist(out, &crates()).map(|_| ()),
        Task::Table1 { args } => hevesim("table1", &args),
        Task::Bench { baseline, args } => {
            let mut args = args;
            if let Some(rev) = baseline {
                args.push("--baseline".into());
                args.push(baseline_build(&rev)?.display().to_string());
            }
            hevesim("bench", &args)
        }
        Task::NewUnit { name, description } => {
            new_unit::new_unit(&workspace_root(), &name, &description)
        }
    }
}
