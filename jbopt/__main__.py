"""``python -m jbopt`` is the ``jbopt`` command (:func:`jbopt.cli.entry`)."""
from jbopt.cli import entry

entry()
