"""What ``compare`` adds to the ``contactlab`` command: ``compare`` and the demo's compare stage."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from compare.commands import COMMANDS
from contactlab.commands import DemoStage, Registration


def _compare_stage(out_dir: Path, quiet: bool) -> Sequence[Path]:
    from compare.demo import demo

    return demo(out_dir, quiet)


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
        ),
    ),
)
