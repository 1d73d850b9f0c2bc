"""`cargo xtask new-unit`: in a copy of the repository, a new unit crate is written, its own tests
pass, and it builds into an FMU that passes fmpy's validation, fmutool, the 34-symbol check and
the misuse and FMU-state suites without an edit; the suites find it in its FMU folder."""

import io
import os
import subprocess
import sys
import tarfile

from conftest import ROOT


def test_a_new_unit_builds_into_an_fmu_that_passes_every_suite(tmp_path):
    work = tmp_path / "repository"
    work.mkdir()
    # The committed tree (what a clean clone holds), so nothing of this checkout is touched.
    tree = subprocess.run(["git", "archive", "HEAD"], cwd=ROOT, capture_output=True, check=True).stdout
    with tarfile.open(fileobj=io.BytesIO(tree)) as t:
        t.extractall(work, filter="data")
    # The checkout's target folder: the registry crates are built already.
    env = dict(os.environ, CARGO_TARGET_DIR=str(ROOT / "target"),
               PATH=os.path.dirname(sys.executable) + os.pathsep + os.environ["PATH"])
    run = lambda *args, cwd=work, extra=None: subprocess.run(
        [str(a) for a in args], cwd=cwd, env=dict(env, **(extra or {})), capture_output=True, text=True, timeout=1200)

    made = run("cargo", "xtask", "new-unit", "lag", "--description", "A first-order lag")
    assert made.returncode == 0, made.stderr[-3000:]
    assert "packs it as lag.fmu" in made.stdout, made.stdout
    crate = work / "fmu-lag"
    assert {p.name for p in (crate / "src").iterdir()} == {"lib.rs", "model.rs", "fmu.rs"}
    assert 'fmu-lag = { path = "fmu-lag" }' in (work / "Cargo.toml").read_text()
    formatted = run("cargo", "fmt", "--check", "-p", "fmu-lag")
    assert formatted.returncode == 0, formatted.stdout[-3000:]
    again = run("cargo", "xtask", "new-unit", "lag")
    assert again.returncode != 0 and "exists already" in again.stderr, again.stderr[-2000:]
    bad = run("cargo", "xtask", "new-unit", "Lag")
    assert bad.returncode != 0 and "is not a unit name" in bad.stderr, bad.stderr[-2000:]

    tested = run("cargo", "test", "-p", "fmu-lag")
    assert tested.returncode == 0 and "2 passed" in tested.stdout, tested.stdout[-3000:] + tested.stderr[-3000:]
    out = tmp_path / "fmu"
    packed = run("cargo", "xtask", "fmus", "--only", "lag", "--glibc", "2.17", "--out", out)
    assert packed.returncode == 0, packed.stderr[-3000:]
    assert sorted(p.name for p in out.iterdir()) == ["lag.fmu"]

    suites = run(sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "tests/test_conformance.py",
                 "tests/test_misuse.py", "tests/test_fmu_state.py", "-k", "lag", cwd=ROOT, extra={"HEVESIM_FMU_DIR": str(out)})
    assert suites.returncode == 0, suites.stdout[-4000:]
    passed = int(suites.stdout.strip().splitlines()[-1].split(" passed")[0].split()[-1])
    assert passed >= 20, suites.stdout[-2000:]
