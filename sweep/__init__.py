"""sweep: parameter grids of ``slide`` and ``indent`` runs on dask.distributed.

- :func:`load_spec` (SPEC file, schemas) -> :class:`SweepSpec`; :func:`parse_spec` for a mapping;
- :func:`run_sweep` (spec, out_dir, scheduler=None, workers=None) -> :class:`SweepOutcome`;
- :data:`sweep.builtins.BUILTINS`: ``mu-vs-depth`` and ``fe-studies``.

From Python::

    from contactlab.cli import available_commands
    from sweep import load_spec, run_sweep, sweepable

    spec = load_spec("data_samples/sweep_indent.toml", sweepable(available_commands()))
    run_sweep(spec, "runs/sweep", workers=2)
"""

from sweep.engine import SweepOutcome, run_sweep
from sweep.spec import Point, SweepSpec, load_spec, parse_spec, sweepable

__all__ = ["Point", "SweepOutcome", "SweepSpec", "load_spec", "parse_spec", "run_sweep", "sweepable"]
