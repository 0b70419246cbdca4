"""``contactlab demo``: the main job on the bundled defaults, one stage per capability.

Stages run in order; each writes into its own subdirectory. A stage whose package does not
offer a demo is skipped; a stage that fails is recorded in ``report.html`` and ``run.json``
while the others still run, and the command then exits 1.
"""

from __future__ import annotations

import importlib
import json
import logging
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from analysis.report import StageReport, write_report
from contactlab.commands import Context
from contactlab.errors import RunFailure

log = logging.getLogger("contactlab.demo")


def sample_dir() -> Path:
    """The bundled sample experiment (``data_samples/``), from a clone or an install."""
    return Path(str(resources.files("data_samples")))


@dataclass(frozen=True)
class Stage:
    name: str
    title: str
    module: str
    function: str
    summary: str  # file in the stage directory whose headline numbers go into the report


STAGES = (
    Stage(
        "experiment",
        "Sample experiment: contact area and friction curves",
        "analysis",
        "demo_frames",
        "curves/summary.json",
    ),
    Stage("slide", "Lattice: adhesive ball sliding on a Langevin lattice", "adhesion", "demo", "summary.json"),
    Stage("indent", "FE: frictional indentation of a layered viscoelastic solid", "fem_indent", "demo", "summary.csv"),
    Stage("compare", "FE and lattice on the same problems", "analysis.compare", "demo", "summary.json"),
)


def _resolve(stage: Stage) -> Callable | None:
    try:
        mod = importlib.import_module(stage.module)
    except ModuleNotFoundError as exc:
        if exc.name and stage.module.startswith(exc.name):
            return None
        raise
    return getattr(mod, stage.function, None)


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
    for stage in STAGES:
        if only and stage.name not in only:
            continue
        rep = StageReport(stage.name, stage.title)
        fn = _resolve(stage)
        if fn is None:
            rep.status, rep.message = "skipped", f"{stage.module}.{stage.function} is not available in this version"
            reports.append(rep)
            continue
        stage_dir = out_dir / stage.name
        stage_dir.mkdir(parents=True, exist_ok=True)
        log.info("demo: %s", stage.title)
        t = time.perf_counter()
        try:
            if stage.name == "experiment":
                figures = fn(sample_dir(), stage_dir, quiet)
            else:
                figures = fn(stage_dir, quiet)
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


def demo_command(ctx: Context) -> int:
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
