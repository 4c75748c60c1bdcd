"""The worker plugin of jbopt's local Dask clusters (jbopt.studies._client; imports Dask).

:class:`DieWithParent` makes each worker process die with the process that started it, a
``kill -9`` of ``jbopt study``, ``life`` or ``front`` included. Dask's workers watch their parent
themselves, but from a Python thread, and IDAS with KLU (jbopt.klu) holds the GIL through a
whole integrator call: such a worker went on computing until its call returned (measured: up to
18 min on a heavy case). Local clusters only: the parent of a worker of a cluster started
separately is its nanny or the user's shell, whose end is no reason for jbopt to kill it.
"""
from __future__ import annotations

from distributed.diagnostics.plugin import WorkerPlugin

from jbopt.interrupt import die_with_parent


class DieWithParent(WorkerPlugin):
    """In each worker, at its start: :func:`jbopt.interrupt.die_with_parent` (SIGKILL)."""

    name = "jbopt-die-with-parent"

    def setup(self, worker):
        # the worker's event-loop thread, which lives as long as the worker (the setting is
        # the calling thread's)
        die_with_parent()
