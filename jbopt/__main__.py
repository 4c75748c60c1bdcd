"""``python -m jbopt`` is the ``jbopt`` command."""
from jbopt.cli import main

raise SystemExit(main())
