"""The study notebook, executed top to bottom with nbclient on a small grid.

notebooks/01_start_stop_cycle.ipynb is run in a fresh kernel exactly as a user runs it, on the
24 x 6 grid (``JBOPT_NOTEBOOK_GRID``, set in the kernel's environment). The test fails on any cell
error, on any warning raised while a cell runs and on anything a cell writes to stderr; then a few
numbers of the executed notebook's namespace are checked against the physics the notebook
explains (see ``test_start_stop_notebook``).

Run time on 24 x 6: 10 to 20 s (kernel start, one cycle, one steady state, nine figures; measured
on a shared machine), so the test is not marked slow.
"""
from __future__ import annotations

import json
import math
import sys
import tempfile
from pathlib import Path

import pytest
from _paths import NOTEBOOKS, ROOT, TESTRIG

# nbformat, nbclient and ipykernel are in the ``test`` extra; skip only if they are truly missing
nbformat = pytest.importorskip("nbformat",
                               reason="nbformat not installed (pip install jbopt[test])")
nbclient = pytest.importorskip("nbclient",
                               reason="nbclient not installed (pip install jbopt[test])")
pytest.importorskip("ipykernel", reason="ipykernel not installed (pip install jbopt[test])")

from jupyter_client.kernelspec import KernelSpecManager  # noqa: E402  (a dependency of nbclient)
from jupyter_client.manager import AsyncKernelManager  # noqa: E402

from jbopt.problem_io import load_problem  # noqa: E402

NOTEBOOK = NOTEBOOKS / "01_start_stop_cycle.ipynb"
GRID = "24x6"
CELL_TIMEOUT = 300  # s per cell; the slowest (the cycle) takes seconds on 24 x 6: headroom for CI
KERNEL = "jbopt-notebook-test"
MARK = "JBOPT-NOTEBOOK-CHECK "

# Run before the notebook's first cell (not saved): every warning becomes an exception, as
# filterwarnings = "error" does for the rest of the suite. A warning then fails its cell with a
# traceback that names its source, instead of scrolling past as stderr text. The GridWarning is
# ignored, as in pyproject's filterwarnings: the notebooks run on small grids on purpose (their
# JBOPT_NOTEBOOK_GRID) and print jbopt.grid_warning where it matters.
SETUP_CELL = ("import warnings\nwarnings.simplefilter('error')\n"
              "from jbopt.autogrid import GridWarning\n"
              "warnings.filterwarnings('ignore', category=GridWarning)")

# Run after the notebook's last cell (not saved): the numbers the checks need, as one JSON line.
CHECK_CELL = f"""
import json
print({MARK!r} + json.dumps({{
    "grid": [model.grid.circumferential, model.grid.axial],
    "summary": summary,
    "breakaway_ratio": breakaway_ratio,
    "steady_vs_hold": steady_vs_hold,
    "top_speed_rpm": cycle.top_speed_rpm,
    "summary_elastic": summary_el,
}}))
"""


def _kernel_manager(spec_dir: Path, ipc_dir: str) -> AsyncKernelManager:
    """A kernel of this interpreter from a kernel spec written to a temporary directory.

    The spec is always written here, never looked up: a ``python3`` spec found by
    ``KernelSpecManager().find_kernel_specs()`` may be a user-level install of another
    interpreter (without jbopt), and CI runs on a fresh venv that may have none. Its ``env`` sets
    the grid and selects matplotlib's inline backend, which is headless and renders the figures
    to PNG: the notebook's figures are drawn in the test as they are for a user, so warnings that
    only appear when a figure is drawn are caught too (with ``MPLBACKEND=Agg`` the notebook's
    bare Figure objects would never be drawn; the notebook also says ``%matplotlib inline``).
    """
    kdir = spec_dir / KERNEL
    kdir.mkdir(parents=True)
    (kdir / "kernel.json").write_text(json.dumps({
        "argv": [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"],
        "display_name": "jbopt notebook test",
        "language": "python",
        "env": {"JBOPT_NOTEBOOK_GRID": GRID,
                "MPLBACKEND": "module://matplotlib_inline.backend_inline"},
    }))
    ksm = KernelSpecManager(kernel_dirs=[str(spec_dir)], ensure_native_kernel=False)
    kw = {}
    if sys.platform.startswith("linux"):
        # IPC sockets in a private directory: no TCP ports, and no ipykernel banner "running over
        # TCP without encryption". The path must be absolute (the kernel runs in notebooks/)
        # and short (a Unix socket path is limited to ~100 characters, so not pytest's tmp_path).
        kw = {"transport": "ipc", "ip": str(Path(ipc_dir) / "kernel")}
    return AsyncKernelManager(kernel_name=KERNEL, kernel_spec_manager=ksm, **kw)


def _stream_text(cell, name):
    return "".join(o.get("text", "") for o in cell.get("outputs", [])
                   if o.get("output_type") == "stream" and o.get("name") == name)


def _execute(notebook: Path, check_cell: str, spec_dir: Path, env=None):
    """Run ``notebook`` in a fresh kernel as a user does (warnings as errors, the kernel started
    in notebooks/, the jbopt of this checkout), with ``env`` added to the kernel's environment;
    returns the executed notebook and the JSON its hidden last cell (``check_cell``) printed."""
    nb = nbformat.read(notebook, as_version=4)
    nb.cells.insert(0, nbformat.v4.new_code_cell(SETUP_CELL))
    nb.cells.append(nbformat.v4.new_code_cell(check_cell))
    with tempfile.TemporaryDirectory(prefix="jbnb") as ipc_dir:
        km = _kernel_manager(spec_dir, ipc_dir)
        km.kernel_spec.env.update(env or {})
        # the kernel imports the jbopt of this checkout, also where an installed (editable)
        # jbopt points to another one
        km.kernel_spec.env["PYTHONPATH"] = os.pathsep.join(
            p for p in (str(ROOT), os.environ.get("PYTHONPATH", "")) if p)
        client = nbclient.NotebookClient(
            nb, km=km, timeout=CELL_TIMEOUT, startup_timeout=120,
            resources={"metadata": {"path": str(notebook.parent)}},
        )
        # raises CellExecutionError (with the cell's traceback) on any error; cleanup_kc: shut
        # the kernel down and close the client's sockets even though the test made the kernel
        # manager (nbclient otherwise leaves both to their owner: unclosed zmq sockets would raise
        # ResourceWarnings at exit, which filterwarnings = "error" turns into a failed session)
        client.execute(cleanup_kc=True)
    # jupyter_client may leave channel sockets to the garbage collector; collect them here,
    # where their ResourceWarning can be ignored, instead of at the end of the session
    del client, km
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ResourceWarning)
        gc.collect()
    out = _stream_text(nb.cells[-1], "stdout")
    line = next(ln for ln in out.splitlines() if ln.startswith(MARK))
    return nb, json.loads(line[len(MARK):])


def _assert_clean_run(nb, min_images: int):
    """Nothing on stderr (warnings already raise; this catches other noise, e.g. native solver
    banners or a progress bar that falls back to text), and the figures rendered (bare Figures
    only display as images with the inline backend)."""
    noisy = {i: _stream_text(c, "stderr") for i, c in enumerate(nb.cells) if c.cell_type == "code"}
    noisy = {i: t for i, t in noisy.items() if t.strip()}
    assert not noisy, f"cells wrote to stderr: {noisy}"
    images = sum("image/png" in o.get("data", {}) for c in nb.cells if c.cell_type == "code"
                 for o in c.outputs)
    assert images >= min_images, f"only {images} figures rendered"


@pytest.fixture(scope="module")
def executed(tmp_path_factory):
    """The notebook after execution, and the checks' JSON printed by its hidden last cell."""
    return _execute(NOTEBOOK, CHECK_CELL, tmp_path_factory.mktemp("kernels"))


def test_start_stop_notebook(executed):
    nb, v = executed
    # it ran on the grid the test asked for: the environment reached the kernel
    assert v["grid"] == [24, 6]
    _assert_clean_run(nb, min_images=9)

    s = v["summary"]
    assert s["complete"]
    problem = load_problem(TESTRIG)
    mu_W_R = problem.contact.boundary_friction * problem.shaft.load * 0.5 * problem.bearing.diameter
    # Breakaway torque vs mu_Bound W R (computed here, independently of the notebook). At the start
    # the asperities carry the whole load, so M_breakaway = mu R int(p_a dA) + film shear. The
    # arc factor int(p_a dA)/W - 1 is < 1.5 % for a contact arc of a few degrees; at the breakaway
    # instant the asperity part is 0.98 to 1.01 mu W R and the shear of the oil in the thin gap
    # 1.6 % (24 x 6) to 4.8 % (64 x 16) of it: ratio 1.022 and 1.031. 10 % keeps clear of grid
    # and sampling effects and still catches a wrong friction law (mu missing, torque not times
    # R, the asperities not carrying W at rest).
    assert s["breakaway_torque"] == pytest.approx(mu_W_R, rel=0.10)
    assert v["breakaway_ratio"] == pytest.approx(s["breakaway_torque"] / mu_W_R, rel=1e-12)
    # Lift-off during the run-up, well below top speed (~350 rpm of 3000 on 24 x 6 and 64 x 16).
    assert 0 < s["lift_off_speed"] < 0.5 * v["top_speed_rpm"]
    # Wear mostly at start-up: the shaft slides on its asperities until lift-off, while at
    # stopping the film carries it to standstill (the study: no significant wear at stopping).
    # Simulated ratio ~1e5; a factor 10 is a robust margin that still tells the phases apart.
    up, down = s["wear_volume_start_up"], s["wear_volume_stopping"]
    assert up > 0 and down >= 0
    assert up > 10 * down
    # Steady state at top speed (Newton) vs the end of the 1 s hold (IDAS), same equations: after
    # 50 revolutions the transient (squeeze time constants of ms) has died out, and IDAS runs at
    # rtol 1e-6; the relative differences are ~1e-10. 1e-3 leaves room for looser solver settings
    # and still catches a shaft that has not settled or a steady solve on another branch.
    for name, rel in v["steady_vs_hold"].items():
        assert math.isfinite(rel) and rel < 1e-3, f"steady vs end of hold, {name}: {rel:.2e}"


def test_start_stop_notebook_compares_rigid_and_elastic(executed):
    """The elastic test rig's cycle in the notebook: complete, deformed, and the direction of the
    change. The solids conform to the shaft in the loaded zone, a flatter wedge: the film needs
    a higher speed to carry the load, so the elastic rig lifts off later (measured: 351 → 429 rpm
    on 24 x 6, 390 → 401 on 32 x 8, 356 → 385 on 64 x 16; on 16 x 4 the contact is one cell and
    the sign flips, 437 → 412). The wear volume (asperity load x sliding distance) moves with
    it, by less than 30 % on these grids (measured −0.5 % on 24 x 6: the later lift-off is offset
    by a lower wear rate of the spread contact); breakaway is boundary friction,
    μ·W·R either way (5 %)."""
    _, v = executed
    s, e = v["summary"], v["summary_elastic"]
    assert e["complete"] and s["max_elastic_deformation"] == 0.0
    assert 1e-8 < e["max_elastic_deformation"] < 5e-6
    assert e["elastic_gap_residual"] < 1e-8
    assert e["wear_volume"] == pytest.approx(s["wear_volume"], rel=0.3)
    assert s["lift_off_speed"] < e["lift_off_speed"] < 1.5 * s["lift_off_speed"]
    assert e["breakaway_torque"] == pytest.approx(s["breakaway_torque"], rel=0.05)


@pytest.mark.slow
def test_start_stop_notebook_on_its_default_grid(tmp_path, monkeypatch):
    """The notebook as a user runs it: its default, the rig's automatic grid (converged to about
    1 %), and section 9 on the elastic problem's own 32 x 8 with a rigid cycle on the same grid.
    Measured 2026-12-25: about 4 min CPU. The physics checks are the 24 x 6 run's; here the
    automatic grid and the like-for-like comparison are checked."""
    import jbopt

    monkeypatch.setattr(sys.modules[__name__], "CELL_TIMEOUT", 3600)
    check = CHECK_CELL.replace('"summary_elastic": summary_el,',
                               '"summary_elastic": summary_el, "summary_rigid_32x8": summary_rig,'
                               ' "grid_el": [model_el.grid.circumferential, model_el.grid.axial],')
    nb, v = _execute(NOTEBOOK, check, tmp_path, {"JBOPT_NOTEBOOK_GRID": "auto"})
    _assert_clean_run(nb, min_images=9)
    assert tuple(v["grid"]) == jbopt.auto_grid(load_problem(TESTRIG)).shape
    assert v["grid_el"] == [32, 8]
    s, r, e = v["summary"], v["summary_rigid_32x8"], v["summary_elastic"]
    assert s["complete"] and r["complete"] and e["complete"]
    assert r["lift_off_speed"] < e["lift_off_speed"]  # the direction on 32 x 8 (docstring above)
    for name, rel in v["steady_vs_hold"].items():
        assert math.isfinite(rel) and rel < 1e-3, f"steady vs end of hold, {name}: {rel:.2e}"


def test_notebook_saved_without_outputs():
    """The repository keeps the notebook with outputs cleared (the suite executes it)."""
    nb = nbformat.read(NOTEBOOK, as_version=4)
    nbformat.validate(nb)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code
    dirty = [i for i, c in enumerate(nb.cells)
             if c.cell_type == "code" and (c.outputs or c.execution_count is not None)]
    assert not dirty, f"cells {dirty} have outputs: clear them before committing"


# ----------------------------------------------------------------------------------------------
# notebooks/02_wear_scar.ipynb
# ----------------------------------------------------------------------------------------------
import gc  # noqa: E402
import warnings  # noqa: E402

WEAR_NOTEBOOK = NOTEBOOKS / "02_wear_scar.ipynb"
WEAR_CYCLES = "600"  # JBOPT_NOTEBOOK_CYCLES: 3 blocks at f = 0.1 on 24 x 6 (~4 integrations)
WEAR_CHECK_CELL = f"""
import json
print({MARK!r} + json.dumps(summary))
"""


@pytest.fixture(scope="module")
def executed_wear(tmp_path_factory):
    """notebooks/02_wear_scar.ipynb executed on 24 x 6 and 600 cycles (~20 s)."""
    return _execute(WEAR_NOTEBOOK, WEAR_CHECK_CELL, tmp_path_factory.mktemp("kernels_wear"),
                    {"JBOPT_NOTEBOOK_CYCLES": WEAR_CYCLES})


def test_wear_scar_notebook(executed_wear):
    nb, v = executed_wear
    assert v["grid"] == [24, 6] and v["cycles"] == int(WEAR_CYCLES)  # the environment arrived
    _assert_clean_run(nb, min_images=3)
    assert v["n_blocks"] >= 2
    # the physics the notebook explains (bounds and reasons as in test_wear_scar.py)
    assert 2 < v["centre_deg"] < 30  # in the loaded zone, shifted in the direction of rotation
    assert v["depth_rate_ratio"] < 1  # the scar conforms: less depth per cycle
    assert abs(v["volume_rate_ratio"] - 1) < 0.15  # volume per cycle: load x sliding distance
    assert v["volume_error"] < 1e-12  # wear volume booked exactly
    assert v["breakaway_worn"] == pytest.approx(v["breakaway_new"], rel=0.01)


def test_wear_notebook_saved_without_outputs():
    nb = nbformat.read(WEAR_NOTEBOOK, as_version=4)
    nbformat.validate(nb)
    dirty = [i for i, c in enumerate(nb.cells)
             if c.cell_type == "code" and (c.outputs or c.execution_count is not None)]
    assert not dirty, f"cells {dirty} have outputs: clear them before committing"


# ----------------------------------------------------------------------------------------------
# notebooks/03_optimal_ramps.ipynb
# ----------------------------------------------------------------------------------------------
import os  # noqa: E402

RAMPS_NOTEBOOK = NOTEBOOKS / "03_optimal_ramps.ipynb"
# a small case: 12 x 4, 2 pieces, 3 Ipopt iterations per solve (each iteration is one ramp
# integration plus a 2-direction forward-sensitivity Jacobian), sweeps of one infeasible and one
# or two feasible points, the exact sensitivity corrector (the fast one stalls on 12 x 4 from the
# fastest-ramp start, and each solve would pay the failed attempt before this same run)
RAMPS_ENV = {"JBOPT_NOTEBOOK_GRID": "12x4", "JBOPT_NOTEBOOK_SEGMENTS": "2",
             "JBOPT_NOTEBOOK_MAX_ITER": "3", "JBOPT_NOTEBOOK_RAMP_TIMES": "0.1,0.3",
             "JBOPT_NOTEBOOK_TORQUE_LIMITS": "0.5,10",
             "JBOPT_NOTEBOOK_SENSITIVITY_CORRECTOR": "exact"}
RAMPS_CHECK_CELL = f"""
import json
print({MARK!r} + json.dumps(summary))
"""


@pytest.fixture(scope="module")
def executed_ramps(tmp_path_factory):
    """notebooks/03_optimal_ramps.ipynb executed on the small case of RAMPS_ENV."""
    return _execute(RAMPS_NOTEBOOK, RAMPS_CHECK_CELL, tmp_path_factory.mktemp("kernels_ramps"),
                    RAMPS_ENV)


# executes a notebook of optimisations / start-up sweeps, 1-1.5 min: the slow tier (the other
# notebooks run in the default tier)
@pytest.mark.slow
def test_optimal_ramps_notebook(executed_ramps):
    nb, v = executed_ramps
    assert v["grid"] == [12, 4] and v["segments"] == 2  # the environment arrived
    _assert_clean_run(nb, min_images=3)
    # the physics the notebook explains (reasons and tolerances as in test_optimise.py)
    # full torque from rest through the mixed regime (on this coarse grid only): after the 3
    # Ipopt iterations of the small case the first piece is at 9.987 of 10 N m (measured; the
    # limit's multiplier is positive, the iterate not yet on the bound: at 0.9998 before the
    # viscosity became a DAE parameter expression moved Ipopt's iterates), so within 0.5 %
    assert v["first_piece_torque"] >= v["torque_limit"] * (1 - 5e-3)
    assert v["wear_optimum"] < v["wear_linear"]
    # the drive torque is the piece's torque: the limit holds to round-off at re-simulation
    assert v["max_drive_torque_resimulated"] <= v["torque_limit"] * (1 + 1e-9)
    # no feasible hand-made ramp of the same duration wears less (2e-3: twice the wear's
    # integration error of one simulate_cycle run, measured <= 8.4e-4 on 12 x 4)
    assert v["hand_made_ratio"] >= 1 - 2e-3
    # what the notebook's text rests on: the wear is made before lift-off, and the lift-off
    # speed grows with the acceleration (820 vs 600 rpm on 12 x 4, measured)
    lo = v["liftoff"]
    assert lo["linear"]["wear_before_lift_off"] > 0.99
    assert lo["fastest"]["lift_off_rpm"] > lo["linear"]["lift_off_rpm"]
    tr = v["tradeoff"]
    assert tr["ramp_time_feasible"] == [False, True]
    assert tr["torque_limit_feasible"] == [False, True]
    assert tr["ramp_time_status"][0].startswith("infeasible: ramp_time = 0.1 s")
    assert 0.157 < tr["smallest_feasible_ramp_time"] < 0.3  # J w / T_max < t_fast < 0.3 s
    # on the rig's own (converged) grid the ramp hardly matters: start-up wear within 2.4 %
    # over 157 ... 1800 rad/s^2 (measured; coarse grids differ by tens of per cent)
    assert 0 <= v["converged_spread"] < 0.04


def test_ramps_notebook_saved_without_outputs():
    nb = nbformat.read(RAMPS_NOTEBOOK, as_version=4)
    nbformat.validate(nb)
    dirty = [i for i, c in enumerate(nb.cells)
             if c.cell_type == "code" and (c.outputs or c.execution_count is not None)]
    assert not dirty, f"cells {dirty} have outputs: clear them before committing"


# ----------------------------------------------------------------------------------------------
# notebooks/04_what_reduces_wear.ipynb
# ----------------------------------------------------------------------------------------------
WEAR_PER_START_NOTEBOOK = NOTEBOOKS / "04_what_reduces_wear.ipynb"
WEAR_PER_START_GRID = "16x4"  # not converged (1 cell across the contact arc): signs, not numbers
WEAR_PER_START_CHECK_CELL = f"""
import json
print({MARK!r} + json.dumps(summary))
"""


@pytest.fixture(scope="module")
def executed_wear_per_start(tmp_path_factory):
    """notebooks/04_what_reduces_wear.ipynb on 16 x 4: two studies on a 2-worker Dask cluster
    (9 and 18 start-ups) and one 6-direction sensitivity cycle."""
    return _execute(WEAR_PER_START_NOTEBOOK, WEAR_PER_START_CHECK_CELL,
                    tmp_path_factory.mktemp("kernels_wear_per_start"),
                    {"JBOPT_NOTEBOOK_GRID": WEAR_PER_START_GRID,
                     "JBOPT_NOTEBOOK_OUT": str(tmp_path_factory.mktemp("wear_per_start_out"))})


# executes a notebook of optimisations / start-up sweeps, 1-1.5 min: the slow tier (the other
# notebooks run in the default tier)
@pytest.mark.slow
def test_wear_per_start_notebook(executed_wear_per_start):
    nb, v = executed_wear_per_start
    assert v["grid"] == [16, 4]  # the environment arrived
    _assert_clean_run(nb, min_images=4)
    # every case of both studies ran (9 load x temperature, 18 of the ramp map)
    assert v["study_status"] == ["ok"] * 27
    r = v["ramp_ratio"]
    # heavy load, thin oil: lift-off is nearly quasi-static (the lift-off speed hardly grows with
    # the acceleration), so the sliding distance w_L^2/2a and the wear fall with a fast ramp
    # (0.40 on the automatic grids, 0.28 on 64 x 16, 0.09 on 16 x 4)
    assert r["8 kN, 3 mPa*s"] < 0.5
    # light load, thick oil: lift-off after a fixed rotation, w_L^2/2a ~ const, so the fast ramp
    # gains nothing (1.14 on 64 x 16, 1.12 on 16 x 4); 0.9 still tells it from the heavy regime
    assert r["0.5 kN, 30 mPa*s"] > 0.9
    # and the ramp matters more the heavier the load, in the thin oil
    assert r["8 kN, 3 mPa*s"] < r["2 kN, 3 mPa*s"]
    # sensitivities: more load, more asperity load, more wear (elasticity 1.06 on 64 x 16)
    assert v["d_wear_d_load"] > 0
    e = v["elasticities"]
    # hotter, thinner oil lifts off later (+0.22 on 64 x 16, +2.8 on 16 x 4); a longer ramp
    # (lower acceleration) lifts off at a lower speed (-0.52 on 64 x 16: w_L ~ sqrt(a), lift-off
    # after a fixed rotation; -0.38 on 16 x 4). The wear's elasticity to temperature is not
    # checked: its sign differs between 16 x 4 (+4.4) and 64 x 16 (-0.36)
    assert e["lift_off_speed"]["lubricant.temperature"] > 0
    assert e["lift_off_speed"]["cycle.ramp_up"] < 0
    # breakaway = mu W R plus film shear: elasticities 0.98 (16 x 4) and 0.95 (64 x 16) to load
    # and to friction; 0.1 is far from 0 or 2 (a friction law without mu, or mu W^2)
    assert e["breakaway_torque"]["contact.boundary_friction"] == pytest.approx(1, abs=0.1)
    assert e["breakaway_torque"]["shaft.load"] == pytest.approx(1, abs=0.1)


def test_wear_per_start_notebook_saved_without_outputs():
    nb = nbformat.read(WEAR_PER_START_NOTEBOOK, as_version=4)
    nbformat.validate(nb)
    dirty = [i for i, c in enumerate(nb.cells)
             if c.cell_type == "code" and (c.outputs or c.execution_count is not None)]
    assert not dirty, f"cells {dirty} have outputs: clear them before committing"


# ----------------------------------------------------------------------------------------------
# notebooks/05_misalignment.ipynb
# ----------------------------------------------------------------------------------------------
import numpy as np  # noqa: E402

TILT_NOTEBOOK = NOTEBOOKS / "05_misalignment.ipynb"
TILT_CYCLES = "300"  # JBOPT_NOTEBOOK_CYCLES: a few blocks of each scar on 24 x 6 (~30 s in all)
TILT_CHECK_CELL = WEAR_CHECK_CELL  # the notebook leaves its results in `summary` as 02 does


@pytest.fixture(scope="module")
def executed_tilt(tmp_path_factory):
    """notebooks/05_misalignment.ipynb executed on 24 x 6 and 300 cycles."""
    return _execute(TILT_NOTEBOOK, TILT_CHECK_CELL, tmp_path_factory.mktemp("kernels_tilt"),
                    {"JBOPT_NOTEBOOK_CYCLES": TILT_CYCLES})


def test_misalignment_notebook(executed_tilt):
    nb, v = executed_tilt
    assert v["grid"] == [24, 6] and v["cycles"] == int(TILT_CYCLES)  # the environment arrived
    _assert_clean_run(nb, min_images=3)
    # the physics the notebook explains: a flat aligned scar (ratio 1 to round-off), a tilted
    # scar deepest at the +y edge whose edge ratio falls as the shell conforms to the tilt
    assert v["aligned_ratio"] == pytest.approx(1.0, abs=1e-6)
    assert v["tilted_ratio_first"] > v["tilted_ratio"] > 2.0
    assert np.all(np.diff(v["tilted_profile"]) > 0)
    assert v["max_asperity_moment"] > 1e6 * max(v["aligned_moment"], 1e-12)


def test_misalignment_notebook_saved_without_outputs():
    nb = nbformat.read(TILT_NOTEBOOK, as_version=4)
    nbformat.validate(nb)
    dirty = [i for i, c in enumerate(nb.cells)
             if c.cell_type == "code" and (c.outputs or c.execution_count is not None)]
    assert not dirty, f"cells {dirty} have outputs: clear them before committing"
