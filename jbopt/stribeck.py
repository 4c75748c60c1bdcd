"""The Stribeck regime map of a bearing and its quasi-static lift-off (docs/optimise.md).

:func:`stribeck` solves steady states (jbopt.steady: the same equations IDAS integrates, at
constant speed and load) over a range of speeds, each from the solution at the previous speed
(continuation), and returns a :class:`StribeckCurve`: against the Hersey number the friction
coefficient, the asperity load share, the minimum film thickness and the film parameter.

Conventions and units (SI inside):

* Hersey number ηN/P [-]: η the low-shear, ambient-pressure dynamic viscosity at the problem's
  lubricant temperature [Pa s] (``Lubricant.dynamic_viscosity``), N the shaft speed in
  revolutions per second [1/s] (N = ω/2π), P = W/(D·B) the specific load [Pa].
* friction coefficient μ = M_f/(W·R) (hydrodynamic shear plus asperity friction, on the shaft);
  asperity load share |F_asperity|/(|F_asperity| + |F_film|); film parameter λ = h_min/σ with
  σ the combined RMS roughness of shaft and shell.
* **quasi-static lift-off**: the speed where the steady asperity load share falls below
  ``threshold`` (default 1 %, :data:`jbopt.results.LIFT_OFF_SHARE`: the same criterion as the
  cycle summary's ``lift_off_speed``, so the two lift-offs compare like with like; at 1 % the
  asperities carry a hundredth of the load and, on the test rig, the friction is within a few
  per cent of its hydrodynamic value), found by Brent's method on ln ω between the two swept
  speeds that bracket it. Also the speed where λ = 3 (the classical full-film criterion).
* **dynamic lift-off**: the start-up of the problem's own cycle (one simulate_cycle); the
  verdict compares the two (:data:`LEVER_RATIO`, :meth:`StribeckCurve.verdict`).
"""
from __future__ import annotations

import csv
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from jbopt.autogrid import grid_call
from jbopt.results import LIFT_OFF_SHARE
from jbopt.roots import brentq  # not scipy.optimize's: 0.2-0.5 s of import (jbopt/roots.py)

__all__ = ["StribeckCurve", "stribeck", "hersey_number", "lift_off_rotation", "LEVER_RATIO",
           "FULL_FILM_LAMBDA"]

#: the ramp is a lever on the start-up wear when the dynamic lift-off is at most this many times
#: the quasi-static one: then the shaft rotates at most LEVER_RATIO² times the angle the steady
#: states need before the film carries the load, i.e. a quarter or more of the mixed phase is
#: the quasi-static one a faster ramp shortens. Above it the lift-off is squeeze-limited (a
#: nearly fixed rotation after which the film has grown), and a faster ramp only moves it up.
LEVER_RATIO = 2.0
#: film parameter λ = h_min/σ of full-film lubrication (the classical criterion)
FULL_FILM_LAMBDA = 3.0
CSV_COLUMNS = ("hersey_number", "friction_coefficient", "asperity_load_share", "speed_rpm",
               "min_film_thickness", "film_parameter", "speed", "eccentricity_ratio",
               "friction_torque", "newton_iterations")
CSV_UNITS = ("-", "-", "-", "rpm", "m", "-", "rad/s", "-", "N m", "-")
RPM = 30.0 / math.pi  # rpm per rad/s


def hersey_number(problem, omega):
    """ηN/P [-] of ``problem`` at ω [rad/s], a float or an array like ω (module docstring: η at
    the lubricant temperature, N in rev/s, P = W/(D·B))."""
    b = problem.bearing
    P = problem.shaft.load / (b.diameter * b.width)
    x = problem.lubricant.dynamic_viscosity() * (np.asarray(omega, float) / (2 * np.pi)) / P
    return float(x) if x.ndim == 0 else x


@dataclass(frozen=True)
class StribeckCurve:
    """Steady states over speed (SI arrays) and the two lift-offs; ``str()`` prints the verdict.

    ``quasi_static_lift_off`` and ``full_film_speed`` [rad/s] are None when the swept range
    does not bracket them (``lift_off_note`` says why); the ``dynamic_*`` entries are None when
    no cycle was simulated (``dynamic=False``) or the shaft never lifted off in it.
    """

    problem_name: str
    speed: np.ndarray  # rad/s
    hersey_number: np.ndarray
    friction_coefficient: np.ndarray
    asperity_load_share: np.ndarray
    min_film_thickness: np.ndarray  # m
    film_parameter: np.ndarray
    eccentricity_ratio: np.ndarray
    friction_torque: np.ndarray  # N m
    newton_iterations: np.ndarray
    viscosity: float  # Pa s
    specific_load: float  # Pa
    sigma: float  # m
    threshold: float
    quasi_static_lift_off: float | None  # rad/s
    full_film_speed: float | None  # rad/s, λ = 3
    lift_off_note: str = ""
    dynamic_lift_off: float | None = None  # rad/s, the cycle's lift_off_speed
    lift_off_acceleration: float | None = None  # rad/s², of the cycle at its lift-off
    lift_off_rotation: float | None = None  # rad, ∫ω dt from rest to the dynamic lift-off
    grid: tuple = ()
    cpu_time: float = 0.0  # s, steady states and lift-off root finding
    cycle_cpu_time: float | None = None  # s, the cycle
    extra: dict = field(default_factory=dict)

    full_film_lambda = FULL_FILM_LAMBDA  # λ of the full-film speed (the plot draws it)

    # -- the verdict --------------------------------------------------------------------------
    @property
    def lift_off_ratio(self) -> float | None:
        """dynamic / quasi-static lift-off speed."""
        if self.dynamic_lift_off is None or not self.quasi_static_lift_off:
            return None
        return self.dynamic_lift_off / self.quasi_static_lift_off

    @property
    def squeeze_limited_lift_off(self) -> float | None:
        """sqrt(2·a·φ_lift) [rad/s]: the lift-off after the fixed rotation φ_lift at the
        acceleration a the cycle has at lift-off (equal to the dynamic lift-off for a constant
        acceleration; for another ramp it predicts where a squeeze-limited lift-off moves)."""
        a, phi = self.lift_off_acceleration, self.lift_off_rotation
        if a is None or phi is None or a <= 0:
            return None
        return math.sqrt(2 * a * phi)

    def verdict(self) -> str:
        """Is the start-up ramp a lever on this bearing's start-up wear, and why (one line)."""
        r = self.lift_off_ratio
        if r is None:
            return "ramp as a lever: undecided (" + (
                "no quasi-static lift-off in the swept range" if not self.quasi_static_lift_off
                else "no dynamic lift-off: the cycle was not simulated or never lifted off") + ")"
        if r > LEVER_RATIO:
            return (f"ramp is NOT a lever: the dynamic lift-off is {r:.3g} x the quasi-static one "
                    f"(criterion: > {LEVER_RATIO:g} x). Lift-off is squeeze-limited: the shaft "
                    f"lifts off after a nearly fixed rotation (here {self.lift_off_rotation:.3g}"
                    f" rad), so a faster ramp only moves it to a higher speed, "
                    f"sqrt(2 a phi_lift)")
        return (f"ramp IS a lever: the dynamic lift-off is {r:.3g} x the quasi-static one "
                f"(criterion: <= {LEVER_RATIO:g} x). The mixed phase is quasi-static, and a "
                "faster ramp shortens it")

    def __str__(self) -> str:
        def rpm(w):
            return "n/a" if w is None else f"{w * RPM:.4g} rpm"

        lines = [
            f"Stribeck curve of '{self.problem_name}' on {self.grid[0]}x{self.grid[1]} cells: "
            f"{len(self.speed)} steady states, {self.speed[0] * RPM:.4g} .. "
            f"{self.speed[-1] * RPM:.4g} rpm, Hersey number eta*N/P = "
            f"{self.hersey_number[0]:.3g} .. {self.hersey_number[-1]:.3g} (eta = "
            f"{self.viscosity * 1e3:.4g} mPa s, P = {self.specific_load / 1e6:.4g} MPa), "
            f"{self.cpu_time:.3g} s CPU",
            f"  friction coefficient {self.friction_coefficient.min():.3g} .. "
            f"{self.friction_coefficient.max():.3g}; lowest at "
            f"{self.speed[int(np.argmin(self.friction_coefficient))] * RPM:.4g} rpm",
            f"quasi-static lift-off: {rpm(self.quasi_static_lift_off)} (steady asperity load "
            f"share < {self.threshold:g}){' ' + self.lift_off_note if self.lift_off_note else ''}",
            f"  full film (lambda = h_min/sigma = {FULL_FILM_LAMBDA:g}): "
            f"{rpm(self.full_film_speed)}",
        ]
        if self.dynamic_lift_off is not None and self.squeeze_limited_lift_off is not None:
            lines.append(
                f"dynamic lift-off (the cycle's start-up): {rpm(self.dynamic_lift_off)} after "
                f"{self.lift_off_rotation:.3g} rad at {self.lift_off_acceleration:.4g} rad/s^2; "
                f"squeeze-limited estimate sqrt(2 a phi_lift) = "
                f"{rpm(self.squeeze_limited_lift_off)} (twice the acceleration: "
                f"{rpm(math.sqrt(2.0) * self.squeeze_limited_lift_off)} if squeeze-limited, "
                f"not below the quasi-static {rpm(self.quasi_static_lift_off)})")
        lines.append(self.verdict())
        return "\n".join(lines)

    __repr__ = __str__

    # -- files ---------------------------------------------------------------------------------
    def rows(self) -> list[dict]:
        """One dict per speed with the :data:`CSV_COLUMNS`."""
        cols = dict(hersey_number=self.hersey_number,
                    friction_coefficient=self.friction_coefficient,
                    asperity_load_share=self.asperity_load_share, speed_rpm=self.speed * RPM,
                    min_film_thickness=self.min_film_thickness,
                    film_parameter=self.film_parameter, speed=self.speed,
                    eccentricity_ratio=self.eccentricity_ratio,
                    friction_torque=self.friction_torque,
                    newton_iterations=self.newton_iterations)
        return [{k: cols[k][i] for k in CSV_COLUMNS} for i in range(len(self.speed))]

    def save(self, out, plots=True) -> dict:
        """Write ``stribeck.csv`` (the :data:`CSV_COLUMNS`, a second header line of units),
        ``stribeck.txt`` (``str(self)``) and, with ``plots``, ``stribeck.png`` into directory
        ``out``; returns {name: path}."""
        from jbopt.io import _csv_cell, atomic_write

        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        paths = {}

        def write_csv(tmp):
            with open(tmp, "w", newline="", encoding="utf-8") as f:
                w = csv.writer(f)
                w.writerow(CSV_COLUMNS)
                w.writerow(CSV_UNITS)
                for row in self.rows():
                    w.writerow([_csv_cell(row[k]) for k in CSV_COLUMNS])

        paths["csv"] = atomic_write(out / "stribeck.csv", write_csv)
        paths["txt"] = atomic_write(out / "stribeck.txt", lambda tmp: Path(tmp).write_text(
            str(self) + "\n", encoding="utf-8"))
        if plots:
            from jbopt.plots.stribeck import plot_stribeck

            plot_stribeck(self, out / "stribeck.png")
            paths["png"] = out / "stribeck.png"
        return paths


# ----------------------------------------------------------------------------------------------
class _Sweep:
    """Steady states of one model, each Newton solve started from the nearest solved speed."""

    def __init__(self, model, sigma):
        self.model, self.sigma = model, sigma
        self.solved = {}  # ω → (u, SteadyState)

    def at(self, omega):
        from jbopt.newton import NewtonError
        from jbopt.results import SteadyState
        from jbopt.steady import model_state_from_steady, solve_steady

        m = self.model
        near = min(self.solved, key=lambda w: abs(math.log(w / omega)), default=None)
        guess = None if near is None else self.solved[near][0]
        t0 = time.process_time()
        try:
            u, iters = solve_steady(m, omega, guess=guess)
        except NewtonError as err:  # say at which speed, from which start, and keep the cause
            start = "cold" if near is None else f"from the state at {near * RPM:.4g} rpm"
            raise NewtonError(f"steady state at {omega * RPM:.4g} rpm ({start}): {err}",
                              err.last) from err
        x = model_state_from_steady(m, u, omega)
        z = m.layout.unpack_equilibrium(u)[2]
        s = SteadyState.from_state(m, x, z, m.parameters(), omega, newton_iterations=iters,
                                   cpu_time=time.process_time() - t0)
        self.solved[omega] = (u, s)
        return s

    def crossing(self, w_lo, w_hi, fun, level):
        """ω in [w_lo, w_hi] where fun(state) = level, by brentq on ln ω (ln of the quantity,
        both decade-spanning), to 1e-4 in ln ω."""
        g = lambda lw: math.log(max(fun(self.at(math.exp(lw))), 1e-300)) - math.log(level)  # noqa: E731
        return math.exp(brentq(g, math.log(w_lo), math.log(w_hi), xtol=1e-4))


def _bracketed(speeds, values, level, falling):
    """Index i with values[i] on one side of ``level`` and values[i + 1] on the other (the first
    such pair), or None."""
    v = np.asarray(values)
    above = v >= level if falling else v <= level
    for i in range(len(v) - 1):
        if above[i] and not above[i + 1]:
            return i
    return None


def lift_off_rotation(result):
    """(lift-off speed [rad/s], acceleration at lift-off [rad/s²], rotation from rest to
    lift-off [rad]) of a start-up (a CycleResult), or (None, None, None) if it never lifts off.
    Lift-off is the summary's (asperity load share < 1 %); the rotation is ∫ω dt on the samples
    (trapezoidal) up to the interpolated lift-off instant."""
    s = result.summary
    if not s["lifted_off"]:
        return None, None, None
    up = np.flatnonzero(result.phase == "start-up")
    below = np.flatnonzero(result.asperity_load_share[up] < LIFT_OFF_SHARE)
    i = int(up[below[0]]) if below.size else int(up[-1])
    w, t = result.speed_rpm / RPM, result.t
    w_lift = s["lift_off_speed"] / RPM
    phi = float(np.trapezoid(w[:i], t[:i])) if i > 1 else 0.0
    if i > 0 and w[i] > w[i - 1]:
        frac = (w_lift - w[i - 1]) / (w[i] - w[i - 1])
        phi += 0.5 * (w[i - 1] + w_lift) * frac * (t[i] - t[i - 1])
    return w_lift, float(result.acceleration[i]), phi


def _dynamic_lift_off(problem, grid, model):
    """lift_off_rotation of the problem's own cycle, and the cycle's CPU seconds."""
    from jbopt.cycle import simulate_cycle

    res = simulate_cycle(problem, grid, model=model)
    return (*lift_off_rotation(res), res.summary["cpu_time"])


@grid_call(warn=False)  # a steady friction curve: the start-up-wear warning is not about it
def stribeck(problem, speeds=None, grid=None, *, n=25, threshold=LIFT_OFF_SHARE, dynamic=True,
             model=None) -> StribeckCurve:
    """The Stribeck curve of ``problem`` and its quasi-static lift-off (module docstring).

    ``speeds``: rad/s (an array), or strings with units (``["10 rpm", "3000 rpm"]``); default
    ``n`` log-spaced speeds from 1/1000 of the cycle's top speed (well inside the mixed regime
    on every bundled problem) to the top speed. ``grid`` (circumferential, axial) overrides the
    problem's grid. ``threshold``: the asperity load share that marks lift-off (0 < t < 1).
    ``dynamic``: also simulate the problem's cycle once for the dynamic lift-off and the
    verdict. Returns a :class:`StribeckCurve`.
    """
    from jbopt.model import BearingModel

    if not (0.0 < threshold < 1.0):
        raise ValueError(f"threshold = {threshold!r}: must be an asperity load share between 0 "
                         "and 1 (exclusive), e.g. 0.01")
    w = _speeds(problem, speeds, n)
    t0 = time.process_time()
    if model is None:
        model = BearingModel(problem, grid)
    sigma = problem.surfaces.combined_rms_roughness
    sweep = _Sweep(model, sigma)
    # from the top speed down: each state starts from the one above it, a continuation from the
    # hydrodynamic film into the mixed regime. Upwards, the first solve starts cold in the
    # contact, where Newton failed on heavy, thin-oil bearings (3 rpm: singular after 253
    # iterations on a 10 MPa, 3 mPa·s bearing); downwards each took 13-27 iterations.
    by_speed = {x: sweep.at(x) for x in sorted(w, reverse=True)}
    states = [by_speed[x] for x in w]
    share = np.array([s.asperity_load_share for s in states])
    hmin = np.array([s.min_film_thickness for s in states])
    lam = hmin / sigma if sigma > 0 else np.full_like(hmin, np.inf)
    note, w_lift, w_full = "", None, None
    i = _bracketed(w, share, threshold, falling=True)
    if i is not None:
        w_lift = sweep.crossing(w[i], w[i + 1], lambda s: s.asperity_load_share, threshold)
    elif share[0] < threshold:
        note = f"(below the swept range: the share is {share[0]:.3g} at {w[0] * RPM:.4g} rpm)"
    else:
        note = f"(above the swept range: the share is {share[-1]:.3g} at {w[-1] * RPM:.4g} rpm)"
    j = _bracketed(w, lam, FULL_FILM_LAMBDA, falling=False) if sigma > 0 else None
    if j is not None:
        w_full = sweep.crossing(w[j], w[j + 1], lambda s: s.min_film_thickness / sigma,
                                FULL_FILM_LAMBDA)
    cpu = time.process_time() - t0
    dyn = (None, None, None, None)
    if dynamic:
        dyn = _dynamic_lift_off(problem, grid, model)
    g = model.grid
    return StribeckCurve(
        problem_name=problem.name, speed=w, hersey_number=hersey_number(problem, w),
        friction_coefficient=np.array([s.friction_coefficient for s in states]),
        asperity_load_share=share, min_film_thickness=hmin, film_parameter=lam,
        eccentricity_ratio=np.array([s.eccentricity_ratio for s in states]),
        friction_torque=np.array([s.friction_torque for s in states]),
        newton_iterations=np.array([s.newton_iterations for s in states]),
        viscosity=problem.lubricant.dynamic_viscosity(),
        specific_load=problem.shaft.load / (problem.bearing.diameter * problem.bearing.width),
        sigma=sigma, threshold=threshold, quasi_static_lift_off=w_lift, full_film_speed=w_full,
        lift_off_note=note, dynamic_lift_off=dyn[0], lift_off_acceleration=dyn[1],
        lift_off_rotation=dyn[2], grid=(g.circumferential, g.axial), cpu_time=cpu,
        cycle_cpu_time=dyn[3])


def _speeds(problem, speeds, n) -> np.ndarray:
    """The swept speeds [rad/s], increasing, checked."""
    from jbopt.units import QuantityError, parse_quantity

    if speeds is None:
        if isinstance(n, bool) or not isinstance(n, int) or n < 2:
            raise ValueError(f"n = {n!r}: must be an integer >= 2 (number of speeds)")
        top = problem.cycle.top_speed
        return np.geomspace(top * 1e-3, top, n)
    out = []
    for s in speeds:
        try:
            v = parse_quantity(s, "angular_speed", "speeds") if isinstance(s, str) else float(s)
        except (QuantityError, TypeError, ValueError) as err:
            raise ValueError(f"speeds: {s!r} is not a speed ({err}); give rad/s or a string "
                             "with a unit, e.g. '300 rpm'") from None
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"speeds: {s!r} must be a positive angular speed")
        out.append(v)
    w = np.unique(np.asarray(out, float))
    if len(w) < 2:
        raise ValueError(f"speeds = {speeds!r}: at least two different speeds are needed")
    return w
