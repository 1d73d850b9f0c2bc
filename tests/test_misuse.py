"""Illegal use through fmpy: every refusal is an error status plus a log line, never a crash."""

import math
import pathlib
import shutil

import pytest
from fmpy.fmi1 import FMICallException

from conftest import FMUS, TABLES, Instance

#: An input of each built-in FMU to drive it with (another unit: its first Real input).
DRIVE = {"battery": "current", "motor": "torque_request", "engine": "torque_demand", "driveline": "engine_speed", "vehicle": "axle_torque",
         "controller": "vehicle_speed"}

DISCARD = 2
ERROR = 3


def refused(call):
    with pytest.raises(FMICallException) as e:
        call()
    return e.value.status


@pytest.mark.parametrize("name", FMUS)
def test_wrong_call_order(name, instance):
    fmu = instance(name)
    assert refused(lambda: fmu.slave.doStep(0.0, 0.1)) == ERROR
    assert fmu.logged("fmi2DoStep is not allowed in state instantiated")
    # After an error only diagnosis, FMU-state calls, reset and free remain; reset recovers.
    assert refused(lambda: fmu.slave.enterInitializationMode()) == ERROR
    fmu.slave.reset()
    fmu.start()
    fmu.slave.doStep(0.0, 0.1)
    assert refused(lambda: fmu.slave.exitInitializationMode()) == ERROR
    assert fmu.logged("fmi2ExitInitializationMode is not allowed in state stepComplete")


@pytest.mark.parametrize("name", FMUS)
@pytest.mark.parametrize("h", [0.0, -0.1, math.nan])
def test_non_positive_step(name, h, instance):
    fmu = instance(name)
    fmu.start()
    assert refused(lambda: fmu.slave.doStep(0.0, h)) == ERROR
    assert fmu.logged("communicationStepSize")


@pytest.mark.parametrize("name", FMUS)
def test_step_past_stop_time_and_wrong_communication_point(name, instance):
    fmu = instance(name)
    fmu.start(stop_time=1.0)
    fmu.slave.doStep(0.0, 0.5)
    fmu.slave.doStep(0.5, 0.5)
    assert refused(lambda: fmu.slave.doStep(1.0, 0.1)) == ERROR
    assert fmu.logged("goes past stopTime 1")
    other = instance(name)
    other.start()
    assert refused(lambda: other.slave.doStep(0.3, 0.1)) == ERROR
    assert other.logged("is not the FMU's current time 0")


@pytest.mark.parametrize("name", FMUS)
def test_unknown_value_reference(name, instance):
    fmu = instance(name)
    fmu.start()
    assert refused(lambda: fmu.slave.getReal([10_000])) == ERROR
    assert fmu.logged("unknown value reference 10000")


@pytest.mark.parametrize("name", FMUS)
@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_non_finite_input(name, value, instance):
    fmu = instance(name)
    fmu.start()
    signal = DRIVE.get(name) or next(v.name for v in fmu.md.modelVariables if v.causality == "input" and v.type == "Real")
    assert refused(lambda: fmu.set(**{signal: value})) == ERROR
    assert fmu.logged("is not a finite number")


@pytest.mark.parametrize("name", FMUS)
def test_wrong_guid(name):
    fmu = Instance(name, guid="{00000000-0000-0000-0000-000000000000}", instantiate=False)
    with pytest.raises(Exception, match="Failed to instantiate"):
        fmu.slave.instantiate(callbacks=fmu.callbacks)
    assert fmu.logged("GUID mismatch")


@pytest.mark.parametrize("name", FMUS)
def test_setting_an_output_or_a_fixed_parameter_after_init(name, instance):
    fmu = instance(name)
    fmu.start()
    output = next(v.name for v in fmu.md.modelVariables if v.causality == "output" and v.type == "Real")
    assert refused(lambda: fmu.set(**{output: 1.0})) == ERROR
    assert fmu.logged(f'"{output}" (Output')
    fmu.slave.reset()
    fmu.start()
    param = next(v.name for v in fmu.md.modelVariables if v.causality == "parameter" and v.type == "Real")
    assert refused(lambda: fmu.set(**{param: 1.0})) == ERROR
    assert fmu.logged("cannot be set in state stepComplete")


@pytest.mark.parametrize("name", [n for n in FMUS if TABLES.get(n) and n != "controller"])
def test_a_missing_resource_fails_at_instantiate(name):
    fmu = Instance(name, instantiate=False)
    for csv in pathlib.Path(fmu.dir, "resources").glob("*.csv"):
        csv.unlink()
    with pytest.raises(Exception, match="Failed to instantiate"):
        fmu.slave.instantiate(callbacks=fmu.callbacks)
    assert fmu.logged("cannot read")
    shutil.rmtree(fmu.dir, ignore_errors=True)


def test_a_missing_cycle_file_fails_at_initialization_naming_it():
    """The controller reads its cycle, a parameter, at initialization, not at instantiation."""
    fmu = Instance("controller")
    for csv in pathlib.Path(fmu.dir, "resources").glob("*.csv"):
        csv.unlink()
    fmu.slave.setupExperiment(startTime=0.0)
    fmu.slave.enterInitializationMode()
    assert refused(lambda: fmu.slave.exitInitializationMode()) == ERROR
    assert fmu.logged("cycle_udds_1hz.csv") and fmu.logged("cannot read")
    fmu.close()


@pytest.mark.parametrize("name", ["engine", "driveline"])
def test_a_step_beyond_the_sub_stepping_limit_is_discarded(name, instance):
    fmu = instance(name)
    fmu.start()
    try:
        status = fmu.slave.doStep(0.0, 1e9)
    except FMICallException as e:
        status = e.status
    assert status == DISCARD
    assert fmu.logged("longer than this FMU's limit of 600 s")
    fmu.slave.terminate()
