"""hevesim from Python: the HE-VESIM trucks through the same FMI 2.0 FMUs the command line runs.

    import hevesim
    r = hevesim.run(truck="hybrid", cycle="udds", params={"vehicle.total_mass": 9000})
    r.summary["mpg"]          # charge-balanced per SAE J2711 (the raw run with raw=True)
    df = r.to_pandas()         # columns "name [unit]", one row every 0.1 s
    hevesim.params("hybrid")  # every parameter: value, default, unit, range, description
    hevesim.table1()           # the paper's Table 1 beside the model's
    s = hevesim.sweep({"strategies": ["rule-based", "dp"], "cycles": ["udds", "hwfet"],
                       "design": {"factors": {"motor.scale": [0.5, 1.0, 1.5]}}})
    s.table, s.pareto("launch")  # every design's results; the fuel-vs-0-60 front

Runs release the GIL while they step, so Python threads run them in parallel; sweeps run on
every core, or on a Dask cluster with engine="dask".
"""

import json
import os
import tempfile
import time
import warnings

import pandas as pd

from . import _hevesim

__all__ = ["run", "params", "table1", "dp", "accel", "sweep", "Result", "Sweep"]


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

    def to_polars(self):
        """The same as a polars DataFrame (needs polars)."""
        return _polars_frame(self._frame)

    def __repr__(self):
        s = self.summary
        return f"<hevesim.Result {s['truck']} {s['strategy']} over {s['cycle']}: {s['charge_balance']['mpg'] if s.get('charge_balance') else s['mpg']:.2f} MPG>"


def _cycle_argument(cycle, folder):
    """A built-in name or a CSV path as it is; a DataFrame (time_s, speed_m_s or speed_mph, and
    optionally grade, grade_percent, grade_rad or elevation_m) written to a CSV the controller
    validates like any other."""
    if isinstance(cycle, pd.DataFrame):
        path = os.path.join(folder, "cycle.csv")
        cycle.to_csv(path, index=False)
        return path
    return os.fspath(cycle)


def _units(fmu_dir, fmus, trucks):
    """The FMU folder to run: `fmu_dir` as given, or with `fmus` ({"battery": path, ...})
    swapped in and held to the truck's contract; the contract's warnings become warnings."""
    given = None if fmu_dir is None else os.fspath(fmu_dir)
    if not fmus:
        return given
    swaps = [f"{component}={os.fspath(path)}" for component, path in fmus.items()]
    folder, said = _hevesim.stage_units(swaps, list(trucks), given)
    for w in said:
        warnings.warn(w, stacklevel=3)
    return os.fspath(folder)


def _check_step(step):
    """Warns of a communication step outside the steps the truck is verified at."""
    said = _hevesim.unverified_step(float(step))
    if said:
        warnings.warn(said, stacklevel=3)


def run(truck="hybrid", cycle="udds", strategy=None, params=None, step=0.01, soc0=0.6,
        record=(), raw=False, interval=0.1, fmu_dir=None, fmus=None):
    """Runs `truck` ("conventional" or "hybrid") over `cycle` (a built-in such as "udds", a CSV
    path, or a DataFrame with time_s, speed_m_s or speed_mph, and optionally the road as grade,
    grade_percent, grade_rad or elevation_m) with `params`
    ({"component.parameter": value}) and any of its units swapped for FMUs of your own with
    `fmus` ({"battery": "my_pack.fmu"}, held to the truck's contract first); returns a `Result`.
    Errors carry the model's message (and a did-you-mean for names that are nearly right) as
    ValueError."""
    _check_step(step)
    fmu_dir = _units(fmu_dir, fmus, [truck])
    overrides = [f"{k}={v}" for k, v in (params or {}).items()]
    with tempfile.TemporaryDirectory(prefix="hevesim-") as folder:
        csv = os.path.join(folder, "results.csv")
        summary = json.loads(_hevesim.run(
            truck, _cycle_argument(cycle, folder), strategy, overrides, float(step), float(soc0),
            list(record), bool(raw), csv, float(interval),
            None if fmu_dir is None else os.fspath(fmu_dir)))
        frame = pd.read_csv(csv)
    return Result(summary, frame)


def params(truck="hybrid", component=None, fmu_dir=None, fmus=None):
    """Every parameter of `truck` (or of one `component`) as a DataFrame: name, value, default,
    unit, min, max, description, and what a linked parameter follows; with `fmus` as for `run`."""
    rows = json.loads(_hevesim.params(truck, component, _units(fmu_dir, fmus, [truck])))
    return pd.DataFrame(rows)


def table1(out="out", step=0.01, params=None, fmu_dir=None):
    """The paper's Table 1 as `hevesim table1` computes it (its CSVs and DP files written to
    `out`): a DataFrame with a row per truck (conventional, rule-based, DP, and beyond the paper
    ECMS and the learned rules) and the MPG of the paper, of the public-data model and of the model calibrated on the conventional truck
    (`params`: a parameter file, default the shipped calibration), hybrids charge-balanced, with
    the gains over the conventional truck in %. The full JSON is in `.attrs["table1"]`."""
    _check_step(step)
    j = json.loads(_hevesim.table1(float(step), os.fspath(out),
                                   None if params is None else os.fspath(params),
                                   None if fmu_dir is None else os.fspath(fmu_dir)))
    rows = []
    strategies = (("conventional", "conventional"), ("rule_based", "rule-based"), ("dp", "DP"),
                  ("ecms", "ECMS"), ("learned", "learned rules"))
    for key, label in strategies:
        paper = j["paper"].get(key)  # the paper has no ECMS or learned rules
        row = {"truck": label, "paper [mi/gal]": paper["mpg"] if paper else None,
               "model [mi/gal]": j["reported"][key]["mpg"],
               "calibrated [mi/gal]": j["calibrated"]["reported"][key]["mpg"]}
        gain = lambda t: None if key == "conventional" else t["gain_percent"].get(key)
        row.update({"paper gain [%]": gain(j["paper"]), "model gain [%]": gain(j["reported"]),
                    "calibrated gain [%]": gain(j["calibrated"]["reported"])})
        rows.append(row)
    frame = pd.DataFrame(rows)
    frame.attrs["table1"] = j
    return frame


def dp(soc0=0.6, soc_points=1001, torque_levels=41, fmu_dir=None):
    """The DP over FUDS on the simplified hybrid (built from the FMUs' own models), beside the
    rules, adaptive ECMS and the learned rules on the same model, as `hevesim dp` computes it: a
    dict with "dp" (from `soc0` back to it), "rules", "dp_at_rules_soc", "dp_fuel_only", "ecms",
    "dp_at_ecms_soc", "learned" and "dp_at_learned_soc", each with mpg, fuel_kg, soc_end,
    shifts, engine_starts (and the DPs' solve_seconds)."""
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



class Sweep:
    """A sweep's results in its folder `out`: `table` (one row per design, cycle and strategy,
    every input and output, columns "name [unit]"), the Pareto flags, `report` (report.md) and
    `files`."""

    def __init__(self, out, collected):
        self.out = os.fspath(out)
        self.files = collected["files"]
        self.missing = collected["missing"]
        self.report = os.path.join(self.out, "report.md")
        self._table = pd.read_csv(os.path.join(self.out, "results.csv"))

    @property
    def table(self):
        return self._table

    def to_pandas(self):
        """The results table as a pandas DataFrame."""
        return self._table.copy()

    def to_polars(self):
        """The results table as a polars DataFrame (needs polars)."""
        return _polars_frame(self._table)

    def pareto(self, against="launch"):
        """The rows on the front of fuel against "launch" (0-60 mph time) or "pack" (energy)."""
        column = {"launch": "pareto_fuel_launch", "pack": "pareto_fuel_pack"}.get(against)
        if column is None:
            raise ValueError(f'against must be "launch" or "pack", not {against!r}')
        return self._table[self._table[column]].copy()

    def __repr__(self):
        return f"<hevesim.Sweep {len(self._table)} results in {self.out}>"


def _study_arguments(study):
    """A study as (JSON text, path): a dict (the study.toml schema) or a .toml/.json path."""
    if isinstance(study, dict):
        return json.dumps(study), None
    return None, os.fspath(study)


def sweep(study, out="sweep", engine="local", client=None, jobs=0, retries=2, progress=True,
          fmu_dir=None):
    """Runs a design study (`study`: a dict with the study.toml schema, or a path to one) into
    the folder `out`: one task per design x cycle x strategy (and per design's launch), each
    result stored in out/points/ as it finishes, so an interrupted sweep resumes; then
    out/results.csv and .json, out/pareto.png and out/report.md. Returns a `Sweep`.

    engine="local" runs the tasks on `jobs` threads here (0: every core). engine="dask" submits
    one task per point to the Dask distributed `client` (default: a new local cluster, one worker
    process per core), each retried up to `retries` times if its worker dies; results come back
    to this process, so workers need hevesim installed but no shared folder. A script that lets
    it start its own local cluster needs the `if __name__ == "__main__":` guard."""
    text, path = _study_arguments(study)
    fmu = None if fmu_dir is None else os.fspath(fmu_dir)
    out = os.fspath(out)
    start = time.monotonic()
    if engine == "local":
        _hevesim.sweep_local(text, path, out, int(jobs), bool(progress), fmu)
    elif engine == "dask":
        _sweep_dask(text, path, out, client, int(retries), bool(progress), fmu)
    else:
        raise ValueError(f'engine must be "local" or "dask", not {engine!r}')
    collected = json.loads(_hevesim.sweep_collect(text, path, out, time.monotonic() - start, fmu))
    return Sweep(out, collected)


def _run_task(task, fmu_dir):
    """One sweep task on a Dask worker: its record as JSON (the GIL released while it runs)."""
    from hevesim import _hevesim as native

    return native.sweep_task(task, fmu_dir)


def _sweep_dask(text, path, out, client, retries, progress, fmu):
    from dask.distributed import Client, as_completed

    own = client is None
    if own:
        client = Client()
    try:
        pending = _hevesim.sweep_pending(text, path, out, fmu)
        futures = [client.submit(_run_task, task, fmu, key=f"hevesim-{key}", retries=retries, pure=False)
                   for key, task in pending]
        bar = _progress(len(futures), progress)
        errors = []
        for future in as_completed(futures):
            try:
                _hevesim.sweep_save(future.result(), out)
            except Exception as e:  # a task that failed every retry: the others still count
                errors.append(f"{future.key}: {e}")
            bar.update(1)
        bar.close()
        if errors:
            raise RuntimeError(f"{len(errors)} of {len(futures)} tasks failed on the cluster (the others are stored in {out}/points; run the sweep again to resume): {errors[0]}")
    finally:
        if own:
            client.close()


def _progress(total, shown):
    """A tqdm bar with the time left (on stderr), or one that shows nothing."""
    from tqdm.auto import tqdm

    return tqdm(total=total, desc="sweep", unit="task", disable=not shown)


def _polars_frame(frame):
    try:
        import polars as pl
    except ImportError as e:
        raise ImportError("to_polars() needs polars: pip install polars") from e
    return pl.DataFrame({c: frame[c].to_numpy() for c in frame.columns})
