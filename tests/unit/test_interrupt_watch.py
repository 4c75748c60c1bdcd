"""jbopt.interrupt: Ctrl-C recorded by watch(), told from a failure by check(), handler restored."""
from __future__ import annotations

import io
import signal
import sys

import pytest

from jbopt import interrupt


def test_check_without_ctrl_c_does_nothing():
    with interrupt.watch():
        interrupt.check("partial", 1.0, 100.0)
        assert not interrupt.requested()


def test_ctrl_c_is_recorded_raised_and_the_handler_restored():
    before = signal.getsignal(signal.SIGINT)
    with pytest.raises(KeyboardInterrupt):
        with interrupt.watch():
            assert signal.getsignal(signal.SIGINT) is not before
            signal.raise_signal(signal.SIGINT)  # the previous (default) handler still raises
    assert interrupt.requested()
    assert signal.getsignal(signal.SIGINT) is before
    with pytest.raises(interrupt.Interrupted) as info:
        interrupt.check("partial", 0.25, 1500.0)
    assert str(info.value) == "interrupted at t = 0.25 s (1500 rpm)"
    assert info.value.partial == "partial"
    assert isinstance(info.value, KeyboardInterrupt)  # code catching Ctrl-C still catches it


def test_the_outermost_watch_clears_an_old_request():
    with pytest.raises(KeyboardInterrupt):
        with interrupt.watch():
            signal.raise_signal(signal.SIGINT)
    with interrupt.watch():
        assert not interrupt.requested()


def test_a_nested_watched_call_after_ctrl_c_stops_before_starting():
    calls = []
    work = interrupt.watched(lambda: calls.append(1))
    with interrupt.watch():
        work()
        try:
            signal.raise_signal(signal.SIGINT)
        except KeyboardInterrupt:  # e.g. swallowed by a solver, which then reports a failure
            pass
        with pytest.raises(interrupt.Interrupted):
            work()
    assert calls == [1]


def test_quiet_stderr_keeps_only_the_commands_lines_after_ctrl_c(monkeypatch):
    err = io.StringIO()
    monkeypatch.setattr(sys, "stderr", err)
    with interrupt.watch(quiet_casadi=True):
        print("before", file=sys.stderr)
        try:
            signal.raise_signal(signal.SIGINT)
        except KeyboardInterrupt:
            pass
        for piece in ("res failed: ", "KeyboardInterrupt", "\n",
                      "At t = 0.49, the residual function failed unrecoverably.", "\n", "",
                      "Function nlp_jac_g (0x55)\nInput 0 (x): [0.98, 1]\n"):
            sys.stderr.write(piece)
        sys.stderr.write("\rcycle:   4%|4   | 0.100/2.500 s")
        sys.stderr.write("\n")
        print("jbopt simulate: interrupted at t = 0.1 s (600 rpm)", file=sys.stderr)
    assert sys.stderr is err
    assert err.getvalue() == ("before\n\rcycle:   4%|4   | 0.100/2.500 s\n"
                              "jbopt simulate: interrupted at t = 0.1 s (600 rpm)\n")


def test_deferred_holds_ctrl_c_until_the_block_is_done():
    """A file being written is finished before the Ctrl-C is raised (jbopt.cli names the files
    not written, and none is left half-written)."""
    before, done = signal.getsignal(signal.SIGINT), []
    with pytest.raises(KeyboardInterrupt):
        with interrupt.watch():
            with interrupt.deferred():
                signal.raise_signal(signal.SIGINT)
                done.append("rest of the file")
                assert interrupt.requested()
            done.append("next file")  # not reached: raised when the block ended
    assert done == ["rest of the file"]
    assert signal.getsignal(signal.SIGINT) is before


def test_deferred_without_ctrl_c_and_its_errors_pass_through():
    with interrupt.deferred():
        pass
    with pytest.raises(ZeroDivisionError):  # an error of the block is the block's, not a Ctrl-C
        with interrupt.deferred():
            signal.raise_signal(signal.SIGINT)
            1 / 0


def test_the_start_up_handler_is_only_installed_for_the_jbopt_command(monkeypatch):
    """`import jbopt` in another program (here: pytest) keeps Python's own SIGINT handler."""
    assert signal.getsignal(signal.SIGINT) is not interrupt._exit_during_start
    monkeypatch.setattr(sys, "argv", ["/some/venv/bin/jbopt", "simulate", "x.toml"])
    assert interrupt._is_the_jbopt_command()
    monkeypatch.setattr(sys, "argv", ["/some/venv/bin/pytest", "tests"])
    monkeypatch.setattr(sys, "orig_argv", ["python", "-m", "pytest", "tests"], raising=False)
    assert not interrupt._is_the_jbopt_command()
    monkeypatch.setattr(sys, "orig_argv", ["python", "-m", "jbopt", "simulate"], raising=False)
    assert interrupt._is_the_jbopt_command()


@pytest.fixture
def default_sigterm():
    """SIGTERM at its default action for the test (as in the `jbopt` process), restored after."""
    before = signal.getsignal(signal.SIGTERM)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    yield
    signal.signal(signal.SIGTERM, before)


def test_sigterm_is_an_interruption_recorded_as_such_and_the_default_restored(default_sigterm):
    with pytest.raises(KeyboardInterrupt):
        with interrupt.terminate_as_interrupt(), interrupt.watch():
            signal.raise_signal(signal.SIGTERM)
    assert interrupt.terminated() and interrupt.requested()  # an aborted IDAS call: not a failure
    assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL
    with interrupt.terminate_as_interrupt():
        assert not interrupt.terminated()  # each command starts afresh


def test_a_handler_someone_else_installed_is_left_alone(default_sigterm):
    seen = []
    signal.signal(signal.SIGTERM, lambda signum, frame: seen.append(signum))
    with interrupt.terminate_as_interrupt():
        signal.raise_signal(signal.SIGTERM)
    assert seen == [signal.SIGTERM] and not interrupt.terminated()


def test_sigterm_waits_for_the_file_being_written(default_sigterm):
    done = []
    with pytest.raises(KeyboardInterrupt):
        with interrupt.terminate_as_interrupt(), interrupt.deferred():
            signal.raise_signal(signal.SIGTERM)
            done.append("the rest of the file")
    assert done == ["the rest of the file"] and interrupt.terminated()
