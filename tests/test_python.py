"""The Python package (python/, built by tests/run with maturin): the same runs as the command
line, to the last digit, with DataFrames, errors in the model's words, and runs in threads."""

import json
import subprocess
import threading

import pandas as pd
import pytest

import hevesim
from conftest import FMU_DIR, HEVESIM

SHORT = pd.DataFrame({"time_s": [0, 10, 30, 40, 50], "speed_mph": [0, 20, 20, 0, 0]})


def test_a_run_equals_the_command_line_to_the_last_digit(tmp_path):
    summary = tmp_path / "cli.json"
    subprocess.run([str(HEVESIM), "fuds", "--truck", "hybrid", "--raw", "--json", str(summary), "--fmu-dir", str(FMU_DIR)], check=True, capture_output=True)
    cli = json.loads(summary.read_text())
    r = hevesim.run(truck="hybrid", raw=True, fmu_dir=FMU_DIR)
    for key in ("fuel_kg", "miles", "soc_end", "shifts", "engine_starts", "net_battery_energy"):
        assert r.summary[key] == cli[key], key
    assert r.audit["residual_fraction"] == cli["audit"]["residual_fraction"]
    df = r.to_pandas()
    assert df.columns[0] == "time [s]" and "vehicle.speed [m/s]" in df.columns and "battery.soc" in df.columns
    assert df["engine.fuel_used [kg]"].iloc[-1] == pytest.approx(r.summary["fuel_kg"], rel=1e-6)
    assert len(df) == pytest.approx(1369 / 0.1, abs=2)


def test_a_dataframe_cycle_equals_the_same_csv(tmp_path):
    csv = tmp_path / "short.csv"
    SHORT.to_csv(csv, index=False)
    a = hevesim.run(truck="conventional", cycle=SHORT, fmu_dir=FMU_DIR)
    b = hevesim.run(truck="conventional", cycle=csv, fmu_dir=FMU_DIR)
    assert a.summary["fuel_kg"] == b.summary["fuel_kg"] and a.summary["duration"] == 50
    bad = pd.DataFrame({"time_s": [0, 1, 1], "speed_m_s": [0, 1, 2]})
    with pytest.raises(ValueError, match="time must rise"):
        hevesim.run(truck="conventional", cycle=bad, fmu_dir=FMU_DIR)


def test_a_bad_parameter_raises_with_a_suggestion():
    with pytest.raises(ValueError, match='did you mean "sprung_mass"'):
        hevesim.run(truck="hybrid", cycle=SHORT, params={"vehicle.mass": 9000}, fmu_dir=FMU_DIR)
    with pytest.raises(ValueError, match="rule-based"):
        hevesim.run(truck="hybrid", strategy="rules", fmu_dir=FMU_DIR)


def test_two_threads_in_parallel_equal_two_serial_runs():
    settings = [{"vehicle.total_mass": 8000}, {"motor.scale": 1.5}]
    serial = [hevesim.run(truck="hybrid", raw=True, params=p, fmu_dir=FMU_DIR).summary["fuel_kg"] for p in settings]
    parallel = [None, None]

    def one(k):
        parallel[k] = hevesim.run(truck="hybrid", raw=True, params=settings[k], fmu_dir=FMU_DIR).summary["fuel_kg"]

    threads = [threading.Thread(target=one, args=(k,)) for k in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert parallel == serial and serial[0] != serial[1]


def test_params_is_a_table_with_units_and_the_package_runs_from_any_folder(tmp_path, monkeypatch):
    table = hevesim.params("hybrid", fmu_dir=FMU_DIR)
    row = table.set_index("name").loc["vehicle.sprung_mass"]
    assert row["unit"] == "kg" and float(row["value"]) == 6581.6
    assert table.set_index("name").loc["controller.vehicle_sprung_mass", "linked"] == "copies vehicle.sprung_mass"
    # The extension carries its FMUs: no fmu_dir, another folder, no environment.
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("HEVESIM_FMU_DIR", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    assert hevesim.run(truck="conventional", cycle=SHORT).summary["fuel_kg"] > 0


def test_dp_and_the_launches_equal_the_command_line(tmp_path):
    result = tmp_path / "dp.json"
    subprocess.run([str(HEVESIM), "dp", "--soc-points", "101", "--torque-levels", "11", "--json", str(result), "--fmu-dir", str(FMU_DIR)], check=True, capture_output=True)
    cli = json.loads(result.read_text())
    study = hevesim.dp(soc_points=101, torque_levels=11, fmu_dir=FMU_DIR)
    for part in ("dp", "rules", "dp_at_rules_soc", "dp_fuel_only"):
        assert study[part]["fuel_kg"] == cli[part]["fuel_kg"], part
    with pytest.raises(ValueError, match="at least 2"):
        hevesim.dp(soc_points=1, fmu_dir=FMU_DIR)
    launches = hevesim.accel(fmu_dir=FMU_DIR).set_index(["test", "truck"])["seconds"]
    out = subprocess.run([str(HEVESIM), "accel", "--fmu-dir", str(FMU_DIR)], check=True, capture_output=True, text=True).stdout
    rows = {line.split()[0]: line.split()[1:] for line in out.splitlines()[1:]}
    conv, hyb = map(float, rows["0-60"][1:3])
    assert launches[("0-60 mph", "conventional")] == pytest.approx(conv, abs=0.05)
    assert launches[("0-60 mph", "hybrid")] == pytest.approx(hyb, abs=0.05)


def test_table1_equals_the_command_lines(table1_run, tmp_path):
    cli = json.loads((table1_run[1] / "table1.json").read_text())
    t = hevesim.table1(out=tmp_path, fmu_dir=FMU_DIR).set_index("truck")
    assert list(t.index) == ["conventional", "rule-based", "DP", "ECMS", "learned rules"]
    for key, row in (("conventional", "conventional"), ("rule_based", "rule-based"), ("dp", "DP"), ("ecms", "ECMS"), ("learned", "learned rules")):
        assert t.loc[row, "model [mi/gal]"] == cli["reported"][key]["mpg"]
        assert t.loc[row, "calibrated [mi/gal]"] == cli["calibrated"]["reported"][key]["mpg"]
        assert pd.isna(t.loc[row, "paper [mi/gal]"]) if key in ("ecms", "learned") else t.loc[row, "paper [mi/gal]"] == cli["paper"][key]["mpg"]
    assert t.loc["DP", "paper gain [%]"] == 33.3 and pd.isna(t.loc["conventional", "model gain [%]"])
    assert t.loc["rule-based", "model gain [%]"] == pytest.approx(100 * (t.loc["rule-based", "model [mi/gal]"] / t.loc["conventional", "model [mi/gal]"] - 1))


def test_a_result_converts_to_polars_with_the_same_columns():
    r = hevesim.run(truck="conventional", cycle=SHORT, fmu_dir=FMU_DIR)
    p = r.to_polars()
    assert p.columns == list(r.to_pandas().columns) and p.height == len(r.to_pandas())
    assert p["vehicle.speed [m/s]"].to_list() == r.to_pandas()["vehicle.speed [m/s]"].tolist()
