"""steady_state's speed argument: SI or a unit string; old rpm calls keep their meaning, warned."""
from __future__ import annotations

import math
from pathlib import Path

import pytest

from jbopt import load_problem, steady_state
from jbopt.model import BearingModel

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def rig():
    problem = load_problem(ROOT / "problems" / "testrig.toml").with_grid(16, 4)
    return problem, BearingModel(problem)


def test_the_three_ways_to_give_3000_rpm_are_the_same_state(rig):
    problem, model = rig
    with_unit = steady_state(problem, "3000 rpm", model=model)
    si = steady_state(problem, speed=3000 * math.pi / 30, model=model)
    with pytest.warns(DeprecationWarning, match="rpm"):  # old call: a bare number was rpm
        old = steady_state(problem, 3000, model=model)
    with pytest.warns(DeprecationWarning, match="rpm"):
        old_keyword = steady_state(problem, speed_rpm=3000, model=model)
    for s in (si, old, old_keyword):
        assert s.eccentricity_ratio == with_unit.eccentricity_ratio
        assert s.friction_torque == with_unit.friction_torque
    assert math.isclose(with_unit.speed_rpm, 3000, rel_tol=1e-12)  # rounding of rpm <-> rad/s


@pytest.mark.parametrize("args,kwargs,error,words", [
    (("50 Hz",), {}, ValueError, ["speed", "50 Hz"]),
    (("3000 kg",), {}, ValueError, ["speed", "3000 kg", "angular speed"]),
    (("0 rpm",), {}, ValueError, ["speed", "positive"]),
    ((), {"speed": -3.0}, ValueError, ["speed = -3.0 rad/s", "positive"]),
    ((), {"speed": float("nan")}, ValueError, ["speed", "positive"]),
    ((), {"speed": True}, TypeError, ["speed = True", "'3000 rpm'"]),
    ((), {}, TypeError, ["give the speed once"]),
    (("3000 rpm",), {"speed": 314.0}, TypeError, ["give the speed once", "speed"]),
    ((), {"speed_rmp": 3000}, TypeError, ["speed_rmp"]),
])
def test_bad_speed_is_refused_before_any_model_is_built(args, kwargs, error, words):
    problem = load_problem(ROOT / "problems" / "testrig.toml")  # no model: fails fast
    with pytest.raises(error) as info:
        steady_state(problem, *args, **kwargs)
    for w in words:
        assert w in str(info.value)


def test_a_newton_failure_from_python_names_the_speed_and_load(rig, monkeypatch):
    """Called from Python, steady_state's NewtonError says where (as the CLI and stribeck did):
    it said only "Newton: no convergence ..." before. The last iterate is kept."""
    import jbopt.steady
    from jbopt.newton import NewtonError

    problem, model = rig
    last = object()

    def fails(*args, **kwargs):
        raise NewtonError("Newton: no convergence in 300 iterations", last)

    monkeypatch.setattr(jbopt.steady, "solve_steady", fails)
    with pytest.raises(NewtonError, match=r"steady state at 3000 rpm, load 2000 N not found: "
                                          r"Newton: no convergence") as caught:
        steady_state(problem, "3000 rpm", load_N=2000, model=model)
    assert caught.value.last is last and isinstance(caught.value.__cause__, NewtonError)
