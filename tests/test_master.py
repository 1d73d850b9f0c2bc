"""The hevesim master: another exporter's FMU, an fmpy-driven co-simulation of the whole truck
for comparison, Table 1 and the launches."""

import json
import xml.etree.ElementTree as ET
import subprocess
import sys
import zipfile

import numpy as np
import pytest
from fmpy import simulate_fmu

from conftest import FMU_DIR, HEVESIM, ROOT, build_pythonfmu, pythonfmu_host_env


def hevesim(*args, **kwargs):
    out = subprocess.run([str(HEVESIM), *map(str, args)], capture_output=True, text=True, env=kwargs.get("env"))
    assert out.returncode == 0, out.stderr
    return out.stdout


@pytest.fixture(scope="module")
def lag_fmu(tmp_path_factory):
    """A first-order lag of sin(t) made with pythonfmu, another exporter."""
    return build_pythonfmu(tmp_path_factory.mktemp("pythonfmu"), '''
        import math
        from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real

        class Lag(Fmi2Slave):
            author = "hevesim tests"
            description = "first-order lag of sin(t)"

            def __init__(self, **kwargs):
                super().__init__(**kwargs)
                self.tau = 1.0
                self.u = 0.0
                self.y = 0.0
                self.register_variable(Real("tau", causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed))
                self.register_variable(Real("u", causality=Fmi2Causality.output))
                self.register_variable(Real("y", causality=Fmi2Causality.output))

            def do_step(self, current_time, step_size):
                self.u = math.sin(current_time + step_size)
                self.y += (self.u - self.y) * step_size / self.tau
                return True
    ''')


def test_the_master_runs_an_fmu_from_another_exporter_like_fmpy(lag_fmu, tmp_path):
    ssd = tmp_path / "lag.ssd"
    ssd.write_text(f'''<?xml version="1.0"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
  xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="lag">
  <ssd:System name="s"><ssd:Elements>
    <ssd:Component name="lag" source="{lag_fmu}">
      <ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues><ssv:ParameterSet version="1.0" name="p">
        <ssv:Parameters><ssv:Parameter name="tau"><ssv:Real value="0.5"/></ssv:Parameter></ssv:Parameters>
      </ssv:ParameterSet></ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>
    </ssd:Component>
  </ssd:Elements></ssd:System>
</ssd:SystemStructureDescription>''')
    csv = tmp_path / "lag.csv"
    hevesim("run", ssd, "--stop", 5, "--step", 0.01, "--interval", 0.01, "--output", csv, "--vars", "lag.y,lag.u", env=pythonfmu_host_env())
    ours = np.genfromtxt(csv, delimiter=",", names=True)
    ref = simulate_fmu(str(lag_fmu), stop_time=5, step_size=0.01, output_interval=0.01, start_values={"tau": 0.5}, output=["y"])
    common = np.intersect1d(np.round(ours["time_s"], 6), np.round(ref["time"], 6))
    assert len(common) > 400
    y_ours = np.interp(common, ours["time_s"], ours["lagy"])
    y_ref = np.interp(common, ref["time"], ref["y"])
    assert np.max(np.abs(y_ours - y_ref)) < 1e-9
    assert abs(y_ours[-1]) > 0.1, "the lag really moved"


def test_an_fmpy_co_simulation_of_the_hybrid_agrees_with_the_master(tmp_path):
    sys.path.insert(0, str(ROOT / "tests"))
    import cosim_fmpy

    ssp = tmp_path / "hybrid.ssp"
    hevesim("pack-ssp", "--truck", "hybrid", ssp, "--fmu-dir", FMU_DIR)
    summary = tmp_path / "hybrid.json"
    hevesim("fuds", "--truck", "hybrid", "--step", 0.02, "--json", summary, "--fmu-dir", FMU_DIR)
    ours = json.loads(summary.read_text())
    order = ["controller", "engine", "motor", "driveline", "vehicle", "battery"]
    values, _ = cosim_fmpy.run(ssp, 0.02, order, probes=["engine.fuel_used", "vehicle.distance"])
    assert values["engine.fuel_used"] == pytest.approx(ours["fuel_kg"], rel=5e-3)
    assert values["vehicle.distance"] / 1609.344 == pytest.approx(ours["miles"], rel=5e-3)


def test_table1_prints_every_row_and_sane_figures(table1_run):
    out, tmp_path = table1_run
    for row in ["MPG", "fuel [gal]", "gain over conventional", "raw run from SOC 0.6", "charge balance", "fit RMS", "miles driven", "speed error", "simplified model, from 0.6", "simplified model, at the rules' SOC", "energy audit residual", "passes its own checks"]:
        assert row in out, out
    # Three columns: public data, calibrated on the conventional truck alone, the paper.
    header = next(line for line in out.splitlines() if "public data" in line)
    assert header.split() == ["public", "data", "calibrated", "(*)", "paper"], header
    t = json.loads((tmp_path / "table1.json").read_text())
    cal = t["calibrated"]
    assert cal["parameters"]["parameters"].keys() == {"engine.fuel_map_scale"}
    assert cal["reported"]["conventional"]["mpg"] == pytest.approx(10.39, abs=0.01), "the calibration fits the conventional truck"
    conv_row = next(line for line in out.splitlines() if line.startswith("conventional MPG"))
    assert conv_row.split()[2:] == [f"{t['reported']['conventional']['mpg']:.2f}", f"{cal['reported']['conventional']['mpg']:.2f}", "10.39"], conv_row
    assert "its hybrid columns are predictions, not fits" in out
    conv, rb = t["conventional"], t["rule_based"]
    assert 6.0 < conv["mpg"] < 14.0
    assert 8.0 < rb["mpg"] < 18.0 and rb["mpg"] > conv["mpg"]
    # Both hybrids charge-balanced per J2711: a regression over runs that bracket zero net
    # battery energy, with its residual stated; the table's MPG is the balanced one.
    for s in (rb, t["dp"]):
        b = s["charge_balance"]
        assert b["method"] == "regression" and len(b["points"]) >= 3, b
        assert min(p["net_energy"] for p in b["points"]) < 0 < max(p["net_energy"] for p in b["points"])
        assert abs(b["nearest_net_energy_fraction"]) <= 0.01 and b["fit_rms_kg"] < 0.005 * b["fuel_kg"], b
        assert s["trusted"], s["warnings"]
    mpg_row = next(line for line in out.splitlines() if line.startswith("MPG"))
    assert f"{rb['charge_balance']['mpg']:.2f} [12.65]" in mpg_row, mpg_row
    row = next(line for line in out.splitlines() if line.startswith("passes its own checks"))
    assert row.split()[-3:] == ["yes", "yes", "yes"], row
    for s in (conv, rb):
        assert abs(s["audit"]["residual_fraction"]) < 5e-3
        assert s["miles"] == pytest.approx(7.45, rel=0.01)
        assert s["max_tracked_error_mph"] < 1.0
    assert (tmp_path / "fuds_rule_based.csv").stat().st_size > 100_000
    dp, study = t["dp"], t["dp_prediction"]
    assert 6.0 < dp["mpg"] < 20.0 and abs(dp["audit"]["residual_fraction"]) < 5e-3
    assert abs(dp["soc_end"] - dp["soc_start"]) < 1e-3, "the replay is charge sustaining"
    assert dp["charge_balance"]["mpg"] > rb["charge_balance"]["mpg"], "replayed on the full truck, the DP beats the rules"
    plan = study["dp"]
    assert 0.6 <= plan["soc_end"] < 0.6 + 4e-4, "the DP's own plan ends at least where it began"
    # The plan carried onto the truck is what the replay through the six FMUs does, to the bit;
    # the simplified model's own plan is a few per cent more optimistic (the fidelity check).
    on_truck = study["on_truck"]
    assert dp["fuel_kg"] == on_truck["fuel_kg"] and dp["soc_end"] == on_truck["soc_end"], (dp["fuel_kg"], on_truck)
    assert dp["dp_parted_at"] is None and dp["dp_plan_stages"] == 1369
    assert 0.0 < on_truck["fuel_kg"] / plan["fuel_kg"] - 1 < 0.05, (on_truck["fuel_kg"], plan["fuel_kg"])
    fidelity = t["fidelity"]
    assert [p["name"] for p in fidelity["pairs"]][:3] == ["rule-based", "ECMS", "learned rules"]
    assert fidelity["replay"]["replay"]["fuel_kg"] == dp["fuel_kg"]
    for pair in fidelity["pairs"]:
        for side in ("model", "truck"):
            e = pair[side]["energy"]
            assert e["fuel"] == pytest.approx(pair[side]["fuel_kg"] * 43.0e6)
    assert "The simplified model against the six FMUs" in (tmp_path / "report.md").read_text()
    rules, like = study["rules"], study["dp_at_rules_soc"]
    assert like["soc_end"] >= rules["soc_end"] - 1e-9
    assert like["cost_kg"] < rules["cost_kg"] and like["fuel_kg"] < rules["fuel_kg"], "same model, same SOCs"
    # Beyond the paper, on the same simplified model: the DP also beats ECMS and the learned rules
    # between the same start and end SOCs.
    for name in ("ecms", "learned"):
        run, like = study[name], study[f"dp_at_{name}_soc"]
        assert run["infeasible_stages"] == 0 and like["soc_end"] >= run["soc_end"] - 1e-9, name
        assert like["cost_kg"] < run["cost_kg"] and like["fuel_kg"] < run["fuel_kg"], name
    assert (tmp_path / "dp_plan.csv").stat().st_size > 10_000
    # Beyond the paper: adaptive ECMS, charge sustaining on its own (J2711's 1 %), level with the
    # rules on FUDS (its held-out cycle: within 1 %), and behind the DP, the benchmark.
    ecms = t["ecms"]
    assert ecms["trusted"] and ecms["charge_balance"]["raw_within_j2711"], ecms["charge_balance"]
    reported = t["reported"]
    assert abs(reported["ecms"]["mpg"] / reported["rule_based"]["mpg"] - 1) < 0.01, reported
    assert reported["dp"]["mpg"] > reported["ecms"]["mpg"] > reported["learned"]["mpg"], reported
    assert "ECMS MPG (beyond the paper)" in out and "learned rules MPG (beyond)" in out
    assert t["learned"]["charge_balance"]["method"] == "regression" and t["learned"]["trusted"]
    figures = sorted((tmp_path / "figures").iterdir())
    stems = {"fig10_11_launch", "fig12_fuds", "fig13_rule_based_430_540", "fig14_dp_vs_rules_690_765", "fig15_bsfc_operating_points"}
    assert {f.stem for f in figures} == stems
    for stem in stems:
        png = (tmp_path / "figures" / f"{stem}.png").read_bytes()
        assert png[:8] == b"\x89PNG\r\n\x1a\n" and png[12:16] == b"IHDR"
        width, height = int.from_bytes(png[16:20], "big"), int.from_bytes(png[20:24], "big")
        assert width >= 800 and height >= 600, (stem, width, height)
        assert len(png) > 50_000, "a figure with curves, labels and legends, not a blank canvas"
        svg = ET.parse(tmp_path / "figures" / f"{stem}.svg").getroot()
        assert svg.tag.endswith("svg") and len(list(svg.iter())) > 100
    def texts(stem):
        svg = ET.parse(tmp_path / "figures" / f"{stem}.svg").getroot()
        return [(t.text or "").strip() for t in svg.iter() if t.tag.endswith("text")]
    # Fig. 10/11 marks both trucks' 0-60 times, and ends just after the slower reaches 60 mph.
    launch = texts("fig10_11_launch")
    marks = [t for t in launch if "0–60 mph:" in t]
    assert len(marks) == 2, launch
    slowest = max(float(t.split(":")[1].split()[0]) for t in marks)
    # The time axis is the one whose ticks repeat in all four panels.
    numbers = [float(t) for t in launch if t.isdigit()]
    time_ticks = [v for v in set(numbers) if numbers.count(v) >= 4]
    assert slowest < max(time_ticks) + 5 and max(time_ticks) <= slowest + 5, "the time axis stops near 60 mph, not at 60 s"
    # Fig. 12's single lines carry no legend over the data; ticks carry only the decimals they need.
    fuds = texts("fig12_fuds")
    assert "demanded by the cycle" not in fuds and not any(t.endswith(".0") for t in fuds), fuds
    # Fig. 13 names where the power flows in each stretch: 430-446 s the truck stands, then both
    # drive, then the engine drives and charges the pack, regeneration to the stop at 504 s, and
    # from 510 s the motor and the engine by turns.
    flows = {"stopped", "both driving", "engine driving and charging the pack", "regenerating", "motor alone", "engine alone"}
    assert flows <= set(texts("fig13_rule_based_430_540"))
    # Fig. 15 labels its iso-BSFC lines and names the best point.
    bsfc = texts("fig15_bsfc_operating_points")
    assert {"210", "220", "240", "260"} <= set(bsfc) and any(t.startswith("best 191 g/kWh at 1450 rpm") for t in bsfc), bsfc
    report = (tmp_path / "report.md").read_text()
    assert "Table 1" in report and "0–60 mph" in report and "Energy audits" in report
    assert all(f"figures/{stem}.png" in report for stem in stems)


def test_launch_times_are_physically_sane(tmp_path):
    out = hevesim("accel", "--fmu-dir", FMU_DIR)
    rows = {line.split()[0]: line.split()[1:] for line in out.splitlines()[1:]}
    conv, hyb = map(float, rows["0-60"][1:3])
    assert 15.0 < conv < 60.0 and 15.0 < hyb < 60.0
    assert hyb <= conv, "the paper's hybrid reaches 60 mph no later than the conventional truck"
    c30, h30 = map(float, rows["30-50"][1:3])
    assert 4.0 < c30 < 30.0 and 4.0 < h30 < 30.0


def test_bench_writes_every_row_and_target(tmp_path):
    out = tmp_path / "BENCHMARKS.md"
    hevesim("bench", "--runs", 1, "--fmpy-runs", 0, "--scale", "fuds", "--output", out, "--fmu-dir", FMU_DIR)
    text = out.read_text()
    for row in ["six FMUs through the master", "in process (no FMI boundary)", "loading the hybrid", "FMI call cost per FMU step",
                "DP solve", "writing its policy table", "`hevesim table1`", "as one batch on one thread", "FUDS × 10 back to back",
                "two hybrid FUDS runs at once", "driveline step, per 10 ms", "fmi2SetReal per value"]:
        assert row in text, row
    rows = [r for r in text.split("| target | measured | verdict |")[1].splitlines() if r.startswith("|") and not r.startswith("|---")]
    assert len(rows) == 12, rows
    # Every target carries a verdict computed from its figure (a missed one says by how much);
    # only the skipped fmpy run has none.
    judged = [r for r in rows if not ("fmpy" in r and r.endswith("| not run |"))]
    assert len(judged) == 11, rows
    for r in judged:
        verdict = r.rsplit("|", 2)[1].strip()
        assert verdict == "met" or (verdict.startswith("not met (") and verdict.endswith(")")), r
    # The speed work may not move the physics: that target is met, whatever the machine.
    assert next(r for r in rows if "the reference's, to the bit" in r).endswith("| met |")
    # The figures are measurements, not placeholders: every ratio cell holds a number.
    ratio = float(text.split("master / in process = ")[1].split()[0])
    assert 0.5 < ratio < 5.0
    models = [r.split("|") for r in text.splitlines() if " step, per 10 ms |" in r]
    assert len(models) == 6, models
    for cells in models:
        assert all(10 < float(cells[k].split()[0]) < 100_000 for k in (2, 3)), cells
    # The DP's scale rows: FUDS at three grids, each its stages, a backward pass shorter than
    # the whole command, a peak between 5 MB and 2 GB, the values kept whole at 201.
    scale = [r.split("|") for r in text.splitlines() if r.startswith("| FUDS (1369) |")]
    assert [int(c[2]) for c in scale] == [201, 1001, 2001], scale
    for c in scale:
        wall, backward, peak = (float(c[k].split()[0]) for k in (3, 4, 5))
        assert 0 < backward < wall and 0.005 < peak < 2.0, c
    assert scale[0][6].strip() == "kept whole", scale[0]


@pytest.mark.parametrize("master", ["libcosim", "ecos"])
@pytest.mark.parametrize("truck", ["conventional", "hybrid"])
def test_the_packed_ssp_runs_in_other_masters_like_in_ours(master, truck, tmp_path):
    """OSP libcosim steps Jacobi-style (every FMU on the previous step's values) from the unpacked
    .ssp; Ecos runs the .ssp itself and applies one named parameter set, which is why every
    component's set has the same name (else it runs the defaults: the V8, conventional ratios).
    Both at 10 ms against our Gauss-Seidel at 10 ms: over FUDS fuel and distance agree within 1 %."""
    ssp = tmp_path / f"{truck}.ssp"
    hevesim("pack-ssp", "--truck", truck, ssp, "--fmu-dir", FMU_DIR)
    system = ssp
    if master == "libcosim":
        system = tmp_path / truck
        with zipfile.ZipFile(ssp) as z:
            z.extractall(system)
    summary = tmp_path / f"{truck}.json"
    hevesim("fuds", "--truck", truck, "--step", 0.01, "--raw", "--json", summary, "--fmu-dir", FMU_DIR)
    ours = json.loads(summary.read_text())
    # In a subprocess: libcosim aborts the process on some errors.
    script = ROOT / "tests" / f"cosim_{master}.py"
    out = subprocess.run([sys.executable, str(script), str(system), "0.01", str(ours["duration"])], capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-2000:]
    theirs = json.loads(out.stdout.strip().splitlines()[-1])
    assert theirs["fuel_kg"] == pytest.approx(ours["fuel_kg"], rel=0.01)
    assert theirs["distance_m"] / 1609.344 == pytest.approx(ours["miles"], rel=0.01)


def test_batch_runs_in_parallel_match_single_runs_and_name_the_failures(tmp_path):
    runs = [
        {"name": "hybrid", "truck": "hybrid", "cycle": "accel_0_60"},
        {"name": "conventional", "truck": "conventional", "cycle": "accel_0_60"},
        {"name": "broken", "truck": "hybrid", "cycle": "accel_0_60", "set": ["controller.no_such_parameter=1"]},
    ]
    spec = tmp_path / "runs.json"
    spec.write_text(json.dumps(runs))
    out = subprocess.run([str(HEVESIM), "batch", str(spec), "--jobs", "2", "--out", str(tmp_path / "b"), "--fmu-dir", str(FMU_DIR)], capture_output=True, text=True)
    assert out.returncode == 1
    assert "1 of 3 runs failed" in out.stderr and "broken" in out.stderr and "no_such_parameter" in out.stderr
    done = json.loads((tmp_path / "b" / "batch.json").read_text())
    assert set(done) == {"hybrid", "conventional"}
    single = tmp_path / "single.json"
    hevesim("fuds", "--truck", "hybrid", "--cycle", "accel_0_60", "--json", single, "--fmu-dir", FMU_DIR)
    assert json.loads(single.read_text())["fuel_kg"] == done["hybrid"]["fuel_kg"]


def test_output_into_a_closed_pipe_ends_quietly():
    out = subprocess.run(f"'{HEVESIM}' accel --fmu-dir '{FMU_DIR}' | head -c 1", shell=True, capture_output=True, text=True)
    assert "panicked" not in out.stderr and "Broken pipe" not in out.stderr, out.stderr


def test_a_coarse_step_is_flagged_untrusted_and_strict_makes_it_exit_2(tmp_path):
    summary = tmp_path / "coarse.json"
    args = [str(HEVESIM), "fuds", "--truck", "conventional", "--fmu-dir", FMU_DIR, "--json", summary]
    coarse = subprocess.run([*map(str, args), "--step", "0.5"], capture_output=True, text=True)
    assert coarse.returncode == 0, coarse.stderr
    assert "warning: Conventional truck over udds: the energy audit does not close" in coarse.stderr, coarse.stderr
    assert "NOT TRUSTED" in coarse.stdout
    s = json.loads(summary.read_text())
    assert s["trusted"] is False and len(s["warnings"]) >= 1
    strict = subprocess.run([str(HEVESIM), "--strict", *map(str, args[1:]), "--step", "0.5"], capture_output=True, text=True)
    assert strict.returncode == 2, strict.stderr
    assert "failed their own checks (--strict)" in strict.stderr
    fine = subprocess.run([*map(str, args), "--step", "0.01", "--strict"], capture_output=True, text=True)
    assert fine.returncode == 0 and "warning" not in fine.stderr, fine.stderr
    assert json.loads(summary.read_text())["trusted"] is True


def test_fuds_reports_the_hybrid_charge_balanced_with_the_raw_run_beside_it(tmp_path):
    summary = tmp_path / "hybrid.json"
    out = hevesim("fuds", "--truck", "hybrid", "--fmu-dir", FMU_DIR, "--json", summary, "--strict")
    s = json.loads(summary.read_text())
    b = s["charge_balance"]
    assert b["method"] == "regression" and len(b["points"]) >= 3
    assert f"{b['mpg']:.2f} MPG charge-balanced" in out and f"raw run         {s['mpg']:.2f} MPG" in out, out
    # An independent least-squares fit of the runs gives the same line and intercept.
    nec = np.array([p["net_energy"] for p in b["points"]])
    fuel = np.array([p["fuel_kg"] for p in b["points"]])
    slope, intercept = np.polyfit(nec, fuel, 1)
    assert intercept == pytest.approx(b["fuel_kg"], rel=1e-9)
    assert slope * 1e6 == pytest.approx(b["slope_kg_per_mj"], rel=1e-6)
    assert b["points"][0]["soc_start"] == 0.6 and b["points"][0]["net_energy"] == s["net_battery_energy"]
    raw = tmp_path / "raw.json"
    hevesim("fuds", "--truck", "hybrid", "--fmu-dir", FMU_DIR, "--json", raw, "--raw")
    r = json.loads(raw.read_text())
    assert r["charge_balance"] is None and r["fuel_kg"] == s["fuel_kg"]


def test_a_bad_cycle_is_refused_before_the_run_naming_file_line_and_column(tmp_path):
    bad = tmp_path / "fast.csv"
    bad.write_text("time_s,speed_mph\n0,0\n1,20\n2,300\n")
    out = subprocess.run([str(HEVESIM), "fuds", "--truck", "conventional", "--fmu-dir", str(FMU_DIR), "--cycle", str(bad)],
                         capture_output=True, text=True)
    assert out.returncode == 1
    assert f'{bad}: line 4: column "speed_mph": 300 mph = 134.11 m/s is above 50 m/s' in out.stderr, out.stderr
    assert "initialization failed" in out.stderr and "t = 0 s" in out.stderr


def test_calibration_recovers_a_perturbed_parameter_from_the_unperturbed_mpg(tmp_path):
    base = tmp_path / "base.json"
    hevesim("fuds", "--truck", "conventional", "--fmu-dir", FMU_DIR, "--json", base)
    target = json.loads(base.read_text())["mpg"]
    perturbed = tmp_path / "perturbed.json"
    perturbed.write_text(json.dumps({"description": "rolling resistance x 1.2", "parameters": {"vehicle.rolling_resistance": 0.0108}}))
    fitted = tmp_path / "fitted.json"
    out = hevesim("calibrate", "--target", f"conventional.fuds.mpg={target!r}", "--free", "vehicle.rolling_resistance",
                  "--params", perturbed, "--output", fitted, "--fmu-dir", FMU_DIR)
    f = json.loads(fitted.read_text())
    assert f["parameters"]["vehicle.rolling_resistance"] == pytest.approx(0.0090, rel=0.01), out
    c = f["calibration"]
    assert c["method"].startswith("Brent") and abs(c["relative_errors"]["conventional.fuds.mpg"]) < 1e-4
    assert len(c["evaluations"]) >= 3 and "calibrated on the conventional truck alone" in f["description"]
    # The fitted file is a parameter file the other commands take.
    again = tmp_path / "again.json"
    hevesim("fuds", "--truck", "conventional", "--fmu-dir", FMU_DIR, "--params", fitted, "--json", again)
    assert json.loads(again.read_text())["mpg"] == pytest.approx(target, rel=1e-4)


def test_calibration_refuses_a_hybrid_target_and_an_unreachable_one(tmp_path):
    out = subprocess.run([str(HEVESIM), "calibrate", "--target", "hybrid.fuds.mpg=12.65", "--free", "engine.fuel_map_scale", "--fmu-dir", str(FMU_DIR)],
                         capture_output=True, text=True)
    assert out.returncode == 1 and "conventional truck alone" in out.stderr, out.stderr
    out = subprocess.run([str(HEVESIM), "calibrate", "--target", "conventional.fuds.mpg=40", "--free", "engine.fuel_map_scale=0.9:1.1",
                          "--output", str(tmp_path / "never.json"), "--fmu-dir", str(FMU_DIR)], capture_output=True, text=True)
    assert out.returncode == 1 and "is not reached for engine.fuel_map_scale in [0.9, 1.1]" in out.stderr, out.stderr
    assert not (tmp_path / "never.json").exists()


def test_sensitivity_of_two_parameters_moves_every_truck_the_way_physics_says(tmp_path):
    """Two of the study's parameters at the published step: physics' direction for every truck,
    and every figure the one docs/studies/sensitivity.json (the published study's output) holds
    for them, to 1e-9 (issue 41: a figure the code no longer gives fails the suite)."""
    out = tmp_path / "sens"
    hevesim("sensitivity", "--only", "vehicle.rolling_resistance,engine.fuel_map_scale", "--out", out, "--fmu-dir", FMU_DIR)
    study = json.loads((out / "sensitivity.json").read_text())
    swings = {s["name"]: s for s in study["swings"]}
    published = {s["name"]: s for s in json.loads((ROOT / "docs" / "studies" / "sensitivity.json").read_text())["swings"]}
    for name, s in swings.items():
        for end in ("low", "high"):
            for key, value in s[end].items():
                assert value == (pytest.approx(published[name][end][key], rel=1e-9) if key != "trusted" else published[name][end][key]), (name, end, key)
    assert set(swings) == {"vehicle.rolling_resistance", "engine.fuel_map_scale"}
    for s in swings.values():
        assert s["low_value"] < s["base_value"] < s["high_value"]
        assert s["low"]["trusted"] and s["high"]["trusted"]
        for key in ("conventional_mpg", "rule_based_mpg", "dp_mpg", "ecms_mpg", "learned_mpg"):
            # More rolling resistance or a thirstier engine: lower MPG for every truck and strategy.
            assert s["low"][key] > study["base"][key] > s["high"][key], (s["name"], key)
    rr = swings["vehicle.rolling_resistance"]
    assert rr["low_value"] == pytest.approx(0.0081) and rr["high_value"] == pytest.approx(0.0099)
    # A fuel scale moves all three trucks alike, so the gains hardly move; the MPGs by ~10 %.
    fm = swings["engine.fuel_map_scale"]
    assert fm["low"]["conventional_mpg"] / fm["high"]["conventional_mpg"] == pytest.approx(1.1 / 0.9, rel=0.02)
    assert abs(fm["low"]["rule_based_gain"] - fm["high"]["rule_based_gain"]) < 2.0
    for name in ("tornado.png", "tornado.svg", "report.md"):
        assert (out / name).stat().st_size > 1000
    assert (out / "tornado.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    report = (out / "report.md").read_text()
    assert "`vehicle.rolling_resistance`" in report and "tornado.png" in report
    bad = subprocess.run([str(HEVESIM), "sensitivity", "--only", "vehicle.rolling_resistence", "--fmu-dir", str(FMU_DIR)], capture_output=True, text=True)
    assert bad.returncode == 1 and 'did you mean "vehicle.rolling_resistance"' in bad.stderr, bad.stderr


def test_an_fmu_that_ends_the_simulation_ends_the_run_normally_with_its_last_row(tmp_path):
    """The controller with end_at_cycle_end returns fmi2Discard with fmi2Terminated once its
    10 s cycle is over; the master stops there, keeps the row, terminates every FMU, exits 0."""
    cycle = tmp_path / "short.csv"
    cycle.write_text("time_s,speed_m_s\n0,0\n5,3\n10,0\n")
    ssp = tmp_path / "c.ssp"
    hevesim("pack-ssp", "--truck", "conventional", "--cycle", cycle, ssp, "--fmu-dir", FMU_DIR)
    folder = tmp_path / "c"
    with zipfile.ZipFile(ssp) as z:
        z.extractall(folder)
    ssd = folder / "SystemStructure.ssd"
    text = ssd.read_text()
    marker = '<ssv:Parameter name="strategy"><ssv:Integer value="1"/></ssv:Parameter>'
    assert text.count(marker) >= 1
    ssd.write_text(text.replace(marker, marker + '<ssv:Parameter name="end_at_cycle_end"><ssv:Boolean value="true"/></ssv:Parameter>', 1))
    csv = tmp_path / "end.csv"
    out = hevesim("run", ssd, "--stop", 20, "--step", 0.01, "--interval", 0.33, "--output", csv)
    assert "controller ended the simulation at t = 10 s (fmi2Terminated), before the stop time 20 s" in out, out
    times = np.genfromtxt(csv, delimiter=",", names=True)["time_s"]
    assert times[-1] == 10.0 and times[-2] == pytest.approx(9.9), times[-3:]
    assert len(times) == len(set(times)), "no row twice"
    # Without the parameter the same system runs to the stop time.
    ssd.write_text(text)
    out = hevesim("run", ssd, "--stop", 12, "--step", 0.01, "--output", csv)
    assert "ended the simulation" not in out and "1200 steps to t = 12 s" in out, out


def _table(text, heading, first_row):
    """The rows of the Markdown table under `heading` whose first cell starts with `first_row`
    and those after it, each as (label, [cells])."""
    section = text.split(heading, 1)[1]
    rows = []
    for line in section.splitlines():
        if line.startswith("|") and not line.startswith("|---"):
            cells = [c.strip() for c in line.strip("|").split("|")]
            rows.append((cells[0], cells[1:]))
        elif rows and not line.startswith("|"):
            break
    start = next(i for i, (label, _) in enumerate(rows) if label.startswith(first_row))
    return rows[start:]


def _lead(cell):
    """The number a cell leads with (bold or not), and the first gain in brackets, if any."""
    import re
    number = re.match(r"\**([+−-]?\d+\.\d+)", cell)
    gain = re.search(r"\(([+−-]\d+\.\d) %", cell)
    return (float(number.group(1).replace("−", "-")) if number else None,
            float(gain.group(1).replace("−", "-")) if gain else None)


def test_the_published_table1_is_what_the_run_gives(table1_run):
    """The README's and docs/results.md's Table 1 are the run's own figures at their printed
    precision (issue 41): a figure the code no longer gives fails the suite."""
    _, tmp_path = table1_run
    t = json.loads((tmp_path / "table1.json").read_text())
    columns = [t["reported"], t["calibrated"]["reported"]]
    key = {"conventional (7.3 L V8)": "conventional", "rule-based hybrid": "rule_based", "DP hybrid": "dp",
           "the conventional truck with the hybrid's 5.5 L V6": "conventional_v6",
           "*beyond the paper:* adaptive ECMS": "ecms", "*beyond the paper:* rules learned from the DP": "learned"}
    readme = (ROOT / "README.md").read_text()
    results = (ROOT / "docs" / "results.md").read_text()
    checked = 0
    for text, heading in [(readme, "## Table 1"), (results, "**Table 1, three ways.**")]:
        for label, cells in _table(text, heading, "conventional"):
            gain_of = {"rule-based gain over conventional": "rule_based", "DP gain over conventional": "dp"}.get(label)
            if gain_of is not None:
                for reported, cell in zip(columns, cells[:2]):
                    assert _lead(cell)[0] == pytest.approx(reported["gain_percent"][gain_of], abs=0.05 + 1e-9), (heading, label, cell)
                    checked += 1
                continue
            name = next((k for p, k in key.items() if label.startswith(p)), None)
            if name is None:
                continue
            for reported, cell in zip(columns, cells[:2]):
                mpg, gain = _lead(cell)
                assert mpg == pytest.approx(reported[name]["mpg"], abs=0.005 + 1e-9), (heading, label, cell, reported[name])
                if gain is not None and name in reported["gain_percent"] and "over the paper" not in cell:
                    assert gain == pytest.approx(reported["gain_percent"][name], abs=0.05 + 1e-9), (heading, label, cell)
                checked += 1
    assert checked >= 20, checked


def test_the_published_sensitivity_table_is_its_studys_output():
    """docs/sensitivity.md's 27 rows are docs/studies/sensitivity.json, the output of the
    `hevesim sensitivity` run they were written from, at their printed precision (issue 41);
    the test above holds two of its parameters to the code."""
    import re
    study = json.loads((ROOT / "docs" / "studies" / "sensitivity.json").read_text())
    swings = {s["name"]: s for s in study["swings"]}
    rows = [line for line in (ROOT / "docs" / "sensitivity.md").read_text().splitlines() if line.startswith("| `")]
    assert len(rows) == len(swings) == 27
    keys = ["conventional_mpg", "rule_based_mpg", "dp_mpg", "rule_based_gain", "dp_gain", "ecms_mpg", "learned_mpg"]
    for line in rows:
        cells = [c.strip() for c in line.strip("|").split("|")]
        s = swings[cells[0].strip("`")]
        low, high, base = map(float, re.match(r"([-\d.]+) → ([-\d.]+) \(base ([-\d.]+)\)", cells[1]).groups())
        assert [low, high, base] == pytest.approx([s["low_value"], s["high_value"], s["base_value"]], abs=5e-5 + 1e-12), line
        for cell, key in zip(cells[2:9], keys):
            printed = [float(v) for v in cell.split(" → ")]
            assert printed == pytest.approx([s["low"][key], s["high"][key]], abs=0.005 + 1e-9), (cells[0], key, cell)


def test_every_published_fuds_figure_is_the_runs(table1_run):
    """The FUDS figures of the strategy, route, Li-ion and sensitivity tables are the Table 1
    run's own (issue 41): MPG at its printed precision, engine starts and shifts exactly."""
    import re
    _, tmp_path = table1_run
    t = json.loads((tmp_path / "table1.json").read_text())
    mpg = {k: t["reported"][k]["mpg"] for k in ("conventional", "rule_based", "dp", "ecms", "learned")}
    near = lambda printed, value: abs(float(printed) - value) <= 0.005 + 1e-9

    results = (ROOT / "docs" / "results.md").read_text()
    row = next(line for line in results.splitlines() if line.startswith("| FUDS (ECMS held out"))
    cells = [c.strip() for c in row.strip("|").split("|")][1:]
    for cell, name in zip(cells, ["rule_based", "dp", "ecms", "learned"]):
        numbers = re.findall(r"\d+\.\d+|\d+", re.sub(r"\([^)]*\)", "", cell))
        assert near(numbers[0], mpg[name]), (cell, mpg[name])
        assert [int(numbers[1]), int(numbers[2])] == [t[name]["engine_starts"], t[name]["shifts"]], (cell, name)
    plan = re.search(r"\((\d+\.\d+)\)", cells[1]).group(1)
    assert near(plan, t["dp_prediction"]["dp"]["mpg"]), (cells[1], t["dp_prediction"]["dp"]["mpg"])

    routes = (ROOT / "docs" / "cycles-and-routes.md").read_text()
    for label, name in [("conventional (V8)", "conventional"), ("hybrid, the paper's rules", "rule_based"),
                        ("hybrid, adaptive ECMS", "ecms"), ("hybrid, DP, its plan on the truck replayed", "dp")]:
        line = next(l for l in routes.splitlines() if l.startswith(f"| {label} |"))
        assert near(line.split("|")[2].strip(), mpg[name]), (line, mpg[name])

    swap = (ROOT / "docs" / "swap.md").read_text()
    line = next(l for l in swap.splitlines() if l.startswith("| lead-acid, 25 PB25"))
    cells = [c.strip() for c in line.strip("|").split("|")]
    for cell, name in zip(cells[2:5], ["rule_based", "ecms", "dp"]):
        assert near(cell, mpg[name]), (line, name, mpg[name])

    base = next(l for l in (ROOT / "docs" / "sensitivity.md").read_text().splitlines() if l.startswith("Base:"))
    printed = re.findall(r"(\d+\.\d+) MPG", base)
    assert [near(p, mpg[n]) for p, n in zip(printed, ["conventional", "rule_based", "dp"])] == [True] * 3, base
