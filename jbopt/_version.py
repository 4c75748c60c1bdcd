"""The package version: the one place it is written (pyproject.toml reads it from here).

Read as a constant, not from the installed metadata: ``importlib.metadata`` scans site-packages,
50-150 ms of every ``jbopt`` command that prints its version."""
__version__ = "0.1.0"
