"""Power management beyond the paper over whole cycles: adaptive ECMS and the rules learned from
the DP, each against the paper's rules, charge-balanced."""

import json
import subprocess

import pytest
from fmpy import read_model_description

import hevesim
from conftest import FMU_DIR, HEVESIM, fmu_path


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
