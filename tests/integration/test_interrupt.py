"""Ctrl-C during a cycle: exit 130, one line "interrupted at t = ... s (... rpm)", the partial
result kept (written by the command as on a solver failure), no traceback."""
from __future__ import annotations

import contextlib
import io
import json
import os
import signal
import subprocess
import sys
import threading
import time

import pytest
from _paths import ROOT, TESTRIG

from jbopt import interrupt
from jbopt.cli import main
from jbopt.cycle import simulate_cycle
from jbopt.problem_io import load_problem
from jbopt.simulator import Simulator


@pytest.fixture
def ctrl_c_in_second_idas_call(monkeypatch):
    """The second IDAS call gets a SIGINT in the middle and fails the way CasADi makes it fail:
    the KeyboardInterrupt is caught inside the residual and IDAS reports a residual failure."""
    real, calls = Simulator.step, []

    def interrupted(self, x, z, pv, taus):
        calls.append(1)
        if len(calls) == 2:
            try:
                signal.raise_signal(signal.SIGINT)
            except KeyboardInterrupt:
                raise RuntimeError('IDASolve returned "IDA_RES_FAIL"') from None
        return real(self, x, z, pv, taus)

    monkeypatch.setattr(Simulator, "step", interrupted)


def test_simulate_cycle_raises_interrupted_with_the_partial_result(ctrl_c_in_second_idas_call):
    problem = load_problem(TESTRIG)
    with pytest.raises(interrupt.Interrupted) as info:
        simulate_cycle(problem, grid=(16, 4))
    partial = info.value.partial
    assert partial is not None and partial.summary["complete"] is False
    # the first chunk of the ramp up was integrated, the second was interrupted
    assert 0 < partial.t[-1] < problem.cycle.ramp_up
    assert str(info.value) == (f"interrupted at t = {partial.t[-1]:.6g} s "
                               f"({partial.speed_rpm[-1]:.6g} rpm)")


def test_cli_maps_ctrl_c_to_130_and_writes_the_partial_result(ctrl_c_in_second_idas_call,
                                                              tmp_path):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(["simulate", str(TESTRIG), "--grid", "16x4", "--out", str(tmp_path),
                     "--quiet", "--no-plots"])
    assert code == 130
    # besides the coarse-grid warning line (16x4 is far from converged), one line
    lines = [x for x in err.getvalue().splitlines() if ": warning: grid " not in x]
    assert len(lines) == 1 and lines[0].startswith("jbopt simulate: interrupted at t = ")
    assert "IDAS failed" not in err.getvalue()
    assert "INCOMPLETE" in out.getvalue()
    assert json.loads((tmp_path / "summary.json").read_text())["complete"] is False


def test_ctrl_c_on_a_running_jbopt_simulate(tmp_path):
    """The real thing: SIGINT to `jbopt simulate` while IDAS integrates."""
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    log = tmp_path / "stdout.txt"
    with open(log, "w") as stdout:
        proc = subprocess.Popen(
            [sys.executable, "-m", "jbopt", "simulate", str(TESTRIG), "--grid", "64x16", "--out",
             str(tmp_path), "--no-plots"], stdout=stdout, stderr=subprocess.PIPE, env=env,
            text=True)
    err, started = [], threading.Event()

    def read():  # stderr as it comes: the progress bar says the integration has begun
        for chunk in iter(lambda: proc.stderr.read(1), ""):
            err.append(chunk)
            if "cycle:" in "".join(err[-40:]):
                started.set()

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    try:
        assert started.wait(120), "the progress bar never appeared: " + "".join(err)
        # into the integration: the 64x16 cycle takes 20-25 s CPU (docs/speed.md), so 1.5 s is
        # well inside it (32x8, 2 s since the nested-dissection state order, was too short)
        time.sleep(1.5)
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=120)
    finally:
        proc.kill()
        reader.join(10)
        proc.stderr.close()
    stderr = "".join(err)
    assert proc.returncode == 130, stderr
    assert "jbopt simulate: interrupted at t = " in stderr
    assert "Traceback" not in stderr and "failed" not in stderr, stderr
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["complete"] is False
    assert f"interrupted at t = {summary['duration']:.6g} s" in stderr
    assert "partial result written to" in log.read_text()


# -- Ctrl-C at any other moment: start-up imports, parsing, writing files -----------------------
CTRL_C_ON_IMPORT = '''
import os, signal, sys


class CtrlCOnImport:
    """Ctrl-C at the moment the module named in $JBOPT_TEST_CTRL_C_AT starts to be imported."""

    def find_spec(self, name, path=None, target=None):
        if name == os.environ.get("JBOPT_TEST_CTRL_C_AT"):
            sys.meta_path.remove(self)
            signal.raise_signal(signal.SIGINT)
        return None


sys.meta_path.insert(0, CtrlCOnImport())
'''


@pytest.mark.parametrize("launcher", ["python -m jbopt", "jbopt script"])
@pytest.mark.parametrize("module", [
    "numpy",  # the first heavy import of `import jbopt`, before any code of the command
    "casadi",  # later in `import jbopt`
    "jbopt.cli.simulate",  # inside main(), while the parser is built
])
def test_ctrl_c_while_jbopt_starts(module, launcher, tmp_path):
    """One line, exit 130, no traceback, nothing written. The Ctrl-C is raised by an import hook
    (sitecustomize on PYTHONPATH) when `module` begins to load: a real signal at a moment a
    timer could not hit reliably. No model is built, so each case costs only the imports."""
    (tmp_path / "sitecustomize.py").write_text(CTRL_C_ON_IMPORT)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(tmp_path), str(ROOT)]),
               JBOPT_TEST_CTRL_C_AT=module)
    args = ["simulate", str(TESTRIG), "--grid", "16x4", "--out", str(tmp_path / "out")]
    if launcher == "jbopt script":  # what pip installs for [project.scripts] jbopt
        script = tmp_path / "bin" / "jbopt"
        script.parent.mkdir()
        script.write_text("import sys\nfrom jbopt.cli import main\nsys.exit(main())\n")
        cmd = [sys.executable, str(script), *args]
    else:
        cmd = [sys.executable, "-m", "jbopt", *args]
    run = subprocess.run(cmd, capture_output=True, text=True, timeout=300, env=env, cwd=tmp_path)
    assert run.returncode == 130, run.stderr
    assert run.stderr == "jbopt simulate: interrupted\n", run.stderr
    assert not (tmp_path / "out").exists()


def test_ctrl_c_while_parsing_the_flags(monkeypatch):
    import jbopt.cli.simulate

    def grid_type(text):  # Ctrl-C while argparse reads --grid
        signal.raise_signal(signal.SIGINT)

    monkeypatch.setattr(jbopt.cli.simulate, "grid_type", grid_type)
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = main(["simulate", str(TESTRIG), "--grid", "16x4"])
    assert code == 130
    assert err.getvalue() == "jbopt simulate: interrupted\n"


def _ctrl_c_before(fn):
    def interrupted(*args, **kwargs):
        signal.raise_signal(signal.SIGINT)
        return fn(*args, **kwargs)

    return interrupted


@pytest.mark.parametrize("at", ["summary.json", "film.png"])
def test_ctrl_c_while_simulate_writes_names_the_files_not_written(at, tmp_path, monkeypatch):
    """The file in progress is finished (a half-written file would look complete), the rest is
    not written, and the one line names them. 16x4: the cycle only has to exist. The figures
    are drawn here, in order (JBOPT_PLOT_WORKERS=0), so the files written are known; a Ctrl-C
    while worker processes draw is tests/unit/test_plot_workers.py's."""
    import jbopt.io
    from jbopt.plots.cycle import NEEDS_MODEL, PLOTS

    monkeypatch.setenv("JBOPT_PLOT_WORKERS", "0")
    if at == "summary.json":
        monkeypatch.setattr(jbopt.io, "save_cycle", _ctrl_c_before(jbopt.io.save_cycle))
    else:
        monkeypatch.setitem(PLOTS, "film", _ctrl_c_before(PLOTS["film"]))
    out, err = tmp_path / "out", io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = main(["simulate", str(TESTRIG), "--grid", "16x4", "--out", str(out), "--quiet"])
    assert code == 130
    data = ["summary.json", "timeseries.csv", "fields.npz", "problem.toml"]
    pngs = [f"{name}.png" for name in PLOTS]  # all of them: the result has its model
    assert not NEEDS_MODEL - set(PLOTS)
    done = data if at == "summary.json" else data + pngs[:pngs.index("film.png") + 1]
    missing = [n for n in data + pngs if n not in done]
    lines = [x for x in err.getvalue().splitlines() if ": warning: grid " not in x]
    assert lines == [f"jbopt simulate: interrupted while writing to {out}; not written: "
                     + ", ".join(missing)]
    assert sorted(p.name for p in out.iterdir()) == sorted(done)
    assert json.loads((out / "summary.json").read_text())["complete"] is True


def test_ctrl_c_while_wear_writes_its_plots(tmp_path, monkeypatch):
    """The run's state is saved; the line names the figures not written. 16x4 and 10 cycles:
    one block, the figures only have to be asked for."""
    import jbopt.plots.wear

    monkeypatch.setattr(jbopt.plots.wear, "plot_scar_profiles",
                        _ctrl_c_before(jbopt.plots.wear.plot_scar_profiles))
    out, err = tmp_path / "out", io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = main(["wear", str(TESTRIG), "--cycles", "10", "--grid", "16x4", "--out", str(out),
                     "--quiet"])
    assert code == 130
    lines = [x for x in err.getvalue().splitlines() if ": warning: grid " not in x]
    assert lines == [f"jbopt wear: interrupted while writing to {out}; not written: "
                     f"scar_map.png, new_vs_worn.png; every block is saved in {out}"]
    names = {p.name for p in out.iterdir()}
    assert {"wear_state.npz", "scar_growth.png", "scar_profiles.png"} <= names
    assert not {"scar_map.png", "new_vs_worn.png"} & names
