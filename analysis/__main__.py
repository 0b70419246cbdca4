"""``python -m analysis`` is the ``contactlab`` command (kept for scripts that call it so)."""

from contactlab.cli import entry_point

entry_point()
