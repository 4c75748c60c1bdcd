"""Life in starts: grow_wear until a depth (interpolation, resume, scaling laws of the algorithm)
and jbopt.life over ramps on Dask (rows, files, kill -9 and resume).

Grid: the test rig on a uniform 16 x 4 grid (one cycle ~0.3 s of CPU here), limit 0.05 um
(~2 blocks at f = 0.1). These tests check the algorithm — the interpolation within a block, the
bookkeeping of a resumed run, that the life scales as 1/C and converges in the block size —
which hold on any grid; 16 x 4 is far from converged for the physics (docs/convergence.md), and
no number here is a physical claim.
"""
from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from _paths import ROOT, TESTRIG

import jbopt
from jbopt import wear as ws
from jbopt.life import LIFE_FILE, LIFE_PLOT, _settings, run_ramp
from jbopt.model import BearingModel

GRID = (16, 4)
LIMIT = 0.05e-6  # m: 0.18 sigma, reached after ~300 cycles on this grid (2 blocks)
MAX_CYCLES = 20000
ENV = {**os.environ, "PYTHONPATH": str(ROOT)}  # the worker processes import this checkout


@pytest.fixture(scope="module")
def rig(rig):
    return rig.with_grid(*GRID)


@pytest.fixture(scope="module")
def model(rig):
    return BearingModel(rig)


@pytest.fixture(scope="module")
def to_limit(rig, model, tmp_path_factory):
    """The reference run to the limit, saved (3 cycle integrations)."""
    out = tmp_path_factory.mktemp("to_limit")
    return ws.grow_wear(rig, MAX_CYCLES, model=model, out=out, until_depth=LIMIT)


def test_until_depth_is_interpolated_within_the_block_that_crosses(to_limit):
    r = to_limit
    assert r.end_criterion == "until_depth" and r.complete
    n = r.cycles_to_limit
    assert r.cycles[-2] < n <= r.cycles[-1]
    assert r.max_wear_depth[-2] < LIMIT <= r.max_wear_depth[-1]
    # the depth field grows linearly within the block: at the interpolated cycle count the
    # deepest cell of D_k + (n - N_k)·ΔD_k is the limit, to round-off
    k = len(r.cycles) - 2
    grown = r.wear_depth[k] + (n - r.cycles[k]) * r.wear_increment[k]
    assert grown.max() == pytest.approx(LIMIT, rel=1e-12)
    # the crossing block was shortened to end less than one cycle past the limit
    assert r.cycles[-1] == math.ceil(n) and r.block_size[k] == math.ceil(n) - r.cycles[k]
    assert r.block_size[-1] == 0
    assert "until_depth after" in str(r)


def test_limit_not_reached_within_cycles(rig, model, to_limit):
    few = int(to_limit.cycles[1])  # the first block only
    r = ws.grow_wear(rig, few, model=model, until_depth=LIMIT)
    assert r.cycles_to_limit is None and r.end_criterion is None
    assert r.complete and r.cycles[-1] == few
    assert "not reached" in str(r)


def test_resumed_run_reaches_the_same_limit(rig, model, to_limit, tmp_path):
    """Stopped after one block and resumed: the same computation, bit for bit, and the same
    end; a finished run resumed again grows nothing. (3 + 1 integrations.)"""
    part = ws.grow_wear(rig, MAX_CYCLES, model=model, out=tmp_path, until_depth=LIMIT,
                        max_blocks=1)
    assert part.end_criterion is None and not part.complete
    done = ws.resume_wear(tmp_path)
    for name in ("cycles", "block_size", "wear_depth", "wear_increment", "wear_volume"):
        np.testing.assert_array_equal(getattr(done, name), getattr(to_limit, name), name)
    assert done.cycles_to_limit == to_limit.cycles_to_limit
    assert ws.load_wear(tmp_path).cycles_to_limit == to_limit.cycles_to_limit
    again = ws.resume_wear(tmp_path)
    assert len(again.cycles) == len(done.cycles)
    # a deeper limit given on resume continues the same run
    deeper = ws.resume_wear(tmp_path, until_depth=1.5 * LIMIT)
    assert deeper.cycles_to_limit > done.cycles_to_limit and deeper.cycles[-1] > done.cycles[-1]


def test_life_scales_as_one_over_archard_coefficient(rig, model, to_limit):
    """Wear depth ∝ C at fixed geometry, and the geometry a run sees depends only on the depth
    reached, so a run at 2C is the run at C with half the cycles: the geometry update does not
    break this. What can is the block partition: blocks are floor(f·σ/ΔD) cycles, and at 2C
    floor(x/2) is half of floor(x) only when floor(x) is even. With the same partition (halved)
    the two runs are the same computation bit for bit (n/2 cycles at 2ΔD give exactly n·ΔD: ×2 is
    exact in floating point; the crossing (L − D)/(2ΔD) is exactly half too), so the ratio is
    1/2 to round-off; measured on this grid and limit: exactly 0.5 (all blocks even). With an odd
    block the partitions differ by a cycle and the lives by the block-size error of that cycle,
    ~1 % × 1/n (docs/wear.md): bound 1e-3 then. (3 integrations.)"""
    from dataclasses import replace

    C = rig.wear.archard_coefficient
    twice = replace(rig, wear=replace(rig.wear, archard_coefficient=2 * C))
    r2 = ws.grow_wear(twice, MAX_CYCLES, until_depth=LIMIT)
    ratio = r2.cycles_to_limit / to_limit.cycles_to_limit
    grown, grown2 = np.diff(to_limit.cycles)[:-1], np.diff(r2.cycles)[:-1]  # before the last
    if len(grown) == len(grown2) and np.array_equal(2 * grown2, grown):
        assert ratio == pytest.approx(0.5, rel=1e-12)
    else:
        assert ratio == pytest.approx(0.5, rel=1e-3)


def test_halving_the_block_size_changes_the_life_by_under_one_percent(rig, model, to_limit):
    """f = 0.1 (default) → 0.05: the life to the limit moves by < 1 % (first order in f: the
    depth moved 0.48 % for this halving on 24 x 6, docs/wear.md; measured here +0.25 %).
    (5 integrations.)"""
    fine = ws.grow_wear(rig, MAX_CYCLES, model=model, until_depth=LIMIT,
                        block_fraction=ws.BLOCK_FRACTION / 2)
    assert fine.n_blocks > to_limit.n_blocks
    assert fine.cycles_to_limit == pytest.approx(to_limit.cycles_to_limit, rel=0.01)


def test_a_worn_model_is_the_worn_shell_for_callers_that_ask_for_the_new_one(rig, model,
                                                                               to_limit):
    """The model the schedule optimises on: a cycle on it without a wear field is the cycle on
    the worn shell (2 integrations)."""
    from jbopt.cycle import simulate_cycle

    depth = to_limit.wear_depth[-1]
    worn = BearingModel(rig, shell_wear=depth)  # what the schedule optimises on
    a = simulate_cycle(rig, model=worn)
    b = simulate_cycle(rig, model=model, wear_depth=depth.ravel())
    assert a.summary["wear_volume"] == pytest.approx(b.summary["wear_volume"], rel=1e-12)
    assert a.summary["lift_off_speed"] == pytest.approx(b.summary["lift_off_speed"], rel=1e-12)


@pytest.mark.slow
def test_schedule_reoptimises_at_fractions_of_the_limit(rig, tmp_path):
    """The schedule's stages, run in this process: each stage ends where the next fraction of
    the limit is reached and the next starts from its last shell. The optimiser is cut to 2
    Ipopt iterations on 2 pieces: this checks the plumbing, not the optimum. Slow: two ramp
    optimisations (their start points and sensitivities), minutes on a busy machine."""
    from jbopt.problem_io import problem_to_dict

    s = _settings(LIMIT, MAX_CYCLES, ws.BLOCK_FRACTION, None, 2, None, None, (0, 0.5),
                     {"max_iter": 2}, None, None)
    row = run_ramp(problem_to_dict(rig), None, "schedule", s, str(tmp_path))
    assert row["status"] == "ok" and row["stages"] == 2
    assert row["end_criterion"] == "until_depth"
    st = [ws.load_wear(tmp_path / "wear" / "schedule" / f"stage{i}") for i in range(2)]
    assert st[0].end_criterion == "until_depth"
    assert st[0].max_wear_depth[-2] < LIMIT / 2 <= st[0].max_wear_depth[-1]
    assert st[1].cycles[0] == st[0].cycles[-1]
    np.testing.assert_array_equal(st[1].wear_depth[0], st[0].wear_depth[-1])
    assert st[1].cycles_to_limit == row["cycles_to_limit"] > st[0].cycles_to_limit


# ----------------------------------------------------------------------------------------------
# jbopt.life on Dask
# ----------------------------------------------------------------------------------------------
def test_life_over_ramps_on_two_workers(rig, to_limit, tmp_path):
    out = tmp_path / "life"
    res = jbopt.life(rig, LIMIT, ramps=["linear", "fastest", "slow"], cycles=MAX_CYCLES,
                     workers=2, out=out)
    assert [r["ramp"] for r in res.rows] == ["linear", "fastest", "slow"]
    assert all(r["status"] == "ok" and r["end_criterion"] == "until_depth" for r in res.rows)
    # the linear ramp is the problem's own cycle: the same run as grow_wear's
    assert res.cycles_to_limit("linear") == to_limit.cycles_to_limit
    text = (out / LIFE_FILE).read_text()
    header = text.splitlines()[0].split(",")
    for col in ("ramp", "cycles_to_limit", "first_start_wear", "first_lift_off_speed",
                "end_criterion"):
        assert col in header
    assert "nan" not in text.lower()
    assert (out / LIFE_PLOT).stat().st_size > 0
    n, d = res.curves["slow"]
    assert n[0] == 0 and d[-1] >= LIMIT
    assert "cycles to limit" in str(res)
    again = jbopt.life(rig, LIMIT, ramps=["linear", "fastest", "slow"], cycles=MAX_CYCLES,
                       workers=2, out=out, plots=False)  # nothing left to run
    assert again.rows == res.rows
    with pytest.raises(ValueError, match="another problem or setting"):
        jbopt.life(rig, 2 * LIMIT, ramps=["linear"], cycles=MAX_CYCLES, workers=1, out=out)


def test_bad_settings_are_refused_before_any_case(rig, tmp_path):
    with pytest.raises(ValueError, match="ramps = "):
        jbopt.life(rig, LIMIT, ramps=["quick"], out=tmp_path)
    with pytest.raises(ValueError, match="until_depth = -1"):
        jbopt.life(rig, -1e-6, out=tmp_path)
    with pytest.raises(ValueError, match="schedule = "):
        jbopt.life(rig, LIMIT, schedule=(0.5, 0.2), out=tmp_path)
    assert not (tmp_path / LIFE_FILE).exists()


SCRIPT = """
import sys
import jbopt
if __name__ == "__main__":
    rig = jbopt.load_problem(sys.argv[1]).with_grid(16, 4)
    jbopt.life(rig, float(sys.argv[3]), ramps=["slow", "linear", "fastest"], cycles=20000,
               workers=1, out=sys.argv[2], plots=False)
"""


def test_kill_9_resumes_without_redoing_finished_ramps(tmp_path):
    """One worker runs the ramps one after the other; killed after the first row, the rerun
    keeps that row as it was and runs only the others (the interrupted one continues its saved
    wear run)."""
    import psutil

    out = tmp_path / "life"
    script = tmp_path / "run_life.py"
    script.write_text(SCRIPT)
    cmd = [sys.executable, str(script), str(TESTRIG), str(out), repr(2 * LIMIT)]
    proc = subprocess.Popen(cmd, cwd=ROOT, env=ENV, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True)
    path = out / LIFE_FILE
    t0 = time.monotonic()
    while not (path.exists() and path.read_text().count("\n") >= 2):
        assert proc.poll() is None, proc.stderr.read()
        assert time.monotonic() - t0 < 300, "no finished ramp after 300 s"
        time.sleep(0.05)
    children = psutil.Process(proc.pid).children(recursive=True)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    proc.stderr.close()
    _, alive = psutil.wait_procs(children, timeout=30)
    for p in alive:
        p.kill()
    before = path.read_text().splitlines()
    assert 2 <= len(before) < 4, "the run ended before the kill: nothing to resume"
    run = subprocess.run(cmd, cwd=ROOT, env=ENV, capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr
    after = path.read_text().splitlines()
    assert len(after) == 4 and after[:len(before)] == before


# ----------------------------------------------------------------------------------------------
# the command line (16 x 4, as above)
# ----------------------------------------------------------------------------------------------
def test_cli_wear_until_depth_and_resume_to_a_deeper_limit(to_limit, tmp_path, capsys):
    from jbopt.cli import main

    out = tmp_path / "wear"
    assert main(["wear", str(TESTRIG), "--grid", "16x4", "--until-depth", "0.05um", "--out",
                 str(out), "--no-plots", "--quiet"]) == 0
    r = ws.load_wear(out)
    assert r.end_criterion == "until_depth"
    assert r.cycles_to_limit == to_limit.cycles_to_limit  # the same run as grow_wear's
    assert "until_depth after" in capsys.readouterr().out
    # resumed without the flag: the saved limit holds, nothing to grow
    assert main(["wear", "--resume", str(out), "--no-plots", "--quiet"]) == 0
    assert len(ws.load_wear(out).cycles) == len(r.cycles)
    assert main(["wear", "--resume", str(out), "--until-depth", "0.06um", "--no-plots",
                 "--quiet"]) == 0
    assert ws.load_wear(out).cycles_to_limit > r.cycles_to_limit


@pytest.mark.parametrize("flags, text", [
    (["--until-depth", "-1um"], "--until-depth"),
    (["--until-depth", "2 kg"], "--until-depth"),
])
def test_cli_wear_bad_until_depth_exits_2(flags, text, tmp_path, capsys):
    from jbopt.cli import main

    assert main(["wear", str(TESTRIG), "--grid", "16x4", *flags, "--out",
                 str(tmp_path / "w"), "--quiet"]) == 2
    assert text in capsys.readouterr().err


def test_cli_life(to_limit, tmp_path, capfd):
    """(capfd: the worker processes write to the same file descriptors.) The coarse-grid
    warning is said once, by the command: the ramps' wear runs on the workers stay silent."""
    from jbopt.cli import main

    out = tmp_path / "life"
    assert main(["life", str(TESTRIG), "--limit-depth", "0.05um", "--grid", "16x4", "--ramps",
                 "linear", "--workers", "1", "--out", str(out), "--quiet"]) == 0
    text, err = capfd.readouterr()
    assert err.count("is coarse for") == 1, err
    assert "cycles to limit" in text and "life.csv" in text
    assert (out / LIFE_PLOT).exists()
    row = (out / LIFE_FILE).read_text().splitlines()[1].split(",")
    assert row[1] == "linear" and float(row[3]) == to_limit.cycles_to_limit
    assert main(["life", str(TESTRIG), "--limit-depth", "0um", "--out", str(out)]) == 2
    assert main(["life", str(TESTRIG), "--limit-depth", "1um", "--ramps", "quick"]) == 2


def test_life_takes_every_grid_argument_and_freezes_it():
    """grid= as in every call (None, "auto", a Grid, (nc, na), "NCxNA"), written out so that
    every ramp's cycle runs on the same cells: an automatic grid re-chosen per ramp would follow
    each ramp's start (jbopt.autogrid.fastest_acceleration reads the cycle). A stronger drive
    than the problem's gets the finer rings of its faster start."""
    from jbopt.life import life_grid_problem

    base = jbopt.load_problem(TESTRIG)
    own = jbopt.auto_grid(base)
    for grid in ("auto", jbopt.Grid(auto=True)):
        g = life_grid_problem(base, grid).grid
        assert (g.circumferential, g.axial, g.auto) == (own.circumferential, own.axial, False)
    assert life_grid_problem(base, "auto", torque_limit=40.0).grid.circumferential > \
        own.circumferential
    for grid in ((16, 4), "16x4", jbopt.Grid(16, 4)):
        with pytest.warns(jbopt.GridWarning):
            assert life_grid_problem(base, grid).grid == jbopt.Grid(16, 4)
    assert life_grid_problem(base, None).grid == base.grid  # the rig's own graded grid


def test_cli_life_torque_limit_reaches_the_fastest_ramp(rig, tmp_path, capsys):
    """--torque-limit is the drive of the fastest ramp: the command's row is jbopt.life's with
    torque_limit= (and not the problem's 10 N m drive's); a torque that is not positive is
    refused before any case."""
    from jbopt.cli import main

    out = tmp_path / "life"
    assert main(["life", str(TESTRIG), "--limit-depth", "0.05um", "--grid", "16x4", "--ramps",
                 "fastest", "--torque-limit", "20Nm", "--workers", "1", "--out", str(out),
                 "--quiet", "--no-plots"]) == 0
    row = dict(zip(*[line.split(",") for line in (out / LIFE_FILE).read_text().splitlines()]))
    strong = jbopt.life(rig, LIMIT, ramps=["fastest"], cycles=MAX_CYCLES, workers=1,
                        torque_limit=20.0)
    own = jbopt.life(rig, LIMIT, ramps=["fastest"], cycles=MAX_CYCLES, workers=1)
    assert float(row["first_start_wear"]) == strong.row("fastest")["first_start_wear"]
    assert strong.row("fastest")["first_start_wear"] != own.row("fastest")["first_start_wear"]
    capsys.readouterr()
    assert main(["life", str(TESTRIG), "--limit-depth", "1um", "--torque-limit=-2Nm",
                 "--out", str(tmp_path / "bad")]) == 2
    assert "--torque-limit" in capsys.readouterr().err and not (tmp_path / "bad").exists()
