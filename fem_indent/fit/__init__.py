"""``contactlab fit``: the material behind an indentation record, by least squares over the FE's
response (docs/fit.md).

One module a job: :mod:`~fem_indent.fit.record` reads the record and the depth history the FE
follows, :mod:`~fem_indent.fit.model` the FE's configuration and run, :mod:`~fem_indent.fit.response`
the forward model (one elastic FE run and the hereditary integral), :mod:`~fem_indent.fit.halfspace`
Hertz and Lee-Radok, :mod:`~fem_indent.fit.adhesion` the JKR reading on any non-adhesive curve,
:mod:`~fem_indent.fit.solve` the least squares and its intervals, :mod:`~fem_indent.fit.driver`
one fit of a record, :mod:`~fem_indent.fit.outputs` its files, :mod:`~fem_indent.fit.synthetic`
records of known truth, :mod:`~fem_indent.fit.commands` the command.
"""

from __future__ import annotations

from typing import Any

_FACE = {
    "FitOptions": "fem_indent.fit.driver",
    "fit_record": "fem_indent.fit.driver",
    "summary": "fem_indent.fit.driver",
    "Setup": "fem_indent.fit.model",
    "read_record": "fem_indent.fit.record",
    "write": "fem_indent.fit.outputs",
}


def __getattr__(name: str) -> Any:
    """The face on first use (``contactlab --help`` imports the command, not scipy or the FE)."""
    if name in _FACE:
        import importlib

        return getattr(importlib.import_module(_FACE[name]), name)
    raise AttributeError(f"module 'fem_indent.fit' has no attribute {name!r}")
