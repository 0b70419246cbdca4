"""What ``fem_indent`` adds to the ``contactlab`` command: ``indent``, ``study`` and ``fit``, the
demo's FE stage and ``contactlab bench fem``."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from contactlab.commands import BenchTarget, CompileProbe, DemoStage, Registration
from fem_indent.commands import COMMANDS
from fem_indent.fit.commands import COMMANDS as FIT_COMMANDS


def _indent_stage(out_dir: Path, quiet: bool) -> Sequence[Path]:
    from fem_indent import demo

    return demo(out_dir, quiet)


def _indent_section(out_dir: Path):
    from fem_indent.demo import section

    return section(out_dir)


def _bench_fem(quick: bool) -> dict[str, float]:
    from fem_indent.bench import run_bench

    return run_bench(quick=quick)


REGISTRATION = Registration(
    package="fem_indent",
    commands=(*COMMANDS, *FIT_COMMANDS),
    demo_stages=(
        DemoStage(
            "indent",
            "FE: frictional indentation of a layered viscoelastic solid",
            _indent_stage,
            summary="summary.csv",
            order=30,
            describe=_indent_section,
        ),
    ),
    bench_targets=(
        BenchTarget("fem", "wall time of the FE paper case, a refined mesh and the lab sphere", _bench_fem),
    ),
    compile_probes=(CompileProbe("indent", lambda: ["indent"], lambda: ["indent"]),),
)
