"""Power management beyond the paper over whole cycles: adaptive ECMS and the rules learned from
the DP, each against the paper's rules, charge-balanced."""

import json
import subprocess

import pytest
from fmpy import read_model_description

import hevesim
from conftest import DATA, FMU_DIR, HEVESIM, fmu_path


def test_ecms_is_charge_sustaining_on_its_own_over_fuds():
    r = hevesim.run(truck="hybrid", strategy="ecms", fmu_dir=FMU_DIR).summary
    b = r["charge_balance"]
    assert b["raw_within_j2711"] and abs(b["raw_net_energy_fraction"]) <= 0.01, b
    assert r["trusted"] and r["max_tracked_error_mph"] < 1.0 and abs(r["audit"]["residual_fraction"]) < 5e-3


def test_the_learned_rules_are_the_fit_of_the_dp_and_run_charge_balanced(tmp_path):
    out = tmp_path / "learned.json"
    printed = subprocess.run([str(HEVESIM), "learn", "--output", str(out), "--fmu-dir", str(FMU_DIR)],
                             capture_output=True, text=True, check=True).stdout
    assert "engine on/off as the DP in" in printed
    fit = json.loads(out.read_text())
    assert fit["fit"]["on_off_agreement"] > 0.85, fit["fit"]
    # The controller's defaults are this fit: refitting on the same physics gives them back.
    md = read_model_description(str(fmu_path("controller")))
    start = {v.name: float(v.start) for v in md.modelVariables if v.name.startswith("learned_")}
    for name, value in fit["parameters"].items():
        assert start[name.split(".", 1)[1]] == pytest.approx(value, rel=1e-3, abs=1.0), name
    r = hevesim.run(truck="hybrid", strategy="learned", fmu_dir=FMU_DIR).summary
    assert r["trusted"] and r["charge_balance"]["method"] == "regression"


def test_the_fidelity_check_books_the_model_and_the_truck_alike_and_says_what_misses(tmp_path):
    # The first 300 s of FUDS (its first hill) as a cycle file.
    rows = [line.split(",") for line in (DATA / "cycle_udds_1hz.csv").read_text().splitlines()
            if line and not line.startswith("#")][1:302]
    cycle = tmp_path / "part.csv"
    cycle.write_text("time_s,speed_mph\n" + "\n".join(f"{r[0]},{r[1]}" for r in rows) + "\n")
    out = subprocess.run([str(HEVESIM), "fidelity", "--cycle", str(cycle), "--soc-points", "401",
                          "--torque-levels", "21", "--json", str(tmp_path / "f.json"),
                          "--stages", str(tmp_path / "stages"), "--fmu-dir", str(FMU_DIR)],
                         capture_output=True, text=True, check=True).stdout
    f = json.loads((tmp_path / "f.json").read_text())
    names = [p["name"] for p in f["pairs"]]
    assert names[:3] == ["rule-based", "ECMS", "learned rules"] and len(names) == 5, names
    # The plan on the truck is its replay's, to the bit.
    r = f["replay"]
    assert r["plan_fuel_kg"] == r["replay"]["fuel_kg"] and r["plan_soc_end"] == r["replay"]["soc_end"], r
    for p in f["pairs"]:
        for side in ("model", "truck"):
            e = p[side]["energy"]
            into = e["fuel"] + e["starter"] + e["battery_out"] + e["unmet"]
            out_terms = sum(v for k, v in e.items() if k not in ("fuel", "starter", "battery_out", "unmet"))
            assert abs(into - out_terms) < 2e-3 * e["fuel"], (p["name"], side, into - out_terms)
            assert abs(p[side]["fuel_kg"] * 43.0e6 - e["fuel"]) < 1.0
        # The same road on both sides: the trace's aero and rolling within 1 %.
        for term in ("aero", "rolling"):
            assert p["model"]["energy"][term] == pytest.approx(p["truck"]["energy"][term], rel=0.01), (p["name"], term)
    assert ("Every pair and margin meets its target." in out) or ("Misses (" in out), out
    stages = (tmp_path / "stages" / "rule-based.csv").read_text().splitlines()
    assert len(stages) == 301 and stages[0].startswith("time [s],model soc [1],truck soc [1]"), stages[:2]


def test_a_climb_the_truck_cannot_hold_is_compared_by_the_dps_objective_and_its_unreachable_end_soc_said(tmp_path):
    # 40 mph up 8 % for a minute, then a stop: no control holds the trace, and no stop charges.
    cycle = tmp_path / "climb.csv"
    cycle.write_text("time_s,speed_mph,grade_percent\n0,0,0\n30,40,8\n90,40,8\n120,0,0\n130,0,0\n")
    run = subprocess.run([str(HEVESIM), "--strict", "dp", "--cycle", str(cycle), "--model-plan",
                          "--json", str(tmp_path / "dp.json"), "--fmu-dir", str(FMU_DIR)],
                         capture_output=True, text=True)
    assert run.returncode == 2, run.stderr
    assert "not charge-sustaining" in run.stderr, run.stderr
    d = json.loads((tmp_path / "dp.json").read_text())
    assert d["dp"]["meets_end_soc"] is False and d["dp"]["soc_target"] == 0.6, d["dp"]
    assert d["dp_at_rules_soc"]["meets_end_soc"] is True
    rules, dp = d["rules"], d["dp_at_rules_soc"]
    # The DP delivers more of the climb than the rules and is ahead on its objective; fuel alone
    # is not the comparison, and the line says so.
    assert rules["shortfall_j"] - dp["shortfall_j"] > 1e5, (rules, dp)
    assert dp["cost_kg"] < rules["cost_kg"], (rules, dp)
    assert "like for like (same start and end SOC): -" in run.stdout and "by the objective" in run.stdout, run.stdout
