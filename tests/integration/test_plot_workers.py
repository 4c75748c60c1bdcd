"""jbopt.plots.workers: the cycle's figures drawn in forked processes, as this process draws them.

One 16x4 cycle of the test rig serves the module: the figures only need a result with its model,
not a converged one.
"""
import multiprocessing.connection
import signal
import sys
import time

import pytest

from jbopt.autogrid import on_grid
from jbopt.cycle import simulate_cycle
from jbopt.model import BearingModel
from jbopt.plots import cycle as plots
from jbopt.plots.workers import PlotWorkers

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"),
                                reason="workers fork on Linux only; elsewhere this process draws")


@pytest.fixture(scope="module")
def cycle(rig):
    problem = on_grid(rig, (16, 4))
    model = BearingModel(problem)
    return model, simulate_cycle(problem, model=model)


def test_the_workers_draw_the_same_files_as_save_cycle_plots(cycle, tmp_path):
    """Byte for byte: the workers draw from the same result and model (forked), with the same
    matplotlib, so the PNGs are identical to those drawn here."""
    model, result = cycle
    here = plots.save_cycle_plots(result, tmp_path / "here")
    with PlotWorkers(model, n=2) as workers:
        names = workers.names(result)
        written = workers.draw(result, tmp_path / "workers", names)
        assert set(workers.cpu_seconds) == set(names)  # each figure was drawn by a worker
    assert names == list(here) and written == [f"{n}.png" for n in here]
    for name, path in here.items():
        assert (tmp_path / "workers" / f"{name}.png").read_bytes() == path.read_bytes(), name


def test_without_a_model_the_figures_that_need_one_are_left_out(cycle, tmp_path):
    import dataclasses

    model, result = cycle
    bare = dataclasses.replace(result, model=None)
    with PlotWorkers(model, n=1) as workers:
        names = workers.names(bare)
        written = workers.draw(bare, tmp_path, names)
    assert names == [n for n in plots.PLOTS if n not in plots.NEEDS_MODEL]
    assert written == [f"{n}.png" for n in names]
    assert not workers.cpu_seconds  # a result of another model: drawn here, not by the workers


def test_a_worker_that_dies_leaves_its_figures_to_the_main_process(cycle, tmp_path):
    model, result = cycle
    with PlotWorkers(model, n=1) as workers:
        names = workers.names(result)
        workers._process.kill()
        workers._process.join()
        written = workers.draw(result, tmp_path, names)
    assert written == [f"{n}.png" for n in names]
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(written)


def test_a_figure_that_fails_in_a_worker_fails_here_too(cycle, tmp_path, monkeypatch):
    """A worker reports the failure; the main process draws that figure itself, where the
    error reaches the caller (the command's one-line error) instead of vanishing."""
    model, result = cycle

    def broken(result, path):
        raise RuntimeError("no such figure")

    monkeypatch.setitem(plots.PLOTS, "locus", broken)  # before the fork: workers see it too
    with PlotWorkers(model, n=2) as workers:
        names = workers.names(result)
        with pytest.raises(RuntimeError, match="no such figure"):
            workers.draw(result, tmp_path, names)
        assert "locus.png" not in workers.written and len(workers.written) == len(names) - 1


def test_ctrl_c_while_workers_draw_leaves_no_half_written_file(cycle, tmp_path, monkeypatch):
    """Ctrl-C (SIGINT to this process; the workers ignore it) once the drawing has begun: the
    figures in progress are finished, none is started after, and :attr:`written` names exactly
    the files there are."""
    model, result = cycle

    def slower(plot):
        def draw(result, path):
            time.sleep(1.0)
            plot(result, path)

        return draw

    for name in ("film_maps", "mixed_phase"):  # the two handed out first
        monkeypatch.setitem(plots.PLOTS, name, slower(plots.PLOTS[name]))
    # The SIGINT comes when the main process first waits for its workers, both figures handed
    # out (not on a timer: on a loaded machine a timer may fire before or after that moment)
    real_wait, calls = multiprocessing.connection.wait, []

    def wait_interrupted(*args, **kwargs):
        calls.append(1)
        if len(calls) == 1:
            signal.raise_signal(signal.SIGINT)
        return real_wait(*args, **kwargs)

    monkeypatch.setattr(multiprocessing.connection, "wait", wait_interrupted)
    with PlotWorkers(model, n=2) as workers:
        names = workers.names(result)
        with pytest.raises(KeyboardInterrupt):
            workers.draw(result, tmp_path, names)
        written = list(workers.written)
    assert len(calls) > 1  # the interrupted hand-out, then the wait for the figures in progress
    assert sorted(written) == sorted(p.name for p in tmp_path.iterdir())
    assert {"film_maps.png", "mixed_phase.png"} <= set(written)  # in progress: finished
    assert len(written) < len(names)


def test_workers_stopped_before_they_are_ready_end_quietly(cycle, capfd):
    """A run that fails before its plots (an IDAS or rest-state failure) closes the workers
    while the first may still be getting ready: it must end without a traceback."""
    model, _ = cycle
    workers = PlotWorkers(model, n=2)
    workers.close()
    assert workers._process is None
    assert "Traceback" not in capfd.readouterr().err


KILLED_MAIN = """
import os, sys, time
from jbopt import load_problem
from jbopt.autogrid import on_grid
from jbopt.model import BearingModel
from jbopt.plots.workers import PlotWorkers
workers = PlotWorkers(BearingModel(on_grid(load_problem(sys.argv[1]), (16, 4))), n=2)
workers.names(None)  # both ready: the first has forked the second
print(workers._process.pid, flush=True)
time.sleep(60)
"""


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/status") as f:
            return "\nState:\tZ" not in f.read()  # a zombie has exited
    except FileNotFoundError:
        return False


def _children(pid: int) -> list[int]:
    try:
        with open(f"/proc/{pid}/task/{pid}/children") as f:
            return [int(c) for c in f.read().split()]
    except FileNotFoundError:
        return []


def test_workers_end_when_the_main_process_is_killed(tmp_path):
    """kill -9 of jbopt simulate (no exit handler runs) must not leave workers behind: each
    worker holds only its own end of its pipe, so the main process's death closes the pipes and
    the workers' reads end them."""
    import os
    import subprocess

    from _paths import ROOT, TESTRIG

    with subprocess.Popen([sys.executable, "-c", KILLED_MAIN, str(TESTRIG)], cwd=ROOT,
                          stdout=subprocess.PIPE, text=True) as main:
        first = int(main.stdout.readline())
        workers = [first, *_children(first)]
        assert len(workers) == 2 and all(_alive(p) for p in workers)
        main.kill()
    deadline = time.monotonic() + 20.0
    while any(_alive(p) for p in workers) and time.monotonic() < deadline:
        time.sleep(0.1)
    left = [p for p in workers if _alive(p)]
    for pid in left:
        os.kill(pid, signal.SIGKILL)
    assert not left, f"workers {left} outlived the main process"
