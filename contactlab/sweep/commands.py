"""``contactlab sweep``: a parameter grid of ``slide`` or ``indent`` runs on dask.distributed."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from contactlab.commands import Command, Context
from contactlab.config import Config
from contactlab.errors import InputError, Interrupted
from contactlab.outdir import LOCK_NAME, clear_owned, lock_out_dir, read_manifest, record_owned, refuse_inputs_inside

DESCRIPTION = """\
Runs a grid of ordinary runs of one command on dask.distributed: a LocalCluster of --workers
processes here (numba threads per worker = cores / workers), or the cluster whose scheduler is
at --scheduler tcp://HOST:PORT. Each run goes to DIR/runs/<id>/ (id: a hash of its resolved
configuration); DIR/results.csv has one row per run (id, the parameters, status, wall_s, error,
the collected summary figures), DIR/sweep.json the SPEC, the grid, the cluster and the totals.
The same command again skips every complete run and redoes failed or incomplete ones.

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


def _prepare(out: Path, spec_dict: dict, force: bool) -> None:
    """Refuse a DIR that holds something else than this sweep, unless --force: then the files the
    sweep there wrote (sweep.json's record) are removed, and nothing else; a folder that is not a
    sweep's, or a sweep's without that record, is never cleared."""
    if not out.exists() or not any(p.name != LOCK_NAME for p in out.iterdir()):
        return
    old = out / "sweep.json"
    same = False
    if old.is_file():
        try:
            prior = json.loads(old.read_text())
            same = prior.get("command") == spec_dict["command"] and prior.get("points") == spec_dict["points"]
        except ValueError:
            same = False
    if same:
        return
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
    clear_owned(out, "sweep.json")


def _run(ctx: Context) -> int:
    from contactlab.cli import available_commands
    from contactlab.sweep.builtins import BUILTINS, builtin_spec
    from contactlab.sweep.engine import run_sweep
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
        try:
            _prepare(out, spec.to_dict(), a.force)
        except InputError:
            lock.release(drop_if_created=True)
            raise
        try:
            outcome = run_sweep(spec, out, scheduler=a.scheduler, workers=a.workers, quiet=ctx.quiet)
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
        description=DESCRIPTION,
    ),
    Command(
        "study",
        "the FE seed's parametric studies: layer-thickness, layer-stiffness, micro-slip, friction, all",
        _study,
        add_arguments=_study_args,
        schema=_indent_schema,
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
