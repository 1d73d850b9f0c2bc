"""The generic master as a library: its example runs two FMUs from another exporter (pythonfmu),
wired output to input, with nothing of the truck."""

import subprocess
import zipfile

import numpy as np
import pytest

from conftest import ROOT, build_pythonfmu, pythonfmu_host_env

CHAIN = ROOT / "target" / "release" / "examples" / "chain"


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
    np.testing.assert_allclose(rows["sourcey"][1:], np.sin(rows["time"][1:]), atol=1e-12)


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
    assert data["time"][-1] == stop
    if rows:
        np.testing.assert_allclose(data["time"], rows, atol=1e-12)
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
