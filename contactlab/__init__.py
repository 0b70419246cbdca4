"""contactlab: adhesive and frictional contact, simulated and measured.

This small core package holds what the three import packages share: the version, the typed
configuration machinery (:mod:`contactlab.config`), run directories with atomic writes
(:mod:`contactlab.rundir`), progress and logging (:mod:`contactlab.progress`) and the
command protocol the ``contactlab`` console script is built from (:mod:`contactlab.commands`), and
the run protocol every simulator follows (:mod:`contactlab.protocol`; ``contactlab.execute(simulation,
config, out)`` runs one into a run directory exactly as the command does).
The simulators (``adhesion``, ``fem_indent``) and ``analysis`` import from here, never the
other way round.
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("contactlab")
except PackageNotFoundError:  # running from a source tree that was never installed
    __version__ = "0.0.0+unknown"

from typing import TYPE_CHECKING, Any  # noqa: E402

from contactlab.errors import InputError, RunFailure  # noqa: E402

if TYPE_CHECKING:
    from contactlab.session import execute

__all__ = ["InputError", "RunFailure", "__version__", "execute"]


def __getattr__(name: str) -> Any:
    """``execute`` (:func:`contactlab.session.execute`) on first use: the run session imports tqdm
    (0.17 s), which ``import contactlab`` from every package would otherwise wait for."""
    if name == "execute":
        # the run session with tqdm: 0.1 s to import, not wanted by `import contactlab`
        from contactlab.session import execute

        return execute
    raise AttributeError(f"module 'contactlab' has no attribute {name!r}")
