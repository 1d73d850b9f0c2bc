"""hevesim from Python: the HE-VESIM trucks through the same FMI 2.0 FMUs the command line runs.

    import hevesim
    r = hevesim.run(truck="hybrid", cycle="udds", params={"vehicle.total_mass": 9000})
    r.summary["mpg"]          # charge-balanced per SAE J2711 (the raw run with raw=True)
    df = r.to_pandas()         # columns "name [unit]", one row every 0.1 s
    hevesim.params("hybrid")  # every parameter: value, default, unit, range, description

Runs release the GIL while they step, so Python threads run them in parallel.
"""

import json
import os
import tempfile

import pandas as pd

from . import _hevesim

__all__ = ["run", "params", "dp", "accel", "Result"]


class Result:
    """One run: `summary` (the JSON summary's fields, charge balance included), `audit` (its
    energy audit) and the time series, `to_pandas()`."""

    def __init__(self, summary, frame):
        self.summary = summary
        self.audit = summary["audit"]
        self._frame = frame

    def to_pandas(self):
        """The recorded variables, one column per `component.variable [unit]`, time first."""
        return self._frame.copy()

    def __repr__(self):
        s = self.summary
        return f"<hevesim.Result {s['truck']} {s['strategy']} over {s['cycle']}: {s['charge_balance']['mpg'] if s.get('charge_balance') else s['mpg']:.2f} MPG>"


def _cycle_argument(cycle, folder):
    """A built-in name or a CSV path as it is; a DataFrame (time_s and speed_m_s or speed_mph)
    written to a CSV the controller validates like any other."""
    if isinstance(cycle, pd.DataFrame):
        path = os.path.join(folder, "cycle.csv")
        cycle.to_csv(path, index=False)
        return path
    return os.fspath(cycle)


def run(truck="hybrid", cycle="udds", strategy=None, params=None, step=0.01, soc0=0.6,
        record=(), raw=False, interval=0.1, fmu_dir=None):
    """Runs `truck` ("conventional" or "hybrid") over `cycle` (a built-in such as "udds", a CSV
    path, or a DataFrame with time_s and speed_m_s or speed_mph) with `params`
    ({"component.parameter": value}); returns a `Result`. Errors carry the model's message (and
    a did-you-mean for names that are nearly right) as ValueError."""
    overrides = [f"{k}={v}" for k, v in (params or {}).items()]
    with tempfile.TemporaryDirectory(prefix="hevesim-") as folder:
        csv = os.path.join(folder, "results.csv")
        summary = json.loads(_hevesim.run(
            truck, _cycle_argument(cycle, folder), strategy, overrides, float(step), float(soc0),
            list(record), bool(raw), csv, float(interval),
            None if fmu_dir is None else os.fspath(fmu_dir)))
        frame = pd.read_csv(csv)
    return Result(summary, frame)


def params(truck="hybrid", component=None, fmu_dir=None):
    """Every parameter of `truck` (or of one `component`) as a DataFrame: name, value, default,
    unit, min, max, description, and what a linked parameter follows."""
    rows = json.loads(_hevesim.params(truck, component, None if fmu_dir is None else os.fspath(fmu_dir)))
    return pd.DataFrame(rows)


def dp(soc0=0.6, soc_points=1001, torque_levels=41, fmu_dir=None):
    """The DP over FUDS on the simplified hybrid (built from the FMUs' own models), beside the
    rules on the same model, as `hevesim dp` computes it: a dict with "dp" (from `soc0` back to
    it), "rules", "dp_at_rules_soc" and "dp_fuel_only", each with mpg, fuel_kg, soc_end, shifts,
    engine_starts and solve_seconds."""
    return json.loads(_hevesim.dp(float(soc0), int(soc_points), int(torque_levels),
                                  None if fmu_dir is None else os.fspath(fmu_dir)))


def accel(step=0.01, fmu_dir=None):
    """The paper's launches at full pedal, both trucks: a DataFrame of test ("0-60 mph",
    "30-50 mph"), truck and seconds, as `hevesim accel` prints them."""
    rows = []
    for cycle, test in (("accel_0_60", "0-60 mph"), ("accel_30_50", "30-50 mph")):
        for truck in ("conventional", "hybrid"):
            s = run(truck=truck, cycle=cycle, step=step, raw=True, fmu_dir=fmu_dir).summary
            rows.append({"test": test, "truck": truck, "seconds": s["launch_time"]})
    return pd.DataFrame(rows)

