"""What ``adhesion`` adds to the ``contactlab`` command: ``slide``, the demo's lattice stage and
``contactlab bench lattice``."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from adhesion.commands import COMMANDS
from contactlab.commands import BenchTarget, DemoStage, Registration


def _slide_stage(out_dir: Path, quiet: bool) -> Sequence[Path]:
    from adhesion import demo

    return demo(out_dir, quiet)


def _bench_lattice(quick: bool) -> dict[str, float]:
    from adhesion.bench import run_bench

    return run_bench(quick=quick)


REGISTRATION = Registration(
    package="adhesion",
    commands=COMMANDS,
    demo_stages=(
        DemoStage(
            "slide",
            "Lattice: adhesive ball sliding on a Langevin lattice",
            _slide_stage,
            summary="summary.json",
            order=20,
        ),
    ),
    bench_targets=(BenchTarget("lattice", "node-steps per second of the lattice kernels", _bench_lattice),),
)
