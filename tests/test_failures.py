"""No lost results, no litter: a run that fails at time t — an FMU returning Error, a signal, a
disk that fills up, an output that cannot be created — keeps every results row up to t, says
why and where in one message, writes no partial summary, and removes its temporary folders."""

import csv
import json
import os
import signal
import subprocess
import time

import pytest

from conftest import FMU_DIR, HEVESIM, build_pythonfmu, pythonfmu_host_env


def start(args, tmp, env=None):
    """hevesim with a private TMPDIR, so the test sees every temporary folder it makes."""
    scratch = tmp / "scratch"
    scratch.mkdir(exist_ok=True)
    env = dict(env or os.environ, TMPDIR=str(scratch))
    return subprocess.Popen([str(HEVESIM), *map(str, args)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env), scratch


def finish(proc, scratch):
    out, err = proc.communicate(timeout=300)
    assert "panicked" not in err, err
    assert list(scratch.iterdir()) == [], "temporary folders left behind"
    return proc.returncode, out, err


def rows(path):
    with open(path, newline="") as f:
        table = list(csv.reader(f))
    header, body = table[0], table[1:]
    assert all(len(r) == len(header) for r in body), "a partial row"
    return [[float(x) for x in r] for r in body]


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_mid_run_keeps_the_rows_and_cleans_up(sig, tmp_path):
    results, summary = tmp_path / "fuds.csv", tmp_path / "fuds.json"
    proc, scratch = start(["fuds", "--truck", "hybrid", "--step", 0.002, "--output", results, "--json", summary, "--fmu-dir", FMU_DIR], tmp_path)
    # Wait until the run is well under way (rows reach the file in 8 KiB blocks).
    deadline = time.monotonic() + 120
    while (not results.exists() or results.stat().st_size < 64_000) and time.monotonic() < deadline:
        time.sleep(0.02)
    proc.send_signal(sig)
    code, _, err = finish(proc, scratch)
    assert code == 128 + sig, err
    name = signal.Signals(sig).name
    assert f"interrupted by {name} at t = " in err and str(results) in err and "holds every row up to there" in err, err
    t = float(err.split(" at t = ")[1].split(" s")[0])
    times = [r[0] for r in rows(results)]
    assert 10 < t < 1369, "stopped mid-cycle"
    assert times[-1] == pytest.approx(t, abs=0.1 + 1e-6), "every row up to t"
    assert all(b > a for a, b in zip(times, times[1:]))
    assert not summary.exists(), "no summary of a run that did not finish"


@pytest.fixture(scope="module")
def ending_fmu(tmp_path_factory):
    """A pythonfmu FMU whose step returns False from t = 1 s on: pythonfmu answers fmi2Discard
    with fmi2Terminated = true, the FMU ending the simulation (FMI 2.0 §4.2.3)."""
    return build_pythonfmu(tmp_path_factory.mktemp("ending"), '''
        from pythonfmu import Fmi2Causality, Fmi2Slave, Real

        class Ending(Fmi2Slave):
            author = "hevesim tests"
            description = "counts time, then ends the simulation at t = 1 s"

            def __init__(self, **kwargs):
                super().__init__(**kwargs)
                self.clock = 0.0
                self.register_variable(Real("clock", causality=Fmi2Causality.output))

            def do_step(self, current_time, step_size):
                if current_time + step_size > 1.0 + 1e-9:
                    return False
                self.clock = current_time + step_size
                return True
    ''')


def single(tmp_path, source, name="f"):
    ssd = tmp_path / "one.ssd"
    ssd.write_text(f'''<?xml version="1.0"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" version="1.0" name="one">
  <ssd:System name="s"><ssd:Elements><ssd:Component name="{name}" source="{source}"/></ssd:Elements></ssd:System>
</ssd:SystemStructureDescription>''')
    return ssd


def test_an_fmu_that_ends_the_simulation_mid_run_ends_it_normally_with_its_rows(ending_fmu, tmp_path):
    results = tmp_path / "ending.csv"
    proc, scratch = start(["run", single(tmp_path, ending_fmu), "--stop", 5, "--step", 0.1, "--interval", 0.1, "--output", results, "--vars", "f.clock"], tmp_path, pythonfmu_host_env())
    code, out, err = finish(proc, scratch)
    assert code == 0, err
    assert "f ended the simulation at t = 1 s (fmi2Terminated), before the stop time 5 s" in out, out
    body = rows(results)
    assert [round(r[0], 6) for r in body] == [round(0.1 * k, 6) for k in range(11)], "rows up to t = 1 s"
    assert body[-1][1] == pytest.approx(1.0)


def test_an_fmu_error_keeps_the_rows_and_cleans_up(tmp_path):
    """The engine refuses a step beyond its sub-stepping limit (600 s) with a plain fmi2Discard."""
    results = tmp_path / "engine.csv"
    proc, scratch = start(["run", single(tmp_path, FMU_DIR / "engine.fmu", "engine"), "--stop", 1202, "--step", 601, "--output", results, "--vars", "engine.speed"], tmp_path)
    code, _, err = finish(proc, scratch)
    assert code == 1
    assert "engine" in err and "at t = 0 s: fmi2DoStep returned fmi2Discard" in err and "600 s" in err, err
    assert f"{results} holds every row up to there" in err, err
    assert [round(r[0], 6) for r in rows(results)] == [0.0], "the row at t = 0 s"


def test_a_full_disk_stops_the_run_with_the_reason(tmp_path):
    summary = tmp_path / "fuds.json"
    proc, scratch = start(["fuds", "--truck", "conventional", "--output", "/dev/full", "--json", summary, "--fmu-dir", FMU_DIR], tmp_path)
    code, _, err = finish(proc, scratch)
    assert code == 1
    assert "results file /dev/full" in err and "No space left on device" in err, err
    assert not summary.exists()


def test_an_output_that_cannot_be_created_is_named(tmp_path):
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    results = blocker / "fuds.csv"
    proc, scratch = start(["fuds", "--truck", "hybrid", "--output", results, "--fmu-dir", FMU_DIR], tmp_path)
    code, _, err = finish(proc, scratch)
    assert code == 1
    assert f"results file {results}" in err or str(blocker) in err, err


def test_a_broken_fmu_folder_cleans_up(tmp_path):
    broken = tmp_path / "fmus"
    broken.mkdir()
    for f in FMU_DIR.glob("*.fmu"):
        (broken / f.name).write_bytes(f.read_bytes())
    (broken / "battery.fmu").write_bytes(b"not a zip")
    proc, scratch = start(["fuds", "--truck", "hybrid", "--fmu-dir", broken], tmp_path)
    code, _, err = finish(proc, scratch)
    assert code == 1
    assert "battery.fmu" in err and "not a zip" in err, err


def test_an_interrupted_batch_keeps_the_finished_runs_and_cleans_up(tmp_path):
    runs = [{"name": f"run{k}", "truck": "hybrid", "step": 0.002} for k in range(4)]
    spec = tmp_path / "runs.json"
    spec.write_text(json.dumps(runs))
    out = tmp_path / "batch"
    proc, scratch = start(["batch", spec, "--jobs", 2, "--out", out, "--fmu-dir", FMU_DIR], tmp_path)
    time.sleep(1.0)
    proc.send_signal(signal.SIGTERM)
    code, _, err = finish(proc, scratch)
    assert code == 128 + signal.SIGTERM, err
    assert "runs failed" in err and "interrupted by SIGTERM" in err, err
    done = json.loads((out / "batch.json").read_text())
    assert len(done) < 4 and sorted(p.name for p in out.glob("run*.json")) == sorted(f"{n}.json" for n in done)
