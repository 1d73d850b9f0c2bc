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


def trajectory(fmu, name, t0, n, h=0.1):
    """Bits of the output after each of n steps from t0 under a sinusoidal input."""
    signal, amplitude = DRIVE[name]
    bits = []
    for k in range(n):
        t = t0 + k * h
        fmu.set(**{signal: amplitude * math.sin(3.0 * t)})
        if name == "motor":
            fmu.set(speed=150.0 + 50.0 * math.cos(t))
        if name == "driveline":
            fmu.set(engine_speed=150.0 + 50.0 * math.cos(t), wheel_speed=5.0 + math.sin(t))
        fmu.slave.doStep(t, h)
        bits.append(struct.pack("<d", fmu.get(OUTPUT[name])))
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
