"""The generic master as a library: its example runs two FMUs from another exporter (pythonfmu),
wired output to input, with nothing of the truck."""

import subprocess
import zipfile

import numpy as np
import pytest

from conftest import FMU_DIR, HEVESIM, ROOT, build_pythonfmu, pythonfmu_host_env

#: The cosim crate's example master, which `cargo test` builds (tests/run runs it first).
CHAIN = ROOT / "target" / "debug" / "examples" / "chain"


@pytest.fixture(scope="module", autouse=True)
def chain_is_built():
    if not CHAIN.exists():
        pytest.fail(f"{CHAIN} is missing: `cargo test -p cosim` builds it (tests/run does)")


@pytest.fixture(scope="module")
def sine_and_lag(tmp_path_factory):
    """A sine source and a first-order lag with an input, each its own pythonfmu FMU."""
    sine = build_pythonfmu(tmp_path_factory.mktemp("sine"), '''
        import math
        from pythonfmu import Fmi2Causality, Fmi2Slave, Real

        class Sine(Fmi2Slave):
            description = "y = sin(t)"

            def __init__(self, **kwargs):
                super().__init__(**kwargs)
                self.y = 0.0
                self.register_variable(Real("y", causality=Fmi2Causality.output))

            def do_step(self, current_time, step_size):
                self.y = math.sin(current_time + step_size)
                return True
    ''', module="sine")
    lag = build_pythonfmu(tmp_path_factory.mktemp("lag"), '''
        from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real

        class Filter(Fmi2Slave):
            description = "dy/dt = (u - y) / tau, explicit Euler"

            def __init__(self, **kwargs):
                super().__init__(**kwargs)
                self.tau = 1.0
                self.u = 0.0
                self.y = 0.0
                self.register_variable(Real("tau", causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed))
                self.register_variable(Real("u", causality=Fmi2Causality.input))
                self.register_variable(Real("y", causality=Fmi2Causality.output))

            def do_step(self, current_time, step_size):
                self.y += (self.u - self.y) * step_size / self.tau
                return True
    ''', module="lag")
    return sine, lag


def test_the_library_example_chains_two_foreign_fmus_in_causal_order(sine_and_lag, tmp_path):
    sine, lag = sine_and_lag
    csv = tmp_path / "chain.csv"
    # The lag is named first: the master must still step the source before it.
    out = subprocess.run(
        [str(CHAIN), f"filter={lag}", f"source={sine}", "--connect", "source.y=filter.u",
         "--set", "filter.tau=0.5", "--record", "filter.y", "--record", "source.y",
         "--stop", "3", "--step", "0.01", "--output", str(csv)],
        capture_output=True, text=True, env=pythonfmu_host_env(), cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert "300 steps to t = 3" in out.stdout
    rows = np.genfromtxt(csv, delimiter=",", names=True)
    # Gauss-Seidel along the chain: at each step the lag sees the source's new value sin(t + h).
    h, tau, y, expected = 0.01, 0.5, 0.0, [0.0]
    for k in range(300):
        y += (np.sin((k + 1) * h) - y) * h / tau
        expected.append(y)
    assert len(rows) == 301
    np.testing.assert_allclose(rows["filtery"], expected, rtol=0, atol=1e-12)
    np.testing.assert_allclose(rows["sourcey"][1:], np.sin(rows["time_s"][1:]), atol=1e-12)


def test_the_library_example_names_a_wrong_connection(sine_and_lag, tmp_path):
    sine, lag = sine_and_lag
    out = subprocess.run(
        [str(CHAIN), f"filter={lag}", f"source={sine}", "--connect", "source.y=filter.yy",
         "--stop", "1"],
        capture_output=True, text=True, env=pythonfmu_host_env(), cwd=tmp_path)
    assert out.returncode != 0
    assert "filter" in out.stderr and "yy" in out.stderr, out.stderr


def chain(*args, cwd):
    return subprocess.run([str(CHAIN), *map(str, args)], capture_output=True, text=True,
                          env=pythonfmu_host_env(), cwd=cwd)


def test_time_is_counted_in_steps_not_summed(sine_and_lag, tmp_path):
    sine, _ = sine_and_lag
    out = chain(f"source={sine}", "--record", "source.y", "--stop", 100, "--step", 0.01, cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    # 10 000 additions of 0.01 give 100.00000000000125; the FMU computes sin(t + h) from the
    # communication points it is given.
    assert "10000 steps to t = 100 s" in out.stdout, out.stdout
    last = float(out.stdout.split("source.y = ")[1])
    assert last == np.sin(9999 * 0.01 + 0.01)
    assert abs(last - np.sin(sum([0.01] * 10000))) > 1e-13, "a summed time would show"


@pytest.mark.parametrize("stop,step,rows", [(1.0, 0.3, [0, 0.3, 0.6, 0.9, 1.0]), (0.105, 0.01, None)])
def test_a_stop_time_off_the_step_grid_ends_with_a_shorter_step_on_it(sine_and_lag, tmp_path, stop, step, rows):
    sine, _ = sine_and_lag
    csv = tmp_path / "off.csv"
    out = chain(f"source={sine}", "--record", "source.y", "--stop", stop, "--step", step, "--output", csv, cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    data = np.genfromtxt(csv, delimiter=",", names=True)
    assert data["time_s"][-1] == stop
    if rows:
        np.testing.assert_allclose(data["time_s"], rows, atol=1e-12)
    assert abs(data["sourcey"][-1] - np.sin(stop)) < 1e-12


def test_a_shorter_last_step_is_refused_before_the_run_when_an_fmu_cannot_take_one(sine_and_lag, tmp_path):
    sine, _ = sine_and_lag
    fixed = tmp_path / "fixed.fmu"
    with zipfile.ZipFile(sine) as src, zipfile.ZipFile(fixed, "w") as dst:
        for item in src.infolist():
            data = src.read(item)
            if item.filename == "modelDescription.xml":
                data = data.replace(b'canHandleVariableCommunicationStepSize="true"',
                                    b'canHandleVariableCommunicationStepSize="false"')
                assert b'canHandleVariableCommunicationStepSize="false"' in data
            dst.writestr(item, data)
    csv = tmp_path / "never.csv"
    out = chain(f"source={fixed}", "--record", "source.y", "--stop", 1, "--step", 0.3, "--output", csv, cwd=tmp_path)
    assert out.returncode != 0
    assert "source cannot take a shorter last step" in out.stderr, out.stderr
    assert not csv.exists() or len(csv.read_text().splitlines()) <= 1
    ok = chain(f"source={fixed}", "--record", "source.y", "--stop", 0.9, "--step", 0.3, cwd=tmp_path)
    assert ok.returncode == 0, ok.stderr


@pytest.fixture(scope="module")
def typed_fmus(tmp_path_factory):
    """A clock with an Integer, a String and a Real output, and a reader with inputs of each."""
    clock = build_pythonfmu(tmp_path_factory.mktemp("clock"), '''
        from pythonfmu import Fmi2Causality, Fmi2Slave, Integer, Real, String

        class Clock(Fmi2Slave):
            description = "tick count, the time as text, the time"

            def __init__(self, **kwargs):
                super().__init__(**kwargs)
                self.ticks = 0
                self.label = "t=0"
                self.t = 0.0
                self.register_variable(Integer("ticks", causality=Fmi2Causality.output))
                self.register_variable(String("label", causality=Fmi2Causality.output))
                self.register_variable(Real("t", causality=Fmi2Causality.output))

            def do_step(self, current_time, step_size):
                self.ticks += 1
                self.t = current_time + step_size
                self.label = f"t={self.t:.2f}"
                return True
    ''', module="clock")
    reader = build_pythonfmu(tmp_path_factory.mktemp("reader"), '''
        from pythonfmu import Fmi2Causality, Fmi2Slave, Real, String

        class Reader(Fmi2Slave):
            description = "parses the time back out of a label"

            def __init__(self, **kwargs):
                super().__init__(**kwargs)
                self.label = ""
                self.x = 0.0
                self.parsed = -1.0
                self.register_variable(String("label", causality=Fmi2Causality.input))
                self.register_variable(Real("x", causality=Fmi2Causality.input))
                self.register_variable(Real("parsed", causality=Fmi2Causality.output))

            def do_step(self, current_time, step_size):
                self.parsed = float(self.label[2:]) if self.label.startswith("t=") else -1.0
                return True
    ''', module="reader")
    return clock, reader


def test_a_string_connection_carries_text_between_fmus(typed_fmus, tmp_path):
    clock, reader = typed_fmus
    csv = tmp_path / "s.csv"
    out = chain(f"clock={clock}", f"reader={reader}", "--connect", "clock.label=reader.label",
                "--record", "reader.parsed", "--stop", 1, "--step", 0.25, "--output", csv, cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    rows = np.genfromtxt(csv, delimiter=",", names=True)
    # Gauss-Seidel: the reader parses the label the clock wrote in the same step.
    np.testing.assert_allclose(rows["readerparsed"][1:], rows["time_s"][1:], atol=1e-12)


def test_a_connection_between_types_is_refused_naming_both_ends(typed_fmus, tmp_path):
    clock, reader = typed_fmus
    out = chain(f"clock={clock}", f"reader={reader}", "--connect", "clock.ticks=reader.x", "--stop", 1, cwd=tmp_path)
    assert out.returncode != 0
    assert "clock.ticks is an Integer output and reader.x a Real input" in out.stderr, out.stderr
    ok = chain(f"clock={clock}", f"reader={reader}", "--connect", "clock.t=reader.x", "--stop", 1, cwd=tmp_path)
    assert ok.returncode == 0, ok.stderr



def test_run_takes_the_stop_time_and_step_from_the_fmus_when_the_system_has_none(tmp_path):
    (tmp_path / "timed").mkdir()
    timed = build_pythonfmu(tmp_path / "timed", '''
        from pythonfmu import DefaultExperiment, Fmi2Causality, Fmi2Slave, Real

        class Timed(Fmi2Slave):
            description = "y = t, with its own DefaultExperiment"
            default_experiment = DefaultExperiment(start_time=0.0, stop_time=2.0, step_size=0.25)

            def __init__(self, **kwargs):
                super().__init__(**kwargs)
                self.y = 0.0
                self.register_variable(Real("y", causality=Fmi2Causality.output))

            def do_step(self, current_time, step_size):
                self.y = current_time + step_size
                return True
    ''', module="timed")
    ssd = tmp_path / "timed.ssd"
    ssd.write_text(f'''<?xml version="1.0"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" version="1.0" name="timed">
  <ssd:System name="s"><ssd:Elements><ssd:Component name="timed" source="{timed}"/></ssd:Elements></ssd:System>
</ssd:SystemStructureDescription>''')
    csv = tmp_path / "timed.csv"
    out = subprocess.run([str(HEVESIM), "run", str(ssd), "--vars", "timed.y", "--interval", "0.25", "--output", str(csv)],
                         capture_output=True, text=True, env=pythonfmu_host_env())
    assert out.returncode == 0, out.stderr
    assert "stop time 2 s from timed's DefaultExperiment" in out.stderr and "communication step 0.25 s from timed's DefaultExperiment" in out.stderr, out.stderr
    assert "8 steps to t = 2 s" in out.stdout, out.stdout
    rows = np.genfromtxt(csv, delimiter=",", names=True)
    np.testing.assert_allclose(rows["timedy"][1:], rows["time_s"][1:])
    none = subprocess.run([str(HEVESIM), "run", str(ssd), "--stop", "1", "--step", "0.5", "--output", str(csv)],
                          capture_output=True, text=True, env=pythonfmu_host_env())
    assert none.returncode == 0 and "2 steps to t = 1 s" in none.stdout and "DefaultExperiment" not in none.stderr


def test_a_packed_truck_runs_its_cycle_without_stop_or_step(tmp_path):
    ssp = tmp_path / "conv.ssp"
    subprocess.run([str(HEVESIM), "pack-ssp", "--truck", "conventional", "--cycle", "accel_0_60", str(ssp), "--fmu-dir", str(FMU_DIR)], check=True, capture_output=True)
    with zipfile.ZipFile(ssp) as z:
        ssd = z.read("SystemStructure.ssd").decode()
    assert '<ssd:DefaultExperiment startTime="0" stopTime="60">' in ssd and 'value="0.01"' in ssd
    out = subprocess.run([str(HEVESIM), "run", str(ssp), "--output", str(tmp_path / "c.csv")], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert "6000 steps to t = 60 s" in out.stdout
    assert "stop time 60 s from the system's DefaultExperiment" in out.stderr


def test_results_write_integers_as_integers_and_record_every_output_without_connections(typed_fmus, tmp_path):
    clock, _ = typed_fmus
    ssd = tmp_path / "clock.ssd"
    ssd.write_text(f'''<?xml version="1.0"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" version="1.0" name="clock">
  <ssd:System name="s"><ssd:Elements><ssd:Component name="clock" source="{clock}"/></ssd:Elements></ssd:System>
</ssd:SystemStructureDescription>''')
    csv = tmp_path / "clock.csv"
    out = subprocess.run([str(HEVESIM), "run", str(ssd), "--stop", "1", "--step", "0.5", "--interval", "0.5",
                          "--vars", "clock.ticks,clock.t", "--output", str(csv)], capture_output=True, text=True, env=pythonfmu_host_env())
    assert out.returncode == 0 and "warning" not in out.stderr, out.stderr
    assert csv.read_text().splitlines() == ["time [s],clock.ticks,clock.t", "0.000000,0,0.0", "0.500000,1,0.5", "1.000000,2,1.0"]
    bare = subprocess.run([str(HEVESIM), "run", str(ssd), "--stop", "1", "--step", "0.5", "--output", str(csv)],
                          capture_output=True, text=True, env=pythonfmu_host_env())
    # Without connections and without --vars, every output of every component is recorded.
    assert bare.returncode == 0 and "warning" not in bare.stderr, bare.stderr
    assert {"clock.ticks", "clock.t"} <= set(csv.read_text().splitlines()[0].split(","))


def ssd_of(tmp_path, components, connections=()):
    """An .ssd of (name, fmu) components and (from, to) connections, as `hevesim run` reads it."""
    elements = "".join(f'<ssd:Component name="{n}" source="{f}"/>' for n, f in components)
    wires = "".join(
        f'<ssd:Connection startElement="{a.split(".")[0]}" startConnector="{a.split(".")[1]}" endElement="{b.split(".")[0]}" endConnector="{b.split(".")[1]}"/>'
        for a, b in connections)
    path = tmp_path / "system.ssd"
    path.write_text(f'''<?xml version="1.0"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" version="1.0" name="t">
  <ssd:System name="s"><ssd:Elements>{elements}</ssd:Elements><ssd:Connections>{wires}</ssd:Connections></ssd:System>
</ssd:SystemStructureDescription>''')
    return path


def hevesim_run(*args):
    return subprocess.run([str(HEVESIM), "run", *map(str, args)], capture_output=True, text=True, env=pythonfmu_host_env())


def test_hevesim_run_ends_on_a_stop_time_off_the_step_grid(sine_and_lag, tmp_path):
    sine, _ = sine_and_lag
    csv = tmp_path / "r.csv"
    out = hevesim_run(ssd_of(tmp_path, [("source", sine)]), "--stop", 1, "--step", 0.3, "--interval", 0.3, "--vars", "source.y", "--output", csv)
    assert out.returncode == 0, out.stderr
    assert "4 steps to t = 1 s" in out.stdout, out.stdout
    rows = np.genfromtxt(csv, delimiter=",", names=True)
    np.testing.assert_allclose(rows["time_s"], [0, 0.3, 0.6, 0.9, 1.0], atol=1e-12)
    assert abs(rows["sourcey"][-1] - np.sin(1.0)) < 1e-12


def test_hevesim_run_refuses_a_connection_between_types_and_carries_strings(typed_fmus, tmp_path):
    clock, reader = typed_fmus
    bad = hevesim_run(ssd_of(tmp_path, [("clock", clock), ("reader", reader)], [("clock.ticks", "reader.x")]), "--stop", 1)
    assert bad.returncode == 1 and "clock.ticks is an Integer output and reader.x a Real input" in bad.stderr, bad.stderr
    csv = tmp_path / "s.csv"
    ok = hevesim_run(ssd_of(tmp_path, [("clock", clock), ("reader", reader)], [("clock.label", "reader.label")]),
                     "--stop", 1, "--step", 0.25, "--interval", 0.25, "--vars", "reader.parsed", "--output", csv)
    assert ok.returncode == 0, ok.stderr
    rows = np.genfromtxt(csv, delimiter=",", names=True)
    np.testing.assert_allclose(rows["readerparsed"][1:], rows["time_s"][1:], atol=1e-12)
