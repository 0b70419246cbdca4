"""What ``adhesion`` adds to the ``contactlab`` command: ``slide``, the demo's lattice stage and
``contactlab bench lattice``."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from adhesion.commands import COMMANDS
from contactlab.commands import BenchTarget, CompileProbe, DemoStage, Registration


def _slide_stage(out_dir: Path, quiet: bool) -> Sequence[Path]:
    from adhesion import demo

    return demo(out_dir, quiet)


def _slide_section(out_dir: Path):
    from adhesion.demo import section

    return section(out_dir)


def _bench_lattice(quick: bool) -> dict[str, float]:
    from adhesion.bench import run_bench

    return run_bench(quick=quick)


#: the default slide, cut short: the same kernels compile as for the whole run
SHORT_DEFAULT_SLIDE = ["slide", "--set", "protocol.hold_time=1", "--set", "protocol.slide_distance=1",
                       "--set", "protocol.return=false", "--set", "protocol.pull_off=false"]  # fmt: skip
#: the central-spring block, the configuration with the most to compile (its sweep runs in bands)
SHORT_CENTRAL_BLOCK = ["slide", "--set", 'lattice.springs="central"', "--set", 'lattice.geometry="block"',
                       "--set", "lattice.nx=40", "--set", "lattice.ny=40", "--set", "lattice.nz=12",
                       "--set", "ball.radius=10", *SHORT_DEFAULT_SLIDE[1:]]  # fmt: skip
#: a 40 x 40 layer with a ball and a slide that fit it, the whole protocol
SMALL_SLIDE = ["slide", "--set", "lattice.nx=40", "--set", "lattice.ny=40", "--set", "ball.radius=10",
               "--set", "protocol.slide_distance=15"]  # fmt: skip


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
            describe=_slide_section,
        ),
    ),
    bench_targets=(BenchTarget("lattice", "node-steps per second of the lattice kernels", _bench_lattice),),
    compile_probes=(
        CompileProbe("slide", lambda: list(SHORT_DEFAULT_SLIDE), lambda: list(SMALL_SLIDE)),
        CompileProbe("central_block", lambda: list(SHORT_CENTRAL_BLOCK), lambda: list(SHORT_CENTRAL_BLOCK)),
    ),
)
