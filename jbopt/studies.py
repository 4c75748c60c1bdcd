"""Parallel design studies: one problem file, many cases, run on Dask (docs/study.md).

    table = jbopt.study("studies/example.toml", "results/example-study", workers=2)

Three objects, in the order a study uses them:

* :class:`StudyPlan` reads and checks a study file: the problem file it names (path relative to
  the study file), an optional grid, and the cases, the full factorial of ``[vary]`` or an
  explicit ``[[cases]]`` list. A case is a set of dotted problem keys (``shaft.load``,
  ``bearing.supply[0].pressure``) with values written as in problem files; it is applied to the
  problem's raw TOML document and read by :func:`jbopt.problem_io.problem_from_dict`, so units,
  ranges and messages are the problem reader's own. Every case is checked before any case runs.
* :func:`run_case` is the task: a module-level function of the case's problem document (plain
  TOML values, never CasADi objects) that returns one row. Each worker process keeps the models
  it built (the cycle's timing is a parameter of the DAE: cases that differ only in
  ``cycle.ramp_up`` and the like share one model).
* :class:`ResultStore` appends one CSV row per finished case (flushed and fsync'ed), so that a
  killed study loses no finished case and a rerun on the same directory runs only the missing
  ones (a case is known by :attr:`Case.id`, a hash of its values as written).

Units of the results: SI throughout, listed per column in ``units.json`` next to
``results.csv``; the speeds are in rad/s and their column names say so (``lift_off_speed_rad_s``:
summary.json has them in rpm as ``lift_off_speed``). A value that does not exist is an empty cell
with a flag column saying why (``lift_off_speed_rad_s`` empty with ``lifted_off = false``); never
NaN. The Hersey
number is η·N/P with η the lubricant's low-shear viscosity at its temperature, N the shaft speed
in revolutions per second and P = W/(D·B) the specific pressure.
"""
from __future__ import annotations

import contextlib
import copy
import csv
import hashlib
import io
import itertools
import json
import math
import os
import re
import socket
import sys
import time
import warnings
from collections import OrderedDict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on Python 3.10 only
    import tomli as tomllib

from jbopt.autogrid import GridWarning, on_grid, silenced_grid_warnings
from jbopt.io import SUMMARY_UNITS
from jbopt.problem import ProblemError
from jbopt.problem_io import lookup_key, problem_from_dict
from jbopt.units import format_value

__all__ = ["StudyError", "StudyPlan", "Case", "ResultStore", "StudyTable", "run_case", "study",
           "RESULTS_FILE", "UNITS_FILE", "STUDY_FILE", "OUTPUT_UNITS"]

RESULTS_FILE, UNITS_FILE, STUDY_FILE = "results.csv", "units.json", "study.json"
_TOP_KEYS = ("name", "problem", "grid", "vary", "cases")
_KEY = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\[\d+\])?(\.[A-Za-z_][A-Za-z0-9_]*(\[\d+\])?)*$")
RPM = math.pi / 30.0  # rad/s per rpm

#: Summary outputs of a cycle that are SI already: written as they are, in jbopt.io's units.
_SI_SUMMARY = ("breakaway_torque", "breakaway_time", "wear_volume", "wear_volume_start_up",
               "wear_volume_stopping", "max_wear_depth", "peak_asperity_pressure",
               "min_film_thickness", "friction_energy", "max_drive_torque", "mass_balance_error",
               "max_elastic_deformation", "duration")

#: Output columns of a row and their units (SI). Flags say why a value is missing.
OUTPUT_UNITS = {
    # the speeds are SI, and the column names say so: summary.json has the same quantities in
    # rpm under the names without _rad_s
    "lifted_off": "-",                 # false: never lifted off; lift_off_speed_rad_s empty
    "lift_off_speed_rad_s": "rad/s",
    "touched_down": "-",               # false: no touch-down; touch_down_speed_rad_s empty
    "touch_down_speed_rad_s": "rad/s",
    "breakaway_speed_rad_s": "rad/s",
    **{k: SUMMARY_UNITS.get(k, "s") for k in _SI_SUMMARY},  # breakaway_time: s
    "specific_pressure": "Pa",         # W/(D·B)
    "viscosity": "Pa s",               # low-shear viscosity at the lubricant temperature
    "hersey_number": "-",              # η·N/P at top speed (end of the start-up phase)
    "friction_coefficient": "-",       # M_f/(W·R) at top speed (end of the start-up phase)
    "breakaway_friction_coefficient": "-",
    "lift_off_hersey_number": "-",     # η·N/P at lift-off (empty when lifted_off is false)
    "lift_off_friction_coefficient": "-",
    "grid": "-",                       # the cells the case ran on, "NxM" (its own automatic grid)
    "cpu_time": "s",
    "wall_time": "s",                  # of the whole task: model (or cache hit) + cycle
    "worker": "-",                     # host:pid of the process that ran the case
}
_BOOLS = {"lifted_off", "touched_down"}
_TEXT = {"case_id", "status", "grid", "worker"}


class StudyError(ValueError):
    """A bad study file, or a results directory that belongs to another study."""


class OutputError(ValueError):
    """A cycle ended but an output that must exist is not finite (the case's row is an error)."""


# ----------------------------------------------------------------------------------------------
# the plan: study file → checked cases
# ----------------------------------------------------------------------------------------------
def _parts(key: str) -> list[tuple[str, int | None]]:
    """``bearing.supply[0].pressure`` → [("bearing", None), ("supply", 0), ("pressure", None)]."""
    out = []
    for part in key.split("."):
        name, _, index = part.partition("[")
        out.append((name, int(index[:-1]) if index else None))
    return out


def apply_override(doc: dict, key: str, value: Any) -> None:
    """Set the dotted ``key`` of a raw problem document (in place). Tables on the way that the
    problem leaves out are created; an array index must exist. Unknown names are left to the
    problem reader, which names them (and suggests the closest valid key)."""
    node = doc
    parts = _parts(key)
    for i, (name, index) in enumerate(parts):
        last = i == len(parts) - 1
        if index is None:
            if last:
                node[name] = value
                return
            node = node.setdefault(name, {})
        else:
            items = node.get(name)
            if not isinstance(items, list) or index >= len(items):
                n = len(items) if isinstance(items, list) else 0
                where = ".".join(p if j is None else f"{p}[{j}]" for p, j in parts[:i + 1])
                raise KeyError(f"{where}: the problem has {n} [[{name}]] table(s)"
                               + (f" (indices 0..{n - 1})" if n else ""))
            if last:
                items[index] = value
                return
            node = items[index]
        if not isinstance(node, dict):
            raise KeyError(f"{key}: {name} is not a table in the problem file")


def _si_value(problem, key: str):
    """The SI float at a dotted key of a Problem (for plot axes), or None (a law, a string)."""
    if key == "lubricant.viscosity":
        return float(problem.lubricant.dynamic_viscosity())
    node = problem
    for name, index in _parts(key):
        node = getattr(node, name, None)
        if index is not None:
            node = node[index] if isinstance(node, tuple) and index < len(node) else None
    return float(node) if isinstance(node, (int, float)) and not isinstance(node, bool) else None


def _written(value) -> str:
    """A value as written in the study file: strings as they are, anything else as TOML."""
    if isinstance(value, str):
        return value
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{k} = {format_value(v)}" for k, v in value.items()) + " }"
    return format_value(value)


def _canonical(obj) -> str:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), default=str)


@dataclass(frozen=True)
class Case:
    """One case: ``values`` (dotted key → value as written), its problem document ``doc`` (the
    problem file with the values applied), ``si`` (key → SI float or None, for plots) and
    ``id``, a stable hash of the values (what resume goes by)."""

    index: int
    values: dict
    doc: dict = field(repr=False)
    si: dict = field(repr=False)
    source: str = field(repr=False)

    @property
    def id(self) -> str:
        return hashlib.sha1(_canonical(self.values).encode()).hexdigest()[:12]

    def describe(self) -> str:
        return ", ".join(f"{k} = {format_value(v)}" for k, v in self.values.items())


class StudyPlan:
    """A checked study: the problem, the grid, the varied keys and the cases (docs/study.md).

    Build one with :meth:`from_file`; every case has been read through the problem reader, so a
    plan that exists runs. ``grid`` (circumferential, axial) overrides the study file's grid."""

    def __init__(self, path, name, problem_path, problem_doc, grid, keys, case_values):
        self.path, self.name, self.problem_path = str(path), name, str(problem_path)
        self.problem_doc, self.grid, self.keys = problem_doc, grid, tuple(keys)
        self.cases = self._check(case_values)

    @classmethod
    def from_file(cls, path, grid=None) -> "StudyPlan":
        path = Path(path)
        try:
            doc = tomllib.loads(path.read_text(encoding="utf-8"))
        except OSError as err:
            raise StudyError(f"{path}: cannot read the study file ({err.strerror or err})"
                             ) from None
        except (UnicodeDecodeError, tomllib.TOMLDecodeError) as err:
            raise StudyError(f"{path}: is not a valid TOML file: {err}") from None
        for key in doc:
            if key not in _TOP_KEYS:
                raise StudyError(f"{path}: {key}: unknown key; valid keys: {', '.join(_TOP_KEYS)}")
        problem_path, problem_doc = cls._problem(path, doc)
        if grid is None and "grid" in doc:
            grid = cls._grid(path, doc["grid"])
        keys, values = cls._case_values(path, doc, problem_doc)
        name = doc.get("name", path.stem)
        if not isinstance(name, str) or not name:
            raise StudyError(f"{path}: name = {format_value(name)}: must be a non-empty string")
        return cls(path, name, problem_path, problem_doc, grid, keys, values)

    @staticmethod
    def _problem(path: Path, doc) -> tuple[Path, dict]:
        rel = doc.get("problem")
        if not isinstance(rel, str):
            raise StudyError(f"{path}: problem = {format_value(rel)}: required: the problem file, "
                             'a path relative to the study file, e.g. "../problems/testrig.toml"')
        problem_path = Path(os.path.normpath(path.parent / rel))
        try:
            return problem_path, tomllib.loads(problem_path.read_text(encoding="utf-8"))
        except OSError as err:
            raise StudyError(f"{path}: problem = {rel!r}: cannot read {problem_path} "
                             f"({err.strerror or err})") from None
        except (UnicodeDecodeError, tomllib.TOMLDecodeError) as err:
            raise StudyError(f"{path}: problem = {rel!r}: {problem_path} is not valid TOML: "
                             f"{err}") from None

    @staticmethod
    def _grid(path: Path, value) -> tuple[int, int]:
        from jbopt.grid import parse_grid

        text = "x".join(str(v) for v in value) if isinstance(value, list) else value
        if isinstance(text, str) and text.strip().lower() == "auto":
            return "auto"  # the automatic grid of each case (jbopt.auto_grid)
        try:
            if not isinstance(text, str):
                raise ValueError("expected CIRCUMFERENTIALxAXIAL")
            return parse_grid(text)
        except ValueError as err:
            raise StudyError(f"{path}: grid = {format_value(value)}: {err} (a string such as "
                             '"12x4", or [12, 4], or "auto")') from None

    @staticmethod
    def _case_values(path: Path, doc, problem_doc) -> tuple[list[str], list[dict]]:
        vary, cases = doc.get("vary"), doc.get("cases")
        if (vary is None) == (cases is None):
            raise StudyError(f"{path}: needs exactly one of [vary] (the full factorial of lists of "
                             "values) and [[cases]] (explicit cases)")
        if vary is not None:
            if not isinstance(vary, dict) or not vary:
                raise StudyError(f"{path}: [vary] must be a table of dotted problem keys with "
                                 'lists of values, e.g. "shaft.load" = ["1 kN", "2 kN"]')
            for key, values in vary.items():
                _check_key(path, "vary", key)
                if not isinstance(values, list) or not values:
                    raise StudyError(f"{path}: vary.{key} = {format_value(values)}: must be a "
                                     'non-empty list of values, e.g. ["1 kN", "2 kN"]')
            keys = list(vary)
            return keys, [dict(zip(keys, combo)) for combo in itertools.product(*vary.values())]
        if not isinstance(cases, list) or not cases or not all(isinstance(c, dict) for c in cases):
            raise StudyError(f"{path}: cases must be [[cases]] tables of dotted problem keys")
        keys = list(dict.fromkeys(k for c in cases for k in c))
        out = []
        for i, c in enumerate(cases):
            for key in c:
                _check_key(path, f"cases[{i}]", key)
            values = {}
            for key in keys:  # a key a case leaves out keeps the problem file's value
                if key in c:
                    values[key] = c[key]
                    continue
                found, raw = lookup_key(problem_doc, key)
                if not found:
                    raise StudyError(f"{path}: cases[{i}] leaves out {key!r}, which other cases "
                                     "set and the problem file does not give: set it")
                values[key] = raw
            out.append(values)
        return keys, out

    def _check(self, case_values) -> list[Case]:
        """Every case through the problem reader; one error per distinct bad key and value."""
        errors, cases, seen = {}, [], {}
        for i, values in enumerate(case_values):
            doc = copy.deepcopy(self.problem_doc)
            source = f"{self.path}: case {i + 1} of {len(case_values)}"
            try:
                for key, value in values.items():
                    apply_override(doc, key, value)
                problem = problem_from_dict(doc, f"{source} ({self.problem_path})")
                if self.grid is not None:
                    problem = on_grid(problem, self.grid)
            except KeyError as err:
                errors.setdefault(str(err), f"{source}: {err.args[0]}")
                continue
            except ProblemError as err:
                what = (err.key, format_value(err.value), err.accepted)
                desc = ", ".join(f"{k} = {format_value(v)}" for k, v in values.items())
                errors.setdefault(what, f"{source} ({desc}): {err.key} = "
                                        f"{format_value(err.value)}: {err.accepted}")
                continue
            written = {k: _written(v) for k, v in values.items()}
            case = Case(i, written, doc, {k: _si_value(problem, k) for k in values}, source)
            if case.id in seen:
                raise StudyError(f"{source} repeats case {seen[case.id] + 1} "
                                 f"({case.describe()})")
            seen[case.id] = i
            cases.append(case)
        if errors:
            raise StudyError("\n".join(errors.values()))
        return cases

    @property
    def fingerprint(self) -> dict:
        """What a results directory must match to be resumed: the problem, grid and keys."""
        return {"problem": hashlib.sha1(_canonical(self.problem_doc).encode()).hexdigest(),
                "grid": (self.grid if isinstance(self.grid, str) else list(self.grid))
                if self.grid else None, "keys": list(self.keys)}

    @property
    def columns(self) -> list[str]:
        return ["case_id", *self.keys, "status", *OUTPUT_UNITS]

    def __len__(self) -> int:
        return len(self.cases)

    def grid_warning(self) -> str | None:
        """One line if the plan's grid is much coarser than converged for any of its cases
        (jbopt.grid_warning on each case's problem: the load, oil and geometry a case varies
        change the grid a converged answer needs), naming how many cases and the first; else
        None. Cheap (no model): said once before a study runs."""
        from jbopt.autogrid import grid_warning

        found = []
        for case in self.cases:
            problem = problem_from_dict(copy.deepcopy(case.doc), case.source)
            msg = grid_warning(problem, self.grid)
            if msg is not None:
                found.append((case, msg))
        if not found:
            return None
        case, msg = found[0]
        return (f"{msg} [{len(found)} of {len(self.cases)} cases; the first: case "
                f"{case.index + 1} ({case.describe()})]")

    def __str__(self) -> str:
        own = self.problem_doc.get("grid")
        if self.grid == "auto":
            g = "each case's automatic grid"
        elif self.grid is None and (not isinstance(own, dict) or own.get("auto") is True):
            g = "each case's automatic grid (the problem's grid)"  # no [grid], or auto = true
        else:
            g = f"{self.grid[0]}x{self.grid[1]} grid" if self.grid else "the problem's grid"
        n = len(self.cases)
        return (f"study '{self.name}' ({self.path}): {n} case{'s' if n != 1 else ''} of "
                f"{self.problem_path} on {g}, varying {', '.join(self.keys)}")


def _check_key(path, where, key):
    if not _KEY.match(key):
        raise StudyError(f'{path}: {where}."{key}": not a dotted problem key (e.g. "shaft.load" '
                         'or "bearing.supply[0].pressure")')


# ----------------------------------------------------------------------------------------------
# the task: one case → one row (runs on a Dask worker)
# ----------------------------------------------------------------------------------------------
#: Keys of [cycle] that are DAE parameters (segment durations and accelerations), not structure:
#: cases differing only in these reuse one model (BearingModel reads only cycle.top_speed).
# cycle keys a built model does not depend on (jbopt.cycle.simulate_cycle reads them from the
# case's own problem): cases that differ only in these share one model
_CYCLE_PARAMETERS = ("ramp_up", "hold", "ramp_down", "rest", "segments", "drive_torque_limit",
                     "drive_power_limit")
_MODELS: OrderedDict = OrderedDict()  # per worker process: structure key → BearingModel
_MAX_MODELS = 4  # a 64x16 model holds tens of MB of CasADi functions


def _model_key(doc: dict, grid) -> str:
    d = dict(doc)
    d["cycle"] = {k: v for k, v in dict(doc.get("cycle", {})).items()
                  if k not in _CYCLE_PARAMETERS}
    return _canonical([d, grid])


def _model_for(problem, doc, grid):
    from jbopt.model import BearingModel

    key = _model_key(doc, grid)
    if key in _MODELS:
        _MODELS.move_to_end(key)
        return _MODELS[key]
    model = BearingModel(problem)
    _MODELS[key] = model
    while len(_MODELS) > _MAX_MODELS:
        _MODELS.popitem(last=False)
    return model


def _finite(value) -> float | None:
    """A summary value as a float, None when it does not exist (NaN, or None)."""
    if value is None:
        return None
    value = float(value)
    return value if math.isfinite(value) else None


def case_outputs(problem, result) -> dict:
    """The output columns of a row (SI, see OUTPUT_UNITS) from a cycle result."""
    import numpy as np

    s = result.summary
    load, radius = problem.shaft.load, problem.bearing.diameter / 2
    eta = float(problem.lubricant.dynamic_viscosity())
    P = load / (problem.bearing.diameter * problem.bearing.width)
    rpm = np.asarray(result.speed_rpm)
    torque = np.asarray(result.friction_torque)
    up = np.flatnonzero(np.asarray(result.phase) == "start-up")
    i_top = int(up[-1]) if len(up) else int(np.argmax(rpm))
    lift, touch = _finite(s["lift_off_speed"]), _finite(s["touch_down_speed"])
    row = {"lifted_off": lift is not None, "touched_down": touch is not None,
           "lift_off_speed_rad_s": None if lift is None else lift * RPM,
           "touch_down_speed_rad_s": None if touch is None else touch * RPM,
           "breakaway_speed_rad_s": float(s["breakaway_speed"]) * RPM}
    for key in (*_SI_SUMMARY, "cpu_time"):
        row[key] = float(s[key])
    row.update(specific_pressure=P, viscosity=eta,
               hersey_number=eta * float(rpm[i_top]) / 60 / P,
               friction_coefficient=float(torque[i_top]) / (load * radius),
               breakaway_friction_coefficient=row["breakaway_torque"] / (load * radius),
               lift_off_hersey_number=None, lift_off_friction_coefficient=None)
    if lift is not None and len(up):
        i = int(up[np.argmin(np.abs(rpm[up] - lift))])  # the start-up sample nearest lift-off
        row["lift_off_hersey_number"] = eta * lift / 60 / P
        row["lift_off_friction_coefficient"] = float(torque[i]) / (load * radius)
    bad = [k for k, v in row.items() if isinstance(v, float) and not math.isfinite(v)]
    if bad:
        raise OutputError(f"non-finite outputs {', '.join(bad)}")
    return row


def _one_line(err: BaseException) -> str:
    text = " ".join(str(err).split())
    return text[:500] if text else type(err).__name__


def run_case(problem_doc: dict, grid=None, case_id: str = "", source: str = "<case>") -> dict:
    """Run one case: the problem document (plain TOML values), optionally on ``grid``, through
    one start-stop cycle. Returns its row (output columns, ``status``, ``wall_time``); a jbopt
    error (bad problem, IDAS or equilibrium failure) is a row with ``status = "error: ..."``."""
    from jbopt.cycle import CycleError, simulate_cycle
    from jbopt.newton import NewtonError
    from jbopt.steady import EquilibriumError

    t0 = time.perf_counter()
    row = {"case_id": case_id}
    try:
        problem = problem_from_dict(problem_doc, source)
        problem = on_grid(problem, grid)
        row["grid"] = f"{problem.grid.circumferential}x{problem.grid.axial}"
        # the model is keyed by the resolved grid: an automatic grid may differ between cases
        with silenced_grid_warnings():  # the study said it once (StudyPlan.grid_warning)
            result = simulate_cycle(problem, model=_model_for(problem, problem_doc,
                                                              repr(problem.grid)))
        row.update(status="ok", **case_outputs(problem, result))
    except (ProblemError, CycleError, EquilibriumError, NewtonError, OutputError) as err:
        row["status"] = f"error: {_one_line(err)}"
    row["wall_time"] = time.perf_counter() - t0
    row["worker"] = f"{socket.gethostname()}:{os.getpid()}"
    return row


# ----------------------------------------------------------------------------------------------
# the data handler: results.csv (append-only, resumable) and units.json
# ----------------------------------------------------------------------------------------------
def _cell(value) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        if not math.isfinite(value):  # run_case never returns one: a bug, not a missing value
            raise ValueError(f"refusing to write the non-finite value {value!r}")
        return repr(float(value))  # a NumPy float's repr is not a number
    return str(value)


def parse_cell(text: str, as_text: bool = False, as_bool: bool = False):
    """A cell of a ResultStore's CSV back to its value (the inverse of how rows are written):
    ``as_text`` columns as written, else an empty cell None, ``as_bool`` columns "true" → True,
    the rest floats. (jbopt.life and jbopt.fronts read their rows with it too.)"""
    if as_text:
        return text
    if text == "":
        return None
    if as_bool:
        return text == "true"
    return float(text)


def _parse(column: str, text: str):
    return parse_cell(text, column in _TEXT or column not in OUTPUT_UNITS, column in _BOOLS)


class ResultStore:
    """``results.csv`` in ``out``, one row per finished case, and ``units.json`` (column → unit).

    Rows are appended, flushed and fsync'ed one at a time: a study killed at any instant keeps
    every row it wrote; a row cut short by the kill is dropped on reopening. ``done`` maps the
    case ids already in the file to their rows (resume). ``study.json`` holds the plan's
    fingerprint: a directory of another study (other problem, grid or keys) is refused.
    ``name`` and ``units`` (column → unit) let other runs on this machinery (jbopt.life) keep
    their own file and columns."""

    def __init__(self, out, columns, fingerprint: dict | None = None, name: str = RESULTS_FILE,
                 units: dict | None = None):
        self.out, self.columns = Path(out), list(columns)
        self.path = self.out / name
        self.out.mkdir(parents=True, exist_ok=True)
        if fingerprint is not None:
            self._check_fingerprint(fingerprint)
        units = {c: (OUTPUT_UNITS if units is None else units).get(c, "as written")
                 for c in self.columns}
        units["case_id"] = units["status"] = "-"
        _write_atomic(self.out / UNITS_FILE, json.dumps(units, indent=1) + "\n")
        self.done = self._recover()

    def _check_fingerprint(self, fingerprint):
        check_fingerprint(self.out / STUDY_FILE, fingerprint,
                          f"--out {str(self.out)!r}: holds the results of another study")

    def _recover(self) -> dict:
        data = self.path.read_bytes() if self.path.exists() else b""
        keep = data[:data.rfind(b"\n") + 1]  # whole lines only: a kill may cut the last row
        if len(keep) != len(data):
            with open(self.path, "r+b") as f:
                f.truncate(len(keep))
                os.fsync(f.fileno())
        if not keep:
            self._append(",".join(self.columns) + "\n")
            return {}
        reader = csv.DictReader(io.StringIO(keep.decode("utf-8")))
        if reader.fieldnames != self.columns:
            raise StudyError(f"{self.path}: its columns are not this study's (written by another "
                             "version or study); choose another --out directory")
        return {row["case_id"]: row for row in reader}

    def _append(self, text: str):
        with open(self.path, "a", encoding="utf-8", newline="") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())

    def write(self, row: dict) -> None:
        """Append one row (missing columns are empty), durably."""
        buf = io.StringIO()
        csv.writer(buf, lineterminator="\n").writerow([_cell(row.get(c)) for c in self.columns])
        self._append(buf.getvalue())
        self.done[row["case_id"]] = {c: _cell(row.get(c)) for c in self.columns}

    def table(self, plan: "StudyPlan | None" = None) -> "StudyTable":
        """The rows as a :class:`StudyTable` (in the plan's case order when given)."""
        rows = list(self.done.values())
        if plan is not None:
            order = {c.id: c.index for c in plan.cases}
            rows = sorted((r for r in rows if r["case_id"] in order),
                          key=lambda r: order[r["case_id"]])
        typed = [{c: _parse(c, r[c]) for c in self.columns} for r in rows]
        return StudyTable(self.columns, typed, self.path)


def check_fingerprint(path: Path, fingerprint: dict, refusal: str) -> None:
    """Write ``fingerprint`` (what a results directory must match to be resumed) to ``path``, or,
    if one is there, raise StudyError ``refusal (its KEYS differ); ...`` when it differs."""
    mine = json.loads(json.dumps(fingerprint))  # as it reads back (tuples become lists)
    if path.exists():
        saved = json.loads(path.read_text(encoding="utf-8"))
        if saved != mine:
            what = [k for k in mine if saved.get(k) != mine[k]]
            raise StudyError(f"{refusal} (its {', '.join(what)} differ); choose another directory")
    else:
        _write_atomic(path, json.dumps(mine, indent=1) + "\n")


def _write_atomic(path: Path, text: str):
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


@dataclass
class StudyTable:
    """The rows of a study (typed: floats, bools, strings; None where a value does not exist)."""

    columns: list
    rows: list
    path: Path

    def __len__(self) -> int:
        return len(self.rows)

    def column(self, name: str) -> list:
        return [r[name] for r in self.rows]

    def array(self, name: str):
        """A numeric column as a float array, NaN where the value does not exist (in memory
        only, for plotting; the file has an empty cell and a flag)."""
        import numpy as np

        return np.array([np.nan if v is None else float(v) for v in self.column(name)])

    @property
    def failed(self) -> list:
        return [r for r in self.rows if r["status"] != "ok"]

    def __str__(self) -> str:
        lifted = sum(1 for r in self.rows if r.get("lifted_off") is False)
        return (f"{len(self.rows)} cases in {self.path}: {len(self.rows) - len(self.failed)} ok, "
                f"{len(self.failed)} failed, {lifted} never lifted off")


# ----------------------------------------------------------------------------------------------
# running a plan on Dask
# ----------------------------------------------------------------------------------------------
def _error_row(case: Case, message: str) -> dict:
    return {"case_id": case.id, "status": f"error: {message}"}


def local_workers(workers, n_todo) -> int:
    """The worker processes of the local cluster: ``workers`` (default: the machine's cores),
    at most one per task to run, at least one."""
    return max(1, min(workers or os.cpu_count() or 1, n_todo))


@contextlib.contextmanager
def _client(workers, scheduler, n_todo):
    """A Dask client: on the cluster at ``scheduler``, else on a LocalCluster of ``workers``
    single-threaded processes (CasADi and the solver output redirection are process-wide).
    Closed client first, then cluster.

    The local scheduler never declares a silent worker dead (``worker-ttl`` off): IDAS with KLU
    (jbopt.klu) holds the GIL through a whole integrator call, so the worker sends no heartbeat
    while it runs, and on a fine grid a call can outlast the default 5 minutes (measured: a
    robustness case's worker restarted after 347 s silent). A worker that dies is still seen,
    by its process ending. On an external cluster its own setting applies (docs/study.md).
    The local workers die with this process (jbopt.worker_plugin), ``kill -9`` included."""
    import dask
    from dask.distributed import Client, LocalCluster

    from jbopt.worker_plugin import DieWithParent

    with contextlib.ExitStack() as stack:
        if scheduler is not None:
            client = stack.enter_context(Client(scheduler, timeout="10s"))
        else:
            stack.enter_context(dask.config.set({"distributed.scheduler.worker-ttl": None}))
            n = local_workers(workers, n_todo)
            cluster = stack.enter_context(LocalCluster(
                n_workers=n, threads_per_worker=1, processes=True, host="127.0.0.1",
                # a free port: None still starts the dashboard on 8787, and a second Dask on
                # the machine then makes it warn (an error under warnings-as-errors)
                dashboard_address=":0",
                plugins=(DieWithParent(),)))  # no worker outlives a kill -9 of this process
            client = stack.enter_context(Client(cluster))
        yield client


def _run_cases(plan: StudyPlan, todo: list, store: ResultStore, workers, scheduler,
               progress: bool) -> int:
    """Submit one task per case; write each row as its task ends. Returns the failed count."""
    from tqdm import tqdm

    failed, cases = 0, {c.id: c for c in todo}
    with tqdm(total=len(todo), unit="case", desc=f"study {plan.name}", disable=not progress,
              bar_format="{l_bar}{bar}| {n}/{total} [{elapsed}<{remaining}{postfix}]",
              postfix="0 failed") as bar:
        def finished(case_id, row):
            nonlocal failed
            row.update({k: cases[case_id].values[k] for k in plan.keys})
            store.write(row)
            failed += row["status"] != "ok"
            bar.update(1)
            bar.set_postfix_str(f"{failed} failed")

        def died(case_id, err):  # the case kills its worker (a crash, memory)
            return _error_row(cases[case_id], f"the worker running this case died ({err})")

        run_tasks({c.id: (run_case, (c.doc, plan.grid, c.id, c.source), f"jbopt-case-{c.id}")
                   for c in todo}, workers, scheduler, finished, died)
    return failed


def run_tasks(tasks: dict, workers, scheduler, finished, died) -> None:
    """Run ``tasks`` {item: (function, args, key prefix)} as Dask tasks on :func:`_client`'s
    cluster and call ``finished(item, row)`` with each task's row as it ends, in the order they
    end; a task whose worker died (a crash, memory) gives the row ``died(item, error)``. An
    exception (Ctrl-C included) cancels the tasks not yet done. The one task loop of jbopt
    study, jbopt.life and jbopt.fronts."""
    from dask.distributed import KilledWorker, as_completed

    with _client(workers, scheduler, len(tasks)) as client:
        futures = {client.submit(f, *args, pure=False, key=f"{key}-{os.urandom(4).hex()}"): item
                   for item, (f, args, key) in tasks.items()}
        lost = False
        try:
            for fut in as_completed(futures):
                item = futures[fut]
                try:
                    row = fut.result()
                except KilledWorker as err:
                    row, lost = died(item, err), True
                finished(item, row)
        except BaseException:
            client.cancel(list(futures))
            raise
        if lost:
            _await_restarted_workers(client)


def _await_restarted_workers(client) -> None:
    """After a worker died, its nanny restarts it even once Dask has given up on the task;
    closing the LocalCluster in the middle of that restart fails inside Dask ("can only join a
    started process"). So wait until every worker is registered again; if one never comes back
    (the timeout), closing proceeds as it would have. An external cluster is not ours to wait on."""
    cluster = getattr(client, "cluster", None)
    if cluster is None:
        return
    try:
        client.wait_for_workers(len(cluster.worker_spec), timeout=60)
    except TimeoutError:
        pass


def study(study_file_or_plan, out, workers: int | None = None, scheduler: str | None = None,
          progress: bool = True, grid=None) -> StudyTable:
    """Run a study (a study file or a :class:`StudyPlan`) into the directory ``out``.

    ``workers``: processes of the LocalCluster (default: the machine's cores); ``scheduler``: the
    address of an existing Dask cluster (e.g. ``"tcp://10.0.0.5:8786"``), used instead. Cases
    already in ``out/results.csv`` are not run again. Returns the table of every case of the
    plan. A bad study file raises :class:`StudyError` before any case runs. Scripts that call
    this with the default LocalCluster need an ``if __name__ == "__main__":`` guard (the worker
    processes are spawned)."""
    plan = (study_file_or_plan if isinstance(study_file_or_plan, StudyPlan)
            else StudyPlan.from_file(study_file_or_plan, grid=grid))
    if workers is not None and scheduler is not None:
        raise ValueError("workers: the workers of an existing cluster (scheduler) are its own; "
                         "give one of workers and scheduler")
    store = ResultStore(out, plan.columns, plan.fingerprint)
    todo = [c for c in plan.cases if c.id not in store.done]
    coarse = plan.grid_warning() if todo else None
    if coarse is not None:  # once for the whole study, at the caller's line
        warnings.warn(coarse, GridWarning, stacklevel=2)
    if todo:
        _run_cases(plan, todo, store, workers, scheduler, progress)
    return store.table(plan)
