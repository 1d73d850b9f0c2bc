"""hevesim as a new user meets it (issue 17): finding parameters, names that are nearly right,
parameters that follow each other, the strategies' spellings, and the files it writes."""

import json
import math
import os
import stat
import subprocess
import xml.etree.ElementTree as ET
import zipfile

import pytest
from fmpy import read_model_description

from conftest import FMU_DIR, FMUS, HEVESIM

SHORT_CYCLE = "time_s,speed_mph\n0,0\n10,20\n30,20\n40,0\n50,0\n"


def run(*args):
    return subprocess.run([str(HEVESIM), *map(str, args)], capture_output=True, text=True, timeout=600)


def ok(*args):
    out = run(*args)
    assert out.returncode == 0, out.stderr
    return out


@pytest.mark.parametrize("truck", ["conventional", "hybrid"])
def test_params_lists_every_parameter_of_every_fmu_with_its_unit_and_range(truck):
    listed = {p["name"]: p for p in json.loads(ok("params", "--truck", truck, "--json", "--fmu-dir", FMU_DIR).stdout)}
    components = ["controller", "engine", "driveline", "vehicle"] + (["motor", "battery"] if truck == "hybrid" else [])
    for c in components:
        md = read_model_description(str(FMU_DIR / f"{c}.fmu"))
        for v in (v for v in md.modelVariables if v.causality == "parameter"):
            p = listed[f"{c}.{v.name}"]
            assert p["description"] == (v.description or "")
            assert p["unit"] == (v.unit if v.type == "Real" else None), v.name
            if v.min is not None:
                assert p["min"] == pytest.approx(float(v.min))
    assert not any(n.split(".")[0] not in components for n in listed), "only this truck's components"
    # The truck's own settings are its values; the FMU's start values stay the defaults.
    if truck == "hybrid":
        assert (listed["engine.cylinders"]["value"], listed["engine.cylinders"]["default"]) == ("6", "8")
    assert listed["controller.vehicle_sprung_mass"]["linked"] == "copies vehicle.sprung_mass"
    assert "cylinders" in listed["engine.inertia"]["linked"]
    assert listed["vehicle.total_mass"]["unit"] == "kg"


def test_params_of_one_component_and_a_misspelt_one():
    table = ok("params", "vehicle", "--fmu-dir", FMU_DIR).stdout
    assert "sprung_mass" in table and "6581.6" in table and "total_mass" in table
    assert "engine" not in table.split("Set any")[0]
    out = run("params", "vehical", "--fmu-dir", FMU_DIR)
    assert out.returncode != 0 and 'did you mean "vehicle"' in out.stderr, out.stderr


@pytest.mark.parametrize("setting, hint", [
    ("vehicle.mass=9000", ['"sprung_mass"', "vehicle.total_mass"]),
    ("vehical.sprung_mass=9000", ['did you mean "vehicle"', "the system has"]),
    ("engine.cylindres=6", ['did you mean "cylinders"']),
    ("vehicle.sprung_mass=abc", ['component "vehicle", parameter "sprung_mass"', 'cannot take the text "abc"']),
])
def test_a_nearly_right_name_gets_a_suggestion_in_the_models_words(setting, hint, tmp_path):
    out = run("fuds", "--truck", "hybrid", "--raw", "--set", setting, "--fmu-dir", FMU_DIR)
    assert out.returncode != 0
    for h in hint:
        assert h in out.stderr, out.stderr
    assert "String(" not in out.stderr, "values are shown as a person wrote them"


def ssd_parameters(ssp):
    """component -> {parameter: value} of a packed .ssp."""
    root = ET.fromstring(zipfile.ZipFile(ssp).read("SystemStructure.ssd"))
    out = {}
    for comp in root.iter():
        if comp.tag.endswith("}Component"):
            values = {}
            for p in comp.iter():
                if p.tag.endswith("}Parameter"):
                    value = next(iter(p))
                    values[p.get("name")] = value.get("value")
            out[comp.get("name")] = values
    return out


def test_controller_copies_follow_the_plant_unless_set(tmp_path):
    ssp = tmp_path / "heavy.ssp"
    ok("pack-ssp", "--truck", "hybrid", "--set", "vehicle.total_mass=9000", "--set", "motor.scale=2",
       "--set", "engine.cylinders=4", ssp, "--fmu-dir", FMU_DIR)
    p = ssd_parameters(ssp)
    unsprung = 430.9 + 244.9
    assert float(p["vehicle"]["sprung_mass"]) == pytest.approx(9000 - unsprung)
    # Every copy is the plant's value, whatever set it: an override, a rule, the truck itself.
    assert float(p["controller"]["vehicle_sprung_mass"]) == float(p["vehicle"]["sprung_mass"])
    assert float(p["controller"]["motor_scale"]) == 2
    assert int(p["controller"]["engine_cylinders"]) == 4
    assert int(p["controller"]["driveline_ratio_set"]) == int(p["driveline"]["ratio_set"]) == 2
    assert float(p["engine"]["inertia"]) == pytest.approx(1.70 * 4 / 8 + 0.109), "the inertia follows the cylinders"
    assert "total_mass" not in p["vehicle"], "the alias is hevesim's, not the FMU's"
    # Set by hand to another value, a copy is kept and named on stderr.
    ssp = tmp_path / "hand.ssp"
    out = ok("pack-ssp", "--truck", "hybrid", "--set", "motor.scale=2", "--set", "controller.motor_scale=1.5", ssp,
             "--fmu-dir", FMU_DIR)
    assert float(ssd_parameters(ssp)["controller"]["motor_scale"]) == 1.5
    assert "controller.motor_scale is set to 1.5 but motor.scale is 2" in out.stderr, out.stderr
    # Nothing set: the copies of parameters the truck leaves alone stay at the FMUs' own values.
    ssp = tmp_path / "plain.ssp"
    ok("pack-ssp", "--truck", "hybrid", ssp, "--fmu-dir", FMU_DIR)
    assert "vehicle_sprung_mass" not in ssd_parameters(ssp)["controller"]


def test_a_heavier_truck_burns_more_and_its_driver_still_follows_the_cycle(tmp_path):
    cycle = tmp_path / "short.csv"
    cycle.write_text(SHORT_CYCLE)
    base, heavy = tmp_path / "base.json", tmp_path / "heavy.json"
    ok("fuds", "--truck", "conventional", "--cycle", cycle, "--json", base, "--fmu-dir", FMU_DIR)
    ok("fuds", "--truck", "conventional", "--cycle", cycle, "--set", "vehicle.total_mass=11000", "--json", heavy, "--fmu-dir", FMU_DIR)
    b, h = (json.loads(p.read_text()) for p in (base, heavy))
    assert h["fuel_kg"] > 1.1 * b["fuel_kg"]
    assert h["max_tracked_error_mph"] < 2.0, "the driver expects the heavier truck"


@pytest.mark.parametrize("spelling", ["rule-based", "rule_based"])
def test_both_spellings_of_a_strategy_and_no_hybrid_strategy_on_the_conventional_truck(spelling, tmp_path):
    cycle = tmp_path / "short.csv"
    cycle.write_text(SHORT_CYCLE)
    ok("fuds", "--truck", "hybrid", "--raw", "--strategy", spelling, "--cycle", cycle, "--fmu-dir", FMU_DIR)
    out = run("fuds", "--truck", "conventional", "--strategy", spelling, "--cycle", cycle, "--fmu-dir", FMU_DIR)
    assert out.returncode != 0 and "no motor or battery" in out.stderr, out.stderr
    runs = tmp_path / "runs.json"
    runs.write_text(json.dumps([{"name": "a", "truck": "hybrid", "strategy": spelling, "cycle": str(cycle), "raw": True}]))
    ok("batch", runs, "--out", tmp_path / "batch", "--fmu-dir", FMU_DIR)


def test_results_carry_units_are_readable_by_others_and_folders_are_not_made_unasked(tmp_path):
    cycle = tmp_path / "short.csv"
    cycle.write_text(SHORT_CYCLE)
    missing = tmp_path / "no" / "such"
    out = run("fuds", "--truck", "hybrid", "--raw", "--cycle", cycle, "--output", missing / "r.csv", "--fmu-dir", FMU_DIR)
    assert out.returncode != 0 and "does not exist" in out.stderr, out.stderr
    assert not missing.exists()
    csv, summary = missing / "r.csv", missing / "r.json"
    ok("fuds", "--truck", "hybrid", "--raw", "--cycle", cycle, "--output", csv, "--json", summary, "--mkdir", "--fmu-dir", FMU_DIR)
    header = csv.read_text().splitlines()[0].split(",")
    assert header[0] == "time [s]"
    assert "vehicle.speed [m/s]" in header and "engine.fuel_used [kg]" in header and "battery.soc" in header
    assert "driveline.gear" in header, "integers carry no unit"
    umask = os.umask(0)
    os.umask(umask)
    for f in (csv, summary):
        assert stat.S_IMODE(f.stat().st_mode) == 0o666 & ~umask, f
    # The summary names the cycle the controller ran, also when an override chose it.
    other = tmp_path / "via_set.json"
    ok("fuds", "--truck", "conventional", "--set", f"controller.cycle={cycle}", "--json", other, "--fmu-dir", FMU_DIR)
    assert json.loads(other.read_text())["cycle"] == str(cycle)
    assert math.isclose(json.loads(other.read_text())["duration"], 50.0)


def test_the_binary_carries_its_fmus_and_runs_from_any_folder(tmp_path):
    cycle = tmp_path / "short.csv"
    cycle.write_text(SHORT_CYCLE)
    env = {k: v for k, v in os.environ.items() if k != "HEVESIM_FMU_DIR"}
    env["XDG_CACHE_HOME"] = str(tmp_path / "cache")
    out = subprocess.run([str(HEVESIM), "fuds", "--truck", "conventional", "--cycle", str(cycle)],
                         capture_output=True, text=True, cwd=tmp_path, env=env, timeout=600)
    assert out.returncode == 0, out.stderr
    unpacked = list((tmp_path / "cache" / "hevesim").glob("fmus-*/*.fmu"))
    # Every unit it was built with: the truck's six and the Li-ion pack.
    assert sorted(p.name for p in unpacked) == sorted(f"{c}.fmu" for c in FMUS)
    # --fmu-dir still overrides, and a wrong one is named with the ways to give the right one.
    out = subprocess.run([str(HEVESIM), "fuds", "--truck", "conventional", "--fmu-dir", str(tmp_path)],
                         capture_output=True, text=True, cwd=tmp_path, env=env, timeout=60)
    assert out.returncode != 0 and "--fmu-dir" in out.stderr and "HEVESIM_FMU_DIR" in out.stderr, out.stderr


def test_run_takes_a_single_fmu_and_records_its_outputs_with_units(tmp_path):
    csv = tmp_path / "battery.csv"
    out = ok("run", FMU_DIR / "battery.fmu", "--stop", 10, "--output", csv)
    assert "1000 steps to t = 10 s" in out.stdout
    header = csv.read_text().splitlines()[0].split(",")
    assert header[0] == "time [s]" and "battery.soc" in header and "battery.terminal_voltage [V]" in header


def test_errors_lead_with_the_models_words(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("time_s,speed_m_s\n0,0\n1,1\n1,2\n")
    out = run("fuds", "--truck", "conventional", "--cycle", bad, "--fmu-dir", FMU_DIR)
    first = out.stderr.strip().splitlines()[0]
    assert out.returncode != 0 and "line 4" in first and "time must rise" in first, out.stderr
    assert "fmi2GetReal returned fmi2Error" in out.stderr.splitlines()[-1], "the FMI detail comes last"
    out = run("fuds", "--truck", "conventional", "--cycle", tmp_path / "nowhere.csv", "--fmu-dir", FMU_DIR)
    assert "no such file" in out.stderr and "time_s" in out.stderr, out.stderr


def test_fuds_records_the_variables_asked_for_and_batch_takes_one_setting_as_a_string(tmp_path):
    cycle = tmp_path / "short.csv"
    cycle.write_text(SHORT_CYCLE)
    csv = tmp_path / "r.csv"
    ok("fuds", "--truck", "hybrid", "--raw", "--cycle", cycle, "--output", csv, "--vars", "vehicle.speed,motor.torque,driveline.gear", "--fmu-dir", FMU_DIR)
    assert csv.read_text().splitlines()[0] == "time [s],vehicle.speed [m/s],motor.torque [N.m],driveline.gear"
    runs = tmp_path / "runs.json"
    runs.write_text(json.dumps([{"name": "heavy", "truck": "conventional", "cycle": str(cycle), "set": "vehicle.total_mass=11000"},
                                {"name": "plain", "truck": "conventional", "cycle": str(cycle), "set": []}]))
    out = ok("batch", runs, "--out", tmp_path / "b", "--fmu-dir", FMU_DIR).stdout
    assert "heavy" in out and "plain" in out and "MPG" in out, out
    heavy, plain = (json.loads((tmp_path / "b" / f"{n}.json").read_text()) for n in ("heavy", "plain"))
    assert heavy["fuel_kg"] > plain["fuel_kg"]


def test_run_takes_parameters_with_suggestions():
    out = run("run", FMU_DIR / "battery.fmu", "--stop", 1, "--set", "battery.soc_initail=0.8")
    assert out.returncode != 0 and 'did you mean "soc_initial"' in out.stderr, out.stderr


def test_help_names_the_cycles_units_and_where_fmus_come_from():
    fuds = ok("fuds", "--help").stdout
    for text in ["udds_hdv", "accel_0_60", "time_s", "speed_mph", "Communication step [s]", "HEVESIM_FMU_DIR", "hevesim params"]:
        assert text in fuds, text
    assert "DP" in ok("table1", "--help").stdout


def test_dp_prints_a_table_and_writes_json_on_request(tmp_path):
    result = tmp_path / "dp.json"
    out = ok("dp", "--soc-points", 101, "--torque-levels", 11, "--json", result, "--fmu-dir", FMU_DIR).stdout
    lines = out.splitlines()
    assert lines[0].startswith("DP on the simplified hybrid") and any(l.startswith("the paper's rules") for l in lines), out
    study = json.loads(result.read_text())
    assert {"dp", "rules", "dp_at_rules_soc", "dp_fuel_only"} <= study.keys()
    assert f"{study['dp']['mpg']:.2f}" in out


def test_dp_plan_only_solves_the_plan_the_study_solves_and_nothing_beside_it(tmp_path):
    args = ("--cycle", "hwfet", "--soc-points", 101, "--torque-levels", 11, "--fmu-dir", FMU_DIR)
    full, alone = tmp_path / "full.json", tmp_path / "alone.json"
    ok("dp", *args, "--json", full)
    out = ok("dp", *args, "--plan-only", "--json", alone).stdout
    plan, study = json.loads(alone.read_text()), json.loads(full.read_text())
    assert set(plan) == {"dp", "on_truck"}, plan.keys()
    for key in ("fuel_kg", "soc_end", "shifts", "engine_starts", "meets_end_soc"):
        assert plan["dp"][key] == study["dp"][key], key
    assert "DP, back to the start SOC" in out and "the paper's rules" not in out, out


def test_a_truck_that_cannot_follow_its_cycle_says_how_far_short_and_where(tmp_path):
    """Trusted, rightly (full pedal was not enough), but the summary says how far the truck fell
    short and when (issue 27)."""
    cycle = tmp_path / "sprint.csv"
    cycle.write_text("time_s,speed_mph\n0,0\n10,50\n40,50\n50,0\n60,0\n")
    summary = tmp_path / "s.json"
    out = ok("fuds", "--truck", "conventional", "--cycle", cycle, "--json", summary, "--fmu-dir", FMU_DIR)
    s = json.loads(summary.read_text())
    f = s["shortfall"]
    assert s["trusted"] and f["mph"] > 10 and 5 < f["time_s"] < 30 and f["full_pedal_seconds"] > 5, f
    assert f["cycle_speed_mph"] == pytest.approx(50, abs=1)
    assert "full pedal      not enough for" in out.stdout
    # Shifts that timed out or were dropped are counted (none here).
    assert (s["shifts_timed_out"], s["shifts_dropped"]) == (0, 0)


def test_a_step_beyond_the_verified_ones_is_warned_before_the_run(tmp_path):
    cycle = tmp_path / "short.csv"
    cycle.write_text(SHORT_CYCLE)
    summary = tmp_path / "s.json"
    out = run("fuds", "--truck", "conventional", "--cycle", cycle, "--step", "0.1", "--json", summary,
              "--fmu-dir", FMU_DIR)
    warning = "outside the 2.5 to 40 ms the truck is verified at"
    assert warning in out.stderr.splitlines()[0], out.stderr
    assert any(warning in w for w in json.loads(summary.read_text())["warnings"])


def test_a_step_beyond_the_verified_ones_is_warned_by_every_way_in_without_a_progress_bar(tmp_path):
    """batch and sweep (no progress bar) and Python warn before running as fuds does (issue 41)."""
    import warnings
    import hevesim
    cycle = tmp_path / "short.csv"
    cycle.write_text(SHORT_CYCLE)
    warning = "outside the 2.5 to 40 ms the truck is verified at"
    runs = tmp_path / "runs.json"
    runs.write_text(json.dumps([{"name": "coarse", "truck": "conventional", "cycle": str(cycle), "step": 0.05}]))
    out = ok("batch", runs, "--out", tmp_path / "batch", "--fmu-dir", FMU_DIR)
    assert f'run "coarse": a 0.05 s communication step is {warning}' in out.stderr, out.stderr
    study = tmp_path / "study.toml"
    study.write_text(f'truck = "conventional"\nstrategies = ["conventional"]\ncycles = ["{cycle}"]\nstep = 0.05\n'
                     '[design]\nkind = "factorial"\n[design.factors]\n'
                     '"vehicle.total_mass" = { from = 7000, to = 7500, levels = 2 }\n')
    out = run("sweep", study, "--dry-run", "--out", tmp_path / "sweep", "--fmu-dir", FMU_DIR)
    assert warning in out.stderr, (out.stdout, out.stderr)
    with warnings.catch_warnings(record=True) as said:
        warnings.simplefilter("always")
        hevesim.run(truck="conventional", cycle=str(cycle), step=0.05, fmu_dir=FMU_DIR)
    assert any(warning in str(w.message) for w in said), [str(w.message) for w in said]


def test_an_infinite_fuel_economy_is_named_not_passed_as_a_number(tmp_path):
    """A crawl the motor alone carries burns no fuel: its raw MPG is infinite, which the run
    says instead of reporting it as a figure like any other (issue 27)."""
    cycle = tmp_path / "crawl.csv"
    cycle.write_text("time_s,speed_mph\n0,0\n10,5\n30,5\n40,0\n50,0\n")
    out = run("fuds", "--truck", "hybrid", "--raw", "--cycle", cycle, "--fmu-dir", FMU_DIR)
    assert out.returncode == 0, out.stderr
    assert "the fuel economy is inf MPG: 0 kg of fuel" in out.stderr, out.stderr
