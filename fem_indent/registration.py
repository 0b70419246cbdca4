"""What ``fem_indent`` adds to the ``contactlab`` command: ``indent``, ``study`` and ``fit``, the
demo's FE and fit stages and ``contactlab bench fem``."""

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


def _fit_stage(out_dir: Path, quiet: bool) -> Sequence[Path]:
    """``contactlab fit`` on the bundled sample into out_dir, as a user types it; a fit that exits
    non-zero fails the stage with the command's own line."""
    import contextlib
    import io

    from contactlab.cli import main
    from contactlab.errors import RunFailure
    from contactlab.samples import sample_dir
    from fem_indent.fit.sample import sample_argv

    said = io.StringIO()
    argv = [*sample_argv(sample_dir(), Path(out_dir)), "--force"]
    if quiet:  # its result line too: the demo says when a stage is done
        with contextlib.redirect_stderr(said), contextlib.redirect_stdout(said):
            code = main([*argv, "--quiet"])
    else:
        code = main(argv)
    if code != 0:
        lines = [ln for ln in said.getvalue().splitlines() if ln.startswith("contactlab fit")]
        raise RunFailure(lines[0] if lines else f"contactlab fit exited {code}")
    return [Path(out_dir) / "fit.png"]


def _fit_section(out_dir: Path):
    from fem_indent.fit.outputs import section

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
        DemoStage(
            "fit",
            "Fit: the sample's rubber from its indentation, finite layer beside half space",
            _fit_stage,
            summary="fit.json",
            order=35,
            describe=_fit_section,
        ),
    ),
    bench_targets=(
        BenchTarget("fem", "wall time of the FE paper case, a refined mesh and the lab sphere", _bench_fem),
    ),
    compile_probes=(CompileProbe("indent", lambda: ["indent"], lambda: ["indent"]),),
)
