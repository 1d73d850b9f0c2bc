"""The release folder (`cargo xtask dist`): FMUs with linux64 and win64 binaries, hevesim for
both. Proven by running: the win64 master and every win64 FMU under wine64, against the linux64
run of the same release."""

import hashlib
import json
import os
import pathlib
import re
import shutil
import subprocess
import zipfile

import pytest
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

from conftest import FMU_DIR, FMUS, ROOT, TRUCK_UNITS

# tests/run builds the release and says where; elsewhere the tests run if one was built.
DIST = pathlib.Path(os.environ.get("HEVESIM_DIST_DIR", ROOT / "target" / "dist"))
if "HEVESIM_DIST_DIR" not in os.environ and not DIST.is_dir():
    pytest.skip("no release folder: `cargo xtask dist` builds it", allow_module_level=True)

WINE = ROOT / "tests" / "wine" / "run"
LINUX_MASTER = DIST / "linux64" / "hevesim"
#: DLLs every Windows 10 has; a mingw runtime (libgcc_s_seh-1.dll, libwinpthread-1.dll) is not one.
WINDOWS_SYSTEM_DLLS = {"kernel32.dll", "ntdll.dll", "msvcrt.dll", "userenv.dll", "ws2_32.dll", "advapi32.dll",
                       "bcryptprimitives.dll", "api-ms-win-core-synch-l1-2-0.dll"}


def fmu(name):
    return DIST / "fmu" / f"{name}.fmu"


@pytest.fixture(scope="module")
def wine_dir(tmp_path_factory):
    """A folder holding the win64 master, where tests/wine/run puts its test-only shim."""
    folder = tmp_path_factory.mktemp("win64")
    shutil.copy(DIST / "win64" / "hevesim.exe", folder)
    return folder


def wine(folder, *args, cwd=None):
    return subprocess.run([str(WINE), str(folder / "hevesim.exe"), *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, timeout=600)


def test_every_file_is_listed_with_its_checksum_and_said_what_it_is():
    sums = {}
    for line in (DIST / "SHA256SUMS").read_text().splitlines():
        digest, name = line.split("  ", 1)
        sums[name] = digest
    files = {str(p.relative_to(DIST)) for p in DIST.rglob("*") if p.is_file() and p.name != "SHA256SUMS"}
    assert set(sums) == files
    expected = {f"fmu/{n}.fmu" for n in FMUS} | {"linux64/hevesim", "win64/hevesim.exe", "truck_hybrid.ssp",
                                                 "truck_conventional.ssp", "README.txt"}
    wheels = {f for f in files if f.startswith("python/")}
    assert files - wheels == expected
    assert len(wheels) == 1 and next(iter(wheels)).endswith(".whl"), wheels
    for name, digest in sums.items():
        assert hashlib.sha256((DIST / name).read_bytes()).hexdigest() == digest, name
    readme = (DIST / "README.txt").read_text()
    for name in expected - {"README.txt"}:
        assert pathlib.PurePath(name).name.split(".")[0] in readme, name
    assert "glibc 2.17" in readme and "Windows 10" in readme and "python/hevesim-*.whl" in readme


@pytest.mark.parametrize("name", FMUS)
def test_each_fmu_carries_linux64_and_win64_under_one_model_description(name):
    with zipfile.ZipFile(fmu(name)) as z, zipfile.ZipFile(FMU_DIR / f"{name}.fmu") as native:
        binaries = sorted(n for n in z.namelist() if n.startswith("binaries/"))
        identifier = re.search(r'modelIdentifier="([^"]+)"', z.read("modelDescription.xml").decode())[1]
        assert binaries == [f"binaries/linux64/{identifier}.so", f"binaries/win64/{identifier}.dll"]
        assert z.read("modelDescription.xml") == native.read("modelDescription.xml")


@pytest.mark.parametrize("name", FMUS)
def test_each_win64_dll_exports_the_34_functions_and_imports_only_windows(name, tmp_path):
    with zipfile.ZipFile(fmu(name)) as z:
        dll = next(n for n in z.namelist() if n.startswith("binaries/win64/"))
        z.extract(dll, tmp_path)
    headers = subprocess.run(["x86_64-w64-mingw32-objdump", "-p", str(tmp_path / dll)], capture_output=True,
                             text=True, check=True).stdout
    imports = {m.lower() for m in re.findall(r"DLL Name: (\S+)", headers)}
    assert imports and imports <= WINDOWS_SYSTEM_DLLS, imports - WINDOWS_SYSTEM_DLLS
    table = headers[headers.index("[Ordinal/Name Pointer] Table"):]
    exports = set(re.findall(r"\]\s+(fmi2\w+)", table))
    assert len(exports) == 34 and "fmi2DoStep" in exports, exports


def test_the_win64_master_imports_only_windows():
    headers = subprocess.run(["x86_64-w64-mingw32-objdump", "-p", str(DIST / "win64" / "hevesim.exe")],
                             capture_output=True, text=True, check=True).stdout
    imports = {m.lower() for m in re.findall(r"DLL Name: (\S+)", headers)}
    assert imports <= WINDOWS_SYSTEM_DLLS, imports - WINDOWS_SYSTEM_DLLS


def test_the_linux64_binaries_need_no_glibc_after_2_17(tmp_path):
    files = [LINUX_MASTER]
    for name in FMUS:
        with zipfile.ZipFile(fmu(name)) as z:
            so = next(n for n in z.namelist() if n.startswith("binaries/linux64/"))
            files.append(pathlib.Path(z.extract(so, tmp_path / name)))
    for f in files:
        symbols = subprocess.run(["objdump", "-T", str(f)], capture_output=True, text=True, check=True).stdout
        versions = {tuple(int(p) for p in v.split(".")) for v in re.findall(r"GLIBC_([0-9.]+)", symbols)}
        assert versions and max(versions) <= (2, 17), (f, max(versions))


@pytest.mark.parametrize("name", FMUS)
def test_fmpy_validates_the_release_fmus_and_runs_their_linux64_binary(name):
    assert validate_fmu(str(fmu(name))) == []
    result = simulate_fmu(str(fmu(name)), stop_time=0.1, step_size=0.01, output_interval=0.01)
    assert len(result) == 11


@pytest.mark.parametrize("name", FMUS)
def test_fmutool_checks_the_release_fmus(name):
    out = subprocess.run([str(ROOT / ".venv" / "bin" / "fmutool"), "-input", str(fmu(name)), "-check"],
                         capture_output=True, text=True)
    text = out.stdout + out.stderr
    assert out.returncode == 0 and "No semantic error" in text and "ERROR" not in text, text


def test_every_win64_fmu_answers_every_importer_call_under_wine(wine_dir):
    out = wine(wine_dir, "check", *[fmu(n) for n in FMUS], "--steps", 100)
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    assert len(lines) == len(FMUS), out.stdout
    for line in lines:
        assert "from binaries/win64" in line and "100 steps" in line and line.endswith(": ok"), line
    linux = subprocess.run([str(LINUX_MASTER), "check", *[fmu(n) for n in FMUS]], capture_output=True, text=True)
    assert linux.returncode == 0 and linux.stdout.count("from binaries/linux64") == len(FMUS), linux.stdout


@pytest.mark.parametrize("truck", ["hybrid", "conventional"])
def test_the_win64_master_runs_each_truck_as_the_linux64_one_does(truck, wine_dir, tmp_path):
    """Same FMUs, same master code, two operating systems: the figures agree to 1e-9 relative
    (measured: 2e-14 in fuel; two compilers, rustc 1.96 and 1.95, and two C libraries' exp and
    pow, not traced further)."""
    windows = wine(wine_dir, "fuds", "--truck", truck, "--raw", "--json", "win.json", cwd=tmp_path)
    assert windows.returncode == 0, windows.stderr
    linux = subprocess.run([str(LINUX_MASTER), "fuds", "--truck", truck, "--raw", "--json", "linux.json"],
                           capture_output=True, text=True, cwd=tmp_path)
    assert linux.returncode == 0, linux.stderr
    w, lx = (json.loads((tmp_path / f).read_text()) for f in ["win.json", "linux.json"])
    pairs = [("fuel_kg", w["fuel_kg"], lx["fuel_kg"]), ("miles", w["miles"], lx["miles"]),
             ("residual", w["audit"]["residual_fraction"], lx["audit"]["residual_fraction"])]
    if truck == "hybrid":
        pairs.append(("soc_end", w["soc_end"], lx["soc_end"]))
    for what, a, b in pairs:
        assert abs(a - b) <= 1e-9 * abs(b), (what, a, b)
    assert w["fuel_kg"] > 1.5 and w["miles"] > 7.4


def test_the_release_ssp_carries_the_release_fmus(tmp_path):
    with zipfile.ZipFile(DIST / "truck_hybrid.ssp") as ssp:
        for name in TRUCK_UNITS:
            inner = next(n for n in ssp.namelist() if n.endswith(f"{name}.fmu"))
            assert ssp.read(inner) == fmu(name).read_bytes(), name
    out = subprocess.run([str(LINUX_MASTER), "run", str(DIST / "truck_hybrid.ssp"), "--stop", "5",
                          "--output", str(tmp_path / "r.csv")], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr


def test_an_fmu_without_this_machines_binary_is_refused_naming_what_it_has(tmp_path):
    windows_only = tmp_path / "battery_win64_only.fmu"
    with zipfile.ZipFile(fmu("battery")) as src, zipfile.ZipFile(windows_only, "w") as dst:
        for item in src.infolist():
            if not item.filename.startswith("binaries/linux64/"):
                dst.writestr(item, src.read(item))
    out = subprocess.run([str(LINUX_MASTER), "check", str(windows_only), str(fmu("motor"))], capture_output=True,
                         text=True)
    assert out.returncode != 0
    assert "no binary binaries/linux64/" in out.stderr and "it has binaries for win64" in out.stderr, out.stderr
    assert "1 of 2 FMUs failed" in out.stderr and out.stdout.count(": ok") == 1, out.stdout + out.stderr


def test_dist_without_the_cross_toolchain_names_the_packages_and_writes_nothing(tmp_path):
    env = dict(os.environ, HEVESIM_CROSS_RUSTC=str(tmp_path / "no-rustc"))
    out = subprocess.run(["cargo", "xtask", "dist", "--out", str(tmp_path / "dist")], capture_output=True, text=True,
                         cwd=ROOT, env=env)
    assert out.returncode != 0
    assert "win64: no rustc at" in out.stderr and "rust-web-src" in out.stderr and "gcc-mingw-w64-x86-64" in out.stderr
    assert not (tmp_path / "dist").exists()


def test_the_wheel_installs_into_a_fresh_venv_and_runs_a_truck_from_another_folder(tmp_path):
    wheels = list((DIST / "python").glob("hevesim-*.whl"))
    assert len(wheels) == 1 and "manylinux_2_17_x86_64" in wheels[0].name, wheels
    venv = tmp_path / "venv"
    subprocess.run(["python3", "-m", "venv", str(venv)], check=True)
    subprocess.run([str(venv / "bin" / "pip"), "install", "-q", str(wheels[0])], check=True, timeout=600)
    env = {k: v for k, v in os.environ.items() if not k.startswith("HEVESIM") and k != "CARGO_TARGET_DIR"}
    env["PATH"] = "/usr/bin:/bin"
    script = "import hevesim; r = hevesim.run(truck='hybrid', raw=True); print(r.summary['fuel_kg'], r.summary['miles'])"
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    out = subprocess.run([str(venv / "bin" / "python"), "-c", script], capture_output=True, text=True, cwd=elsewhere,
                         env=env, timeout=600)
    assert out.returncode == 0, out.stderr
    fuel, miles = map(float, out.stdout.split())
    linux = subprocess.run([str(LINUX_MASTER), "fuds", "--truck", "hybrid", "--raw", "--json", "l.json"],
                           capture_output=True, text=True, cwd=tmp_path)
    reference = json.loads((tmp_path / "l.json").read_text())
    assert fuel == reference["fuel_kg"] and miles == reference["miles"], (fuel, reference["fuel_kg"])
