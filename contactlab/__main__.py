"""``python -m contactlab`` is the ``contactlab`` command."""

from contactlab.cli import entry_point

entry_point()
