"""Ctrl-C during a computation: stop at once and keep what has been computed.

CasADi evaluates the DAE residual inside IDAS in C++; a KeyboardInterrupt raised there is caught
by CasADi and reported as a residual failure (``IDA_RES_FAIL``, "the residual function failed
unrecoverably"), so an interrupted cycle looked like a solver failure. :func:`watch` installs a
SIGINT handler that first records the request and then does what the previous handler did
(normally: raise KeyboardInterrupt, which aborts the IDAS call at once); after a failed IDAS call
the integration loop calls :func:`check`, which raises :class:`Interrupted` with the partial
result when the failure was a Ctrl-C. A real solver failure (no request recorded) stays one.

Watches nest: the outermost one (the ``jbopt`` command, or the first computation called) clears
the request and restores the previous handler on exit; an inner :func:`watched` computation that
starts after a request was recorded stops before doing any work. Only the main thread can handle
signals; elsewhere :func:`watch` does nothing and no request is ever recorded.

Three more pieces serve the command line (jbopt.cli), which must end in one line and exit code 130
whenever Ctrl-C comes:

* :func:`terminate_as_interrupt` makes a SIGTERM (``kill PID``, a batch system's time limit) end
  the command the way Ctrl-C does, with exit code 143: Python's default for SIGTERM ends the
  process at once, without closing the Dask cluster of ``jbopt study``, ``life`` and ``front``,
  and a worker busy in one long IDAS call with KLU (which holds the GIL) only notices that its
  parent has gone when the call returns (measured: 15–24 s on 192x32, 18 min once on a heavy
  case);

* :func:`die_with_parent` (Linux) has the kernel kill a worker process of a local cluster when
  the process that started it dies, ``kill -9`` included: Dask's own watch of its parent is a
  Python thread, which cannot run while such a call holds the GIL;

* :func:`deferred` holds a Ctrl-C while one file is written and raises it when the file is
  complete, so that the command can say exactly which files were not written (and leaves no
  half-written file);
* :func:`quiet_start` (called first thing by ``jbopt/__init__.py``) covers the start of the
  ``jbopt`` process, before :func:`jbopt.cli.main` runs: ``import jbopt`` imports NumPy, SciPy
  and CasADi, and the console script and ``python -m jbopt`` import the package before any
  code of the command. Only in that process (the ``jbopt`` script or ``python -m jbopt``, told
  from ``sys.argv``) it installs a SIGINT handler that prints ``jbopt COMMAND: interrupted`` and
  exits with 130; ``main`` hands SIGINT back to Python's own handler (:func:`end_quiet_start`)
  and catches KeyboardInterrupt itself. ``import jbopt`` anywhere else is left alone.
"""
from __future__ import annotations

import contextlib
import ctypes
import functools
import os
import signal
import sys
import threading

_state = {"requested": False, "depth": 0, "terminated": False}
EXIT_TERMINATED = 128 + signal.SIGTERM  # a command ended by SIGTERM (the shell's convention)


class Interrupted(KeyboardInterrupt):
    """Ctrl-C ended a computation; ``partial`` holds its result up to then (or None)."""

    def __init__(self, message: str = "interrupted", partial=None):
        super().__init__(message)
        self.partial = partial

    def __str__(self) -> str:
        return str(self.args[0])


def requested() -> bool:
    """True once Ctrl-C was pressed inside the current outermost :func:`watch`."""
    return _state["requested"]


def check(partial=None, t: float | None = None, speed_rpm: float | None = None) -> None:
    """Raise :class:`Interrupted` (carrying ``partial``) if Ctrl-C was pressed; ``t`` [s] and
    ``speed_rpm`` say where the computation stood."""
    if not _state["requested"]:
        return
    where = "" if t is None else f" at t = {t:.6g} s" + (
        "" if speed_rpm is None else f" ({speed_rpm:.6g} rpm)")
    raise Interrupted(f"interrupted{where}", partial)


class _QuietAfterInterrupt:
    """A stderr stand-in that, once Ctrl-C was pressed, passes only the command's own messages
    (lines starting with "jbopt ") and progress bars (starting with a carriage return): CasADi
    and IDAS report the aborted call in many lines ("res failed: KeyboardInterrupt", the inputs
    of the failing function, ...), and the command reports the interruption itself."""

    def __init__(self, target):
        self.target, self._passed = target, True

    def write(self, text):
        if _state["requested"] and not (text.startswith(("jbopt ", "\r"))
                                        or (self._passed and text in ("\n", ""))):
            self._passed = False
            return len(text)
        self._passed = True
        return self.target.write(text)

    def __getattr__(self, name):  # flush, isatty, fileno, encoding, ...: the real stream's
        return getattr(self.target, name)


@contextlib.contextmanager
def watch(quiet_casadi: bool = False):
    """Record Ctrl-C while the block runs (see the module docstring). ``quiet_casadi`` also
    keeps CasADi's messages about the aborted call off stderr (for the command line, whose
    messages start with "jbopt ")."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.getsignal(signal.SIGINT)
    # only a Python-level handler is chained; SIG_IGN / SIG_DFL (or a non-Python one) are kept
    install = _state["depth"] == 0 and callable(previous)
    if install:
        def on_sigint(signum, frame):
            _state["requested"] = True
            previous(signum, frame)

        _state["requested"] = False
        signal.signal(signal.SIGINT, on_sigint)
    stderr = sys.stderr
    if quiet_casadi and install:
        sys.stderr = _QuietAfterInterrupt(stderr)
    _state["depth"] += 1
    try:
        yield
    finally:
        _state["depth"] -= 1
        if quiet_casadi and install:
            sys.stderr = stderr
        if install:
            signal.signal(signal.SIGINT, previous)


def watched(fn):
    """Decorator: run ``fn`` inside :func:`watch`; inside an outer watch whose Ctrl-C was already
    recorded, raise :class:`Interrupted` before starting."""
    @functools.wraps(fn)
    def run(*args, **kwargs):
        if _state["depth"] and threading.current_thread() is threading.main_thread():
            check()
        with watch():
            return fn(*args, **kwargs)

    return run


@contextlib.contextmanager
def deferred():
    """Hold Ctrl-C while the block runs (one file being written): a SIGINT is recorded (as by
    :func:`watch`) and raised as KeyboardInterrupt when the block has ended normally, so the
    file is complete. Outside the main thread, or when SIGINT is ignored, the block just runs."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.getsignal(signal.SIGINT)
    if not callable(previous):
        yield
        return
    held = []

    def hold(signum, frame):
        _state["requested"] = True
        held.append(signum)

    def hold_sigterm(signum, frame):
        _record_sigterm()
        hold(signum, frame)

    term = signal.getsignal(signal.SIGTERM)
    signal.signal(signal.SIGINT, hold)
    if term is _on_sigterm:  # a SIGTERM handled as Ctrl-C (terminate_as_interrupt) waits too
        signal.signal(signal.SIGTERM, hold_sigterm)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
        if term is _on_sigterm:
            signal.signal(signal.SIGTERM, term)
    if held:
        raise KeyboardInterrupt


def _record_sigterm():
    _state["requested"] = _state["terminated"] = True


def _on_sigterm(signum, frame):
    """SIGTERM as Ctrl-C: recorded as a request (so that an IDAS call it aborts is not taken for
    a solver failure, as for SIGINT) and raised as KeyboardInterrupt."""
    _record_sigterm()
    raise KeyboardInterrupt("terminated")


def terminated() -> bool:
    """True once a SIGTERM came inside :func:`terminate_as_interrupt`."""
    return _state["terminated"]


@contextlib.contextmanager
def terminate_as_interrupt():
    """While the block runs, a SIGTERM is handled as Ctrl-C (module docstring); afterwards
    :func:`terminated` says whether one came. Only where SIGTERM has its default action, in the
    main thread: a handler someone else installed is left alone."""
    if (threading.current_thread() is not threading.main_thread()
            or signal.getsignal(signal.SIGTERM) is not signal.SIG_DFL):
        yield
        return
    _state["terminated"] = False
    signal.signal(signal.SIGTERM, _on_sigterm)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, signal.SIG_DFL)


PR_SET_PDEATHSIG = 1  # <linux/prctl.h>


def die_with_parent(sig: int = signal.SIGKILL) -> bool:
    """Have the kernel send ``sig`` to this process when the thread that started it ends
    (Linux's ``prctl(PR_SET_PDEATHSIG)``); True when set. Call it in a long-lived thread (the
    setting belongs to the calling thread). Not Linux, or no prctl: nothing is done, False."""
    if not sys.platform.startswith("linux"):
        return False
    parent = os.getppid()
    try:
        if ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, int(sig), 0, 0, 0) != 0:
            return False
    except (OSError, AttributeError):
        return False
    if os.getppid() != parent:  # the parent died before the call: no signal would ever come
        os.kill(os.getpid(), sig)
    return True


def _is_the_jbopt_command() -> bool:
    """This process runs the ``jbopt`` console script or ``python -m jbopt``."""
    if os.path.basename(sys.argv[0] if sys.argv else "") in ("jbopt", "jbopt.exe",
                                                              "jbopt-script.py"):
        return True
    orig = list(getattr(sys, "orig_argv", ()))
    return any(a == "-m" and b == "jbopt" for a, b in zip(orig, orig[1:])) or "-mjbopt" in orig


def _exit_during_start(signum, frame):
    first = sys.argv[1] if len(sys.argv) > 1 else ""  # the command, unless a flag comes first
    prog = f"jbopt {first}" if first[:1].isalpha() else "jbopt"
    print(f"{prog}: interrupted", file=sys.stderr, flush=True)
    raise SystemExit(130)


def quiet_start() -> None:
    """In the ``jbopt`` process only: until :func:`end_quiet_start`, Ctrl-C ends the process with
    one line on stderr and exit code 130 (no traceback out of a half-done import)."""
    if (threading.current_thread() is threading.main_thread() and _is_the_jbopt_command()
            and signal.getsignal(signal.SIGINT) is signal.default_int_handler):
        signal.signal(signal.SIGINT, _exit_during_start)


def end_quiet_start() -> None:
    """Give SIGINT back to Python's handler (KeyboardInterrupt) if :func:`quiet_start` took it."""
    if (threading.current_thread() is threading.main_thread()
            and signal.getsignal(signal.SIGINT) is _exit_during_start):
        signal.signal(signal.SIGINT, signal.default_int_handler)


# jbopt/__init__.py imports this module before anything heavy: in the `jbopt` process the
# start-up handler is then in place for the imports of NumPy, SciPy and CasADi
quiet_start()
