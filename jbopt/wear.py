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
``wear_history.json`` and ``wear.csv`` and the ``problem.toml`` of the run (the files:
:func:`jbopt.io.save_wear`). ``resume=True`` (or
:func:`resume_wear`) continues from the last saved snapshot; the block sizes depend only on the
saved state, so a resumed run is the same computation as an uninterrupted one.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from jbopt import io
from jbopt.autogrid import grid_call
from jbopt.grid import edges_from_centres
from jbopt.progress import reporter
from jbopt.results import CycleSummary, units_of
from jbopt.wear_limits import LIMIT_UNITS, check_limits, depth_crossing, life_end
from jbopt.wear_profile import axial_profile

__all__ = [
    "BLOCK_FRACTION", "CONTACT_FRACTION", "SCAR_FRACTION", "WearError", "WearResult", "WearRun",
    "WornComparison", "grow_wear", "resume_wear", "load_wear", "block_size", "scar_geometry",
    "contact_area", "cycle_record", "compare_new_worn", "running_in_roughness",
    "contact_area_history", "SNAPSHOT_KEYS", "SNAPSHOT_UNITS", "SERIES_UNITS",
]

#: default f: the largest depth increment of a block is at most f·σ
BLOCK_FRACTION = 0.1
#: a cell is "in contact" where its asperity pressure exceeds this fraction of the peak
CONTACT_FRACTION = 0.01
#: the scar is where the wear depth exceeds this fraction of its maximum
SCAR_FRACTION = 0.1

STATE_FILE, HISTORY_FILE, CSV_FILE, PROBLEM_FILE = (
    io.WEAR_STATE_FILE, io.WEAR_HISTORY_FILE, io.WEAR_CSV_FILE, io.PROBLEM_FILE)
STATE_VERSION = 1

#: entries of a snapshot record taken over from the cycle summary
_FROM_SUMMARY = ("breakaway_torque", "lift_off_speed", "lifted_off", "touch_down_speed",
                 "peak_asperity_pressure", "friction_energy", "min_film_thickness",
                 "wear_volume", "wear_volume_start_up", "wear_volume_stopping",
                 "max_wear_depth", "complete")
#: per-snapshot entries of the cycle summary (units in SNAPSHOT_UNITS)
SNAPSHOT_KEYS = (
    "breakaway_torque", "lift_off_speed", "lifted_off", "touch_down_speed",
    "peak_asperity_pressure", "contact_area", "mean_contact_pressure", "friction_energy",
    "min_film_thickness_top_speed", "friction_torque_top_speed", "min_film_thickness",
    "wear_volume", "wear_volume_start_up",
    "wear_volume_stopping", "max_wear_depth", "wear_centre_angle_deg", "complete",
)
SNAPSHOT_UNITS = {
    **{k: CycleSummary.units()[k] for k in _FROM_SUMMARY},
    "contact_area": "m^2", "mean_contact_pressure": "Pa", "min_film_thickness_top_speed": "m",
    "friction_torque_top_speed": "N m",
    "wear_centre_angle_deg": "deg", "cpu_time": "s", "wall_time": "s", "shell_rms_roughness": "m",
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


def scar_geometry(depth, theta, width, fraction: float = SCAR_FRACTION, y=None) -> dict:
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
    n_c = _run(circ, int(np.argmax(circ)), level, periodic=True) * 360.0 / nc
    th = np.asarray(theta, float)
    wsum = d.sum(axis=1)
    if np.ptp(np.diff(th)) > 1e-9:  # graded rings: the run on a fine uniform resampling in θ
        m = 16 * nc
        fine = np.interp((np.arange(m) + 0.5) * 2 * np.pi / m, th, circ, period=2 * np.pi)
        n_c = _run(fine, int(np.argmax(fine)), level, periodic=True) * 360.0 / m
        wsum = wsum * np.diff(edges_from_centres(th))  # the depth times each ring's size
    n_a = _run(ax, int(np.argmax(ax)), level, periodic=False)
    yc = None if y is None else np.asarray(y, float)
    if yc is not None and yc.size > 2 and np.ptp(np.diff(yc)) > 1e-9 * width:
        # graded rows: the run on a fine uniform resampling in y (as the graded rings above)
        m = 16 * na
        fine_y = -0.5 * width + (np.arange(m) + 0.5) * width / m
        n_a = _run(np.interp(fine_y, yc, ax), int(np.argmax(np.interp(fine_y, yc, ax))),
                   level, periodic=False) * na / m
    centre = math.degrees(math.atan2(float(wsum @ np.sin(th)), float(wsum @ np.cos(th))))
    return {"max_wear_depth": dmax, "scar_extent_circumferential_deg": n_c,
            "scar_extent_axial": n_a * width / na, "scar_centre_angle_deg": centre}


def contact_area(asperity_pressure, cell_area, fraction: float = CONTACT_FRACTION):
    """Nominal contact area [m²]: total area of the cells whose asperity pressure exceeds
    ``fraction`` of the field's peak (0 without contact). Resolution: one cell. ``cell_area``:
    the one area of a uniform grid, or every cell's (same shape as the field) on a graded one."""
    pa = np.asarray(asperity_pressure, float)
    peak = float(pa.max()) if pa.size else 0.0
    if not peak > 0:
        return 0.0
    inside = pa > fraction * peak
    if np.ndim(cell_area) == 0:
        return float(np.count_nonzero(inside) * cell_area)
    return float(np.sum(np.reshape(cell_area, pa.shape)[inside]))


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
    ``min_film_thickness_top_speed`` and ``friction_torque_top_speed`` at the end of the hold
    (the end-of-life criteria of jbopt.wear_limits); ``wear_volume`` and
    ``max_wear_depth`` are this one cycle's; ``wear_centre_angle_deg`` is the centre of this
    cycle's wear increment (where the scar is growing). A value that does not exist is None:
    ``lift_off_speed`` without lift-off (``lifted_off`` False), ``mean_contact_pressure``
    without contact at rest (``contact_area`` 0), ``wear_centre_angle_deg`` without wear.
    """
    s = CycleSummary.of(result.summary)
    g = result.model.grid
    pa = result.fields_at(0.0)["asperity_pressure"]
    if g.uniform:
        area = contact_area(pa, g.cell_area)
        force = float(np.hypot((pa.ravel() * np.cos(g.cell_theta)).sum(),
                               (pa.ravel() * np.sin(g.cell_theta)).sum()) * g.cell_area)
    else:
        area = contact_area(pa, g.cell_areas)
        force = float(np.hypot(g.area_sum(pa.ravel() * np.cos(g.cell_theta)),
                               g.area_sum(pa.ravel() * np.sin(g.cell_theta))))
    centre = scar_geometry(result.wear_depth, g.theta, g.width, y=g.y)["scar_centre_angle_deg"]
    rec = {k: getattr(s, k) for k in _FROM_SUMMARY}
    rec["contact_area"] = area
    rec["mean_contact_pressure"] = force / area if area > 0 else None
    i_top = _top_speed_index(result)
    rec["min_film_thickness_top_speed"] = float(result.min_film_thickness[i_top])
    rec["friction_torque_top_speed"] = float(result.friction_torque[i_top])
    rec["wear_centre_angle_deg"] = centre if math.isfinite(centre) else None
    rec["cpu_time"] = s.cpu_time
    return rec


# ----------------------------------------------------------------------------------------------
# the result
# ----------------------------------------------------------------------------------------------
def _series(unit, doc=""):
    return field(repr=False, default=None, metadata={"unit": unit, "doc": doc})


@dataclass(frozen=True)
class WearResult:
    """A wear run: snapshots of the shell after ``cycles[k]`` cycles and the cycle on each.

    Arrays against ``cycles`` (length S = number of snapshots), units in SERIES_UNITS:
    ``max_wear_depth``, ``wear_volume`` (cumulative, Σ n·ΔV), ``wear_per_cycle`` (wear volume of
    the cycle simulated on snapshot k), ``max_depth_per_cycle``, ``block_size`` (cycles
    extrapolated from snapshot k; 0 for the last), ``scar_extent_circumferential_deg``,
    ``scar_extent_axial``, ``scar_centre_angle_deg``, ``scar_edge_depth_minus``,
    ``scar_edge_depth_plus``, ``scar_edge_ratio`` (the edges of the axial profile at the scar
    centre, jbopt.wear_profile), ``shell_rms_roughness``; and for each
    snapshot the start–stop summary as arrays named like the keys of SNAPSHOT_KEYS (e.g.
    ``breakaway_torque``, ``contact_area``) via :meth:`series`, or as dicts in ``summaries``.
    Fields: ``wear_depth`` (S, Nc, Na) [m], ``wear_increment`` (S, Nc, Na) [m per cycle] and
    ``scar_axial_profile`` (S, Na) [m], the depth against ``y`` at the scar centre.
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
    cell_area: float | None = 0.0  # m², of a uniform grid (None: graded, see the model's grid)
    cycles: np.ndarray = _series("-")
    block_size: np.ndarray = _series("-", "cycles extrapolated from the snapshot")
    wear_depth: np.ndarray = _series("m", "(S, Nc, Na)")
    wear_increment: np.ndarray = _series("m", "(S, Nc, Na) per cycle")
    wear_volume: np.ndarray = _series("m^3", "cumulative, Σ n·ΔV")
    wear_per_cycle: np.ndarray = _series("m^3")
    max_wear_depth: np.ndarray = _series("m")
    max_depth_per_cycle: np.ndarray = _series("m")
    scar_extent_circumferential_deg: np.ndarray = _series("deg")
    scar_extent_axial: np.ndarray = _series("m")
    scar_centre_angle_deg: np.ndarray = _series("deg", "from the load line, + = rotation")
    #: the axial shape at the scar centre (jbopt.wear_profile): depth against y, (S, Na)
    scar_axial_profile: np.ndarray = _series("m", "(S, Na) depth against y at the scar centre")
    scar_edge_depth_minus: np.ndarray = _series("m", "−y edge row at the scar centre")
    scar_edge_depth_plus: np.ndarray = _series("m", "+y edge row at the scar centre")
    scar_edge_ratio: np.ndarray = _series("-", "+y / −y edge depth (jbopt.wear_profile)")
    shell_rms_roughness: np.ndarray = _series("m")
    summaries: tuple = field(repr=False, default=())
    wall_time: np.ndarray = _series("s", "per snapshot cycle")
    out: Path | None = None
    #: end of life (jbopt.wear_limits): the limits of the run ({keyword: value or None}), the
    #: one that ended it (None: none reached) and the interpolated cycle count at which it did
    limits: dict = field(repr=False, default_factory=dict)
    end_criterion: str | None = None
    cycles_to_limit: float | None = None
    #: CycleResults on the new shell and on the last snapshot (None when loaded from disk)
    new_cycle: object = field(repr=False, default=None, compare=False)
    worn_cycle: object = field(repr=False, default=None, compare=False)

    @property
    def n_blocks(self) -> int:
        """Blocks advanced (= cycle integrations − 1)."""
        return int(len(self.cycles) - 1)

    @property
    def complete(self) -> bool:
        return bool(len(self.cycles)) and (int(self.cycles[-1]) >= self.target_cycles
                                           or self.end_criterion is not None)

    def series(self, key: str) -> np.ndarray:
        """A snapshot summary entry (SNAPSHOT_KEYS) against ``cycles`` (NaN where missing)."""
        return np.array([np.nan if s.get(key) is None else float(s[key])
                         for s in self.summaries])

    def __str__(self) -> str:
        nc, na = self.grid_shape
        last = self.summaries[-1] if self.summaries else {}
        first = self.summaries[0] if self.summaries else {}
        c = int(self.cycles[-1]) if len(self.cycles) else 0
        t = np.nansum(self.wall_time) if self.wall_time is not None else float("nan")

        def f(x, scale=1.0, fmt=".4g"):
            return "n/a" if x is None or not np.isfinite(x) else format(x * scale, fmt)

        def both(key, scale=1.0):
            return f"{f(first.get(key), scale)} -> {f(last.get(key), scale)}"

        lines = [
            f"wear scar of '{self.problem_name}' on a {nc} x {na} grid after {c} cycles "
            f"({self.n_blocks} block{'' if self.n_blocks == 1 else 's'}, "
            f"f = {self.block_fraction:g}"
            f"{'' if self.complete else f', INCOMPLETE: target {self.target_cycles}'})",
            f"  max wear depth          {f(self.max_wear_depth[-1], 1e6)} um",
            f"  wear volume             {f(self.wear_volume[-1], 1e9)} mm^3",
            f"  wear per cycle          {f(self.wear_per_cycle[0])} -> "
            f"{f(self.wear_per_cycle[-1])} m^3",
            f"  scar extent             {f(self.scar_extent_circumferential_deg[-1], 1, '.3g')} "
            f"deg x {f(self.scar_extent_axial[-1], 1e3, '.3g')} mm",
            f"  scar centre             {f(self.scar_centre_angle_deg[-1], 1, '+.2f')} deg from "
            "the load line",
            f"  scar edges +y / -y      {f(self.scar_edge_ratio[-1], 1, '.4g')} "
            f"({f(self.scar_edge_depth_plus[-1], 1e6)} / "
            f"{f(self.scar_edge_depth_minus[-1], 1e6)} um)",
            f"  breakaway torque        {both('breakaway_torque')} N m",
            f"  lift-off speed          {both('lift_off_speed')} rpm",
            f"  peak asperity pressure  {both('peak_asperity_pressure', 1e-6)} MPa",
            f"  contact area at rest    {both('contact_area', 1e6)} mm^2",
            f"  end of life             {self._life_text()}",
            f"  wall time               {t:.1f} s ({len(self.cycles)} cycle integrations)",
        ]
        return "\n".join(lines)

    def _life_text(self) -> str:
        used = {k: v for k, v in self.limits.items() if v is not None}
        if not used:
            return "no limit set"
        text = ", ".join(f"{k} = {v:.4g} {LIMIT_UNITS[k]}" for k, v in used.items())
        if self.end_criterion is None:
            return f"not reached ({text})"
        return f"{self.end_criterion} after {self.cycles_to_limit:.6g} cycles ({text})"


#: arrays of a WearResult against ``cycles`` and their units (the columns of wear.csv)
SERIES_UNITS = {k: units_of(WearResult)[k] for k in (
    "cycles", "block_size", "max_wear_depth", "wear_volume", "wear_per_cycle",
    "max_depth_per_cycle", "scar_extent_circumferential_deg", "scar_extent_axial",
    "scar_centre_angle_deg", "scar_edge_depth_minus", "scar_edge_depth_plus", "scar_edge_ratio",
    "shell_rms_roughness")}


def _build_result(meta, arrays, out=None, new_cycle=None, worn_cycle=None) -> WearResult:
    depth = arrays["wear_depth"]
    theta, y = arrays["theta"], arrays["y"]
    width = float(meta["width"])
    geos = [scar_geometry(d, theta, width, y=y) for d in depth]
    axial = [axial_profile(d) for d in depth]
    limits = check_limits(**meta.get("limits", {}))
    end, n_end = life_end(arrays["cycles"], arrays["block_size"], depth,
                          arrays["wear_increment"], meta["summaries"], limits)
    return WearResult(
        problem_name=meta["problem"], grid_shape=tuple(meta["grid"]),
        block_fraction=float(meta["block_fraction"]), max_block=meta["max_block"],
        target_cycles=int(meta["target_cycles"]), running_in=meta["running_in"],
        sigma=float(meta["sigma"]), theta=theta, y=y, width=width,
        cell_area=None if meta["cell_area"] is None else float(meta["cell_area"]),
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
        scar_axial_profile=np.array([a["profile"] for a in axial]).reshape(len(depth), len(y)),
        scar_edge_depth_minus=np.array([a["edge_depth_minus"] for a in axial]),
        scar_edge_depth_plus=np.array([a["edge_depth_plus"] for a in axial]),
        scar_edge_ratio=np.array([a["edge_ratio"] for a in axial]),
        shell_rms_roughness=arrays["shell_rms_roughness"],
        summaries=tuple(dict(s) for s in meta["summaries"]),
        wall_time=np.array([np.nan if s.get("wall_time") is None else float(s["wall_time"])
                            for s in meta["summaries"]]),
        out=out, new_cycle=new_cycle, worn_cycle=worn_cycle,
        limits=limits, end_criterion=end, cycles_to_limit=n_end,
    )


def _load_state(out: Path):
    return io.load_wear_state(out, STATE_VERSION)


def load_wear(out_dir) -> WearResult:
    """The WearResult saved in ``out_dir`` (without its CycleResults)."""
    meta, arrays = _load_state(Path(out_dir))
    return _build_result(meta, arrays, out=Path(out_dir))


# ----------------------------------------------------------------------------------------------
# the run
# ----------------------------------------------------------------------------------------------
def _check_settings(cycles, block_fraction, max_block, running_in, model):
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


def _kept(out, k):
    if out is None:
        return f"; snapshots 0..{k - 1} are in the error's .result"
    return (f"; snapshots 0..{k - 1} are saved in {out} (continue with resume / "
            f"'jbopt wear --resume {out}')")


def _check_compatible(saved, meta, out):
    for key, what in (("problem", "problem"), ("grid", "grid"),
                      ("block_fraction", "block fraction"), ("max_block", "max_block"),
                      ("running_in", "running_in"), ("sigma", "combined roughness")):
        if saved.get(key) != meta[key]:
            raise ValueError(f"{out}: the saved run has {what} {saved.get(key)!r}, this one "
                             f"{meta[key]!r}: a resumed run must continue the same computation")


class WearRun:
    """The state of a wear run: ``meta`` (settings, one summary per snapshot) and ``arrays``
    (the snapshots), with the model(s) it integrates on and the output directory it saves to.

    :meth:`advance` plans and integrates one block, :meth:`snapshot` is the WearResult so far.
    The block sizes follow from the state alone, so a run resumed from ``out`` (``resume=True``)
    is the same computation as an uninterrupted one.
    """

    def __init__(self, problem, cycles: int, *, block_fraction=BLOCK_FRACTION, max_block=None,
                 running_in=None, model=None, out=None, resume=False, limits=None,
                 start=None):
        from jbopt.model import BearingModel

        cycles = int(cycles)
        _check_settings(cycles, block_fraction, max_block, running_in, model)
        limits = check_limits(**(limits or {}))
        g = problem.grid
        if model is not None and (model.grid.circumferential, model.grid.axial) != (
                g.circumferential, g.axial):
            raise ValueError(f"model: built on a {model.grid.circumferential} x "
                             f"{model.grid.axial} grid, the run is on {g.circumferential} x "
                             f"{g.axial}")
        if model is None and running_in is None:
            model = BearingModel(problem)
        self.problem, self.target, self.running_in = problem, cycles, running_in
        self.model, self._models = model, {}
        self.out = Path(out) if out is not None else None
        self.new_cycle = self.worn_cycle = None
        self.start = start
        g0 = model.grid if model is not None else BearingModel(problem).grid
        self.meta = {
            "version": STATE_VERSION, "problem": problem.name,
            "grid": [g0.circumferential, g0.axial], "block_fraction": float(block_fraction),
            "max_block": max_block, "target_cycles": cycles, "running_in": running_in,
            "sigma": problem.surfaces.combined_rms_roughness, "width": g0.width,
            "cell_area": g0.cell_area if g0.uniform else None, "summaries": [],
            "limits": limits,
        }
        shape = (0, g0.circumferential, g0.axial)
        self.arrays = {
            "theta": np.asarray(g0.theta, float), "y": np.asarray(g0.y, float),
            "cycles": np.zeros(0, np.int64), "block_size": np.zeros(0, np.int64),
            "wear_depth": np.zeros(shape), "wear_increment": np.zeros(shape),
            "wear_volume": np.zeros(0), "wear_per_cycle": np.zeros(0),
            "shell_rms_roughness": np.zeros(0),
        }
        self._open_out(resume)

    def _open_out(self, resume):
        out = self.out
        if out is None:
            if resume:
                raise ValueError("resume=True needs out=DIR (the directory of the saved run)")
            return
        out.mkdir(parents=True, exist_ok=True)
        if resume and (out / STATE_FILE).exists():
            from jbopt.problem_io import load_problem

            saved, arrays = _load_state(out)
            _check_compatible(saved, self.meta, out)
            if (out / PROBLEM_FILE).exists() and load_problem(out / PROBLEM_FILE) != self.problem:
                raise ValueError(f"{out}: the saved run is of another problem ({out / PROBLEM_FILE}"
                                 " differs from this one): a resumed run must continue the same "
                                 "computation")
            saved["target_cycles"] = self.target
            saved["limits"] = self.meta["limits"]  # like the target, the limits may change
            self.meta, self.arrays = saved, arrays
        elif resume:
            raise FileNotFoundError(f"{out / STATE_FILE}: no saved wear run to resume")
        io.save_wear_problem(out, self.problem)

    @property
    def done(self) -> int:
        """Cycles of the last snapshot (0 before the first)."""
        c = self.arrays["cycles"]
        return int(c[-1]) if len(c) else 0

    def _model_for(self, n_cycles):
        from jbopt.model import BearingModel

        if self.running_in is None:
            return self.model, self.problem.surfaces.shell.rms_roughness
        s_shell = running_in_roughness(self.problem, n_cycles, self.running_in)
        key = float(s_shell)
        if key not in self._models:
            self._models.clear()  # one model at a time: the roughness changes every block
            self._models[key] = BearingModel(_with_shell_roughness(self.problem, s_shell))
        return self._models[key], s_shell

    def _cycle_on(self, depth, n_cycles):
        """One start–stop cycle on the shell ``depth`` after ``n_cycles`` cycles (WearError
        naming the block if it fails)."""
        from jbopt import cycle
        from jbopt.newton import NewtonError
        from jbopt.steady import EquilibriumError

        k = len(self.arrays["cycles"])
        m, s_shell = self._model_for(n_cycles)
        where = f"the cycle of block {k} (on the shell after {n_cycles} cycles) failed"
        try:
            # looked up at call time, so that a replaced jbopt.cycle.simulate_cycle is used
            return cycle.simulate_cycle(m.problem, model=m, wear_depth=depth.ravel()), s_shell
        except cycle.CycleError as err:
            raise WearError(f"{where}: {err}{_kept(self.out, k)}", block=k, cycles=n_cycles,
                            result=self.snapshot(), partial=err.partial, out=self.out) from err
        except (EquilibriumError, NewtonError) as err:
            raise WearError(f"{where}: no rest equilibrium: {err}{_kept(self.out, k)}", block=k,
                            cycles=n_cycles, result=self.snapshot(), out=self.out) from err

    def integrate(self, depth, n_cycles: int) -> None:
        """Simulate the cycle on the shell ``depth`` [m] after ``n_cycles`` and append it as the
        next snapshot (its wear increment, the booked volume, its summary record)."""
        t0 = time.perf_counter()
        r, s_shell = self._cycle_on(depth, n_cycles)
        rec = cycle_record(r)
        rec["wall_time"] = time.perf_counter() - t0
        rec["shell_rms_roughness"] = s_shell
        a = self.arrays
        if not len(a["cycles"]):
            self.new_cycle = r
        self.worn_cycle = r
        vol = 0.0 if not len(a["cycles"]) else float(
            a["wear_volume"][-1] + a["block_size"][-1] * a["wear_per_cycle"][-1])
        a["cycles"] = np.append(a["cycles"], np.int64(n_cycles))
        a["block_size"] = np.append(a["block_size"], np.int64(0))
        a["wear_depth"] = np.concatenate([a["wear_depth"], depth[None]])
        a["wear_increment"] = np.concatenate([a["wear_increment"],
                                              np.asarray(r.wear_depth, float)[None]])
        a["wear_volume"] = np.append(a["wear_volume"], vol)
        a["wear_per_cycle"] = np.append(a["wear_per_cycle"], float(r.summary.wear_volume))
        a["shell_rms_roughness"] = np.append(a["shell_rms_roughness"], s_shell)
        self.meta["summaries"].append(rec)

    def plan(self) -> int:
        """Size of the block from the last snapshot (0: the target is reached), stored with the
        state and saved before it is integrated, so the state on disk names the next block."""
        if not len(self.arrays["cycles"]):
            grid = self.meta["grid"]
            if self.start is None:  # the model's shell: new, or worn if it was built so
                self.integrate(np.zeros(grid) if self.model is None
                               else self.model.shell_wear.reshape(grid), 0)
            else:  # a worn shell to start from (e.g. a stage of jbopt.life's schedule)
                self.integrate(np.asarray(self.start[1], float).reshape(grid), int(self.start[0]))
        a = self.arrays
        s_now = (math.hypot(a["shell_rms_roughness"][-1],
                            self.problem.surfaces.shaft.rms_roughness)
                 if self.running_in is not None else self.meta["sigma"])
        n = block_size(float(a["wear_increment"][-1].max()), s_now, self.meta["block_fraction"],
                       self.target - self.done, self.meta["max_block"])
        limits = check_limits(**self.meta.get("limits", {}))
        if life_end(a["cycles"], a["block_size"], a["wear_depth"], a["wear_increment"],
                    self.meta["summaries"], limits)[0] is not None:
            n = 0  # the life has ended
        elif n and limits["until_depth"] is not None:
            # shorten the block that crosses the depth: the scar is grown < 1 cycle past it
            cross = depth_crossing(a["wear_depth"][-1], a["wear_increment"][-1],
                                   limits["until_depth"])
            if cross < n:
                n = max(1, math.ceil(cross))
        a["block_size"][-1] = n
        self.save()
        return n

    def advance(self, n: int | None = None) -> int:
        """Extrapolate the last snapshot over ``n`` cycles (default: :meth:`plan`) and integrate
        the cycle on the new shell; returns n (0: nothing left to do)."""
        n = self.plan() if n is None else int(n)
        if n:
            a = self.arrays
            self.integrate(a["wear_depth"][-1] + n * a["wear_increment"][-1], self.done + n)
        return n

    def save(self) -> None:
        if self.out is not None:
            io.save_wear(self.out, self.meta, self.arrays, self.snapshot(),
                         series_units=SERIES_UNITS, snapshot_keys=SNAPSHOT_KEYS,
                         snapshot_units=SNAPSHOT_UNITS)

    def snapshot(self) -> WearResult:
        """The run so far as a WearResult (with the new and the last CycleResult)."""
        return _build_result(self.meta, self.arrays, out=self.out, new_cycle=self.new_cycle,
                             worn_cycle=self.worn_cycle)


@grid_call
def grow_wear(problem, cycles: int, grid=None, *, block_fraction: float = BLOCK_FRACTION,
              max_block: int | None = None, out=None, resume: bool = False,
              max_blocks: int | None = None, running_in: float | None = None,
              progress=False, model=None, until_depth: float | None = None,
              until_min_film: float | None = None,
              until_friction_rise: float | None = None, start=None) -> WearResult:
    """Grow the shell's wear scar over ``cycles`` start–stop cycles in adaptive blocks, or until
    the first end-of-life limit is reached.

    ``grid=(circumferential, axial)`` overrides the problem's grid. ``block_fraction`` f: a block
    changes no gap by more than f·σ (module docstring); ``max_block`` caps the cycles per block.
    ``out``: directory for the state and the history, written after every integration;
    ``resume=True`` continues the run saved there (same problem, grid, f, max_block and
    running_in, checked) up to ``cycles`` (which may exceed the saved target). ``max_blocks``
    stops after that many blocks in this call (the state stays resumable). ``running_in``: cycles
    constant of the optional running-in smoothing of the shell (:func:`running_in_roughness`;
    None = off, the default). ``progress``: True (a text bar on stderr, one update per block) or
    a callback of :class:`jbopt.progress.ProgressEvent`. ``model``: a BearingModel of this
    problem and grid, reused (not with running-in).

    End of life (jbopt.wear_limits; None = not used): ``until_depth`` [m], the deepest wear
    reaches it (the crossing interpolated within its block, which is shortened to end less than
    a cycle past it); ``until_min_film`` [m], the minimum film thickness at top speed falls
    below it; ``until_friction_rise`` [-], the friction torque at top speed rises to this factor
    times the new shell's. ``cycles`` is then the most cycles to grow. The result's
    ``end_criterion`` names the limit reached first and ``cycles_to_limit`` the interpolated
    cycle count (both None when no limit is reached within ``cycles``). A resumed run takes the
    limits of this call, as it takes its ``cycles``. ``start``: (cycles done, wear depth field
    (Nc, Na) [m]) of a worn shell to start from instead of the new one (snapshot 0; ``cycles``
    and the limits count from the new shell, the wear volume from ``start``).

    Returns a :class:`WearResult`; raises :class:`WearError` when a cycle fails (every completed
    snapshot saved, in the error's ``result`` and in ``out``).
    """
    if grid is not None:
        problem = problem.with_grid(*grid)
    limits = check_limits(until_depth=until_depth, until_min_film=until_min_film,
                          until_friction_rise=until_friction_rise)
    run = WearRun(problem, cycles, block_fraction=block_fraction, max_block=max_block,
                  running_in=running_in, model=model, out=out, resume=resume, limits=limits,
                  start=start)
    bar = reporter(progress, "wear", total=run.target, unit="cycle",
                   done=min(run.done, run.target))
    try:
        blocks = 0
        # plan, then stop or integrate: the state on disk always names the next block
        while (n := run.plan()) and (max_blocks is None or blocks < max_blocks):
            run.advance(n)
            blocks += 1
            if bar is not None:
                depth = run.arrays["wear_depth"][-1].max()
                bar.update(run.done, f"block {len(run.arrays['cycles']) - 1}, n = {n}, depth "
                                     f"{depth * 1e6:.3g} um")
    finally:
        if bar is not None:
            bar.close()
    return run.snapshot()


def resume_wear(out_dir, cycles: int | None = None, *, max_blocks=None, progress=False,
                **limits):
    """Continue the wear run saved in ``out_dir`` (problem, grid and settings from there) up to
    ``cycles`` (default: the saved target) or its end of life: the saved limits, unless given
    here as keywords (``until_depth=...``; None switches one off)."""
    from jbopt.problem_io import load_problem

    out = Path(out_dir)
    meta, _ = _load_state(out)
    problem = load_problem(out / PROBLEM_FILE)
    check_limits(**limits)  # names and values, before any work
    limits = {**meta.get("limits", {}), **limits}
    return grow_wear(problem, meta["target_cycles"] if cycles is None else cycles,
                     tuple(meta["grid"]), block_fraction=meta["block_fraction"],
                     max_block=meta["max_block"], out=out, resume=True, max_blocks=max_blocks,
                     running_in=meta["running_in"], progress=progress, **limits)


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
    CONTACT_FRACTION of the instant's peak). ``fields``:
    {"new"|"worn": {instant: {field: (Nc, Na)}}} at the COMPARE_INSTANTS of each cycle
    (film_pressure, asperity_pressure, film_thickness, fill_ratio, plus ``t`` and
    ``speed_rpm``). ``summary``: {key: (new, worn)} of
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
            a, b = (f"{'n/a':>11s}" if v is None else f"{v * scale:11.4g}"
                    for v in self.summary[key])
            out.append(f"  {text:26s} {a} {b} {unit}")
        return "\n".join(out)


def contact_area_history(result, fraction: float = CONTACT_FRACTION) -> np.ndarray:
    """Nominal contact area [m²] at every sample of a cycle (needs the result's model)."""
    pa = _asperity_fields(result)
    peak = pa.max(axis=1, keepdims=True)
    inside = (pa > fraction * peak) & (peak > 0)
    g = result.model.grid
    if g.uniform:
        return inside.sum(axis=1) * g.cell_area
    return inside @ g.cell_areas


@grid_call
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
