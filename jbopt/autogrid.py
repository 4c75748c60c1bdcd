"""The automatic film grid, chosen from the bearing's physics, and the one place every ``grid=``
argument is resolved.

    jbopt.auto_grid(problem)            # a Grid graded in θ and y, aligned to the supply
    resolve_grid(problem, grid)         # None, "auto", (Nc, Na) or a Grid  ->  a Grid
    on_grid(problem, grid)              # the problem on that grid (what every API call runs)

Units SI (m, rad, Pa·s, N, rad/s); angles from the load direction, positive in the direction of
rotation (docs/conventions.md). The choice (docs/convergence.md, "The automatic grid"):

* **error model.** The start-up wear and lift-off speed of a graded grid err by about
  e_θ = C_θ·(Δθ_f/arc)^p circumferentially (Δθ_f the largest ring across the resting contact
  arc ``arc``, jbopt.convergence.resting_contact_arc; p the order of ``[solver]
  couette_scheme``: 1 for "upwind", whose upwinded Couette flux is first order, 1.5 for
  "limited", never above the upwind value) and
  e_y = C_y·(Δy_e/L_y)^q·S^(−b) + C_m·max(1, sqrt(S_m/S))·(Δy_m/B)² axially (Δy_e the edge
  row: the axial pressure gradient is steepest at the edges, where the film pressure falls to
  ambient; q = 1.6 measured; L_y = min(B, R·arc) the length over which it falls: the whole
  width of a short bearing, about the load zone's circumferential extent near the edges of a
  long one, so L/D enters; Δy_m the largest row, whose error on the film's axial profile the
  row doublings show), with S the Sommerfeld number at top speed,
  S = (R/c)²·η·N/P, taken no lower than the lowest S fitted (:data:`ERROR_MODEL` "S_min")
  (Raimondi–Boyd; N rev/s, P = W/(D·B)): a heavy, thin-oil bearing (small S) keeps its
  asperities in contact into higher speeds, where the hydrodynamic film, and its grid error,
  decide the asperity load. C_θ is fitted to the θ-halvings of eight bearings of the rig's
  geometry (S = 0.014–0.77; at first order the error is twice a halving's change, and C_θ
  shows no trend with S), C_y and b to the heavy bearing and the rig, C_m and S_m to the
  rig-type bearings' row doublings and the heavy bearing's row ladder; see
  :data:`ERROR_MODEL`. It is an empirical fit, not a theory: the benchmark
  (benchmarks/bench_autogrid.py) checks it on the bundled problems.
* **a fast start.** Far above the quasi-static lift-off the shaft lifts off after a nearly fixed
  rotation (docs/optimise.md), and there a start errs more in θ than the fitted C_θ: both θ
  laws' C_θ are multiplied by the :func:`ramp_factor` max(1, K_r·sqrt(r)), r the fastest
  start's squeeze-limited lift-off sqrt(2·a·φ_lift) against Vogelpohl's quasi-static one
  (a = :func:`fastest_acceleration`: the drive's full torque from rest, or the cycle's own
  start if faster), so that one grid serves every start the drive allows, the optimiser's
  fastest included. 1 on the heavy, thin-oil bearing; 1.5 on the rig; 2.6-3 on a light load
  or thick oil.
* **θ.** Rings of Δθ_f such that e_θ ≤ :data:`TARGET_THETA` within the window the thinnest gap
  sweeps before lift-off (:func:`theta_window`: from the resting contact arc's leading edge
  to the short-bearing attitude angle at the film where the asperity contact ends), growing
  by 1.2 per ring outside it up to :data:`COARSEST_RING` divided by the ramp factor; the ring
  count follows.
* **y.** Rows graded towards both edges (growth 1.5), the edge row such that the edge term
  e_y,edge ≤ :data:`TARGET_Y_EDGE`, every row at most the middle row Δy_m of
  e_y,mid ≤ :data:`TARGET_Y_MIDDLE` (B/7.9 for S ≥ S_m, B/13.7 at S_min: the rig-type
  bearings' 4-row error and the heavy bearing's row ladder, measured) and, for a tilted
  shaft, at most the width across which its gap changes by σ/2; the row count follows (at
  least 4).
* **supply.** ``align_supply``: the nearest cell edges are moved onto each feature's edges
  (jbopt.grid.align_edges), so each feature covers its true area.
* Smooth surfaces (no contact arc): the window is the hydrodynamic load zone at top speed
  (short-bearing estimate), 12 rings across the zone where h ≤ 2·h_min.
* ``elasticity.model = "ring"`` needs equal rings and rows: a uniform grid with the fine sizes.
  A compliance file fits one grid only: auto_grid refuses it (give [grid]).
"""
from __future__ import annotations

import contextlib
import contextvars
import dataclasses
import functools
import inspect
import math
import sys
import warnings

import numpy as np

from jbopt.roots import brentq  # not scipy.optimize's: 0.2-0.5 s of import (jbopt/roots.py)

__all__ = ["GridWarning", "auto_grid", "resolve_grid", "on_grid", "grid_call", "sommerfeld",
           "predicted_errors", "supply_mismatches", "ERROR_MODEL", "theta_window", "ramp_factor",
           "lift_off_ratio", "quasi_static_lift_off", "fastest_acceleration"]


class GridWarning(UserWarning):
    """A grid much coarser than converged for what a call reports, or a supply feature the grid
    represents at another size than the problem gives (jbopt.grid_warning says which)."""


@contextlib.contextmanager
def silenced_grid_warnings():
    """The block without GridWarning: for callers that said it once already (a study, a life
    run, a front, a command's own line) and for results that need no converged grid."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GridWarning)
        yield


#: e_θ = C_θ (Δθ/arc)^p per couette_scheme,
#: e_y = C_y (Δy_e/L_y)^q S^(−b) + C_m max(1, sqrt(S_m/S)) (Δy_m/B)² (fractions; module
#: docstring). θ, upwind (p = 1): twice the wear change of one θ-halving of the former
#: automatic grids (docs/convergence.md), divided by their Δθ/arc, is C = 0.26–0.67 on the
#: 157 rad/s² start-ups (8 bearings, S = 0.014–0.77; least squares C = 0.43·S^−0.05) and
#: 0.49–1.19 on the 1800 rad/s² ones (C = 0.84·S^0.02); the rig's ladders at 628 rad/s²
#: against its grid-independent wear give 0.81–0.94 on its finer grids: C_θ = 0.9, no S.
#: (The rig's 1800 rad/s² start-up on its 264-ring automatic grid: θ×2 −0.48 %, i.e. C ≈ 1.5
#: there: the fast ramp errs more than the fit; 0.5 kN and 30 mPa s: 2.6 and 2.9, so the rule
#: misses the 1 % target on their fast ramps, docs/convergence.md.) Limited (p = 1.5): the
#: rig's two 628 rad/s² ladders give C = 1.8–3.0 on their finer grids: 3.0 (one bearing: the
#: upwind law caps it).
#: y, edge term: the heavy bearing's 12 graded rows (edge 0.385 mm, L_y 11.08 mm, S 0.0144)
#: change its slow start-up's wear +0.69 % when doubled: 1.03 % at order 1.6, taken as 1.3 %
#: for a middle rows' part of the other sign (the split below found it of the same sign, and
#: the edge part 0.21 % where this term predicts 0.24 %: C_y stays); the rig's 8 uniform rows
#: (2 mm) change by ≤ 0.06 % to 16: b = 2 (b = 1.5 under-predicted the heavy bearing 2.5x),
#: C_y = 0.013·0.0144²/(0.385/11.08)^1.6. Middle term: 4 → 8 → 16 rows (66 graded rings, the
#: 1800 rad/s² start-up) change the rig's wear −0.67 %, −0.04 %; 4 → 8 rows on the automatic
#: grids −0.70 % (rig, largest row 5/16 of B), −0.90 % (0.5 kN), −0.85 % (30 mPa s), −1.29 %
#: (L/D 0.25: 5/12 of B), −0.02 % (L/D 1, 10/48): C_m = 0.1 ≥ change/(Δy_m/B)² (0.07–0.09;
#: L/D 1: 0.005), flat in S over S = 0.14-0.77. The heavy bearing's middle rows err 3x more:
#: its y ladder at 126 rings (18 / 36 / 72 rows: +0.44 %, +0.16 %, order 1.44, 18 rows 0.69 %
#: low) split by halving the edge rows alone (+0.15 %: e_edge 0.21 %, the edge term's 0.24 %)
#: and the largest row alone 1.94 → 1.34 mm (+0.23 %: e_mid 0.44 % at order 2, C_m = 0.30):
#: C_m·max(1, sqrt(S_m/S)) with S_m = 0.13 (two groups of bearings fitted, S between them
#: interpolated). S below S_min = 0.0144 (the heaviest bearing measured) is taken as S_min in
#: both terms: the laws are not extrapolated (below it the edge rows would shrink without a
#: bound).
#: Ramp factor K_r (the θ laws' C times max(1, K_r·sqrt(r)), r the fastest start's
#: squeeze-limited over quasi-static lift-off, :func:`lift_off_ratio`): the 1800 rad/s² starts'
#: θ error made inside the window (the "window" halvings, docs/convergence.md) is C = 1.3 on the
#: rig (r = 8.4) and 2.3 on 30 mPa s (r = 26.5): 0.45·sqrt(r) for both, i.e. 0.5·sqrt(r) of the
#: fitted 0.9; 0.8 at 0.5 kN (r = 25: conservative there), 0.9 on the heavy bearing (r = 1:
#: the fitted law). r_max: r is taken as at most 26.5, the largest measured (30 mPa s); the
#: sqrt(r) growth is not seen beyond (0.5 kN: C = 0.8), and extrapolated it sent light bearings
#: on viscous oil (r = 10^2 … 10^4, F up to 78) to the 2048-ring limit (docs/convergence.md).
ERROR_MODEL = {"theta": {"upwind": (0.9, 1.0), "limited": (3.0, 1.5)}, "K_r": 0.5,
               "r_max": 26.5,
               "C_y": 0.013 * 0.0144 ** 2 / (0.385e-3 / 11.07842e-3) ** 1.6, "q": 1.6,
               "b": 2.0, "S_min": 0.0144, "C_m": 0.1, "S_m": 0.13}
#: error shares of the 1 % target: θ and y (they add, in the worst case); y's share split
#: between the edge rows and the largest row
TARGET_THETA, TARGET_Y = 0.006, 0.004
TARGET_Y_EDGE, TARGET_Y_MIDDLE = 0.0024, 0.0016
#: the coarse-grid warning: a predicted e_y above this (7.5 %)
WARN_ERROR = 0.075
#: ... and a predicted e_θ above this: the upwind law at the former criterion, 4 rings across
#: the resting contact arc (on the rig 2.2 cells were 3-27 % off; 48 graded rings, 8.3 across,
#: measured 7.6 % high at 628 rad/s²)
WARN_THETA = ERROR_MODEL["theta"]["upwind"][0] / 4.0
#: the coarsest ring of an automatic grid [rad] (away from the contact: the hydrodynamic film),
#: divided by the start's ramp_factor on rough surfaces (the 0.5 kN rig's fast start erred about
#: 0.7 % in rings of 6°, 0.14 % in 3°, docs/convergence.md: the factor's error outside the
#: window too)
COARSEST_RING = math.radians(6.0)
#: the rotation from rest to a squeeze-limited lift-off [rad] (the rig: 1.04-1.13 over 16x in
#: acceleration and 4x in load and viscosity, docs/optimise.md)
LIFT_OFF_ROTATION = 1.1
#: Vogelpohl's constant C_V of the 1 % lift-off [1/m], n = W/(C_V·η·V) (the model's own on the
#: rig, the heavy and the light bearing: 5.9e9, 8.6e9, 4.4e9; docs/optimise.md)
VOGELPOHL_CONSTANT = 6e9
#: the film h_min = LIFT_OFF_FILM·σ at which the thinnest gap has swept its arc: the asperity
#: contact ends there (jbopt.laws.contact.GT_CUTOFF)
LIFT_OFF_FILM = 5.0
#: the smallest half-width of a smooth bearing's refined window [rad] (as the former rule)
SMOOTH_WINDOW = math.radians(20.0)
RING_GROWTH, ROW_GROWTH = 1.2, 1.5
#: supply features: an area within FEATURE_TOL is its true size (beyond it: a GridWarning);
#: beyond FEATURE_REFUSE times (or below its inverse) the opt-in check_supply refuses the grid
#: (docs/problem-format.md, [grid])
FEATURE_TOL, FEATURE_REFUSE = 0.25, 16.0


# ----------------------------------------------------------------------------------------------
# physics
# ----------------------------------------------------------------------------------------------
def sommerfeld(problem) -> float:
    """S = (R/c)²·η·N/P at the cycle's top speed (N in rev/s, P = W/(D·B), η the low-shear
    viscosity at the oil temperature; Raimondi–Boyd's bearing characteristic number)."""
    b = problem.bearing
    eta = problem.lubricant.dynamic_viscosity()
    n = problem.cycle.top_speed / (2 * math.pi)
    p = problem.shaft.load / (b.diameter * b.width)
    return (0.5 * b.diameter / b.radial_clearance) ** 2 * eta * n / p


def _short_bearing(problem) -> tuple[float, float]:
    """(ε, ψ) at top speed, Ocvirk's short bearing (as jbopt.steady's first guess), ε ≤ 0.99."""
    b = problem.bearing
    c, R, B = b.radial_clearance, 0.5 * b.diameter, b.width
    U = problem.cycle.top_speed * R
    k = problem.lubricant.dynamic_viscosity() * U * B ** 3 / (4 * c ** 2)

    def w_of(e):
        return k * e / (1 - e ** 2) ** 2 * math.sqrt(math.pi ** 2 * (1 - e ** 2) + 16 * e ** 2)

    load = problem.shaft.load
    if w_of(0.99) < load:
        eps = 0.99
    elif w_of(1e-6) >= load:
        eps = 1e-6
    else:
        eps = brentq(lambda e: w_of(e) - load, 1e-6, 0.99)
    return eps, math.atan2(math.pi * math.sqrt(1 - eps ** 2), 4 * eps)


def axial_scale(problem) -> float:
    """L_y [m]: the length over which the film pressure falls to ambient at an edge, min(B,
    R·arc) (arc the resting contact arc; for smooth surfaces the hydrodynamic zone at top speed
    where h ≤ 2·h_min, twice its half-angle)."""
    b = problem.bearing
    arc = resting_contact_arc(problem)
    if arc is None:
        eps, _ = _short_bearing(problem)
        arc = 2 * math.acos(max(-1.0, (2 * eps - 1) / eps))
    return min(b.width, 0.5 * b.diameter * arc)


def _tilt_row(problem) -> float:
    """The largest row [m] across which a tilted shaft's gap changes by at most half the
    combined roughness σ (the edge contact of a misaligned shaft); inf without a tilt."""
    tilt = problem.shaft.misalignment
    sigma = problem.surfaces.combined_rms_roughness
    if tilt is None or tilt.angle == 0.0 or sigma == 0.0:
        return math.inf
    return 0.5 * sigma / math.tan(abs(tilt.angle))


def quasi_static_lift_off(problem) -> float:
    """ω_qs [rad/s]: Vogelpohl's transition speed n = W/(C_V·η·V), V = πD²B/4, with the
    model's own constant at its 1 % lift-off (:data:`VOGELPOHL_CONSTANT`; docs/optimise.md,
    "Against Vogelpohl")."""
    b = problem.bearing
    volume = math.pi * b.diameter ** 2 * b.width / 4
    eta = problem.lubricant.dynamic_viscosity()
    return 2 * math.pi * problem.shaft.load / (VOGELPOHL_CONSTANT * eta * volume)


def fastest_acceleration(problem) -> float:
    """The largest start-up acceleration [rad/s²] the problem's runs can ask for: its drive's
    (T_max − μWR)/J at full torque from rest (what the optimiser's fastest ramp does; a power
    limit acts above the base speed only) and its own cycle's start-up segments."""
    c, J = problem.cycle, problem.shaft.polar_inertia
    # μWR, jbopt.optimise.drive.breakaway_torque (not imported: the optimiser sits above this)
    friction = problem.contact.boundary_friction * problem.shaft.load * problem.bearing.diameter / 2
    accels = [0.0]
    if math.isfinite(c.drive_torque_limit):
        accels.append((c.drive_torque_limit - friction) / J)
    for seg in c.profile():
        if seg.phase != "start-up":
            continue
        accels.append((seg.drive_torque - friction) / J if seg.torque_driven
                      else max(seg.accel_start, seg.accel_end))
    return max(accels)


def lift_off_ratio(problem) -> float:
    """r = max(1, ω_sq/ω_qs): the squeeze-limited lift-off of the fastest start,
    ω_sq = sqrt(2·a·φ_lift) (a = :func:`fastest_acceleration`, φ_lift =
    :data:`LIFT_OFF_ROTATION`), against the quasi-static one (:func:`quasi_static_lift_off`).
    1 where the mixed phase is quasi-static (a heavy, thin-oil bearing), tens on a lightly
    loaded one started fast."""
    w_sq = math.sqrt(2 * fastest_acceleration(problem) * LIFT_OFF_ROTATION)
    return max(1.0, w_sq / quasi_static_lift_off(problem))


def ramp_factor(problem) -> float:
    """F = max(1, K_r·sqrt(min(r, r_max))) (:data:`ERROR_MODEL` "K_r" and "r_max", r =
    :func:`lift_off_ratio`): how many times the θ error of the fitted laws a fast,
    squeeze-limited start makes; not extrapolated beyond the largest r measured."""
    r = min(lift_off_ratio(problem), ERROR_MODEL["r_max"])
    return max(1.0, ERROR_MODEL["K_r"] * math.sqrt(r))


def _theta_laws(problem, fast_start=True) -> list[tuple[float, float]]:
    """The (C_θ, p) laws whose smallest value is e_θ for ``[solver] couette_scheme`` (the
    limited flux is never less accurate than the upwind one: measured on every ladder), each
    C_θ times the start's :func:`ramp_factor` if ``fast_start``."""
    scheme = getattr(problem.solver, "couette_scheme", "upwind")
    laws = ERROR_MODEL["theta"]
    f = ramp_factor(problem) if fast_start else 1.0
    return [(f * c, p) for c, p in [laws["upwind"]] + ([laws[scheme]] if scheme != "upwind"
                                                        else [])]


def theta_error(problem, ring_in_arc: float, fast_start=True) -> float:
    """e_θ (fraction) of the largest ring across the resting contact arc [rad]; 0 if smooth.
    ``fast_start=False``: without the :func:`ramp_factor` (the coarse-grid warning's law)."""
    arc = resting_contact_arc(problem)
    if arc is None:
        return 0.0
    return min(c * (ring_in_arc / arc) ** p for c, p in _theta_laws(problem, fast_start))


def theta_ring_for(problem, target: float, fast_start=True) -> float:
    """The largest ring [rad] across the resting contact arc with e_θ ≤ ``target``."""
    arc = resting_contact_arc(problem)
    return arc * max((target / c) ** (1 / p) for c, p in _theta_laws(problem, fast_start))


def theta_window(problem) -> tuple[float, float]:
    """(centre, half-width) [rad] of the arc the thinnest gap sweeps from rest to lift-off:
    from the resting contact arc's leading edge, −arc/2, to the larger of +arc/2 and the
    short-bearing attitude angle ψ at the eccentricity where h_min = LIFT_OFF_FILM·σ (Ocvirk,
    tan ψ = π√(1−ε²)/(4ε); the rig: ψ = 15.7°, where its start-up's minimum gap was seen to
    reach 16° before lift-off, docs/convergence.md)."""
    arc = resting_contact_arc(problem)
    c = problem.bearing.radial_clearance
    eps = max(0.0, 1.0 - LIFT_OFF_FILM * problem.surfaces.combined_rms_roughness / c)
    psi = math.atan2(math.pi * math.sqrt(1 - eps ** 2), 4 * eps)
    lo, hi = -0.5 * arc, max(0.5 * arc, psi)
    return 0.5 * (lo + hi), 0.5 * (hi - lo)


def predicted_errors(problem, ring_in_arc: float, edge_row: float,
                     largest_row: float | None = None, fast_start=True) -> tuple[float, float]:
    """(e_θ, e_y): the error model's fractions for the largest ring across the resting contact
    arc [rad], the edge row [m] and, if given, the largest row [m] (module docstring; without
    it e_y is the edge term alone, as the coarse-grid warning uses it); e_θ = 0 for smooth
    surfaces."""
    e_y = _edge_coefficient(problem) * (edge_row / axial_scale(problem)) ** ERROR_MODEL["q"]
    if largest_row is not None:
        e_y += _middle_coefficient(problem) * (largest_row / problem.bearing.width) ** 2
    return theta_error(problem, ring_in_arc, fast_start), e_y


def _fitted_sommerfeld(problem) -> float:
    """S as the axial laws take it: no lower than the fitted range's S_min."""
    return max(sommerfeld(problem), ERROR_MODEL["S_min"])


def _edge_coefficient(problem) -> float:
    """C_y·S^(−b) of the edge term."""
    return ERROR_MODEL["C_y"] * _fitted_sommerfeld(problem) ** -ERROR_MODEL["b"]


def _middle_coefficient(problem) -> float:
    """C_m·max(1, sqrt(S_m/S)) of the middle term (a heavy, thin-oil bearing's film profile
    across the width errs more on the same rows)."""
    m = ERROR_MODEL
    return m["C_m"] * max(1.0, math.sqrt(m["S_m"] / _fitted_sommerfeld(problem)))


def largest_row_for(problem) -> float:
    """The largest row [m] whose middle term C_m·(Δy/B)² is TARGET_Y_MIDDLE (B/7.9 for
    S ≥ S_m, B/13.7 at S_min)."""
    return problem.bearing.width * math.sqrt(TARGET_Y_MIDDLE / _middle_coefficient(problem))


# ----------------------------------------------------------------------------------------------
# the automatic grid
# ----------------------------------------------------------------------------------------------
_AUTO_GRIDS: dict = {}  # the bearing (every field but name and grid) -> its automatic Grid
_AUTO_GRIDS_KEPT = 32


def auto_grid(problem):
    """The :class:`jbopt.problem.Grid` chosen from the bearing's physics (module docstring):
    graded in θ over the resting contact arc, graded in y towards the edges, the supply
    features' edges on cell edges. Deterministic, and remembered per bearing (it takes
    0.1-0.3 s, and a study or a convergence ladder asks for it once per case and grid)."""
    key = tuple(getattr(problem, f.name) for f in dataclasses.fields(problem)
                if f.name not in ("name", "grid"))
    try:
        grid = _AUTO_GRIDS.pop(key)
    except TypeError:  # a field that cannot be hashed: chosen afresh every time
        return _choose_grid(problem)
    except KeyError:
        grid = _choose_grid(problem)
    _AUTO_GRIDS[key] = grid  # the newest last; the oldest dropped beyond _AUTO_GRIDS_KEPT
    while len(_AUTO_GRIDS) > _AUTO_GRIDS_KEPT:
        del _AUTO_GRIDS[next(iter(_AUTO_GRIDS))]
    return grid


def _choose_grid(problem):
    """:func:`auto_grid`, computed."""
    from jbopt.elastic_models import ComplianceFile, Ring
    from jbopt.grid import GRID_LIMITS
    from jbopt.problem_grid import MAX_SIZE_RATIO, Grid, GridRefine, GridRefineAxial
    from jbopt.schema import ProblemError

    if isinstance(problem.elasticity, ComplianceFile):
        raise ProblemError("grid", None, "required with elasticity.model = \"file\": a "
                           "compliance file fits one grid only, so the grid cannot be chosen "
                           "automatically; give [grid] circumferential and axial", missing=True)
    m = ERROR_MODEL
    B = problem.bearing.width
    arc = resting_contact_arc(problem)
    eps, psi = _short_bearing(problem)
    if arc is not None:
        fine = theta_ring_for(problem, TARGET_THETA)
        centre, window = theta_window(problem)
    else:  # smooth: the hydrodynamic zone where h <= 2 h_min, around the minimum film
        zone = math.acos(max(-1.0, (2 * eps - 1) / eps))
        fine, window, centre = 2 * zone / 12, max(zone, SMOOTH_WINDOW), psi
    coarsest = COARSEST_RING / (ramp_factor(problem) if arc is not None else 1.0)
    fine = min(fine, coarsest)
    lo, hi = GRID_LIMITS["circumferential"]
    middle = min(largest_row_for(problem), _tilt_row(problem))
    edge = axial_scale(problem) * (TARGET_Y_EDGE / _edge_coefficient(problem)) ** (1 / m["q"])
    edge = min(edge, middle)
    if isinstance(problem.elasticity, Ring):  # equal rings and rows (Fourier modes)
        return _uniform_grid(problem, 4 * math.ceil(2 * math.pi / fine / 4),
                             max(4, math.ceil(B / edge)))
    ratio = min(MAX_SIZE_RATIO, max(1.0, coarsest / fine))
    nc = min(hi, max(lo, _ring_count(fine, centre, window, ratio)))
    refine = GridRefine(half_width=window, size_ratio=ratio, centre=centre,
                        growth=RING_GROWTH) if ratio > 1.0 else None
    row_ratio = min(MAX_SIZE_RATIO, max(1.0, middle / edge))
    na = _row_count(B, edge, row_ratio)
    axial = GridRefineAxial(size_ratio=row_ratio, growth=ROW_GROWTH) if row_ratio > 1.0 else None
    grid = Grid(nc, na, refine, axial, align_supply=bool(problem.bearing.supply))
    return _after_alignment(problem, grid, arc, fine, edge, middle)


def _after_alignment(problem, grid, arc, fine, edge, middle):
    """``grid`` with rows (then rings) added until, after the supply alignment has moved its
    edges, the edge rows are at most ``edge``, every row at most ``middle`` and the rings
    across the contact arc at most ``fine`` (an alignment may widen the cell next to a feature
    edge by up to half a cell)."""
    from jbopt.grid import GRID_LIMITS, FilmGrid

    tol = 1 + 1e-9
    for _ in range(64):
        g = FilmGrid.from_problem(problem, grid)
        rows_ok = (max(g.row_dy[0], g.row_dy[-1]) <= edge * tol
                   and g.row_dy.max() <= middle * tol)
        rings_ok = arc is None or _largest_ring_in_arc(g.ring_edges, arc) <= fine * tol
        if rows_ok and rings_ok:
            break
        nc = grid.circumferential + (0 if rings_ok else 4)
        na = grid.axial + (0 if rows_ok else 1)
        if nc > GRID_LIMITS["circumferential"][1] or na > GRID_LIMITS["axial"][1]:
            break
        grid = dataclasses.replace(grid, circumferential=nc, axial=na)
    return grid


def _uniform_grid(problem, nc, na):
    """The first uniform grid from (nc, na) up, in steps of 4 rings and 1 row, on which every
    supply feature has its true area (uniform cells cannot be aligned); (nc, na) if none up
    to twice the counts is."""
    from jbopt.grid import GRID_LIMITS, FilmGrid
    from jbopt.problem_grid import Grid

    hi_c, hi_a = GRID_LIMITS["circumferential"][1], GRID_LIMITS["axial"][1]
    nc, na = min(hi_c, max(8, nc)), min(hi_a, na)
    for a in range(na, min(hi_a, 2 * na) + 1):
        for c in range(nc, min(hi_c, 2 * nc) + 1, 4):
            g = Grid(c, a)
            if not supply_mismatches(problem, FilmGrid.from_problem(problem, g)):
                return g
    return Grid(nc, na)


def _ring_count(fine, centre, window, ratio) -> int:
    """Rings of jbopt.grid.graded_edges whose finest ring is at most ``fine`` (a multiple of
    4: the model's ring sums come in groups of four)."""
    from jbopt.grid import graded_edges

    n = 4 * math.ceil(2 * math.pi / (ratio * fine) / 4)
    if ratio <= 1.0:
        return n

    def fits(k):
        e = graded_edges(4 * k, centre, window, ratio, RING_GROWTH)
        return np.diff(e).min() <= fine * (1 + 1e-9)

    lo, hi = n // 4 - 1, 512  # the finest ring shrinks as rings are added: bisect on n/4
    if not fits(hi):
        return 2048
    while hi - lo > 1:
        mid = (lo + hi) // 2
        lo, hi = (lo, mid) if fits(mid) else (mid, hi)
    return 4 * hi


def _row_count(width, edge, ratio) -> int:
    """Rows of jbopt.grid.graded_rows whose edge rows are at most ``edge`` [m] (at least 4)."""
    from jbopt.grid import graded_rows

    for n in range(4, 2049):
        if np.diff(graded_rows(n, width, ratio, ROW_GROWTH))[0] <= edge * (1 + 1e-9):
            return n
    return 2048


# ----------------------------------------------------------------------------------------------
# resolving grid= arguments (the one place)
# ----------------------------------------------------------------------------------------------
def resolve_grid(problem, grid=None):
    """The :class:`jbopt.problem.Grid` a ``grid=`` argument means on ``problem``:

    * None: the problem's own (``problem.grid``; automatic if the problem has no [grid] or
      ``auto = true``);
    * "auto": :func:`auto_grid` (the problem's own grid is ignored);
    * a Grid: itself (``Grid(auto=True)``: the automatic one);
    * (Nc, Na) or "NcxNa": a **uniform** grid of that size, the problem's gradings replaced (as
      ``--grid`` and every ``grid=`` always did; to keep them pass
      ``problem.grid.refined(theta, y)`` or a Grid)."""
    from jbopt.grid import parse_grid
    from jbopt.problem_grid import Grid

    if grid is None:
        return problem.grid
    if isinstance(grid, Grid):
        return dataclasses.replace(auto_grid(problem), auto=True) if grid.auto else grid
    if isinstance(grid, str):
        if grid.strip().lower() == "auto":
            return auto_grid(problem)
        nc, na = parse_grid(grid)
        return Grid(nc, na)
    try:
        nc, na = grid
    except (TypeError, ValueError):
        raise TypeError(f"grid = {grid!r}: expected None, 'auto', a jbopt.Grid or "
                        "(circumferential, axial)") from None
    return Grid(nc, na)


def fixed_grid(problem, grid=None, sizing=None):
    """``problem`` on the resolved ``grid``, written out (``auto`` false): problems derived from
    it (another cycle, another drive) keep its cells instead of re-choosing an automatic grid,
    so a run's cases compare. An automatic grid is chosen for ``sizing`` (default ``problem``),
    e.g. the problem with the fastest start of the run (jbopt.life, jbopt.fronts)."""
    spec = resolve_grid(problem if sizing is None else sizing, grid)
    return problem.with_grid(dataclasses.replace(spec, auto=False))


def on_grid(problem, grid=None):
    """``problem`` with ``problem.grid`` the resolved ``grid`` (the same object if unchanged)."""
    spec = resolve_grid(problem, grid)
    return problem if spec == problem.grid else problem.with_grid(spec)


# ----------------------------------------------------------------------------------------------
# supply features at their true size
# ----------------------------------------------------------------------------------------------
def supply_mismatches(problem, film_grid=None) -> list[tuple[int, float, str]]:
    """(index, area ratio, sentence) of every supply feature the grid represents at an area
    more than :data:`FEATURE_TOL` off its true one (a groove's rectangle, a hole's ellipse
    π/4·a·b); ``film_grid`` default the problem's (jbopt.grid.FilmGrid)."""
    from jbopt.grid import FilmGrid, supply_owner

    g = FilmGrid.from_problem(problem) if film_grid is None else film_grid
    owner = supply_owner(problem.bearing.supply, g.theta, g.y, g.radius, g.aligned_supply)
    area = g.field(g.cell_areas)
    dx, dy = g.radius * g.ring_dtheta, g.row_dy
    out = []
    for k, f in enumerate(problem.bearing.supply):
        true = f.circumferential_size * f.axial_size * (math.pi / 4 if f.kind == "hole" else 1)
        cells = owner == k
        got = float(area[cells].sum())
        ratio = got / true
        if abs(ratio - 1.0) <= FEATURE_TOL:
            continue
        rings, rows = np.flatnonzero(cells.any(axis=1)), np.flatnonzero(cells.any(axis=0))
        out.append((k, ratio, (
            f"supply {f.kind} bearing.supply[{k}] ({f.circumferential_size * 1e3:.3g} mm x "
            f"{f.axial_size * 1e3:.3g} mm, {true * 1e6:.3g} mm^2) covers {rings.size} ring(s) "
            f"of {dx[rings].sum() * 1e3:.3g} mm and {rows.size} row(s) of "
            f"{dy[rows].sum() * 1e3:.3g} mm = {got * 1e6:.3g} mm^2 ({100 * (ratio - 1):+.0f} "
            f"%) on grid {g.circumferential}x{g.axial}")))
    return out


def check_supply(problem) -> None:
    """The strict check, for callers who want it (not called by the API: the suite and users
    run the smallest grids on purpose, where a narrow feature is many times its area): refuse
    (ProblemError) a grid that represents a supply feature at more than
    :data:`FEATURE_REFUSE` times (or less than its inverse) its true area. Any mismatch beyond
    :data:`FEATURE_TOL` is part of :func:`jbopt.grid_warning`, so of every GridWarning."""
    from jbopt.schema import ProblemError

    for k, ratio, text in supply_mismatches(problem):
        if ratio > FEATURE_REFUSE or ratio < 1 / FEATURE_REFUSE:
            raise ProblemError(f"bearing.supply[{k}]", ratio, text + f": more than "
                               f"{FEATURE_REFUSE:g} times off; refine the grid or use the "
                               "automatic grid (grid='auto'), which aligns the cells to it")


# ----------------------------------------------------------------------------------------------
# the API entry points
# ----------------------------------------------------------------------------------------------
_DEPTH = contextvars.ContextVar("jbopt_grid_call_depth", default=0)


def grid_call(func=None, *, warn=True):
    """Decorator of an API function ``func(problem, ..., grid=None, ..., model=None)``: the
    ``grid`` argument resolved (:func:`on_grid`) into ``problem`` (``grid`` is then None); on
    the outermost such call only, :func:`jbopt.grid_warning` (coarse rings or rows, supply
    features off their area) is raised as one :class:`GridWarning` pointing at the caller's
    line. A given ``model`` (its own grid) skips
    all of it. ``@grid_call(warn=False)``: no warning (a call that reports no start-up wear
    or lift-off, e.g. a steady state: the warning's criterion is not about what it reports)."""
    if func is None:
        return functools.partial(grid_call, warn=warn)
    names = list(inspect.signature(func).parameters)
    at = {n: names.index(n) for n in ("problem", "grid", "model") if n in names}

    def get(args, kwargs, name):
        i = at.get(name)
        if i is None:
            return None
        return args[i] if i < len(args) else kwargs.get(name)

    def put(args, kwargs, name, value):
        i = at[name]
        if i < len(args):
            args[i] = value
        else:
            kwargs[name] = value

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        problem = get(args, kwargs, "problem")
        if get(args, kwargs, "model") is not None or problem is None:
            return func(*args, **kwargs)
        args = list(args)
        problem = on_grid(problem, get(args, kwargs, "grid"))
        put(args, kwargs, "problem", problem)
        if "grid" in at:
            put(args, kwargs, "grid", None)
        outer = _DEPTH.get() == 0
        if outer and warn:
            msg = grid_warning(problem)
            if msg is not None:
                warnings.warn(msg, GridWarning, stacklevel=2)
        token = _DEPTH.set(_DEPTH.get() + 1)
        try:
            return func(*args, **kwargs)
        finally:
            _DEPTH.reset(token)

    return wrapper


# ----------------------------------------------------------------------------------------------
# the coarse-grid warning (re-exported by jbopt.convergence)
# ----------------------------------------------------------------------------------------------
#: the resting contact arc is where the asperity pressure at rest exceeds this share of its peak
CONTACT_ARC_LEVEL = 0.01
#: circumferential cells the resting contact arc needs (calibrated on testrig.toml, see
#: docs/convergence.md: 2.2 cells (32x8) is 3-27 % off, 4.3 cells (64x16) within ~1.5 %)
MIN_CELLS_PER_CONTACT_ARC = 4.0


def resting_contact_arc(problem) -> float | None:
    """Angle (rad) of the arc where the asperity pressure of the shaft at rest exceeds
    :data:`CONTACT_ARC_LEVEL` of its peak; None for smooth surfaces (no contact).

    A line contact of rigid surfaces (axially uniform gap h = c(1 − e cos θ), the load carried
    by the asperities alone, as in the rest equilibrium's first guess): cheap, no model. An
    elastic shell spreads the contact, so the rigid arc is the stricter of the two."""
    from jbopt.laws import contact as gt

    sigma = problem.surfaces.combined_rms_roughness
    if sigma == 0.0:
        return None
    c, R, B = (problem.bearing.radial_clearance, problem.bearing.radius, problem.bearing.width)
    kE = problem.contact.elastic_factor * problem.contact.composite_modulus
    cut = gt.GT_CUTOFF * sigma / c

    def support(e):  # half-angle beyond which h/σ ≥ GT_CUTOFF (no asperity contact)
        return math.acos(min(1.0, max(-1.0, (1 - cut) / e)))

    def excess(e):
        th = np.linspace(-support(e), support(e), 4001)
        pa = kE * np.asarray(gt.greenwood_tripp_f52((c / sigma) * (1 - e * np.cos(th))))
        return R * B * np.trapezoid(pa * np.cos(th), th) - problem.shaft.load

    hi = 1.0 + 10 * sigma / c
    while excess(hi) < 0:
        hi += 10 * sigma / c
    e = brentq(excess, 1.0 - cut + 1e-12, hi, xtol=1e-14)
    lam0 = (c / sigma) * (1 - e)
    level = CONTACT_ARC_LEVEL * float(gt.greenwood_tripp_f52(lam0))
    lam = brentq(lambda x: float(gt.greenwood_tripp_f52(x)) - level, lam0, gt.GT_CUTOFF,
                 xtol=1e-13)
    return 2 * math.acos(min(1.0, (1 - lam * sigma / c) / e))


def grid_warning(problem, grid=None) -> str | None:
    """One line if ``grid`` — None (the problem's own), (Nc, Na) (uniform, as every ``grid=``
    override), a :class:`jbopt.problem.Grid` or "auto" — is much coarser than converged for
    start-up wear and lift-off speed; else None. Both directions
    (jbopt.autogrid.predicted_errors): the largest ring across the resting contact arc, and the
    edge rows against the axial pressure gradient, each with the bearing's Sommerfeld number
    (a predicted error above jbopt.autogrid.WARN_THETA in θ, the former criterion of
    :data:`MIN_CELLS_PER_CONTACT_ARC` rings across the arc on the upwind scheme, without the
    ramp factor, and above
    jbopt.autogrid.WARN_ERROR in y); and
    every supply feature the grid represents at an area more than jbopt.autogrid.FEATURE_TOL
    off its own (jbopt.autogrid.supply_mismatches)."""
    from jbopt.grid import FilmGrid

    spec = resolve_grid(problem, grid)
    nc, na = spec.circumferential, spec.axial
    arc = resting_contact_arc(problem)
    g = FilmGrid.from_problem(problem, spec)
    local = _largest_ring_in_arc(g.ring_edges, arc) if arc is not None else 0.0
    edge = float(min(g.row_dy[0], g.row_dy[-1]))
    # θ: the former criterion, without the ramp factor (what "much coarser" was measured on)
    e_t, e_y = predicted_errors(problem, local, edge, fast_start=False)
    why = []
    if e_t > WARN_THETA:
        cells = arc / local
        need = theta_ring_for(problem, WARN_THETA, fast_start=False)
        fix = (f">= {math.ceil(2 * math.pi / need)} cells around" if g.uniform_rings else
               f"rings <= {math.degrees(need):.2g} deg there, now {math.degrees(local):.2g} deg")
        why.append(f"{cells:.1f} circumferential cells across the resting contact arc "
                   f"(±{math.degrees(arc) / 2:.1f} deg), converged needs more ({fix})")
    if e_y > WARN_ERROR:
        rows = edge * (WARN_ERROR / e_y) ** (1 / 1.6)
        why.append(f"edge rows of {edge * 1e3:.3g} mm against the axial pressure gradient "
                   f"(about {100 * e_y:.0f} % off), converged needs <= {rows * 1e3:.2g} mm "
                   f"(>= {math.ceil(problem.bearing.width / rows)} uniform rows, or "
                   "[grid.refine_axial])")
    supply = [text for _, _, text in supply_mismatches(problem, g)]
    if not why and not supply:
        return None
    head = (f"warning: grid {nc}x{na} is coarse for start-up wear and lift-off: "
            + "; ".join(why) if why else
            f"warning: grid {nc}x{na} represents the supply at another size than the problem's")
    return head + "".join(f"; {t}" for t in supply) + (
        " (grid='auto' chooses one; docs/convergence.md)")


def _largest_ring_in_arc(edges, arc) -> float:
    """Largest Δθ [rad] of the rings (edges from 0 to 2π) overlapping the resting contact arc
    (centred on the load line, θ = 0)."""
    edges = np.asarray(edges, float)
    lo = np.angle(np.exp(1j * edges[:-1]))  # ring starts and ends, signed from the load line
    hi = lo + np.diff(edges)
    overlap = (hi > -0.5 * arc) & (lo < 0.5 * arc)
    return float(np.diff(edges)[overlap].max())


def warn_grid(problem, grid=None, prog="jbopt", file=None) -> str | None:
    """Print :func:`grid_warning` (if any) as one line on stderr, prefixed by ``prog``: the
    command line's form of the warning. The API calls that follow would raise the same as a
    jbopt.GridWarning; the command line has said it once, so they are silenced (a filter of
    this process: the command line runs one command per process)."""
    msg = grid_warning(problem, grid)
    if msg is not None:
        print(f"{prog}: {msg}", file=sys.stderr if file is None else file)
    warnings.filterwarnings("ignore", category=GridWarning)
    return msg
