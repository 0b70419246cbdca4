"""``contactlab sweep``: a parameter grid of ``slide`` or ``indent`` runs on dask.distributed."""

from __future__ import annotations

import argparse
import contextlib
import json
import signal
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from contactlab.commands import Command, Context
from contactlab.config import Config
from contactlab.errors import InputError, Interrupted
from contactlab.outdir import LOCK_NAME, clear_owned, lock_out_dir, read_manifest, record_owned, refuse_inputs_inside

if TYPE_CHECKING:  # the engine imports dask: not for every command's --help
    from contactlab.sweep.engine import Cluster
    from contactlab.sweep.spec import SweepSpec

DESCRIPTION = """\
Runs a grid of ordinary runs of one command on dask.distributed: a LocalCluster of --workers
processes here (numba threads per worker = cores / workers), or the cluster whose scheduler is
at --scheduler tcp://HOST:PORT. Each run goes to DIR/runs/<id>/ (id: a hash of its resolved
configuration); DIR/results.csv has one row per run (id, the parameters, status, wall_s, error,
the collected summary figures), DIR/sweep.json the SPEC, the grid, the cluster and the totals.
The same command again skips every complete run and redoes failed or incomplete ones.
A sweep of more runs than workers first times one run alone (it is kept as the sweep's) and
prints the expected wall time; above an hour it starts only with --yes. A --scheduler that does
not answer, like any bad input, leaves nothing written.

SPEC (TOML):
  command = "indent"             # or "slide"
  base = "case.toml"             # optional, relative to the SPEC
  [set]                          # keys fixed for every run
  "time.end" = 10.0
  [grid]                         # lists of values: the Cartesian product
  "contact.mu" = [0.1, 0.3]
  # instead of [grid]: [[runs]] tables, one per run
  [collect]
  keys = ["sigma_n_max_MPa"]     # default: every scalar of the run's summary

Built-ins (--builtin): mu-vs-depth (mu against d, d_c, mu_vs_depth.png), fe-studies."""


def _args(p: argparse.ArgumentParser) -> None:
    from contactlab.sweep.builtins import BUILTINS

    p.add_argument("spec", nargs="?", metavar="SPEC", help="the sweep's SPEC file (TOML)")
    p.add_argument("--builtin", choices=sorted(BUILTINS), help="a built-in sweep instead of a SPEC")
    p.add_argument("--out", required=True, metavar="DIR", help="the sweep's directory (rerun to resume)")
    p.add_argument("--force", action="store_true", help="replace a different sweep found in DIR")
    p.add_argument("--scheduler", metavar="ADDRESS", help="a running dask scheduler, tcp://HOST:PORT")
    p.add_argument("--workers", type=int, metavar="N", help="workers of the local cluster (default: one per core)")
    p.add_argument("--yes", action="store_true", help="start the sweep even when it is expected to take over an hour")


def _prepare(out: Path, spec_dict: dict, force: bool) -> bool:
    """Refuse a DIR that holds something else than this sweep, unless --force; True when --force
    is to clear it (the caller does, once the cluster answers and the sweep is to go on): then
    the files the sweep there wrote (sweep.json's record) are removed, and nothing else; a folder
    that is not a sweep's, or a sweep's without that record, is never cleared. Nothing is
    changed here."""
    if not out.exists() or not any(p.name != LOCK_NAME for p in out.iterdir()):
        return False
    old = out / "sweep.json"
    same = False
    if old.is_file():
        try:
            prior = json.loads(old.read_text())
            same = prior.get("command") == spec_dict["command"] and prior.get("points") == spec_dict["points"]
        except ValueError:
            same = False
    if same:
        return False
    if not force:
        what = "a different sweep" if old.is_file() else "files that are not a sweep"
        raise InputError(f"--out {out}: holds {what}; choose another directory or add --force to replace it")
    if read_manifest(old) is None:
        what = (
            "a sweep without a record of its files (an older contactlab's)"
            if old.is_file()
            else "files that are not a sweep"
        )
        raise InputError(
            f"--out {out}: holds {what}; --force clears only a sweep's own files; choose another directory"
        )
    return True


def _estimate(
    spec: SweepSpec,
    out: Path,
    clear: bool,
    cluster: Cluster | None,
    stack: contextlib.ExitStack,
    a: argparse.Namespace,
    quiet: bool,
) -> tuple[Cluster | None, dict[str, Path]]:
    """Time one run alone when the sweep has more runs to do than workers, and refuse (InputError,
    exit 2) a sweep expected to take over CONFIRM_ABOVE_S without --yes. Returns the cluster
    (a LocalCluster started here for the timed run, or the one given) and the timed run to keep
    ({id: dir}); the expected total goes to stderr unless quiet."""
    from contactlab.sweep.engine import (
        CONFIRM_ABOVE_S,
        default_workers,
        duration,
        open_cluster,
        pending_points,
        time_one_run,
    )

    pending = list(spec.points) if clear else pending_points(spec, out / "runs")
    workers = cluster[1].get("workers") if cluster is not None else (a.workers or default_workers())
    if len(pending) <= max(1, workers or 0):  # one wave: the sweep takes about one run's time
        return cluster, {}
    if cluster is None:
        cluster = stack.enter_context(open_cluster(None, a.workers))
    try:
        est = time_one_run(spec, pending, out, cluster)
    except KeyboardInterrupt as exc:
        raise Interrupted(
            exc.signum if isinstance(exc, Interrupted) else int(signal.SIGINT),
            "while timing one run, before the sweep wrote anything; the same command again starts it",
        ) from None
    failed = "" if est.ok else "; the timed run failed, the sweep records why"
    line = (
        f"{est.runs} runs on {est.workers} worker{'s' if est.workers > 1 else ''}, "
        f"{est.per_run_s:.3g} s a run (one timed): about {duration(est.total_s)} in all{failed}"
    )
    if est.total_s > CONFIRM_ABOVE_S and not a.yes:
        raise InputError(
            f"{spec.source}: {line}, over {duration(CONFIRM_ABOVE_S)}: add --yes to start it "
            "(or make the grid smaller, or give it more workers)"
        )
    if not quiet:
        print(f"sweep: {line}", file=sys.stderr)
    return cluster, est.staged


def _run(ctx: Context) -> int:
    from contactlab.cli import available_commands
    from contactlab.sweep.builtins import BUILTINS, builtin_spec
    from contactlab.sweep.engine import drop_staging, open_cluster, run_sweep
    from contactlab.sweep.spec import load_spec, sweepable

    a = ctx.args
    if (a.spec is None) == (a.builtin is None):
        raise InputError("sweep: give either a SPEC file or --builtin NAME")
    if a.workers is not None and a.workers < 1:
        raise InputError(f"--workers {a.workers}: must be at least 1")
    schemas = sweepable(available_commands())
    spec = load_spec(a.spec, schemas) if a.spec else builtin_spec(a.builtin, schemas)
    out = Path(a.out)
    inputs = [("SPEC", a.spec), ("the SPEC's base", spec.base)]
    refuse_inputs_inside(out, [(flag, path) for flag, path in inputs if path])
    lock = lock_out_dir(out)
    try:
        with contextlib.ExitStack() as stack:
            # Until the sweep starts nothing is written but the timed run (in a staging folder): a
            # refusal, an unreachable scheduler or a signal leave DIR as it was (a new one removed).
            try:
                drop_staging(out)  # a timed run left by a killed sweep
                clear = _prepare(out, spec.to_dict(), a.force)
                cluster = stack.enter_context(open_cluster(a.scheduler, a.workers)) if a.scheduler else None
                cluster, staged = _estimate(spec, out, clear, cluster, stack, a, ctx.quiet)
            except BaseException:
                stack.close()  # the cluster first: no worker of it writes into the staging folder after
                drop_staging(out)
                lock.release(drop_if_created=True)
                raise
            if clear:
                clear_owned(out, "sweep.json")
            try:
                outcome = run_sweep(spec, out, scheduler=a.scheduler, workers=a.workers, quiet=ctx.quiet,
                                    cluster=cluster, staged=staged)  # fmt: skip
            except Interrupted as exc:
                raise Interrupted(exc.signum, f"{exc}; the same command again goes on from them") from None
        if a.builtin:
            BUILTINS[a.builtin].finish(spec, out)
            record_owned(out / "sweep.json", outcome.ownership)
    finally:
        lock.release()
    ok = sum(1 for r in outcome.rows.values() if r["status"] == "ok")
    print(f"sweep: {ok} of {len(spec.points)} runs ok ({outcome.reused} reused) in {outcome.wall_s:.1f} s -> {out}")
    return 0


def _study_args(p: argparse.ArgumentParser) -> None:
    from fem_indent.commands import STUDY_NAMES

    p.add_argument("name", choices=STUDY_NAMES, metavar="NAME", help="study: " + " | ".join(STUDY_NAMES))
    p.add_argument("--scheduler", metavar="ADDRESS", help="a running dask scheduler, tcp://HOST:PORT")
    p.add_argument("--workers", type=int, metavar="N", help="workers of the local cluster (default: one per core)")


def _study(ctx: Context) -> int:
    from contactlab.cli import available_commands
    from contactlab.sweep.engine import run_sweep
    from contactlab.sweep.spec import sweepable
    from contactlab.sweep.studies import study_names, study_spec, write_study_outputs

    assert ctx.run_dir is not None and ctx.config is not None
    a, rd = ctx.args, ctx.run_dir
    if a.workers is not None and a.workers < 1:
        raise InputError(f"--workers {a.workers}: must be at least 1")
    names = study_names(a.name)
    spec = study_spec(names, rd.path / "config.toml", ctx.config, sweepable(available_commands()))
    rd.record(study=a.name)
    with rd.stage("study"):
        try:
            run_sweep(spec, rd.path, scheduler=a.scheduler, workers=a.workers, quiet=ctx.quiet)
        except Interrupted as exc:
            again = "the same command with --force goes on from them (complete runs are reused)"
            raise Interrupted(exc.signum, f"{exc}; {again}") from None
        finally:  # a failed or interrupted study still tabulates the runs it finished
            files = write_study_outputs(spec, rd.path, names, ctx.config)
            rd.record(study=a.name, files=[f.name for f in files])
    print(f"study {a.name}: " + ", ".join(f.name for f in files) + f" -> {rd.path}")
    return 0


def _study_continues(args: argparse.Namespace, config: Config | None) -> bool:
    """True when --out holds a study of the same NAME and configuration (a rerun after a signal or
    a failure): --force then keeps its complete runs, which the sweep engine reuses."""
    out = Path(args.out)
    try:
        info = json.loads((out / "run.json").read_text())
        saved = (out / "config.toml").read_text()
    except (OSError, ValueError):
        return False
    return info.get("command") == "study" and info.get("study") == args.name and saved == config.to_toml()


def _indent_schema():
    from fem_indent.config import schema

    return schema()


COMMANDS = [
    Command(
        "sweep",
        "a parameter grid of slide or indent runs on dask (resumable)",
        _run,
        add_arguments=_args,
        writes=False,
        figures=True,
        description=DESCRIPTION,
    ),
    Command(
        "study",
        "the FE seed's parametric studies: layer-thickness, layer-stiffness, micro-slip, friction, all",
        _study,
        add_arguments=_study_args,
        schema=_indent_schema,
        figures=True,
        continues=_study_continues,
        description=(
            "Runs the seed's parameter values over a base case (optional CONFIG before NAME, and --set; "
            "defaults: the seed's case) through the sweep engine (runs/<id>/, results.csv, sweep.json; in "
            "parallel on --workers or a --scheduler) and writes study.csv and plots of the maxima against "
            "the parameter at t = 0 and 60 s. "
            "Usage: contactlab study [CONFIG] NAME --out DIR [--set section.key=value]."
        ),
    ),
]
