"""Subcommands that span the packages: ``demo`` (the main job) and ``bench`` (performance figures)."""

from __future__ import annotations

import argparse
import importlib
import json
import sys

from contactlab.commands import Command, Context
from contactlab.errors import InputError

#: bench target -> module whose ``run_bench(quick: bool) -> dict[str, float]`` gives the figures
BENCH_TARGETS = {"lattice": "adhesion.bench", "fem": "fem_indent.bench", "frames": "analysis.bench"}


def _demo_args(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--only",
        action="append",
        choices=["experiment", "slide", "indent", "compare"],
        help="run only this stage (repeatable)",
    )


def _demo(ctx: Context) -> int:
    from analysis.demo import demo_command

    return demo_command(ctx)


def _bench_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("target", choices=sorted(BENCH_TARGETS), help="which figures to measure")
    p.add_argument("--json", action="store_true", help="print the figures as one JSON object")
    p.add_argument("--quick", action="store_true", help="tiny sizes: checks that the benchmark runs, not a figure")


def _bench(ctx: Context) -> int:
    name = BENCH_TARGETS[ctx.args.target]
    try:
        mod = importlib.import_module(name)
    except ModuleNotFoundError as exc:
        raise InputError(f"bench {ctx.args.target}: {name} is not available in this version") from exc
    figures = mod.run_bench(quick=ctx.args.quick)
    if ctx.args.json:
        json.dump(figures, sys.stdout, indent=2, default=float)
        sys.stdout.write("\n")
    else:
        for key, value in figures.items():
            print(f"{key:<40} {value:.6g}" if isinstance(value, float) else f"{key:<40} {value}")
    return 0


COMMANDS = [
    Command(
        "demo",
        "the main job: sample experiment analysis, lattice run, FE case; writes report.html",
        _demo,
        add_arguments=_demo_args,
    ),
    Command("bench", "performance figures of the lattice, FE and frame kernels", _bench, _bench_args, writes=False),
]
