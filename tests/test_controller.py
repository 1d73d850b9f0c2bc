"""The controller FMU alone in fmpy with scripted inputs: the paper's rule table row by row, the
charge flag, the braking split, the driver's PI, the shift schedule and bad cycles."""

import math

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from conftest import read_data

R = 0.4131


def envelope_peak(speeds, torques, low, high):
    """The largest torque x speed of a curve interpolated linearly in torque (and held beyond
    its ends) for speeds in [low, high] [W]: each segment's product is a parabola, so its peak
    is at an end, a breakpoint or the parabola's vertex."""
    speeds, torques = np.asarray(speeds, float), np.asarray(torques, float)
    candidates = [low, high] + [w for w in speeds if low < w < high]
    for (w0, w1), (t0, t1) in zip(zip(speeds, speeds[1:]), zip(torques, torques[1:])):
        slope = (t1 - t0) / (w1 - w0)
        if slope != 0.0:
            vertex = -(t0 - slope * w0) / (2.0 * slope)
            if w0 < vertex < w1 and low < vertex < high:
                candidates.append(vertex)
    return max(w * float(np.interp(w, speeds, torques)) for w in candidates)


def plant_ratings():
    """The V6's and the 49 kW motor's peak powers from the data the FMUs ship [W]: what the
    controller's copies of the plant must give it (the paper's P_e,max, P_m,max, P_m,min)."""
    rpm = math.pi / 30.0
    engine = read_data("engine_7p3L_max_torque.csv")
    motor = read_data("motor_pm49_torque_limits.csv")
    v6 = 6 / 8 * envelope_peak(engine["speed_rad_s"], engine["max_torque_Nm"], 800 * rpm, 2700 * rpm)
    up = envelope_peak(motor["speed_rad_s"], motor["max_motoring_torque_Nm"], 0.0, 8500 * rpm)
    down = -envelope_peak(motor["speed_rad_s"], -np.asarray(motor["max_generating_torque_Nm"]), 0.0, 8500 * rpm)
    return v6, up, down


P_E_ON, P_M_A, P_CH = 22.4e3, 104.4e3, 10e3
P_E_MAX, P_M_MAX, P_M_MIN = plant_ratings()
P_FULL = P_E_MAX + P_M_MAX
BRAKE_FORCE = 0.6 * 9.80665 * (7257.4 + 18.755 / R**2)
KP, KI = 1.5, 0.5
#: The hybrid's plant as the controller's copies give it: the V6, the hybrid ratios.
HYBRID = dict(engine_cylinders=6, driveline_ratio_set=2)

#: A hybrid running along at 10 m/s: the motor can give 60 kW and take 30 kW.
RUNNING = dict(vehicle_speed=10.0, engine_speed=150.0, engine_max_torque=450.0, engine_closed_throttle_torque=-70.0,
               output_speed=10.0 / R * 3.21, motor_speed=300.0, motor_max_torque=200.0, motor_min_torque=-100.0)


def rule_based(instance, **inputs):
    fmu = instance("controller")
    fmu.start(strategy=2, driver=2, **HYBRID, **{**RUNNING, **inputs})
    return fmu


def ints(fmu, *names):
    return fmu.slave.getInteger([fmu.vr[n] for n in names])


def step(fmu, t=0.0, h=0.01):
    fmu.slave.doStep(t, h)
    return t + h


# (row, SOC, pedal, brake, expected P_e, expected P_m, expected P_b); P_req = pedal * P_full or
# -brake * F_brake * v when braking.
ROWS = [
    ("A1", 0.58, 10e3 / P_FULL, 0.0, 0.0, 10e3, 0.0),
    ("A2", 0.58, 50e3 / P_FULL, 0.0, 50e3, 0.0, 0.0),
    ("A3", 0.58, 120e3 / P_FULL, 0.0, P_M_A, 120e3 - P_M_A, 0.0),
    ("A4", 0.58, 160e3 / P_FULL, 0.0, 160e3 - P_M_MAX, P_M_MAX, 0.0),
    ("B1", 0.50, 10e3 / P_FULL, 0.0, 0.0, 10e3, 0.0),
    ("B2", 0.50, 50e3 / P_FULL, 0.0, 60e3, -P_CH, 0.0),
    ("B3", 0.50, 120e3 / P_FULL, 0.0, P_E_MAX, 120e3 - P_E_MAX, 0.0),
    ("C1", 0.58, 0.0, 20e3 / (BRAKE_FORCE * 10.0), 0.0, -20e3, 0.0),
    ("C2", 0.58, 0.0, 80e3 / (BRAKE_FORCE * 10.0), 0.0, -30e3, -50e3),
]
CODES = {"A1": 11, "A2": 12, "A3": 13, "A4": 14, "B1": 21, "B2": 22, "B3": 23, "C1": 31, "C2": 32}


@pytest.mark.parametrize("row,soc,pedal,brake,p_e,p_m,p_b", ROWS, ids=[r[0] for r in ROWS])
def test_each_row_of_the_rule_table(instance, row, soc, pedal, brake, p_e, p_m, p_b):
    fmu = rule_based(instance, soc=soc, pedal_input=pedal, brake_input=brake)
    step(fmu)
    # The rules' ratings are the plant's, computed from the very data the plant FMUs ship.
    for name, value in [("plant_engine_max_power", P_E_MAX), ("plant_motor_max_power", P_M_MAX),
                        ("plant_motor_min_power", P_M_MIN)]:
        assert fmu.get(name) == pytest.approx(value, rel=1e-12), name
    assert ints(fmu, "rule")[0] == CODES[row]
    assert fmu.get("engine_power_command") == pytest.approx(p_e, rel=1e-9, abs=1e-6)
    assert fmu.get("motor_power_command") == pytest.approx(p_m, rel=1e-9, abs=1e-6)
    assert fmu.get("brake_power_command") == pytest.approx(p_b, rel=1e-9, abs=1e-6)
    # Power commands become torques through the present shaft speeds, inside the limits.
    assert fmu.get("motor_torque_request") == pytest.approx(p_m / 300.0, rel=1e-9, abs=1e-9)
    engine_on = fmu.slave.getBoolean([fmu.vr["engine_on"]])[0]
    assert engine_on == (p_e > 0)
    if p_e > 0:
        assert fmu.get("engine_torque_demand") == pytest.approx(min(p_e / 150.0, 450.0), rel=1e-9)
        assert ints(fmu, "gear_command")[0] > 0
    else:
        assert ints(fmu, "gear_command")[0] == 0, "engine off: transmission in neutral"
    # Braking: regenerative up to the motor/battery limit, friction brakes for the rest.
    assert fmu.get("brake_torque") == pytest.approx(-p_b / (10.0 / R), rel=1e-9, abs=1e-9)
    mode = ints(fmu, "mode")[0]
    assert mode == {"A": 1, "B": 2, "C": 3}[row[0]]


def test_the_motor_limit_is_respected_and_reported(instance):
    fmu = rule_based(instance, soc=0.58, pedal_input=10e3 / P_FULL, motor_max_torque=20.0)
    step(fmu)
    assert fmu.get("motor_torque_request") == pytest.approx(20.0)
    assert ints(fmu, "motor_limit")[0] == 1


def test_the_charge_flag_has_hysteresis(instance):
    fmu = rule_based(instance, soc=0.58, pedal_input=50e3 / P_FULL)
    t = 0.0
    seen = []
    for soc in [0.58, 0.549, 0.57, 0.599, 0.601, 0.56]:
        fmu.set(soc=soc)
        t = step(fmu, t)
        seen.append(fmu.slave.getBoolean([fmu.vr["charge_flag"]])[0])
    assert seen == [False, True, True, True, False, False]


def test_the_driver_pi_answers_a_step_in_cycle_speed(instance, tmp_path):
    cycle = tmp_path / "step.csv"
    cycle.write_text("time_s,speed_m_s\n0,10\n5,10\n5.001,10.2\n60,10.2\n")
    fmu = instance("controller")
    fmu.start(cycle=str(cycle), driver_preview=0.001, **{**RUNNING, "vehicle_speed": 10.0})
    t, pedal = 0.0, []
    for _ in range(800):
        t = step(fmu, t)
        pedal.append(fmu.get("pedal"))
    before, just_after, later = pedal[480], pedal[505], pedal[799]
    # Proportional jump kp * 0.2 m/s at the step (plus the feed-forward of the cycle's own
    # step), then the integral ramps at ki * 0.2 m/s per second.
    assert KP * 0.2 < just_after - before < KP * 0.2 + 0.05
    assert later - just_after == pytest.approx(KI * 0.2 * (7.99 - 5.05), rel=0.05)
    assert fmu.get("speed_error") == pytest.approx(0.2, abs=1e-3)


def test_shift_points_and_hysteresis(instance):
    fmu = instance("controller")
    fmu.start(driver=2, pedal_input=0.3, **{**RUNNING, "vehicle_speed": 5.0, "output_speed": 0.0})
    t, gears = 0.0, []
    # Input speed in first rises through the 1-2 line at load 0.3 (161.2 rad/s) ...
    for k in range(300):
        fmu.set(output_speed=(100.0 + k) / 3.45)
        t = step(fmu, t, 0.1)
        gears.append((100.0 + k, ints(fmu, "gear_command")[0]))
    first_second = next(w for w, g in gears if g == 2)
    assert 161.2 <= first_second < 162.5


def test_no_hunting_on_fuds_with_perfect_tracking(instance):
    cycle = read_data("cycle_udds_1hz.csv")
    fmu = instance("controller")
    fmu.start(**RUNNING)
    t, h, gears = 0.0, 0.1, []
    for k in range(13690):
        v = float(cycle["speed_m_s"][min(int(t), 1369)])
        ratio = [3.45, 2.24, 1.41, 1.0][max(1, gears[-1][1] if gears else 1) - 1]
        fmu.set(vehicle_speed=v, output_speed=v / R * 3.21, engine_speed=max(84.0, v / R * 3.21 * ratio))
        t = step(fmu, t, h)
        gears.append((t, ints(fmu, "gear_command")[0]))
    shifts = [(t, prev, g) for (t, g), (_, prev) in zip(gears[1:], gears) if g != prev]
    assert 20 < len(shifts) < 200, len(shifts)
    # Hunting: a shift straight back to the gear just left, within 3 s.
    hunting = [(a, b) for a, b in zip(shifts, shifts[1:]) if b[2] == a[1] and b[0] - a[0] < 3.0]
    assert not hunting, hunting[:5]


@pytest.mark.parametrize("text,why", [
    ("time_s,speed_m_s\n0,0\n1,-3\n", 'line 3: column "speed_m_s": negative speed -3 m/s'),
    ("# starts late\ntime_s,speed_m_s\n5,0\n6,1\n", 'line 3: column "time_s": the cycle starts at 5 s; it must start at 0 s'),
    ("time_s,speed_m_s\n0,0\n1,500\n", 'line 3: column "speed_m_s": 500 m/s is above 50 m/s'),
    ("time_s,speed_mph\n0,0\n1,10\n1,12\n", 'line 4: column "time_s": 1 s does not come after 1 s'),
])
def test_a_bad_cycle_file_is_refused_at_exit_initialization_naming_line_and_column(instance, tmp_path, text, why):
    bad = tmp_path / "bad.csv"
    bad.write_text(text)
    fmu = instance("controller")
    fmu.slave.setupExperiment(startTime=0.0)
    fmu.set(cycle=str(bad))
    fmu.slave.enterInitializationMode()
    with pytest.raises(FMICallException):
        fmu.slave.exitInitializationMode()
    assert fmu.logged(why) and fmu.logged(str(bad)), why


def test_dp_policy_without_a_policy_file_is_a_clear_error(instance):
    fmu = instance("controller")
    fmu.slave.setupExperiment(startTime=0.0)
    fmu.set(strategy=3)
    fmu.slave.enterInitializationMode()
    with pytest.raises(FMICallException):
        fmu.slave.exitInitializationMode()
    assert fmu.logged("strategy dp_policy needs a policy")


@pytest.mark.parametrize("name,bad,why", [
    ("ecms_s0", -1.0, "outside [0, 10]"), ("ecms_kp", -1.0, "outside [0, 1000]"), ("ecms_ki", -0.1, "outside [0, 100]"),
    ("ecms_soc_target", 0.95, "outside [0.3, 0.9]"), ("ecms_start_penalty", -1.0, "outside [0, inf]"),
    ("ecms_charge_efficiency", 1.5, "outside [0.01, 1]"),
    # The controller's copies of plant parameters are range-checked as the plant's are.
    ("motor_scale", 0.0, "outside [0.001, inf]"), ("engine_fuel_map_scale", 3.0, "outside [0.5, 2]"),
    ("learned_p_on", -1.0, "outside [0, inf]"), ("learned_v_on", 60.0, "outside [0, 50]"),
    ("learned_gain", 6.0, "outside [0, 5]"), ("learned_offset", 3e5, "outside [-200000, 200000]"),
    ("learned_p_on_soc", 2e8, "outside [-100000000, 100000000]"), ("learned_soc_gain", -2e8, "outside [-100000000, 100000000]"),
])
def test_every_ecms_and_learned_parameter_is_range_checked(instance, name, bad, why):
    fmu = instance("controller")
    fmu.slave.setupExperiment(startTime=0.0)
    with pytest.raises(FMICallException):
        fmu.set(**{name: bad})
    assert fmu.logged(why), fmu.messages


def ecms(instance, soc, pedal):
    fmu = instance("controller")
    fmu.start(strategy=4, driver=2, **HYBRID, soc=soc, pedal_input=pedal, **RUNNING)
    step(fmu)
    return fmu.get("engine_power_command", "motor_power_command")


def test_ecms_drives_on_the_motor_when_the_pack_is_full_and_charges_from_the_engine_when_it_is_low(instance):
    request = 15e3
    p_e, p_m = ecms(instance, soc=0.70, pedal=request / P_FULL)
    assert (p_e, p_m) == (0.0, pytest.approx(request)), "above the target the battery is cheap"
    p_e, p_m = ecms(instance, soc=0.45, pedal=request / P_FULL)
    assert p_e > request and p_m < 0, "below it the engine drives and charges"
