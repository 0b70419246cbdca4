"""What ``analysis`` adds to the ``contactlab`` command: ``frames`` and ``curves``, the demo's
experiment stage (the bundled sample experiment) and ``contactlab bench frames``."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from analysis.commands import COMMANDS
from contactlab.commands import BenchTarget, CompileProbe, DemoStage, Registration


def _experiment_stage(out_dir: Path, quiet: bool) -> Sequence[Path]:
    from analysis.sample import demo_frames, sample_dir

    return demo_frames(sample_dir(), out_dir, quiet)


def _experiment_section(out_dir: Path):
    from analysis.sample import demo_section

    return demo_section(out_dir)


def _bench_frames(quick: bool) -> dict[str, float]:
    from analysis.bench import run_bench

    return run_bench(quick=quick)


def _sample_frames() -> list[str]:
    from analysis.sample import sample_dir

    return ["frames", str(sample_dir() / "frames"), "--px-per-mm", "40"]


REGISTRATION = Registration(
    package="analysis",
    commands=COMMANDS,
    demo_stages=(
        DemoStage(
            "experiment",
            "Sample experiment: contact area and friction curves",
            _experiment_stage,
            summary="curves/summary.json",
            order=10,
            describe=_experiment_section,
        ),
    ),
    bench_targets=(BenchTarget("frames", "segmentation and video throughput of the frames analysis", _bench_frames),),
    compile_probes=(CompileProbe("frames", _sample_frames, _sample_frames),),
)
