"""Life in starts: how many start–stop cycles each start-up ramp gives until the shell is worn
to a depth (docs/wear.md, "Life in starts").

    result = jbopt.life(problem, limit_depth=2e-6, ramps=["linear", "fastest", "slow"],
                        grid=(48, 4), cycles=200000, workers=2, out="results/life")

Each ramp is one case: a wear run (:func:`jbopt.wear.grow_wear` with ``until_depth``) of the
problem with that start-up ramp in its cycle, the rest of the cycle (hold, stop, rest) the
problem's own. The ramps (reused from :mod:`jbopt.optimise`, none written here):

* ``linear``: the problem's own cycle;
* ``fastest``: the drive's torque limit until top speed (:func:`jbopt.optimise.fastest_ramp`),
  then the hold, padded to the problem's ramp time (``fastest_cycle_segments``);
* ``slow``: the hand-made linear ramp (:func:`jbopt.optimise.hand_made_ramps`) of
  ``slow_ramp_time`` (default 4 × the problem's ramp_up: 2 s on the rig, the slow ramp of
  notebook 04's ramp map);
* ``optimal``: the new bearing's optimum (:func:`jbopt.optimise_ramp`, ``segments`` pieces),
  held for the whole life;
* ``schedule``: the ramp re-optimised at the wear states where the deepest wear first reaches
  the ``schedule`` fractions of the limit (default 0, 1/3, 2/3): stage s grows the scar with the
  optimum found on the shell at its start, until the next fraction (the last stage until the
  limit). Each optimum is found on the shell at its stage's start
  (``optimise_ramp(..., wear_depth=...)``).

Cases run in parallel on the Dask machinery of ``jbopt study`` (:mod:`jbopt.studies`: its local
cluster and its append-only, fsync'ed :class:`~jbopt.studies.ResultStore`). ``out`` holds
``life.csv`` (one row per finished ramp, written as its case ends), ``units.json``,
``life.json`` (the run's fingerprint: another problem, grid or setting is refused), ``life.png``
(deepest wear against cycles, one curve per ramp) and ``wear/<ramp>/`` (each case's resumable
wear run; a schedule has ``wear/schedule/stage<s>/``). A killed run (kill -9) restarted on the
same ``out`` runs only the ramps without a row, and each of those continues its saved wear run
(an optimum already found is read back from the run's problem.toml, not searched again).

Units: SI (m, m³, s, rad/s, N m); ``first_lift_off_speed`` in rad/s as in study rows. A value
that does not exist is an empty cell with a flag (``lifted_off``, ``end_criterion``), never NaN.
"""
from __future__ import annotations

import hashlib
import math
import os
import socket
import time
import warnings
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

__all__ = ["RAMPS", "LIFE_FILE", "LIFE_PLOT", "LIFE_UNITS", "LifeResult", "life", "run_ramp",
           "ramp_segments", "life_grid_problem"]

RAMPS = ("linear", "fastest", "slow", "optimal", "schedule")
LIFE_FILE, LIFE_PLOT, FINGERPRINT_FILE = "life.csv", "life.png", "life.json"
#: columns of life.csv and their units (SI)
LIFE_UNITS = {
    "ramp": "-", "status": "-",
    "cycles_to_limit": "-",         # interpolated; empty when no limit is reached in `cycles`
    "end_criterion": "-",           # until_depth | until_min_film | until_friction_rise | empty
    "first_start_wear": "m^3",      # start-up wear of the first start (new shell)
    "first_lift_off_speed": "rad/s",  # of the first start; empty when lifted_off is false
    "lifted_off": "-",
    "final_cycles": "-",            # cycles of the last snapshot
    "final_max_wear_depth": "m",
    "final_wear_per_cycle": "m^3",  # wear volume per cycle on the last snapshot
    "blocks": "-",                  # wear blocks (cycle integrations - 1, summed over stages)
    "stages": "-",                  # ramps used (1, or the schedule's stages)
    "cpu_time": "s",                # of the case's worker process (optimisations included)
    "wall_time": "s",
    "worker": "-",
}
_TEXT = {"case_id", "ramp", "status", "end_criterion", "worker"}
_BOOLS = {"lifted_off"}
SCHEDULE = (0.0, 1 / 3, 2 / 3)
RPM = math.pi / 30


# ----------------------------------------------------------------------------------------------
# the ramps
# ----------------------------------------------------------------------------------------------
def _optimum_segments(problem, settings, wear_depth=None):
    """The whole cycle of the least-wear start-up (jbopt.optimise_ramp) on the new shell or on
    the worn one ``wear_depth``."""
    from jbopt.optimise import optimise_ramp

    opt = optimise_ramp(problem, segments=settings["segments"], wear_depth=wear_depth,
                        torque_limit=settings["torque_limit"], progress=False, fastest=False,
                        resimulate=False, ipopt_options=dict(settings["ipopt_options"] or {}))
    return tuple(opt.segments)


def ramp_segments(problem, ramp: str, settings: dict, wear_depth=None) -> tuple | None:
    """The cycle (Segments) of ``ramp`` for ``problem``; None for ``linear`` (its own cycle)."""
    from jbopt.model import BearingModel
    from jbopt.optimise import fastest_ramp, hand_made_ramps
    from jbopt.optimise.cycles import cycle_with_ramp, fastest_cycle_segments

    c = problem.cycle
    T_max = c.drive_torque_limit if settings["torque_limit"] is None else settings["torque_limit"]
    if ramp == "linear":
        return None
    if ramp == "fastest":
        t_fast = fastest_ramp(BearingModel(problem), T_max).duration
        if not math.isfinite(t_fast):
            raise ValueError(f"fastest: the torque limit {T_max:.4g} N m does not reach top speed")
        return fastest_cycle_segments(problem, t_fast, T_max, "start-up", c.ramp_up)
    if ramp == "slow":
        t_slow = settings["slow_ramp_time"] or 4 * c.ramp_up
        return cycle_with_ramp(problem, hand_made_ramps(problem, t_slow, T_max)["linear"],
                               "start-up")
    if ramp in ("optimal", "schedule"):
        return _optimum_segments(problem, settings, wear_depth)
    raise ValueError(f"ramp = {ramp!r}: one of {', '.join(RAMPS)}")


def _with_cycle(problem, segments):
    return problem if segments is None else replace(
        problem, cycle=problem.cycle.with_segments(segments))


# ----------------------------------------------------------------------------------------------
# the task: one ramp → one row (runs on a Dask worker)
# ----------------------------------------------------------------------------------------------
def _grow(problem, ramp, settings, out, limit, start=None):
    """The wear run of ``problem`` (its cycle is the ramp's) in ``out``, resumed if saved there;
    the ramp's problem is found (optimised) only when no run is saved."""
    from jbopt.problem_io import load_problem
    from jbopt.wear import PROBLEM_FILE, STATE_FILE, grow_wear

    saved = (out / STATE_FILE).exists() and (out / PROBLEM_FILE).exists()
    if saved:  # the ramp found before the kill
        ramp_problem = load_problem(out / PROBLEM_FILE)
    else:
        depth = None if start is None else start[1]
        ramp_problem = _with_cycle(problem, ramp_segments(problem, ramp, settings, depth))
    return grow_wear(ramp_problem, settings["cycles"], block_fraction=settings["block_fraction"],
                     max_block=settings["max_block"], out=out, resume=saved, until_depth=limit,
                     until_min_film=settings["until_min_film"],
                     until_friction_rise=settings["until_friction_rise"], start=start)


def _stages(problem, ramp, settings, out):
    """The wear runs of one ramp: one, or the schedule's stages (each from the last shell of
    the one before, until the next fraction of the limit)."""
    L = settings["limit_depth"]
    if ramp != "schedule":
        return [_grow(problem, ramp, settings, out / ramp, L)]
    fr = list(settings["schedule"])
    runs, start = [], None
    for s, f in enumerate(fr):
        stop = L if s == len(fr) - 1 else fr[s + 1] * L
        run = _grow(problem, ramp, settings, out / ramp / f"stage{s}", stop, start)
        runs.append(run)
        if run.end_criterion != "until_depth" or stop == L:
            break  # the life ended otherwise, or `cycles` ran out: no next stage
        start = (int(run.cycles[-1]), run.wear_depth[-1])
    return runs


def run_ramp(problem_doc: dict, grid, ramp: str, settings: dict, out: str) -> dict:
    """One case: the life of ``ramp`` (its wear run(s) saved under ``out``/wear). Returns its
    row (LIFE_UNITS); a jbopt error is a row with ``status = "error: ..."``."""
    from jbopt.autogrid import silenced_grid_warnings
    from jbopt.cycle import CycleError
    from jbopt.newton import NewtonError
    from jbopt.problem import ProblemError
    from jbopt.problem_io import problem_from_dict
    from jbopt.steady import EquilibriumError
    from jbopt.studies import _one_line
    from jbopt.wear import WearError

    cpu0, t0 = time.process_time(), time.perf_counter()
    row = {"case_id": ramp, "ramp": ramp}
    try:
        problem = problem_from_dict(problem_doc, f"<life: {ramp}>")
        if grid is not None:
            problem = problem.with_grid(*grid)
        with silenced_grid_warnings():  # life() warned once for the run's grid
            runs = _stages(problem, ramp, settings, Path(out) / "wear")
        first, last = runs[0].summaries[0], runs[-1]
        lift = first.get("lift_off_speed")
        row.update(status="ok", cycles_to_limit=last.cycles_to_limit,
                   end_criterion=last.end_criterion,
                   first_start_wear=float(first["wear_volume_start_up"]),
                   lifted_off=bool(first.get("lifted_off")) and lift is not None,
                   first_lift_off_speed=None if lift is None else float(lift) * RPM,
                   final_cycles=int(last.cycles[-1]),
                   final_max_wear_depth=float(last.max_wear_depth[-1]),
                   final_wear_per_cycle=float(last.wear_per_cycle[-1]),
                   blocks=sum(r.n_blocks for r in runs), stages=len(runs))
    except (ProblemError, CycleError, EquilibriumError, NewtonError, WearError,
            ValueError) as err:
        row["status"] = f"error: {_one_line(err)}"
    row["cpu_time"] = time.process_time() - cpu0
    row["wall_time"] = time.perf_counter() - t0
    row["worker"] = f"{socket.gethostname()}:{os.getpid()}"
    return row


# ----------------------------------------------------------------------------------------------
# the result
# ----------------------------------------------------------------------------------------------
def _parse(column, text):
    from jbopt.studies import parse_cell

    if column == "end_criterion":
        return text or None
    return parse_cell(text, column in _TEXT, column in _BOOLS)


def _curve(out: Path, ramp: str):
    """(cycles, deepest wear [m]) of a ramp's saved wear run(s), stages joined."""
    from jbopt.wear import STATE_FILE, load_wear

    base = out / "wear" / ramp
    dirs = [base] if (base / STATE_FILE).exists() else sorted(
        (d for d in base.glob("stage*") if (d / STATE_FILE).exists()),
        key=lambda d: int(d.name[5:]))
    n, depth = [], []
    for d in dirs:
        w = load_wear(d)
        n.append(w.cycles)
        depth.append(w.max_wear_depth)
    if not n:
        return np.zeros(0), np.zeros(0)
    return np.concatenate(n).astype(float), np.concatenate(depth)


@dataclass(frozen=True)
class LifeResult:
    """The life of each ramp: ``rows`` (one dict per ramp, LIFE_UNITS, None where a value does
    not exist), ``curves`` {ramp: (cycles, deepest wear [m])}, the ``grid`` (circumferential,
    axial) cells it ran on and where the files are (``out``)."""

    limit_depth: float
    grid: tuple | None
    rows: list
    curves: dict = field(repr=False)
    out: Path | None = None

    def row(self, ramp: str) -> dict:
        return next(r for r in self.rows if r["ramp"] == ramp)

    def cycles_to_limit(self, ramp: str) -> float | None:
        return self.row(ramp)["cycles_to_limit"]

    def __str__(self) -> str:
        g = f"{self.grid[0]} x {self.grid[1]}" if self.grid else "the problem's"
        ref = next((r["cycles_to_limit"] for r in self.rows
                    if r["ramp"] == "linear" and r["cycles_to_limit"]), None)
        lines = [f"life in starts to a wear depth of {self.limit_depth * 1e6:.4g} um ({g} grid)",
                 f"  {'ramp':10s} {'cycles to limit':>15s} {'/ linear':>8s} {'ended by':>19s} "
                 f"{'1st start wear':>14s} {'1st lift-off':>12s}",
                 f"  {'':10s} {'':>15s} {'':>8s} {'':>19s} {'[m^3]':>14s} {'[rpm]':>12s}"]
        for r in self.rows:
            if r["status"] != "ok":
                lines.append(f"  {r['ramp']:10s} {r['status']}")
                continue
            n = r["cycles_to_limit"]
            lift = r["first_lift_off_speed"]
            ended = r["end_criterion"] or f"({int(r['final_cycles'])} cycles)"
            lines.append(
                f"  {r['ramp']:10s} "
                f"{'not reached' if n is None else format(n, '.6g'):>15s} "
                f"{'' if n is None or not ref else format(n / ref, '.3f'):>8s} "
                f"{ended:>19s} "
                f"{r['first_start_wear']:14.4e} "
                f"{'none' if lift is None else format(lift / RPM, '.1f'):>12s}")
        return "\n".join(lines)


# ----------------------------------------------------------------------------------------------
# the run
# ----------------------------------------------------------------------------------------------
def _settings(limit_depth, cycles, block_fraction, max_block, segments, torque_limit,
              slow_ramp_time, schedule, ipopt_options, until_min_film, until_friction_rise):
    from jbopt.wear import _check_settings
    from jbopt.wear_limits import check_limits

    check_limits(until_depth=limit_depth, until_min_film=until_min_film,
                 until_friction_rise=until_friction_rise)
    _check_settings(int(cycles), block_fraction, max_block, None, None)
    for name, v in (("torque_limit", torque_limit), ("slow_ramp_time", slow_ramp_time)):
        if v is not None and not (math.isfinite(v) and v > 0):
            raise ValueError(f"{name} = {v!r}: must be positive and finite (SI: N m, s)")
    sch = [float(f) for f in schedule]
    if not sch or sch[0] != 0 or any(b <= a for a, b in zip(sch, sch[1:])) or sch[-1] >= 1:
        raise ValueError(f"schedule = {list(schedule)!r}: fractions of the limit depth at which "
                         "the ramp is re-optimised, increasing, starting at 0 and below 1 "
                         "(e.g. [0, 1/3, 2/3])")
    if int(segments) < 1:
        raise ValueError(f"segments = {segments!r}: must be a positive number of pieces")
    return {"limit_depth": float(limit_depth), "cycles": int(cycles),
            "block_fraction": float(block_fraction), "max_block": max_block,
            "segments": int(segments), "torque_limit": torque_limit,
            "slow_ramp_time": slow_ramp_time, "schedule": sch,
            "ipopt_options": dict(ipopt_options or {}), "until_min_film": until_min_film,
            "until_friction_rise": until_friction_rise}


def _run_cases(todo, doc, grid, settings, out, store, workers, scheduler, progress):
    """One Dask task per ramp, on jbopt study's cluster; each row written as its task ends."""
    from jbopt.studies import run_tasks

    def finished(ramp, row):
        store.write(row)
        if progress:
            print(f"life: {row['ramp']}: {row['status']}, cycles to limit "
                  f"{row.get('cycles_to_limit')}", flush=True)

    def died(ramp, err):
        return {"case_id": ramp, "ramp": ramp,
                "status": f"error: the worker running this ramp died ({err})"}

    run_tasks({ramp: (run_ramp, (doc, grid, ramp, settings, str(out)), f"jbopt-life-{ramp}")
               for ramp in todo}, workers, scheduler, finished, died)


def life(problem, limit_depth: float, ramps=("linear", "fastest", "slow"), grid=None,
         cycles: int = 1_000_000, workers: int | None = None, out=None, *,
         scheduler: str | None = None, block_fraction: float | None = None,
         max_block: int | None = None, segments: int = 4, torque_limit: float | None = None,
         slow_ramp_time: float | None = None, schedule=SCHEDULE, ipopt_options=None,
         until_min_film: float | None = None, until_friction_rise: float | None = None,
         plots: bool = True, progress: bool = False) -> LifeResult:
    """Cycles to the wear depth ``limit_depth`` [m] for each start-up ramp of ``ramps``
    (RAMPS; module docstring), each grown by :func:`jbopt.wear.grow_wear` on ``grid`` (default
    the problem's; "auto", a Grid or (nc, na) as in every call, one grid for every ramp) for
    at most ``cycles``, the ramps in parallel on Dask (``workers`` local processes, or the
    cluster at ``scheduler``). ``out`` (default: a temporary directory,
    removed after) receives life.csv, units.json, life.png and each ramp's resumable wear run;
    ramps already in its life.csv are not run again. ``block_fraction``, ``max_block``: the wear
    blocks' (grow_wear's defaults); ``segments``, ``torque_limit`` [N m] (default the problem's
    drive_torque_limit), ``ipopt_options``: of the optimised ramps; ``slow_ramp_time`` [s]:
    default 4 × the problem's ramp_up; ``schedule``: fractions of the limit at which the
    ``schedule`` ramp is re-optimised; ``until_min_film``, ``until_friction_rise``: further
    end-of-life limits (jbopt.wear_limits). Bad settings raise ValueError before any case.
    Scripts using the local cluster need an ``if __name__ == "__main__":`` guard."""
    import tempfile

    from jbopt.problem_io import problem_to_dict
    from jbopt.studies import ResultStore, _canonical
    from jbopt.wear import BLOCK_FRACTION

    ramps = list(dict.fromkeys(ramps))
    bad = [r for r in ramps if r not in RAMPS]
    if bad or not ramps:
        raise ValueError(f"ramps = {ramps!r}: each one of {', '.join(RAMPS)}")
    settings = _settings(limit_depth, cycles, BLOCK_FRACTION if block_fraction is None
                         else block_fraction, max_block, segments, torque_limit, slow_ramp_time,
                         schedule, ipopt_options, until_min_film, until_friction_rise)
    problem = life_grid_problem(problem, grid, torque_limit)  # checks the grid before any case
    grid = None  # in the problem (and its document) from here on
    doc = problem_to_dict(problem)
    with tempfile.TemporaryDirectory(prefix="jbopt-life-") as tmp:
        where = Path(tmp) if out is None else Path(out)
        fingerprint = {"problem": hashlib.sha1(_canonical(doc).encode()).hexdigest(),
                       "grid": None, "settings": settings}  # the grid is in the problem
        where.mkdir(parents=True, exist_ok=True)
        _check_fingerprint(where, fingerprint)
        store = ResultStore(where, ["case_id", *LIFE_UNITS], None, name=LIFE_FILE,
                            units=LIFE_UNITS)
        todo = [r for r in ramps if r not in store.done]
        if todo:
            _run_cases(todo, doc, grid, settings, where, store, workers, scheduler, progress)
        rows = [{c: _parse(c, store.done[r][c]) for c in LIFE_UNITS} for r in ramps]
        curves = {r: _curve(where, r) for r in ramps}
        shape = (problem.grid.circumferential, problem.grid.axial)  # as run (graded or not)
        result = LifeResult(float(limit_depth), shape, rows, curves,
                            None if out is None else where)
        if plots and out is not None:
            from jbopt.plots.life import plot_life

            plot_life(result, where / LIFE_PLOT)
    return result


def life_grid_problem(problem, grid, torque_limit=None):
    """``problem`` on ``grid`` (None: its own; "auto", a Grid or (nc, na), as every grid=
    argument), written out (``auto`` false): every ramp's cycle on the same cells, where an
    automatic grid re-chosen for each ramp's cycle would follow that ramp's start. An automatic
    grid is sized for the fastest start of the run (the larger of the problem's and
    ``torque_limit``). One GridWarning if the grid is much coarser than converged."""
    from jbopt.autogrid import GridWarning, fixed_grid, grid_warning

    c = problem.cycle
    sizing = problem if torque_limit is None or torque_limit <= c.drive_torque_limit else \
        replace(problem, cycle=replace(c, drive_torque_limit=torque_limit))
    problem = fixed_grid(problem, grid, sizing)
    msg = grid_warning(problem)
    if msg is not None:
        warnings.warn(msg, GridWarning, stacklevel=3)
    return problem


def _check_fingerprint(out: Path, fingerprint: dict):
    from jbopt.studies import check_fingerprint

    check_fingerprint(out / FINGERPRINT_FILE, fingerprint,
                      f"out = {str(out)!r}: holds the life run of another problem or setting")
