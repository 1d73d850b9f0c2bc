"""The battery FMU standalone in fmpy, checked against the physics it claims."""

import math

import numpy as np
import pytest
from fmpy import simulate_fmu

from conftest import fmu_path, read_data

AH = 25.0
MODULES = 25
PB25 = read_data("battery_module_pb25.csv")


def module_value(column, soc):
    return float(np.interp(soc, PB25["soc"], PB25[column]))


def test_constant_current_discharge_slope():
    i = 40.0
    r = simulate_fmu(str(fmu_path("battery")), stop_time=600, output_interval=10, step_size=1.0,
                     start_values={"current": i}, output=["soc"])
    slope = np.polyfit(r["time"], r["soc"], 1)[0]
    assert slope == pytest.approx(-i / (3600 * AH), rel=1e-9)


def test_settled_voltage_is_voc_minus_i_r(tmp_path):
    # A module map with constant resistance: once the RC branches settle, V = Voc - I*R exactly.
    flat = tmp_path / "flat.csv"
    rows = ["soc,open_circuit_voltage_V,discharge_resistance_ohm,charge_resistance_ohm"]
    rows += [f"{s},{v},0.0131,0.0231" for s, v in zip(PB25["soc"], PB25["open_circuit_voltage_V"])]
    flat.write_text("\n".join(rows) + "\n")
    i = 10.0
    r = simulate_fmu(str(fmu_path("battery")), stop_time=1200, output_interval=100, step_size=1.0,
                     start_values={"current": i, "soc_initial": 0.7, "module_table": str(flat)},
                     output=["soc", "terminal_voltage", "open_circuit_voltage"])
    soc = r["soc"][-1]
    voc = MODULES * module_value("open_circuit_voltage_V", soc)
    assert r["open_circuit_voltage"][-1] == pytest.approx(voc, rel=1e-12)
    assert r["terminal_voltage"][-1] == pytest.approx(voc - i * MODULES * 0.0131, abs=1e-6)


def test_charge_pulse_relaxes_with_the_two_time_constants():
    # 30 s of 60 A charge from SOC 0.6, then rest: the overvoltage decays as the sum of two exponentials
    # with tau_p = 0.7*(R_chg - Rb)*Cp and tau_i = 0.3*(R_chg - Rb)*Ci (per module; the module count cancels).
    fmu = str(fmu_path("battery"))
    dt = 0.05
    times = np.arange(0.0, 30.0 + 300.0, dt)
    current = np.where(times < 30.0, -60.0, 0.0)
    signals = np.array(list(zip(times, current)), dtype=[("time", float), ("current", float)])
    r = simulate_fmu(fmu, stop_time=times[-1], step_size=dt, output_interval=dt, input=signals,
                     output=["terminal_voltage", "open_circuit_voltage", "polarization_voltage", "incipient_voltage"])
    rest = r["time"] > 30.0 + 1e-9
    t = r["time"][rest] - r["time"][rest][0]
    vp, vi = r["polarization_voltage"][rest], r["incipient_voltage"][rest]
    soc = 0.6 + 0.9 * 60 * 30 / (3600 * AH)
    r_tilde = module_value("charge_resistance_ohm", soc) - 0.006
    tau_p, tau_i = 0.7 * r_tilde * 12000.0, 0.3 * r_tilde * 1000.0
    assert tau_i < 10 < tau_p
    assert vp == pytest.approx(vp[0] * np.exp(-t / tau_p), rel=1e-3)
    assert vi == pytest.approx(vi[0] * np.exp(-t / tau_i), rel=1e-3, abs=1e-9)
    # At rest the terminal voltage is Voc minus the branch voltages (charging left them negative).
    e = r["terminal_voltage"][rest]
    assert e == pytest.approx(r["open_circuit_voltage"][rest] - vp - vi, abs=1e-9)
    assert e[0] > e[-1] > r["open_circuit_voltage"][rest][-1] - 1e-3


def test_power_limits_are_zero_at_the_soc_limits():
    r = simulate_fmu(str(fmu_path("battery")), stop_time=1, step_size=0.5,
                     start_values={"soc_initial": 0.3}, output=["max_discharge_power", "max_charge_power"])
    assert r["max_discharge_power"][-1] == 0.0 and r["max_charge_power"][-1] > 30e3
    r = simulate_fmu(str(fmu_path("battery")), stop_time=1, step_size=0.5,
                     start_values={"soc_initial": 0.9}, output=["max_discharge_power", "max_charge_power"])
    assert r["max_charge_power"][-1] == 0.0 and r["max_discharge_power"][-1] > 30e3


def test_bad_replacement_map_is_an_error_at_initialization(tmp_path, instance):
    bad = tmp_path / "bad.csv"
    bad.write_text("soc,open_circuit_voltage_V,discharge_resistance_ohm,charge_resistance_ohm\n0,11,0.01,0.02\n1,x,0.01,0.02\n")
    fmu = instance("battery")
    fmu.slave.setupExperiment(startTime=0.0)
    fmu.set(module_table=str(bad))
    fmu.slave.enterInitializationMode()
    with pytest.raises(Exception):
        fmu.slave.exitInitializationMode()
    assert fmu.logged("bad.csv: line 3")
