"""Generate the Chebyshev coefficients of log F_n(λ) stored in :mod:`jbopt.laws.contact`.

Run by hand (``python -m jbopt.laws._fit_greenwood_tripp``) and paste the printed literals
into ``contact.py``; importing jbopt never fits anything.

Method: the exact form function (adaptive quadrature of the defining integral,
:func:`jbopt.laws.contact.greenwood_tripp_exact`; equal to Γ(n+1)/sqrt(2π)·exp(−λ²/4)·D_{−n−1}(λ))
is sampled at Chebyshev–Gauss nodes on
[FIT_LOWER, FIT_UPPER]; log F_n is interpolated by a Chebyshev series of degree DEGREE by least
squares on those nodes (numerically the Chebyshev interpolant). The script also prints the max
relative error of exp(series) against the exact function on a dense grid of [−2, 4].
"""
from __future__ import annotations

import numpy as np
from numpy.polynomial import chebyshev

from jbopt.laws.contact import greenwood_tripp_exact as exact

FIT_LOWER = -4.0   # below: asymptotic continuation in contact.py
FIT_UPPER = 5.0    # = GT_CUTOFF: the series must cover the whole blend-to-zero interval
DEGREE = 18
NODES = 400


def fit(n: float) -> np.ndarray:
    x = np.cos(np.pi * (np.arange(NODES) + 0.5) / NODES)
    lam = 0.5 * (FIT_UPPER + FIT_LOWER) + 0.5 * (FIT_UPPER - FIT_LOWER) * x
    return chebyshev.chebfit(x, np.log(exact(n, lam)), DEGREE)


def main() -> None:
    lam = np.linspace(-2.0, 4.0, 6001)
    x = (2.0 * lam - (FIT_UPPER + FIT_LOWER)) / (FIT_UPPER - FIT_LOWER)
    for n, name in ((2.5, "_LOG_F52_CHEB"), (2.0, "_LOG_F2_CHEB")):
        c = fit(n)
        err = np.max(np.abs(np.exp(chebyshev.chebval(x, c)) / exact(n, lam) - 1.0))
        print(f"# n = {n}: max relative error on [-2, 4] = {err:.2e}")
        print(f"{name} = (")
        for ck in c:
            print(f"    {float(ck)!r},")
        print(")")


if __name__ == "__main__":
    main()
