"""Shared fixtures and the tier markers of the suite.

Every test gets the marker of the folder it lives in (unit, integration, validation, regression;
``pytest -m unit`` runs one tier). Problems are frozen dataclasses, so the session-scoped
problems below are shared safely; ``rig_model(grid)`` caches one BearingModel per grid.
"""
from __future__ import annotations

import os
import shutil
import signal
import tempfile
from pathlib import Path

import _paths
import pytest
from _paths import PROBLEMS, ROOT, TESTRIG, TESTRIG_ELASTIC

# the unit conversions jbopt remembers between runs (jbopt.units) go to a folder of this test
# process (and of the commands it starts), not to the user's cache: a test then never depends on
# what an earlier run left there
_OWN_CACHE = "JBOPT_CACHE_DIR" not in os.environ  # ours to remove when the session ends
os.environ.setdefault("JBOPT_CACHE_DIR",
                      str(Path(tempfile.gettempdir()) / f"jbopt-test-cache-{os.getpid()}"))

# the Ctrl-C tests (test_interrupt.py, test_plot_workers.py) need SIGINT delivered: a suite
# started in the background by a non-interactive shell (`nohup pytest &`, some CI runners)
# inherits SIGINT ignored, and so would every command it starts (an ignored signal stays ignored
# across exec; a handled one is reset to the default)
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)



def pytest_sessionfinish(session):
    """Remove this run's cache folder (the xdist workers share the controller's): a run left one
    in the temporary directory each time."""
    if _OWN_CACHE and not hasattr(session.config, "workerinput"):
        shutil.rmtree(os.environ["JBOPT_CACHE_DIR"], ignore_errors=True)


TIERS = ("unit", "integration", "validation", "regression")
TESTS = Path(__file__).resolve().parent


# module-scoped fixtures that only build a model or read a problem (a second or two): tests that
# share nothing dearer are spread over the workers one by one
CHEAP_MODULE_FIXTURES = {"model", "rig", "problem", "bearing"}


def pytest_collection_modifyitems(config, items):
    parallel = config.pluginmanager.hasplugin("xdist")
    for item in items:
        if parallel:
            _group_by_shared_result(item)
        try:
            folder = Path(item.path).resolve().relative_to(TESTS).parts[0]
        except ValueError:  # a test outside tests/ (none today): no tier
            continue
        if folder in TIERS:
            item.add_marker(getattr(pytest.mark, folder))


def _group_by_shared_result(item):
    """Tests that share a dear module-scoped fixture of their own module (an optimum, an
    executed notebook: up to minutes) run on one xdist worker (``--dist loadgroup``), so that it
    is computed once; all other tests are spread one by one."""
    infos = getattr(item, "_fixtureinfo", None)
    if infos is None:
        return
    module = item.nodeid.split("::")[0]
    shared = sorted(
        name for name, defs in infos.name2fixturedefs.items()
        if name not in CHEAP_MODULE_FIXTURES and defs and defs[-1].scope in ("module", "class")
        and defs[-1].baseid == module)
    if shared:
        item.add_marker(pytest.mark.xdist_group(f"{module}:{shared[0]}"))


@pytest.fixture(scope="session")
def root() -> Path:
    """The checkout (the folder holding pyproject.toml)."""
    return ROOT


@pytest.fixture(scope="session")
def problems_dir() -> Path:
    """The bundled problem files, problems/*.toml."""
    return PROBLEMS


@pytest.fixture(scope="session")
def rig():
    """problems/testrig.toml, loaded (its own graded 48 x 4 grid, docs/convergence.md)."""
    from jbopt.problem_io import load_problem

    return load_problem(TESTRIG)


@pytest.fixture(scope="session")
def rig_elastic():
    """problems/testrig_elastic.toml, loaded (ring-elastic shell and shaft, 32 x 8)."""
    from jbopt.problem_io import load_problem

    return load_problem(TESTRIG_ELASTIC)


@pytest.fixture
def rig_doc() -> dict:
    """The raw TOML of problems/testrig.toml, a fresh dict per test (tests edit it, so it is
    not shared across a session like the loaded problems)."""
    return _paths.rig_doc()


@pytest.fixture(scope="session")
def rig_model(rig):
    """``rig_model((nc, na))``: the test rig's BearingModel on that grid, built once a session."""
    from jbopt.model import BearingModel

    cache = {}

    def build(grid):
        key = tuple(int(n) for n in grid)
        if key not in cache:
            cache[key] = BearingModel(rig, key)
        return cache[key]

    return build
