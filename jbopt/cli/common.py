"""What every ``jbopt`` command uses: exit codes, the one-line parser, flag types, problem
loading and output directories (see the package docstring of :mod:`jbopt.cli`).

Flags are checked by argparse ``type=`` functions, so that a bad value is reported as
``jbopt steady: error: argument --speed: ...`` naming the flag, the value and what is accepted,
before any problem file is read. Quantities are read with their unit and returned in SI.

Only the standard library is imported here at module level: ``jbopt --help`` and a Ctrl-C
during start-up stay cheap; numerics and pint are imported by the functions that need them.
"""
from __future__ import annotations

import argparse
import sys

from jbopt import interrupt

EXIT_OK, EXIT_FAILED, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130


class UsageError(Exception):
    """Raised instead of argparse's SystemExit so that main() returns the exit code."""

    def __init__(self, code: int):
        super().__init__(code)
        self.code = code


class Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line and do not exit the interpreter."""

    def error(self, message):  # noqa: D401 - argparse API
        print(f"{self.prog}: error: {message} (see '{self.prog} --help')", file=sys.stderr)
        raise UsageError(EXIT_USAGE)

    def exit(self, status=0, message=None):
        if message:
            print(message, file=sys.stderr, end="" if message.endswith("\n") else "\n")
        raise UsageError(status)


def version() -> str:
    from jbopt._version import __version__

    return __version__


# ----------------------------------------------------------------------------------------------
# flag types (cheap checks, before any work)
# ----------------------------------------------------------------------------------------------
def grid_type(text: str):
    """``--grid 64x16`` → (64, 16) (a uniform grid of that size); ``--grid auto`` → "auto"
    (the automatic grid, jbopt.auto_grid)."""
    from jbopt.grid import parse_grid

    if str(text).strip().lower() == "auto":
        return "auto"
    try:
        return parse_grid(text)
    except ValueError as err:
        why = str(err)
        prefix = f"grid = {text!r}: "
        why = why[len(prefix):] if why.startswith(prefix) else why
        if "e.g." not in why:
            why += " (CIRCUMFERENTIALxAXIAL cells, e.g. 64x16)"
        raise argparse.ArgumentTypeError(f"{text!r}: {why}") from None


def quantity_type(dimension: str, flag: str, positive: bool = True):
    """A flag type reading a number with a unit of ``dimension`` (jbopt.units) into SI."""
    def parse(text: str) -> float:
        from jbopt.units import QuantityError, parse_quantity

        try:
            value = parse_quantity(text, dimension, flag)
        except QuantityError as err:
            raise argparse.ArgumentTypeError(f"{text!r}: {err.accepted}") from None
        if positive and not value > 0:
            from jbopt.units import DIMENSIONS

            d = DIMENSIONS[dimension]
            raise argparse.ArgumentTypeError(
                f"{text!r}: must be positive; needs {d.noun} with a unit, e.g. {d.example}")
        return value

    parse.__name__ = dimension  # argparse names the type in some messages
    return parse


def torque_type(flag: str):
    """A flag type reading a torque with a unit; ``10Nm`` is newton metre (pint alone reads "Nm"
    as nanometre)."""
    import re

    def parse(text: str) -> float:
        fixed = re.sub(r"(?<![A-Za-z])Nm\s*$", "N*m", text.strip())
        return quantity_type("torque", flag)(fixed)

    parse.__name__ = "torque"
    return parse


def count_type(what: str):
    """A flag type reading a whole number >= 1 of ``what`` (``10_000`` allowed)."""
    def parse(text: str) -> int:
        try:
            value = int(text.replace("_", ""))
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"{text!r}: expected a whole number of {what}, e.g. 10000") from None
        if value < 1:
            raise argparse.ArgumentTypeError(f"{text!r}: must be at least 1 ({what})")
        return value

    parse.__name__ = what
    return parse


# ----------------------------------------------------------------------------------------------
# problems, output directories, messages
# ----------------------------------------------------------------------------------------------
def read_problem(path: str, prog: str, grid=None):
    """The problem, on ``grid`` ((circumferential, axial) or "auto") when given, or None after
    a one-line message (missing file, bad key, bad value, a compliance file that does not fit
    the grid)."""
    from jbopt.autogrid import on_grid
    from jbopt.problem import ProblemError
    from jbopt.problem_io import load_problem

    try:
        return on_grid(load_problem(path), grid)  # None, (nc, na) or "auto"
    except ProblemError as err:
        print(f"{prog}: error: {err}", file=sys.stderr)
    except OSError as err:
        print(f"{prog}: error: cannot read problem file {path!r}: {err.strerror or err}",
              file=sys.stderr)
    return None


def make_out_dir(out, prog: str) -> bool:
    """Create the output directory ``out`` (a Path); False after a one-line message."""
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        print(f"{prog}: error: --out {str(out)!r}: cannot create the output directory "
              f"({err.strerror or err})", file=sys.stderr)
        return False
    return True


def write_in_order(steps, out, expected, note: str = "") -> list[str]:
    """Run the writers ``steps`` in order (functions returning the names of the files each
    wrote), each with Ctrl-C held until its files are complete (:func:`jbopt.interrupt.deferred`);
    returns the names written. A Ctrl-C raises :class:`jbopt.interrupt.Interrupted`, whose one
    line names the files of ``expected`` that were not written (``note`` is appended)."""
    written = []
    try:
        for write in steps:
            with interrupt.deferred():
                written += write()
    except KeyboardInterrupt:
        raise interrupt.Interrupted(not_written(out, expected, written, note)) from None
    return written


def figure_step(plot, data, path):
    """A step of :func:`write_in_order`: ``plot(data, path)`` (a jbopt.plots function that saves
    the figure as ``path``)."""
    def write():
        plot(data, path)
        return [path.name]

    return write


def not_written(out, expected, written=(), note: str = "") -> str:
    """The line of a Ctrl-C while files were written to ``out``: which of ``expected`` were not."""
    missing = [n for n in expected if n not in written]
    head = (f"interrupted while writing to {out}; not written: {', '.join(missing)}" if missing
            else f"interrupted after the last file was written to {out}")
    return head + note


def stop_if_interrupted():
    """In a failure branch: a failure caused by Ctrl-C is an interruption (exit 130), not an
    error to diagnose."""
    if interrupt.requested():
        raise interrupt.Interrupted()


def say(quiet: bool, *lines):
    if not quiet:
        for line in lines:
            print(line)
