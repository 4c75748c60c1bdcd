"""jbopt.stribeck: the curve, its files, the lift-offs and the verdict, on the test rig's own
grid (48×4 graded: a steady state there is ~0.02 s of CPU and one cycle ~1 s, and the rig's
lift-offs on it are within 0.3 % of 128×32, docs/convergence.md)."""
from __future__ import annotations

import csv
import math

import numpy as np
import pytest
from _paths import TESTRIG

from jbopt import load_problem, steady_state
from jbopt.problem_io import problem_from_dict, problem_to_dict
from jbopt.results import LIFT_OFF_SHARE
from jbopt.stribeck import CSV_COLUMNS, LEVER_RATIO, hersey_number, stribeck


@pytest.fixture(scope="module")
def rig():
    return load_problem(TESTRIG)


@pytest.fixture(scope="module")
def curve(rig):
    return stribeck(rig, n=13)


def test_the_sweep_is_the_steady_states(rig, curve):
    # continuation changes where Newton starts, not where it ends: a cold steady_state agrees
    i = 6
    cold = steady_state(rig, speed=float(curve.speed[i]))
    assert curve.friction_coefficient[i] == pytest.approx(cold.friction_coefficient, rel=1e-6)
    assert curve.min_film_thickness[i] == pytest.approx(cold.min_film_thickness, rel=1e-6)
    # Hersey number: η N / P with N in rev/s, P = W/(D B)
    b = rig.bearing
    expect = (rig.lubricant.dynamic_viscosity() * curve.speed[i] / (2 * math.pi)
              / (rig.shaft.load / (b.diameter * b.width)))
    assert curve.hersey_number[i] == pytest.approx(expect, rel=1e-12)
    assert hersey_number(rig, curve.speed[i]) == pytest.approx(expect, rel=1e-12)
    assert np.all(np.diff(curve.hersey_number) > 0)


def test_quasi_static_lift_off_is_the_root(rig, curve):
    w = curve.quasi_static_lift_off
    assert curve.speed[0] < w < curve.speed[-1]
    # the steady state at the root has the threshold share (brentq to 1e-4 in ln ω; the share
    # falls about 6x per e-fold of speed there, so 1e-3 relative is the root's own accuracy)
    s = steady_state(rig, speed=w)
    assert s.asperity_load_share == pytest.approx(LIFT_OFF_SHARE, rel=2e-3)
    assert curve.full_film_speed > w  # λ = 3 comes after the asperities let go
    lam = steady_state(rig, speed=curve.full_film_speed).min_film_thickness / curve.sigma
    assert lam == pytest.approx(3.0, rel=1e-3)


def test_verdict_on_the_rig(curve, capsys):
    # the rig lifts off at ~350 rpm dynamically, ~70 rpm quasi-statically: squeeze-limited
    assert curve.lift_off_ratio > LEVER_RATIO
    assert "NOT a lever" in curve.verdict()
    # constant acceleration up to lift-off: sqrt(2 a φ) is the dynamic lift-off itself
    assert curve.squeeze_limited_lift_off == pytest.approx(curve.dynamic_lift_off, rel=1e-2)
    print(curve)
    out = capsys.readouterr().out
    assert "quasi-static lift-off: " in out and " rpm" in out


def test_heavy_thin_oil_is_a_lever(rig):
    # 8 kN on 3 mPa·s: the dynamic lift-off is within LEVER_RATIO of the quasi-static one (1.06
    # measured), the regime where a fast ramp wears less (notebook 04's ramp map)
    d = problem_to_dict(rig)
    d["shaft"]["load"], d["lubricant"]["viscosity"] = "8 kN", "3 mPa*s"
    c = stribeck(problem_from_dict(d), n=9)
    assert c.lift_off_ratio <= LEVER_RATIO
    assert "IS a lever" in c.verdict()


def test_heavy_bearing_sweep_reaches_the_lowest_speed():
    """problems/heavy_thin_oil.toml on 48x8, the default 3 .. 3000 rpm: a cold Newton solve at 3
    rpm fails there (singular after ~250 iterations), so the sweep runs from the top speed down,
    each state from the one above (13-27 iterations each, 2 s of CPU); and a failed solve names
    its speed (the unit of the message checked on a start that cannot converge)."""
    from jbopt.autogrid import on_grid
    from jbopt.newton import NewtonError
    from jbopt.stribeck import _Sweep

    heavy = on_grid(load_problem(TESTRIG.parent / "heavy_thin_oil.toml"), (48, 8))
    c = stribeck(heavy, dynamic=False)
    assert c.asperity_load_share[0] > 0.9 and c.asperity_load_share[-1] < LIFT_OFF_SHARE
    assert 500 < c.quasi_static_lift_off * 30 / math.pi < 1000
    from jbopt.model import BearingModel

    sweep = _Sweep(BearingModel(heavy), heavy.surfaces.combined_rms_roughness)
    with pytest.raises(NewtonError, match=r"steady state at 3 rpm \(cold\)"):
        sweep.at(3 * math.pi / 30)


def test_save_writes_the_csv_and_the_plot(curve, tmp_path):
    paths = curve.save(tmp_path)
    assert paths["png"].stat().st_size > 0
    with open(tmp_path / "stribeck.csv", newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    assert tuple(rows[0]) == CSV_COLUMNS
    assert len(rows) == 2 + len(curve.speed)
    body = np.array([[float(x) for x in r] for r in rows[2:]])  # no empty (NaN) cell
    assert np.all(np.isfinite(body))
    assert body[:, CSV_COLUMNS.index("speed_rpm")] == pytest.approx(curve.speed * 30 / math.pi)
    assert "quasi-static lift-off: " in (tmp_path / "stribeck.txt").read_text(encoding="utf-8")


@pytest.mark.parametrize("kw, match", [
    (dict(speeds=["100 rpm"]), "at least two"),
    (dict(speeds=["100 rpm", "-5 rpm"]), "positive"),
    (dict(speeds=["100 rpm", "3 m"]), "not a speed"),
    (dict(threshold=1.5), "threshold"),
    (dict(n=1), "n = 1"),
])
def test_bad_input_is_refused_before_work(rig, kw, match):
    with pytest.raises(ValueError, match=match):
        stribeck(rig, dynamic=False, **kw)


def test_speeds_out_of_range_say_so(rig):
    c = stribeck(rig, ["1000 rpm", "3000 rpm"], dynamic=False)
    assert c.quasi_static_lift_off is None
    assert "below the swept range" in str(c)
    assert "undecided" in c.verdict()
