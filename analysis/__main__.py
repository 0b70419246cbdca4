"""``python -m analysis`` is the ``contactlab`` command."""

from analysis.cli import entry_point

entry_point()
