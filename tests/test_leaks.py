"""Resources: 10 000 instantiate/free cycles of every FMU under LeakSanitizer leak nothing.

tests/leak/cycles.c dlopens an FMU binary and runs each cycle through the whole life of an
instance (FMU-state calls, string getters, refused instantiations, an error and a reset); it is
built with gcc's -fsanitize=leak, which reports every allocation no longer reachable at exit.
A run that deliberately keeps one FMU state per cycle shows the check can fail.
"""

import pathlib
import shutil
import subprocess

import pytest
from fmpy import extract, read_model_description

from conftest import FMUS, ROOT, fmu_path

ALL = FMUS
CYCLES = 10_000
LEAK_EXIT = 23


@pytest.fixture(scope="module")
def harness(tmp_path_factory):
    exe = tmp_path_factory.mktemp("leak") / "cycles"
    cc = shutil.which("gcc") or shutil.which("cc")
    assert cc, "a C compiler is needed for the leak check"
    subprocess.run([cc, "-fsanitize=leak", "-O1", "-g", "-Wall", "-Werror", str(ROOT / "tests/leak/cycles.c"), "-o", str(exe), "-ldl"], check=True)
    return exe


def cycles(harness, name, n, *extra):
    md = read_model_description(str(fmu_path(name)))
    folder = pathlib.Path(extract(str(fmu_path(name))))
    try:
        binary = folder / "binaries" / "linux64" / f"{md.coSimulation.modelIdentifier}.so"
        strings = [v.valueReference for v in md.modelVariables if v.type == "String"]
        args = [str(harness), str(binary), md.guid, (folder / "resources").as_uri() + "/", str(n), str(strings[0] if strings else -1), *extra]
        return subprocess.run(args, capture_output=True, text=True, timeout=600, env={"LSAN_OPTIONS": f"exitcode={LEAK_EXIT}"})
    finally:
        shutil.rmtree(folder, ignore_errors=True)


@pytest.mark.parametrize("name", ALL)
def test_ten_thousand_cycles_leak_nothing(harness, name):
    run = cycles(harness, name, CYCLES)
    assert run.returncode == 0, run.stderr[-3000:]
    assert "LeakSanitizer" not in run.stderr
    assert run.stdout.startswith(f"{CYCLES} cycles,") and run.stdout.rstrip().endswith("0 failures"), run.stdout


def test_a_kept_fmu_state_is_reported(harness):
    run = cycles(harness, "battery", 20, "leak")
    assert run.returncode == LEAK_EXIT, run.stdout + run.stderr[-2000:]
    # One directly lost object per cycle: the state itself (what it owns is lost indirectly).
    direct = [line for line in run.stderr.splitlines() if line.startswith("Direct leak")]
    assert len(direct) == 1 and direct[0].endswith("in 20 object(s) allocated from:"), run.stderr[-2000:]
