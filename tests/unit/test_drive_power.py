"""The drive's power limit ([cycle] drive_power_limit): the problem key, the torque-speed curve
(jbopt.profile.available_torque) and the torque-driven pieces of a simulated start-up, which
never ask for more than P/ω. Simulations on 12x4: what is checked is the drive torque the
integrator was given at every sample, a property of the piece schedule, not of the grid
(one start-up ~1 s of CPU)."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from _paths import TESTRIG, rig_doc, tomllib

from jbopt import load_problem, simulate_cycle
from jbopt.autogrid import on_grid
from jbopt.problem import ProblemError
from jbopt.problem_io import problem_from_dict, problem_to_toml
from jbopt.profile import Segment, available_torque, power_limited_torque

GRID = (12, 4)


def with_power(doc, value):
    doc["cycle"]["drive_power_limit"] = value
    return problem_from_dict(doc, source="test.toml")


def test_the_key_reads_writes_and_defaults_to_none():
    p = with_power(rig_doc(), "1.5 kW")
    assert p.cycle.drive_power_limit == 1500.0
    assert p.cycle.base_speed == pytest.approx(1500.0 / 10.0)
    assert problem_from_dict(tomllib.loads(problem_to_toml(p))).cycle == p.cycle  # round trip
    assert problem_from_dict(rig_doc()).cycle.drive_power_limit is None
    assert problem_from_dict(rig_doc()).cycle.base_speed == math.inf
    # kept when the cycle is replaced by explicit segments (optimal_ramp.toml, ...)
    q = p.with_segments((Segment(0.5, 100.0),))
    assert q.cycle.drive_power_limit == 1500.0


@pytest.mark.parametrize("value, fragment", [
    ("0 W", "positive power"), ("-1 kW", "positive power"), ("10 N*m", "power"),
    (1500, "unit"),
])
def test_bad_power_limits_name_the_key(value, fragment):
    with pytest.raises(ProblemError) as info:
        with_power(rig_doc(), value)
    assert info.value.key == "cycle.drive_power_limit"
    assert fragment in str(info.value)


def test_the_torque_speed_curve():
    w = np.array([0.0, 50.0, 100.0, 400.0])
    T = available_torque(w, 10.0, 1000.0)  # base speed 100 rad/s
    assert T == pytest.approx([10.0, 10.0, 10.0, 2.5])
    assert available_torque(-400.0, 10.0, 1000.0) == pytest.approx(2.5)  # |ω|
    assert available_torque(400.0, 10.0) == 10.0  # no power limit


@pytest.mark.parametrize("w0, d", [(0.0, 0.1), (10.0, 0.01), (300.0, 0.5), (1e3, 1e-4)])
def test_a_piece_keeps_the_limit_throughout(w0, d):
    # the worst case of the bound: no friction, ω(t) = ω0 + t·T/J; T·ω(d) = P exactly when the
    # limit binds, never more
    J, P = 5e-3, 500.0
    T = power_limited_torque(10.0, w0, d, J, P)
    assert 0.0 < T <= 10.0
    assert T * (w0 + d * T / J) <= P * (1 + 1e-12)
    if T < 10.0:
        assert T * (w0 + d * T / J) == pytest.approx(P, rel=1e-12)
    # braking only slows the shaft: |T| ≤ P/ω0 at the start is the bound
    assert power_limited_torque(-10.0, w0, d, J, P) == pytest.approx(
        -min(10.0, P / w0) if w0 > 0 else -10.0)


@pytest.fixture(scope="module")
def rig():
    return load_problem(TESTRIG)


def test_torque_driven_start_up_never_exceeds_p_over_omega(rig):
    P = 500.0  # base speed 50 rad/s (477 rpm) at 10 N m: most of the start-up is power-limited
    limited = dataclasses.replace(rig, cycle=dataclasses.replace(rig.cycle,
                                                                 drive_power_limit=P))
    segs = (Segment(0.4, drive_torque=10.0, torque_driven=True),
            Segment(0.05, phase="stopping"))
    r = simulate_cycle(limited, GRID, segments=segs)
    up = r.phase == "start-up"
    w = r.speed_rpm[up] * math.pi / 30
    power = r.drive_torque[up] * w
    # the drive torque J dω/dt + M_f at every sample is the piece's constant torque
    assert np.max(power) <= P * (1 + 1e-9)
    assert np.max(r.drive_torque[up]) <= 10.0 * (1 + 1e-9)
    # and it uses the power it has: >= 95 % of P above the base speed (the chunks' speed step)
    above = w > 1.05 * P / 10.0
    assert above.sum() > 10 and np.min(power[above]) >= 0.95 * P
    # without the limit the same segment asks for more than P (the check can fail)
    r0 = simulate_cycle(rig, GRID, segments=segs)
    w0 = r0.speed_rpm * math.pi / 30
    assert np.max(r0.drive_torque * w0) > 5 * P


def test_a_shared_model_takes_the_power_limit_of_the_case(rig):
    """jbopt study shares one model between cases that differ only in cycle keys
    (studies._CYCLE_PARAMETERS, drive_power_limit among them). The cycle must then follow the
    case's power limit, not that of the problem the model was built from: the same samples as
    on a model of its own."""
    from jbopt.model import BearingModel
    from jbopt.studies import _CYCLE_PARAMETERS

    assert "drive_power_limit" in _CYCLE_PARAMETERS
    limited = dataclasses.replace(rig, cycle=dataclasses.replace(rig.cycle,
                                                                 drive_power_limit=500.0))
    segs = (Segment(0.3, drive_torque=10.0, torque_driven=True),
            Segment(0.05, phase="stopping"))
    shared = BearingModel(on_grid(rig, GRID))  # built from the case without a limit
    own = simulate_cycle(limited, GRID, segments=segs)
    reused = simulate_cycle(limited, GRID, model=shared, segments=segs)
    assert np.array_equal(reused.t, own.t)
    assert np.array_equal(reused.drive_torque, own.drive_torque)
    assert np.max(reused.drive_torque * reused.speed_rpm * math.pi / 30) <= 500.0 * (1 + 1e-9)
