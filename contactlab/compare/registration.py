"""What ``compare`` adds to the ``contactlab`` command: ``compare`` and the demo's compare stage."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from contactlab.commands import BenchTarget, DemoStage, Registration
from contactlab.compare.commands import COMMANDS


def _compare_stage(out_dir: Path, quiet: bool) -> Sequence[Path]:
    from contactlab.compare.demo import demo

    return demo(out_dir, quiet)


def _compare_section(out_dir: Path):
    from contactlab.compare.demo import section

    return section(out_dir)


def _bench_compare(quick: bool) -> dict[str, float]:
    from contactlab.compare.bench import run_bench

    return run_bench(quick=quick)


REGISTRATION = Registration(
    package="compare",
    commands=COMMANDS,
    demo_stages=(
        DemoStage(
            "compare",
            "Compare: the lab's sphere, FE beside Hertz and the sample experiment",
            _compare_stage,
            summary="headline.json",
            order=40,
            describe=_compare_section,
        ),
    ),
    bench_targets=(BenchTarget("compare", "wall and CPU time of each built-in compare problem", _bench_compare),),
)
