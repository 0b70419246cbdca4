"""sweep: parameter grids of ``slide`` and ``indent`` runs on dask.distributed.

- :func:`load_spec` (SPEC file, schemas) -> :class:`SweepSpec`; :func:`parse_spec` for a mapping;
- :func:`run_sweep` (spec, out_dir, scheduler=None, workers=None) -> :class:`SweepOutcome`;
- :data:`contactlab.sweep.builtins.BUILTINS`: ``mu-vs-depth`` and ``fe-studies``.

From Python::

    from contactlab.registry import registered_commands
    from contactlab.sweep import load_spec, run_sweep, sweepable

    spec = load_spec("data_samples/sweep_indent.toml", sweepable(registered_commands()))
    run_sweep(spec, "runs/sweep", workers=2)
"""

from __future__ import annotations

from importlib import import_module
from typing import Any

#: where each public name lives; imported on first use, so that the command's parser (which
#: lists the built-ins) does not import the engine, dask and pandas for every command
_EXPORTS = {
    "Point": "contactlab.sweep.spec",
    "SweepSpec": "contactlab.sweep.spec",
    "load_spec": "contactlab.sweep.spec",
    "parse_spec": "contactlab.sweep.spec",
    "sweepable": "contactlab.sweep.spec",
    "SweepOutcome": "contactlab.sweep.engine",
    "run_sweep": "contactlab.sweep.engine",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name not in _EXPORTS:
        raise AttributeError(f"module 'sweep' has no attribute {name!r}")
    return getattr(import_module(_EXPORTS[name]), name)
