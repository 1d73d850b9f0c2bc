"""Shared helpers: where the packed FMUs are, and an FMU2Slave whose log messages are recorded."""

import ctypes
import fcntl
import os
import pathlib
import shutil
import subprocess
import sys
import sysconfig
import textwrap

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
from fmpy.logging import addLoggerProxy

ROOT = pathlib.Path(__file__).resolve().parent.parent
FMU_DIR = pathlib.Path(os.environ.get("HEVESIM_FMU_DIR", ROOT / "target" / "fmu"))
DATA = ROOT / "data"

#: Every FMU the project ships, by file stem, with the data tables it carries in resources/.
TABLES = {
    "battery": {"battery_module_pb25.csv", "battery_module_pb18.csv", "battery_module_pb16.csv"},
    "motor": {"motor_pm49_efficiency_map.csv", "motor_pm49_torque_limits.csv"},
    "engine": {"engine_7p3L_fuel_map.csv", "engine_7p3L_max_torque.csv"},
    "driveline": {"torque_converter_medium_duty.csv", "torque_converter_medium_duty_coast.csv"},
    "vehicle": set(),
    "li_ion": {"battery_module_li7.csv", "battery_module_li7_temperature.csv"},
    "controller": {"cycle_udds_1hz.csv", "cycle_udds_hdv_1hz.csv", "cycle_hwfet_1hz.csv", "cycle_long_haul_grade_1hz.csv",
                   "engine_7p3L_fuel_map.csv",
                   "engine_7p3L_max_torque.csv", "motor_pm49_efficiency_map.csv", "motor_pm49_torque_limits.csv",
                   "torque_converter_medium_duty.csv", "torque_converter_medium_duty_coast.csv"},
}
#: The truck's six units (the components of its systems and .ssp files).
TRUCK_UNITS = ["battery", "controller", "driveline", "engine", "motor", "vehicle"]

#: Every unit in the FMU folder, the six built-in ones and any other unit crate's (`cargo xtask
#: new-unit`), found there rather than listed, so that no suite can miss one.
FMUS = sorted(p.stem for p in FMU_DIR.glob("*.fmu")) or list(TABLES)


#: The master under test: tests/run passes the release folder's linux64 build (glibc 2.17, the
#: release FMUs embedded); elsewhere the native release build.
HEVESIM = pathlib.Path(os.environ.get("HEVESIM_BIN", ROOT / "target" / "release" / "hevesim"))


@pytest.fixture(scope="session")
def table1_run(tmp_path_factory, worker_id):
    """`hevesim table1` run once for the whole test run, whichever xdist worker asks first (the
    others wait on a lock and read its results): (its stdout, its output folder), read only."""
    shared = tmp_path_factory.getbasetemp()
    if worker_id != "master":
        shared = shared.parent
    folder, stdout = shared / "table1", shared / "table1.stdout"
    with open(shared / "table1.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not stdout.exists():
            folder.mkdir(exist_ok=True)
            out = subprocess.run([str(HEVESIM), "table1", "--out", str(folder), "--fmu-dir", str(FMU_DIR)], capture_output=True, text=True)
            assert out.returncode == 0, out.stderr
            stdout.write_text(out.stdout)
    return stdout.read_text(), folder


def build_pythonfmu(folder: pathlib.Path, source: str, module: str = "slave") -> pathlib.Path:
    """An FMU made with pythonfmu, another exporter, from the slave class in `source`. FMUs
    loaded into one process share one interpreter: give each a `module` name of its own."""
    script = folder / f"{module}.py"
    script.write_text(textwrap.dedent(source))
    subprocess.run([sys.executable, "-m", "pythonfmu", "build", "-f", str(script), "-d", str(folder)], check=True, capture_output=True)
    return next(folder.glob("*.fmu"))


def pythonfmu_host_env() -> dict:
    """The environment a non-Python host needs to run pythonfmu FMUs: they take the Python C
    API from their host, so it preloads libpython, and they import from our site-packages."""
    env = dict(os.environ)
    env["PYTHONPATH"] = sysconfig.get_paths()["purelib"]
    env["LD_PRELOAD"] = os.path.join(sysconfig.get_config_var("LIBDIR"), sysconfig.get_config_var("LDLIBRARY"))
    return env


def read_data(name: str) -> dict:
    """A project data file as {column: numpy array}; `#` lines are comments, as for the FMUs."""
    import csv

    import numpy as np

    with open(DATA / name, newline="") as f:
        rows = [r for r in csv.reader(line for line in f if not line.startswith("#"))]
    header, body = rows[0], np.array(rows[1:], dtype=float)
    return {h.strip(): body[:, k] for k, h in enumerate(header)}


def fmu_path(name: str) -> pathlib.Path:
    path = FMU_DIR / f"{name}.fmu"
    if not path.exists():
        pytest.fail(f"{path} is missing: run `cargo xtask fmus` (tests/run does)")
    return path


class Instance:
    """One FMU2Slave with a recording logger; the FMU is extracted to a private folder."""

    def __init__(self, name, instance_name="test", guid=None, logging_on=False, instantiate=True):
        self.path = fmu_path(name)
        self.md = read_model_description(str(self.path))
        self.dir = extract(str(self.path))
        self.messages = []

        def record(_env, _name, status, category, message):
            self.messages.append((status, category.decode(), message.decode()))

        self._logger = fmi2CallbackLoggerTYPE(record)
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = self._logger
        addLoggerProxy(ctypes.byref(self.callbacks))
        self.slave = FMU2Slave(
            guid=guid or self.md.guid,
            unzipDirectory=self.dir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=instance_name,
        )
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        if instantiate:
            self.slave.instantiate(callbacks=self.callbacks, loggingOn=logging_on)

    def start(self, stop_time=None, **start):
        """setupExperiment, set start values, initialize."""
        self.slave.setupExperiment(startTime=0.0, stopTime=stop_time)
        self.set(**start)
        self.slave.enterInitializationMode()
        self.slave.exitInitializationMode()

    def set(self, **values):
        for name, value in values.items():
            vr = [self.vr[name]]
            if isinstance(value, str):
                self.slave.setString(vr, [value])
            elif isinstance(value, bool):
                self.slave.setBoolean(vr, [value])
            elif isinstance(value, int) and self.md_type(name) != "Real":
                self.slave.setInteger(vr, [value])
            else:
                self.slave.setReal(vr, [float(value)])

    def get(self, *names):
        values = self.slave.getReal([self.vr[n] for n in names])
        return values[0] if len(names) == 1 else values

    def md_type(self, name):
        return next(v.type for v in self.md.modelVariables if v.name == name)

    def logged(self, needle):
        return any(needle in m for _, _, m in self.messages)

    def close(self):
        try:
            self.slave.freeInstance()
        finally:
            shutil.rmtree(self.dir, ignore_errors=True)


@pytest.fixture
def instance():
    """Factory: instance("battery", ...) → Instance, freed after the test."""
    made = []

    def make(*args, **kwargs):
        made.append(Instance(*args, **kwargs))
        return made[-1]

    yield make
    for m in made:
        if m.slave.component is not None:
            m.close()
