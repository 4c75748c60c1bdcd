"""A damped Newton method on sparse CasADi residuals (equilibria of the discretised bearing).

The residual function returns (r, J) with J sparse; steps are solved by a sparse LU, damped by
backtracking on the row-equilibrated residual norm (row scales frozen at the start, so the merit
function does not change under the iteration). Small and explicit on purpose: the failure report
says which equations are worst, which a wrapped generic solver does not.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse.linalg as spl


class NewtonError(RuntimeError):
    """Newton did not converge; ``last`` holds the last iterate."""

    def __init__(self, message, last):
        super().__init__(message)
        self.last = last


@dataclass(frozen=True)
class NewtonResult:
    u: np.ndarray
    iterations: int
    residual: float  # max |scaled residual|


def newton(fun, u0, *, tol=1e-9, max_iter=80, step_limit=None, names=None) -> NewtonResult:
    """Solve fun(u) = 0; ``fun(u) -> (r, J_sparse)``.

    ``step_limit(u, du) -> float`` may cap the step length (e.g. keep the shaft inside a band).
    """
    u = np.array(u0, float)
    r, J = fun(u)
    scale = 1.0 / np.maximum(abs(J).max(axis=1).toarray().ravel(), 1e-300)
    worst = np.inf
    for it in range(1, max_iter + 1):
        try:
            du = spl.splu(J.tocsc()).solve(-r)
        except RuntimeError as err:  # singular Jacobian
            raise NewtonError(f"Newton: singular Jacobian at iteration {it} ({err})", u) from None
        lam = 1.0 if step_limit is None else min(1.0, step_limit(u, du))
        f0 = np.linalg.norm(scale * r)
        while True:
            un = u + lam * du
            rn, Jn = fun(un)
            if np.all(np.isfinite(rn)) and np.linalg.norm(scale * rn) <= (1 - 1e-4 * lam) * f0:
                break
            lam *= 0.5
            if lam < 1e-10:
                k = int(np.argmax(np.abs(scale * r)))
                where = names(k) if names else f"equation {k}"
                raise NewtonError(
                    f"Newton: line search failed at iteration {it}, scaled residual "
                    f"{np.abs(scale * r).max():.3g}, worst at {where}", u)
        u, r, J = un, rn, Jn
        worst = float(np.abs(scale * r).max())
        if worst < tol:
            return NewtonResult(u, it, worst)
    k = int(np.argmax(np.abs(scale * r)))
    where = names(k) if names else f"equation {k}"
    raise NewtonError(
        f"Newton: no convergence in {max_iter} iterations, scaled residual {worst:.3g}, "
        f"worst at {where}", u)
