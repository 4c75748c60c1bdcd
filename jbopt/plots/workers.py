"""A cycle's figures drawn by worker processes that get ready while the cycle is integrated.

Without workers, the plots of ``jbopt simulate`` cost more than everything else: importing
matplotlib (0.4-0.7 s) and drawing nine figures (2.5-3.5 s CPU) come after the cycle, one after
the other. :class:`PlotWorkers` forks its processes once the model is built. On the second core
they import matplotlib and draw a warm-up figure while the main process integrates the cycle (a
thread would not overlap: CasADi holds the GIL in its calls). Then they draw the real figures in
parallel, each taking the next figure the main process hands out, so the slow ones do not queue
behind each other.

What crosses the pipe is the result without its model, pickled. Each worker holds the model
itself, the object it was forked with. The figures are therefore those that
:func:`jbopt.plots.cycle.save_cycle_plots` draws, from the same objects.

Where a worker cannot serve (no ``fork`` on this platform, ``JBOPT_PLOT_WORKERS=0``, a result
from another model, a worker that died), the main process draws the figures that are left
itself. Workers ignore SIGINT: a Ctrl-C reaches the main process, which lets the figures in
progress finish, so no PNG is left half written, and then names those not written.
"""
from __future__ import annotations

import dataclasses
import os
import signal
import sys
import time
import warnings
from pathlib import Path

__all__ = ["PlotWorkers", "workers_available"]

ENV = "JBOPT_PLOT_WORKERS"  # number of workers; 0: draw in the main process
# the figures handed out first: the dearest (CPU s on the rig, 48x4: 0.3-0.6 each, against
# 0.1-0.2 for locus and moments), so that the last one to finish is a cheap one
_SLOW_FIRST = ("film_maps", "mixed_phase", "pressure_maps", "stribeck", "wear", "film",
               "friction", "locus", "moments")


def workers_available() -> int:
    """How many workers :class:`PlotWorkers` starts here (0: none, the main process draws)."""
    if not sys.platform.startswith("linux"):  # fork is safe on Linux only (macOS: frameworks)
        return 0
    try:
        n = int(os.environ.get(ENV, "2"))
    except ValueError:
        return 2
    return max(0, min(n, os.cpu_count() or 1))


class PlotWorkers:
    """Worker processes for the figures of one model's cycle (module docstring).

    ``PlotWorkers(model)`` forks them; :meth:`draw` hands out the figures and returns the names
    of the files written, in the order of the names asked for; :meth:`close` (or the ``with``
    block) ends them.
    """

    def __init__(self, model, n: int | None = None):
        self.model = model
        self._workers = []  # (process, connection): one process, one connection a worker
        self._process = None
        self._hello = None  # the first worker's ("ready", plot names, names needing the model)
        self.written = []
        self.cpu_seconds = {}  # {figure: CPU s of the worker that drew it}
        n = workers_available() if n is None else n
        if n <= 0:
            return
        import multiprocessing as mp

        ctx = mp.get_context("fork")
        pipes = [ctx.Pipe() for _ in range(n)]
        with warnings.catch_warnings():  # Python >= 3.12 warns of fork with threads (BLAS's
            # pool): the workers use no lock of those threads, only matplotlib and NumPy
            warnings.simplefilter("ignore", DeprecationWarning)
            proc = ctx.Process(target=_first, args=(model, [p[1] for p in pipes],
                                                    [p[0] for p in pipes]), daemon=True)
            proc.start()
        for mine, theirs in pipes:
            theirs.close()
            self._workers.append((proc, mine))
        self._process = proc

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def names(self, result) -> list[str]:
        """The figures of ``result``: :data:`jbopt.plots.cycle.PLOTS`, less those that need the
        model when the result has none. Told by a worker (which has matplotlib imported), so
        that the main process imports it only if it draws itself."""
        hello = self._hello
        for proc, conn in list(self._workers) if hello is None else ():  # each worker says
            # it once, when it is ready
            try:
                hello = conn.recv()
            except (OSError, EOFError):  # a worker that died getting ready
                self._workers.remove((proc, conn))
        if hello is None:
            from jbopt.plots.cycle import NEEDS_MODEL, PLOTS

            hello = ("ready", list(PLOTS), sorted(NEEDS_MODEL))
        self._hello = hello
        _, plots, needs_model = hello
        has_model = getattr(result, "model", None) is not None
        return [n for n in plots if has_model or n not in needs_model]

    def draw(self, result, out: Path, names: list[str]) -> list[str]:
        """Draw the figures ``names`` of ``result`` as ``out/<name>.png``; returns the file
        names written, in the order of ``names``. A Ctrl-C raises KeyboardInterrupt once the
        figures in progress are saved; :attr:`written` then holds the names written so far."""
        self.written, self.cpu_seconds = [], {}
        todo = list(names)
        live = self._ready(result)
        if live:
            slow_first = sorted(names, key=lambda n: _SLOW_FIRST.index(n)
                                if n in _SLOW_FIRST else len(_SLOW_FIRST))
            left = set(self._hand_out(live, result, out, slow_first))
            todo = [n for n in names if n in left]
        if todo:  # no worker, or one died: the main process draws what is left
            from jbopt import interrupt
            from jbopt.plots.cycle import PLOTS

            for name in todo:  # a Ctrl-C is held until the figure in progress is saved
                with interrupt.deferred():
                    PLOTS[name](result, out / f"{name}.png")
                    self.written.append(f"{name}.png")
        order = {f"{name}.png": k for k, name in enumerate(names)}
        return sorted(self.written, key=order.get)

    def _ready(self, result):
        """The workers that took the result (none if the result is not of their model)."""
        if not self._workers or getattr(result, "model", None) is not self.model:
            return []
        payload = dataclasses.replace(result, model=None)
        live = []
        for proc, conn in self._workers:
            try:
                conn.send(("result", payload))
                live.append((proc, conn))
            except (OSError, EOFError):
                pass
        return live

    def _hand_out(self, live, result, out, todo):
        """Give each idle worker the next figure until none is left; returns those not drawn
        by a worker (a worker that failed them or died)."""
        from multiprocessing.connection import wait

        busy, left, failed = {}, list(todo), []
        try:
            for proc, conn in live:
                self._next(conn, busy, left, out)
            while busy:
                for conn in wait(list(busy)):
                    self._take(conn, busy, failed)
                    if conn in busy or not left:
                        continue
                    self._next(conn, busy, left, out)
        except KeyboardInterrupt:
            self._finish(busy)
            raise
        return failed + left

    def _next(self, conn, busy, left, out):
        name = left.pop(0)
        try:
            conn.send(("draw", name, str(out / f"{name}.png")))
            busy[conn] = name
        except (OSError, EOFError):  # a dead worker: the figure goes back on the list
            left.insert(0, name)

    def _take(self, conn, busy, failed):
        name = busy.pop(conn)
        try:
            kind, detail = conn.recv()
        except (OSError, EOFError):  # the worker died: its figure is drawn by the main process
            failed.append(name)
            return
        if kind == "done":
            self.written.append(f"{name}.png")
            self.cpu_seconds[name] = detail
        else:  # the figure raised in the worker: drawn again here, where it raises for real
            failed.append(name)

    def _finish(self, busy):
        """After a Ctrl-C: wait for the figures being saved (a second Ctrl-C stops waiting)."""
        from multiprocessing.connection import wait

        try:
            while busy:
                for conn in wait(list(busy), timeout=30.0) or list(busy):
                    self._take(conn, busy, [])
        except KeyboardInterrupt:
            pass

    def close(self):
        for _, conn in self._workers:
            try:
                conn.send(("stop",))
            except (OSError, EOFError):
                pass
            conn.close()
        proc, self._process, self._workers = getattr(self, "_process", None), None, []
        if proc is not None:
            proc.join(timeout=10.0)
            if proc.is_alive():
                proc.kill()
                proc.join()


def _first(model, conns, main_ends):
    """The first worker: gets ready while the cycle runs (one process, so that the cycle keeps
    a core of its own), then forks the others, which start ready, and serves ``conns[0]``.
    It first closes its copies of the main process's ends: then a main process that dies (even
    by SIGKILL) closes the pipes, and every worker's next read ends it."""
    for end in main_ends:
        end.close()
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _warm_up()
    clones = []
    for conn in conns[1:]:
        pid = os.fork()
        if pid == 0:  # a clone: serves its own connection, then leaves without clean-up
            for other in conns:
                if other is not conn:
                    other.close()
            code = 0
            try:
                _serve(model, conn)
            except BaseException:  # noqa: BLE001 - the main process sees the pipe close
                code = 1
            os._exit(code)
        clones.append(pid)
        conn.close()
    try:
        _serve(model, conns[0])
    finally:
        for pid in clones:  # reaped here: they end on "stop" or when the main process is gone
            try:
                os.waitpid(pid, 0)
            except ChildProcessError:
                pass


def _serve(model, conn):
    """A worker: take the result, draw each figure it is given, until told to stop. It ends
    quietly when the main process is gone (closed pipe) or stopped it before it was ready."""
    from jbopt.plots.cycle import NEEDS_MODEL, PLOTS

    result = None
    try:
        conn.send(("ready", list(PLOTS), sorted(NEEDS_MODEL)))
        while True:
            message = conn.recv()
            if message[0] == "stop":
                return
            if message[0] == "result":
                result = dataclasses.replace(message[1], model=model)
                continue
            conn.send(_draw(PLOTS[message[1]], result, Path(message[2])))
    except (EOFError, OSError, KeyboardInterrupt):  # the main process is gone (or closed us)
        return


def _draw(plot, result, path):
    """("done", CPU s) once the figure is saved, or ("failed", why): the main process then
    draws it itself, where the error is reported."""
    try:
        start = time.process_time()
        plot(result, path)
        return ("done", time.process_time() - start)
    except Exception as err:  # noqa: BLE001 - reported; the main process draws it again
        return ("failed", f"{type(err).__name__}: {err}")


def _warm_up():
    """What every first figure of a kind pays once, paid while the cycle runs: matplotlib's
    import, the font at each size the figures use, text layout, legends, log and secondary axes,
    twin axes, contours, line collections, patches, colour maps and norms, colour bars, and the
    PNG writer. About 0.5 s, well inside the cycle's integration."""

    import numpy as np
    from matplotlib.collections import LineCollection
    from matplotlib.colors import Normalize, SymLogNorm
    from matplotlib.patches import Circle, FancyArrowPatch

    from jbopt.plots.common import DPI, colorbar_beside, new_figure
    from jbopt.plots.png import encode_png, render

    fig, axes = new_figure(2, 2, size=(6.0, 4.0), margins=(0.6, 0.6, 0.5, 0.4, 0.7, 0.5))
    x = np.linspace(0.1, 1.0, 50)
    ax = axes[0, 0]
    ax.plot(x, x, label="a")
    ax.axhline(0.5, ls="--", label="b")
    ax.axvline(0.5, color="k")
    ax.legend(fontsize="small")
    ax.set_title("medium", fontsize="medium")
    ax.text(0.1, 0.9, "x-small", fontsize="x-small")
    ax.annotate("small", (0.5, 0.5), (0.7, 0.2), fontsize="small",
                arrowprops={"arrowstyle": "->"})
    ax.twinx().plot(x, 2 * x, color="tab:red")
    ax = axes[0, 1]
    ax.loglog(x, x ** 2)
    ax.secondary_xaxis("top", functions=(lambda v: 2 * v, lambda v: v / 2))
    ax.secondary_yaxis("right", functions=(lambda v: 2 * v, lambda v: v / 2))
    ax = axes[1, 0]
    ax.add_collection(LineCollection([np.c_[x, x], np.c_[x, 1 - x]], array=np.array([0., 1.])))
    ax.add_patch(Circle((0.5, 0.5), 0.3, fill=False))
    ax.add_patch(FancyArrowPatch((0.1, 0.1), (0.4, 0.4), arrowstyle="-|>", mutation_scale=10))
    ax.set_yscale("symlog")
    field = np.outer(np.sin(3 * x), np.cos(2 * x))
    ax = axes[1, 1]
    mesh = ax.pcolormesh(x, x, field[:-1, :-1], cmap="viridis", shading="flat",
                         norm=SymLogNorm(linthresh=0.1, vmin=-1, vmax=1), rasterized=True)
    ax.contour(x, x, field, levels=[0.0], colors="tab:red")
    colorbar_beside(fig, mesh, axes[1, 1], "h").minorticks_off()
    for cmap in ("magma_r", "inferno", "Blues", "plasma"):
        ax.pcolormesh(x, x, field[:-1, :-1], cmap=cmap, norm=Normalize(0, 1))
    fig.suptitle("large")
    encode_png(render(fig, DPI))
