"""The one integration path: every CasADi function built from a :class:`BearingModel` lives here.

A :class:`Simulator` is set up once per model and owns what is built from its DAE (as PyBaMM's
solver owns its integrators and do-mpc's ``Simulator.setup()`` builds once): the IDAS integrators,
one per output grid, the equilibrium residual functions, and the Newtonian variant of the model
that the steady solver starts from. The model itself stays a description (DAE, layout, outputs).
Cycles, wear blocks, steady states and the optimiser all integrate through :meth:`integrator`, the
only place in jbopt that calls ``ca.integrator``.

Conventions: segment time is scaled, τ ∈ [0, 1]; a segment's duration, accelerations or drive
torque, load and wear field are DAE parameters (``model.parameters``), so a different ramp is a new
parameter vector, never a new integrator. Output grids are tuples of τ values in (0, 1].
"""
from __future__ import annotations

import contextlib
import functools
import os
import time
import weakref
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from jbopt import interrupt
from jbopt.autogrid import grid_call
from jbopt.profile import driven_chunks

# IDAS counters summed over calls, by jbopt's name
IDAS_STATS = {"n_steps": "nsteps", "n_residual_evals": "nfevals",
              "n_jacobian_evals": "nlinsetups", "n_error_test_fails": "netfails",
              "n_newton_iters": "nniters", "n_convergence_fails": "nncfails"}
# CPU seconds in the DAE's residual, its Jacobian and the quadratures, summed over calls (CasADi's
# timers of the functions IDAS calls; the rest of a call is the LU factorisations and solves of
# each Jacobian refresh and IDAS's own work)
IDAS_TIMES = {"residual_cpu_time": "t_proc_daeF", "jacobian_cpu_time": "t_proc_jacF",
              "quadrature_cpu_time": "t_proc_quadF"}


def _new_counters(**extra) -> dict:
    """Zeroed IDAS counters and CPU times, with ``extra`` entries first."""
    return {**extra, **dict.fromkeys([*IDAS_STATS, "calls"], 0), **dict.fromkeys(IDAS_TIMES, 0.0)}


def _count_call(*totals, stats):
    """Add one IDAS call's ``stats`` (CasADi's names) to each of the counter dicts ``totals``."""
    for tot in totals:
        tot["calls"] += 1
        for k, ik in IDAS_STATS.items():
            tot[k] += int(stats.get(ik, 0) or 0)
        for k, ik in IDAS_TIMES.items():
            tot[k] += float(stats.get(ik, 0.0) or 0.0)


@contextlib.contextmanager
def quiet_stdout():
    """Keep native solver banners (MUMPS prints on setup) out of the user's output."""
    try:
        fd = os.dup(1)
    except OSError:  # no real stdout (e.g. some notebook kernels)
        yield
        return
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
            yield
    finally:
        os.dup2(fd, 1)
        os.close(fd)


def uniform_taus(n_out: int) -> tuple:
    """n_out equally spaced output times τ_i = i/n_out."""
    return tuple(float(t) for t in np.linspace(0, 1, n_out + 1)[1:])


def clustered_taus(n_out: int) -> tuple:
    """Output times τ_i = (i/n)², clustered after the start of a segment, where a drive torque
    jumps and (first segment) the shaft breaks away and slides through the mixed regime."""
    return tuple(float(t) for t in (np.arange(1, n_out + 1) / n_out) ** 2)


# a failed IDAS call is retried once as this many fresh calls (Simulator._split_retry)
RETRY_SPLIT = 16
RETRIED = ("IDA_CONV_FAIL", "IDA_ERR_FAIL")  # the failures of a step that a fresh start can pass
_MODEL_PROBLEM = object()  # Simulator.integrate: "the drive power limit of the model's problem"


@dataclass
class Trajectory:
    """Samples of an integration: times [s], states, quadratures (cumulative from the start),
    parameter vectors, the phase and scaled time τ of each sample; IDAS counters, summed and
    (``stats["segments"]``) per segment with its phase, start and end times [s] and the CPU
    seconds of its IDAS calls; and, if IDAS failed, (t [s], segment piece, error) of the failure
    (the samples end there)."""

    t: list
    x: list
    z: list
    q: list
    p: list
    phase: list
    tau: list
    stats: dict = field(default_factory=lambda: _new_counters(segments=[]))
    failure: tuple | None = None

    @property
    def end(self):
        """(x, z, cumulative quadratures) at the last sample."""
        return self.x[-1], self.z[-1], self.q[-1]


class Simulator:
    """Everything built from one BearingModel, built on first use and kept."""

    _of = weakref.WeakKeyDictionary()  # model → its simulator (a model has exactly one)

    def __init__(self, model):
        self.model = model
        self._integrators = {}
        self._rest = self._steady = self._newtonian = self._klu = None
        Simulator._of[model] = self

    @classmethod
    def of(cls, model) -> "Simulator":
        """The simulator of ``model`` (created on first use, then always the same)."""
        sim = cls._of.get(model)
        return sim if sim is not None else cls(model)

    @classmethod
    @grid_call
    def for_problem(cls, problem, grid=None, model=None) -> "Simulator":
        """The simulator of ``model``, or of a new model of ``problem`` on ``grid``."""
        if model is None:
            from jbopt.model import BearingModel

            model = BearingModel(problem, grid)
        return cls.of(model)

    # -- built functions ---------------------------------------------------------------------
    def integrator_options(self) -> dict:
        s = self.model.problem.solver
        return {
            "abstol": s.atol,
            "reltol": s.rtol,
            # "klu" is IDAS+KLU outside CasADi, for the simulations only (simulation_integrator);
            # the differentiable integrators keep CasADi's sparse LU
            "linear_solver": "csparse" if s.linear_solver == "klu" else s.linear_solver,
            "max_num_steps": 200000,
            "calc_ic": False,  # z0 is consistent: rest equilibrium, then carried across calls
            "max_order": 5,
            "suppress_algebraic": True,  # ring sums follow from x: error control on x only
        }

    def integrator(self, taus, fast_sensitivities=False, differentiable=True) -> ca.Function:
        """IDAS on τ ∈ [0, 1] with outputs at ``taus`` (built once per output grid).

        ``differentiable`` False: for numbers only (cycles, wear blocks), on the model's
        :attr:`~jbopt.model.BearingModel.simulation_dae` (the same DAE without a local elastic
        compliance; with one, its cheaper Jacobian); True: on ``model.dae``, whose derivatives
        the optimiser's and the design sensitivities' chains take.

        ``fast_sensitivities``: forward sensitivities by Newton on the augmented system with the
        state's own Jacobian (block diagonal), without IDAS's second-order term, which costs a
        second derivative of the DAE in every iteration. The optimiser's chain uses it: 2.6x to
        4.5x faster on the rig's own grid (4 pieces, two ramps measured), the gradient within
        the integration error (docs/speed.md). The design sensitivities keep the exact
        Newton: without it the corrector fails at the rest state at rtol 1e-8 (measured)."""
        dae = self.model.dae if differentiable else self.model.simulation_dae
        key = (tuple(float(t) for t in taus), bool(fast_sensitivities), dae is self.model.dae)
        if key not in self._integrators:
            opts = self.integrator_options()
            if fast_sensitivities:
                # a stalled corrector should fail early and hand over to the exact one: a
                # whole start-stop cycle takes 1300-3400 steps on 48x4 ... 64x16
                opts.update(second_order_correction=False, max_num_steps=20000)
            with quiet_stdout():
                self._integrators[key] = ca.integrator(
                    "segment", "idas", dae, 0.0, list(key[0]), opts)
        return self._integrators[key]

    def simulation_integrator(self, taus):
        """What :meth:`step` integrates with, for numbers only: the integrator on
        ``simulation_dae`` (:meth:`integrator` with ``differentiable=False``), or with
        ``[solver] linear_solver = "klu"`` SUNDIALS' IDAS with KLU (:mod:`jbopt.klu`), built once
        per model. Either is called as ``F(x0=, z0=, p=)`` and has ``F.stats()``."""
        s = self.model.problem.solver
        if s.linear_solver != "klu":
            return self.integrator(taus, differentiable=False)
        if self._klu is None:
            from jbopt.klu import KluIntegrator

            opts = self.integrator_options()
            self._klu = KluIntegrator(self.model.simulation_dae, s.rtol, s.atol,
                                      max_num_steps=opts["max_num_steps"],
                                      max_order=opts["max_order"])
        return self._klu.at(taus)

    @property
    def rest_function(self) -> ca.Function:
        """u = [film pressures/P, q, z], p → (residual, Jacobian, gap, elastic residual) at rest."""
        if self._rest is None:
            self._rest = self.model.rest_function()
        return self._rest

    @property
    def steady_function(self) -> ca.Function:
        """u = [film contents, q, z], w, p → (residual, Jacobian) at constant speed."""
        if self._steady is None:
            self._steady = self.model.steady_function()
        return self._steady

    @functools.cached_property
    def film_residual(self) -> ca.Function:
        """u = [film contents, q], w, p → (film residual, force balance) of the rigid film at a
        fixed journal position (jbopt.equilibrium_functions)."""
        from jbopt.equilibrium_functions import film_residual_function

        return film_residual_function(self.model)

    @functools.cached_property
    def film_jacobian(self) -> ca.Function:
        """As :attr:`film_residual`, with both Jacobians with respect to u."""
        from jbopt.equilibrium_functions import film_jacobian_function

        return film_jacobian_function(self.model)

    @property
    def newtonian(self) -> "Simulator":
        """The simulator of the same bearing with the low-shear, ambient-pressure viscosity and
        rigid surfaces (where the steady solver starts a non-Newtonian or elastic solve)."""
        if self._newtonian is None:
            self._newtonian = Simulator.of(self.model.newtonian_variant())
        return self._newtonian

    # -- integration -------------------------------------------------------------------------
    def step(self, x, z, pv, taus):
        """One IDAS call from (x, z) with parameters pv: (xf, zf, qf) at ``taus`` (numbers);
        IDAS errors propagate as RuntimeError."""
        F = self.simulation_integrator(taus)
        with quiet_stdout():
            out = F(x0=x, z0=z, p=pv)
        return F, tuple(np.asarray(out[k]) for k in ("xf", "zf", "qf"))

    def integrate(self, x, z, segments, *, pieces, wear_depth=None, t0=0.0, on_piece=None,
                  keep_going=None, drive_power_limit=_MODEL_PROBLEM) -> Trajectory:
        """Integrate ``segments`` (jbopt.profile.Segment) from (x, z) at time t0 [s].

        ``pieces(segment)`` gives the calls a segment is split into, as (τ_a, τ_b, taus):
        the state and quadratures are carried across exactly. ``on_piece(t, x)`` is called after
        each piece with its end time [s] and state (progress); ``keep_going()`` False stops
        early. An IDAS failure ends the samples there and is recorded in ``Trajectory.failure``.
        ``drive_power_limit`` [W] (None: none) caps the torque-driven pieces; by default the
        model's problem's. A study that reuses one model across cycles passes its own.
        """
        m = self.model
        if drive_power_limit is _MODEL_PROBLEM:
            drive_power_limit = m.problem.cycle.drive_power_limit
        wear = m.shell_wear if wear_depth is None else np.asarray(wear_depth, float)
        tr = Trajectory([t0], [np.asarray(x).ravel()], [np.asarray(z).ravel()],
                        [np.zeros(m.layout.n_q)], [m.parameters(wear_depth=wear)],
                        [segments[0].phase], [0.0])
        t, qacc = t0, np.zeros(m.layout.n_q)
        for seg in segments:
            seg_stats = _new_counters(phase=seg.phase, t_start=t, t_end=t, cpu_time=0.0)
            tr.stats["segments"].append(seg_stats)
            # a torque-driven piece under the drive's power limit runs in chunks of the
            # largest constant torque that keeps |T|·ω ≤ P (jbopt.profile.driven_chunks)
            for piece, taus in ((c, taus) for a, b, taus in pieces(seg) for c in driven_chunks(
                    seg, a, b, lambda: x[m.layout.speed] * m.speed_ref,
                    m.problem.shaft.polar_inertia, drive_power_limit)):
                pv = self._piece_parameters(piece, t, wear)
                cpu0 = time.process_time()
                try:
                    calls = [(piece, pv, self.step(x, z, pv, taus))]
                except RuntimeError as err:
                    calls, failed = self._split_retry(x, z, piece, taus, t, wear, err)
                    if failed is not None:
                        seg_stats["cpu_time"] += time.process_time() - cpu0
                        tr.failure = failed
                        return tr
                seg_stats["cpu_time"] += time.process_time() - cpu0
                for part, pv, (F, (xf, zf, qf)) in calls:
                    _count_call(tr.stats, seg_stats, stats=F.stats())
                    for i, tau in enumerate(taus):
                        tr.t.append(t + part.duration * tau)
                        tr.x.append(xf[:, i])
                        tr.z.append(zf[:, i])
                        tr.q.append(qacc + qf[:, i])
                        tr.p.append(pv)
                        tr.phase.append(seg.phase)
                        tr.tau.append(tau)
                    x, z = xf[:, -1], zf[:, -1]
                    qacc = qacc + qf[:, -1]
                    t += part.duration
                seg_stats["t_end"] = t
                if on_piece is not None:
                    on_piece(t, x)
                if keep_going is not None and not keep_going():
                    return tr
        return tr

    def _piece_parameters(self, piece, t, wear):
        """The parameter vector of one IDAS call: ``piece`` (a Segment) from time t [s]."""
        return self.model.parameters(
            duration=piece.duration, accel_start=piece.accel_start, accel_end=piece.accel_end,
            drive_torque=piece.drive_torque, torque_driven=piece.torque_driven, t_start=t,
            wear_depth=wear)

    def _split_retry(self, x, z, piece, taus, t, wear, err):
        """After a failed IDAS call on ``piece``: the same piece again as RETRY_SPLIT fresh calls
        in a row, each restarting IDAS at first order with a small step. Returns ([(part, pv,
        step result)], None), or ([], (t, part, error)) of the call that failed (the first
        one's if Ctrl-C aborted it or it failed otherwise than in RETRIED: no retry then; a
        call that ran out of steps, IDA_TOO_MUCH_WORK, would only run out again, slower).

        Why: IDAS gives up a step after 10 corrector convergence failures, and CasADi's IDAS
        cannot raise that limit. Measured on the robustness study's 76.8 N, 1 mPa·s rig on
        656x10 (docs/study.md): its ramp-down fails at 8700 rpm in one call, as 4 calls, and
        passes as 16 (410 steps, about the KLU integrator's 430, which allows 100 failures)."""
        if interrupt.requested() or not any(code in str(err) for code in RETRIED):
            return [], (t, piece, err)
        calls = []
        for i in range(RETRY_SPLIT):
            part = piece.chunk(i / RETRY_SPLIT, (i + 1) / RETRY_SPLIT)
            pv = self._piece_parameters(part, t, wear)
            try:
                calls.append((part, pv, result := self.step(x, z, pv, taus)))
            except RuntimeError as failure:
                return [], (t, part, failure)
            _, (xf, zf, _) = result
            x, z, t = xf[:, -1], zf[:, -1], t + part.duration
        return calls, None

    def __str__(self) -> str:
        return (f"Simulator of {self.model.problem.name!r} on {self.model.grid}: "
                f"{len(self._integrators)} integrator(s) built")
