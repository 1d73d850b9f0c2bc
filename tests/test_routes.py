"""Routes with grade through the whole truck: the cycle file's road reaches the vehicle at the
distance the truck has travelled, the driver and the DP plan with it, the audit closes with it,
and a column the truck does not know is refused, never ignored."""

import json
import math
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from conftest import DATA, FMU_DIR, HEVESIM

G = 9.80665
MPH = 0.44704
#: The truck's translating mass (vehicle.sprung_mass + both unsprung masses) [kg].
MASS = 6581.6 + 430.9 + 244.9


def hevesim(*args, check=True):
    out = subprocess.run([str(HEVESIM), *map(str, args), "--fmu-dir", str(FMU_DIR)], capture_output=True, text=True)
    if check:
        assert out.returncode == 0, out.stderr
    return out


def write_cycle(path, time, speed, **road):
    """A cycle CSV: time_s, speed_m_s and the road columns given (name=values)."""
    frame = pd.DataFrame({"time_s": time, "speed_m_s": speed, **road})
    frame.to_csv(path, index=False)
    return path


def trace_distance(time, speed):
    return np.concatenate([[0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) * np.diff(time))])


def run(tmp_path, name, truck, cycle, *extra, variables="vehicle.tire_force,vehicle.distance,vehicle.grade_power"):
    """A run's JSON summary and its 0.1 s results."""
    out, js = tmp_path / f"{name}.out.csv", tmp_path / f"{name}.json"
    hevesim("fuds", "--truck", truck, "--cycle", cycle, "--output", out, "--json", js, "--vars", variables, *extra)
    return json.loads(js.read_text()), pd.read_csv(out)


def column(frame, variable):
    return frame[next(c for c in frame.columns if c.startswith(variable + " "))].to_numpy()


def integral(frame, variable):
    t = frame["time [s]"].to_numpy()
    y = column(frame, variable)
    return np.concatenate([[0.0], np.cumsum(0.5 * (y[1:] + y[:-1]) * np.diff(t))])


def steady_40_mph(grade):
    time = np.arange(0.0, 301.0)
    return time, np.minimum(time / 30.0, 1.0) * 40 * MPH, np.full(time.size, grade)


@pytest.mark.parametrize("truck", ["conventional", "hybrid"])
def test_a_steady_climb_takes_m_g_sin_theta_more_tyre_force_in_both_trucks(truck, tmp_path):
    forces = {}
    for grade in (0.0, 0.03):
        time, speed, g = steady_40_mph(grade)
        cycle = write_cycle(tmp_path / f"g{grade}.csv", time, speed, grade=g)
        summary, frame = run(tmp_path, f"g{grade}", truck, cycle, "--raw")
        steady = (frame["time [s]"] > 150) & (frame["time [s]"] < 300)
        forces[grade] = column(frame, "vehicle.tire_force")[steady].mean()
        assert summary["max_speed_error_mph"] < 2.0
    theta = math.atan(0.03)
    expected = MASS * G * math.sin(theta)
    assert forces[0.03] - forces[0.0] == pytest.approx(expected, rel=0.01), forces


def test_a_route_that_climbs_50_m_and_comes_back_does_m_g_h_of_grade_work_up_and_none_net(tmp_path):
    # 600 s at 20 m/s: up 50 m over the road from 4 to 6 km, down again to 8 km.
    time = np.arange(0.0, 601.0)
    speed = np.where(time < 580, np.minimum(time / 20.0, 1.0), (600.0 - time) / 20.0) * 20.0
    s = trace_distance(time, speed)
    elevation = np.interp(s, [0, 4000, 6000, 8000, 1e6], [0, 0, 50, 0, 0])
    cycle = write_cycle(tmp_path / "hill.csv", time, speed, elevation_m=elevation)
    summary, frame = run(tmp_path, "hill", "hybrid", cycle)
    assert summary["climb_m"] == pytest.approx(50.0, abs=1e-6) and summary["descent_m"] == pytest.approx(50.0, abs=1e-6)
    work = integral(frame, "vehicle.grade_power")
    top = np.searchsorted(column(frame, "vehicle.distance"), 6000.0)
    assert work[top] == pytest.approx(MASS * G * 50.0, rel=0.01)
    audit = summary["audit"]
    assert abs(audit["grade"]) < 0.002 * MASS * G * 50.0, audit["grade"]
    assert abs(audit["residual_fraction"]) < 0.005
    assert summary["charge_balance"] is not None and summary["trusted"], summary["warnings"]


def test_the_hill_is_met_where_it_is_on_the_road_not_when_the_trace_reached_it(tmp_path):
    # A trace no truck follows: 0 to 30 m/s in 10 s. A 4 % hill from 300 to 500 m of road.
    time = np.arange(0.0, 121.0)
    speed = np.minimum(time * 3.0, 30.0)
    s = trace_distance(time, speed)
    grade = np.where((s > 300) & (s <= 500), 0.04, 0.0)
    cycle = write_cycle(tmp_path / "lag.csv", time, speed, grade=grade)
    _, frame = run(tmp_path, "lag", "conventional", cycle, "--raw")
    t, d = frame["time [s]"].to_numpy(), column(frame, "vehicle.distance")
    climbing = column(frame, "vehicle.grade_power") > 1.0
    # Where the truck feels the hill: on the stretches of road whose samples give the grade
    # (each sample's grade is that of the stretch ending there), to within the 0.1 s sampling.
    on = np.nonzero(grade)[0]
    start, end = s[on[0] - 1], s[on[-1]]
    assert d[climbing].min() == pytest.approx(start, abs=4.0) and d[climbing].max() == pytest.approx(end, abs=4.0)
    # When: later than the trace was there, so a grade by the trace's time would have put the
    # hill's work on the wrong stretch of road.
    trace_on_hill = time[(s > 300) & (s <= 500)]
    assert t[climbing].min() > trace_on_hill.min() + 3.0, (t[climbing].min(), trace_on_hill.min())
    # And all of it: the grade work is m·g times the hill's rise, as far as the truck drove on it.
    work = integral(frame, "vehicle.grade_power")[-1]
    assert work == pytest.approx(MASS * G * math.sin(math.atan(0.04)) * (end - start), rel=0.01)


def test_the_dp_meets_a_climb_with_the_power_it_takes(tmp_path):
    time = np.arange(0.0, 601.0)
    speed = np.where(time < 580, np.minimum(time / 20.0, 1.0), (600.0 - time) / 20.0) * 20.0
    s = trace_distance(time, speed)
    plans = {}
    for name, top in [("flat", 0.0), ("hill", 50.0)]:
        cycle = write_cycle(tmp_path / f"{name}.csv", time, speed, elevation_m=np.interp(s, [0, 4000, 6000, 1e6], [0, 0, top, top]))
        trajectory, js = tmp_path / f"{name}.traj.csv", tmp_path / f"{name}.dp.json"
        hevesim("dp", "--cycle", cycle, "--soc-points", 401, "--trajectory", trajectory, "--json", js)
        plans[name] = (json.loads(js.read_text())["dp"], pd.read_csv(trajectory))
    # The climb is the road's 4-6 km: the trace's 210-310 s.
    climb = lambda p: p[(p.time_s >= 210) & (p.time_s < 310)]
    shafts = lambda p: (climb(p).engine_torque_nm * climb(p).engine_speed_rad_s + climb(p).motor_electrical_power_w).sum()
    rise = MASS * G * 50.0
    (flat, flat_plan), (hill, hill_plan) = plans["flat"], plans["hill"]
    # The engine and the battery give the climb its m·g·h, with the driveline's losses on top.
    assert rise < shafts(hill_plan) - shafts(flat_plan) < 1.3 * rise
    # Both plans sustain charge; the climb costs fuel no engine could burn less of (45 % peak).
    assert hill["soc_end"] >= 0.6 - 1e-9 and flat["soc_end"] >= 0.6 - 1e-9
    assert hill["fuel_kg"] - flat["fuel_kg"] > rise / (43.0e6 * 0.45)


def test_a_results_csv_that_is_the_cycle_file_is_refused_and_the_cycle_kept(tmp_path):
    time, speed, grade = steady_40_mph(0.01)
    cycle = write_cycle(tmp_path / "mine.csv", time, speed, grade=grade)
    before = cycle.read_text()
    out = hevesim("fuds", "--truck", "conventional", "--cycle", cycle, "--output", cycle, check=False)
    assert out.returncode != 0 and "is the cycle file" in out.stderr, out.stderr
    assert cycle.read_text() == before


def test_a_cycle_column_the_truck_does_not_know_is_refused_naming_it_and_the_known_ones(tmp_path):
    cycle = tmp_path / "gps.csv"
    cycle.write_text("time_s,speed_m_s,timestamp\n0,0,1\n1,1,2\n")
    out = hevesim("fuds", "--truck", "conventional", "--cycle", cycle, check=False)
    assert out.returncode != 0
    assert 'column "timestamp" is not one a cycle has' in out.stderr
    assert all(c in out.stderr for c in ("grade_percent", "grade_rad", "elevation_m", "speed_mph")), out.stderr


def test_a_grade_beyond_thirty_percent_is_refused_naming_line_and_column(tmp_path):
    cycle = tmp_path / "steep.csv"
    cycle.write_text("time_s,speed_m_s,grade_percent\n0,0,0\n1,1,2\n2,1,45\n")
    out = hevesim("fuds", "--truck", "hybrid", "--cycle", cycle, check=False)
    assert out.returncode != 0
    assert 'line 4: column "grade_percent": a grade of +45.0 % is steeper than ±30 %' in out.stderr, out.stderr


def test_a_dataframe_route_runs_from_python_as_its_csv_does(tmp_path):
    import hevesim as hv

    time, speed, grade = steady_40_mph(0.02)
    frame = pd.DataFrame({"time_s": time, "speed_m_s": speed, "grade": grade})
    r = hv.run(truck="conventional", cycle=frame, raw=True)
    summary, _ = run(tmp_path, "csv", "conventional", write_cycle(tmp_path / "c.csv", time, speed, grade=grade), "--raw")
    assert r.summary["climb_m"] == pytest.approx(summary["climb_m"]) and r.summary["climb_m"] > 50
    assert r.summary["fuel_kg"] == summary["fuel_kg"]


def peak_memory_kb(*args):
    """Peak resident memory of one hevesim run [kB], measured in a fresh process."""
    script = ("import resource, subprocess, sys; subprocess.run(sys.argv[1:], check=True, capture_output=True); "
              "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)")
    out = subprocess.run([sys.executable, "-c", script, str(HEVESIM), *map(str, args), "--fmu-dir", str(FMU_DIR)],
                         capture_output=True, text=True, check=True)
    return int(out.stdout)


def test_the_long_haul_route_streams_its_results_in_memory_flat_in_the_length_of_the_run(tmp_path):
    # The same 83,043 points of road, once as the 23 h route and once squeezed into 830 s: the
    # cycle held in memory is the same, the run 100 times shorter. Results stream to the CSV,
    # so the two runs' peak memory must be the same.
    variables = "vehicle.speed,vehicle.distance,vehicle.grade_power,engine.fuel_rate"
    route = pd.read_csv(DATA / "cycle_long_haul_grade_1hz.csv", comment="#")
    squeezed = write_cycle(tmp_path / "squeezed.csv", route.time_s / 100.0, route.speed_m_s, grade=route.grade)
    memory = {}
    for name, cycle in (("long_haul", "long_haul"), ("squeezed", squeezed)):
        memory[name] = peak_memory_kb("fuds", "--truck", "conventional", "--cycle", cycle, "--vars", variables, "--raw",
                                      "--output", tmp_path / f"{name}.out.csv", "--json", tmp_path / f"{name}.json")
    summary = json.loads((tmp_path / "long_haul.json").read_text())
    assert summary["miles"] == pytest.approx(500.0, rel=0.01)
    assert summary["climb_m"] - summary["descent_m"] == pytest.approx(-26.0, abs=1.0)
    assert abs(summary["audit"]["residual_fraction"]) < 0.005
    rows = sum(1 for _ in open(tmp_path / "long_haul.out.csv"))
    assert rows == pytest.approx(830_420, abs=2)
    # docs/cycles-and-routes.md's long-haul figure for this truck is this run's (issue 41).
    table = (DATA.parent / "docs" / "cycles-and-routes.md").read_text().splitlines()
    printed = next(line for line in table if line.startswith("| conventional (V8) |")).split("|")[4]
    assert abs(float(printed) - summary["mpg"]) <= 0.005 + 1e-9, (printed, summary["mpg"])
    assert memory["long_haul"] < 1.10 * memory["squeezed"], memory


def test_a_simplified_run_that_leaves_the_soc_grid_is_void_not_compared(tmp_path):
    # The long haul's first 100 minutes: the simplified model's rules run the pack below the
    # DP's SOC grid (0.4-0.8), where the model has no pack; their fuel is then no comparison.
    lines = (DATA / "cycle_long_haul_grade_1hz.csv").read_text().splitlines()[:6003]
    cycle = tmp_path / "first_hours.csv"
    cycle.write_text("\n".join(lines) + "\n")
    js = tmp_path / "dp.json"
    out = hevesim("dp", "--cycle", cycle, "--soc-points", 201, "--json", js)
    study = json.loads(js.read_text())
    assert study["dp"]["soc_end"] >= 0.6 - 1e-9
    assert study["rules"]["outside_grid_stages"] > 0 and study["rules"]["soc_end"] < 0.4
    assert "DP over the rules like for like: the rules' run is void: its SOC left the model's grid" in out.stdout
    assert "DP over the rules like for like (same start and end SOC)" not in out.stdout


def test_the_published_hills_column_is_what_the_hills_cycle_gives(tmp_path):
    """docs/cycles-and-routes.md's hills column, each figure a run of data/cycle_udds_hills_1hz.csv
    at its printed precision (issue 41: a figure the code no longer gives fails the suite): the
    conventional truck, the rules and ECMS charge-balanced, and the DP replaying `hevesim dp`'s
    policy for that cycle; each run trusted."""
    cycle = DATA / "cycle_udds_hills_1hz.csv"
    policy = tmp_path / "hills.bin"
    hevesim("dp", "--cycle", cycle, "--plan-only", "--policy", policy)
    runs = {"conventional (V8)": ("conventional", "conventional"), "hybrid, the paper's rules": ("hybrid", "rule-based"),
            "hybrid, adaptive ECMS": ("hybrid", "ecms"), "hybrid, DP, its plan on the truck replayed": ("hybrid", "dp")}
    table = (DATA.parent / "docs" / "cycles-and-routes.md").read_text().splitlines()
    assert "76 m of climb" in next(line for line in table if line.startswith("| MPG |"))
    for label, (truck, strategy) in runs.items():
        summary = tmp_path / f"{strategy}.json"
        extra = ("--set", f"controller.dp_policy_file={policy}") if strategy == "dp" else ()
        hevesim("fuds", "--truck", truck, "--strategy", strategy, "--cycle", cycle, "--json", summary, *extra)
        s = json.loads(summary.read_text())
        mpg = s["charge_balance"]["mpg"] if truck == "hybrid" else s["mpg"]
        assert s["trusted"], (label, s.get("failed_checks"))
        assert s["climb_m"] == pytest.approx(76.3, abs=0.05)
        printed = next(line for line in table if line.startswith(f"| {label} |")).split("|")[3].strip()
        assert abs(float(printed) - mpg) <= 0.005 + 1e-9, (label, printed, mpg)


def test_the_published_long_haul_hybrid_figures_are_their_runs_and_the_rules_run_is_the_codes(tmp_path):
    """docs/cycles-and-routes.md's long-haul figures for the hybrids are the summaries in
    docs/studies/long_haul/ (`hevesim fuds --cycle long_haul --json` for the rules and ECMS, and
    for the DP replaying `hevesim dp --cycle long_haul --plan-only --model-plan --policy`'s
    policy), at their printed precision, the DP's marked as not trusted as its summary says
    (issue 41); and the code still gives the rules' run: its run from SOC 0.6 is made again
    here and burns the summary's fuel (the DP's and ECMS's take minutes more)."""
    table = (DATA.parent / "docs" / "cycles-and-routes.md").read_text().splitlines()
    runs = DATA.parent / "docs" / "studies" / "long_haul"
    for label, name in [("hybrid, the paper's rules", "rules"), ("hybrid, adaptive ECMS", "ecms"),
                        ("hybrid, DP, its plan on the truck replayed", "dp")]:
        s = json.loads((runs / f"{name}.json").read_text())
        cell = next(line for line in table if line.startswith(f"| {label} |")).split("|")[4].strip()
        assert abs(float(cell.split()[0]) - s["charge_balance"]["mpg"]) <= 0.005 + 1e-9, (label, cell)
        assert ("not trusted" in cell) == (not s["trusted"]), (label, cell, s["trusted"])
    summary = tmp_path / "rules.json"
    hevesim("fuds", "--truck", "hybrid", "--strategy", "rule-based", "--cycle", "long_haul", "--raw", "--json", summary)
    assert json.loads(summary.read_text())["fuel_kg"] == pytest.approx(json.loads((runs / "rules.json").read_text())["fuel_kg"], rel=1e-9)
