"""A failed IDAS call is retried once as RETRY_SPLIT fresh calls (Simulator._split_retry).

IDAS gives up a step after 10 corrector convergence failures and CasADi's IDAS cannot raise the
limit; restarted calls (first order, a small first step) get through where one call does not
(the robustness case of docs/study.md). Here the failure is injected into one call of a rig
cycle on 12x4, so that the retry itself is what is checked: the cycle completes, with the
failed piece's samples from the shorter calls, and its outputs agree with the unfailed cycle to
the integration error (within rtol = 1e-4; measured 3e-6 in start-up wear), a Ctrl-C is not
retried, and a failure in the retry is reported.
"""
from __future__ import annotations

import numpy as np
import pytest
from _paths import TESTRIG

import jbopt
from jbopt import interrupt
from jbopt.cycle import CycleError
from jbopt.simulator import RETRY_SPLIT, Simulator

GRID = (12, 4)
FAIL_AT = 3  # the third IDAS call: inside the start-up ramp, where the shaft slides
REAL_STEP = Simulator.step


@pytest.fixture(scope="module")
def rig():
    return jbopt.load_problem(TESTRIG).with_grid(*GRID)


@pytest.fixture(scope="module")
def reference(rig):
    return jbopt.simulate_cycle(rig)


def _fail_calls(monkeypatch, *numbers, then=None, code="IDA_CONV_FAIL"):
    """Make the given IDAS calls (counted from 1) raise as an IDAS failure ``code`` would."""
    count, real = {"n": 0}, REAL_STEP

    def step(self, x, z, pv, taus):
        count["n"] += 1
        if count["n"] in numbers:
            if then is not None:
                then()
            raise RuntimeError(f'IDASolve returned "{code}" (injected)')
        return real(self, x, z, pv, taus)

    monkeypatch.setattr(Simulator, "step", step)
    return count


def test_a_failed_call_is_retried_as_fresh_shorter_calls(rig, reference, monkeypatch):
    unfailed = _fail_calls(monkeypatch)  # counts the calls of the cycle as it is (20)
    jbopt.simulate_cycle(rig)
    count = _fail_calls(monkeypatch, FAIL_AT)
    result = jbopt.simulate_cycle(rig)
    assert result.summary["complete"]
    assert count["n"] == unfailed["n"] + RETRY_SPLIT  # the failed call, then RETRY_SPLIT
    extra = (RETRY_SPLIT - 1) * 10  # one call's 10 outputs became RETRY_SPLIT calls' 10 each
    assert len(result.t) == len(reference.t) + extra
    assert np.all(np.diff(result.t) >= 0) and result.t[-1] == pytest.approx(reference.t[-1])
    for key in ("wear_volume_start_up", "lift_off_speed", "friction_energy"):
        assert result.summary[key] == pytest.approx(reference.summary[key], rel=1e-4), key


def test_a_call_that_ran_out_of_steps_is_not_retried(rig, monkeypatch):
    count = _fail_calls(monkeypatch, FAIL_AT, code="IDA_TOO_MUCH_WORK")
    with pytest.raises(CycleError, match="IDA_TOO_MUCH_WORK"):
        jbopt.simulate_cycle(rig)
    assert count["n"] == FAIL_AT


def test_a_ctrl_c_is_not_retried(rig, monkeypatch):
    state = dict(interrupt._state)
    count = _fail_calls(monkeypatch, FAIL_AT,
                        then=lambda: interrupt._state.__setitem__("requested", True))
    try:
        with interrupt.watch(), pytest.raises(interrupt.Interrupted):
            jbopt.simulate_cycle(rig)
    finally:
        interrupt._state.update(state)
    assert count["n"] == FAIL_AT  # no call after the aborted one


def test_a_failure_in_the_retry_is_reported_where_it_happened(rig, reference, monkeypatch):
    count = _fail_calls(monkeypatch, FAIL_AT, FAIL_AT + 2)  # and the retry's second call
    with pytest.raises(CycleError, match="IDAS failed in the segment starting at t = ") as err:
        jbopt.simulate_cycle(rig)
    assert count["n"] == FAIL_AT + 2
    partial = err.value.partial
    # the samples end where the failed piece began (the retry's calls are not kept)
    assert len(partial.t) == 1 + (FAIL_AT - 1) * 10


@pytest.mark.slow  # about 50 s CPU on 656x10 (the failed call, then the retry)
def test_the_robustness_case_ramp_down_passes_on_the_default_integrator():
    """The robustness study's 76.8 N, 1 mPa*s rig on its automatic 656x10: from the steady
    state at 10 000 rpm, the ramp-down at -2094.4 rad/s2. Its first 0.15 s in one IDAS call
    fails ("at t = 0.418707 and h = 1.80017e-08, the corrector convergence failed repeatedly",
    the study's own failure, measured 2026-12-25); retried as 16 calls it passes (410 steps)."""
    from jbopt.cycle import cycle_pieces
    from jbopt.model import BearingModel
    from jbopt.problem_io import problem_from_dict, problem_to_dict
    from jbopt.profile import Segment
    from jbopt.steady import model_state_from_steady, solve_steady
    from jbopt.studies import apply_override

    doc = problem_to_dict(jbopt.load_problem(TESTRIG))
    for key, value in (("shaft.load", "76.8 N"), ("cycle.top_speed", "10000 rpm"),
                       ("lubricant.viscosity", "1 mPa*s"), ("cycle.ramp_up", "0.02 s")):
        apply_override(doc, key, value)
    doc.pop("grid")
    problem = problem_from_dict(doc, "robustness case")
    model = BearingModel(problem)
    w = problem.cycle.top_speed
    u, _ = solve_steady(model, w)
    x = np.asarray(model_state_from_steady(model, u, w)).ravel()
    z = np.asarray(model.layout.unpack_equilibrium(u)[2]).ravel()
    seen = []
    tr = Simulator.of(model).integrate(
        x, z, [Segment(0.5, accel_start=-2094.395102393195, phase="stopping")],
        pieces=lambda seg: cycle_pieces(seg)[:1], t0=1.02, on_piece=lambda t, x: seen.append(t))
    assert tr.failure is None, tr.failure
    assert tr.t[-1] == pytest.approx(1.02 + 0.15) and len(seen) == 1
    assert tr.stats["calls"] == RETRY_SPLIT  # the first call failed: it was retried
