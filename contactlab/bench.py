"""``contactlab bench NAME``: the performance figures a package registers (a BenchTarget), and
``contactlab bench compile``: what a user waits for on the first run after install.

``compile`` runs each registered :class:`~contactlab.commands.CompileProbe` as its own
``contactlab`` process: the cold run with ``NUMBA_CACHE_DIR`` set to an empty folder (what a new
install does), then the small warm run with that cache filled. Figures per probe NAME:
``NAME_cold_wall_s`` (the cold process end to end), ``NAME_cold_compile_s`` and
``NAME_cold_functions`` (numba's compile time and the functions it compiled, from the run's
``run.json``), ``NAME_cold_outputs_s`` (its outputs stage: tables, summary and figures, where
the command has one), ``NAME_warm_s`` (the median wall time of the warm run's processes, after
one run that fills the cache) and ``NAME_warm_functions`` (the most any warm run compiled: 0 when
the cache serves them). ``--quick`` times the warm runs only, once, with the user's cache.

The probes run with Python's bytecode cache on, as a user's Python has it: where the environment
sets ``PYTHONDONTWRITEBYTECODE`` (some CI and container images do), every process compiles the
project's and its dependencies' sources again, about 2 s on two cores (the warm 40 x 40 slide
5.1 s against 3.0 s), which is the machine's setting and not the project's time.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from contactlab.commands import BenchTarget, Command, Context
from contactlab.errors import RunFailure
from contactlab.registry import bench_targets, compile_probes

#: warm runs timed per probe (the median is reported)
WARM_REPEATS = 3


def _timed_run(argv: list[str], out: Path, env: dict[str, str]) -> tuple[float, dict]:
    """Run ``contactlab ARGV --out OUT --quiet`` in a fresh process; its wall seconds and run.json."""
    t = time.perf_counter()
    res = subprocess.run(
        [sys.executable, "-m", "contactlab", *argv, "--out", str(out), "--quiet", "--force"],
        capture_output=True, text=True, env=env, check=False,
    )  # fmt: skip
    wall = time.perf_counter() - t
    if res.returncode != 0:
        raise RunFailure(
            f"bench compile: `contactlab {' '.join(argv)}` exited {res.returncode}: {res.stderr.strip()[-500:]}"
        )
    info = out / "run.json"
    return wall, (json.loads(info.read_text()) if info.is_file() else {})


def compile_figures(quick: bool = False) -> dict[str, float]:
    """Cold and warm times of every registered compile probe (see the module docstring)."""
    figures: dict[str, float] = {}
    for probe in compile_probes():
        with tempfile.TemporaryDirectory(prefix=f"bench-compile-{probe.name}-") as tmp:
            env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
            if not quick:
                env["NUMBA_CACHE_DIR"] = str(Path(tmp) / "numba-cache")
                wall, info = _timed_run(probe.cold(), Path(tmp) / "cold", env)
                figures[f"{probe.name}_cold_wall_s"] = wall
                figures[f"{probe.name}_cold_compile_s"] = float(info.get("numba_compile_s") or 0.0)
                figures[f"{probe.name}_cold_functions"] = float(info.get("numba_functions_compiled") or 0)
                if "outputs" in info.get("stages", {}):
                    figures[f"{probe.name}_cold_outputs_s"] = float(info["stages"]["outputs"])
                _timed_run(probe.warm(), Path(tmp) / "fill", env)  # the small run's own kernels into the cache
            warm = [_timed_run(probe.warm(), Path(tmp) / f"warm{i}", env) for i in range(1 if quick else WARM_REPEATS)]
            figures[f"{probe.name}_warm_s"] = statistics.median(w for w, _ in warm)
            figures[f"{probe.name}_warm_functions"] = float(
                max(float(info.get("numba_functions_compiled") or 0) for _, info in warm)
            )
    return figures


def _targets() -> dict[str, BenchTarget]:
    compile_target = BenchTarget(
        "compile", "cold compile and warm end-to-end times of each package's runs", compile_figures
    )
    return {**bench_targets(), "compile": compile_target}


def _bench_args(p: argparse.ArgumentParser) -> None:
    targets = _targets()
    p.add_argument(
        "target",
        choices=sorted(targets),
        help="which figures to measure: " + "; ".join(f"{n}: {t.help}" for n, t in sorted(targets.items())),
    )
    p.add_argument("--json", action="store_true", help="print the figures as one JSON object")
    p.add_argument("--quick", action="store_true", help="tiny sizes: checks that the benchmark runs, not a figure")


def _bench(ctx: Context) -> int:
    figures = _targets()[ctx.args.target].run(ctx.args.quick)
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
