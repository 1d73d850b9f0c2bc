"""Design-space sweeps: `hevesim sweep study.toml` and `hevesim.sweep`, locally and on a Dask
cluster — one table of every input and output with units, physics that moves the right way
across the designs, Pareto fronts no design beats, resumption after a kill, and the same
results whichever engine ran them."""

import json
import os
import signal
import subprocess
import threading
import time

import pandas as pd
import pytest

import hevesim
from conftest import FMU_DIR, HEVESIM, ROOT

STUDY = """
name = "test sizing"
strategies = ["rule-based"]
cycles = ["udds"]
launch = true
[design.factors]
"motor.scale" = [0.8, 1.2]
"battery.module_count" = { from = 20, to = 30, levels = 2 }
"""

#: The same study as a Python dict.
STUDY_DICT = {
    "name": "test sizing",
    "strategies": ["rule-based"],
    "cycles": ["udds"],
    "launch": True,
    "design": {"factors": {"motor.scale": [0.8, 1.2],
                           "battery.module_count": {"from": 20, "to": 30, "levels": 2}}},
}

#: What must repeat exactly: everything but the wall time of each task.
def comparable(table):
    return table.drop(columns=["run_time [s]"]).reset_index(drop=True)


def sweep_cli(study, out, *extra, check=True):
    return subprocess.run([str(HEVESIM), "sweep", str(study), "--out", str(out), "--fmu-dir", str(FMU_DIR), *extra],
                          capture_output=True, text=True, check=check)


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """The test study swept once by the command line: (study file, output folder, table)."""
    folder = tmp_path_factory.mktemp("sweep")
    study = folder / "study.toml"
    study.write_text(STUDY)
    sweep_cli(study, folder / "out")
    return study, folder / "out", pd.read_csv(folder / "out" / "results.csv")


def test_the_table_has_every_design_with_units_and_physics_that_moves_the_right_way(finished):
    _, out, t = finished
    assert len(t) == 4 and set(t["strategy"]) == {"rule-based"} and set(t["cycle"]) == {"udds"}
    for column in ["motor.scale [1]", "battery.module_count [1]", "mpg [mi/gal]", "fuel [L/100 km]", "mpg_raw [mi/gal]",
                   "zero_to_sixty [s]", "pack_energy [kWh]", "motor_peak_power [kW]", "charge_balance", "trusted"]:
        assert column in t.columns, column
    assert t["trusted"].all() and (t["charge_balance"] == "regression").all()
    # The sizes come from the models: the pack's energy scales with its modules, the motor's
    # peak power with its torque scale, and the paper's motor is the 49 kW one.
    by = t.set_index(["motor.scale [1]", "battery.module_count [1]"])
    assert by.loc[(0.8, 30), "pack_energy [kWh]"] / by.loc[(0.8, 20), "pack_energy [kWh]"] == pytest.approx(1.5)
    assert by.loc[(1.2, 20), "motor_peak_power [kW]"] / by.loc[(0.8, 20), "motor_peak_power [kW]"] == pytest.approx(1.5)
    assert by.loc[(0.8, 20), "motor_peak_power [kW]"] / 0.8 == pytest.approx(49, rel=0.03)
    # A larger motor on the larger pack launches faster; L/100 km is MPG in other units.
    assert by.loc[(1.2, 30), "zero_to_sixty [s]"] < by.loc[(0.8, 30), "zero_to_sixty [s]"]
    assert (t["fuel [L/100 km]"] * t["mpg [mi/gal]"]).to_numpy() == pytest.approx(235.2146, rel=1e-5)
    # The JSON holds the same rows under the same names.
    rows = json.loads((out / "results.json").read_text())
    assert [r["mpg [mi/gal]"] for r in rows] == pytest.approx(t["mpg [mi/gal]"].tolist(), rel=1e-12)
    assert {"pareto.png", "pareto.svg", "report.md"} <= {p.name for p in out.iterdir()}


def test_no_design_beats_a_pareto_design_on_both_fuel_and_its_other_figure(finished):
    _, _, t = finished
    for flag, other in [("pareto_fuel_launch", "zero_to_sixty [s]"), ("pareto_fuel_pack", "pack_energy [kWh]")]:
        front = t[t[flag]]
        assert len(front) >= 1, flag
        for _, r in t.iterrows():
            beaten = ((t["fuel [L/100 km]"] <= r["fuel [L/100 km]"]) & (t[other] <= r[other])
                      & ((t["fuel [L/100 km]"] < r["fuel [L/100 km]"]) | (t[other] < r[other]))).any()
            assert r[flag] == (not beaten), (flag, r["design"])
    report = (finished[1] / "report.md").read_text()
    assert "## Pareto designs: fuel against 0-60 mph time" in report and "battery.module_count = 30" in report


def test_a_finished_sweep_runs_nothing_again_and_a_lost_point_is_rerun_alone(finished, tmp_path):
    study, out, table = finished
    again = sweep_cli(study, out)
    assert "4 designs, 8 tasks: 8 stored" in again.stderr and "0 to run" in again.stderr
    assert comparable(pd.read_csv(out / "results.csv")).equals(comparable(table))
    points = sorted((out / "points").glob("*.json"))
    assert len(points) == 8  # each design's FUDS run and its launch
    points[0].unlink()
    rerun = sweep_cli(study, out)
    assert "7 stored" in rerun.stderr and "1 to run" in rerun.stderr
    assert comparable(pd.read_csv(out / "results.csv")).equals(comparable(table))


def test_a_sweep_killed_mid_way_resumes_to_the_same_table(finished, tmp_path):
    study, _, table = finished
    out = tmp_path / "out"
    p = subprocess.Popen([str(HEVESIM), "sweep", str(study), "--out", str(out), "--fmu-dir", str(FMU_DIR), "--jobs", "1"],
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 60
    while len(list((out / "points").glob("*.json"))) < 2 and time.time() < deadline:
        time.sleep(0.02)
    p.send_signal(signal.SIGKILL)
    p.wait()
    kept = len(list((out / "points").glob("*.json")))
    assert 2 <= kept < 8, kept
    resumed = sweep_cli(study, out)
    assert f"{kept} stored" in resumed.stderr
    assert comparable(pd.read_csv(out / "results.csv")).equals(comparable(table))


def test_python_sweeps_equal_the_command_line(finished, tmp_path):
    s = hevesim.sweep(STUDY_DICT, out=tmp_path / "py", fmu_dir=FMU_DIR, progress=False)
    assert comparable(s.table).equals(comparable(finished[2]))
    from_file = hevesim.sweep(finished[0], out=tmp_path / "py", fmu_dir=FMU_DIR, progress=False)
    assert comparable(from_file.to_pandas()).equals(comparable(finished[2]))
    front = s.pareto("launch")
    assert front["pareto_fuel_launch"].all() and len(front) == finished[2]["pareto_fuel_launch"].sum()
    polars = s.to_polars()
    assert polars.shape == s.table.shape and polars.columns == list(s.table.columns)


def test_a_study_with_a_wrong_name_or_range_is_refused_before_anything_runs(tmp_path):
    bad = json.loads(json.dumps(STUDY_DICT))
    bad["design"]["factors"] = {"motor.scael": [1.0]}
    with pytest.raises(ValueError, match='did you mean "motor.scale"'):
        hevesim.sweep(bad, out=tmp_path / "bad", fmu_dir=FMU_DIR, progress=False)
    bad["design"]["factors"] = {"battery.soc_initial": [0.5, 1.5]}
    with pytest.raises(ValueError, match=r"battery.soc_initial from 0.5 to 1.5 leaves its range \[0, 1\]"):
        hevesim.sweep(bad, out=tmp_path / "bad", fmu_dir=FMU_DIR, progress=False)
    study = tmp_path / "bad.toml"
    study.write_text(STUDY.replace("rule-based", "rules"))
    r = sweep_cli(study, tmp_path / "bad", check=False)
    assert r.returncode == 1 and "rule-based" in r.stderr
    assert not (tmp_path / "bad" / "points").exists() or not any((tmp_path / "bad" / "points").iterdir())


def test_a_dp_design_is_solved_for_its_own_cycle_and_replayed_and_the_published_rows_are_its(tmp_path):
    """Every strategy over HWFET and the heavy-duty UDDS, the DP solved for each cycle: the
    strategy table's rows of docs/results.md and the lead-acid row of docs/swap.md are this run's
    figures at their printed precision (issue 41: the non-FUDS figures held by the suite, as the
    FUDS row is by Table 1's run)."""
    import re
    study = {"strategies": ["rule-based", "learned", "ecms", "dp"], "cycles": ["hwfet", "udds_hdv"], "launch": False,
             "design": {"factors": {"battery.module_count": [25]}}}
    t = hevesim.sweep(study, out=tmp_path / "dp", fmu_dir=FMU_DIR, progress=False).table.set_index(["cycle", "strategy"])
    assert t["trusted"].all(), t["trusted"]
    assert pd.isna(t.loc[("hwfet", "rule-based"), "dp_plan_mpg [mi/gal]"])
    # On the highway too, ECMS (causal) does better than the rules.
    assert t.loc[("hwfet", "ecms"), "mpg [mi/gal]"] > t.loc[("hwfet", "rule-based"), "mpg [mi/gal]"]
    # The replay through the six FMUs stays near its plan on the simplified model.
    assert t.loc[("hwfet", "dp"), "mpg [mi/gal]"] == pytest.approx(t.loc[("hwfet", "dp"), "dp_plan_mpg [mi/gal]"], rel=0.10)

    results = (ROOT / "docs" / "results.md").read_text()
    near = lambda printed, value: abs(float(printed) - value) <= 0.005 + 1e-9
    for prefix, cycle in [("| HWFET (", "hwfet"), ("| heavy-duty UDDS (", "udds_hdv")]:
        row = next(line for line in results.splitlines() if line.startswith(prefix))
        cells = [c.strip() for c in row.strip("|").split("|")][1:]
        for cell, strategy in zip(cells, ["rule-based", "dp", "ecms", "learned"]):
            r = t.loc[(cycle, strategy)]
            numbers = re.findall(r"\d+\.\d+|\d+", re.sub(r"\([^)]*\)", "", cell))
            assert near(numbers[0], r["mpg [mi/gal]"]), (cycle, cell, r["mpg [mi/gal]"])
            assert [int(numbers[1]), int(numbers[2])] == [r["engine_starts [1]"], r["shifts [1]"]], (cycle, cell)
        plan = re.search(r"\((\d+\.\d+)\)", cells[1]).group(1)
        assert near(plan, t.loc[(cycle, "dp"), "dp_plan_mpg [mi/gal]"]), (cycle, cells[1])
    # docs/swap.md's lead-acid row repeats them: its HWFET and heavy-duty UDDS cells too.
    row = next(line for line in (ROOT / "docs" / "swap.md").read_text().splitlines() if line.startswith("| lead-acid, 25 PB25"))
    cells = [c.strip() for c in row.strip("|").split("|")][5:11]
    wanted = [(c, s) for c in ("hwfet", "udds_hdv") for s in ("rule-based", "ecms", "dp")]
    for cell, (cycle, strategy) in zip(cells, wanted):
        assert near(cell, t.loc[(cycle, strategy), "mpg [mi/gal]"]), (row, cycle, strategy)


def test_the_highway_cycle_is_the_epa_hwfet():
    r = hevesim.run(truck="conventional", cycle="hwfet", fmu_dir=FMU_DIR)
    assert r.summary["duration"] == 765 and r.summary["cycle_miles"] == pytest.approx(10.26, abs=0.005)
    assert r.summary["rms_speed_error_mph"] < 0.5 and r.summary["trusted"]


def test_a_dask_cluster_gives_the_local_results_and_loses_no_point_when_a_worker_dies(tmp_path):
    from dask.distributed import Client, LocalCluster

    study = {"strategies": ["rule-based"], "cycles": ["udds"], "launch": False,
             "design": {"factors": {"motor.scale": [0.6, 0.7, 0.8, 0.9, 1.1, 1.2]}}}
    local = hevesim.sweep(study, out=tmp_path / "local", fmu_dir=FMU_DIR, progress=False)
    out = tmp_path / "dask"
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        before = client.run(os.getpid)
        result = {}
        thread = threading.Thread(target=lambda: result.setdefault(
            "sweep", hevesim.sweep(study, out=out, engine="dask", client=client, fmu_dir=FMU_DIR, progress=False)))
        thread.start()
        deadline = time.time() + 120
        while not list((out / "points").glob("*.json")) and time.time() < deadline:
            time.sleep(0.02)
        victim = next(iter(before.values()))
        os.kill(victim, signal.SIGKILL)
        thread.join(300)
        after = client.run(os.getpid)
    assert victim not in after.values(), "the killed worker was replaced"
    assert "sweep" in result, "the sweep finished"
    d = result["sweep"].table
    assert len(d) == 6 and d["trusted"].all()
    assert comparable(d).equals(comparable(local.table))


def test_a_design_the_models_refuse_is_a_result_with_their_words_and_the_rest_complete(tmp_path):
    study = {"strategies": ["rule-based"], "cycles": ["udds"], "launch": False,
             "design": {"factors": {"battery.ohmic_resistance": [0.006, 0.05]}}}
    s = hevesim.sweep(study, out=tmp_path / "refused", fmu_dir=FMU_DIR, progress=False)
    t = s.table.set_index("battery.ohmic_resistance [Ohm]")
    assert t.loc[0.006, "trusted"] and pd.isna(t.loc[0.006, "error"])
    assert "below every resistance of the module map" in t.loc[0.05, "error"] and pd.isna(t.loc[0.05, "mpg [mi/gal]"])
    assert not t.loc[0.05, "pareto_fuel_pack"]
    report = open(s.report).read()
    assert "## Results that failed" in report and "below every resistance of the module map" in report


def test_a_study_compares_units_each_design_running_and_planning_on_its_own(tmp_path):
    """[design.units] makes a component's unit a factor: the built-in battery against the Li-ion
    unit, each design run with its own pack, its DP planned on that pack's model, the table
    naming the unit; a parameter only one of the units has is refused before anything runs."""
    study = tmp_path / "units.toml"
    study.write_text("""
name = "packs"
strategies = ["rule-based", "dp"]
cycles = ["hwfet"]
launch = false
[design.units]
battery = ["battery", "li_ion"]
""")
    sweep_cli(study, tmp_path / "out")
    t = pd.read_csv(tmp_path / "out" / "results.csv")
    assert sorted(t["battery unit"]) == ["battery", "battery", "li_ion", "li_ion"]
    assert t["trusted"].all(), t[["battery unit", "strategy", "trusted"]]
    by = t.set_index(["battery unit", "strategy"])
    assert by.loc[("li_ion", "dp"), "pack_energy [kWh]"] < 0.4 * by.loc[("battery", "dp"), "pack_energy [kWh]"]
    for unit in ("battery", "li_ion"):
        assert by.loc[(unit, "dp"), "mpg [mi/gal]"] > by.loc[(unit, "rule-based"), "mpg [mi/gal]"]
    assert by.loc[("li_ion", "dp"), "dp_plan_mpg [mi/gal]"] != by.loc[("battery", "dp"), "dp_plan_mpg [mi/gal]"]
    # docs/swap.md's HWFET cells for the two packs at their defaults (the Li-ion unit: one
    # string at 25 °C) are these runs' at their printed precision (issue 41).
    swap = (ROOT / "docs" / "swap.md").read_text().splitlines()
    for prefix, unit in [("| lead-acid, 25 PB25", "battery"), ("| Li-ion, 1 string, 25 °C", "li_ion")]:
        cells = [c.strip() for c in next(l for l in swap if l.startswith(prefix)).strip("|").split("|")]
        for k, strategy in [(5, "rule-based"), (7, "dp")]:
            printed = float(cells[k].split()[0])
            assert abs(printed - by.loc[(unit, strategy), "mpg [mi/gal]"]) <= 0.005 + 1e-9, (prefix, strategy, cells[k])
    # A design's result is what a run of that unit gives.
    summary = tmp_path / "li_ion.json"
    subprocess.run([str(HEVESIM), "fuds", "--truck", "hybrid", "--cycle", "hwfet", "--fmu-dir", str(FMU_DIR),
                    "--fmu", "battery=li_ion", "--json", str(summary)], check=True, capture_output=True)
    # (pandas' CSV reader may round the last digit.)
    assert by.loc[("li_ion", "rule-based"), "mpg [mi/gal]"] == pytest.approx(json.loads(summary.read_text())["charge_balance"]["mpg"], rel=1e-14)
    assert "the battery's unit ∈ {battery, li_ion}" in (tmp_path / "out" / "report.md").read_text()

    bad = tmp_path / "bad.toml"
    bad.write_text(study.read_text() + '[design.factors]\n"battery.ambient_temperature" = [273.15]\n')
    r = sweep_cli(bad, tmp_path / "bad", check=False)
    assert r.returncode == 1 and "battery.ambient_temperature is not a parameter of the truck with battery = battery" in r.stderr, r.stderr


def test_a_conventional_sweep_fills_its_table_and_a_second_run_runs_nothing(tmp_path):
    """The conventional truck has no SOC: its results must store and read back (issue 41)."""
    cycle = tmp_path / "short.csv"
    cycle.write_text("time_s,speed_mph\n0,0\n10,20\n30,20\n40,0\n50,0\n")
    study = tmp_path / "study.toml"
    study.write_text(f'truck = "conventional"\nstrategies = ["conventional"]\ncycles = ["{cycle}"]\nlaunch = false\n'
                     '[design.factors]\n"vehicle.total_mass" = [7000, 7500]\n')
    first = sweep_cli(study, tmp_path / "out")
    assert "no result yet" not in first.stdout + first.stderr, first.stdout
    t = pd.read_csv(tmp_path / "out" / "results.csv")
    assert len(t) == 2 and t["soc_end [1]"].isna().all(), t
    assert t["mpg [mi/gal]"].iloc[0] > t["mpg [mi/gal]"].iloc[1] > 0, "the heavier truck burns more"
    again = sweep_cli(study, tmp_path / "out", "--dry-run")
    assert "2 stored" in again.stderr and "0 to run" in again.stderr, again.stderr


def test_the_published_li_ion_table_is_its_sweeps_results_and_they_are_the_codes(tmp_path):
    """docs/swap.md's Li-ion rows are docs/studies/li_ion_results.csv, the results of
    `hevesim sweep docs/studies/li_ion.toml --fmu battery=li_ion`, at their printed precision,
    every untrusted result marked (issue 41); and the code still gives those results: one of its
    designs away from the unit's defaults (two strings on a 0 °C day, over HWFET) is swept again
    here and must agree with the file to the last printed digit (the whole study takes two
    minutes, too long for the suite)."""
    import csv
    import re
    results = list(csv.DictReader((ROOT / "docs" / "studies" / "li_ion_results.csv").open()))
    assert len(results) == 54
    by = {(r["battery.string_count [1]"], float(r["battery.ambient_temperature [K]"]), r["cycle"], r["strategy"]): r
          for r in results}
    rows = [line for line in (ROOT / "docs" / "swap.md").read_text().splitlines() if line.startswith("| Li-ion, ")]
    assert len(rows) == 6, rows
    order = [(c, s) for c in ("udds", "hwfet", "udds_hdv") for s in ("rule-based", "ecms", "dp")]
    for line in rows:
        strings, celsius = re.match(r"\| Li-ion, (\d) strings?, (\d+) °C", line).groups()
        cells = [c.strip() for c in line.strip("|").split("|")]
        design = (strings, float(celsius) + 273.15)
        assert float(cells[1]) == pytest.approx(float(by[(*design, "udds", "dp")]["pack_energy [kWh]"]), abs=0.05 + 1e-9)
        for cell, (cycle, strategy) in zip(cells[2:], order):
            r = by[(*design, cycle, strategy)]
            assert abs(float(cell.split()[0]) - float(r["mpg [mi/gal]"])) <= 0.005 + 1e-9, (line, cycle, strategy)
            assert ("(" in cell) == (r["trusted"] != "true"), (line, cycle, strategy, r["trusted"])

    study = tmp_path / "cold.toml"
    study.write_text('truck = "hybrid"\nstrategies = ["rule-based", "ecms", "dp"]\ncycles = ["hwfet"]\nlaunch = false\n'
                     '[design.factors]\n"battery.ambient_temperature" = [273.15]\n"battery.string_count" = [2]\n')
    sweep_cli(study, tmp_path / "cold", "--fmu", "battery=li_ion")
    for r in csv.DictReader((tmp_path / "cold" / "results.csv").open()):
        published = by[("2", 273.15, "hwfet", r["strategy"])]
        for column in ("mpg [mi/gal]", "fuel [kg]", "soc_end [1]"):
            assert float(r[column]) == pytest.approx(float(published[column]), rel=1e-9), (r["strategy"], column)
