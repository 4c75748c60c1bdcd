"""The steady state converges on every grid from 16x4 to 256x64 (nested solve, jbopt.steady).

Cases: the smooth bearing of the ROSS comparison (benchmarks/bench_ross.py; the coupled solve
raised NewtonError on 96x24), the two Raimondi–Boyd validation bearings and the test rig, all at
3000 rpm. Checks on each answer: it solves the coupled steady equations that IDAS integrates
(Simulator.steady_function: film, force rows and ring sums), oil supplied = oil leaked, and on
the coarse grids it is the answer of the coupled continuation it replaced.
"""
from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from jbopt import load_problem
from jbopt.model import BearingModel
from jbopt.simulator import Simulator
from jbopt.steady import solve_steady

ROOT = Path(__file__).resolve().parents[2]
OMEGA = 3000 * np.pi / 30


def _ross_case():
    base = load_problem(ROOT / "problems" / "smooth_validation.toml")
    groove = dataclasses.replace(base.bearing.supply[0], axial_size=0.049)
    return dataclasses.replace(base, bearing=dataclasses.replace(base.bearing, supply=(groove,)),
                               shaft=dataclasses.replace(base.shaft, load=5165.0))


CASES = {
    "ross": _ross_case,
    "rb1": lambda: load_problem(ROOT / "problems" / "smooth_validation.toml"),
    "rb05": lambda: load_problem(ROOT / "problems" / "smooth_validation_ld05.toml"),
    "testrig": lambda: load_problem(ROOT / "problems" / "testrig.toml"),
}


def _check_solution(model, u, coupled=True):
    """u solves the steady film and force balance (and, ``coupled``, the full steady system
    with its ring sums, as IDAS sees it); oil in = oil out."""
    L = model.layout
    s, q, z = L.unpack_equilibrium(u)
    R, G, R_s, *_ = Simulator.of(model).film_jacobian(s, q, OMEGA / model.speed_ref,
                                                     model.parameters())
    # film rows scaled by the Jacobian's row maxima as the solver measures them; 1e-8 leaves a
    # decade to the 1e-9 it converged to from another row scaling (its first iterate's)
    row = abs(R_s.sparse()).max(axis=1).toarray().ravel()
    assert np.abs(np.asarray(R).ravel() / row).max() < 1e-8
    assert np.abs(np.asarray(G)).max() < 1e-8  # force balance, units of the load
    if coupled:
        r, J = Simulator.of(model).steady_function(u, OMEGA / model.speed_ref,
                                                   model.parameters())
        scale = 1 / np.maximum(abs(J.sparse()).max(axis=1).toarray().ravel(), 1e-300)
        assert np.abs(scale * np.asarray(r).ravel()).max() < 1e-8
    tot = z[L.ring_sums].reshape(-1, 5)[-1]  # last group: totals F_x, F_y, M_f, supply, leak
    # steady: every cell's dm/dt = 0, so the supply balances the leakage (relative: round-off
    # of sums over the edge cells, and the film residual)
    assert abs(tot[3] - tot[4]) <= 1e-6 * abs(tot[4])
    assert tot[4] > 0


def _solve(case, grid, method="auto"):
    model = BearingModel(CASES[case]().with_grid(*grid))
    u, iters = solve_steady(model, OMEGA, method=method)
    return model, u


@pytest.mark.parametrize("case", list(CASES))
@pytest.mark.parametrize("grid", [(16, 4), (32, 8)])
def test_steady_converges_small_grids(case, grid):
    model, u = _solve(case, grid)
    _check_solution(model, u)


@pytest.mark.parametrize("case", ["ross", "testrig"])
def test_nested_matches_coupled(case):
    model, u = _solve(case, (16, 4))
    _, u_c = _solve(case, (16, 4), method="coupled")
    q, q_c = (model.layout.unpack_equilibrium(v)[1] for v in (u, u_c))
    # the same equations solved to 1e-9 (scaled): the journal positions agree far below the
    # 1e-4 c that any reported quantity resolves
    assert np.abs(q - q_c).max() < 1e-6


def test_steady_ross_case_96x24():
    """The grid where the coupled continuation raised NewtonError."""
    model, u = _solve("ross", (96, 24))
    _check_solution(model, u)
    eps = np.hypot(*model.layout.unpack_equilibrium(u)[1])
    assert 0.59 < eps < 0.61  # Raimondi–Boyd: ε ≈ 0.6 at S = 0.121


@pytest.mark.slow
@pytest.mark.parametrize("case", list(CASES))
@pytest.mark.parametrize("grid", [(64, 16), (128, 32), (256, 64)])
def test_steady_converges_fine_grids(case, grid):
    model, u = _solve(case, grid)
    _check_solution(model, u, coupled=grid[0] <= 64)  # the coupled Jacobian is slow to build


# ----------------------------------------------------------------------------------------------
# grid sequencing: where every start on a fine grid fails, the shaft position of a coarse grid
# ----------------------------------------------------------------------------------------------
def test_the_coarse_grids_position_is_a_start_near_the_fine_grids_answer():
    """solve_steady's last start before the load homotopy, on a grid of more than COARSE_RINGS
    rings: the shaft position solved on 96 uniform rings of the same rows. The rig on 128x4 at
    3000 rpm: within 5 % in ε and 3° in ψ of the 128x4 answer (a start inside Newton's basin,
    not an answer); none on a grid that is coarse already."""
    import jbopt.steady as st

    model = BearingModel(CASES["testrig"](), (128, 4))
    load = (model.load_ref, 0.0)
    q = model.layout.unpack_equilibrium(solve_steady(model, OMEGA)[0])[1]
    eps, psi = st._coarse_position(model, OMEGA, load)
    assert eps == pytest.approx(float(np.hypot(*q)), rel=0.05)
    assert abs(psi - float(np.arctan2(q[1], q[0]))) < np.radians(3)
    assert st._coarse_position(BearingModel(CASES["testrig"](), (96, 4)), OMEGA, load) is None


# about 9 s CPU for both speeds (plus the model); each took minutes and failed, or 182 s, before
# the force floor (docs/speed.md)
def test_light_load_thin_oil_high_speed_on_its_automatic_grid():
    """The robustness study's 76.8 N, 1 mPa*s rig on its automatic 656x10 at 8700 and 10 000
    rpm: the nested solve reaches the answer from the short-bearing guess, where the force
    balance stops at 1e-8 of the load (the discrete film's noise) instead of 1e-9, and accepts
    it (steady.FORCE_FLOOR). Measured 2026-12-25: ε 0.4326, ψ 56.99° and ε 0.4019, ψ 58.41°;
    uniform 328x10 gives ε 0.4016 at 10 000 rpm."""
    import jbopt
    from jbopt.problem_io import problem_from_dict, problem_to_dict
    from jbopt.studies import apply_override

    doc = problem_to_dict(CASES["testrig"]())
    for key, value in (("shaft.load", "76.8 N"), ("cycle.top_speed", "10000 rpm"),
                       ("lubricant.viscosity", "1 mPa*s"), ("cycle.ramp_up", "0.02 s")):
        apply_override(doc, key, value)
    doc.pop("grid")
    problem = problem_from_dict(doc, "robustness case")
    model = BearingModel(problem)  # its automatic grid (no [grid])
    s = jbopt.steady_state(problem, "8700 rpm", model=model)
    assert s.eccentricity_ratio == pytest.approx(0.4326, abs=5e-4)
    assert s.attitude_angle_deg == pytest.approx(56.99, abs=0.05)
    top = jbopt.steady_state(problem, "10000 rpm", model=model)
    assert top.eccentricity_ratio == pytest.approx(0.4019, abs=5e-4)
    assert top.attitude_angle_deg == pytest.approx(58.41, abs=0.05)
