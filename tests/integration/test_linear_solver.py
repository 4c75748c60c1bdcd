"""solver.linear_solver: every accepted value integrates a cycle in IDAS, to the same result."""
from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from jbopt import load_problem
from jbopt.cycle import simulate_cycle
from jbopt.problem import LINEAR_SOLVERS

ROOT = Path(__file__).resolve().parents[2]


def test_every_linear_solver_integrates_the_same_cycle():
    rig = load_problem(ROOT / "problems" / "testrig.toml")
    runs = {}
    for name in LINEAR_SOLVERS:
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
