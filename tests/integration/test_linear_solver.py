"""solver.linear_solver: every accepted value integrates a cycle in IDAS, to the same result
(CasADi's plugins to rounding; IDAS with KLU, a different IDAS, to the integration tolerance)."""
from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from jbopt import load_problem
from jbopt.cycle import simulate_cycle
from jbopt.problem import CASADI_LINEAR_SOLVERS

ROOT = Path(__file__).resolve().parents[2]


def test_every_linear_solver_integrates_the_same_cycle():
    rig = load_problem(ROOT / "problems" / "testrig.toml")
    runs = {}
    for name in CASADI_LINEAR_SOLVERS:
        problem = dataclasses.replace(rig, solver=dataclasses.replace(rig.solver,
                                                                      linear_solver=name))
        runs[name] = simulate_cycle(problem, (16, 4))
        assert runs[name].summary["complete"]
    ref = runs["csparse"].summary
    for name, run in runs.items():
        for key in ("wear_volume_start_up", "wear_volume_stopping", "friction_energy",
                    "max_drive_torque"):
            # LU and QR solve the same Newton systems: they differ by rounding only (1e-12
            # measured on 16x4; IDAS's step choices would amplify a real difference to rtol)
            assert run.summary[key] == pytest.approx(ref[key], rel=1e-9), (name, key)


def test_the_linear_solver_reaches_idas():
    """The value is passed to IDAS: a plugin CasADi does not have fails the integrator setup
    (the Solver check is bypassed here on purpose), so the runs above did use csparse and qr."""
    rig = load_problem(ROOT / "problems" / "testrig.toml")
    solver = dataclasses.replace(rig.solver)
    object.__setattr__(solver, "linear_solver", "no_such_plugin")
    problem = dataclasses.replace(rig)
    object.__setattr__(problem, "solver", solver)
    with pytest.raises(Exception, match="no_such_plugin"):
        simulate_cycle(problem, (8, 2))


# ----------------------------------------------------------------------------------------------
# the order of the film states (FilmGrid.state_order): the LU's column order
# ----------------------------------------------------------------------------------------------
def test_state_order_is_a_nested_dissection_of_the_free_cells():
    """Every free cell once, ring by ring, each ring's cells in axial order; the rings at θ
    index 0 and N_c/2 last, each half's middle ring after its two halves (a separator)."""
    from jbopt.grid import FilmGrid

    rig = load_problem(ROOT / "problems" / "testrig.toml")
    g = FilmGrid.from_problem(rig, (16, 4))
    order = g.state_order
    assert sorted(order.tolist()) == g.free_cells.tolist()
    rings = list(dict.fromkeys((order // g.axial).tolist()))
    with_states = set((g.free_cells // g.axial).tolist())  # rings not wholly groove
    # 16 rings: halves 1..7 and 9..15, each split at its middle ring (4 and 12), then 0 and 8
    expected = [1, 2, 3, 5, 6, 7, 4, 9, 10, 11, 13, 14, 15, 12, 0, 8]
    assert rings == [r for r in expected if r in with_states]
    for r in rings:  # axial order within a ring
        cells = order[order // g.axial == r]
        assert np.all(np.diff(cells) > 0)


def test_a_cycle_does_not_depend_on_the_state_order(monkeypatch):
    """The order only permutes the Newton matrix (every stage maps states to cells through
    BearingModel.state_cells): the cycle in ring order is the same to rounding, amplified by
    IDAS's step choices (measured 1e-10 on 64x16 and the rig's grid; rel 1e-8 here)."""
    from jbopt.grid import FilmGrid
    from jbopt.model import BearingModel

    rig = load_problem(ROOT / "problems" / "testrig.toml")
    nested = BearingModel(rig, (16, 4))
    monkeypatch.setattr(FilmGrid, "state_order", property(lambda g: g.free_cells))
    ring = BearingModel(rig, (16, 4))
    assert not np.array_equal(nested.state_cells, ring.state_cells)
    a, b = simulate_cycle(rig, model=nested).summary, simulate_cycle(rig, model=ring).summary
    for key in ("wear_volume_start_up", "wear_volume_stopping", "friction_energy",
                "lift_off_speed", "max_wear_depth", "mass_balance_error"):
        assert a[key] == pytest.approx(b[key], rel=1e-8, abs=1e-15), key


# ----------------------------------------------------------------------------------------------
# "klu": the simulations on SUNDIALS' IDAS with KLU (jbopt.klu, the optional pybammsolvers)
# ----------------------------------------------------------------------------------------------
def _with_solver(problem, **changes):
    return dataclasses.replace(problem, solver=dataclasses.replace(problem.solver, **changes))


def test_klu_is_refused_with_a_way_out_when_pybammsolvers_is_missing(monkeypatch):
    import importlib.metadata

    from jbopt.schema import ProblemError

    rig = load_problem(ROOT / "problems" / "testrig.toml")
    real = importlib.metadata.version

    def installed(found):
        def version(name):
            if name != "pybammsolvers":
                return real(name)
            if found is None:
                raise importlib.metadata.PackageNotFoundError(name)
            return found
        return version

    for found in (None, "0.11.1"):  # missing; too old for the interface jbopt.klu calls
        monkeypatch.setattr(importlib.metadata, "version", installed(found))
        with pytest.raises(ProblemError,
                           match=r"solver\.linear_solver.*klu.*>= 0\.14\.1.*jbopt\[klu\]"):
            _with_solver(rig, linear_solver="klu")
    monkeypatch.setattr(importlib.metadata, "version", installed("0.14.1"))
    assert _with_solver(rig, linear_solver="klu").solver.linear_solver == "klu"
    monkeypatch.undo()
    with pytest.raises(ProblemError, match='"csparse".*"qr".*"klu"'):
        _with_solver(rig, linear_solver="umfpack")


def test_klu_and_csparse_meet_a_tight_reference_alike():
    """The two IDAS (CasADi's, and SUNDIALS 7 in pybammsolvers) choose their own steps, so they
    agree to the integration error, not to rounding. Each is held to the same standard: the
    start-up of the rig on 16x4 against CasADi's IDAS at rtol 1e-6, atol 1e-9 (100x tighter).
    Measured on four start-ups (16x4 and 48x4 graded at 600 rad/s², 48x4 at 1850, 32x8 at
    157), the largest errors over the outputs: start-up wear csparse 4.3e-4 … 7.0e-4, KLU
    2.6e-4 … 1.2e-3 (relative); eccentricity ratio csparse 7e-5 … 4.1e-4, KLU 3.9e-5 … 1.1e-3
    (its outputs interpolated between steps, jbopt.klu). Which integrator is closer changes
    from case to case (the step sequence). 3e-3 on the wear and 2e-3 on the eccentricity: about
    twice the largest error measured."""
    pytest.importorskip("pybammsolvers")
    import casadi as ca

    from jbopt.klu import KluIntegrator
    from jbopt.model import BearingModel
    from jbopt.simulator import Simulator
    from jbopt.steady import rest_equilibrium

    rig = load_problem(ROOT / "problems" / "testrig.toml")
    model = BearingModel(rig, (16, 4))
    x, z = rest_equilibrium(model)
    pv = model.parameters(duration=0.5, accel_start=600.0)
    taus = tuple(np.linspace(0.1, 1.0, 10))
    sim = Simulator.of(model)
    opts = {**sim.integrator_options(), "reltol": 1e-6, "abstol": 1e-9}
    ref = ca.integrator("ref", "idas", model.simulation_dae, 0.0, list(taus), opts)(
        x0=x, z0=z, p=pv)
    runs = {"csparse": sim.integrator(taus, differentiable=False)(x0=x, z0=z, p=pv),
            "klu": KluIntegrator(model.simulation_dae, rig.solver.rtol,
                                 rig.solver.atol).solve(x, z, pv, taus)}
    L = model.layout
    shaft = np.r_[np.arange(L.n_x)[L.eccentricity], np.arange(L.n_x)[L.speed]]
    for name, run in runs.items():
        xf, qf = np.asarray(run["xf"]), np.asarray(run["qf"])
        wear, wear_ref = qf[0], np.asarray(ref["qf"])[0]
        assert np.allclose(wear, wear_ref, rtol=3e-3, atol=0), (name, wear / wear_ref - 1)
        assert np.max(np.abs(xf[shaft] - np.asarray(ref["xf"])[shaft])) < 2e-3, name


def test_a_cycle_on_klu_counts_its_steps_and_meets_a_tight_reference():
    """simulate_cycle and wear blocks through Simulator.step on KLU: IDAS's counters reach the
    summary, and the cycle's outputs meet the cycle at rtol 1e-6, atol 1e-9 (csparse) as
    csparse's own do. Measured on 16x4 and on the rig's 48x4: start-up wear csparse +8.0e-4 and
    -6.6e-4, KLU -1.5e-3 on both; lift-off speed within 1.1e-4 for both. 3e-3 and 3e-4: twice
    the largest. (The stopping wear, ~1e-19 m³, is at the integrator's noise on either:
    -4.2 … +0.4 %, docs/optimise.md "Known limits"; not compared.)"""
    pytest.importorskip("pybammsolvers")
    from jbopt.wear import grow_wear

    rig = load_problem(ROOT / "problems" / "testrig.toml")
    ref = simulate_cycle(_with_solver(rig, rtol=1e-6, atol=1e-9), (16, 4)).summary
    for name in ("csparse", "klu"):
        run = simulate_cycle(_with_solver(rig, linear_solver=name), (16, 4)).summary
        assert run["complete"] and run["idas"]["calls"] > 10, name
        assert run["idas"]["n_steps"] > 100 and run["idas"]["n_jacobian_evals"] > 0, name
        assert run["wear_volume_start_up"] == pytest.approx(ref["wear_volume_start_up"],
                                                            rel=3e-3), name
        assert run["lift_off_speed"] == pytest.approx(ref["lift_off_speed"], rel=3e-4), name
    wear = grow_wear(_with_solver(rig, linear_solver="klu"), 100, grid=(16, 4), max_blocks=2)
    assert wear.max_wear_depth[-1] > 0 and np.all(np.isfinite(wear.max_wear_depth))


def test_a_klu_failure_names_idas_and_why():
    """An IDAS failure inside KLU's integrator is a RuntimeError (what Simulator.integrate
    records as the cycle's failure), with SUNDIALS' reason, never a crash or a NaN result."""
    pytest.importorskip("pybammsolvers")
    from jbopt.klu import KluIntegrator
    from jbopt.model import BearingModel
    from jbopt.steady import rest_equilibrium

    rig = load_problem(ROOT / "problems" / "testrig.toml")
    model = BearingModel(rig, (8, 2))
    x, z = rest_equilibrium(model)
    pv = model.parameters(duration=0.5, accel_start=600.0)
    pv[:] = np.nan
    with pytest.raises(RuntimeError, match=r"IDAS \(KLU\) failed.*IDA_"):
        KluIntegrator(model.simulation_dae, 1e-4, 1e-7).solve(x, z, pv, (0.5, 1.0))
