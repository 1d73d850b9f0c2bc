"""FMU state: get, step, set back, step again gives the same trajectory bit for bit; and serialized."""

import math
import struct

import pytest

from conftest import FMUS

#: (input, amplitude) driving each FMU through a varying trajectory.
DRIVE = {
    "battery": ("current", 80.0),
    "motor": ("torque_request", 150.0),
    "engine": ("torque_demand", 300.0),
    "driveline": ("motor_torque", 100.0),
    "vehicle": ("axle_torque", 3000.0),
    "controller": ("vehicle_speed", 8.0),
}
OUTPUT = {"battery": "terminal_voltage", "motor": "current", "engine": "speed", "driveline": "axle_torque", "vehicle": "speed",
          "controller": "engine_torque_demand"}


def drive(fmu, name):
    """The input to drive and its amplitude, and the output to watch: as above for the six
    built-in units, else a unit's first Real input (amplitude 1) and first Real output."""
    reals = [v for v in fmu.md.modelVariables if v.type == "Real"]
    first = lambda causality: next(v.name for v in reals if v.causality == causality)
    signal = DRIVE.get(name) or (first("input"), 1.0)
    return signal, OUTPUT.get(name) or first("output")


def trajectory(fmu, name, t0, n, h=0.1):
    """Bits of the output after each of n steps from t0 under a sinusoidal input."""
    (signal, amplitude), output = drive(fmu, name)
    bits = []
    for k in range(n):
        t = t0 + k * h
        fmu.set(**{signal: amplitude * math.sin(3.0 * t)})
        if name == "motor":
            fmu.set(speed=150.0 + 50.0 * math.cos(t))
        if name == "driveline":
            fmu.set(engine_speed=150.0 + 50.0 * math.cos(t), wheel_speed=5.0 + math.sin(t))
        fmu.slave.doStep(t, h)
        bits.append(struct.pack("<d", fmu.get(output)))
    return bits


@pytest.mark.parametrize("name", FMUS)
def test_set_state_replays_bit_for_bit(name, instance):
    fmu = instance(name)
    fmu.start()
    trajectory(fmu, name, 0.0, 20)
    state = fmu.slave.getFMUState()
    first = trajectory(fmu, name, 2.0, 30)
    fmu.slave.setFMUState(state)
    assert trajectory(fmu, name, 2.0, 30) == first
    fmu.slave.freeFMUState(state)


@pytest.mark.parametrize("name", FMUS)
def test_serialized_state_restores_in_another_instance(name, instance):
    fmu = instance(name, "origin")
    fmu.start()
    trajectory(fmu, name, 0.0, 20)
    state = fmu.slave.getFMUState()
    data = fmu.slave.serializeFMUstate(state)
    first = trajectory(fmu, name, 2.0, 30)

    other = instance(name, "copy")
    other.start()
    restored = other.slave.deSerializeFMUstate(data)
    other.slave.setFMUState(restored)
    assert trajectory(other, name, 2.0, 30) == first
    fmu.slave.freeFMUState(state)
    other.slave.freeFMUState(restored)


@pytest.mark.parametrize("name", FMUS)
def test_a_foreign_serialized_state_is_refused(name, instance):
    fmu = instance(name)
    fmu.start()
    state = fmu.slave.getFMUState()
    data = bytearray(fmu.slave.serializeFMUstate(state))
    data[0] ^= 0xFF
    with pytest.raises(Exception):
        fmu.slave.deSerializeFMUstate(bytes(data))
    assert fmu.logged("not a serialized state of this FMU")


@pytest.fixture(scope="module")
def policy(tmp_path_factory):
    """A DP policy of FUDS, as `hevesim dp --policy` writes it (at the default 1001 SOC points its
    table is 1.1 MB of runs in memory, 0.15 MB in the deflated file)."""
    import subprocess
    from conftest import FMU_DIR, HEVESIM
    path = tmp_path_factory.mktemp("policy") / "fuds.bin"
    subprocess.run([str(HEVESIM), "dp", "--soc-points", "101", "--policy", str(path), "--fmu-dir", str(FMU_DIR)], check=True,
                   capture_output=True, timeout=600)
    return path


#: The controller under each strategy, the DP's with its policy (filled in by the test).
CONTROLLERS = [{"strategy": 2}, {"strategy": 4}, {"strategy": 5}, {"strategy": 3}]


@pytest.mark.parametrize("params", CONTROLLERS, ids=["rules", "ecms", "learned", "dp"])
def test_a_controller_state_holds_its_state_not_its_tables(params, instance, policy):
    """A state carries what changes, not the maps, the cycle or the DP policy (issue 27):
    it stays under 4 kB, and restores bit for bit in another instance with the same files."""
    params = dict(params, **({"dp_policy_file": str(policy)} if params["strategy"] == 3 else {}))
    fmu = instance("controller", "origin")
    fmu.start(**params)
    trajectory(fmu, "controller", 0.0, 20)
    state = fmu.slave.getFMUState()
    data = fmu.slave.serializeFMUstate(state)
    assert len(data) < 4096, f"{len(data)} bytes"
    first = trajectory(fmu, "controller", 2.0, 30)
    other = instance("controller", "copy")
    other.start(**params)
    restored = other.slave.deSerializeFMUstate(data)
    other.slave.setFMUState(restored)
    assert trajectory(other, "controller", 2.0, 30) == first
    fmu.slave.freeFMUState(state)
    other.slave.freeFMUState(restored)


@pytest.mark.parametrize("name", [n for n in FMUS if n != "controller"])
def test_a_plant_state_holds_its_state_not_its_maps(name, instance):
    fmu = instance(name)
    fmu.start()
    trajectory(fmu, name, 0.0, 20)
    state = fmu.slave.getFMUState()
    assert len(fmu.slave.serializeFMUstate(state)) < 2048
    fmu.slave.freeFMUState(state)
