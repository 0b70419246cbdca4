"""contactlab: adhesive and frictional contact, simulated and measured.

This small core package holds what the three import packages share: the version, the typed
configuration machinery (:mod:`contactlab.config`), run directories with atomic writes
(:mod:`contactlab.rundir`), progress and logging (:mod:`contactlab.progress`) and the
command protocol the ``contactlab`` console script is built from (:mod:`contactlab.commands`).
The simulators (``adhesion``, ``fem_indent``) and ``analysis`` import from here, never the
other way round.
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("contactlab")
except PackageNotFoundError:  # running from a source tree that was never installed
    __version__ = "0.0.0+unknown"

from contactlab.errors import InputError, RunFailure  # noqa: E402

__all__ = ["InputError", "RunFailure", "__version__"]
