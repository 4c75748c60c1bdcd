"""Equilibria of the discretised bearing, solved by Newton on the same equations IDAS integrates.

* ``rest_equilibrium``: the shaft at rest (ω = 0, ė = 0) in static equilibrium on its asperities
  under the load and the supply pressure, with the film in its steady state at rest: at ω = 0 the
  film equations are linear in the pressure (pure Poiseuille flow from the supply to the edges), so
  they are solved in the pressure variables, and the oil contents follow from the pressure law.
* ``steady_state``: the shaft at constant speed and load, ė = 0, dm/dt = 0 in every cell: one
  coupled Newton solve for all cell contents, the shaft position and the ring sums, started from
  a half-Sommerfeld short-bearing film. Plain Newton stalls on the cavitation switch (tiny
  damped steps), so it is globalised by pseudo-transient continuation (Kelley & Keyes 1998):
  each iteration is a Newton step on (u⁺ − u)/Δτ = F(u⁺) with a pseudo-time step Δτ that grows
  by switched evolution relaxation until the method is pure Newton with quadratic convergence.
  Pseudo-time, not physical time: the answer is the root of the same equations. Fallbacks, in
  order: damped Newton from where the continuation got to, continuation with gentler Δτ growth,
  and a homotopy in the load from a light load.
"""
from __future__ import annotations

import time

import numpy as np

from jbopt import elastic_gap
from jbopt.autogrid import grid_call
from jbopt.laws import contact as gt
from jbopt.laws import flow_factors as pc
from jbopt.newton import (
    COUNTERS,
    NewtonError,
    ReusedOrdering,
    factorise,
    newton,
    pseudo_transient_newton,
)
from jbopt.roots import brentq  # not scipy.optimize's: 0.2-0.5 s of import (jbopt/roots.py)
from jbopt.simulator import Simulator

# largest accepted residual of the local elastic equation (units of the clearance c): 1e-8 c is
# 0.2 pm on the test rig; the unrolled Newton reaches 1e-15 (measured), a failure is far above
GAP_RESIDUAL_TOL = 1e-8


class EquilibriumError(RuntimeError):
    pass


def fill_from_pressure(p, bulk_modulus, width):
    """Inverse of p = β·w·softplus((Θ − 1)/w), for p > 0 (stable for small and large p)."""
    y = np.asarray(p, float) / (bulk_modulus * width)
    if np.any(y <= 0):
        raise EquilibriumError(f"non-positive film pressure {np.min(p):.3g} Pa at rest")
    # log(expm1(y)) = y + log(1 − exp(−y))
    return 1 + width * (y + np.log(-np.expm1(-y)))


def _shaft_guess_on_asperities(model, wear):
    """Eccentricity along the load line where the asperities alone carry the load."""
    g, c = model.grid, model.clearance
    con = model.problem.contact
    cos_t = np.cos(g.cell_theta)
    mask = ~g.supply_cell

    def excess(qx):
        h = model.nominal_gap((qx, 0.0), wear)
        pa = np.asarray(gt.asperity_pressure(h, model.pair.sigma, con.elastic_factor,
                                             con.composite_modulus)) * mask
        return g.area_sum(pa * cos_t) - model.load_ref

    tilt = model.problem.shaft.misalignment
    edge = 0.0 if tilt is None else tilt.edge_displacement(model.problem.bearing) / c
    lo, hi = 0.5 - edge, 1.0 + 10 * model.pair.sigma / c  # a tilted shaft touches at an edge
    while excess(hi) < 0:
        hi += 10 * model.pair.sigma / c
    return brentq(excess, lo, hi, xtol=1e-12)


def rest_equilibrium(model, wear_depth=None, load=None):
    """(x0, z0) of the shaft at rest on its asperities with the film at rest."""
    if model.smooth:
        raise EquilibriumError(
            "surfaces.shell.rms_roughness = surfaces.shaft.rms_roughness = 0: smooth surfaces "
            "carry no load at rest (no asperity contact); a start-stop cycle needs rough surfaces")
    L, g = model.layout, model.grid
    wear = model.shell_wear if wear_depth is None else np.asarray(wear_depth, float).ravel()
    pv = model.parameters(wear_depth=wear, load=load)
    P = model.load_ref / (2 * model.radius * g.width)  # specific load: the pressure unit of u
    F = Simulator.of(model).rest_function
    qx = _shaft_guess_on_asperities(model, wear)
    nz = model.layout.n_z
    u0 = L.pack_equilibrium(np.zeros(L.n_film), [qx, 0.0], np.zeros(nz))

    def solve(scale, start):
        pv[L.p_index("compliance_scale")] = scale

        def fun(u):
            r, J, *_ = F(u, pv)
            return np.asarray(r).ravel(), J.sparse()

        return newton(fun, start, tol=1e-10).u

    try:
        try:
            u = solve(1.0, u0)
        except NewtonError:
            if model.compliance is None:
                raise
            # elastic: continuation in the compliance from the rigid equilibrium
            u, done, step = solve(0.0, u0), 0.0, 0.25
            while done < 1.0:
                nxt = min(1.0, done + step)
                try:
                    u, done, step = solve(nxt, u), nxt, min(0.5, 2 * step)
                except NewtonError:
                    step *= 0.5
                    if step < 1e-3:
                        raise
    except NewtonError as err:
        raise EquilibriumError(f"static equilibrium at rest not found: {err}") from None
    pressure, q, z0 = L.unpack_equilibrium(u)
    p_free = P * pressure
    _, _, h, gap_res = F(u, pv)
    h = np.asarray(h).ravel()  # nominal gap, elastic opening included
    if float(gap_res) > GAP_RESIDUAL_TOL:
        raise EquilibriumError(
            f"static equilibrium at rest: the local elastic equation of a cell did not converge "
            f"(residual {float(gap_res):.3g} c after jbopt.elastic_gap.LOCAL_NEWTON_ITERATIONS "
            f"= {elastic_gap.LOCAL_NEWTON_ITERATIONS} Newton steps); the compliance is outside "
            f"the range the "
            f"solver was tested on")
    hT = h if model.smooth else np.asarray(pc.expected_gap(h, model.pair.sigma)).ravel()
    p_cav = model.problem.lubricant.cavitation_pressure  # the film law's zero of Θ − 1
    theta = fill_from_pressure(p_free - p_cav, model.bulk_modulus, model.cavitation_width)
    return L.pack(theta * hT[model.state_cells] / model.clearance, q), z0


def _ocvirk_guess(model, omega, load):
    """Short-bearing eccentricity and attitude for a first guess (clipped to ε ≤ 0.95)."""
    c, R, B = model.clearance, model.radius, model.grid.width
    U = omega * R

    def w_of(e):
        return model.viscosity * U * B**3 / (4 * c**2) * e / (1 - e**2) ** 2 * np.sqrt(
            np.pi**2 * (1 - e**2) + 16 * e**2)

    if U <= 0 or w_of(0.95) < load:
        eps = 0.95
    else:
        eps = brentq(lambda e: w_of(e) - load, 1e-6, 0.95)
    psi = np.arctan2(np.pi * np.sqrt(1 - eps**2), 4 * eps)
    return eps, psi


#: grid sequencing (solve_steady's next start after a failed first one): a grid of more rings
#: than this gets the shaft position solved on this many uniform rings (its rows kept) as its
#: start. Added for the rig at 76.8 N on 1 mPa*s at 8700 rpm on its automatic 656x10, whose
#: first nested solve had in fact reached the answer and stopped at the force floor (see
#: FORCE_FLOOR, which now accepts it); no measured case needs it since, kept as a fallback
COARSE_RINGS = 96


def _coarse_position(model, omega, load):
    """(ε, ψ from the load direction) of the steady state on COARSE_RINGS uniform rings (the
    model's rows, the unworn shell; rigid models only), or None: too coarse already, or not
    found there either. A start, not an answer."""
    from jbopt.model import BearingModel

    g = model.grid
    if g.circumferential <= COARSE_RINGS or model.compliance is not None \
            or model.layout.n_modes:
        return None
    try:
        coarse = BearingModel(model.problem, (COARSE_RINGS, g.axial))
        u, _ = solve_steady(coarse, omega, load)
    except (NewtonError, EquilibriumError, ValueError):
        return None
    q = coarse.layout.unpack_equilibrium(u)[1]  # e/c of the shaft's (mid-plane) centre
    return float(np.hypot(*q)), float(np.arctan2(q[1], q[0]) - np.arctan2(load[1], load[0]))


# tolerances of the nested solve: the force balance in units of the reference load, the film
# residual scaled by its Jacobian's row maxima (as the coupled Newton); the film a decade tighter,
# so that its error does not limit the force balance
FORCE_TOL, FILM_TOL = 1e-9, 1e-10
# where no step lowers the force balance any more, a balance within FORCE_FLOOR of the load is
# accepted: the discrete film's force is not smooth below that (cells switch between full and
# cavitated as the journal moves). Measured: |G| = 1.2e-8 and 4.6e-8 at the answer (from two
# starts) on a graded 656x10 at 10 000 rpm, where the coupled fallbacks then spent minutes and
# failed; uniform 96-328 rings and graded 164-492 converge to 1e-9 there
FORCE_FLOOR = 1e-6
FILM_ORDERING = "MMD_AT_PLUS_A"  # LU ordering of the film Jacobian (jbopt.newton.factorise)


def _to_scipy(M):
    """A sparse CasADi DM as scipy CSC (the nonzeros through numpy, the pattern once)."""
    import scipy.sparse as sps

    sp = M.sparsity()
    return sps.csc_matrix((np.array(M.nonzeros()), sp.row(), sp.colind()), shape=M.shape)


class _Buffered:
    """A CasADi function called through its buffer interface: numpy arrays in and out, no
    conversion of the (sparse) outputs; returns copies of the outputs' nonzeros."""

    def __init__(self, f):
        self._buf, self._run = f.buffer()
        self._args = [np.zeros(f.nnz_in(i)) for i in range(f.n_in())]
        self._res = [np.zeros(f.nnz_out(i)) for i in range(f.n_out())]
        for i, a in enumerate(self._args):
            self._buf.set_arg(i, memoryview(a))
        for i, r in enumerate(self._res):
            self._buf.set_res(i, memoryview(r))

    def __call__(self, *args):
        for a, v in zip(self._args, args):
            a[:] = v
        self._run()
        return [r.copy() for r in self._res]


class _RigidFilm:
    """The rigid film at a fixed journal position q: residual R(s; q), force balance G(s, q) and
    their Jacobians (jbopt.equilibrium_functions), the last evaluation kept."""

    def __init__(self, model, w, pv):
        import scipy.sparse as sps

        f = Simulator.of(model).film_jacobian
        self.jac_f = _Buffered(f)
        self.w, self.pv, self.nf = w, pv, model.layout.n_film
        self.ordering = ReusedOrdering(FILM_ORDERING)  # one pattern: ordered once per solve
        sp = f.sparsity_out(2)
        self._pattern = (np.array(sp.row()), np.array(sp.colind()))
        self._csc = lambda data: sps.csc_matrix((data, *self._pattern), shape=sp.shape)
        self.last = None

    def evaluate(self, s, q):
        """(R, G, ∂R/∂s, ∂R/∂q, ∂G/∂s, ∂G/∂q) at (s, q), sparse ∂R/∂s."""
        nf = self.nf
        with COUNTERS.timed("jacobian"):
            R, G, Rs, Rq, Gs, Gq = self.jac_f(s, q, self.w, self.pv)
            out = (R, G, self._csc(Rs), Rq.reshape(nf, 2, order="F"),
                   Gs.reshape(2, nf, order="F"), Gq.reshape(2, 2, order="F"))
        self.last = (np.array(s), np.array(q), out)
        return out

    def at(self, s, q):
        """The evaluation at (s, q), reused when it was the last one."""
        if self.last is not None and np.array_equal(self.last[0], s) and np.array_equal(
                self.last[1], q):
            return self.last[2]
        return self.evaluate(s, q)

    def solve(self, s0, q, dt0, tol=FILM_TOL):
        """The film contents at q: pseudo-transient Newton on R(s; q) = 0, every film row a
        pseudo-time row, from the pseudo-time step dt0."""
        def fun(s):
            R, _, Js, *_ = self.evaluate(s, q)
            return R, Js

        return pseudo_transient_newton(fun, s0, np.ones(self.nf), dt0=dt0, tol=tol,
                                       max_iter=150, ordering=self.ordering).u


def _nested_rigid(model, omega, pv, u0, dt0):
    """Steady state of a rigid bearing: the film solved at a fixed journal position inside a
    Newton iteration on the two journal coordinates (the force balance), as fluid-film codes do.

    The outer Jacobian is the total derivative dG/dq = G_q − G_s·R_s⁻¹·R_q (implicit function
    theorem, one factorisation of the film Jacobian); each outer step starts the film from the
    tangent predictor s − R_s⁻¹·R_q·Δq, so the inner solves take a few Newton steps. Returns
    (u = [s, q, z], Newton steps); raises NewtonError.
    """
    L = model.layout
    film = _RigidFilm(model, pv=pv, w=omega / model.speed_ref)
    s, q, _ = L.unpack_equilibrium(np.asarray(u0, float))
    q = np.array(q)
    steps0 = COUNTERS.calls.get("step", 0)
    # first pseudo-time step of the film alone: ten times the time the oil takes to cross a
    # cell (with the journal held, larger steps than the coupled march's are stable: measured
    # 150 -> 46 film steps on the ROSS case, 64 x 16)
    dt_film = 100 * dt0
    s = film.solve(s, q, dt_film)
    # from the tangent predictor the film is close: a hundred times longer first steps (plain
    # damped Newton from there took more evaluations, its line search stalls at the rupture)
    dt_warm = 100 * dt_film
    film_tol = FILM_TOL  # the tolerance the film at (s, q) was solved to
    for _ in range(40):
        R, G, Rs, Rq, Gs, Gq = film.at(s, q)
        g0 = float(np.abs(G).max())
        if g0 < FORCE_TOL and film_tol > FILM_TOL:
            s, film_tol = film.solve(s, q, dt_warm), FILM_TOL
            continue
        if g0 < FORCE_TOL:
            return _with_ring_sums(model, s, q, pv, omega), COUNTERS.calls["step"] - steps0
        lu = factorise(Rs, film.ordering)
        ds_dq = -lu.solve(Rq)
        dq = np.linalg.solve(Gq + Gs @ ds_dq, -G)
        COUNTERS.count("outer step")
        lam = min(1.0, 0.1 / max(np.abs(dq).max(), 1e-300))  # the shaft moves ≤ 0.1 c a step
        if model.smooth:  # keep the journal inside the shell (h > 0 everywhere)
            room = 1 - np.hypot(*q)
            while np.hypot(*(q + lam * dq)) > 1 - 0.5 * room:
                lam *= 0.5
        # inexact inner solves far from the answer: a film error of 1e-3 |G| leaves the outer
        # iteration three digits a step, and saves the film's slow last digits (measured: 51 -> 46
        # film steps on the ROSS case, 64 x 16)
        while True:
            q_t = q + lam * dq
            tol_t = min(1e-4, max(FILM_TOL, 1e-3 * g0))
            try:
                s_t = film.solve(s + ds_dq @ (lam * dq), q_t, dt_warm, tol_t)
                if np.abs(film.at(s_t, q_t)[1]).max() <= (1 - 1e-4 * lam) * g0:
                    break
            except NewtonError:
                pass
            lam *= 0.5
            if lam < 1e-4 and g0 < FORCE_FLOOR:  # at the film's own noise: the answer
                if film_tol > FILM_TOL:
                    s = film.solve(s, q, dt_warm)
                return _with_ring_sums(model, s, q, pv, omega), COUNTERS.calls["step"] - steps0
            if lam < 1e-4:
                raise NewtonError(f"nested steady solve: no descent in the force balance "
                                  f"(|G| = {g0:.3g} W) at q = {q}", L.pack_equilibrium(
                                      s, q, np.zeros(L.n_z)))
        s, q, film_tol = s_t, q_t, tol_t
    raise NewtonError(f"nested steady solve: force balance {g0:.3g} W after 40 steps",
                      L.pack_equilibrium(s, q, np.zeros(L.n_z)))


def _with_ring_sums(model, s, q, pv, omega):
    """u = [s, q, z] with the ring partial sums z that the film (s, q) makes (z enters its own
    rows only, linearly: z = running sums of the ring totals, read off the residual at z = 0)."""
    L = model.layout
    x = model_state_from_steady(model, L.pack_equilibrium(s, q, np.zeros(L.n_z)), omega)
    _, alg0 = model.residual(x, np.zeros(L.n_z), pv, 0.0)
    ring = -np.asarray(alg0).ravel()[L.ring_sums].reshape(L.n_groups, -1).T  # N_RING x groups
    return L.pack_equilibrium(s, q, np.cumsum(ring, axis=1).ravel(order="F"))


def _nested_steady(model, omega, load, wear, guess, film_guess, dt0):
    """The nested solve from the given guess, else (pressure- or shear-dependent viscosity) from
    the Newtonian solution, else from the short-bearing film."""
    pv = model.parameters(load=load, wear_depth=wear)
    if guess is None and getattr(model, "viscosity_law", None) is not None:
        base, base_steps = solve_steady(Simulator.of(model).newtonian.model, omega, load, wear)
        u, steps = _nested_rigid(model, omega, pv, base, dt0)
        return u, base_steps + steps
    if guess is None:
        guess = film_guess(*_ocvirk_guess(model, omega, float(np.hypot(*load))))
    return _nested_rigid(model, omega, pv, guess, dt0)


def solve_steady(model, omega, load=None, wear_depth=None, guess=None, method="auto"):
    """Newton on the steady discretised equations; returns (u = [s, q, z], iterations).

    ``method``: "auto" (rigid surfaces: the nested solve, the coupled continuation if that
    fails; elastic: the coupled continuation), or "coupled" (the continuation only, for
    comparisons)."""
    L, g = model.layout, model.grid
    F = Simulator.of(model).steady_function
    lx, ly = (model.load_ref, 0.0) if load is None else load
    wmag = float(np.hypot(lx, ly))
    load_dir = np.arctan2(ly, lx)
    w = omega / model.speed_ref
    nz = model.layout.n_z
    c = model.clearance
    wear = model.shell_wear if wear_depth is None else np.asarray(wear_depth, float).ravel()

    def film_guess(eps, psi):
        """Half-Sommerfeld short-bearing pressure in the wedge, and in the divergent zone the
        fill ratio that carries the rupture flow on (Θ·h = h_rupture): close to the answer, so
        Newton starts inside its basin."""
        q = eps * np.array([np.cos(psi + load_dir), np.sin(psi + load_dir)])
        th = g.cell_theta
        hT = np.asarray(model.expected_gap(q, wear)).ravel()
        ang = psi + load_dir  # angle of the minimum film
        dhdx = c * eps * np.sin(th - ang) / model.radius
        y = np.tile(g.y, g.circumferential)
        U = omega * model.radius
        p = (3 * model.viscosity * U / np.maximum(hT, 1e-3 * c) ** 3 * dhdx
             * (y**2 - 0.25 * g.width**2))
        p = np.maximum(p, 0.0)
        fill = 1 + (p - model.problem.lubricant.cavitation_pressure) / model.bulk_modulus
        # divergent zone: after the minimum film the oil that passed it travels on in streaks
        hmin = hT.reshape(g.circumferential, g.axial).min(axis=0)
        diverging = (np.sin(th - ang) > 0) & (p == 0)
        fill = np.where(diverging, np.minimum(1.0, np.tile(hmin, g.circumferential) / hT), fill)
        s0 = fill * hT / c
        return np.concatenate([s0[model.state_cells], q, np.zeros(nz)])

    # first pseudo-time step: a tenth of the time the oil takes to cross a cell
    dt0 = 0.1 * g.cell_dx.min() / max(omega * model.radius, 1e-9)

    if method not in ("auto", "coupled"):
        raise ValueError(f"method = {method!r}: must be 'auto' or 'coupled'")
    coarse, coarse_tried = None, False
    if model.compliance is None and method == "auto":
        try:
            return _nested_steady(model, omega, (lx, ly), wear, guess, film_guess, dt0)
        except (NewtonError, EquilibriumError):
            pass  # the coupled continuation below, with its fallbacks
        if guess is None:  # grid sequencing before the dear coupled attempts (below)
            coarse, coarse_tried = _coarse_position(model, omega, (lx, ly)), True
            if coarse is not None:
                try:
                    return _nested_steady(model, omega, (lx, ly), wear, film_guess(*coarse),
                                          film_guess, dt0)
                except (NewtonError, EquilibriumError):
                    pass

    def attempt(frac, u0):
        pv = model.parameters(load=(frac * lx, frac * ly), wear_depth=wear)

        def fun(u):
            with COUNTERS.timed("jacobian"):
                r, J = F(u, w, pv)
                return np.asarray(r).ravel(), _to_scipy(J)

        def limit(u, du):  # keep the shaft from jumping through the shell in one step
            dq = np.abs(L.unpack_equilibrium(du)[1]).max()
            return 1.0 if dq < 0.1 else 0.1 / dq

        mass = L.pack_equilibrium(np.ones(L.n_film), [1.0, 1.0], np.zeros(nz))
        try:
            return pseudo_transient_newton(fun, u0, mass, dt0=dt0, tol=1e-9, max_iter=150,
                                           step_limit=limit)
        except NewtonError as err:
            last = err.last
        try:  # plain damped Newton from where the continuation got to
            return newton(fun, last, tol=1e-9, max_iter=40, step_limit=limit)
        except NewtonError:
            pass
        return pseudo_transient_newton(fun, u0, mass, dt0=0.1 * dt0, tol=1e-9, max_iter=300,
                                       step_limit=limit, growth=(0.5, 2.0))

    if guess is not None:
        try:
            sol = attempt(1.0, guess)
            return sol.u, sol.iterations
        except NewtonError:
            pass
    if getattr(model, "viscosity_law", None) is not None or model.layout.n_modes:
        # pressure- or shear-dependent viscosity: start from the Newtonian solution (the same
        # states). A cold start can stall: with a piezoviscous law the Poiseuille outflow of a
        # cell, ∝ p·exp(−α·p), falls again above p = 1/α, so a cell overfilled by a trial step
        # drains ever slower. Elastic modes: from the rigid solution (its ring sums first, the
        # modal amplitudes from zero): the test rig's ring model took 248 iterations cold, 41
        # from the rigid state (39 of them rigid). A purely local compliance (thin liner) starts
        # cold: 51 iterations, against 135 from the rigid state (measured, 32 x 8, 3000 rpm)
        try:
            base, base_iters = solve_steady(Simulator.of(model).newtonian.model, omega, load,
                                            wear_depth, method=method)
            base = np.r_[base, np.zeros(L.n_u - len(base))]  # modal sums start at 0
            sol = attempt(1.0, base)
            return sol.u, base_iters + sol.iterations
        except (NewtonError, EquilibriumError):
            pass
    eps, psi = _ocvirk_guess(model, omega, wmag)
    try:
        sol = attempt(1.0, film_guess(eps, psi))
        return sol.u, sol.iterations
    except NewtonError:
        pass
    if not coarse_tried:
        coarse = _coarse_position(model, omega, (lx, ly))
    if coarse is not None:  # grid sequencing: from the shaft's position on a coarse grid
        start = film_guess(*coarse)
        if method == "auto" and not coarse_tried:  # rigid: the nested solve first, as above
            try:
                return _nested_steady(model, omega, (lx, ly), wear, start, film_guess, dt0)
            except (NewtonError, EquilibriumError):
                pass
        try:
            sol = attempt(1.0, start)
            return sol.u, sol.iterations
        except NewtonError:
            pass
    # homotopy in the load
    frac, step = 0.05, 0.05
    e0, p0 = _ocvirk_guess(model, omega, frac * wmag)
    u = attempt(frac, film_guess(e0, p0)).u
    total = 0
    while frac < 1.0:
        nxt = min(1.0, frac + step)
        try:
            sol = attempt(nxt, u)
        except NewtonError as err:
            step *= 0.5
            if step < 1e-4:
                raise EquilibriumError(
                    f"steady state at {omega * 30 / np.pi:.6g} rpm, load {wmag:.6g} N not found: "
                    f"load homotopy stalled at {frac * wmag:.6g} N ({err})") from None
            continue
        u, frac, total = sol.u, nxt, total + sol.iterations
        step = min(0.5, step * 2)
    return u, total


def model_state_from_steady(model, u, omega):
    """The DAE state x of a steady solution u = [s, q, z]."""
    L = model.layout
    film, q, _ = L.unpack_equilibrium(u)
    return L.pack(film, q, speed=omega / model.speed_ref)


def _speed_argument(positional, keywords) -> float:
    """The shaft speed [rad/s] of :func:`steady_state`'s arguments (see there)."""
    import warnings

    from jbopt.units import QuantityError, parse_quantity

    unknown = set(keywords) - {"speed", "speed_rpm"}
    if unknown:
        raise TypeError(f"steady_state() got an unexpected keyword argument {sorted(unknown)[0]!r}")
    given = [k for k, v in (("positional speed", positional), *keywords.items()) if v is not None]
    if len(given) != 1:
        raise TypeError("steady_state(): give the speed once: steady_state(problem, '3000 rpm') "
                        f"or speed=314.16 (rad/s){'; got ' + ', '.join(given) if given else ''}")
    name, value = ("speed", positional) if positional is not None else next(
        (k, v) for k, v in keywords.items() if v is not None)
    old = name == "speed_rpm" or (positional is not None
                                  and not isinstance(value, (str, bool)))
    if old:  # the former meaning: a bare number in rpm, kept so old code means what it meant
        warnings.warn(
            f"steady_state(problem, {value!r}) with a bare number reads the speed as rpm, as "
            "before; give it with a unit, steady_state(problem, '3000 rpm'), or in rad/s as "
            "speed=314.16 (speed_rpm= and a bare positional number are deprecated)",
            DeprecationWarning, stacklevel=3)
    try:
        if isinstance(value, str):
            omega = parse_quantity(value, "angular_speed", "speed")
        elif isinstance(value, bool) or not isinstance(value, (int, float, np.integer,
                                                               np.floating)):
            raise TypeError
        else:
            omega = float(value) * np.pi / 30 if old else float(value)
    except QuantityError as err:
        raise ValueError(str(err)) from None
    except TypeError:
        raise TypeError(f"{name} = {value!r}: expected a number (rad/s) or a string with a "
                        "unit, e.g. '3000 rpm'") from None
    if not np.isfinite(omega) or omega <= 0:
        unit = "rpm" if old else ("" if isinstance(value, str) else "rad/s")
        raise ValueError(f"{name} = {value!r}{' ' + unit if unit else ''}: must be a positive "
                         "angular speed (rad/s, or a string with a unit such as '3000 rpm')")
    return omega


@grid_call(warn=False)
def steady_state(problem, speed=None, /, load_N=None, grid=None, model=None, **speed_keywords):
    """Equilibrium of the shaft at a constant speed and load [N] (default: the problem's).

    The speed, positionally or as ``speed=``: a string with a unit (``"3000 rpm"``,
    ``"314.16 rad/s"``; ``Hz`` is refused, as in problem files) or a number in rad/s given as
    ``speed=314.16``. A bare positional number keeps its former meaning, rpm
    (``steady_state(problem, 3000)`` is 3000 rpm, as before), and so does ``speed_rpm=3000``;
    both raise a DeprecationWarning, so that no old call silently changes its meaning.

    Returns a :class:`jbopt.results.SteadyState`.
    """
    from jbopt.model import BearingModel
    from jbopt.results import SteadyState

    omega = _speed_argument(speed, speed_keywords)
    speed_rpm = omega * 30 / np.pi
    if load_N is not None:
        load_N = float(load_N)
        if not np.isfinite(load_N) or load_N <= 0:
            raise ValueError(f"load_N = {load_N!r}: must be a positive load in N")
    t0 = time.process_time()
    if model is None:
        model = BearingModel(problem, grid)
    load = None if load_N is None else (load_N, 0.0)
    try:
        u, iters = solve_steady(model, omega, load)
    except NewtonError as err:  # say at which speed and load, as the other failures do
        w = model.problem.shaft.load if load_N is None else load_N
        raise NewtonError(f"steady state at {speed_rpm:.6g} rpm, load {w:.6g} N not found: {err}",
                          err.last) from err
    L = model.layout
    x = model_state_from_steady(model, u, omega)
    z = L.unpack_equilibrium(u)[2]
    if model.compliance is not None:
        from jbopt.results import evaluate_outputs

        gap_res = float(evaluate_outputs(model, x, z, model.parameters(load=load))[
            "elastic_gap_residual"][0])
        if gap_res > GAP_RESIDUAL_TOL:
            raise EquilibriumError(
                f"steady state at {speed_rpm:.6g} rpm: the local elastic equation of a cell did "
                f"not converge (residual {gap_res:.3g} c, limit {GAP_RESIDUAL_TOL:g} c)")
    return SteadyState.from_state(model, x, z, model.parameters(load=load), omega,
                                  newton_iterations=iters, cpu_time=time.process_time() - t0)


@grid_call(warn=False)
def film_at_position(problem, speed, eccentricity, grid=None, model=None):
    """The steady film of a rigid bearing with the journal held at ``eccentricity`` = (e_x, e_y)/c
    (its mid-plane centre; a tilted shaft keeps its problem's tilt about it): the load the film
    and the asperities then carry is the result's ``load`` [N], not the problem's. This is how
    misaligned-bearing results are usually tabulated (against the tilt at a fixed eccentricity
    ratio). ``speed`` as for :func:`steady_state` (a string with a unit, or rad/s).
    Returns a :class:`jbopt.results.SteadyState`."""
    from jbopt.model import BearingModel
    from jbopt.results import SteadyState

    omega = _speed_argument(speed, {}) if isinstance(speed, str) else float(speed)
    if not np.isfinite(omega) or omega <= 0:
        raise ValueError(f"speed = {speed!r}: must be a positive angular speed")
    t0 = time.process_time()
    model = BearingModel(problem, grid) if model is None else model
    if model.compliance is not None:
        raise ValueError("film_at_position: rigid surfaces only (an elastic gap needs the "
                         "coupled solve of steady_state)")
    q = np.asarray(eccentricity, float).ravel()
    L, g = model.layout, model.grid
    pv = model.parameters()
    # from a full film at ambient pressure; a tenth of the oil's cell-crossing time, times 100
    # (the first step of the film alone in the nested steady solve)
    s0 = np.asarray(model.expected_gap(q, np.zeros(g.n_cells))).ravel()[model.state_cells]
    s0 = s0 / model.clearance
    dt = 10 * g.cell_dx.min() / (omega * model.radius)
    film = _RigidFilm(model, pv=pv, w=omega / model.speed_ref)
    s = film.solve(s0, q, dt)
    u = _with_ring_sums(model, s, q, pv, omega)
    x = model_state_from_steady(model, u, omega)
    z = L.unpack_equilibrium(u)[2]
    o = film.at(s, q)[1] * model.load_ref - pv[[L.p_index("load_x"), L.p_index("load_y")]]
    carried = model.parameters(load=(-o[0], -o[1]))  # the load the film and asperities carry
    return SteadyState.from_state(model, x, z, carried, omega, newton_iterations=0,
                                  cpu_time=time.process_time() - t0)
