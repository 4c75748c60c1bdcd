"""The `jbopt` command in-process: simulate (one small cycle, shared), steady, bad input."""
from __future__ import annotations

import contextlib
import io
import json
import math
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from _paths import ROOT
from _paths import TESTRIG as TESTRIG_PATH

from jbopt.cli import main
from jbopt.convergence import grid_warning
from jbopt.io import load_cycle_summary, load_fields, load_timeseries
from jbopt.problem_io import load_problem
from jbopt.results import CycleResult

TESTRIG = str(TESTRIG_PATH)
GRID = "16x4"

SUMMARY_KEYS = ("breakaway_torque", "lift_off_speed", "touch_down_speed", "wear_volume_start_up",
                "wear_volume_stopping", "peak_asperity_pressure", "friction_energy", "cpu_time",
                "idas")
STEADY_KEYS = ("eccentricity_ratio", "attitude_angle_deg", "min_film_thickness",
               "max_film_pressure", "friction_torque", "friction_coefficient", "side_flow",
               "asperity_load_share")
PLOTS = ("friction", "film", "locus", "pressure_maps", "wear")


def _run(argv):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(argv)
    return SimpleNamespace(code=code, out=out.getvalue(), err=err.getvalue())


def _strict_json(text):
    def reject(name):
        raise ValueError(f"non-standard JSON constant {name}")

    return json.loads(text, parse_constant=reject)


@pytest.fixture(scope="module")
def cycle(tmp_path_factory):
    """ONE small cycle through the CLI, shared by every test of this module."""
    out = tmp_path_factory.mktemp("cycle") / "testrig"
    run = _run(["simulate", TESTRIG, "--grid", GRID, "--out", str(out), "--quiet"])
    run.dir = out
    return run


@pytest.fixture
def no_work(monkeypatch):
    """Fail loudly if a bad-input test would build a model or integrate."""
    import jbopt.cycle
    import jbopt.model

    def boom(*a, **k):
        raise AssertionError("expensive work started despite bad input")

    monkeypatch.setattr(jbopt.model, "BearingModel", boom)
    monkeypatch.setattr(jbopt.cycle, "simulate_cycle", boom)


# -- simulate ----------------------------------------------------------------------------------
def test_simulate_succeeds_and_prints_summary(cycle):
    assert cycle.code == 0, cycle.err
    assert "breakaway torque" in cycle.out and "lift-off speed" in cycle.out
    assert str(cycle.dir) in cycle.out
    # --quiet: no progress bar; only the one-line warning that 16x4 is a coarse grid
    warning = grid_warning(load_problem(TESTRIG), (16, 4))
    assert cycle.err == f"jbopt simulate: {warning}\n"


def test_simulate_writes_all_files(cycle):
    for name in ("summary.json", "timeseries.csv", "fields.npz", "problem.toml",
                 *(f"{p}.png" for p in PLOTS)):
        path = cycle.dir / name
        assert path.is_file() and path.stat().st_size > 0, name
    for p in PLOTS:
        assert (cycle.dir / f"{p}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_summary_json(cycle):
    d = _strict_json((cycle.dir / "summary.json").read_text())
    for key in SUMMARY_KEYS:
        assert key in d, key
    assert d["problem"] == "testrig"
    assert d["grid"] == [16, 4]
    assert d["complete"] is True
    assert d["breakaway_torque"] > 0 and d["friction_energy"] > 0
    assert isinstance(d["idas"], dict) and d["idas"]["n_steps"] > 0
    s = load_cycle_summary(cycle.dir)
    assert all(isinstance(s[k], float) for k in SUMMARY_KEYS if k != "idas")


def test_timeseries_csv(cycle):
    header = (cycle.dir / "timeseries.csv").read_text().splitlines()[0].split(",")
    names = [h.partition(" [")[0] for h in header]
    assert names == [*CycleResult.TIME_SERIES, "phase"]
    assert header[0] == "t [s]" and header[1] == "speed_rpm [rpm]"
    assert "min_film_thickness [m]" in header
    ts = load_timeseries(cycle.dir)
    summary = load_cycle_summary(cycle.dir)
    n = summary["samples"]
    assert all(len(v) == n for v in ts.values())
    assert ts["t"][0] == 0.0 and ts["t"][-1] == pytest.approx(summary["duration"])
    assert np.all(np.diff(ts["t"]) > 0)
    assert set(ts["phase"]) == {"start-up", "stopping"}
    assert ts["friction_energy"][-1] == pytest.approx(summary["friction_energy"], rel=1e-12)


def test_fields_npz(cycle):
    f = load_fields(cycle.dir)
    assert f["theta"].shape == (16,) and f["y"].shape == (4,)
    assert f["wear_depth"].shape == (16, 4)
    names = list(f["instants"])
    assert {"rest", "top_speed"} <= set(names)
    assert len(f["instant_times"]) == len(names)
    for name in names:
        for key in ("film_pressure", "fill_ratio", "asperity_pressure", "film_thickness"):
            assert f[f"{name}/{key}"].shape == (16, 4)
    assert f["rest/asperity_pressure"].max() > 0  # the shaft sits on its asperities


def test_problem_toml_reproduces_the_run(cycle):
    p = load_problem(cycle.dir / "problem.toml")
    assert p.name == "testrig"
    assert (p.grid.circumferential, p.grid.axial) == (16, 4)


def test_simulate_failure_saves_partial(tmp_path, monkeypatch):
    """A CycleError: message on stderr, exit 1, the partial result still written."""
    from jbopt.simulator import Simulator

    real, calls = Simulator.step, []

    def failing(self, x, z, pv, taus):
        calls.append(1)
        if len(calls) > 1:
            raise RuntimeError("Error in Function::call for 'segment' [IdasInterface]: "
                               "IDA_CONV_FAIL (injected by the test)")
        return real(self, x, z, pv, taus)

    monkeypatch.setattr(Simulator, "step", failing)
    out = tmp_path / "partial"
    run = _run(["simulate", TESTRIG, "--grid", GRID, "--out", str(out), "--quiet"])
    assert run.code == 1
    assert "IDAS failed" in run.err and "Traceback" not in run.err
    # and the way out that worked on the robustness study's one such failure (docs/study.md)
    assert 'linear_solver = "klu"' in run.err
    assert "INCOMPLETE" in run.out
    d = _strict_json((out / "summary.json").read_text())
    assert d["complete"] is False
    ts = load_timeseries(out)
    assert 1 < len(ts["t"]) == d["samples"]
    for p in PLOTS:
        assert (out / f"{p}.png").is_file()


# -- steady ------------------------------------------------------------------------------------
def test_steady_json():
    run = _run(["steady", TESTRIG, "--speed", "3000rpm", "--load", "2 kN", "--grid", GRID,
                "--json"])
    assert run.code == 0, run.err
    d = _strict_json(run.out)
    for key in STEADY_KEYS:
        assert isinstance(d[key], float), key
    assert d["speed_rpm"] == pytest.approx(3000)
    assert d["load"] == pytest.approx(2000)
    assert 0 < d["eccentricity_ratio"] < 1
    assert not any(isinstance(v, list) for v in d.values())  # scalars only


def test_steady_text():
    run = _run(["steady", TESTRIG, "--speed", f"{2000 * math.pi / 30!r} rad/s", "--grid", GRID])
    assert run.code == 0, run.err
    assert "steady state at 2000 rpm" in run.out
    assert "eccentricity ratio" in run.out


# -- bad input ---------------------------------------------------------------------------------
@pytest.mark.parametrize("argv, words", [
    (["simulate", TESTRIG, "--grid", "64-16"], ["--grid", "64-16", "64x16"]),
    (["simulate", TESTRIG, "--grid", "4x4"], ["--grid", "4x4", "[8, 2048]"]),
    (["steady", TESTRIG, "--speed", "3000 kg"], ["--speed", "3000 kg", "angular speed", "rpm"]),
    (["steady", TESTRIG, "--speed", "50 Hz"], ["--speed", "50 Hz", "rpm"]),
    (["steady", TESTRIG, "--speed", "0 rpm"], ["--speed", "0 rpm", "positive"]),
    (["steady", TESTRIG, "--speed", "3000rpm", "--load", "5 kN*m"], ["--load", "5 kN*m",
                                                                   "force"]),
    (["steady", TESTRIG], ["--speed"]),
    (["simulate"], ["PROBLEM"]),
    (["simulate", "no/such/problem.toml"], ["no/such/problem.toml", "No such file"]),
    (["frobnicate"], ["frobnicate"]),
])
def test_bad_input_is_one_line_and_exit_2(argv, words, no_work):
    run = _run(argv)
    assert run.code == 2
    lines = run.err.strip().splitlines()
    assert len(lines) == 1, run.err
    for w in words:
        assert w in lines[0], (w, lines[0])
    assert "Traceback" not in run.err


@pytest.mark.parametrize("argv", [
    ["simulate", TESTRIG, "--gird", "4x4"],
    ["steady", TESTRIG, "--speed", "3000rpm", "--lod", "2kN"],
    ["wear", TESTRIG, "--cycles", "10", "--max-blcks", "2"],
    ["optimise", TESTRIG, "--segmets", "4"],
    ["convergence", TESTRIG, "--gird", "16x4"],
])
def test_a_flag_typo_is_reported_by_the_command(argv, no_work, tmp_path):
    """`jbopt simulate --gird 4x4` names the command (not `jbopt: error:`), the unknown flag and
    the command's own --help, in one line, before any work."""
    run = _run(argv + ["--out", str(tmp_path / "out")])
    command, typo = argv[0], argv[-2]
    assert run.code == 2
    line, = run.err.strip().splitlines()
    assert line.startswith(f"jbopt {command}: error: unrecognized arguments: {typo} "), line
    assert line.endswith(f"(see 'jbopt {command} --help')"), line
    assert not (tmp_path / "out").exists()


def test_an_unknown_option_before_the_command_is_jbopts(no_work):
    run = _run(["--gird", "4x4", "simulate", TESTRIG])
    assert run.code == 2
    line, = run.err.strip().splitlines()
    assert line.startswith("jbopt: error: "), line


def test_problem_with_typo_key(tmp_path, no_work):
    text = Path(TESTRIG).read_text().replace("polar_inertia", "polar_inertai")
    bad = tmp_path / "typo.toml"
    bad.write_text(text)
    run = _run(["simulate", str(bad), "--out", str(tmp_path / "out")])
    assert run.code == 2
    assert "polar_inertai" in run.err and "typo.toml" in run.err
    assert "Traceback" not in run.err
    assert not (tmp_path / "out").exists()


def test_no_command_prints_help():
    run = _run([])
    assert run.code == 2 and "simulate" in run.err


def test_version_in_process():
    run = _run(["--version"])
    assert run.code == 0 and run.out.startswith("jbopt ")


def test_python_m_jbopt_version():
    r = subprocess.run([sys.executable, "-m", "jbopt", "--version"], capture_output=True,
                       text=True, timeout=120, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("jbopt ")


# -- explicit cycles ([[cycle.segments]]) and optimise -> optimal_ramp.toml ----------------------
SEGMENTS_TOML = """
[[cycle.segments]]
duration = "0.2 s"
acceleration = "1570.7963267948965 rad/s^2"

[[cycle.segments]]
duration = "0.1 s"
acceleration = "0 rad/s^2"

[[cycle.segments]]
duration = "0.3 s"
acceleration_start = "-1500 rad/s^2"
acceleration_end = "-594.3951023931954 rad/s^2"

[[cycle.segments]]
duration = "0.1 s"
acceleration = "0 rad/s^2"
"""


def _segments_file(tmp_path) -> Path:
    """The test rig with its trapezoid replaced by 4 explicit segments (0 -> 3000 rpm -> 0)."""
    import re

    text = re.sub(r"(?m)^(ramp_up|hold|ramp_down|rest) = .*\n", "", Path(TESTRIG).read_text())
    text = text.replace("[grid]", SEGMENTS_TOML.lstrip() + "\n[grid]")
    path = tmp_path / "segments.toml"
    path.write_text(text)
    return path


def test_simulate_runs_the_segments_of_the_file(tmp_path):
    """The file's segments give what simulate_cycle(problem, segments=...) gives in Python.

    Same segments bit for bit (the file is read exactly), same grid and integrator settings:
    IDAS takes the same steps, so the results agree to rounding (rel 1e-12)."""
    from jbopt.cycle import Segment, simulate_cycle

    path = _segments_file(tmp_path)
    run = _run(["simulate", str(path), "--grid", GRID, "--out", str(tmp_path / "out"),
                "--no-plots", "--quiet"])
    assert run.code == 0, run.err
    s = load_cycle_summary(tmp_path / "out")
    assert s["duration"] == pytest.approx(0.7, rel=1e-12)
    segs = (Segment(0.2, 1570.7963267948965), Segment(0.1, 0.0),
            Segment(0.3, -1500.0, -594.3951023931954, phase="stopping"),
            Segment(0.1, 0.0, phase="stopping"))
    ref = simulate_cycle(load_problem(TESTRIG), (16, 4), segments=segs).summary
    for key in ("wear_volume", "wear_volume_start_up", "wear_volume_stopping", "friction_energy",
                "max_drive_torque", "duration"):
        assert s[key] == pytest.approx(ref[key], rel=1e-12), key
    assert s["wear_volume_stopping"] > 0  # the phases are booked as in Python
    again = load_problem(tmp_path / "out" / "problem.toml")  # what was run, segments included
    assert again.cycle == load_problem(path).cycle


def test_simulate_rejects_a_reversing_segment_before_work(tmp_path, no_work):
    path = _segments_file(tmp_path)
    path.write_text(path.read_text().replace('"-594.3951023931954 rad/s^2"', '"-2000 rad/s^2"'))
    run = _run(["simulate", str(path), "--out", str(tmp_path / "out")])
    assert run.code == 2 and "Traceback" not in run.err
    line, = run.err.strip().splitlines()
    assert 'cycle.segments[2].acceleration_end = "-2000 rad/s^2": reverses the shaft' in line
    assert "acceleration_end >= -594.395 rad/s^2" in line


@pytest.fixture(scope="module")
def optimised(tmp_path_factory):
    """ONE tiny optimisation through the CLI (16x4, 2 segments, 2 Ipopt iterations), with the
    exact sensitivity corrector (the fast one stalls on 16x4 from the fastest-ramp start: the
    default would pay that attempt first)."""
    out = tmp_path_factory.mktemp("optimise")
    run = _run(["optimise", TESTRIG, "--grid", GRID, "--segments", "2", "--max-iter", "2",
                "--sensitivity-corrector", "exact", "--out", str(out), "--quiet",
                "--check-grid", GRID])
    run.dir = out
    return run


def test_optimise_writes_a_problem_file_that_simulate_runs_as_is(optimised, tmp_path):
    assert optimised.code == 0, optimised.err
    path = optimised.dir / "optimal_ramp.toml"
    assert f"optimal cycle as a problem file: {path}" in optimised.out
    for name in ("optimum.json", "optimum.png"):
        assert (optimised.dir / name).is_file(), name
    opt = _strict_json((optimised.dir / "optimum.json").read_text())
    p = load_problem(path)
    assert p.name == "testrig_optimal_ramp"  # simulate writes results/testrig_optimal_ramp/
    assert (p.grid.circumferential, p.grid.axial) == (16, 4)  # the grid it was optimised on
    assert opt["sensitivity_corrector"] == "exact"  # --sensitivity-corrector arrived
    assert p.cycle.drive_torque_limit == opt["torque_limit"]
    seg = [(s.duration, s.acceleration_start, s.acceleration_end, s.phase)
           for s in p.cycle.segments]
    assert seg == [(s["duration"], s["accel_start"], s["accel_end"], s["phase"])
                   for s in opt["segments"]]  # exactly the optimiser's cycle
    out = tmp_path / "sim"
    r = subprocess.run([sys.executable, "-m", "jbopt", "simulate", str(path), "--no-plots",
                        "--quiet", "--out", str(out)], capture_output=True, text=True,
                       timeout=300, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    s = load_cycle_summary(out)
    # the optimiser's re-simulation is simulate_cycle of the same segments on the same grid:
    # equal to rounding
    assert s["wear_volume_start_up"] == pytest.approx(opt["resimulated"]["phase_wear_volume"],
                                                      rel=1e-9)
    # the optimiser's own chain integrates the same DAE with other output times (rtol 1e-4):
    # 3e-4 .. 3e-3 apart on this rig (measured), well within 1e-2
    assert s["wear_volume_start_up"] == pytest.approx(opt["wear_volume"], rel=1e-2)


def test_optimise_check_grid_resimulates_the_optimum_linear_and_fastest_ramps(optimised):
    """``--check-grid`` on the optimiser's own grid: the start-up simulated through its hold
    only gives the wear of the whole-cycle simulations the optimiser verified with (each
    segment is its own IDAS call, so the rest of the cycle cannot change it): equal to rounding.
    (On another grid, "auto", it is the converged answer: docs/optimise.md.)"""
    assert optimised.code == 0, optimised.err
    opt = _strict_json((optimised.dir / "optimum.json").read_text())
    check = _strict_json((optimised.dir / "grid_check.json").read_text())
    assert check["phase"] == "start-up" and check["grid"].startswith("16x4")
    ramps = check["ramps"]
    assert set(ramps) == {"optimum", "linear", "fastest"}
    for name, ref in (("optimum", opt["resimulated"]["phase_wear_volume"]),
                      ("linear", opt["baseline_wear_volume"]),
                      ("fastest", opt["fastest_ramp_wear_volume"])):
        assert ramps[name]["wear_volume"] == pytest.approx(ref, rel=1e-9), name
        assert ramps[name]["lift_off_speed_rpm"] > 0
    assert "the start-up re-simulated on 16x4" in optimised.out


@pytest.mark.parametrize("argv, words", [
    (["--torque-limit", "0.5Nm"], ["argument --torque-limit", "breakaway", "0.96 N m",
                                   "smallest feasible"]),
    (["--ramp-time", "0.05s"], ["argument --ramp-time", "too short", "0.1571 s", "0.1738 s",
                                "smallest feasible"]),
    (["--ramp-time", "0.05s", "--torque-limit", "20Nm"], ["argument --ramp-time", "0.07854 s"]),
])
def test_optimise_infeasible_request_is_refused_before_any_work(argv, words, tmp_path, no_work):
    import time

    t0 = time.perf_counter()
    run = _run(["optimise", TESTRIG, "--grid", GRID, "--out", str(tmp_path / "o"), *argv])
    assert time.perf_counter() - t0 < 10  # analytic: no model, no integration, no Ipopt
    assert run.code == 2 and "Traceback" not in run.err
    line, = run.err.strip().splitlines()
    assert line.startswith("jbopt optimise: error: infeasible: ")
    for w in words:
        assert w in line, (w, line)
    assert not (tmp_path / "o" / "optimal_ramp.toml").exists()


def test_optimise_ramp_below_the_fastest_ramp_is_refused_before_ipopt(tmp_path, monkeypatch):
    """Above the analytic bound (0.157 s) but below the simulated full-torque ramp (0.162 s on
    16x4): refused with that duration, the smallest feasible ramp time, before Ipopt."""
    import casadi

    def no_ipopt(*a, **k):
        raise AssertionError("Ipopt started despite an infeasible ramp time")

    monkeypatch.setattr(casadi, "nlpsol", no_ipopt)
    run = _run(["optimise", TESTRIG, "--grid", GRID, "--ramp-time", "0.16s",
                "--out", str(tmp_path / "o"), "--quiet"])
    assert run.code == 2 and "Traceback" not in run.err
    # the grid warning (16x4 is coarse) comes before the work, the refusal in one line after it
    warning, line = run.err.strip().splitlines()
    assert warning == f"jbopt optimise: {grid_warning(load_problem(TESTRIG), (16, 4))}"
    assert "infeasible: argument --ramp-time" in line and "smallest feasible" in line
    assert "0.162" in line


# -- a user compliance file ([elasticity] model = "file") ----------------------------------------
def _compliance_problem(tmp_path, theta, y, matrix) -> Path:
    # written raw: save_compliance itself refuses such arrays
    np.savez(tmp_path / "housing.npz", theta=theta, y=y, compliance=matrix)
    text = Path(TESTRIG).read_text()
    text += '\n[elasticity]\nmodel = "file"\nfile = "housing.npz"\n'
    path = tmp_path / "rig_file.toml"
    path.write_text(text)
    return path


@pytest.mark.parametrize("case", ["wrong shape", "another bearing", "not finite"])
def test_bad_compliance_file_is_one_line_before_any_work(tmp_path, no_work, case):
    """A compliance file of a wrong shape, for a bearing of another width, or with NaN: exit 2,
    one line naming the key, the file, the array and what is accepted; no model is built."""
    nt, ny = 16, 4
    theta = (np.arange(nt) + 0.5) * 2 * np.pi / nt
    y = np.linspace(-0.008, 0.008, ny)  # the test rig is 16 mm wide, y from mid-width
    C = 1e-14 * np.eye(nt * ny)
    words = {"wrong shape": ["compliance", "square"], "another bearing": ["y", "width"],
             "not finite": ["compliance", "NaN"]}[case]
    if case == "wrong shape":
        C = C[:, :-4]
    elif case == "another bearing":
        y = np.linspace(-0.02, 0.02, ny)
    else:
        C[3, 5] = np.nan
    path = _compliance_problem(tmp_path, theta, y, C)
    run = _run(["simulate", str(path), "--out", str(tmp_path / "out"), "--grid", "16x4"])
    assert run.code == 2
    lines = run.err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in run.err, run.err
    assert "elasticity.file" in lines[0] and "housing.npz" in lines[0]
    for w in words:
        assert w in lines[0], (w, lines[0])


def test_compliance_file_on_another_grid_is_interpolated(tmp_path):
    """A ring compliance written on a finer grid runs on the problem's grid (interpolated)."""
    from jbopt.elastic import ring_compliance, save_compliance
    from jbopt.grid import FilmGrid

    rig = load_problem(TESTRIG)
    fine = FilmGrid.from_problem(rig, (32, 8))
    C = ring_compliance(fine, 2.5e-3, 210e9, 0.3, axial="mean", max_mode=6).matrix()
    theta = (np.arange(32) + 0.5) * 2 * np.pi / 32
    y = (np.arange(8) + 0.5) * rig.bearing.width / 8 - rig.bearing.width / 2
    save_compliance(tmp_path / "housing.npz", theta, y, C)
    text = (Path(TESTRIG).read_text()
            + '\n[elasticity]\nmodel = "file"\nfile = "housing.npz"\nmodes = 13\n')
    path = tmp_path / "rig_file.toml"
    path.write_text(text)
    run = _run(["simulate", str(path), "--grid", "16x4", "--out", str(tmp_path / "out"),
                "--quiet", "--no-plots"])
    assert run.code == 0, run.err
    s = load_cycle_summary(tmp_path / "out")
    assert s["complete"] and s["max_elastic_deformation"] > 0


# -- the commands write what the library's save functions write ---------------------------------
def _recording(monkeypatch, module, names, calls):
    for name in names:
        monkeypatch.setattr(module, name, lambda data, path, name=name: calls.append(Path(path)))


def test_simulate_writes_the_figures_of_save_cycle_plots(tmp_path, monkeypatch):
    """jbopt simulate draws the figures one at a time (a Ctrl-C names those not written), so it
    must draw the same set as jbopt.plots.cycle.save_cycle_plots. Recorders instead of figures:
    only the names are compared."""
    import jbopt.io
    from jbopt.cli.simulate import _write
    from jbopt.plots import cycle as plots
    from jbopt.plots.workers import PlotWorkers

    for with_model in (True, False):
        result = SimpleNamespace(model=object() if with_model else None)
        library, command = [], []
        for name in plots.PLOTS:
            monkeypatch.setitem(plots.PLOTS, name, lambda r, path: library.append(Path(path)))
        plots.save_cycle_plots(result, tmp_path)
        for name in plots.PLOTS:
            monkeypatch.setitem(plots.PLOTS, name, lambda r, path: command.append(Path(path)))
        monkeypatch.setattr(jbopt.io, "save_cycle", lambda *a: {})
        # no worker processes: the recorders run in this process (tests/unit/test_plot_workers.py
        # checks that the workers draw what this process draws)
        written = _write(result, tmp_path, None, PlotWorkers(None, n=0))
        assert command == library and written == [p.name for p in library]


def test_wear_writes_the_figures_of_save_wear_plots(tmp_path, monkeypatch):
    """The same for jbopt wear and jbopt.plots.wear.save_wear_plots, complete (with the new
    versus worn comparison) and partial."""
    from jbopt.cli.wear import _write_plots
    from jbopt.plots import wear as plots

    names = [n for n in dir(plots) if n.startswith("plot_")]
    for complete in (True, False):
        result, library, command = SimpleNamespace(complete=complete), [], []
        _recording(monkeypatch, plots, names, library)
        plots.save_wear_plots(result, tmp_path, "comparison" if complete else None)
        _recording(monkeypatch, plots, names, command)
        wear_module = SimpleNamespace(compare_new_worn=lambda problem, result: "comparison")
        with contextlib.redirect_stdout(io.StringIO()):
            written = _write_plots(wear_module, None, result, tmp_path)
        assert command == library and written == [p.name for p in library]


def test_optimise_writes_the_files_of_save_optimum(tmp_path, monkeypatch):
    """The same for jbopt optimise and jbopt.optimise.save_optimum (optimum.json, optimum.png
    when the optimum was re-simulated), with and without plots."""
    import jbopt.io
    import jbopt.plots.optimise
    from jbopt.cli.optimise import _write
    from jbopt.optimise import save_optimum

    def recorders(calls):
        monkeypatch.setattr(jbopt.io, "save_optimum_json",
                            lambda opt, out: calls.append(Path(out) / "optimum.json") or calls[-1])
        monkeypatch.setattr(jbopt.plots.optimise, "plot_optimum",
                            lambda opt, base, path: calls.append(Path(path)) or calls[-1])

    for plots in (True, False):
        opt, library, command = SimpleNamespace(resimulated_cycle=object()), [], []
        recorders(library)
        assert save_optimum(opt, tmp_path, "baseline", plots=plots) == library
        recorders(command)
        assert _write(opt, "baseline", tmp_path, plots, ok=True) == [p.name for p in library]
        assert command == library
