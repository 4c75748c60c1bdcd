"""Design studies (jbopt.studies): study files, rows, Dask runs, kill -9 and resume, a cluster
started separately. Small grids (12x4) and few cases: every cycle takes about a second."""
from __future__ import annotations

import copy
import csv
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path
from types import SimpleNamespace

import psutil
import pytest

import jbopt
from jbopt.cycle import simulate_cycle
from jbopt.problem_io import problem_from_dict
from jbopt.studies import (
    _MODELS,
    RESULTS_FILE,
    UNITS_FILE,
    ResultStore,
    StudyError,
    StudyPlan,
    apply_override,
    case_outputs,
    run_case,
)

ROOT = Path(__file__).resolve().parents[2]
TESTRIG = ROOT / "problems" / "testrig.toml"
PROBLEMS = ROOT / "problems"
GRID = (12, 4)
ENV = {**os.environ, "PYTHONPATH": str(ROOT)}


def _study(tmp_path, body: str, name="s.toml") -> Path:
    """A study file next to a copy of the test-rig problem."""
    shutil.copy(TESTRIG, tmp_path / "testrig.toml")
    path = tmp_path / name
    path.write_text(f'problem = "testrig.toml"\ngrid = "12x4"\n{body}', encoding="utf-8")
    return path


def _rows(out: Path) -> list[dict]:
    with open(out / RESULTS_FILE, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def _cli(*args, **kw):
    return subprocess.run([sys.executable, "-m", "jbopt", "study", *map(str, args)], env=ENV,
                          capture_output=True, text=True, **kw)


LOADS = '"shaft.load" = ["1 kN", "2 kN", "4 kN", "8 kN"]\n'


# ----------------------------------------------------------------------------------------------
# the study file: checked before any case runs
# ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("vary, names", [
    ('"shaft.lod" = ["1 kN"]', ["shaft.lod", "did you mean 'load'"]),
    ('"shaft.load" = ["1 kN", "-2 kN"]', ["shaft.load", '"-2 kN"', "positive"]),
    ('"shaft.load" = ["2 kg"]', ["shaft.load", '"2 kg"', "[mass]"]),
    ('"bearing.supply[3].pressure" = ["1 bar"]', ["bearing.supply[3]", "1 [[supply]]"]),
    ('"shaft.load" = []', ["vary.shaft.load", "non-empty list"]),
    ('"shaft load" = ["1 kN"]', ["shaft load", "not a dotted problem key"]),
])
def test_bad_study_file_names_the_key_and_value(tmp_path, vary, names):
    path = _study(tmp_path, f"[vary]\n{vary}\n")
    with pytest.raises(StudyError) as err:
        StudyPlan.from_file(path)
    for name in names:
        assert name in str(err.value)


def test_a_bad_value_is_one_error_and_the_cli_exits_2_before_any_case(tmp_path, monkeypatch):
    path = _study(tmp_path, '[vary]\n"shaft.load" = ["-1 kN", "1 kN"]\n'
                            '"lubricant.temperature" = ["60 degC", "80 degC", "100 degC"]\n')
    with pytest.raises(StudyError) as err:
        StudyPlan.from_file(path)
    assert len(str(err.value).splitlines()) == 1  # three cases share the bad load: one error
    import jbopt.studies
    from jbopt.cli import main

    def no_run(*a, **k):
        raise AssertionError("a case ran although the study file is bad")

    monkeypatch.setattr(jbopt.studies, "_run_cases", no_run)
    out = tmp_path / "out"
    code = main(["study", str(path), "--out", str(out), "--quiet"])
    assert code == 2
    assert not out.exists()


def test_a_coarse_grid_is_said_once_before_any_case(tmp_path, monkeypatch, capsys):
    """12x4 is far coarser than converged for the rig's start-up wear (jbopt.grid_warning): the
    command says so on one line before the study runs, naming how many cases; the API raises one
    jbopt.GridWarning. A grid at the cases' automatic size says nothing."""
    import jbopt.studies
    from jbopt.cli import main

    class Stop(Exception):  # the cases would run here: the warning must come before
        pass

    def stop(*a, **k):
        raise Stop

    monkeypatch.setattr(jbopt.studies, "_run_cases", stop)
    path = _study(tmp_path, '[vary]\n"shaft.load" = ["1 kN", "2 kN"]\n')
    assert main(["study", str(path), "--out", str(tmp_path / "o1"), "--quiet"]) == 1
    err = capsys.readouterr().err.splitlines()
    lines = [line for line in err if "is coarse for" in line]
    assert len(lines) == 1 and lines[0].startswith("jbopt study: warning: grid 12x4")
    assert "[2 of 2 cases; the first: case 1 (shaft.load = \"1 kN\")]" in lines[0]
    with pytest.warns(jbopt.GridWarning, match="2 of 2 cases") as record, pytest.raises(Stop):
        jbopt.study(path, tmp_path / "o2", progress=False)
    assert len(record) == 1
    assert StudyPlan.from_file(path, grid="auto").grid_warning() is None


def test_fingerprint_and_description_name_the_grid(tmp_path):
    """A results directory records the grid it was run on: NCxNA as [NC, NA], the automatic
    grid as "auto" (it held the word's letters); the plan's one-line description says "each
    case's automatic grid" (it said "axu grid"), also when the problem itself is on its automatic
    grid (it said "the problem's grid")."""
    path = _study(tmp_path, '[vary]\n"shaft.load" = ["1 kN"]\n')
    assert StudyPlan.from_file(path, grid="auto").fingerprint["grid"] == "auto"
    assert "on each case's automatic grid" in str(StudyPlan.from_file(path, grid="auto"))
    heavy = tmp_path / "heavy.toml"  # a problem on its automatic grid: the study says so
    heavy.write_text(f'problem = "{(PROBLEMS / "heavy_thin_oil.toml").as_posix()}"\n'
                     '[vary]\n"shaft.load" = ["4 kN", "8 kN"]\n', encoding="utf-8")
    assert "on each case's automatic grid (the problem's grid)" in str(StudyPlan.from_file(heavy))
    own = tmp_path / "own.toml"  # the rig's own [grid] (48x4 graded)
    own.write_text(f'problem = "{TESTRIG.as_posix()}"\n[vary]\n"shaft.load" = ["1 kN"]\n',
                   encoding="utf-8")
    assert "on the problem's grid," in str(StudyPlan.from_file(own))
    assert "on 24x6 grid" in str(StudyPlan.from_file(path, grid=(24, 6)))
    assert StudyPlan.from_file(path, grid=(24, 6)).fingerprint["grid"] == [24, 6]


def test_both_vary_and_cases_is_refused(tmp_path):
    path = _study(tmp_path, '[vary]\n"shaft.load" = ["1 kN"]\n[[cases]]\n"shaft.load" = "2 kN"\n')
    with pytest.raises(StudyError, match="exactly one of"):
        StudyPlan.from_file(path)


def test_factorial_and_explicit_cases(tmp_path):
    plan = StudyPlan.from_file(_study(tmp_path, "[vary]\n" + LOADS
                                      + '"cycle.ramp_up" = ["0.2 s", "0.5 s"]\n'))
    assert len(plan) == 8 and plan.keys == ("shaft.load", "cycle.ramp_up")
    assert len({c.id for c in plan.cases}) == 8
    assert plan.cases[1].values == {"shaft.load": "1 kN", "cycle.ramp_up": "0.5 s"}
    assert plan.cases[1].si == {"shaft.load": 1000.0, "cycle.ramp_up": 0.5}
    assert plan.grid == GRID
    again = StudyPlan.from_file(tmp_path / "s.toml")
    assert [c.id for c in again.cases] == [c.id for c in plan.cases]  # ids are stable

    explicit = StudyPlan.from_file(_study(tmp_path, (
        '[[cases]]\n"shaft.load" = "1 kN"\n"bearing.supply[0].pressure" = "0.1 MPa"\n'
        '[[cases]]\n"shaft.load" = "3 kN"\n'), name="c.toml"))
    assert len(explicit) == 2
    # a key a case leaves out keeps the problem file's value, as written there
    assert explicit.cases[1].values["bearing.supply[0].pressure"] == "0.05 MPa"
    assert explicit.cases[0].doc["bearing"]["supply"][0]["pressure"] == "0.1 MPa"
    assert explicit.cases[1].doc["shaft"]["load"] == "3 kN"


# ----------------------------------------------------------------------------------------------
# the task and the rows
# ----------------------------------------------------------------------------------------------
def _doc(**overrides):
    import tomllib

    doc = tomllib.loads(TESTRIG.read_text(encoding="utf-8"))
    for key, value in overrides.items():
        apply_override(doc, key.replace("__", "."), value)
    return doc


def test_never_lifted_off_and_error_rows_have_no_nan(tmp_path):
    rows = [run_case(_doc(cycle__top_speed="300 rpm", shaft__load="4 kN"), GRID, "slow"),
            run_case(_doc(solver__atol=1e-40), GRID, "bad")]
    slow, bad = rows
    assert slow["status"] == "ok"
    assert slow["lifted_off"] is False and slow["lift_off_speed_rad_s"] is None
    assert slow["lift_off_hersey_number"] is None
    assert bad["status"].startswith("error: IDAS failed")
    store = ResultStore(tmp_path, ["case_id", "status", *jbopt.studies.OUTPUT_UNITS])
    for row in rows:
        store.write(row)
    written = {r["case_id"]: r for r in _rows(tmp_path)}
    cells = [v.lower() for r in written.values() for v in r.values()]
    assert not {"nan", "inf", "-inf", "none"} & set(cells)
    slow_row = written["slow"]
    assert slow_row["lift_off_speed_rad_s"] == "" and slow_row["lifted_off"] == "false"
    assert written["bad"]["breakaway_torque"] == ""
    units = json.loads((tmp_path / UNITS_FILE).read_text())
    assert units["lift_off_speed_rad_s"] == "rad/s" and units["wall_time"] == "s"


def test_a_row_cut_by_a_kill_is_dropped_and_another_study_is_refused(tmp_path):
    columns = ["case_id", "shaft.load", "status", *jbopt.studies.OUTPUT_UNITS]
    store = ResultStore(tmp_path, columns, {"problem": "a"})
    store.write({"case_id": "one", "shaft.load": "1 kN", "status": "ok", "wall_time": 1.5})
    with open(tmp_path / RESULTS_FILE, "a") as f:
        f.write("two,2 kN,ok,tr")  # the process died in the middle of a row
    again = ResultStore(tmp_path, columns, {"problem": "a"})
    assert list(again.done) == ["one"]
    assert (tmp_path / RESULTS_FILE).read_text().endswith("\n")
    assert again.table().rows[0]["wall_time"] == 1.5
    with pytest.raises(StudyError, match="another study"):
        ResultStore(tmp_path, columns, {"problem": "b"})


def test_cases_differing_in_the_ramp_share_one_model_with_the_same_numbers():
    _MODELS.clear()
    docs = [_doc(cycle__ramp_up=t) for t in ("0.3 s", "0.6 s")]
    rows = [run_case(d, GRID, str(i)) for i, d in enumerate(docs)]
    assert len(_MODELS) == 1  # the ramp is a DAE parameter: no second model
    fresh = problem_from_dict(copy.deepcopy(docs[1])).with_grid(*GRID)
    expected = case_outputs(fresh, simulate_cycle(fresh))
    for key in ("wear_volume_start_up", "lift_off_speed_rad_s", "breakaway_torque",
                "friction_energy"):
        assert rows[1][key] == expected[key]  # the same DAE and integrator: bit for bit


def test_a_missing_summary_value_may_be_nan_or_none():
    problem = problem_from_dict(_doc()).with_grid(*GRID)
    result = simulate_cycle(problem)
    for missing in (float("nan"), None):
        summary = {**result.summary, "lift_off_speed": missing, "touch_down_speed": missing}
        fake = SimpleNamespace(summary=summary, speed_rpm=result.speed_rpm, phase=result.phase,
                               friction_torque=result.friction_torque)
        row = case_outputs(problem, fake)
        assert row["lifted_off"] is False and row["lift_off_speed_rad_s"] is None
        assert row["touched_down"] is False and row["touch_down_speed_rad_s"] is None
        assert row["lift_off_hersey_number"] is None


# ----------------------------------------------------------------------------------------------
# Dask: a local cluster of 2 workers, kill -9 and resume, a cluster started separately
# ----------------------------------------------------------------------------------------------
def test_two_workers_on_a_local_cluster(tmp_path):
    path = _study(tmp_path, "[vary]\n" + LOADS)
    table = jbopt.study(path, tmp_path / "out", workers=2, progress=False)
    assert len(table) == 4 and not table.failed
    assert table.column("shaft.load") == ["1 kN", "2 kN", "4 kN", "8 kN"]
    assert len({w for w in table.column("worker")}) == 2  # both processes ran cases
    assert table.column("grid") == ["12x4"] * 4  # the cells each case ran on
    again = jbopt.study(path, tmp_path / "out", workers=2, progress=False)  # nothing to run
    assert again.rows == table.rows


def _wait_rows(path: Path, n: int, proc, timeout=180.0) -> int:
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if path.exists():
            rows = path.read_text().count("\n") - 1
            if rows >= n:
                return rows
        assert proc.poll() is None, proc.stderr.read()
        time.sleep(0.05)
    raise AssertionError(f"fewer than {n} rows after {timeout} s")


def _running_study(tmp_path):
    """`jbopt study` of 6 cases on 2 workers, once its first row is written: (process, study
    file, out, rows seen, the process's children then)."""
    path = _study(tmp_path, '[vary]\n"shaft.load" = ["1 kN", "2 kN", "4 kN"]\n'
                            '"cycle.ramp_up" = ["0.3 s", "0.5 s"]\n')
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "jbopt", "study", str(path), "--out", str(out),
                             "--workers", "2", "--quiet", "--no-plots"], env=ENV,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    seen = _wait_rows(out / RESULTS_FILE, 1, proc)
    return proc, path, out, seen, psutil.Process(proc.pid).children(recursive=True)


def test_kill_9_loses_no_finished_case_and_a_rerun_runs_only_the_missing(tmp_path):
    proc, path, out, seen, children = _running_study(tmp_path)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    proc.stderr.close()
    gone, alive = psutil.wait_procs(children, timeout=30)
    for p in alive:  # the cluster's processes should follow their parent; clean up if not
        p.kill()
    assert not alive, f"worker processes outlived the killed study: {alive}"
    before = _rows(out)
    assert seen <= len(before) < 6, "the study ended before the kill: nothing to resume"

    run = _cli(path, "--out", out, "--workers", "2", "--no-plots", timeout=300)
    assert run.returncode == 0, run.stderr
    assert f"{6 - len(before)} to run" in run.stdout
    after = _rows(out)
    assert len(after) == 6 and len({r["case_id"] for r in after}) == 6
    assert after[:len(before)] == before  # finished rows kept as they were
    assert all(r["status"] == "ok" for r in after)


_GIL_HOLDER = """
import os, sys
from jbopt.studies import _client

def hold(path):
    with open(path, "w") as f:
        f.write(str(os.getpid()))
    return 3 ** 100_000_000 > 0  # one C call that never releases the GIL: ~100 s

if __name__ == "__main__":  # the spawned worker imports this file as well
    with _client(1, None, 1) as client:
        client.submit(hold, sys.argv[1], pure=False).result()
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="prctl(PR_SET_PDEATHSIG)")
def test_a_worker_in_a_call_holding_the_gil_dies_with_its_killed_parent(tmp_path):
    """A kill -9 of the process that runs a local cluster ends a worker busy in a C call that
    holds the GIL (as IDAS with KLU does through a whole integrator call), at once. Dask's own
    watch of the parent is a Python thread: before jbopt.worker_plugin such a worker computed on
    until its call returned (the big power here: about 100 s; a heavy KLU case: 18 min)."""
    script, pid_file = tmp_path / "hold.py", tmp_path / "worker.pid"
    script.write_text(_GIL_HOLDER, encoding="utf-8")
    proc = subprocess.Popen([sys.executable, str(script), str(pid_file)], env=ENV,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        t0 = time.monotonic()
        while not (pid_file.exists() and pid_file.read_text()) and time.monotonic() - t0 < 120:
            assert proc.poll() is None, "the cluster did not start"
            time.sleep(0.05)
        worker = psutil.Process(int(pid_file.read_text()))
        time.sleep(1.0)  # inside the power by now
        assert worker.is_running() and worker.status() != psutil.STATUS_ZOMBIE
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        gone, alive = psutil.wait_procs([worker], timeout=10)
    finally:
        proc.kill()
    for p in alive:
        p.kill()
    assert not alive, "the worker outlived its killed parent"


def test_sigterm_ends_the_study_like_ctrl_c_and_stops_its_workers(tmp_path):
    """`kill PID` (a batch system's time limit): exit 143 in one line, the Dask workers stopped
    with the command and every finished row kept. Before, Python's default ended the command at
    once and left the cluster's workers computing until their IDAS call returned (measured, 192x32
    with KLU, which holds the GIL through a call: the workers ended 15 and 24 s after the
    command; now 4-6 s after the signal, before the command ends)."""
    proc, _, out, seen, children = _running_study(tmp_path)
    proc.send_signal(signal.SIGTERM)
    try:
        code = proc.wait(timeout=60)
    finally:
        proc.kill()
    gone, alive = psutil.wait_procs(children, timeout=10)  # gone when the command is
    for p in alive:
        p.kill()
    stderr = proc.stderr.read()
    proc.stderr.close()
    assert code == 143, stderr
    assert not alive, f"worker processes outlived the terminated study: {alive}"
    assert stderr.strip().splitlines()[-1] == "jbopt study: terminated (SIGTERM)", stderr
    assert "Traceback" not in stderr, stderr
    rows = _rows(out)
    assert seen <= len(rows) < 6 and all(r["status"] == "ok" for r in rows)


@pytest.fixture
def dask_cluster(tmp_path):
    """A scheduler and one worker started as separate commands (loopback only)."""
    scheduler_file = tmp_path / "scheduler.json"
    procs = [subprocess.Popen([sys.executable, "-m", "dask", "scheduler", "--host", "127.0.0.1",
                               "--port", "0", "--no-dashboard", "--scheduler-file",
                               str(scheduler_file)], env=ENV, stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)]
    try:
        t0 = time.monotonic()
        while not scheduler_file.exists() and time.monotonic() - t0 < 60:
            time.sleep(0.1)
        address = json.loads(scheduler_file.read_text())["address"]
        procs.append(subprocess.Popen(
            [sys.executable, "-m", "dask", "worker", address, "--nworkers", "1", "--nthreads", "1",
             "--host", "127.0.0.1", "--no-dashboard"], env=ENV, stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL))
        yield address
    finally:
        for p in reversed(procs):  # worker first, then the scheduler
            p.terminate()
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()


def test_a_cluster_started_separately_through_scheduler(tmp_path, dask_cluster):
    path = _study(tmp_path, '[vary]\n"shaft.load" = ["1 kN", "2 kN"]\n'
                            '"cycle.top_speed" = ["300 rpm", "3000 rpm"]\n')
    run = _cli(path, "--out", tmp_path / "out", "--scheduler", dask_cluster, timeout=300)
    assert run.returncode == 0, run.stderr
    rows = _rows(tmp_path / "out")
    assert len(rows) == 4 and all(r["status"] == "ok" for r in rows)
    assert len({r["worker"] for r in rows}) == 1  # the one separately started worker
    slow = [r for r in rows if r["cycle.top_speed"] == "300 rpm" and r["shaft.load"] == "2 kN"]
    assert slow[0]["lifted_off"] == "false" and slow[0]["lift_off_speed_rad_s"] == ""
    for name in ("contours.png", "stribeck.png", "breakaway.png"):
        assert (tmp_path / "out" / name).stat().st_size > 0


def test_a_task_that_kills_its_worker_is_a_row_and_the_others_finish():
    """jbopt.studies.run_tasks, the task loop of study, life and front: a task whose worker
    process dies (here it exits, as on a crash or when the system kills it for memory) comes
    back as the ``died`` row once Dask gives up on it; the other tasks' rows arrive as usual.
    (Stdlib callables as tasks: the workers import them by name.)"""
    import os

    from jbopt.studies import run_tasks

    rows = {}
    run_tasks({"fine": (dict, ([("case_id", "fine"), ("status", "ok")],), "jbopt-test-fine"),
               "crash": (os._exit, (3,), "jbopt-test-crash")}, 1, None,
              lambda item, row: rows.__setitem__(item, row),
              lambda item, err: {"case_id": item, "status": f"error: died ({err})"})
    assert rows["fine"] == {"case_id": "fine", "status": "ok"}
    assert rows["crash"]["status"].startswith("error: died")
