"""The drive front (jbopt.drive_front, ``jbopt front``): the fastest start under each torque
and power limit and linear ramps of given times, on Dask, resumable.

Grid: the test rig on a uniform 16 x 4 grid (a start-up ~0.3 s of CPU). What is checked holds
on any grid: the drive's laws (the torque it applies, the inertia bound on the time to top speed,
the power cap), the bookkeeping (rows, resume, refusals) and that a point is the simulation it
claims to be. 16 x 4 is far from converged (docs/convergence.md): no wear number here is a
physical claim; the converged fronts are in docs/optimise.md.
"""
from __future__ import annotations

import dataclasses
import math

import pytest
from _paths import TESTRIG

import jbopt
from jbopt import fronts
from jbopt.fronts import FRONT_FILE, FRONT_PLOT

GRID = (16, 4)
TORQUES = (6.0, 10.0)  # N m: the problem's own 10 and a smaller drive
POWER = 1000.0  # W at 10 N m: base speed 955 rpm, below the 3000 rpm top speed
RAMP_TIMES = (0.1, 0.5)  # s: 0.1 s needs J·ω/t = 15.7 N m, beyond the 10 N m drive


@pytest.fixture(scope="module")
def rig():
    return jbopt.load_problem(TESTRIG).with_grid(*GRID)


@pytest.fixture(scope="module")
def front(rig, tmp_path_factory):
    out = tmp_path_factory.mktemp("front")
    return jbopt.drive_front(rig, torque_limits=TORQUES, power_limits=[POWER],
                             ramp_times=RAMP_TIMES, workers=2, out=out)


def test_rows_files_and_order(front):
    ids = [r["case_id"] for r in front.rows]
    assert ids == ["torque 6 N m", "torque 10 N m", "power 1000 W", "linear 0.1 s",
                   "linear 0.5 s"]
    assert all(r["status"] == "ok" and r["lifted_off"] for r in front.rows)
    assert front.grid == GRID
    text = (front.out / FRONT_FILE).read_text()
    header = text.splitlines()[0].split(",")
    for col in ("kind", "torque_limit", "power_limit", "ramp_time", "start_up_wear",
                "lift_off_speed", "peak_drive_torque", "within_drive",
                "friction_energy_to_top_speed", "friction_energy"):
        assert col in header
    assert "nan" not in text.lower()
    assert (front.out / FRONT_PLOT).stat().st_size > 0
    assert "torque 10 N m" in str(front) and "beyond the drive" in str(front)
    t6, t10 = (r["start_up_wear"] for r in front.of("torque"))
    assert f"6 -> 10 N m: start-up wear x{t10 / t6:.3f}" in str(front)


def test_fastest_starts_obey_the_drive(rig, front):
    """Full torque the whole start; inertia alone bounds the time to top speed from below
    (friction only slows the start): t > J·ω_top/T."""
    J, w = rig.shaft.polar_inertia, rig.cycle.top_speed
    torque = front.of("torque")
    for r in torque:
        assert r["peak_drive_torque"] == pytest.approx(r["torque_limit"], rel=1e-9)
        assert r["within_drive"]
        assert r["ramp_time"] > J * w / r["torque_limit"]
    assert torque[0]["ramp_time"] > torque[1]["ramp_time"]  # the weaker drive is slower
    # every start is held to the same end: the longest ramp time plus the tail
    assert [r["window"] for r in front.rows] == pytest.approx([0.5 + fronts.TAIL] * 5)


def test_a_power_limit_caps_the_power_and_slows_the_start(front):
    p, = front.of("power")
    t10 = next(r for r in front.of("torque") if r["torque_limit"] == 10.0)
    assert p["torque_limit"] == 10.0 and p["power_limit"] == POWER
    assert p["peak_drive_power"] <= POWER * (1 + 1e-3) and p["within_drive"]
    assert p["peak_drive_torque"] == pytest.approx(10.0, rel=1e-9)  # below the base speed
    assert p["ramp_time"] > t10["ramp_time"]
    assert t10["peak_drive_power"] > POWER  # without the cap the drive would exceed it


def test_linear_ramps_report_the_torque_they_need(rig, front):
    fast, own = front.of("linear")
    J, w = rig.shaft.polar_inertia, rig.cycle.top_speed
    assert fast["peak_drive_torque"] > J * w / 0.1 > rig.cycle.drive_torque_limit
    assert not fast["within_drive"]
    assert own["within_drive"] and own["ramp_time"] == pytest.approx(0.5)


def test_the_linear_point_is_the_problems_own_start(rig, front):
    """The 0.5 s linear point is the problem's own start-up (ramp_up 0.5 s): its start-up wear
    is simulate_cycle's of the whole cycle, whose start-up phase only holds 1 s instead of
    0.05 s at top speed, after lift-off (where no wear is made): equal to the integration
    tolerance."""
    own = front.of("linear")[1]
    whole = jbopt.simulate_cycle(rig)
    assert own["start_up_wear"] == pytest.approx(whole.summary["wear_volume_start_up"],
                                                 rel=1e-4)
    assert own["lift_off_speed"] == pytest.approx(whole.summary["lift_off_speed"] * math.pi
                                                  / 30, rel=1e-6)
    assert 0 < own["friction_energy_to_top_speed"] < own["friction_energy"]


def test_a_rerun_runs_only_the_new_points(rig, front, monkeypatch):
    ran = []
    run = fronts._run_cases

    def recording(todo, *args):
        ran.extend(todo)
        return run(todo, *args)

    monkeypatch.setattr(fronts, "_run_cases", recording)
    again = jbopt.drive_front(rig, torque_limits=TORQUES, power_limits=[POWER],
                              ramp_times=RAMP_TIMES, workers=1, out=front.out, plots=False)
    assert ran == [] and again.rows == front.rows
    more = jbopt.drive_front(rig, torque_limits=(*TORQUES, 3.0), workers=1, out=front.out,
                             plots=False)
    assert ran == [("torque", 3.0)]
    assert [r["case_id"] for r in more.rows] == ["torque 3 N m", "torque 6 N m",
                                                "torque 10 N m"]
    assert more.rows[2] == front.rows[1]  # read back as written
    heavier = dataclasses.replace(rig, shaft=dataclasses.replace(rig.shaft, load=4000.0))
    with pytest.raises(ValueError, match="another problem"):
        jbopt.drive_front(heavier, torque_limits=TORQUES, workers=1, out=front.out)


@pytest.mark.parametrize("points, text", [
    (dict(torque_limits=[-3.0]), "torque_limits"),
    (dict(torque_limits=[0.5]), "breakaway torque"),  # μWR = 0.02·2 kN·24 mm = 0.96 N m
    (dict(ramp_times=[0.0]), "ramp_times"),
    (dict(power_limits=[math.nan]), "power_limits"),
    (dict(), "at least one point"),
])
def test_bad_points_are_refused_before_any_simulation(rig, tmp_path, points, text):
    with pytest.raises(ValueError, match=text):
        jbopt.drive_front(rig, out=tmp_path, **points)
    assert not (tmp_path / FRONT_FILE).exists()


def test_the_automatic_grid_is_sized_for_the_fastest_start_of_the_front():
    """A stronger drive starts faster and lifts off later in rotation-limited fashion; the
    automatic rings follow the fastest start (jbopt.autogrid.ramp_factor), so a front with a
    40 N m point runs on finer rings than the problem's 10 N m drive alone needs, and every point
    of the front on the same ones."""
    base = jbopt.load_problem(TESTRIG)
    own = jbopt.auto_grid(base)
    same = fronts.front_problem(base, torque_limits=[6.0, 10.0], grid="auto").grid
    strong = fronts.front_problem(base, torque_limits=[10.0, 40.0], grid="auto").grid
    assert (same.circumferential, same.axial) == (own.circumferential, own.axial)
    assert strong.circumferential > own.circumferential and not strong.auto
    assert fronts.front_problem(base, torque_limits=[6.0], grid=(16, 4)).grid == \
        jbopt.Grid(16, 4)


def test_cli_front(front, tmp_path, capsys):
    from jbopt.cli import main

    out = tmp_path / "front"
    assert main(["front", str(TESTRIG), "--torque-limits", "10Nm", "--grid", "16x4",
                 "--workers", "1", "--out", str(out), "--quiet"]) == 0
    text = capsys.readouterr().out
    assert "torque 10 N m" in text and FRONT_FILE in text
    row = dict(zip(*[line.split(",") for line in (out / FRONT_FILE).read_text().splitlines()]))
    assert float(row["start_up_wear"]) == front.of("torque")[1]["start_up_wear"]
    assert main(["front", str(TESTRIG), "--torque-limits", "0.5Nm", "--out", str(out)]) == 2
    assert "breakaway" in capsys.readouterr().err
    assert main(["front", str(TESTRIG), "--out", str(out)]) == 2
    assert main(["front", str(TESTRIG), "--ramp-times", "2 kg", "--out", str(out)]) == 2
