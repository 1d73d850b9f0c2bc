"""Every shipped FMU: valid for fmpy and fmutool, exactly the 34 FMI symbols, independent instances."""

import subprocess
import zipfile

import pytest
from fmpy.validation import validate_fmu

from conftest import FMUS, ROOT, TABLES, fmu_path

FMI2_CS_FUNCTIONS = {
    "fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2SetDebugLogging", "fmi2Instantiate",
    "fmi2FreeInstance", "fmi2SetupExperiment", "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode", "fmi2Terminate", "fmi2Reset", "fmi2GetReal", "fmi2GetInteger",
    "fmi2GetBoolean", "fmi2GetString", "fmi2SetReal", "fmi2SetInteger", "fmi2SetBoolean",
    "fmi2SetString", "fmi2GetFMUstate", "fmi2SetFMUstate", "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize", "fmi2SerializeFMUstate", "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative", "fmi2SetRealInputDerivatives", "fmi2GetRealOutputDerivatives",
    "fmi2DoStep", "fmi2CancelStep", "fmi2GetStatus", "fmi2GetRealStatus", "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus", "fmi2GetStringStatus",
}


@pytest.mark.parametrize("name", FMUS)
def test_fmpy_validation_finds_no_problem(name):
    assert validate_fmu(str(fmu_path(name))) == []


@pytest.mark.parametrize("name", FMUS)
def test_fmutool_check_is_clean(name):
    fmutool = ROOT / ".venv" / "bin" / "fmutool"
    out = subprocess.run([str(fmutool), "-input", str(fmu_path(name)), "-check"], capture_output=True, text=True)
    text = out.stdout + out.stderr
    assert out.returncode == 0, text
    assert "compliant with FMI-2.0" in text, text
    assert "No semantic error" in text, text
    assert "ERROR" not in text, text


@pytest.mark.parametrize("name", FMUS)
def test_exports_exactly_the_34_fmi2_functions(name, tmp_path):
    with zipfile.ZipFile(fmu_path(name)) as z:
        so = next(n for n in z.namelist() if n.startswith("binaries/linux64/") and n.endswith(".so"))
        z.extract(so, tmp_path)
    out = subprocess.run(["nm", "-D", "--defined-only", str(tmp_path / so)], capture_output=True, text=True, check=True)
    symbols = {line.split()[-1] for line in out.stdout.splitlines() if line.strip()}
    assert symbols == FMI2_CS_FUNCTIONS


@pytest.mark.parametrize("name", FMUS)
def test_the_archive_carries_data_provenance_and_licence(name):
    with zipfile.ZipFile(fmu_path(name)) as z:
        names = set(z.namelist())
        assert {"modelDescription.xml", "resources/SOURCES.md", "resources/ADVISOR-LICENSE.txt"} <= names
        csv = {n.removeprefix("resources/") for n in names if n.startswith("resources/") and n.endswith(".csv")}
        if name in TABLES:
            assert csv == TABLES[name]
        sources = z.read("resources/SOURCES.md").decode()
        assert all(f"`{table}`" in sources for table in csv), "every data table has its provenance"
        assert b"Alliance for Sustainable Energy" in z.read("resources/ADVISOR-LICENSE.txt")


@pytest.mark.parametrize("name", FMUS)
def test_the_archive_documents_every_variable_and_carries_the_licence_texts(name):
    from fmpy import read_model_description

    path = fmu_path(name)
    md = read_model_description(str(path))
    assert md.author == "the hevesim developers"
    assert "Copyright (c) 2026 the hevesim developers" in md.copyright and "ADVISOR" in md.copyright
    assert "MIT OR Apache-2.0" in md.license and "ADVISOR licence" in md.license
    with zipfile.ZipFile(path) as z:
        names = set(z.namelist())
        for text in ("LICENSE-MIT", "LICENSE-APACHE", "ADVISOR-LICENSE.txt"):
            assert f"documentation/licenses/{text}" in names
            assert len(z.read(f"documentation/licenses/{text}")) > 900
        assert b"Apache License" in z.read("documentation/licenses/LICENSE-APACHE")
        html = z.read("documentation/index.html").decode()
    import html as h
    assert md.guid in html
    for v in md.modelVariables:
        # Every variable has its row: name, causality and, for a Real, its unit.
        row = next((line for line in html.splitlines() if f"<td><code>{h.escape(v.name)}</code></td>" in line), None)
        assert row is not None, v.name
        assert f"<td>{v.causality}</td>" in row, (v.name, row)
        if v.type == "Real" and v.unit:
            assert f"<td>{h.escape(v.unit)}</td>" in row, (v.name, row)
        assert (v.description or "") in h.unescape(row), v.name


@pytest.mark.parametrize("name", FMUS)
def test_the_binary_needs_no_glibc_newer_than_2_17(name, tmp_path):
    """tests/run packs with `cargo xtask fmus --glibc 2.17` (cargo-zigbuild): the FMUs load on
    RHEL/CentOS 7 and every newer Linux, as manylinux2014 wheels do."""
    import re

    with zipfile.ZipFile(fmu_path(name)) as z:
        so = next(n for n in z.namelist() if n.startswith("binaries/linux64/") and n.endswith(".so"))
        library = tmp_path / "lib.so"
        library.write_bytes(z.read(so))
    symbols = subprocess.run(["objdump", "-T", str(library)], capture_output=True, text=True, check=True).stdout
    versions = {tuple(int(p) for p in v.split(".")) for v in re.findall(r"GLIBC_([0-9.]+)", symbols)}
    assert versions, "the library links glibc"
    assert max(versions) <= (2, 17), sorted(versions)[-3:]


def test_the_packer_adds_binaries_built_elsewhere_for_other_platforms(tmp_path):
    import os
    import sys

    win = tmp_path / "win64"
    win.mkdir()
    ids = {}
    for name in FMUS:
        with zipfile.ZipFile(fmu_path(name)) as z:
            ids[name] = next(n for n in z.namelist() if n.startswith("binaries/linux64/"))[len("binaries/linux64/"):-3]
        (win / f"{ids[name]}.dll").write_bytes(b"MZ" + ids[name].encode())
    out = tmp_path / "fmu"
    env = dict(os.environ, PATH=os.path.dirname(sys.executable) + os.pathsep + os.environ["PATH"])
    packed = subprocess.run(["cargo", "xtask", "fmus", "--glibc", "2.17", "--out", str(out), "--binaries", f"win64={win}"],
                   cwd=ROOT, env=env, capture_output=True, text=True)
    assert packed.returncode == 0, packed.stderr
    for name in FMUS:
        with zipfile.ZipFile(out / f"{name}.fmu") as z:
            assert z.read(f"binaries/win64/{ids[name]}.dll") == b"MZ" + ids[name].encode()
            assert f"binaries/linux64/{ids[name]}.so" in z.namelist()
    missing = subprocess.run(["cargo", "xtask", "fmus", "--glibc", "2.17", "--out", str(out), "--binaries", f"darwin64={tmp_path}"],
                             cwd=ROOT, env=env, capture_output=True, text=True)
    assert missing.returncode != 0 and "darwin64" in missing.stderr and ".dylib" in missing.stderr, missing.stderr


def test_two_battery_instances_in_one_process_are_independent(instance):
    a = instance("battery", "a")
    b = instance("battery", "b")
    a.start(current=20.0)
    b.start(current=-20.0)
    for k in range(100):
        a.slave.doStep(k * 1.0, 1.0)
        b.slave.doStep(k * 1.0, 1.0)
    soc_a, soc_b = a.get("soc"), b.get("soc")
    assert soc_a == pytest.approx(0.6 - 20 * 100 / 90000, abs=1e-12)
    assert soc_b == pytest.approx(0.6 + 0.9 * 20 * 100 / 90000, abs=1e-12)
