"""Wear scar growth over many start–stop cycles, in adaptive blocks, and worn-versus-new cycles.

The shell wears by Archard's law (the model's quadratures, C·p_a·|U|/H per cell). Thousands of
cycles are not thousands of integrations: :func:`grow_wear` advances in **blocks**. Each block

1. integrates one start–stop cycle on the current shell geometry (wear depth field D), which gives
   the wear depth increment field ΔD and the wear volume ΔV of one cycle on that geometry;
2. extrapolates it over n cycles, the largest n with n·max(ΔD) ≤ f·σ (f = ``block_fraction``,
   σ the combined rms roughness; n ≥ 1, n ≤ the cycles still to go, n ≤ ``max_block``);
3. updates D ← D + n·ΔD and the wear volume V ← V + n·ΔV.

The film and the asperity contact see the geometry through h/σ, so a block changes no gap by more
than f·σ: the contact pressure that drives the wear changes little within a block (explicit Euler
in the cycle count with a step limited in gap change). The volume is exact bookkeeping: V is the
sum of n·ΔV, and it equals the volume of the wear field, Σ D·A, to round-off (each ΔV is the
integral of its ΔD). See docs/wear.md for the measured convergence in f.

Every quantity is SI (docs/conventions.md); angles in degrees only where the name says ``_deg``.
θ is measured from the load line, positive in the direction of rotation.

Snapshots: snapshot k is the shell after ``cycles[k]`` cycles (snapshot 0 = the new shell); for
each snapshot the cycle simulated on it gives the start–stop summary and the wear per cycle. The
run ends with the snapshot at the requested cycle count, on which one more cycle is simulated (the
worn shell's start–stop behaviour), so a run of B blocks costs B + 1 cycle integrations.

Resumable: with ``out``, the state (every snapshot) is written atomically after every integration
to ``wear_state.npz`` (temporary file, then :func:`os.replace`), with a readable
``wear_history.json`` and ``wear.csv`` and the ``problem.toml`` of the run. ``resume=True`` (or
:func:`resume_wear`) continues from the last saved snapshot; the block sizes depend only on the
saved state, so a resumed run is the same computation as an uninterrupted one.
"""
from __future__ import annotations

import csv
import json
import math
import os
import sys
import tempfile
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

__all__ = [
    "BLOCK_FRACTION", "CONTACT_FRACTION", "SCAR_FRACTION", "WearError", "WearResult",
    "WornComparison", "grow_wear", "resume_wear", "load_wear", "block_size", "scar_geometry",
    "contact_area", "cycle_record", "compare_new_worn", "plot_scar_growth", "plot_scar_profiles",
    "plot_new_vs_worn", "save_wear_plots", "running_in_roughness", "contact_area_history",
]

#: default f: the largest depth increment of a block is at most f·σ
BLOCK_FRACTION = 0.1
#: a cell is "in contact" where its asperity pressure exceeds this fraction of the peak
CONTACT_FRACTION = 0.01
#: the scar is where the wear depth exceeds this fraction of its maximum
SCAR_FRACTION = 0.1

STATE_FILE, HISTORY_FILE, CSV_FILE, PROBLEM_FILE = (
    "wear_state.npz", "wear_history.json", "wear.csv", "problem.toml")
STATE_VERSION = 1

#: per-snapshot entries of the cycle summary (units in SNAPSHOT_UNITS)
SNAPSHOT_KEYS = (
    "breakaway_torque", "lift_off_speed", "touch_down_speed", "peak_asperity_pressure",
    "contact_area", "mean_contact_pressure", "friction_energy", "min_film_thickness_top_speed",
    "min_film_thickness", "wear_volume", "wear_volume_start_up", "wear_volume_stopping",
    "max_wear_depth", "wear_centre_angle_deg", "complete",
)
SNAPSHOT_UNITS = {
    "breakaway_torque": "N m", "lift_off_speed": "rpm", "touch_down_speed": "rpm",
    "peak_asperity_pressure": "Pa", "contact_area": "m^2", "mean_contact_pressure": "Pa",
    "friction_energy": "J", "min_film_thickness_top_speed": "m", "min_film_thickness": "m",
    "wear_volume": "m^3", "wear_volume_start_up": "m^3", "wear_volume_stopping": "m^3",
    "max_wear_depth": "m", "wear_centre_angle_deg": "deg", "cpu_time": "s", "wall_time": "s",
    "shell_rms_roughness": "m",
}
#: arrays of a WearResult against ``cycles`` and their units
SERIES_UNITS = {
    "cycles": "-", "block_size": "-", "max_wear_depth": "m", "wear_volume": "m^3",
    "wear_per_cycle": "m^3", "max_depth_per_cycle": "m", "scar_extent_circumferential_deg": "deg",
    "scar_extent_axial": "m", "scar_centre_angle_deg": "deg", "shell_rms_roughness": "m",
}


class WearError(RuntimeError):
    """A cycle of a wear run failed. Every completed snapshot is in ``result`` (and on disk when
    the run has an output directory); ``partial`` is the failed cycle's partial CycleResult."""

    def __init__(self, message, *, block, cycles, result=None, partial=None, out=None):
        super().__init__(message)
        self.block, self.cycles, self.result, self.partial, self.out = (
            block, cycles, result, partial, out)


# ----------------------------------------------------------------------------------------------
# pieces: block size, scar geometry, contact area, running-in
# ----------------------------------------------------------------------------------------------
def block_size(max_increment: float, sigma: float, fraction: float, remaining: int,
               max_block: int | None = None) -> int:
    """Cycles n of the next block: the largest n with n·max_increment ≤ fraction·sigma.

    At least 1 and at most ``remaining`` (0 when nothing remains) and ``max_block``; a cycle
    without wear takes all remaining cycles in one block.
    """
    remaining = int(remaining)
    if remaining <= 0:
        return 0
    if max_increment > 0:
        n = max(1, int(math.floor(fraction * sigma / max_increment)))
    else:
        n = remaining
    if max_block is not None:
        n = min(n, int(max_block))
    return min(n, remaining)


def _run(profile, start, level, periodic):
    """Length (in cells) of the run of profile ≥ level around cell ``start``: the distances from
    its centre to the crossings on either side, each interpolated linearly between cell centres;
    a run reaching a non-periodic end extends half a cell, to the edge of the domain."""
    profile = np.asarray(profile, float)
    n = len(profile)
    if periodic and (profile >= level).all():
        return float(n)
    total = 0.0
    for step in (1, -1):
        i, k = start, 0
        while True:
            nxt = i + step
            if not periodic and not 0 <= nxt < n:
                total += k + 0.5
                break
            nxt %= n
            if profile[nxt] < level:
                a, b = profile[i], profile[nxt]
                total += k + (a - level) / (a - b)
                break
            i, k = nxt, k + 1
    return float(min(total, n))


def scar_geometry(depth, theta, width, fraction: float = SCAR_FRACTION) -> dict:
    """Maximum depth, extent and centre of a wear depth field ``depth`` (Nc, Na) [m].

    The scar is where the depth exceeds ``fraction`` of its maximum. Circumferential extent [deg]
    on the profile max over y, axial extent [m] on the profile max over θ, each the length of the
    run around the deepest cell with the crossings interpolated linearly between cell centres.
    ``scar_centre_angle_deg``: depth-weighted circular mean of θ (over the whole field), from the
    load line, positive in the direction of rotation, in (−180, 180]. NaN for an unworn shell.
    """
    d = np.asarray(depth, float)
    nc, na = d.shape
    dmax = float(d.max()) if d.size else 0.0
    if not dmax > 0:
        nan = float("nan")
        return {"max_wear_depth": max(dmax, 0.0), "scar_extent_circumferential_deg": nan,
                "scar_extent_axial": nan, "scar_centre_angle_deg": nan}
    level = fraction * dmax
    circ = d.max(axis=1)
    ax = d.max(axis=0)
    n_c = _run(circ, int(np.argmax(circ)), level, periodic=True)
    n_a = _run(ax, int(np.argmax(ax)), level, periodic=False)
    th = np.asarray(theta, float)
    wsum = d.sum(axis=1)
    centre = math.degrees(math.atan2(float(wsum @ np.sin(th)), float(wsum @ np.cos(th))))
    return {"max_wear_depth": dmax, "scar_extent_circumferential_deg": n_c * 360.0 / nc,
            "scar_extent_axial": n_a * width / na, "scar_centre_angle_deg": centre}


def contact_area(asperity_pressure, cell_area: float, fraction: float = CONTACT_FRACTION):
    """Nominal contact area [m²]: total area of the cells whose asperity pressure exceeds
    ``fraction`` of the field's peak (0 without contact). Resolution: one cell."""
    pa = np.asarray(asperity_pressure, float)
    peak = float(pa.max()) if pa.size else 0.0
    if not peak > 0:
        return 0.0
    return float(np.count_nonzero(pa > fraction * peak) * cell_area)


def running_in_roughness(problem, cycles: float, running_in: float | None) -> float:
    """Shell rms roughness [m] after ``cycles`` cycles with running-in over ``running_in`` cycles:
    σ_shell(N) = σ_shaft + (σ_shell,0 − σ_shaft)·exp(−N/running_in), never below the shaft's
    (the seed: the shell gets smoother in the first ~1000 cycles, towards the shaft's roughness).
    ``running_in=None``: no running-in, σ_shell stays as in the problem."""
    s0 = problem.surfaces.shell.rms_roughness
    if running_in is None:
        return s0
    s_inf = min(s0, problem.surfaces.shaft.rms_roughness)
    return float(s_inf + (s0 - s_inf) * math.exp(-float(cycles) / float(running_in)))


def _with_shell_roughness(problem, sigma_shell):
    if sigma_shell == problem.surfaces.shell.rms_roughness:
        return problem
    shell = replace(problem.surfaces.shell, rms_roughness=sigma_shell)
    return replace(problem, surfaces=replace(problem.surfaces, shell=shell))


# ----------------------------------------------------------------------------------------------
# one cycle → one snapshot record
# ----------------------------------------------------------------------------------------------
def _asperity_fields(result):
    """Asperity pressure (n_samples, n_cells) over the cycle (needs the result's model)."""
    model = result.model
    n = len(result.t)
    f = model.outputs.map(n)
    vals = f(result.x.T, result.z.T, result.p.T, result.tau[None, :])
    o = dict(zip(model.output_names, vals))
    return np.asarray(o["asperity_pressure"]).T


def _top_speed_index(result):
    """Last start-up sample (end of the hold at top speed), or the fastest sample."""
    up = np.flatnonzero(np.asarray(result.phase).astype(str) == "start-up")
    i = int(up[-1]) if len(up) else int(np.argmax(result.speed_rpm))
    return i


def cycle_record(result) -> dict:
    """The start–stop summary of one cycle as a wear snapshot sees it (SI, see SNAPSHOT_UNITS).

    ``contact_area`` and ``mean_contact_pressure`` (asperity force / contact area) are those at
    rest (t = 0, the shaft on its asperities, where the seed compares new and worn shells);
    ``min_film_thickness_top_speed`` at the end of the hold; ``wear_volume`` and
    ``max_wear_depth`` are this one cycle's; ``wear_centre_angle_deg`` is the centre of this
    cycle's wear increment (where the scar is growing).
    """
    s = result.summary
    model = result.model
    g = model.grid
    rest = result.fields_at(0.0)
    pa = rest["asperity_pressure"]
    area = contact_area(pa, g.cell_area)
    force = float(np.hypot((pa.ravel() * np.cos(g.cell_theta)).sum(),
                           (pa.ravel() * np.sin(g.cell_theta)).sum()) * g.cell_area)
    geo = scar_geometry(result.wear_depth, g.theta, g.width)
    rec = {k: s[k] for k in ("breakaway_torque", "lift_off_speed", "touch_down_speed",
                             "peak_asperity_pressure", "friction_energy", "min_film_thickness",
                             "wear_volume", "wear_volume_start_up", "wear_volume_stopping",
                             "max_wear_depth", "complete")}
    rec["contact_area"] = area
    rec["mean_contact_pressure"] = force / area if area > 0 else float("nan")
    rec["min_film_thickness_top_speed"] = float(result.min_film_thickness[_top_speed_index(result)])
    rec["wear_centre_angle_deg"] = geo["scar_centre_angle_deg"]
    rec["cpu_time"] = float(s.get("cpu_time", float("nan")))
    return rec


# ----------------------------------------------------------------------------------------------
# the result
# ----------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class WearResult:
    """A wear run: snapshots of the shell after ``cycles[k]`` cycles and the cycle on each.

    Arrays against ``cycles`` (length S = number of snapshots): ``max_wear_depth`` [m],
    ``wear_volume`` [m³] (cumulative, Σ n·ΔV), ``wear_per_cycle`` [m³] (wear volume of the cycle
    simulated on snapshot k), ``max_depth_per_cycle`` [m], ``block_size`` (cycles extrapolated
    from snapshot k; 0 for the last), ``scar_extent_circumferential_deg``, ``scar_extent_axial``
    [m], ``scar_centre_angle_deg``, ``shell_rms_roughness`` [m]; and for each snapshot the
    start–stop summary as arrays named like the keys of SNAPSHOT_KEYS (e.g. ``breakaway_torque``,
    ``contact_area``) via :meth:`series`, or as dicts in ``summaries``. Fields: ``wear_depth``
    (S, Nc, Na) [m] and ``wear_increment`` (S, Nc, Na) [m per cycle].
    """

    problem_name: str
    grid_shape: tuple
    block_fraction: float
    max_block: int | None
    target_cycles: int
    running_in: float | None
    sigma: float  # m, combined roughness of the new shell (the block-size scale)
    theta: np.ndarray = field(repr=False)  # rad, cell centres
    y: np.ndarray = field(repr=False)  # m
    width: float = 0.0
    cell_area: float = 0.0
    cycles: np.ndarray = field(repr=False, default=None)
    block_size: np.ndarray = field(repr=False, default=None)
    wear_depth: np.ndarray = field(repr=False, default=None)
    wear_increment: np.ndarray = field(repr=False, default=None)
    wear_volume: np.ndarray = field(repr=False, default=None)
    wear_per_cycle: np.ndarray = field(repr=False, default=None)
    max_wear_depth: np.ndarray = field(repr=False, default=None)
    max_depth_per_cycle: np.ndarray = field(repr=False, default=None)
    scar_extent_circumferential_deg: np.ndarray = field(repr=False, default=None)
    scar_extent_axial: np.ndarray = field(repr=False, default=None)
    scar_centre_angle_deg: np.ndarray = field(repr=False, default=None)
    shell_rms_roughness: np.ndarray = field(repr=False, default=None)
    summaries: tuple = field(repr=False, default=())
    wall_time: np.ndarray = field(repr=False, default=None)  # s per snapshot cycle
    out: Path | None = None
    #: CycleResults on the new shell and on the last snapshot (None when loaded from disk)
    new_cycle: object = field(repr=False, default=None, compare=False)
    worn_cycle: object = field(repr=False, default=None, compare=False)

    @property
    def n_blocks(self) -> int:
        """Blocks advanced (= cycle integrations − 1)."""
        return int(len(self.cycles) - 1)

    @property
    def complete(self) -> bool:
        return bool(len(self.cycles)) and int(self.cycles[-1]) >= self.target_cycles

    def series(self, key: str) -> np.ndarray:
        """A snapshot summary entry (SNAPSHOT_KEYS) against ``cycles``."""
        return np.array([float(s.get(key, float("nan"))) for s in self.summaries])

    def __str__(self) -> str:
        nc, na = self.grid_shape
        last = self.summaries[-1] if self.summaries else {}
        first = self.summaries[0] if self.summaries else {}
        c = int(self.cycles[-1]) if len(self.cycles) else 0
        t = np.nansum(self.wall_time) if self.wall_time is not None else float("nan")

        def f(x, scale=1.0, fmt=".4g"):
            return "n/a" if x is None or not np.isfinite(x) else format(x * scale, fmt)

        lines = [
            f"wear scar of '{self.problem_name}' on a {nc} x {na} grid after {c} cycles "
            f"({self.n_blocks} block{'' if self.n_blocks == 1 else 's'}, f = {self.block_fraction:g}"
            f"{'' if self.complete else f', INCOMPLETE: target {self.target_cycles}'})",
            f"  max wear depth          {f(self.max_wear_depth[-1], 1e6)} um",
            f"  wear volume             {f(self.wear_volume[-1], 1e9)} mm^3",
            f"  wear per cycle          {f(self.wear_per_cycle[0])} -> {f(self.wear_per_cycle[-1])} m^3",
            f"  scar extent             {f(self.scar_extent_circumferential_deg[-1], 1, '.3g')} deg x "
            f"{f(self.scar_extent_axial[-1], 1e3, '.3g')} mm",
            f"  scar centre             {f(self.scar_centre_angle_deg[-1], 1, '+.2f')} deg from the load line",
            f"  breakaway torque        {f(first.get('breakaway_torque'))} -> {f(last.get('breakaway_torque'))} N m",
            f"  lift-off speed          {f(first.get('lift_off_speed'))} -> {f(last.get('lift_off_speed'))} rpm",
            f"  peak asperity pressure  {f(first.get('peak_asperity_pressure'), 1e-6)} -> "
            f"{f(last.get('peak_asperity_pressure'), 1e-6)} MPa",
            f"  contact area at rest    {f(first.get('contact_area'), 1e6)} -> {f(last.get('contact_area'), 1e6)} mm^2",
            f"  wall time               {t:.1f} s ({len(self.cycles)} cycle integrations)",
        ]
        return "\n".join(lines)


def _nan_none(d):
    return {k: (float("nan") if v is None else v) for k, v in d.items()}


def _build_result(meta, arrays, out=None, new_cycle=None, worn_cycle=None) -> WearResult:
    depth = arrays["wear_depth"]
    theta, y = arrays["theta"], arrays["y"]
    width = float(meta["width"])
    geos = [scar_geometry(d, theta, width) for d in depth]
    return WearResult(
        problem_name=meta["problem"], grid_shape=tuple(meta["grid"]),
        block_fraction=float(meta["block_fraction"]), max_block=meta["max_block"],
        target_cycles=int(meta["target_cycles"]), running_in=meta["running_in"],
        sigma=float(meta["sigma"]), theta=theta, y=y, width=width,
        cell_area=float(meta["cell_area"]),
        cycles=arrays["cycles"].astype(np.int64), block_size=arrays["block_size"].astype(np.int64),
        wear_depth=depth, wear_increment=arrays["wear_increment"],
        wear_volume=arrays["wear_volume"], wear_per_cycle=arrays["wear_per_cycle"],
        max_wear_depth=np.array([g["max_wear_depth"] for g in geos]),
        max_depth_per_cycle=arrays["wear_increment"].reshape(len(depth), -1).max(axis=1)
        if len(depth) else np.zeros(0),
        scar_extent_circumferential_deg=np.array(
            [g["scar_extent_circumferential_deg"] for g in geos]),
        scar_extent_axial=np.array([g["scar_extent_axial"] for g in geos]),
        scar_centre_angle_deg=np.array([g["scar_centre_angle_deg"] for g in geos]),
        shell_rms_roughness=arrays["shell_rms_roughness"],
        summaries=tuple(_nan_none(s) for s in meta["summaries"]),
        wall_time=np.array([float(s.get("wall_time", np.nan)) if s.get("wall_time") is not None
                            else np.nan for s in meta["summaries"]]),
        out=out, new_cycle=new_cycle, worn_cycle=worn_cycle,
    )


# ----------------------------------------------------------------------------------------------
# state on disk
# ----------------------------------------------------------------------------------------------
def _atomic_write(path: Path, write):
    """write(tmp_path) to a temporary file next to ``path``, then os.replace: a reader (or a
    resumed run) sees either the old file or the new one, never a partial one."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    try:
        write(tmp)
        os.replace(tmp, path)
    except BaseException:
        with _suppress():
            os.unlink(tmp)
        raise


class _suppress:
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return exc[0] is not None and issubclass(exc[0], OSError)


def _save_state(out: Path, meta, arrays):
    from jbopt.io import json_safe

    def npz(tmp):
        with open(tmp, "wb") as f:
            np.savez(f, meta=np.array(json.dumps(json_safe(meta), allow_nan=False)), **arrays)

    _atomic_write(out / STATE_FILE, npz)
    res = _build_result(meta, arrays)
    hist = {
        "problem": meta["problem"], "grid": meta["grid"], "block_fraction": meta["block_fraction"],
        "target_cycles": meta["target_cycles"], "running_in": meta["running_in"],
        "sigma": meta["sigma"], "complete": res.complete,
        "series": {k: getattr(res, k) for k in SERIES_UNITS},
        "summaries": list(res.summaries),
        "units": {"series": SERIES_UNITS, "summaries": SNAPSHOT_UNITS},
    }
    _atomic_write(out / HISTORY_FILE, lambda tmp: Path(tmp).write_text(
        json.dumps(json_safe(hist), indent=2, allow_nan=False) + "\n", encoding="utf-8"))

    def table(tmp):
        names = list(SERIES_UNITS)
        keys = [k for k in SNAPSHOT_KEYS if k not in SERIES_UNITS]
        with open(tmp, "w", newline="", encoding="utf-8") as f:
            w = csv.writer(f, lineterminator="\n")
            w.writerow([f"{n} [{SERIES_UNITS[n]}]" for n in names]
                       + [f"{k} [{SNAPSHOT_UNITS.get(k, '-')}]" for k in keys])
            for i in range(len(res.cycles)):
                w.writerow([repr(float(getattr(res, n)[i])) for n in names]
                           + [repr(float(res.summaries[i].get(k, float('nan')))) for k in keys])

    _atomic_write(out / CSV_FILE, table)


def _load_state(out: Path):
    path = Path(out) / STATE_FILE
    with np.load(path, allow_pickle=False) as z:
        meta = json.loads(str(z["meta"]))
        arrays = {k: z[k] for k in z.files if k != "meta"}
    if meta.get("version") != STATE_VERSION:
        raise ValueError(f"{path}: state version {meta.get('version')!r}, this jbopt reads "
                         f"{STATE_VERSION}")
    return meta, arrays


def load_wear(out_dir) -> WearResult:
    """The WearResult saved in ``out_dir`` (without its CycleResults)."""
    meta, arrays = _load_state(Path(out_dir))
    return _build_result(meta, arrays, out=Path(out_dir))


# ----------------------------------------------------------------------------------------------
# the run
# ----------------------------------------------------------------------------------------------
def grow_wear(problem, cycles: int, grid=None, *, block_fraction: float = BLOCK_FRACTION,
              max_block: int | None = None, out=None, resume: bool = False,
              max_blocks: int | None = None, running_in: float | None = None,
              progress: bool = False, model=None) -> WearResult:
    """Grow the shell's wear scar over ``cycles`` start–stop cycles in adaptive blocks.

    ``grid=(circumferential, axial)`` overrides the problem's grid. ``block_fraction`` f: a block
    changes no gap by more than f·σ (module docstring); ``max_block`` caps the cycles per block.
    ``out``: directory for the state and the history, written after every integration;
    ``resume=True`` continues the run saved there (same problem, grid, f, max_block and
    running_in, checked) up to ``cycles`` (which may exceed the saved target). ``max_blocks``
    stops after that many blocks in this call (the state stays resumable). ``running_in``: cycles
    constant of the optional running-in smoothing of the shell (:func:`running_in_roughness`;
    None = off, the default). ``progress``: a tqdm bar on stderr, one update per block.
    ``model``: a BearingModel of this problem and grid, reused (not with running-in).

    Returns a :class:`WearResult`; raises :class:`WearError` when a cycle fails (every completed
    snapshot saved, in the error's ``result`` and in ``out``).
    """
    from jbopt.cycle import CycleError, simulate_cycle
    from jbopt.model import BearingModel
    from jbopt.newton import NewtonError
    from jbopt.steady import EquilibriumError

    cycles = int(cycles)
    if cycles < 0:
        raise ValueError(f"cycles = {cycles}: must be a non-negative number of cycles")
    if not (0 < block_fraction <= 10):
        raise ValueError(f"block_fraction = {block_fraction!r}: must be in (0, 10] (a fraction of "
                         "the combined roughness; 0.1 is the default)")
    if max_block is not None and int(max_block) < 1:
        raise ValueError(f"max_block = {max_block!r}: must be a positive number of cycles")
    if running_in is not None and not running_in > 0:
        raise ValueError(f"running_in = {running_in!r}: must be a positive number of cycles")
    if model is not None and running_in is not None:
        raise ValueError("model: cannot be reused with running_in (the roughness changes)")
    if grid is not None:
        problem = problem.with_grid(*grid)
    if model is not None and (model.grid.circumferential, model.grid.axial) != (
            problem.grid.circumferential, problem.grid.axial):
        raise ValueError(f"model: built on a {model.grid.circumferential} x {model.grid.axial} "
                         f"grid, the run is on {problem.grid.circumferential} x "
                         f"{problem.grid.axial}")
    if model is None and running_in is None:
        model = BearingModel(problem)
    out = Path(out) if out is not None else None
    g0 = model.grid if model is not None else BearingModel(problem).grid
    nc, na = g0.circumferential, g0.axial
    meta = {
        "version": STATE_VERSION, "problem": problem.name, "grid": [nc, na],
        "block_fraction": float(block_fraction), "max_block": max_block,
        "target_cycles": cycles, "running_in": running_in,
        "sigma": problem.surfaces.combined_rms_roughness, "width": g0.width,
        "cell_area": g0.cell_area, "summaries": [],
    }
    arrays = {
        "theta": np.asarray(g0.theta, float), "y": np.asarray(g0.y, float),
        "cycles": np.zeros(0, np.int64), "block_size": np.zeros(0, np.int64),
        "wear_depth": np.zeros((0, nc, na)), "wear_increment": np.zeros((0, nc, na)),
        "wear_volume": np.zeros(0), "wear_per_cycle": np.zeros(0),
        "shell_rms_roughness": np.zeros(0),
    }
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        if resume and (out / STATE_FILE).exists():
            saved, arrays = _load_state(out)
            _check_compatible(saved, meta, out)
            from jbopt.problem import load_problem

            if (out / PROBLEM_FILE).exists() and load_problem(out / PROBLEM_FILE) != problem:
                raise ValueError(f"{out}: the saved run is of another problem ({out / PROBLEM_FILE} "
                                 "differs from this one): a resumed run must continue the same "
                                 "computation")
            saved["target_cycles"] = cycles
            meta = saved
        elif resume:
            raise FileNotFoundError(f"{out / STATE_FILE}: no saved wear run to resume")
        from jbopt.problem import save_problem

        _atomic_write(out / PROBLEM_FILE, lambda tmp: save_problem(problem, tmp))
    elif resume:
        raise ValueError("resume=True needs out=DIR (the directory of the saved run)")

    sigma = meta["sigma"]
    models = {}
    bar = None
    if progress:
        from tqdm.auto import tqdm

        done0 = int(arrays["cycles"][-1]) if len(arrays["cycles"]) else 0
        bar = tqdm(total=cycles, initial=min(done0, cycles), unit="cycle", desc="wear",
                   file=sys.stderr, dynamic_ncols=True)
    new_cycle = worn_cycle = None

    def model_for(n_cycles):
        if running_in is None:
            return model, problem.surfaces.shell.rms_roughness
        s_shell = running_in_roughness(problem, n_cycles, running_in)
        key = float(s_shell)
        if key not in models:
            models.clear()  # one model at a time: the roughness changes every block
            models[key] = BearingModel(_with_shell_roughness(problem, s_shell))
        return models[key], s_shell

    def integrate(depth, n_cycles):
        nonlocal new_cycle, worn_cycle
        k = len(arrays["cycles"])
        m, s_shell = model_for(n_cycles)
        t0 = time.perf_counter()
        try:
            r = simulate_cycle(m.problem, model=m, wear_depth=depth.ravel())
        except CycleError as err:
            res = _build_result(meta, arrays, out=out)
            raise WearError(
                f"the cycle of block {k} (on the shell after {n_cycles} cycles) failed: {err}"
                f"{_kept(out, k)}", block=k, cycles=n_cycles, result=res, partial=err.partial,
                out=out) from err
        except (EquilibriumError, NewtonError) as err:
            res = _build_result(meta, arrays, out=out)
            raise WearError(
                f"the cycle of block {k} (on the shell after {n_cycles} cycles) failed: no rest "
                f"equilibrium: {err}{_kept(out, k)}", block=k, cycles=n_cycles, result=res,
                out=out) from err
        rec = cycle_record(r)
        rec["wall_time"] = time.perf_counter() - t0
        rec["shell_rms_roughness"] = s_shell
        if k == 0:
            new_cycle = r
        worn_cycle = r
        dv = float(r.summary["wear_volume"])
        vol = 0.0 if k == 0 else float(arrays["wear_volume"][-1] + arrays["block_size"][-1]
                                       * arrays["wear_per_cycle"][-1])
        arrays["cycles"] = np.append(arrays["cycles"], np.int64(n_cycles))
        arrays["block_size"] = np.append(arrays["block_size"], np.int64(0))
        arrays["wear_depth"] = np.concatenate([arrays["wear_depth"], depth[None]])
        arrays["wear_increment"] = np.concatenate([arrays["wear_increment"],
                                                   np.asarray(r.wear_depth, float)[None]])
        arrays["wear_volume"] = np.append(arrays["wear_volume"], vol)
        arrays["wear_per_cycle"] = np.append(arrays["wear_per_cycle"], dv)
        arrays["shell_rms_roughness"] = np.append(arrays["shell_rms_roughness"], s_shell)
        meta["summaries"].append(rec)

    def save():
        if out is not None:
            _save_state(out, meta, arrays)

    try:
        if not len(arrays["cycles"]):
            integrate(np.zeros((nc, na)), 0)
        blocks = 0
        while True:
            # the block of the last snapshot, from the saved state and the target only; saved
            # before it is integrated, so the state on disk always names the next block
            c = int(arrays["cycles"][-1])
            s_now = (math.hypot(arrays["shell_rms_roughness"][-1],
                                problem.surfaces.shaft.rms_roughness)
                     if running_in is not None else sigma)
            n = block_size(float(arrays["wear_increment"][-1].max()), s_now,
                           meta["block_fraction"], cycles - c, meta["max_block"])
            arrays["block_size"][-1] = n
            save()
            if n == 0 or (max_blocks is not None and blocks >= max_blocks):
                break
            depth = arrays["wear_depth"][-1] + n * arrays["wear_increment"][-1]
            integrate(depth, c + n)
            blocks += 1
            if bar is not None:
                bar.update(n)
                bar.set_postfix_str(
                    f"block {len(arrays['cycles']) - 1}, n = {n}, depth "
                    f"{depth.max() * 1e6:.3g} um", refresh=True)
    finally:
        if bar is not None:
            bar.close()
    return _build_result(meta, arrays, out=out, new_cycle=new_cycle, worn_cycle=worn_cycle)


def _kept(out, k):
    if out is None:
        return f"; snapshots 0..{k - 1} are in the error's .result"
    return (f"; snapshots 0..{k - 1} are saved in {out} (continue with resume / "
            f"'jbopt wear --resume {out}')")


def _check_compatible(saved, meta, out):
    for key, what in (("problem", "problem"), ("grid", "grid"), ("block_fraction", "block fraction"),
                      ("max_block", "max_block"), ("running_in", "running_in"),
                      ("sigma", "combined roughness")):
        if saved.get(key) != meta[key]:
            raise ValueError(f"{out}: the saved run has {what} {saved.get(key)!r}, this one "
                             f"{meta[key]!r}: a resumed run must continue the same computation")


def resume_wear(out_dir, cycles: int | None = None, *, max_blocks=None, progress=False):
    """Continue the wear run saved in ``out_dir`` (problem, grid and settings from there) up to
    ``cycles`` (default: the saved target)."""
    from jbopt.problem import load_problem

    out = Path(out_dir)
    meta, _ = _load_state(out)
    problem = load_problem(out / PROBLEM_FILE)
    return grow_wear(problem, meta["target_cycles"] if cycles is None else cycles,
                     tuple(meta["grid"]), block_fraction=meta["block_fraction"],
                     max_block=meta["max_block"], out=out, resume=True, max_blocks=max_blocks,
                     running_in=meta["running_in"], progress=progress)


# ----------------------------------------------------------------------------------------------
# worn versus new
# ----------------------------------------------------------------------------------------------
#: instants of a cycle compared between the new and the worn shell
COMPARE_INSTANTS = ("rest", "lift_off", "top_speed")


@dataclass(frozen=True)
class WornComparison:
    """One start–stop cycle on the new and on the worn shell, side by side (SI).

    ``new`` and ``worn``: the two CycleResults. ``wear_depth`` (Nc, Na) [m]: the worn shell.
    ``contact_area``: {"new"|"worn": (n_samples,) m²} over each cycle (cells above
    CONTACT_FRACTION of the instant's peak). ``fields``: {"new"|"worn": {instant: {field: (Nc, Na)}}}
    at the COMPARE_INSTANTS of each cycle (film_pressure, asperity_pressure, film_thickness,
    fill_ratio, plus ``t`` and ``speed_rpm``). ``summary``: {key: (new, worn)} of
    :func:`cycle_record` entries.
    """

    new: object = field(repr=False)
    worn: object = field(repr=False)
    wear_depth: np.ndarray = field(repr=False)
    theta: np.ndarray = field(repr=False)
    y: np.ndarray = field(repr=False)
    contact_area: dict = field(repr=False)
    fields: dict = field(repr=False)
    summary: dict = field(default_factory=dict)

    def __str__(self) -> str:
        rows = [("breakaway torque", "breakaway_torque", 1, "N m"),
                ("lift-off speed", "lift_off_speed", 1, "rpm"),
                ("touch-down speed", "touch_down_speed", 1, "rpm"),
                ("peak asperity pressure", "peak_asperity_pressure", 1e-6, "MPa"),
                ("contact area at rest", "contact_area", 1e6, "mm^2"),
                ("mean contact pressure", "mean_contact_pressure", 1e-6, "MPa"),
                ("friction energy", "friction_energy", 1, "J"),
                ("min film at top speed", "min_film_thickness_top_speed", 1e6, "um"),
                ("wear volume per cycle", "wear_volume", 1, "m^3"),
                ("max wear depth per cycle", "max_wear_depth", 1e9, "nm")]
        out = [f"one start-stop cycle, new vs worn shell (max wear depth "
               f"{self.wear_depth.max() * 1e6:.3g} um)",
               f"  {'':26s} {'new':>11s} {'worn':>11s}"]
        for text, key, scale, unit in rows:
            a, b = self.summary[key]
            out.append(f"  {text:26s} {a * scale:11.4g} {b * scale:11.4g} {unit}")
        return "\n".join(out)


def contact_area_history(result, fraction: float = CONTACT_FRACTION) -> np.ndarray:
    """Nominal contact area [m²] at every sample of a cycle (needs the result's model)."""
    pa = _asperity_fields(result)
    peak = pa.max(axis=1, keepdims=True)
    inside = (pa > fraction * peak) & (peak > 0)
    return inside.sum(axis=1) * result.model.grid.cell_area


def compare_new_worn(problem, wear_depth, grid=None, *, model=None, new=None,
                     worn=None) -> WornComparison:
    """Simulate (unless given) one cycle on the new and one on the worn shell and compare them.

    ``wear_depth``: the worn shell, (Nc, Na) or flat [m], or a :class:`WearResult` (its last
    snapshot; its ``new_cycle``/``worn_cycle`` are reused when present). ``new``/``worn``:
    CycleResults already computed on these shells (with their model).
    """
    from jbopt.cycle import simulate_cycle
    from jbopt.model import BearingModel

    if isinstance(wear_depth, WearResult):
        res = wear_depth
        new = res.new_cycle if new is None else new
        worn = res.worn_cycle if worn is None else worn
        grid = tuple(res.grid_shape) if grid is None else grid
        wear_depth = res.wear_depth[-1]
    if grid is not None:
        problem = problem.with_grid(*grid)
    if model is None:
        model = (new or worn).model if (new or worn) is not None else BearingModel(problem)
    g = model.grid
    D = np.asarray(wear_depth, float).reshape(g.circumferential, g.axial)
    if new is None:
        new = simulate_cycle(problem, model=model)
    if worn is None:
        worn = simulate_cycle(problem, model=model, wear_depth=D.ravel())
    area, fields, summ = {}, {}, {}
    recs = {}
    for name, r in (("new", new), ("worn", worn)):
        area[name] = contact_area_history(r)
        ins = r.key_instants()
        fields[name] = {k: r.fields_at(ins[k]) for k in COMPARE_INSTANTS if k in ins}
        recs[name] = cycle_record(r)
    for k in recs["new"]:
        summ[k] = (recs["new"][k], recs["worn"][k])
    return WornComparison(new=new, worn=worn, wear_depth=D, theta=np.asarray(g.theta),
                          y=np.asarray(g.y), contact_area=area, fields=fields, summary=summ)


# ----------------------------------------------------------------------------------------------
# plots (matplotlib Figures without pyplot, as jbopt.plots)
# ----------------------------------------------------------------------------------------------
def _fig(nrows, ncols, size):
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, layout="constrained")
    return fig, fig.subplots(nrows, ncols, squeeze=False)


def _save(fig, path):
    if path is not None:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, dpi=120)
    return fig


def _centred_deg(theta):
    """θ [rad] → degrees in [−180, 180), and the order that sorts them."""
    d = (np.degrees(np.asarray(theta, float)) + 180.0) % 360.0 - 180.0
    return d, np.argsort(d)


def plot_scar_growth(result: WearResult, path=None):
    """Scar depth, volume, wear per cycle, depth per cycle, extent and centre against cycles."""
    fig, ax = _fig(2, 3, (15.0, 8.0))
    c = np.asarray(result.cycles, float)
    a = ax[0, 0]
    a.plot(c, result.max_wear_depth * 1e6, "o-", color="k", ms=3)
    a.axhline(result.sigma * 1e6, color="0.5", ls=":", label="combined roughness σ")
    a.set(xlabel="cycles", ylabel="max wear depth [µm]", title="Scar depth")
    a.legend(fontsize="small")
    a = ax[0, 1]
    a.plot(c, result.wear_volume * 1e9, "o-", color="tab:blue", ms=3)
    a.set(xlabel="cycles", ylabel="wear volume [mm³]", title="Wear volume (Σ n·ΔV)")
    a = ax[0, 2]
    v0 = result.wear_per_cycle[0] if len(c) and result.wear_per_cycle[0] > 0 else 1.0
    d0 = (result.max_depth_per_cycle[0]
          if len(c) and result.max_depth_per_cycle[0] > 0 else 1.0)
    a.plot(c, result.wear_per_cycle / v0, "s-", color="tab:red", ms=3,
           label=f"wear volume per cycle (1 = {v0:.3g} m³)")
    a.plot(c, result.max_depth_per_cycle / d0, "^-", color="tab:orange", ms=3,
           label=f"max depth per cycle (1 = {d0 * 1e9:.3g} nm)")
    a.set(xlabel="cycles", ylabel="relative to the new shell [-]", title="Wear per cycle")
    a.set_ylim(bottom=0)
    a.legend(fontsize="small")
    a = ax[1, 0]
    a.plot(c, result.scar_extent_circumferential_deg, "o-", color="tab:green", ms=3)
    a.set(xlabel="cycles", ylabel="circumferential extent [deg]",
          title=f"Scar extent around (depth > {SCAR_FRACTION:.0%} of max)")
    a = ax[1, 1]
    a.plot(c, result.scar_extent_axial * 1e3, "s-", color="tab:purple", ms=3)
    a.set(xlabel="cycles", ylabel="axial extent [mm]", title="Scar extent across the width")
    a.set_ylim(0, result.width * 1e3 * 1.05)
    a = ax[1, 2]
    a.plot(c, result.scar_centre_angle_deg, "o-", color="k", ms=3, label="scar (accumulated)")
    a.plot(c, result.series("wear_centre_angle_deg"), "s--", color="tab:red", ms=3,
           label="wear of the cycle on it")
    a.axhline(0, color="0.5", lw=0.8)
    a.set(xlabel="cycles", ylabel="centre angle from the load line [deg]",
          title="Scar centre (+ = direction of rotation)")
    a.legend(fontsize="small")
    fig.suptitle(f"Wear scar growth of '{result.problem_name}' "
                 f"({result.grid_shape[0]} x {result.grid_shape[1]} grid, f = "
                 f"{result.block_fraction:g}, {result.n_blocks} blocks)")
    return _save(fig, path)


def plot_scar_profiles(result: WearResult, path=None, n_profiles: int = 6):
    """Circumferential wear depth profiles at several snapshots, and the final depth map."""
    fig, ax = _fig(1, 2, (12.0, 4.6))
    th, order = _centred_deg(result.theta)
    k = np.unique(np.linspace(0, len(result.cycles) - 1, min(n_profiles, len(result.cycles)))
                  .round().astype(int))
    a = ax[0, 0]
    import matplotlib

    cmap = matplotlib.colormaps["viridis"]
    for n, i in enumerate(k):
        prof = result.wear_depth[i].max(axis=1)
        a.plot(th[order], prof[order] * 1e6, "o-", ms=2.5,
               color=cmap(n / max(len(k) - 1, 1)), label=f"{int(result.cycles[i])} cycles")
    a.axvline(0, color="tab:red", lw=0.8, label="load line")
    a.set(xlim=(-90, 90), xlabel="θ from the load line [deg] (+ = direction of rotation)",
          ylabel="wear depth [µm]", title="Circumferential scar profile (max over the width)")
    a.legend(fontsize="small")
    a = ax[0, 1]
    nc, na = result.grid_shape
    D = result.wear_depth[-1]
    edges = np.linspace(-180, 180, nc + 1)
    roll = np.roll(D, -int(np.searchsorted(np.degrees(result.theta), 180.0)), axis=0)
    ye = np.linspace(-0.5 * result.width, 0.5 * result.width, na + 1) * 1e3
    mesh = a.pcolormesh(edges, ye, roll.T * 1e6, cmap="magma_r", shading="flat", vmin=0)
    fig.colorbar(mesh, ax=a, label="wear depth [µm]")
    a.set(xlim=(-90, 90), xlabel="θ from the load line [deg]", ylabel="y [mm]",
          title=f"Wear depth after {int(result.cycles[-1])} cycles")
    fig.suptitle(f"Wear scar of '{result.problem_name}'")
    return _save(fig, path)


def plot_new_vs_worn(cmp: WornComparison, path=None):
    """Friction moment, shaft movement, contact area, contact pressure and the film wedge."""
    fig, ax = _fig(2, 3, (16.0, 9.0))
    style = {"new": dict(color="tab:blue", label="new shell"),
             "worn": dict(color="tab:red", label="worn shell")}
    th, order = _centred_deg(cmp.theta)
    mid = len(cmp.y) // 2
    a = ax[0, 0]
    for name, r in (("new", cmp.new), ("worn", cmp.worn)):
        a.plot(r.t, r.friction_torque, **style[name])
    a.set(xlabel="t [s]", ylabel="friction moment [N m]", title="Friction moment over the cycle")
    a.legend(fontsize="small")
    a = ax[0, 1]
    for name, r in (("new", cmp.new), ("worn", cmp.worn)):
        c = r.radial_clearance
        a.plot(np.asarray(r.shaft_y) / c, -np.asarray(r.shaft_x) / c, **style[name])
        a.plot(r.shaft_y[0] / c, -r.shaft_x[0] / c, "o", color=style[name]["color"], mfc="w")
    a.set(xlabel="e_y / c (direction of rotation)", ylabel="−e_x / c (load down)",
          title="Shaft movement (○ at rest)")
    a.set_aspect("equal", adjustable="datalim")
    a.grid(alpha=0.3)
    a.legend(fontsize="small")
    a = ax[0, 2]
    for name, r in (("new", cmp.new), ("worn", cmp.worn)):
        a.plot(r.speed_rpm, cmp.contact_area[name] * 1e6, **style[name])
    a.set(xlabel="speed [rpm]", ylabel="contact area [mm²]",
          title=f"Nominal contact area (p_a > {CONTACT_FRACTION:.0%} of peak)")
    a.set_xscale("symlog", linthresh=10)
    a.legend(fontsize="small")
    a = ax[1, 0]
    for name in ("new", "worn"):
        f = cmp.fields[name]["rest"]["asperity_pressure"][:, mid]
        a.plot(th[order], f[order] / 1e6, "o-", ms=2.5, **style[name])
    a.set(xlim=(-60, 60), xlabel="θ [deg]", ylabel="asperity pressure [MPa]",
          title="Contact pressure at rest (mid-plane)")
    b = a.twinx()
    b.fill_between(th[order], cmp.wear_depth[order, mid] * 1e6, color="0.8", alpha=0.6,
                   label="wear depth")
    b.set_ylabel("wear depth [µm]")
    a.set_zorder(b.get_zorder() + 1)
    a.patch.set_visible(False)
    a.legend(fontsize="small")
    for col, key, text in ((1, "lift_off", "at lift-off"), (2, "top_speed", "at top speed")):
        a = ax[1, col]
        b = a.twinx()
        for name in ("new", "worn"):
            f = cmp.fields[name].get(key)
            if f is None:
                continue
            a.plot(th[order], f["film_thickness"][order, mid] * 1e6, "-",
                   color=style[name]["color"],
                   label=f"{style[name]['label']}: h ({f['speed_rpm']:.0f} rpm)")
            b.plot(th[order], f["film_pressure"][order, mid] / 1e6, "--",
                   color=style[name]["color"], label=f"{style[name]['label']}: p")
        a.set(xlim=(-180, 180), xlabel="θ [deg]", ylabel="film thickness h [µm] (solid)",
              title=f"Lubrication wedge {text} (mid-plane)")
        a.set_yscale("log")
        b.set_ylabel("film pressure [MPa] (dashed)")
        h1, l1 = a.get_legend_handles_labels()
        h2, l2 = b.get_legend_handles_labels()
        a.legend(h1 + h2, l1 + l2, fontsize="x-small", loc="upper right")
    fig.suptitle(f"Start-stop cycle on the new and on the worn shell (max wear depth "
                 f"{cmp.wear_depth.max() * 1e6:.3g} µm)")
    return _save(fig, path)


def save_wear_plots(result: WearResult, out_dir, comparison: WornComparison | None = None):
    """scar_growth.png, scar_profiles.png (and new_vs_worn.png given a comparison) in out_dir."""
    out = Path(out_dir)
    paths = {"scar_growth": out / "scar_growth.png", "scar_profiles": out / "scar_profiles.png"}
    plot_scar_growth(result, paths["scar_growth"])
    plot_scar_profiles(result, paths["scar_profiles"])
    if comparison is not None:
        paths["new_vs_worn"] = out / "new_vs_worn.png"
        plot_new_vs_worn(comparison, paths["new_vs_worn"])
    return paths
