"""``contactlab bench fem``: wall times of the seed's case, of the refined case and of the lab sphere.

- ``paper_case_s``: the default config (t = 0..60 s, dt = 0.5 s, refinement 1), the whole
  run_indent (mesh, assembly, factorization, time loop), median of several runs after a warm-up
  run that compiles (or loads) the numba kernels.
- ``refined_case_s`` and ``dof``: the same case at refinement 8 (about 232k dof), one run.
- ``lab_sphere_s``: :func:`fem_indent.cases.lab_sphere_config` (200 increments of penetration to
  1 mm, B-bar, default mesh), the whole run_indent, median of several runs.
- extra: ``paper_case_runs``, ``refined_factor_s``, ``refined_time_loop_s``, ``refined_steps``,
  ``lab_sphere_runs``, ``lab_sphere_steps``, ``lab_sphere_events``.

quick=True uses refinement 2 for the "refined" case and fewer repetitions (for tests).
"""

from __future__ import annotations

import statistics
import time

from fem_indent import default_config, lab_sphere_config, run_indent


def run_bench(quick: bool = False) -> dict[str, float]:
    """Return the fem bench figures of docs/outputs.md (seconds, dof count)."""
    cfg = default_config()
    run_indent(cfg)  # compile / load the kernels
    reps = 3 if quick else 7
    times = []
    for _ in range(reps):
        t = time.perf_counter()
        run_indent(cfg)
        times.append(time.perf_counter() - t)
    lab = lab_sphere_config()
    lab_reps = 1 if quick else 5
    lab_times = []
    for _ in range(lab_reps):
        t = time.perf_counter()
        lab_res = run_indent(lab)
        lab_times.append(time.perf_counter() - t)
    ref = 2.0 if quick else 8.0
    t = time.perf_counter()
    res = run_indent(cfg.replace({"mesh.refinement": ref}))
    refined = time.perf_counter() - t
    return {
        "paper_case_s": statistics.median(times),
        "paper_case_runs": float(reps),
        "refined_case_s": refined,
        "dof": float(res.dof),
        "refinement": ref,
        "refined_factor_s": res.timings["factor_s"] + res.timings["flexibility_s"],
        "refined_time_loop_s": res.timings["time_loop_s"],
        "refined_steps": float(res.steps),
        "lab_sphere_s": statistics.median(lab_times),
        "lab_sphere_runs": float(lab_reps),
        "lab_sphere_steps": float(lab_res.steps),
        "lab_sphere_events": float(lab_res.events),
    }
