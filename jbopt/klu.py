"""IDAS with SUNDIALS' KLU sparse LU for the simulations (``[solver] linear_solver = "klu"``).

CasADi's ``idas`` plugin factorises the Newton matrix with CasADi's own solvers, in the column
order it is given; KLU orders the whole matrix [x; z] itself (fill-reducing, once per model) and
refactorises it numerically at every refresh. On the heavy bearing's automatic grid (252x25) that
cuts the LU and IDAS work of a start-up's sliding phase 3.5x and a whole cycle's CPU time 2.0x
(docs/speed.md, "IDAS with KLU"). The IDAS and KLU are those of pybammsolvers (PyBaMM's solver
package: SUNDIALS and SuiteSparse built together), an optional dependency:
``pip install 'jbopt[klu]'``.

Only the simulations integrate here: cycles, wear blocks, studies, life runs and fronts
(:meth:`jbopt.simulator.Simulator.step`). Derivatives (the optimiser's chain,
:func:`jbopt.sensitivities`) stay on CasADi's IDAS, whose forward sensitivities are CasADi
functions an NLP can differentiate.

The DAE is handed over in IDAKLU's semi-explicit form M·y' = f(τ, y, p) with y = [x; q; z]:
the states, the quadratures and the algebraic unknowns, M = 1 on x and q, 0 on z. The
quadratures become states whose absolute tolerance takes them out of the error test, as CasADi's
IDAS leaves them out by default, so the steps are set by the states alone, as there.
"""
from __future__ import annotations

import casadi as ca
import numpy as np

# an absolute tolerance on the quadrature states that takes them out of IDAS's error test
# (weight 1/(rtol·|q| + atol) ≈ 0), as CasADi's IDAS integrates its quadratures by default
QUADRATURE_ATOL = 1e30

# IDAKLU's counters by CasADi's IDAS names (jbopt.simulator.IDAS_STATS reads these)
_STATS = {"nsteps": "number_of_steps", "nfevals": "number_of_residual_evaluations",
          "nlinsetups": "number_of_linear_solver_setups",
          "netfails": "number_of_error_test_failures",
          "nniters": "number_of_nonlinear_solver_iterations",
          "nncfails": "number_of_nonlinear_solver_fails"}


def _options(max_num_steps: int, max_order: int) -> dict:
    """IDAKLU's options: IDAS's defaults, KLU, no initial-condition solve (z0 is consistent, as
    for CasADi's IDAS with calc_ic off), the algebraic unknowns out of the error test (CasADi's
    ``suppress_algebraic``) and SUNDIALS' own error prints off (a failure is an exception).
    One exception, IDAKLU's own default: up to 100 corrector convergence failures a step
    (IDAS's maxncf is 10, and CasADi's IDAS cannot raise it). It is why this integrator gets
    through the robustness case where CasADi's fails (docs/study.md: with 10 it fails too)."""
    return {
        "print_stats": False, "compile": False, "jacobian": "sparse", "preconditioner": "BBDP",
        "precon_half_bandwidth": 5, "precon_half_bandwidth_keep": 5, "num_threads": 1,
        "num_solvers": 1, "linear_solver": "SUNLinSol_KLU", "linsol_max_iterations": 5,
        "klu_pivot_tolerance": 0.1, "epsilon_linear_tolerance": 0.05, "increment_factor": 1.0,
        "linear_solution_scaling": True, "silence_sundials_errors": True,
        "max_order_bdf": int(max_order), "max_num_steps": int(max_num_steps), "dt_init": 0.0,
        "dt_min": 0.0, "dt_max": 0.0, "max_error_test_failures": 10,
        "max_nonlinear_iterations": 4, "max_convergence_failures": 100,
        "nonlinear_convergence_coefficient": 0.33, "suppress_algebraic_error": True,
        "sensitivity_error_control": False, "hermite_interpolation": True,
        "hermite_reduction_factor": 1.0, "upsampling_tolerance": None,
        "nonlinear_convergence_coefficient_ic": 0.0033, "max_num_steps_ic": 50,
        "max_num_jacobians_ic": 40, "max_num_iterations_ic": 100,
        "max_linesearch_backtracks_ic": 5, "linesearch_off_ic": False, "init_all_y_ic": False,
        "calc_ic": False, "newton_step_tol": 1e-4, "newton_mode": "auto",
        "num_steps_no_progress": 0, "t_no_progress": 0.0,
    }


def _functions(dae: dict) -> dict:
    """The CasADi functions IDAKLU calls, from a jbopt DAE dict (x, z, p, t, ode, alg, quad).

    The Jacobian is taken of the DAE's own expressions with respect to its own symbols and only
    then called on slices of y: the Jacobian of a function called on slices costs ~9x more
    (measured on 252x25: 272 ms against 31 ms)."""
    X, Z, P, T = dae["x"], dae["z"], dae["p"], dae["t"]
    nx, nz, nq = X.numel(), Z.numel(), dae["quad"].numel()
    n = nx + nq + nz
    Q = ca.MX.sym("q", nq)
    f_own = ca.vertcat(dae["ode"], dae["quad"], dae["alg"])
    y_own = ca.vertcat(X, Q, Z)
    cj, v_own = ca.MX.sym("cj"), ca.MX.sym("v", n)
    mass = ca.diag(ca.DM(np.r_[np.ones(nx + nq), np.zeros(nz)]))
    inner = {
        "rhs_alg": ca.Function("f", [T, X, Q, Z, P], [f_own]),
        "jac_times_cjmass": ca.Function("J", [T, X, Q, Z, P, cj],
                                        [ca.jacobian(f_own, y_own) - cj * mass]),
        "jac_action": ca.Function("Jv", [T, X, Q, Z, P, v_own],
                                  [ca.jtimes(f_own, y_own, v_own)]),
    }
    t, y, p, v = ca.MX.sym("t"), ca.MX.sym("y", n), ca.MX.sym("p", P.numel()), ca.MX.sym("v", n)
    parts = (y[:nx], y[nx:nx + nq], y[nx + nq:])
    return {
        "rhs_alg": ca.Function("rhs_alg", [t, y, p], [inner["rhs_alg"](t, *parts, p)]),
        "jac_times_cjmass": ca.Function("jac_times_cjmass", [t, y, p, cj],
                                        [inner["jac_times_cjmass"](t, *parts, p, cj)]),
        "jac_action": ca.Function("jac_action", [t, y, p, v],
                                  [inner["jac_action"](t, *parts, p, v)]),
        "mass_action": ca.Function("mass_action", [v], [ca.densify(mass @ v)]),
        "sens": ca.Function("sensfn", [], []),
        "events": ca.Function("rootfn", [t, y, p, ca.MX.sym("yp", n)], [ca.DM.zeros(0, 1)]),
        "alg_res": ca.Function("alg_res", [], []),
        "alg_jac": ca.Function("alg_jac", [], []),
        "upsampling_fcn": ca.Function("upsampling", [], []),
        "_rates": ca.Function("rates", [X, Z, P, T], [dae["ode"], dae["quad"]]),
    }


class KluIntegrator:
    """IDAS + KLU on one DAE, built once: ``at(taus)`` gives the call for one output grid,
    ``F(x0=..., z0=..., p=...)`` → {"xf", "zf", "qf"} (columns at ``taus``) and ``F.stats()``,
    like a CasADi integrator's."""

    def __init__(self, dae: dict, rtol: float, atol: float, max_num_steps: int = 200000,
                 max_order: int = 5):
        from pybammsolvers import idaklu

        self._idaklu = idaklu
        self.nx, self.nz, self.nq = dae["x"].numel(), dae["z"].numel(), dae["quad"].numel()
        n = self.nx + self.nq + self.nz
        self._fns = _functions(dae)
        share = (lambda f: idaklu.shared_function(int(f.this))) if idaklu.shares_python_casadi \
            else (lambda f: idaklu.generate_function(f.serialize()))
        jac = self._fns["jac_times_cjmass"].sparsity_out(0)
        ids = np.r_[np.ones(self.nx + self.nq), np.zeros(self.nz)]
        tol = np.r_[np.full(self.nx, atol), np.full(self.nq, QUADRATURE_ATOL),
                    np.full(self.nz, atol)]
        self._solver = idaklu.create_casadi_solver_group(
            number_of_states=n, number_of_parameters=0,
            jac_times_cjmass_colptrs=np.array(jac.colind(), dtype=np.int64),
            jac_times_cjmass_rowvals=np.array(jac.row(), dtype=np.int64),
            jac_times_cjmass_nnz=jac.nnz(), jac_bandwidth_lower=jac.bw_lower(),
            jac_bandwidth_upper=jac.bw_upper(), number_of_events=0, rhs_alg_id=ids, atol=tol,
            rtol=float(rtol), inputs=dae["p"].numel(), var_fcns=[], dvar_dy_fcns=[],
            dvar_dp_fcns=[], options=_options(max_num_steps, max_order), events_read_yp=[],
            **{k: share(f) for k, f in self._fns.items() if not k.startswith("_")})
        self.last_stats: dict = {}

    def at(self, taus) -> "_KluCall":
        taus = tuple(float(t) for t in taus)
        if not taus or taus[0] <= 0.0 or any(b <= a for a, b in zip(taus, taus[1:])):
            raise ValueError(f"output taus {taus}: must be increasing and > 0 (τ = 0 is the "
                             "start, given by x0 and z0)")
        return _KluCall(self, taus)

    def solve(self, x0, z0, p, taus) -> dict:
        """Integrate from (x0, z0) with parameters p to the output τs; quadratures from 0."""
        x0, z0, p = (np.asarray(a, float).ravel() for a in (x0, z0, p))
        xdot, qdot = self._fns["_rates"](x0, z0, p, 0.0)
        y0 = np.r_[x0, np.zeros(self.nq), z0]
        yp0 = np.r_[np.asarray(xdot).ravel(), np.asarray(qdot).ravel(), np.zeros(self.nz)]
        # IDAS stops at the ends only; the outputs are interpolated between its steps (cubic
        # Hermite on y and y'), as CasADi's IDAS interpolates its own: stopping at every
        # output restarts the step-size growth (measured: twice the steps of a rig cycle)
        t_out = np.r_[0.0, taus]
        try:
            sol = self._solver.solve(np.r_[0.0, taus[-1]], t_out, y0[None, :], yp0[None, :],
                                     p[None, :])[0]
        except ValueError as err:  # IDAKLU raises on some failures instead of flagging them
            raise RuntimeError(f"IDAS (KLU) failed: {err}") from None
        self.last_stats = {k: int(getattr(sol.stats, a)) for k, a in _STATS.items()}
        t = np.asarray(sol.t, float)
        if sol.flag < 0 or t.size < t_out.size or t[-1] < t_out[-1]:
            reached = float(t[-1]) if t.size else 0.0
            raise RuntimeError(f"IDAS (KLU) failed at tau = {reached:.6g} of the call: "
                               f"{self._idaklu.sundials_error_message(int(sol.flag))}")
        y = np.asarray(sol.y, float).reshape(t.size, -1)[1:].T
        nx, nq = self.nx, self.nq
        return {"xf": y[:nx], "qf": y[nx:nx + nq], "zf": y[nx + nq:]}


class _KluCall:
    """One output grid of a :class:`KluIntegrator`, called as a CasADi integrator is."""

    def __init__(self, integrator: KluIntegrator, taus: tuple):
        self.integrator, self.taus = integrator, taus

    def __call__(self, x0, z0, p) -> dict:
        return self.integrator.solve(x0, z0, p, self.taus)

    def stats(self) -> dict:
        return dict(self.integrator.last_stats)
