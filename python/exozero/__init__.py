"""exozero from Python: the co-simulation's run and compare API, Gymnasium-API environments and
OpenSim .sto export. Every number comes from the C++ core (exozero._core) that the `exozero`
command line runs.

    import exozero
    r = exozero.run("scenarios/paper_scenario1.yaml", controller="itsmc", duration=2.0)
    r["metrics"]["ISE"], r["series"]["tau_int_true_elbow_flexion"]
    r = exozero.load_run("runs/paper1")  # what `exozero run ... --out runs/paper1` wrote
    env = exozero.make("gain", scenario="scenarios/paper_scenario1.yaml")
    obs, info = env.reset(seed=1)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
"""
import json
import os

import numpy as np

from . import _args, _core
from .envs import KINDS, ExozeroEnv, VecEnv
from .spaces import HAVE_GYMNASIUM, Box

__version__ = _core.__version__
__all__ = ["run", "compare", "load_run", "make", "make_vec", "write_sto", "format_sto", "controller_names",
           "ExozeroEnv", "VecEnv", "Box", "HAVE_GYMNASIUM", "KINDS"]


def controller_names():
    """The registry's controllers, in the command line's order."""
    return list(_core.controller_names())


def _series(columns):
    out = {name: values for name, _unit, values in columns}
    units = {name: unit for name, unit, _values in columns}
    return out, units


def _compare(scenario, controllers, duration, overrides, threads):
    scenario = _args.path("scenario", scenario)
    if duration is not None:
        duration = _args.number_in("duration", duration, 0, 3600, True, " s")
    threads = _args.count_from("threads", threads, 1)
    sets = _args.overrides_to_sets(overrides)
    summary_text, runs = _core.run_compare(scenario, controllers, duration, sets, threads)
    summary = json.loads(summary_text)
    return summary, runs


def compare(scenario, controllers=None, duration=None, overrides=None, threads=1):
    """`exozero compare SCENARIO [--controllers ...] [--duration S] [--set K=V]... [--threads N]`
    without writing files: {name: {"metrics": summary.json's controllers[name], "series": {column:
    numpy array}, "units": {column: unit}, "summary": the whole summary.json}} for each controller,
    in order, then "human_only" (the baseline: summary.json's human_only and its series).
    overrides: {key: value} as --set KEY=VALUE (a str value is YAML as written, other values are
    written as JSON), or a list of "KEY=VALUE" strings."""
    names = [] if controllers is None else _args.controller_names("controllers", controllers, single=False)
    summary, runs = _compare(scenario, names, duration, overrides, threads)
    out = {}
    for name, columns in runs:
        series, units = _series(columns)
        metrics = summary["human_only"] if name == "human_only" else summary["controllers"][name]
        out[name] = {"metrics": metrics, "series": series, "units": units, "summary": summary}
    # The controllers first, in the summary's order, then the baseline.
    ordered = {n: out[n] for n in summary["controller_order"]}
    if "human_only" in out:
        ordered["human_only"] = out["human_only"]
    return ordered


def run(scenario, controller=None, duration=None, overrides=None, threads=1):
    """`exozero run SCENARIO [--controller NAME] [--duration S] [--set K=V]...`: {"metrics": that
    controller's entry of summary.json's controllers (same keys), "series": {column: numpy array}
    (the CSV's columns at full precision), "units", "summary" (the whole summary.json)}. The
    controller defaults to the scenario's first, as on the command line."""
    scenario = _args.path("scenario", scenario)
    if controller is None:
        sets = _args.overrides_to_sets(overrides)
        controller = _core.check_scenario(scenario, sets)[1][0]
    (name,) = _args.controller_names("controller", controller, single=True)
    res = compare(scenario, [name], duration, overrides, threads)
    return res[name]


def _job_metrics(directory, summary, group, name):
    """A kept series' metrics: the sweep job's record, or the evaluation job's file."""
    if summary.get("kind") == "sweep":
        for job in summary.get("jobs", []):
            if job.get("series_group") == group:
                return job["human_only"] if name == "human_only" else job["controllers"].get(name)
        raise ValueError(f"load_run: {directory}: no sweep job with series group '{group}'")
    job_file = _core.series_attribute(os.path.join(directory, "series.h5"), group, "job_file")
    if job_file is None:
        return None
    with open(os.path.join(directory, job_file)) as f:
        return json.load(f)["metrics"].get(name)


def load_run(directory, controller=None, group=None):
    """A run read back from the directory `exozero run/compare --out DIR` wrote: the same dict as
    exozero.run ({"metrics", "series", "units", "summary"}). The series come from DIR/series.h5
    (output.format hdf5 or both: every number as computed, to the last bit) or else from
    DIR/<controller>.csv (the CSV's 9 significant digits). controller defaults to the first of
    summary.json's controller_order; "human_only" is the baseline. With `group`, a run kept by
    `exozero sweep/evaluate --keep-series` (e.g. group="male50" or
    group="paper_scenario1/preset male50"): its metrics are the job's, its summary the sweep's."""
    directory = os.fspath(directory)
    summary_file = os.path.join(directory, "summary.json")
    if not os.path.isfile(summary_file):
        raise ValueError(f"load_run: {directory}: no summary.json (expected a run, sweep or evaluation directory)")
    with open(summary_file) as f:
        summary = json.load(f)
    if controller is None:
        order = summary.get("controller_order") or summary.get("options", {}).get("controllers") or []
        if not order:
            raise ValueError(f"load_run: {summary_file}: no controller_order (pass controller=)")
        controller = order[0]
    name = str(controller)
    h5 = os.path.join(directory, "series.h5")
    path = name if group is None else f"{group}/{name}"
    if os.path.isfile(h5) and _core.series_has(h5, path):
        columns = _core.read_series(h5, path)
    elif group is None and os.path.isfile(os.path.join(directory, name + ".csv")):
        columns = _core.read_csv_series(os.path.join(directory, name + ".csv"))
    else:
        where = f"{h5} (group '{path}')" if group is not None else f"{h5} or {name}.csv"
        raise ValueError(f"load_run: {directory}: no series of run '{name}' in {where}")
    series, units = _series(columns)
    if group is not None:
        metrics = _job_metrics(directory, summary, group, name)
    elif name == "human_only":
        metrics = summary.get("human_only")
    else:
        metrics = summary.get("controllers", {}).get(name)
    return {"metrics": metrics, "series": series, "units": units, "summary": summary}


def make(kind, scenario=None, **options):
    """A Gymnasium-API environment: kind "gain" (the aitsmc gain policy environment of `exozero
    train`) or "torque" (the five joint torques through the safety layer). See exozero.envs."""
    return ExozeroEnv(kind, scenario, **options)


def make_vec(kind, n, scenario=None, threads=None, **options):
    """n environments stepped in C++ worker threads in one call (threads default min(n, CPUs));
    the results depend on the seed and n only, not on threads."""
    return VecEnv(kind, n, scenario, threads, **options)


def format_sto(result, name=None, columns=None):
    """The OpenSim Storage (.sto) text of a run's series: joint angles [rad], interaction torques
    [N m] and cuff forces [N] (scenarios::stoColumnNames), or the `columns` given."""
    series = result["series"] if isinstance(result, dict) and "series" in result else result
    if "t" not in series:
        raise ValueError("format_sto: expected a run result or its series (with a 't' column)")
    if columns is None:
        columns = list(_core.sto_column_names([k for k in series if k != "t"]))
    missing = [c for c in columns if c not in series]
    if missing:
        raise ValueError(f"format_sto: no column '{missing[0]}' in the series")
    t = np.ascontiguousarray(series["t"], dtype=np.float64)
    values = [np.ascontiguousarray(series[c], dtype=np.float64) for c in columns]
    return _core.format_sto(name or "exozero run", t, list(columns), values)


def write_sto(result, path, name=None, columns=None):
    """Writes format_sto(result) to `path` (via a temporary file renamed into place)."""
    path = os.fspath(path)
    text = format_sto(result, name or os.path.splitext(os.path.basename(path))[0], columns)
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)
    return path
