"""Optimal ramps (jbopt.optimise): gradients against finite differences, the optimum against the
linear ramp and hand-made ramps of the same duration, its independent re-simulation, and the
infeasible requests that must be refused before Ipopt.

Small grids (12x4) and 2–3 segments: the whole module runs in a few minutes on two cores.
"""
from __future__ import annotations

import dataclasses
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from jbopt import load_problem
from jbopt.model import BearingModel
from jbopt.optimise import (breakaway_torque, optimise_ramp, ramp_chain, wear_of_profile)

ROOT = Path(__file__).resolve().parents[2]
GRID = (12, 4)


@pytest.fixture(scope="module")
def rig():
    return load_problem(ROOT / "problems" / "testrig.toml")


@pytest.fixture(scope="module")
def model(rig):
    return BearingModel(rig, GRID)


# ----------------------------------------------------------------------------------------------
# gradients: IDAS forward sensitivities vs central differences
# ----------------------------------------------------------------------------------------------
def test_gradients_match_central_differences(rig):
    """d(wear, drive torques)/du from forward sensitivities against central differences.

    Tolerance: a central difference with step h has truncation error ~h²·f'''/6 and a noise
    error ~ε/h, where ε is the integrator's error in f: the step selection changes with u, so f
    is only ε-smooth. Measured on this chain at rtol 1e-7 (tightened here, for the test only;
    1e-8 makes the sensitivity integrator fail its error test at t = 0): the difference quotient
    of the wear moves by 3 % between h = 3e-3 and 1e-3 (noise ε/h dominates), by 0.2 % at
    h = 1e-2, where the truncation term is still ~1e-4. So h = 1e-2, and agreement to 5e-3 of
    the largest entry of each row. (At the default rtol 1e-4 the noise would swamp the quotient:
    finite differences are useless there, which is why the optimiser uses sensitivities.)
    """
    tight = dataclasses.replace(rig, solver=dataclasses.replace(rig.solver, rtol=1e-7))
    m = BearingModel(tight, GRID)
    chain, a_ref, _ = ramp_chain(m, 2, samples_per_segment=3)
    u = ca.MX.sym("u", 2)
    w, _, tq = chain(u)
    out = ca.vertcat(w * 1e14, tq)
    jac = ca.Function("chain_jacobian", [u], [ca.jacobian(out, u)])
    fun = ca.Function("fun", [u], [out])
    u0 = np.array([1.6, 0.4])  # front-loaded, still reaches top speed (Σ u = 2)
    J = np.asarray(jac(u0))
    h = 1e-2
    fd = np.column_stack([
        (np.asarray(fun(u0 + h * e)) - np.asarray(fun(u0 - h * e))).ravel() / (2 * h)
        for e in np.eye(2)])
    scale = np.maximum(np.abs(fd).max(axis=1, keepdims=True), 1e-12)
    err = np.abs(J - fd) / scale
    assert err.max() < 5e-3, f"max scaled gradient error {err.max():.2e}"
    # the wear gradient is a real signal, not round-off
    assert np.abs(fd[0]).max() > 1e-3 * abs(float(fun(u0)[0]))


# ----------------------------------------------------------------------------------------------
# the optimum
# ----------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def optimum(rig, model):
    return optimise_ramp(rig, segments=3, model=model, samples_per_segment=12, progress=False,
                         ipopt_options={"max_iter": 15})


def test_optimum_reduces_wear_and_honours_constraints(optimum, rig):
    o = optimum
    assert o.wear_volume < o.baseline_wear_volume
    assert o.wear_reduction > 0.05  # front-loading a 3-piece ramp avoids a large share
    dt = np.diff(o.times)
    assert np.sum(o.accelerations * dt) == pytest.approx(rig.cycle.top_speed, rel=1e-6)
    assert np.all(o.speed_profile >= -1e-9)
    assert np.all(o.drive_torque <= o.torque_limit * (1 + 1e-5))
    assert o.iterations >= 1 and o.cpu_time > 0
    assert len(o.segments) == 3 + 3  # 3 ramp pieces, hold, ramp down, rest
    # the optimum front-loads the acceleration (through mixed lubrication fast)
    assert o.accelerations[0] > o.accelerations[-1]


def test_resimulation_agrees_with_the_optimiser(optimum):
    """simulate_cycle samples differently (clustered chunks): agreement to the integrator
    tolerance (rtol 1e-4 per step, accumulated over the cycle), here 1 %."""
    rs = optimum.resimulated
    assert rs["complete"]
    assert abs(rs["relative_difference"]) < 1e-2


@pytest.mark.xfail(strict=True, reason="known gap: the torque path constraint is enforced at the "
                   "optimiser's samples only; a narrow mixed-lubrication friction peak (~1.25 N m "
                   "at ~650 rpm, t ~ 0.04 s) falls between them: re-simulated 10.24 N m with 4 "
                   "samples per segment, 10.22 N m with 12 (measured). Needs adaptive sampling or "
                   "a margin (docs/optimise.md, Known limits)")
def test_resimulated_drive_torque_within_the_limit(optimum):
    assert optimum.resimulated["max_drive_torque_resimulated"] <= optimum.torque_limit * 1.01


def test_optimum_beats_hand_made_ramps(optimum, rig, model):
    """Compared on the same simulator (simulate_cycle) at the same duration."""
    a_lin = rig.cycle.top_speed / rig.cycle.ramp_up
    mine = optimum.resimulated["phase_wear_volume"]
    for shape in ([1, 1, 1], [1.5, 1.0, 0.5], [1.8, 0.6, 0.6], [0.5, 1.0, 1.5]):
        shape = np.asarray(shape, float)
        shape *= 3 / shape.sum()
        other = wear_of_profile(rig, shape * a_lin, model=model)
        assert mine <= other * (1 + 2e-3), f"hand-made {shape}: {other:.4g} < optimum {mine:.4g}"


# ----------------------------------------------------------------------------------------------
# infeasible requests: ValueError before Ipopt, naming the field and the smallest feasible value
# ----------------------------------------------------------------------------------------------
def test_torque_limit_below_breakaway_is_refused(rig):
    mu_wr = breakaway_torque(rig)
    with pytest.raises(ValueError, match=r"torque_limit = 0\.5 N m: below the breakaway torque "
                                         rf"mu\*W\*R = {mu_wr:.4g} N m"):
        optimise_ramp(rig, 2, GRID, torque_limit=0.5, progress=False)


def test_ramp_time_too_short_is_refused_with_the_bound(rig):
    J, w = rig.shaft.polar_inertia, rig.cycle.top_speed
    with pytest.raises(ValueError, match=rf"ramp_time = 0\.05 s: too short.*{J * w / 10:.4g} s"):
        optimise_ramp(rig, 2, GRID, ramp_time=0.05, torque_limit=10, progress=False)


def test_ramp_time_below_the_fastest_ramp_is_refused(rig, model):
    """Between the rigorous bound J·ω/T_max and the fastest ramp: found by one simulation."""
    J, w = rig.shaft.polar_inertia, rig.cycle.top_speed
    t = 1.01 * J * w / 10
    with pytest.raises(ValueError, match=r"ramp_time = .*the fastest start-up ramp .* takes "
                                         r"0\.1\d+ s, the smallest feasible ramp time"):
        optimise_ramp(rig, 2, model=model, ramp_time=t, torque_limit=10, progress=False)


@pytest.mark.parametrize("kw, field", [
    (dict(accel_bounds=(0, 100)), r"accel_bounds.*smallest feasible upper bound is 628\.3"),
    (dict(phase="sideways"), r"phase = 'sideways'"),
    (dict(objective="noise"), r"objective = 'noise'"),
    (dict(segments=0), r"segments = 0"),
])
def test_bad_arguments_name_the_field(rig, kw, field):
    args = dict(segments=2, grid=GRID, progress=False)
    args.update(kw)
    with pytest.raises(ValueError, match=field):
        optimise_ramp(rig, **args)
