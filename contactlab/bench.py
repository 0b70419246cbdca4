"""``contactlab bench NAME``: the performance figures a package registers (a BenchTarget)."""

from __future__ import annotations

import argparse
import json
import sys

from contactlab.commands import Command, Context
from contactlab.registry import bench_targets


def _bench_args(p: argparse.ArgumentParser) -> None:
    targets = bench_targets()
    p.add_argument(
        "target",
        choices=sorted(targets),
        help="which figures to measure: " + "; ".join(f"{n}: {t.help}" for n, t in sorted(targets.items())),
    )
    p.add_argument("--json", action="store_true", help="print the figures as one JSON object")
    p.add_argument("--quick", action="store_true", help="tiny sizes: checks that the benchmark runs, not a figure")


def _bench(ctx: Context) -> int:
    figures = bench_targets()[ctx.args.target].run(ctx.args.quick)
    if ctx.args.json:
        json.dump(figures, sys.stdout, indent=2, default=float)
        sys.stdout.write("\n")
    else:
        for key, value in figures.items():
            print(f"{key:<40} {value:.6g}" if isinstance(value, float) else f"{key:<40} {value}")
    return 0


BENCH_COMMAND = Command(
    "bench", "performance figures of the lattice, FE and frame kernels", _bench, _bench_args, writes=False
)
