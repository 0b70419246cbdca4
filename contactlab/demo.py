"""``contactlab demo``: the main job on the bundled defaults, one stage per registered package.

Each package registers its stage (:class:`~contactlab.commands.DemoStage`); they run side by
side, each into its own subdirectory, and the report lists them in their order. A stage that
fails is recorded in ``report.html`` and ``run.json`` while the others still run, and the
command then exits 1.
"""

from __future__ import annotations

import argparse
import json
import logging
import signal
import sys
import time
import traceback
from pathlib import Path

from contactlab.commands import Command, Context
from contactlab.errors import Interrupted, RunFailure
from contactlab.figures import formats, set_formats
from contactlab.progress import configure, numba_compile_time
from contactlab.registry import demo_stages
from contactlab.report import StageReport, write_report

log = logging.getLogger("contactlab.demo")


def _headline(path: Path) -> dict:
    if not path.exists():
        return {}
    if path.suffix == ".json":
        data = json.loads(path.read_text())
        return {k: v for k, v in data.items() if isinstance(v, int | float | str | bool | list) and len(str(v)) < 200}
    import pandas as pd

    frame = pd.read_csv(path)
    return {f"{col} (last row)": frame[col].iloc[-1] for col in frame.columns[:8]}


def _stage_job(stage, stage_dir: Path, quiet: bool, in_child: bool = False):
    """The stage as a job of :func:`contactlab.forked.run_each`: its report, never an exception;
    in_child: it runs in a forked child beside the others (its logging is then its own)."""

    def job() -> StageReport:
        rep = StageReport(stage.name, stage.title)
        if in_child:  # side by side, the stages' INFO lines would interleave
            configure(quiet=True)
        stage_dir.mkdir(parents=True, exist_ok=True)
        t = time.perf_counter()
        try:
            with numba_compile_time() as compiled:
                figures = stage.run(stage_dir, quiet)
            rep.compile_s = compiled.seconds
            rep.figures = [Path(f) for f in figures]
            rep.numbers = _headline(stage_dir / stage.summary)
            if stage.describe is not None:
                rep.section = stage.describe(stage_dir)
        except Exception as exc:  # one stage failing must not lose the others
            rep.status, rep.message = "failed", f"{type(exc).__name__}: {exc}"
            log.error("demo stage %s failed:\n%s", stage.name, traceback.format_exc())
        rep.seconds = time.perf_counter() - t
        return rep

    return job


def run_demo(out_dir: Path, quiet: bool = False, only: tuple[str, ...] = ()) -> list[StageReport]:
    """Run every available stage into ``out_dir`` and write ``report.html``.

    The stages are independent, so they run side by side, one per core, each in a forked child
    (:mod:`contactlab.forked`; one after the other where fork is not available): on two cores
    the first run's compiling and the stages' work take about half the time. Side by side their
    progress bars would overwrite each other, so each stage then runs quietly and one line says
    when it is done.
    """
    from contactlab.forked import can_fork, run_each

    stages = [s for s in demo_stages() if not only or s.name in only]
    side_by_side = can_fork(parallel_kernels=True) and len(stages) > 1
    jobs = [(s.name, _stage_job(s, out_dir / s.name, quiet or side_by_side, side_by_side)) for s in stages]
    if side_by_side and not quiet:
        print(f"demo: {len(stages)} stages side by side: {', '.join(s.name for s in stages)}", file=sys.stderr)
    done: dict[str, StageReport] = {}
    try:
        _collect(run_each(jobs, parallel_kernels=True), stages, done, out_dir, side_by_side and not quiet)
    except KeyboardInterrupt as exc:  # the report keeps the stages done; the message says what is left
        signum = getattr(exc, "signum", signal.SIGINT)
        left = [s.name for s in stages if s.name not in done]
        again = " ".join(f"--only {n}" for n in left)
        where = (
            f"stages done: {', '.join(done) or 'none'}; not done: {', '.join(left)} "
            f"(rerun with --force{', or ' + again + ' into another --out' if done else ''})"
        )
        raise Interrupted(signum, where) from None
    reports = [done[s.name] for s in stages]
    write_report(out_dir, reports)
    return reports


def _collect(results, stages, done: dict, out_dir: Path, say: bool) -> None:
    """Take each stage's report as it ends (run_each's results) and rewrite report.html."""
    for name, rep, error in results:
        if rep is None:  # the child itself died (the stage's own failures come back as reports)
            stage = next(s for s in stages if s.name == name)
            rep = StageReport(stage.name, stage.title, status="failed", message=(error or "").splitlines()[0])
        done[name] = rep
        if say:
            print(f"demo: {name} {rep.status} in {rep.seconds:.1f} s", file=sys.stderr)
        write_report(out_dir, [done[s.name] for s in stages if s.name in done])


def _demo_args(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--only",
        action="append",
        choices=[s.name for s in demo_stages()],
        help="run only this stage (repeatable)",
    )


def _demo(ctx: Context) -> int:
    assert ctx.run_dir is not None
    chosen = formats()
    if "png" not in chosen:  # report.html embeds the PNGs
        set_formats(("png", *chosen))
    reports = run_demo(ctx.run_dir.path, quiet=ctx.quiet, only=tuple(ctx.args.only or ()))
    ctx.run_dir.record(
        stages_status={r.name: r.status for r in reports},
        stages_compile_s={r.name: r.compile_s for r in reports},
        numba_compile_s_children=sum(r.compile_s for r in reports),
    )
    for r in reports:
        ctx.run_dir.info["stages"][r.name] = r.seconds
    failed = [r for r in reports if r.status == "failed"]
    print(f"report: {ctx.run_dir.path / 'report.html'}")
    for r in reports:
        print(f"  {r.name:<11} {r.status:<8} {r.seconds:6.1f} s  {r.message}")
    if failed:
        raise RunFailure("demo stages failed: " + "; ".join(f"{r.name} ({r.message})" for r in failed))
    return 0


DEMO_COMMAND = Command(
    "demo",
    "the main job: sample experiment analysis, lattice run, FE case; writes report.html",
    _demo,
    add_arguments=_demo_args,
    figures=True,
)


def _samples(ctx: Context) -> int:
    """Copy the bundled sample experiment and the documented configurations into --out."""
    import shutil

    from contactlab.samples import sample_dir

    assert ctx.run_dir is not None
    src, out = sample_dir(), ctx.run_dir.path
    files = sorted(p for p in src.rglob("*") if p.is_file() and p.suffix not in (".py", ".pyc"))
    files = [p for p in files if "__pycache__" not in p.parts]
    with ctx.run_dir.stage("copy"):
        for p in files:
            with ctx.run_dir.atomic(str(p.relative_to(src))) as tmp:
                shutil.copyfile(p, tmp)
    frames = sum(1 for p in files if p.parent.name == "frames")
    print(f"the sample experiment ({frames} frames, forces.csv, calibration.json, truth) and "
          f"{sum(1 for p in files if p.suffix == '.toml')} configurations -> {out}")  # fmt: skip
    return 0


SAMPLES_COMMAND = Command(
    "samples",
    "copy the bundled sample experiment and the documented configurations into --out",
    _samples,
    description="Writes the sample experiment (frames/, forces.csv, calibration.json, truth.json, truth_area.csv) "
    "and the documented configurations and SPECs (slide.toml, indent.toml, slide_stick_slip.toml, "
    "sweep_*.toml) into --out, so that a wheel user has the files the README's examples read.",
)
