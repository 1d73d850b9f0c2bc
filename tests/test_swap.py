"""Bring your own unit: a battery made with pythonfmu, another exporter, swapped into the truck
with `--fmu battery=FILE`, held to the truck's contract before anything runs, run over FUDS with
its J2711 charge balance and energy audit, packed into an .ssp and run by OSP libcosim."""

import json
import subprocess
import sys
import zipfile

import numpy as np
import pytest

from conftest import FMU_DIR, HEVESIM, ROOT, build_pythonfmu, pythonfmu_host_env

#: A Rint pack: constant open-circuit voltage, one resistance, coulombic efficiency on charge,
#: power limits that taper to zero over 5 % of SOC at 0.2 and 0.95. LOSSES_OUT says whether it
#: reports the losses the truck's energy audit needs.
RINT = '''
from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real

LOSSES_OUT = {losses}


class {name}(Fmi2Slave):
    author = "hevesim tests"
    description = "Rint battery pack"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.current = 0.0
        self.soc_initial = 0.6
        self.capacity_ah = 25.0
        self.voc = 310.0
        self.resistance = 0.0
        self.coulombic_efficiency = 1.0
        self.power_limit = 60000.0
        self.soc = 0.6
        self.terminal_voltage = self.voc
        self.max_discharge_power = self.power_limit
        self.max_charge_power = self.power_limit
        self.chemical_power = 0.0
        self.loss_power = 0.0
        self.coulombic_loss_power = 0.0
        self.register_variable(Real("current", causality=Fmi2Causality.input, start=0.0))
        for p in ["soc_initial", "capacity_ah", "voc", "resistance", "coulombic_efficiency", "power_limit"]:
            self.register_variable(Real(p, causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed))
        outputs = ["soc", "terminal_voltage", "max_discharge_power", "max_charge_power", "chemical_power"]
        if LOSSES_OUT:
            outputs += ["loss_power", "coulombic_loss_power"]
        for o in outputs:
            self.register_variable(Real(o, causality=Fmi2Causality.output))

    def exit_initialization_mode(self):
        self.soc = self.soc_initial
        self.update()

    def stored(self):
        i = self.current
        return i if i > 0 else self.coulombic_efficiency * i

    def update(self):
        i = self.current
        self.terminal_voltage = self.voc - self.resistance * i
        self.chemical_power = self.voc * self.stored()
        self.loss_power = self.resistance * i * i
        self.coulombic_loss_power = 0.0 if i > 0 else -self.voc * i * (1 - self.coulombic_efficiency)
        room = lambda x: min(1.0, max(0.0, x / 0.05))
        self.max_discharge_power = self.power_limit * room(self.soc - 0.2)
        self.max_charge_power = self.power_limit * room(0.95 - self.soc)

    def do_step(self, t, dt):
        self.soc -= self.stored() * dt / (3600.0 * self.capacity_ah)
        self.update()
        return True
'''


@pytest.fixture(scope="module")
def packs(tmp_path_factory):
    """The Rint pack as an FMU, with and without its loss outputs."""
    made = {}
    for name, losses in [("rint_pack", True), ("rint_pack_lossless_report", False)]:
        made[name] = build_pythonfmu(tmp_path_factory.mktemp(name), RINT.format(name=name, losses=losses), module=name)
    return made


@pytest.fixture(scope="module")
def env(tmp_path_factory):
    """The pythonfmu host's environment, with a cache folder of the tests' own for the staged units."""
    e = pythonfmu_host_env()
    e["XDG_CACHE_HOME"] = str(tmp_path_factory.mktemp("cache"))
    return e


def hevesim(env, *args):
    return subprocess.run([str(HEVESIM), *map(str, args)], capture_output=True, text=True, env=env, timeout=900)


def fuds(env, tmp_path, name, *args):
    summary = tmp_path / f"{name}.json"
    out = hevesim(env, "fuds", "--truck", "hybrid", "--fmu-dir", FMU_DIR, "--json", summary, *args)
    assert out.returncode == 0, out.stderr
    return json.loads(summary.read_text()), out


def test_an_ideal_pack_from_another_tool_runs_the_truck_and_burns_less_fuel_than_ours(packs, env, tmp_path):
    """An ideal pack (no resistance, every coulomb stored) returns all the braking energy the motor
    gives it: the charge-balanced fuel falls below our lead-acid pack's, and a resistance of
    0.3 Ohm with 95 % coulombic efficiency takes part of that back."""
    pack = packs["rint_pack"]
    ideal, out = fuds(env, tmp_path, "ideal", "--fmu", f"battery={pack}")
    assert 'battery (rint_pack.fmu): "current" declares no unit: taken as "A"' in out.stderr, out.stderr
    assert f"swapped unit    battery = {pack}" in out.stdout, out.stdout
    [unit] = ideal["swapped"]
    assert unit["component"] == "battery" and unit["file"] == str(pack) and unit["model_name"] == "rint_pack"
    with zipfile.ZipFile(pack) as z:
        assert f'guid="{unit["guid"]}"' in z.read("modelDescription.xml").decode()
    ours, _ = fuds(env, tmp_path, "ours")
    assert ours["swapped"] == []
    lossy, _ = fuds(env, tmp_path, "lossy", "--fmu", f"battery={pack}", "--set", "battery.resistance=0.3", "--set", "battery.coulombic_efficiency=0.95")
    for s in (ideal, lossy):
        assert s["trusted"], s["warnings"]
        assert s["charge_balance"]["method"] == "regression"
        assert abs(s["audit"]["residual_fraction"]) < 0.005, s["audit"]
        assert s["max_tracked_error_mph"] < 2.0
    assert ideal["audit"]["battery_losses"] == 0.0
    assert lossy["audit"]["battery_losses"] > 0.1e6
    fuel = {k: s["charge_balance"]["fuel_kg"] for k, s in [("ideal", ideal), ("lossy", lossy), ("ours", ours)]}
    assert fuel["ideal"] < fuel["lossy"], fuel
    assert fuel["ideal"] < 0.98 * fuel["ours"], fuel


def test_a_pack_that_does_not_report_its_losses_leaves_the_audit_open_and_says_so(packs, env, tmp_path):
    pack = packs["rint_pack_lossless_report"]
    s, out = fuds(env, tmp_path, "open", "--fmu", f"battery={pack}", "--raw", "--cycle", "accel_0_60")
    assert 'has no output "loss_power" [W]: the energy audit cannot close its battery losses term' in out.stderr, out.stderr
    assert s["audit"]["residual_fraction"] is None
    assert s["audit"]["unknown_terms"] == ["battery losses: battery (rint_pack_lossless_report.fmu) reports no loss_power, coulombic_loss_power"]
    assert not s["trusted"]
    assert any("the energy audit cannot be closed, so it gives no residual" in w for w in s["warnings"]), s["warnings"]
    assert "residual unknown" in out.stdout, out.stdout


def test_what_breaks_the_contract_is_refused_before_anything_runs(packs, env, tmp_path):
    pack = packs["rint_pack"]
    out = hevesim(env, "fuds", "--truck", "hybrid", "--fmu-dir", FMU_DIR, "--fmu", f"motor={pack}")
    assert out.returncode == 1
    for said in ['motor (rint_pack.fmu) has no input "torque_request" [N.m] (from controller.motor_torque_request)',
                 '"current" is an input here; the truck reads it as an output (to battery.current)',
                 'has no output "torque" [N.m] (to driveline.motor_torque)']:
        assert said in out.stderr, out.stderr
    out = hevesim(env, "fuds", "--truck", "hybrid", "--fmu-dir", FMU_DIR, "--fmu", f"batery={pack}")
    assert out.returncode == 1 and "did you mean battery?" in out.stderr, out.stderr
    out = hevesim(env, "fuds", "--truck", "hybrid", "--fmu-dir", FMU_DIR, "--fmu", f"battery={pack}", "--fmu", f"battery={FMU_DIR / 'battery.fmu'}")
    assert out.returncode == 1 and "two units for the battery" in out.stderr, out.stderr
    out = hevesim(env, "fuds", "--truck", "conventional", "--fmu-dir", FMU_DIR, "--fmu", f"battery={pack}")
    assert out.returncode == 1 and "the conventional truck has no battery" in out.stderr, out.stderr
    out = hevesim(env, "table1", "--fmu-dir", FMU_DIR, "--fmu", f"battery={pack}", "--out", tmp_path / "t1")
    assert out.returncode == 1 and "battery (rint_pack.fmu) is swapped: it has no model of it" in out.stderr, out.stderr
    assert not (tmp_path / "t1").exists(), "refused before anything ran"


def test_the_swapped_truck_packs_into_an_ssp_that_libcosim_runs_as_we_do(packs, env, tmp_path):
    pack = packs["rint_pack"]
    ssp = tmp_path / "hybrid.ssp"
    out = hevesim(env, "pack-ssp", "--truck", "hybrid", "--cycle", "accel_0_60", ssp, "--fmu-dir", FMU_DIR, "--fmu", f"battery={pack}")
    assert out.returncode == 0, out.stderr
    system = tmp_path / "hybrid"
    with zipfile.ZipFile(ssp) as z:
        z.extractall(system)
        with zipfile.ZipFile(system / "resources" / "battery.fmu") as b:
            assert "rint_pack" in b.read("modelDescription.xml").decode()
    ours, _ = fuds(env, tmp_path, "ours", "--fmu", f"battery={pack}", "--raw", "--cycle", "accel_0_60")
    script = ROOT / "tests" / "cosim_libcosim.py"
    run = subprocess.run([sys.executable, str(script), str(system), "0.01", str(ours["duration"])], capture_output=True, text=True, timeout=600, env=env)
    assert run.returncode == 0, run.stderr[-2000:]
    theirs = json.loads(run.stdout.strip().splitlines()[-1])
    assert theirs["fuel_kg"] == pytest.approx(ours["fuel_kg"], rel=0.01)
    assert theirs["distance_m"] / 1609.344 == pytest.approx(ours["miles"], rel=0.01)


def test_python_swaps_a_unit_with_fmus(packs, env, monkeypatch):
    """`hevesim.run(fmus={"battery": path})`: the same check and staging, its warnings Python's."""
    import hevesim

    monkeypatch.setenv("XDG_CACHE_HOME", env["XDG_CACHE_HOME"])
    pack = packs["rint_pack"]
    with pytest.warns(UserWarning, match='battery \\(rint_pack.fmu\\): "current" declares no unit'):
        r = hevesim.run(truck="hybrid", cycle="accel_0_60", raw=True, fmus={"battery": pack}, fmu_dir=FMU_DIR)
    assert [u["model_name"] for u in r.summary["swapped"]] == ["rint_pack"]
    assert r.summary["launch_time"] > 0
    with pytest.raises(ValueError, match="did you mean battery"):
        hevesim.run(truck="hybrid", cycle="accel_0_60", fmus={"batery": pack}, fmu_dir=FMU_DIR)


def test_the_li_ion_unit_runs_the_truck_warms_on_its_losses_and_feels_the_weather(env, tmp_path):
    """The project's Li-ion pack (fmu-li-ion, a unit of the FMU folder, named without a path):
    the audit closes on its losses and the pack warms from the air's temperature by its losses.
    On a cold day (0 C: less capacity, three times the charge resistance) it first takes less
    than half the regeneration, and on a hot one (40 C) it runs beyond its measured 41 C: both
    burn more fuel, charge-balanced, than a 25 C day, the temperature its data favour."""
    runs = {}
    for name, kelvin in [("cold", 273.15), ("mild", 298.15), ("hot", 313.15)]:
        csv = tmp_path / f"{name}.csv"
        s, _ = fuds(env, tmp_path, name, "--fmu", "battery=li_ion", "--set", f"battery.ambient_temperature={kelvin}",
                    "--output", csv, "--vars", "battery.temperature,battery.max_charge_power")
        assert s["swapped"][0]["model_name"] == "hevesim.LiIon" and s["trusted"], s["warnings"]
        assert abs(s["audit"]["residual_fraction"]) < 0.005 and s["audit"]["battery_losses"] > 0.5e6
        frame = np.genfromtxt(csv, delimiter=",", names=True)
        temperature = frame["batterytemperature_K"]
        assert temperature[0] == pytest.approx(kelvin) and temperature[-1] > kelvin + 10.0, (temperature[0], temperature[-1])
        runs[name] = (s, frame["batterymax_charge_power_W"][1])
    assert runs["cold"][1] < 0.5 * runs["mild"][1], "a cold pack accepts less charge"
    fuel = {name: s["charge_balance"]["fuel_kg"] for name, (s, _) in runs.items()}
    assert fuel["cold"] > fuel["mild"] and fuel["hot"] > fuel["mild"], fuel
