"""``contactlab demo``: the main job on the bundled defaults, one stage per registered package.

Each package registers its stage (:class:`~contactlab.commands.DemoStage`); they run in their
order, each into its own subdirectory. A stage that fails is recorded in ``report.html`` and
``run.json`` while the others still run, and the command then exits 1.
"""

from __future__ import annotations

import argparse
import json
import logging
import time
import traceback
from pathlib import Path

from contactlab.commands import Command, Context
from contactlab.errors import RunFailure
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


def run_demo(out_dir: Path, quiet: bool = False, only: tuple[str, ...] = ()) -> list[StageReport]:
    """Run every available stage into ``out_dir`` and write ``report.html``."""
    reports: list[StageReport] = []
    for stage in demo_stages():
        if only and stage.name not in only:
            continue
        rep = StageReport(stage.name, stage.title)
        stage_dir = out_dir / stage.name
        stage_dir.mkdir(parents=True, exist_ok=True)
        log.info("demo: %s", stage.title)
        t = time.perf_counter()
        try:
            figures = stage.run(stage_dir, quiet)
            rep.figures = [Path(f) for f in figures]
            rep.numbers = _headline(stage_dir / stage.summary)
        except Exception as exc:  # one stage failing must not lose the others
            rep.status, rep.message = "failed", f"{type(exc).__name__}: {exc}"
            log.error("demo stage %s failed:\n%s", stage.name, traceback.format_exc())
        rep.seconds = time.perf_counter() - t
        reports.append(rep)
        write_report(out_dir, reports)
    write_report(out_dir, reports)
    return reports


def _demo_args(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--only",
        action="append",
        choices=[s.name for s in demo_stages()],
        help="run only this stage (repeatable)",
    )


def _demo(ctx: Context) -> int:
    assert ctx.run_dir is not None
    reports = run_demo(ctx.run_dir.path, quiet=ctx.quiet, only=tuple(ctx.args.only or ()))
    ctx.run_dir.record(stages_status={r.name: r.status for r in reports})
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
)
