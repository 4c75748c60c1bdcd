"""Result files: a start–stop cycle or a steady state written to disk, and read back.

A cycle directory (see docs/cli.md) holds

* ``summary.json``: the result's ``summary`` dict plus ``problem`` (its name), ``grid`` and
  ``units`` (the unit of every numerical summary entry); NaN and infinities are written as
  ``null`` so that every JSON reader accepts the file.
* ``timeseries.csv``: one row per output sample, one column per array of
  :attr:`CycleResult.TIME_SERIES` plus the ``phase`` column (``start-up`` / ``stopping``);
  the header names the unit of every column, e.g. ``t [s],speed_rpm [rpm],...``.
* ``fields.npz``: the fields (film_pressure, fill_ratio, asperity_pressure, film_thickness, all
  (Nc, Na) in SI) at each of :meth:`CycleResult.key_instants`, keyed ``<instant>/<field>``
  (plus ``<instant>/t`` [s] and ``<instant>/speed_rpm``), the instant names and times
  (``instants``, ``instant_times`` [s]), the cell centres ``theta`` [rad] and ``y`` [m] and the
  shell ``wear_depth`` [m] of the cycle.
* ``problem.toml`` (when the problem is given): the problem as run, readable by
  :func:`jbopt.problem.load_problem`.

Everything is SI, as inside the code (docs/conventions.md), except where a column name says
otherwise (``speed_rpm``, ``attitude_angle_deg``).
"""
from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np

__all__ = [
    "TIME_SERIES_UNITS", "SUMMARY_UNITS", "STEADY_UNITS", "FIELD_NAMES", "json_safe",
    "save_cycle", "load_cycle_summary", "load_timeseries", "load_fields", "steady_json",
    "save_steady",
]

#: unit of every time series of a CycleResult ("-" = dimensionless)
TIME_SERIES_UNITS = {
    "t": "s",
    "speed_rpm": "rpm",
    "eccentricity_ratio": "-",
    "attitude_angle_deg": "deg",
    "min_film_thickness": "m",
    "max_film_pressure": "Pa",
    "max_asperity_pressure": "Pa",
    "asperity_load_share": "-",
    "hydrodynamic_torque": "N m",
    "asperity_torque": "N m",
    "friction_torque": "N m",
    "drive_torque": "N m",
    "acceleration": "rad/s^2",
    "wear_volume": "m^3",
    "friction_energy": "J",
    "mass_balance_error": "-",
    "shaft_x": "m",
    "shaft_y": "m",
    "phase": "-",
}

#: unit of every numerical entry of CycleResult.summary
SUMMARY_UNITS = {
    "breakaway_torque": "N m",
    "lift_off_speed": "rpm",
    "touch_down_speed": "rpm",
    "wear_volume": "m^3",
    "wear_volume_start_up": "m^3",
    "wear_volume_stopping": "m^3",
    "max_wear_depth": "m",
    "peak_asperity_pressure": "Pa",
    "min_film_thickness": "m",
    "friction_energy": "J",
    "max_drive_torque": "N m",
    "mass_balance_error": "-",
    "max_elastic_deformation": "m",
    "elastic_gap_residual": "-",
    "duration": "s",
    "cpu_time": "s",
    "build_time": "s",
}

#: unit of every scalar of a SteadyState
STEADY_UNITS = {
    "speed_rpm": "rpm",
    "load": "N",
    "eccentricity_ratio": "-",
    "attitude_angle_deg": "deg",
    "min_film_thickness": "m",
    "max_film_pressure": "Pa",
    "max_asperity_pressure": "Pa",
    "friction_torque": "N m",
    "hydrodynamic_torque": "N m",
    "asperity_torque": "N m",
    "friction_coefficient": "-",
    "side_flow": "m^3/s",
    "asperity_load_share": "-",
    "newton_iterations": "-",
    "cpu_time": "s",
}

FIELD_NAMES = ("film_pressure", "fill_ratio", "asperity_pressure", "film_thickness",
               "elastic_deformation")

SUMMARY_FILE, TIMESERIES_FILE, FIELDS_FILE, PROBLEM_FILE = (
    "summary.json", "timeseries.csv", "fields.npz", "problem.toml")


# ----------------------------------------------------------------------------------------------
# JSON
# ----------------------------------------------------------------------------------------------
def json_safe(obj):
    """``obj`` with numpy scalars/arrays as Python numbers/lists and NaN/±inf as ``None``."""
    if isinstance(obj, dict):
        return {str(k): json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_safe(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return json_safe(obj.tolist())
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        x = float(obj)
        return x if math.isfinite(x) else None
    if isinstance(obj, Path):
        return str(obj)
    return obj


def _dumps(obj) -> str:
    # allow_nan=False: a NaN that slipped through would be a bug, not a silently invalid file
    return json.dumps(json_safe(obj), indent=2, allow_nan=False) + "\n"


def _problem_name(result, problem):
    if problem is not None:
        return problem.name
    model = getattr(result, "model", None)
    return getattr(getattr(model, "problem", None), "name", None)


# ----------------------------------------------------------------------------------------------
# cycle
# ----------------------------------------------------------------------------------------------
def _series_names(result) -> list[str]:
    return list(type(result).TIME_SERIES)


def _unit(name: str) -> str:
    return TIME_SERIES_UNITS.get(name, "?")


def save_cycle(result, out_dir, problem=None) -> dict[str, Path]:
    """Write a CycleResult to ``out_dir`` (created if needed); return {kind: path} of the files.

    ``problem`` (optional) adds its name to the summary and writes it as ``problem.toml``.
    A result without its model (e.g. rebuilt from files) gets no ``fields.npz`` instants, only
    the wear depth.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = {}

    summary = {"problem": _problem_name(result, problem), **dict(result.summary)}
    summary["grid"] = [int(n) for n in result.grid_shape]
    summary["radial_clearance"] = float(result.radial_clearance)
    summary["samples"] = int(len(result.t))
    summary["units"] = {**SUMMARY_UNITS, "radial_clearance": "m"}
    path = out / SUMMARY_FILE
    path.write_text(_dumps(summary), encoding="utf-8")
    written["summary"] = path

    names = _series_names(result)
    path = out / TIMESERIES_FILE
    with open(path, "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow([f"{n} [{_unit(n)}]" for n in names] + [f"phase [{_unit('phase')}]"])
        cols = [np.asarray(getattr(result, n), float) for n in names]
        phase = np.asarray(result.phase).astype(str)
        for i in range(len(result.t)):
            w.writerow([repr(float(c[i])) for c in cols] + [phase[i]])
    written["timeseries"] = path

    arrays = {"wear_depth": np.asarray(result.wear_depth, float)}
    nc, na = result.grid_shape
    arrays["theta"] = (np.arange(nc) + 0.5) * 2 * np.pi / nc
    model = getattr(result, "model", None)
    if model is not None:
        arrays["theta"] = np.asarray(model.grid.theta, float)
        arrays["y"] = np.asarray(model.grid.y, float)
        instants = result.key_instants()
        arrays["instants"] = np.array(list(instants), dtype=str)
        arrays["instant_times"] = np.array(list(instants.values()), float)
        for name, t in instants.items():
            fields = result.fields_at(t)
            arrays[f"{name}/t"] = np.float64(fields["t"])
            arrays[f"{name}/speed_rpm"] = np.float64(fields["speed_rpm"])
            for key in FIELD_NAMES:
                arrays[f"{name}/{key}"] = np.asarray(fields[key], float)
    path = out / FIELDS_FILE
    np.savez_compressed(path, **arrays)
    written["fields"] = path

    if problem is not None:
        from jbopt.problem import save_problem

        path = out / PROBLEM_FILE
        save_problem(problem, path)
        written["problem"] = path
    return written


def load_cycle_summary(out_dir) -> dict:
    """``summary.json`` of a cycle directory, with ``null`` read back as NaN for numbers."""
    d = json.loads((Path(out_dir) / SUMMARY_FILE).read_text(encoding="utf-8"))
    units = d.get("units", SUMMARY_UNITS)
    return {k: (float("nan") if v is None and k in units else v) for k, v in d.items()}


def load_timeseries(out_dir, with_units: bool = False):
    """``timeseries.csv`` as {name: array} (floats; ``phase`` as strings).

    With ``with_units=True`` returns ``(series, units)`` with units = {name: unit string}.
    """
    path = Path(out_dir) / TIMESERIES_FILE
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise ValueError(f"{path}: empty file, expected a header row")
    names, units = [], {}
    for col in rows[0]:
        name, _, unit = col.partition(" [")
        names.append(name)
        units[name] = unit.rstrip("]")
    data = list(zip(*rows[1:])) if len(rows) > 1 else [()] * len(names)
    series = {}
    for name, col in zip(names, data):
        series[name] = np.array(col, dtype=str) if name == "phase" else np.array(col, float)
    return (series, units) if with_units else series


def load_fields(out_dir) -> dict:
    """``fields.npz`` of a cycle directory as a plain dict of arrays."""
    with np.load(Path(out_dir) / FIELDS_FILE, allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


# ----------------------------------------------------------------------------------------------
# steady state
# ----------------------------------------------------------------------------------------------
def steady_json(state) -> str:
    """The scalars of a SteadyState as JSON text (SI, NaN as null)."""
    return _dumps(state.scalars())


def save_steady(state, path) -> Path:
    """Write :func:`steady_json` of ``state`` to ``path`` (parent directories created)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(steady_json(state), encoding="utf-8")
    return path
