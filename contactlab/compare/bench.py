"""``contactlab bench compare``: the wall and CPU time of each built-in problem of ``contactlab
compare --out DIR``, and of all of them (the compare issue's bound: 10 minutes on the 2-core
development machine). Figures: ``<problem>_s`` and ``<problem>_cpu_s`` per problem (``-`` in a
name becomes ``_``), ``total_s`` and ``total_cpu_s``. ``--quick`` runs the lab sphere only.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path


def run_bench(quick: bool = False) -> dict[str, float]:
    """Run the built-in problems one after the other, each timed (see the module docstring)."""
    from contactlab.compare.problems import PROBLEMS, available

    names = ["lab-sphere"] if quick else available()
    figures: dict[str, float] = {}
    with tempfile.TemporaryDirectory(prefix="bench-compare-") as tmp:
        for name in names:
            wall, cpu = time.perf_counter(), time.process_time()
            PROBLEMS[name].run(Path(tmp) / name, True)
            key = name.replace("-", "_")
            figures[f"{key}_s"] = time.perf_counter() - wall
            figures[f"{key}_cpu_s"] = time.process_time() - cpu
    figures["total_s"] = sum(v for k, v in figures.items() if k.endswith("_s") and not k.endswith("_cpu_s"))
    figures["total_cpu_s"] = sum(v for k, v in figures.items() if k.endswith("_cpu_s"))
    return figures
