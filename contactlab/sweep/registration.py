"""What ``sweep`` adds to the ``contactlab`` command: ``contactlab sweep``."""

from __future__ import annotations

from contactlab.commands import BenchTarget, Registration
from contactlab.sweep.commands import COMMANDS


def _bench_sweep(quick: bool) -> dict[str, float]:
    from contactlab.sweep.bench import run_bench

    return run_bench(quick=quick)


REGISTRATION = Registration(
    package="sweep",
    commands=COMMANDS,
    bench_targets=(
        BenchTarget("sweep", "dask's cost per task and the mu-vs-depth built-in's runs per hour", _bench_sweep),
    ),
)
