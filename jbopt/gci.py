"""Grid convergence arithmetic of one output on one ladder of grids: observed order, the order
capped by the scheme's formal order, Richardson extrapolation, the grid convergence index (GCI),
the integrator-noise flag, and the error model of a direction. No model, no simulation: numbers
in, :class:`Estimate` out (jbopt.convergence runs the studies). See docs/convergence.md.

Formal order of the discretisation (jbopt/reynolds.py, finite volumes): the pressure (Poiseuille)
fluxes are central differences, second order in θ and in y; the Couette flux U/2·Θ_up·(h + σφ_s)
takes the fill ratio Θ from the upwind cell, first order in θ wherever Θ varies (the cavitated
region and its boundaries); cell-centre contact pressures and the midpoint-rule wear integrals
are second order. Hence :data:`FORMAL_ORDER`: 1 in θ, 2 in y, 1 for a ladder refining both.

Method (Celik, Ghia, Roache, Freitas, Coleman & Raad 2008, "Procedure for estimation and
reporting of uncertainty due to discretization in CFD applications", J. Fluids Eng. 130,
078001; Roache 1994, "Perspective: a method for uniform reporting of grid refinement studies",
J. Fluids Eng. 116, 405, and Roache 1998, "Verification and Validation in Computational Science
and Engineering", Hermosa, for the GCI and its factors of safety):

* h is a relative cell size in the refined direction (only ratios matter), r = h_coarse/h_fine;
* of the last three grids (1 finest, 3 coarsest; r21 = h2/h1, r32 = h3/h2, ε21 = φ2 − φ1,
  ε32 = φ3 − φ2) the observed order p̂ solves ε32/ε21 = r21^p (r32^p − 1)/(r21^p − 1), Celik's
  p = |ln|ε32/ε21| + q(p)| / ln r21, q = ln((r21^p − 1)/(r32^p − 1)) (for a constant ratio
  p = ln(ε32/ε21)/ln r); ε32/ε21 < 0 is oscillatory convergence (Celik et al.): no order;
* the order used, p, and the factor of safety Fs: p̂ within a factor :data:`ORDER_BAND` of the
  formal order p_f is "near formal": p = min(p̂, p_f), Fs = 1.25 (Roache's value for three grids
  with the observed order near the formal one); otherwise Fs = 3 (Roache's value when it is
  not) and, as Celik et al. advise for an observed order out of range, p is capped at /
  replaced by the formal one: p = min(max(p̂, 0.5), p_f) (the bounds of Oberkampf & Roy 2010,
  "Verification and Validation in Scientific Computing", Cambridge UP, ch. 8); an oscillating
  output gets p = p_f, Fs = 3, from the change between the finest two;
* GCI = Fs·e_a/(r21^p − 1), e_a = |(φ1 − φ2)/φ1|, the relative error band of the finest value;
  Richardson φ_ext = (r21^p φ1 − φ2)/(r21^p − 1) with that p. Only a near-formal order with
  GCI ≤ :data:`CONVERGED_WITHIN` is called "converged"; an order far above the formal one is
  flagged "not in the asymptotic range" whatever its GCI;
* differences between the grids at or below the integrator's tolerance on the output
  (``noise``) are flagged "noise" and get no order;
* the error model of a direction (:func:`predicted_error`): e(h) = GCI·(h/h1)^p.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from jbopt.roots import brentq  # not scipy.optimize's: 0.2-0.5 s of import (jbopt/roots.py)

SAFETY_FACTOR = 1.25  # Roache's GCI, three or more grids, observed order near the formal one
SAFETY_FACTOR_UNCERTAIN = 3.0  # Roache's GCI when the observed order is not to be trusted
#: formal order of the scheme per refined direction (module docstring): the upwinded Couette
#: flux is first order in θ, the central pressure fluxes second order in y
FORMAL_ORDER = {"theta": 1.0, "y": 2.0, "both": 1.0}
#: an observed order outside [p_f/ORDER_BAND, ORDER_BAND·p_f] is not near the formal one
ORDER_BAND = 1.5
MIN_ORDER = 0.5  # lower bound of the order used (Oberkampf & Roy 2010, ch. 8)
CONVERGED_WITHIN = 0.1  # a GCI above 10 % is reported as "not converged", not as a band
MAX_ORDER = 20.0  # bracket of the order solve; beyond it the changes collapse, no order

@dataclass(frozen=True)
class Estimate:
    """What the last three grids of a ladder say about one output.

    behaviour: "monotone", "oscillating", "noise", "not converging", "constant",
    "indeterminate" or "missing". order: the observed order p̂ (monotone only; None when it is
    beyond :data:`MAX_ORDER`); order_used, safety_factor: the p and Fs of the GCI; error: the
    GCI, a fraction of the finest value (monotone and oscillating; the noise level's fraction for
    "noise", 0 for "constant"); extrapolated: Richardson with order_used; flags: why the order
    was not trusted ("above formal order", "below formal order", "noise", "oscillating")."""

    behaviour: str
    verdict: str
    order: float | None = None
    extrapolated: float | None = None
    error: float | None = None
    change: float | None = None  # |φ1 − φ2| / |φ1|, the relative change between the finest two
    formal_order: float | None = None
    order_used: float | None = None
    safety_factor: float | None = None
    flags: tuple = ()

    @property
    def modelled(self) -> bool:
        """True when the estimate gives an error model e(h) (see :func:`predicted_error`)."""
        return self.behaviour in ("monotone", "oscillating", "noise", "constant",
                                  "indeterminate") and self.error is not None


def _log_ratio(p, r21, r32):
    """ln of ε32/ε21 = r21^p (r32^p − 1)/(r21^p − 1) for f = f0 + C h^p (p > 0)."""
    return p * math.log(r21) + math.log(math.expm1(p * math.log(r32))) - math.log(
        math.expm1(p * math.log(r21)))


def observed_order(values, cell_sizes, *, formal_order=FORMAL_ORDER["both"],
                   noise=0.0) -> Estimate:
    """Observed and capped order, Richardson value and GCI of an output from its last three
    values (module docstring: Celik et al. 2008, Roache's GCI).

    values, cell_sizes: per grid, coarse to fine (only ratios of the cell sizes matter); a value
    may be None (missing on that grid). formal_order: the scheme's order in the refined
    direction (:data:`FORMAL_ORDER`). noise: the integrator's absolute tolerance on the output;
    differences between the grids at or below it are flagged "noise" (0: never)."""
    if len(values) != len(cell_sizes) or len(values) < 3:
        raise ValueError(f"values, cell_sizes: {len(values)} and {len(cell_sizes)} entries; "
                         "need the same number, at least 3")
    if not formal_order > 0 or not noise >= 0:
        raise ValueError(f"formal_order = {formal_order!r}, noise = {noise!r}: need > 0, >= 0")
    (f3, f2, f1), (h3, h2, h1) = values[-3:], cell_sizes[-3:]
    if not h3 > h2 > h1 > 0:
        raise ValueError(f"cell_sizes = {list(cell_sizes[-3:])}: the last three must decrease")
    pf = float(formal_order)
    if f1 is None or f2 is None or f3 is None:
        return Estimate("missing", "not available on all of the last three grids",
                        formal_order=pf)
    r21, r32 = h2 / h1, h3 / h2
    e21, e32 = f2 - f1, f3 - f2
    exact = 1e-12 * max(abs(f1), abs(f2), abs(f3))
    change = abs(e21 / f1) if f1 != 0 else None
    pct = "" if change is None else f" ({100 * change:.3g} % between the finest two)"
    if abs(e21) <= exact and abs(e32) <= exact:
        return Estimate("constant", "exact: the same on the last three grids", None, f1, 0.0,
                        0.0, pf)
    if max(abs(e21), abs(e32)) <= noise:  # the grids differ by no more than the integrator
        what = "the value and its changes" if abs(f1) <= noise else "the changes"
        level = noise / abs(f1) if abs(f1) > noise else None  # None: the value itself is noise
        return Estimate("noise", f"integrator noise: {what} ({max(abs(e21), abs(e32)):.2g}) are "
                        f"below the integrator's tolerance on it ({noise:.2g}): no order",
                        None, f1, level, change, pf, flags=("noise",))
    if abs(e21) <= max(exact, noise):  # a crossing, or converged: banded from the grids 3, 2
        gci = SAFETY_FACTOR_UNCERTAIN * abs(e32 / f2) / (r32 ** pf - 1) / r21 ** pf \
            if f2 != 0 else None
        band = "" if gci is None else f"; error band {100 * gci:.2g} % (from the coarser two, " \
            f"order {pf:g}, Fs {SAFETY_FACTOR_UNCERTAIN:g})"
        return Estimate("indeterminate", "no order: the finest two grids agree, the coarsest "
                        f"differs (a crossing, or converged){band}", None, None, gci, change,
                        pf, pf, SAFETY_FACTOR_UNCERTAIN, ("indeterminate",))
    if e32 / e21 < 0:  # oscillatory convergence (Celik et al. 2008): no order
        return _banded("oscillating", f"oscillates: no order{pct}", None, pf, f1, f2, r21,
                       change, ("oscillating",))
    target = math.log(e32 / e21)
    if target <= _log_ratio(1e-9, r21, r32):  # the change does not shrink with refinement
        return Estimate("not converging", f"not converging: the change grows{pct}",
                        change=change, formal_order=pf)
    if target >= _log_ratio(MAX_ORDER, r21, r32):
        p_obs = None
    else:
        p_obs = brentq(lambda q: _log_ratio(q, r21, r32) - target, 1e-9, MAX_ORDER, xtol=1e-14,
                       rtol=1e-15)
    if p_obs is None or p_obs > ORDER_BAND * pf:
        shown = f"> {MAX_ORDER:g}" if p_obs is None else f"{p_obs:.2f}"
        return _banded("monotone", f"order {shown} > formal {pf:g}: not in the asymptotic range",
                       p_obs, pf, f1, f2, r21, change, ("above formal order",))
    if p_obs < pf / ORDER_BAND:
        return _banded("monotone", f"order {p_obs:.2f} < formal {pf:g}: not in the asymptotic "
                       "range", p_obs, pf, f1, f2, r21, change, ("below formal order",))
    return _banded("monotone", "", p_obs, pf, f1, f2, r21, change, ())


def _banded(behaviour, why, p_obs, pf, f1, f2, r21, change, flags) -> Estimate:
    """The Estimate of a sequence with an error band: p and Fs by the rules of the module
    docstring (near formal: min(p̂, p_f) and 1.25; else min(max(p̂, 0.5), p_f) and 3)."""
    if flags:
        fs, p = SAFETY_FACTOR_UNCERTAIN, pf if p_obs is None else min(max(p_obs, MIN_ORDER), pf)
    else:
        fs, p = SAFETY_FACTOR, min(p_obs, pf)
    rp = r21 ** p
    extrapolated = (rp * f1 - f2) / (rp - 1)
    how = f"GCI with order {p:.3g}, Fs {fs:g}"
    if change is None:  # φ1 = 0: no relative band; state the absolute one
        band = fs * abs(f2 - f1) / (rp - 1)
        verdict = f"{why + '; ' if why else ''}error band {band:.3g} (absolute; {how})"
        return Estimate(behaviour, verdict, p_obs, extrapolated, None, None, pf, p, fs, flags)
    gci = fs * change / (rp - 1)
    if extrapolated * f1 <= 0:  # the extrapolation crosses zero: far outside the asymptotic range
        verdict = f"not converged: the Richardson value changes sign ({how})"
    elif flags:
        verdict = f"{why}; error band {100 * gci:.2g} % ({how})"
    elif gci > CONVERGED_WITHIN:
        verdict = f"not converged: error band {100 * gci:.2g} % (order {p_obs:.2f}; {how})"
    else:
        verdict = f"converged within {100 * gci:.2g} % (order {p_obs:.2f}; {how})"
    return Estimate(behaviour, verdict, p_obs, extrapolated, gci, change, pf, p, fs, flags)


def predicted_error(estimate: Estimate, h_finest: float, h: float) -> float | None:
    """Relative error band of the output on a grid of relative cell size ``h`` in the ladder's
    direction, from the estimate of that ladder (finest cell size ``h_finest``):
    GCI·(h/h_finest)^p; the noise level and 0 do not depend on h; None without a model."""
    if not estimate.modelled:
        return None
    if estimate.behaviour in ("noise", "constant"):
        return estimate.error
    return estimate.error * (h / h_finest) ** estimate.order_used
