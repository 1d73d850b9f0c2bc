//! `cargo xtask dist`: the release folder for machines other than the one that builds. Each
//! FMU carries binaries for linux64 (linked against glibc 2.17, as manylinux2014) and win64
//! (Windows 10 and later), with one model description; `hevesim` is built for both with these
//! FMUs embedded; the two trucks are packed as .ssp; the Python package is a manylinux2014
//! wheel; SHA256SUMS and README.txt say what is what.
//!
//! win64 is cross-built here with Debian's Rust (rustc-web, whose rust-web-src package holds the
//! standard library's source: `-Zbuild-std` compiles it for the target, since no prebuilt
//! Windows standard library can be fetched) and the mingw-w64 linker. Every DLL is read back:
//! it must export exactly the 34 FMI 2.0 functions (the master: none needed) and import only
//! DLLs that every Windows 10 has, never a mingw runtime (libgcc_s_seh-1.dll,
//! libwinpthread-1.dll) a user's machine lacks.

use crate::{target_dir, workspace_root, FmuCrate};
use anyhow::{bail, Context, Result};
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The glibc the linux64 binaries link against (manylinux2014's floor).
pub const GLIBC: &str = "2.17";

/// DLLs a win64 binary may import: Windows system libraries present on every Windows 10 and
/// later (bcryptprimitives.dll since Windows 8; Rust's standard library draws random numbers
/// from it). Compared without case, as Windows does.
const WINDOWS_SYSTEM_DLLS: &[&str] = &[
    "kernel32.dll",
    "ntdll.dll",
    "msvcrt.dll",
    "userenv.dll",
    "ws2_32.dll",
    "advapi32.dll",
    "bcryptprimitives.dll",
    "api-ms-win-core-synch-l1-2-0.dll",
];

/// What cross-builds win64: Debian's Rust and the mingw-w64 linker, named so a missing package
/// is named in the error.
struct WindowsToolchain {
    cargo: PathBuf,
    rustc: PathBuf,
}

impl WindowsToolchain {
    const LINKER: &'static str = "x86_64-w64-mingw32-gcc";
    const TRIPLE: &'static str = "x86_64-pc-windows-gnu";

    /// Finds the toolchain (`$HEVESIM_CROSS_CARGO`/`$HEVESIM_CROSS_RUSTC`, default Debian's
    /// /usr/bin/cargo and /usr/bin/rustc), or says which packages to install.
    fn find() -> Result<WindowsToolchain> {
        let path = |var: &str, default: &str| {
            std::env::var_os(var)
                .map(PathBuf::from)
                .unwrap_or_else(|| PathBuf::from(default))
        };
        let toolchain = WindowsToolchain {
            cargo: path("HEVESIM_CROSS_CARGO", "/usr/bin/cargo"),
            rustc: path("HEVESIM_CROSS_RUSTC", "/usr/bin/rustc"),
        };
        let install = "install Debian's rustc-web, cargo-web, rust-web-src and \
                       gcc-mingw-w64-x86-64 (apt-get install rustc-web cargo-web rust-web-src \
                       gcc-mingw-w64-x86-64), or name another toolchain with \
                       $HEVESIM_CROSS_CARGO and $HEVESIM_CROSS_RUSTC";
        let sysroot = Command::new(&toolchain.rustc)
            .args(["--print", "sysroot"])
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| PathBuf::from(String::from_utf8_lossy(&o.stdout).trim()))
            .with_context(|| {
                format!(
                    "win64: no rustc at {}: {install}",
                    toolchain.rustc.display()
                )
            })?;
        let source = sysroot.join("lib/rustlib/src/rust/library/Cargo.lock");
        if !source.is_file() {
            bail!(
                "win64: {} has no standard library source ({} is missing) to build for {}: {install}",
                toolchain.rustc.display(),
                source.display(),
                Self::TRIPLE
            );
        }
        if !toolchain.cargo.is_file() {
            bail!(
                "win64: no cargo at {}: {install}",
                toolchain.cargo.display()
            );
        }
        let linker = Command::new(Self::LINKER).arg("--version").output();
        if !linker.is_ok_and(|o| o.status.success()) {
            bail!("win64: no {} on PATH: {install}", Self::LINKER);
        }
        Ok(toolchain)
    }

    /// `cargo build --release --target x86_64-pc-windows-gnu -Zbuild-std` with `args`, in
    /// target/cross (its own folder: another rustc's artifacts must not mix with the native
    /// ones); returns the folder the binaries land in.
    fn build(&self, root: &Path, args: &[&str], env: &[(&str, &Path)]) -> Result<PathBuf> {
        let target = target_dir(root).join("cross");
        let mut command = Command::new(&self.cargo);
        command
            .current_dir(root)
            .env("RUSTC", &self.rustc)
            // -Zbuild-std is unstable; Debian's stable rustc takes it with this switch.
            .env("RUSTC_BOOTSTRAP", "1")
            .env("CARGO_TARGET_DIR", &target)
            .env("CARGO_TARGET_X86_64_PC_WINDOWS_GNU_LINKER", Self::LINKER)
            // No symbol table in the DLLs: Windows resolves FMI calls through the export table
            // and unwinds through .pdata; the symbols were a third of each DLL (3.6 to 2.4 MB).
            .env("CARGO_PROFILE_RELEASE_STRIP", "symbols")
            .args([
                "build",
                "--release",
                "--target",
                Self::TRIPLE,
                "-Zbuild-std",
            ])
            .args(args);
        for (k, v) in env {
            command.env(k, v);
        }
        let status = command.status().context("cannot run cargo")?;
        if !status.success() {
            bail!("win64: cargo build {} failed ({status})", args.join(" "));
        }
        Ok(target.join(Self::TRIPLE).join("release"))
    }
}

/// A win64 binary's exports and imported DLLs, read from its PE headers.
fn pe_exports_and_imports(file: &Path) -> Result<(Vec<String>, Vec<String>)> {
    use object::read::pe::PeFile64;
    use object::Object;
    let bytes = std::fs::read(file).with_context(|| format!("cannot read {}", file.display()))?;
    let pe = PeFile64::parse(&*bytes)
        .with_context(|| format!("{} is not a 64-bit PE file", file.display()))?;
    let exports = pe
        .exports()
        .with_context(|| format!("{}: unreadable export table", file.display()))?
        .iter()
        .map(|e| String::from_utf8_lossy(e.name()).into_owned())
        .collect();
    let mut imports: Vec<String> = pe
        .imports()
        .with_context(|| format!("{}: unreadable import table", file.display()))?
        .iter()
        .map(|i| String::from_utf8_lossy(i.library()).into_owned())
        .collect();
    imports.sort_by_key(|l| l.to_lowercase());
    imports.dedup_by_key(|l| l.to_lowercase());
    Ok((exports, imports))
}

/// Refuses a win64 binary that imports a DLL outside [`WINDOWS_SYSTEM_DLLS`], or, for an FMU
/// (`fmu`), exports anything but exactly the FMI 2.0 functions.
pub fn check_windows_binary(file: &Path, fmu: bool) -> Result<()> {
    let (mut exports, imports) = pe_exports_and_imports(file)?;
    let foreign: Vec<&String> = imports
        .iter()
        .filter(|l| !WINDOWS_SYSTEM_DLLS.contains(&l.to_lowercase().as_str()))
        .collect();
    if !foreign.is_empty() {
        bail!(
            "win64: {} imports {:?}, which a Windows machine need not have (allowed: {})",
            file.display(),
            foreign,
            WINDOWS_SYSTEM_DLLS.join(", ")
        );
    }
    if fmu {
        let mut fmi: Vec<String> = fmi_export::abi::FUNCTION_NAMES
            .iter()
            .map(|s| s.to_string())
            .collect();
        fmi.sort();
        exports.sort();
        if exports != fmi {
            let extra: Vec<&String> = exports.iter().filter(|e| !fmi.contains(e)).collect();
            let missing: Vec<&String> = fmi.iter().filter(|e| !exports.contains(e)).collect();
            bail!(
                "win64: {} does not export exactly the 34 FMI 2.0 functions (extra {extra:?}, missing {missing:?})",
                file.display()
            );
        }
    }
    Ok(())
}

/// Builds the release folder `out` (default target/dist).
pub fn dist(out: Option<PathBuf>, fmus: &[FmuCrate]) -> Result<PathBuf> {
    let root = workspace_root();
    let target = target_dir(&root);
    let out = out.unwrap_or_else(|| target.join("dist"));
    // Every toolchain is found before anything is built, and every platform built before
    // anything is written: a failed platform leaves no FMU that claims it.
    let windows = WindowsToolchain::find()?;
    let linux = crate::build(&root, fmus, Some(GLIBC)).context("linux64")?;
    let mut binaries = Vec::new();
    for f in fmus {
        let features = format!("{}/fmi-export", f.package);
        let dir = windows.build(
            &root,
            &["--lib", "-p", f.package, "--features", &features],
            &[],
        )?;
        let stem = f.package.replace('-', "_");
        let dll = dir.join(format!("{stem}.dll"));
        check_windows_binary(&dll, true)?;
        binaries.push(vec![
            ("linux64".to_owned(), linux.join(format!("lib{stem}.so"))),
            ("win64".to_owned(), dll),
        ]);
    }
    let fmu_dir = out.join("fmu");
    std::fs::create_dir_all(&fmu_dir)
        .with_context(|| format!("cannot create {}", fmu_dir.display()))?;
    for (f, binaries) in fmus.iter().zip(&binaries) {
        let path = fmu_dir.join(format!("{}.fmu", f.file_stem));
        crate::package::write_fmu(&path, f, binaries, &root.join("data"))?;
        println!("{}", path.display());
    }
    // The two masters and the wheel need the packed FMUs, and nothing else of each other: the
    // win64 build (its own folder) runs beside the two linux64 ones (which share theirs), so
    // that one's serial stretches (build scripts, the master crate, linking) fill the other's
    // idle core.
    let (windows_master, linux_master) = std::thread::scope(|scope| {
        let windows_master = scope.spawn(|| -> Result<PathBuf> {
            let embed: &[(&str, &Path)] = &[("HEVESIM_EMBED_FMUS", &fmu_dir)];
            let master = ["-p", "master", "--bin", "hevesim"];
            let exe = windows.build(&root, &master, embed)?.join("hevesim.exe");
            check_windows_binary(&exe, false)?;
            Ok(exe)
        });
        let linux_master = zigbuild_master(&root, &fmu_dir)
            .and_then(|exe| python_wheel(&root, &fmu_dir, &out.join("python")).map(|()| exe));
        let windows_master = windows_master
            .join()
            .unwrap_or_else(|_| Err(anyhow::anyhow!("win64: the build thread panicked")));
        (windows_master, linux_master)
    });
    let (windows_master, linux_master) = (windows_master?, linux_master?);
    let linux_exe = out.join("linux64").join("hevesim");
    let windows_exe = out.join("win64").join("hevesim.exe");
    for (from, to) in [(&linux_master, &linux_exe), (&windows_master, &windows_exe)] {
        std::fs::create_dir_all(to.parent().expect("a folder"))?;
        std::fs::copy(from, to)
            .with_context(|| format!("cannot copy {} to {}", from.display(), to.display()))?;
        println!("{}", to.display());
    }
    for truck in ["hybrid", "conventional"] {
        let ssp = out.join(format!("truck_{truck}.ssp"));
        let status = Command::new(&linux_exe)
            .args(["pack-ssp", "--truck", truck])
            .arg(&ssp)
            .status()
            .with_context(|| format!("cannot run {}", linux_exe.display()))?;
        if !status.success() {
            bail!(
                "{} pack-ssp --truck {truck} failed ({status})",
                linux_exe.display()
            );
        }
    }
    std::fs::write(out.join("README.txt"), README)?;
    write_checksums(&out)?;
    Ok(out)
}

/// `hevesim` for linux64 against glibc 2.17 with the release FMUs embedded.
fn zigbuild_master(root: &Path, fmu_dir: &Path) -> Result<PathBuf> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let triple = "x86_64-unknown-linux-gnu";
    let status = Command::new(cargo)
        .current_dir(root)
        .env("HEVESIM_EMBED_FMUS", fmu_dir)
        .args(["zigbuild", "--release", "-p", "master", "--bin", "hevesim"])
        .arg("--target")
        .arg(format!("{triple}.{GLIBC}"))
        .status()
        .context("cannot run cargo")?;
    if !status.success() {
        bail!("linux64: building hevesim failed ({status}) (is cargo-zigbuild on PATH? pip install cargo-zigbuild)");
    }
    Ok(target_dir(root)
        .join(triple)
        .join("release")
        .join("hevesim"))
}

/// The Python package as a manylinux2014 wheel (glibc 2.17, built by maturin with zig), the
/// release FMUs embedded: `pip install` on a machine without Rust.
fn python_wheel(root: &Path, fmu_dir: &Path, out: &Path) -> Result<()> {
    if out.is_dir() {
        std::fs::remove_dir_all(out).with_context(|| format!("cannot empty {}", out.display()))?;
    }
    let status = Command::new("maturin")
        .current_dir(root)
        // The folder the source build (pip install ./python) uses: the python/ workspace has
        // its own lockfile, and its artifacts must not mix with the main workspace's.
        .env("CARGO_TARGET_DIR", target_dir(root).join("python"))
        .env("HEVESIM_EMBED_FMUS", fmu_dir)
        .args([
            "build",
            "--release",
            "--quiet",
            "--zig",
            "--compatibility",
            "manylinux2014",
        ])
        .args(["--manifest-path", "python/Cargo.toml", "--out"])
        .arg(out)
        .status()
        .context("python: cannot run maturin (pip install maturin ziglang)")?;
    if !status.success() {
        bail!("python: maturin build failed ({status})");
    }
    Ok(())
}

/// SHA256SUMS over every file below `out` but itself, in `sha256sum -c`'s format.
fn write_checksums(out: &Path) -> Result<()> {
    let mut files = Vec::new();
    let mut dirs = vec![out.to_owned()];
    while let Some(dir) = dirs.pop() {
        for entry in std::fs::read_dir(&dir)? {
            let path = entry?.path();
            if path.is_dir() {
                dirs.push(path);
            } else if path.file_name() != Some("SHA256SUMS".as_ref()) {
                files.push(path);
            }
        }
    }
    files.sort();
    let mut sums = String::new();
    for file in files {
        let digest = Sha256::digest(std::fs::read(&file)?);
        let hex: String = digest.iter().map(|b| format!("{b:02x}")).collect();
        let name = file.strip_prefix(out).expect("below out").display();
        sums.push_str(&format!("{hex}  {name}\n"));
    }
    std::fs::write(out.join("SHA256SUMS"), sums)?;
    Ok(())
}

/// The release folder's "which file is what".
const README: &str = "\
hevesim release: the hybrid-electric truck as FMI 2.0 Co-Simulation units, and its master.

fmu/engine.fmu, driveline.fmu, vehicle.fmu, motor.fmu, battery.fmu, controller.fmu
    The truck's six units, and li_ion.fmu, a lithium-ion pack that can stand in for the
    battery (`hevesim fuds --truck hybrid --fmu battery=li_ion`). Each holds binaries/linux64
    (x86-64 Linux, glibc 2.17 or later) and binaries/win64 (64-bit Windows 10 or later; no
    runtime DLL to install), one modelDescription.xml for both, its data tables in resources/
    with their provenance. Take these for another FMI tool (fmpy, Simulink, Dymola,
    OMSimulator, Silver, ...).
truck_hybrid.ssp, truck_conventional.ssp
    The two trucks as SSP 1.0 systems: the six FMUs above and their connections.
linux64/hevesim
    The master for x86-64 Linux (glibc 2.17 or later), the FMUs embedded:
    `hevesim table1` runs the paper's Table 1, `hevesim --help` lists the rest.
win64/hevesim.exe
    The same master for 64-bit Windows 10 or later.
python/hevesim-*.whl
    The Python package for x86-64 Linux (glibc 2.17 or later, Python 3.9 or later), the
    FMUs embedded: `pip install hevesim-*.whl`, no Rust needed; `hevesim.run(truck='hybrid')`.
SHA256SUMS
    Checksums of every file here: `sha256sum -c SHA256SUMS`.
";
