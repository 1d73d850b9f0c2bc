"""The engine FMU standalone in fmpy: the ADVISOR map, the V6 scaling, turbo lag and governors."""

import math

import numpy as np
import pytest

from conftest import read_data

MAP = read_data("engine_7p3L_fuel_map.csv")
RPM = math.pi / 30

#: Map points merged by the monotone fit of the inversion (fuel falls as torque rises there).
POOLED = {(151.8, 375.0), (151.8, 415.0), (178.0, 415.0), (178.0, 455.0),
          (204.2, 495.0), (204.2, 535.0), (230.4, 575.0), (230.4, 615.0)}


def held_speed(instance, speed, **params):
    """An engine whose speed a huge inertia holds: outputs are the fuel controller's alone."""
    fmu = instance("engine")
    fmu.start(inertia=1e9, initial_speed=speed, **params)
    return fmu


def run(fmu, t0, seconds, h=0.01, **inputs):
    fmu.set(**inputs)
    for k in range(int(round(seconds / h))):
        fmu.slave.doStep(t0 + k * h, h)
    return t0 + seconds


def test_torque_and_fuel_reproduce_the_map_inside_its_measured_region(instance):
    checked = 0
    for speed in np.unique(MAP["speed_rad_s"]):
        # Idle below the map's lowest speed, so the idle governor stays out of the way at 700 rpm.
        fmu = held_speed(instance, float(speed), idle_speed=50.0)
        t = 0.0
        rows = (MAP["speed_rad_s"] == speed) & (MAP["within_max_torque"] == 1)
        for torque, fuel_g_s in zip(MAP["torque_Nm"][rows], MAP["fuel_g_s"][rows]):
            if (round(float(speed), 1), float(torque)) in POOLED:
                continue
            t = run(fmu, t, 3.0, torque_demand=float(torque))
            brake, rate = fmu.get("brake_torque", "fuel_rate")
            assert brake == pytest.approx(torque, rel=0.01), (speed, torque)
            assert rate * 1e3 == pytest.approx(fuel_g_s, rel=0.01), (speed, torque)
            checked += 1
    assert checked > 90


def test_v6_is_six_eighths_of_the_v8_at_the_same_fuel_per_cycle(instance):
    speed = 1800 * RPM
    v8 = held_speed(instance, speed)
    run(v8, 0.0, 3.0, torque_demand=400.0)
    v6 = held_speed(instance, speed, cylinders=6)
    run(v6, 0.0, 3.0, torque_demand=0.75 * 400.0)
    assert v6.get("fuel_per_cycle") == pytest.approx(v8.get("fuel_per_cycle"), rel=1e-9)
    assert v6.get("brake_torque") == pytest.approx(0.75 * v8.get("brake_torque"), rel=1e-9)
    assert v6.get("fuel_rate") == pytest.approx(0.75 * v8.get("fuel_rate"), rel=1e-6)  # speeds drift ~1e-9


def test_a_full_load_step_shows_the_turbo_lag(instance):
    fmu = held_speed(instance, 1500 * RPM)
    t = run(fmu, 0.0, 1.0, torque_demand=0.0)
    wot = fmu.get("max_torque")
    torque, boost = [], []
    for k in range(400):
        t = run(fmu, t, 0.01, torque_demand=2000.0)
        torque.append(fmu.get("brake_torque"))
        boost.append(fmu.get("boost_pressure"))
    assert torque[0] < 0.65 * wot
    assert np.all(np.diff(torque) >= -1e-9) and np.all(np.diff(boost) > -1e-6)
    t90 = 0.01 * (np.argmax(np.array(torque) > 0.9 * wot) + 1)
    assert 0.5 < t90 < 3.0
    assert torque[-1] == pytest.approx(wot, rel=1e-6)


def test_the_idle_governor_holds_idle_with_zero_demand(instance):
    fmu = instance("engine")
    fmu.start(initial_speed=600 * RPM)
    run(fmu, 0.0, 10.0, torque_demand=0.0, load_torque=40.0)
    assert fmu.get("speed") == pytest.approx(800 * RPM, rel=2e-3)
    assert fmu.slave.getInteger([fmu.vr["fuel_limit"]])[0] == 4
