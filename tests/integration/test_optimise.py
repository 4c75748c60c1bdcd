"""Optimal ramps (jbopt.optimise): gradients against finite differences, the optimum against the
linear, the fastest and hand-made ramps of the same duration (all re-simulated independently),
its constraints at re-simulation, stopping and both phases, the trade-off study, and the
infeasible requests that must be refused before Ipopt.

Small grids (12x4) and 2–3 pieces: each forward-sensitivity direction costs ~25 integrations of
the ramp (docs/optimise.md, benchmark), so the module takes about a minute on two cores.
"""
from __future__ import annotations

import dataclasses
import json

import casadi as ca
import numpy as np
import pytest

from jbopt.model import BearingModel
from jbopt.optimise import (
    MIN_DURATION,
    TORQUE_ROUNDOFF,
    RampNLP,
    RampRequest,
    TradeOff,
    baseline_cycle,
    breakaway_torque,
    compare_ramps,
    optimise_ramp,
    plot_tradeoff,
    ramp_chain,
    tradeoff,
)
from jbopt.simulator import Simulator

GRID = (12, 4)
# simulate_cycle's start-up wear at the problem's rtol 1e-4 against rtol 1e-6, measured on 12x4
# for the seven hand-made and fastest ramps at 0.5 s: |error| 2e-5 .. 8.4e-4 (two-step ramp).
# WEAR_ERR bounds it; two such runs compared can differ by twice that from integration alone.
WEAR_ERR = 1e-3


@pytest.fixture(scope="module")
def model(rig_model):
    return rig_model(GRID)


# ----------------------------------------------------------------------------------------------
# gradients: IDAS forward sensitivities vs central differences
# ----------------------------------------------------------------------------------------------
def test_gradients_match_central_differences(rig):
    """d(wear, speeds)/d(torques, durations) from forward sensitivities against central
    differences, on 12x4 with 2 torque-driven pieces.

    Tolerance: a central difference with step h has truncation error ~h²·f'''/6 and a noise
    error ~ε/h, where ε is the integrator's error in f: the step selection changes with the
    parameters, so f is only ε-smooth. At rtol 1e-7 (tightened here, for the test only) a step of
    1 % of each variable keeps ε/h at ~1e-4 of the entries and the truncation term likewise, so
    agreement to 5e-3 of the largest entry of each row. (At the default rtol 1e-4 the noise would
    swamp the quotient: finite differences are useless there, which is why the optimiser uses
    sensitivities.)
    """
    tight = dataclasses.replace(rig, solver=dataclasses.replace(rig.solver, rtol=1e-7))
    m = BearingModel(tight, GRID)
    chain, _ = ramp_chain(m, 2, samples_per_segment=3)
    x = ca.MX.sym("x", 4)  # [T1, T2] N m, [d1, d2] s
    o = chain(x[:2], x[2:])
    out = ca.vertcat(o[0] * 1e14, o[3], o[2])  # wear, speed samples, friction energy
    jac = ca.Function("chain_jacobian", [x], [ca.jacobian(out, x)])
    fun = ca.Function("fun", [x], [out])
    # 9 N m for 20 ms, then 3 N m: the knot falls inside the mixed regime (lift-off ~30 ms), so
    # every entry of the wear row is a real signal (with the knot after lift-off dW/dd1 ~ 0 and
    # only finite-difference noise would be compared)
    x0 = np.array([9.0, 3.0, 0.02, 0.3])
    Jx = np.asarray(jac(x0))
    steps = 1e-2 * np.abs(x0)
    fd = np.column_stack([
        (np.asarray(fun(x0 + h * e)) - np.asarray(fun(x0 - h * e))).ravel() / (2 * h)
        for h, e in zip(steps, np.eye(4))])
    scale = np.maximum(np.abs(fd).max(axis=1, keepdims=True), 1e-12)
    err = np.abs(Jx - fd) / scale
    assert err.max() < 5e-3, f"max scaled gradient error {err.max():.2e}"
    # the wear gradient is a real signal, not round-off: more torque early means less wear
    assert fd[0, 0] < 0 and abs(fd[0, 0]) * 9.0 > 1e-2 * float(fun(x0)[0])


# ----------------------------------------------------------------------------------------------
# the optimum (start-up)
# ----------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def optimum(rig, model):
    return optimise_ramp(rig, segments=3, model=model, progress=False,
                         ipopt_options={"max_iter": 15})


def test_optimum_reduces_wear_and_honours_constraints(optimum, rig):
    o, w = optimum, rig.cycle.top_speed
    assert o.ipopt_status in ("Solve_Succeeded", "Solved_To_Acceptable_Level")
    assert o.wear_volume < o.baseline_wear_volume
    assert o.wear_reduction > 0.05  # full torque through the mixed regime avoids a large share
    assert o.iterations >= 1 and o.cpu_time > 0
    assert len(o.segments) == 3 + 3  # 3 ramp pieces, hold, ramp down, rest
    # the torque bounds are exact (the result is clipped back onto them)
    assert np.all(o.drive_torques >= 0) and np.all(o.drive_torques <= o.torque_limit)
    assert np.sum(o.durations) == pytest.approx(rig.cycle.ramp_up, rel=1e-12)  # float sum
    # end speed: Ipopt's acceptable constraint violation is 1e-5 of the scaled rows
    assert o.speed_profile[-1] == pytest.approx(w, rel=1e-5)
    assert np.all(o.speed_samples >= -1e-5 * w) and np.all(o.speed_samples <= w * (1 + 1e-5))
    # the physics: the first piece runs at the torque limit (the shaft crosses the mixed regime
    # as fast as the drive allows) and lasts beyond lift-off
    assert 0 in o.constraint_activity["torque_limit_active"]  # within ACTIVE_TOL of T_max
    lift_off = o.resimulated["lift_off_speed"] * np.pi / 30
    assert o.speed_profile[1] > lift_off


def test_resimulation_agrees_with_the_optimiser(optimum):
    """simulate_cycle samples differently (its own chunks and output times): agreement to the
    integrator tolerance (rtol 1e-4 per step, accumulated over the cycle), here 1 %."""
    rs = optimum.resimulated
    assert rs["complete"]
    assert abs(rs["relative_difference"]) < 1e-2


def test_resimulated_drive_torque_within_the_limit(optimum):
    """In torque-driven mode the drive torque J·dω/dt + M_f is the piece's torque T_k: the
    re-simulation's drive torque at every one of its samples (and at IDAS's own steps, where it
    is the same parameter) equals T_k up to round-off, so the limit holds to TORQUE_ROUNDOFF."""
    rs, o = optimum.resimulated, optimum
    assert rs["max_drive_torque_resimulated"] <= o.torque_limit * (1 + TORQUE_ROUNDOFF)
    # and it is reached: the limit is active (to ACTIVE_TOL), not merely respected
    assert rs["max_drive_torque_resimulated"] >= o.torque_limit * (1 - 1e-3)
    # no reversal and top speed at the end of the ramp, at re-simulation; 1e-3 of ω_top covers
    # the re-simulation's integration error at rtol 1e-4 over 0.5 s (measured 3e-5)
    w = 314.1592653589793
    assert rs["min_speed_resimulated"] >= 0
    assert rs["end_speed_resimulated"]["start-up"] == pytest.approx(w, rel=1e-3)
    assert rs["max_speed_resimulated"] <= w * (1 + 1e-3)


def test_optimum_beats_the_linear_fastest_and_hand_made_ramps(optimum, rig, model):
    """All re-simulated by simulate_cycle on the same grid at the same ramp duration; only ramps
    that keep the torque limit compete. Tolerance: 2·WEAR_ERR, the integration error of two
    independent simulate_cycle runs of the wear."""
    res = compare_ramps(rig, optimum, model)
    mine = res.pop("optimum")
    assert mine["feasible"]
    feasible = {k: v for k, v in res.items() if v["feasible"]}
    # the comparison is not vacuous: the linear and the fastest ramp and at least 4 shapes
    assert {"linear", "fastest", "s-curve", "fast-then-slow", "exponential"} <= set(feasible)
    for name, other in feasible.items():
        assert mine["wear"] <= other["wear"] * (1 + 2 * WEAR_ERR), \
            f"hand-made {name}: {other['wear']:.5g} < optimum {mine['wear']:.5g}"
    # the optimiser's own numbers: the fastest ramp's wear is reported too
    assert optimum.fastest_ramp_wear_volume == pytest.approx(feasible["fastest"]["wear"],
                                                             rel=1e-12)  # the same simulation


def test_optimum_serialises(optimum, tmp_path):
    d = optimum.to_dict()
    json.dumps(d)  # JSON-ready: no arrays, no NaN
    assert d["segments"][0]["torque_driven"] is True
    assert d["drive_torques"] == pytest.approx(optimum.drive_torques.tolist(), rel=0)


# ----------------------------------------------------------------------------------------------
# stopping and both ramps
# ----------------------------------------------------------------------------------------------
def test_optimal_stop(rig, model):
    """A stop wears where the film collapses, at low speed, and ~1e-5 of what a start wears;
    the optimum must keep the drive's limits at re-simulation and wear less than the linear
    stop."""
    o = optimise_ramp(rig, segments=2, model=model, phase="stopping", progress=False,
                      ipopt_options={"max_iter": 8})
    rs = o.resimulated
    assert np.all(np.abs(o.drive_torques) <= o.torque_limit)
    assert rs["max_drive_torque_resimulated"] <= o.torque_limit * (1 + TORQUE_ROUNDOFF)
    # standstill at the end and no reversal; 1e-3 of ω_top as in the start-up test
    assert abs(rs["end_speed_resimulated"]["stopping"]) <= 1e-3 * rig.cycle.top_speed
    assert rs["min_speed_resimulated"] >= -1e-3 * rig.cycle.top_speed
    # wear at re-simulation below the linear stop's (simulate_cycle both), 2·WEAR_ERR as above
    base = baseline_cycle(rig, o, model=model).summary["wear_volume_stopping"]
    assert rs["phase_wear_volume"] < base * (1 + 2 * WEAR_ERR)
    assert o.wear_volume < o.baseline_wear_volume


# an Ipopt solve of its own, 1.5-6 min on two busy cores: the slow tier (the default tier keeps
# the optimiser end to end: test_optimum_reduces_wear_and_honours_constraints and its module)
@pytest.mark.slow
def test_optimal_start_and_stop_together(rig, model):
    o = optimise_ramp(rig, segments=2, model=model, phase="both", progress=False,
                      ipopt_options={"max_iter": 2})
    rs, w = o.resimulated, rig.cycle.top_speed
    assert o.drive_torques.size == 4 and o.times.size == 6
    assert np.all(o.drive_torques[:2] >= 0) and np.all(np.abs(o.drive_torques) <= o.torque_limit)
    assert rs["max_drive_torque_resimulated"] <= o.torque_limit * (1 + TORQUE_ROUNDOFF)
    ends = rs["end_speed_resimulated"]
    assert ends["start-up"] == pytest.approx(w, rel=1e-3)
    assert abs(ends["stopping"]) <= 1e-3 * w
    base = baseline_cycle(rig, o, model=model).summary["wear_volume"]
    assert rs["phase_wear_volume"] < base
    assert 0 in o.constraint_activity["torque_limit_active"]  # full torque from rest


# ----------------------------------------------------------------------------------------------
# the options, each run to a solution: 12x4, 2 pieces, a few iterations, no re-simulation
# ----------------------------------------------------------------------------------------------
QUICK = dict(segments=2, progress=False, resimulate=False, fastest=False)


@pytest.fixture(scope="module")
def two_pieces(rig, model):
    """The default objective on 2 pieces: what the options are compared with."""
    return optimise_ramp(rig, model=model, ipopt_options={"max_iter": 3}, **QUICK)


# an Ipopt solve of its own, 1.5-6 min on two busy cores: the slow tier (the default tier keeps
# the optimiser end to end: test_optimum_reduces_wear_and_honours_constraints and its module)
@pytest.mark.slow
def test_friction_energy_weight_lowers_the_friction_energy(rig, model, two_pieces):
    """w·E_f/E_f,lin in the objective trades wear for friction energy: against weight 0 the
    optimum's friction energy falls (measured 98.8 -> 93.8 J at w = 1, 5 %, far above the
    ~1e-3 integration error) and its wear rises (the weight-0 optimum has the least wear)."""
    o = optimise_ramp(rig, model=model, friction_energy_weight=1.0,
                      ipopt_options={"max_iter": 4}, **QUICK)
    assert o.friction_energy < 0.99 * two_pieces.friction_energy
    assert o.wear_volume > two_pieces.wear_volume
    assert o.friction_energy < o.baseline_friction_energy * 1.2  # in the linear ramp's range
    assert o.speed_profile[-1] == pytest.approx(rig.cycle.top_speed, rel=1e-3)  # max_iter 4


# an Ipopt solve of its own, 1.5-6 min on two busy cores: the slow tier (the default tier keeps
# the optimiser end to end: test_optimum_reduces_wear_and_honours_constraints and its module)
@pytest.mark.slow
def test_max_wear_depth_objective(rig, model):
    """The deepest cell of the phase's wear field is the objective: the optimum's is the
    chain's max depth at its torques, and below the linear ramp's (full torque crosses the
    mixed regime faster: measured 1.55e-10 against 2.35e-10 m)."""
    o = optimise_ramp(rig, model=model, objective="max_wear_depth",
                      ipopt_options={"max_iter": 4}, **QUICK)
    chain, _ = ramp_chain(model, 2)
    depth = np.asarray(chain(o.drive_torques, o.durations)[1]).ravel()
    assert depth.size == model.grid.n_cells
    assert o.objective_value == pytest.approx(depth.max(), rel=1e-12)  # the same evaluation
    assert o.objective_value < 0.9 * o.baseline_objective_value


# an Ipopt solve of its own, 1.5-6 min on two busy cores: the slow tier (the default tier keeps
# the optimiser end to end: test_optimum_reduces_wear_and_honours_constraints and its module)
@pytest.mark.slow
def test_accel_bounds_hold_at_the_samples(rig, model):
    """An upper bound of 1200 rad/s² below full torque's ~1930 rad/s² from rest: the bound
    holds at the optimiser's samples (to Ipopt's acceptable violation, 1e-5 of T_max/J) and
    the first piece is no longer at the torque limit."""
    J = rig.shaft.polar_inertia
    o = optimise_ramp(rig, model=model, accel_bounds=(-100.0, 1200.0),
                      ipopt_options={"max_iter": 6}, **QUICK)
    chain, _ = ramp_chain(model, 2)
    friction = np.asarray(chain(o.drive_torques, o.durations)[4]).ravel()
    accel = (np.repeat(o.drive_torques, 5) - friction) / J
    assert accel.max() <= 1200.0 + 1e-5 * o.torque_limit / J
    assert accel.min() >= -100.0 - 1e-5 * o.torque_limit / J
    assert o.drive_torques[0] < 0.9 * o.torque_limit
    assert o.constraint_activity["accel_upper_active_samples"] >= 1  # the bound binds
    assert o.speed_profile[-1] == pytest.approx(rig.cycle.top_speed, rel=1e-5)


# an Ipopt solve of its own, 1.5-6 min on two busy cores: the slow tier (the default tier keeps
# the optimiser end to end: test_optimum_reduces_wear_and_honours_constraints and its module)
@pytest.mark.slow
def test_free_durations_are_decision_variables(rig, model, two_pieces):
    """With free durations the knots move (measured: the first from 0.1631 s, the end of the
    fastest ramp, to 0.1585 s), Σ d_k = ramp time holds to the returned violation, no piece is
    shorter than MIN_DURATION of its share, and the chain at the returned durations gives the
    returned wear (the durations reported are the ones integrated)."""
    o = optimise_ramp(rig, model=model, free_durations=True, ipopt_options={"max_iter": 4},
                      **QUICK)
    T = rig.cycle.ramp_up
    assert o.parametrisation.endswith("free durations")
    assert not np.allclose(o.durations, two_pieces.durations, rtol=1e-3, atol=0)
    viol = o.constraint_activity["max_constraint_violation"]
    assert viol < 1e-3  # 4 iterations from the fastest-ramp start (measured 7.6e-4)
    assert np.sum(o.durations) == pytest.approx(T, rel=viol + 1e-12)
    assert np.all(o.durations >= MIN_DURATION * T / 2)
    chain, _ = ramp_chain(model, 2)
    assert float(chain(o.drive_torques, o.durations)[0]) == pytest.approx(o.wear_volume,
                                                                          rel=1e-12)


def test_a_start_up_at_top_speed_is_held_not_sagging(rig, model):
    """Full torque until the fastest-ramp knot reaches top speed, then coasting: the speed
    sags (~70 rpm over 0.17 s on friction alone) while the wear does not change (no contact at
    top speed), which Ipopt cannot tell apart. The later pieces are set to hold top speed: no
    sample below ω_top (1 − 1e-3) after the knot, the objective within its 1e-3 resolution,
    the constraints (end speed) met better than before."""
    nlp = RampNLP(Simulator.of(model), RampRequest(segments=3))
    point = nlp.point()
    w_top, n = rig.cycle.top_speed, nlp.n
    lbg, ubg = nlp.constraint_bounds(point)
    x = np.array([1.0, 0.0, 0.1, 0.0])  # scaled torques: full, coast, a little; slack s
    x[-1] = float(nlp.constraints(x, point, 1.0)[0])
    g = nlp.constraints(x, point, 1.0)
    viol = float(np.max(np.maximum(g - ubg, lbg - g)))
    speed = lambda y: np.asarray(nlp.chain(y[:3] * point.torque_limit,  # noqa: E731
                                           point.durations)[3]).ravel()
    assert speed(x)[n - 1] >= w_top * (1 - 1e-3)  # top speed at the first knot
    assert speed(x)[n:].min() < 0.99 * w_top  # and then it sags
    held = nlp.held_at_top_speed(point, x, 1.0, viol)
    assert held is not None
    y, g, v, pieces = held
    assert pieces == [1, 2] and y[0] == 1.0
    assert speed(y)[n:].min() >= w_top * (1 - 1e-3)
    assert y[-1] <= x[-1] * (1 + 1e-3) and v < viol
    # a ramp that does not sag is left alone
    assert nlp.held_at_top_speed(point, y, 1.0, v) is None


# an Ipopt solve of its own, 1.5-6 min on two busy cores: the slow tier (the default tier keeps
# the optimiser end to end: test_optimum_reduces_wear_and_honours_constraints and its module)
@pytest.mark.slow
def test_one_nlp_re_solved_at_other_limits(rig, model, two_pieces):
    """RampNLP is built once; ramp time and torque limit are its parameters: re-solved at the
    problem's limits it gives the optimise_ramp optimum again (same start, same Ipopt run),
    and at another ramp time a ramp of that duration."""
    nlp = RampNLP(Simulator.of(model), RampRequest(segments=2, ipopt_options={"max_iter": 3}))
    a = nlp.solve(ramp_time=0.3)
    solver = nlp.solver
    b = nlp.solve()
    assert nlp.solver is solver  # not rebuilt
    assert b.wear_volume == pytest.approx(two_pieces.wear_volume, rel=1e-12)  # same arithmetic
    assert np.sum(a.durations) == pytest.approx(0.3, rel=1e-12) and a.ramp_time == 0.3
    assert a.resimulated == {} and a.wear_volume < a.baseline_wear_volume


# ----------------------------------------------------------------------------------------------
# trade-off study
# ----------------------------------------------------------------------------------------------
# an Ipopt solve of its own, 1.5-6 min on two busy cores: the slow tier (the default tier keeps
# the optimiser end to end: test_optimum_reduces_wear_and_honours_constraints and its module)
@pytest.mark.slow
def test_tradeoff_records_infeasible_points_and_the_front(rig, model, tmp_path):
    J, w = rig.shaft.polar_inertia, rig.cycle.top_speed
    mu_wr = breakaway_torque(rig)
    tr = tradeoff(rig, ramp_times=[0.1, 0.3, 0.5], torque_limits=[0.5, 5.0], segments=2,
                  model=model, ipopt_options={"max_iter": 2}, fastest=False)
    assert isinstance(tr, TradeOff)
    # 0.1 s is below the fastest ramp at 10 N m (> J ω / T_max = 0.157 s); 0.5 N m < μWR
    assert tr.ramp_time_feasible.tolist() == [False, True, True]
    assert tr.torque_limit_feasible.tolist() == [False, True]
    assert tr.ramp_time_status[0].startswith("infeasible: ramp_time = 0.1 s")
    assert tr.torque_limit_status[0].startswith("infeasible: torque_limit = 0.5 N m")
    assert J * w / 10 < tr.smallest_feasible_ramp_time < 0.3
    assert max(mu_wr, J * w / 0.5) < tr.smallest_feasible_torque_limit < 5.0
    assert np.all(np.isnan(tr.ramp_time_wear[:1])) and np.all(np.isnan(tr.torque_limit_wear[:1]))
    ok = tr.ramp_time_feasible
    # the returned ramps keep the end-speed constraint (2 iterations from a warm start)
    assert np.all(tr.ramp_time_violation[ok] < 1e-3)
    assert np.all(tr.torque_limit_violation[tr.torque_limit_feasible] < 1e-3)
    assert np.all(tr.ramp_time_wear[ok] < tr.ramp_time_linear_wear[ok])
    # more torque, less wear: the optimum crosses the mixed regime faster (5 N m at 0.5 s
    # against the ramp sweep's 10 N m at 0.5 s: tens of %, far above the 1e-3 integration error)
    assert tr.ramp_time == 0.5 and tr.torque_limit == 10.0
    assert tr.ramp_time_wear[2] < 0.9 * tr.torque_limit_wear[1]
    # the ramp time barely matters once full torque carries the shaft through the mixed regime
    # in the first piece (both 0.15 s and 0.25 s > lift-off at ~0.03 s): within 2 %, while the
    # linear ramp's wear grows with its duration
    assert tr.ramp_time_wear[2] == pytest.approx(tr.ramp_time_wear[1], rel=2e-2)
    assert tr.ramp_time_linear_wear[2] > tr.ramp_time_linear_wear[1]
    json.dumps(tr.to_dict())
    assert plot_tradeoff(tr, tmp_path / "tradeoff.png").is_file()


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
    (dict(segments=2.5), r"segments = 2\.5"),
    (dict(friction_energy_weight=-1), r"friction_energy_weight = -1"),
    (dict(initial=([1.0], [0.5])), r"initial: 1 torques and 1 durations, expected 2"),
    (dict(ramp_time=-0.1), r"ramp_time = -0\.1 s"),
    (dict(sensitivity_corrector="fastest"),
     r"sensitivity_corrector = 'fastest': must be one of auto, exact"),
    (dict(wear_depth=np.zeros(7)), r"shell_wear: shape \(7,\), expected \(48,\)"),
])
def test_bad_arguments_name_the_field(rig, kw, field):
    args = dict(segments=2, grid=GRID, progress=False)
    args.update(kw)
    with pytest.raises(ValueError, match=field):
        optimise_ramp(rig, **args)


def test_a_worn_shell_is_given_once(rig, model):
    """The worn shell comes as wear_depth or with the model (its shell_wear), not both: refused
    before any integration."""
    with pytest.raises(ValueError, match="wear_depth: give the worn shell either as wear_depth"):
        optimise_ramp(rig, segments=2, model=model, wear_depth=np.zeros(48), progress=False)


@pytest.mark.parametrize("kw, field", [
    (dict(ramp_times=[0.3, -1.0]), r"ramp_times = \[0\.3, -1\.0\]"),
    (dict(torque_limits=[float("nan")]), r"torque_limits = \[nan\]"),
    (dict(), r"ramp_times, torque_limits: give at least one point"),
    (dict(ramp_times=[0.3], phase="both"), r"phase = 'both'"),
])
def test_tradeoff_bad_arguments_name_the_field(rig, kw, field):
    with pytest.raises(ValueError, match=field):
        tradeoff(rig, grid=GRID, **kw)
