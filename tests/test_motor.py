"""The motor FMU standalone in fmpy, checked against eq. (1)-(3) and the ADVISOR map."""

import math

import numpy as np
import pytest
from fmpy import simulate_fmu

from conftest import fmu_path, read_data

EFF = read_data("motor_pm49_efficiency_map.csv")
LIM = read_data("motor_pm49_torque_limits.csv")
TAU = 0.05


def map_efficiency(speed, torque):
    """Efficiency at a grid point of the map (no interpolation involved)."""
    row = (np.abs(EFF["speed_rad_s"] - speed) < 1e-3) & (np.abs(EFF["torque_Nm"] - torque) < 1e-9)
    assert row.sum() == 1
    return float(EFF["efficiency"][row][0])


def run(stop, dt=0.001, **start):
    return simulate_fmu(str(fmu_path("motor")), stop_time=stop, step_size=dt, output_interval=dt,
                        start_values=start, output=["torque", "current", "electrical_power", "efficiency",
                                                    "max_torque", "max_torque_limit"])


def test_torque_step_follows_the_first_order_lag():
    r = run(0.3, torque_request=98.0, speed=209.44)
    expected = 98.0 * (1 - np.exp(-r["time"] / TAU))
    assert r["torque"] == pytest.approx(expected, rel=1e-9, abs=1e-12)
    k = np.argmin(np.abs(r["time"] - TAU))
    assert r["torque"][k] / 98.0 == pytest.approx(1 - math.exp(-1), rel=1e-9)


@pytest.mark.parametrize("torque", [98.0, -98.0, 156.8])
def test_bus_current_is_eq_3(torque):
    speed, e = 209.44, 300.0
    r = run(2.0, torque_request=torque, speed=speed, bus_voltage=e)
    eta = map_efficiency(speed, torque)
    t_m = r["torque"][-1]
    assert t_m == pytest.approx(torque, rel=1e-9)
    expected = speed * t_m / (e * eta) if t_m > 0 else speed * t_m * eta / e
    assert r["current"][-1] == pytest.approx(expected, rel=1e-6)
    assert r["efficiency"][-1] == pytest.approx(eta, rel=1e-6)


def test_torque_is_clipped_by_the_envelope():
    speed = float(LIM["speed_rad_s"][6])  # 3000 rpm
    r = run(1.0, torque_request=500.0, speed=speed)
    assert r["torque"][-1] == pytest.approx(float(LIM["max_motoring_torque_Nm"][6]), rel=1e-6)
    assert r["max_torque_limit"][-1] == 1


def test_torque_is_clipped_by_the_battery_power_limit():
    r = run(1.0, torque_request=500.0, speed=314.159, max_discharge_power=20e3)
    assert r["electrical_power"][-1] == pytest.approx(20e3, rel=1e-6)
    assert r["max_torque_limit"][-1] == 2
    r = run(1.0, torque_request=-500.0, speed=314.159, max_charge_power=10e3)
    assert r["electrical_power"][-1] == pytest.approx(-10e3, rel=1e-6)
