"""The identifiability study of docs/fit.md (issue 35): records of known truth made by the FE's own
viscoelastic run (:mod:`fem_indent.fit.synthetic`, settings not the fit's defaults), 1 % force
noise (of the largest force), 10 seeds, fitted with the fit's defaults and the right number of
arms. ``python -m fem_indent.fit.identifiability`` prints the table (about 80 s here).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from fem_indent.fit.driver import FitOptions, fit_model, window_of
from fem_indent.fit.model import Setup
from fem_indent.fit.response import UnitResponse, fe_response
from fem_indent.fit.synthetic import Generator, clean_record, noisy

#: name -> (truth: E, C_k in MPa, tau_k in s; the generator; the issue's tolerance on the arms)
CASES: dict[str, tuple[dict[str, float], Generator, float]] = {
    "one arm": ({"E": 0.5, "C1": 0.4, "tau1": 30.0}, Generator(speed_mm_s=0.03, end_s=300.0), 0.05),
    "two arms": (
        {"E": 0.3, "C1": 0.3, "tau1": 10.0, "C2": 0.3, "tau2": 100.0},
        Generator(speed_mm_s=0.03, end_s=500.0),
        0.10,
    ),
}
NOISE = 0.01


@dataclass
class CaseResult:
    """Per parameter: the largest and the mean relative error over the seeds, the median relative
    standard deviation the fit reported, how many seeds' 95 % intervals cover the truth, and
    whether every fit converged inside its bounds."""

    worst: dict[str, float]
    mean: dict[str, float]
    sd: dict[str, float]
    cover: dict[str, int]
    seeds: int
    clean: bool


def fit_unit() -> UnitResponse:
    """The fit's unit response with its defaults (refinement 3, half width 4 h) to 0.3 mm."""
    return fe_response(Setup("sphere", 22.0, 25.0, 0.48, 100.0), 0.3, 0.03)


def run_case(name: str, unit: UnitResponse, seeds: Iterable[int] = range(10)) -> CaseResult:
    truth, gen, _ = CASES[name]
    t, d, F = clean_record(truth, gen)
    opts = FitOptions(arms=len(truth) // 2)
    errs: dict[str, list[float]] = {k: [] for k in truth}
    sds: dict[str, list[float]] = {k: [] for k in truth}
    cover = dict.fromkeys(truth, 0)
    clean, n = True, 0
    for seed in seeds:
        sol = fit_model(unit, window_of(noisy(t, d, F, NOISE, seed), opts), opts).solution
        clean &= sol.converged and not sol.at_bound
        n += 1
        for k, x in truth.items():
            errs[k].append(sol.values[k] / x - 1)
            sds[k].append(sol.rel_sd[k])
            cover[k] += sol.low95[k] < x < sol.high95[k]
    return CaseResult(
        {k: float(np.max(np.abs(v))) for k, v in errs.items()},
        {k: float(np.mean(v)) for k, v in errs.items()},
        {k: float(np.median(v)) for k, v in sds.items()},
        cover,
        n,
        clean,
    )


def main() -> None:
    unit = fit_unit()
    print("| case | parameter | truth | largest error | mean error | reported sd (median) | 95 % covers |")
    print("|---|---|---|---|---|---|---|")
    for name, (truth, _, _) in CASES.items():
        r = run_case(name, unit)
        for k, x in truth.items():
            print(
                f"| {name} | {k} | {x:g} | {100 * r.worst[k]:.2f} % | {100 * r.mean[k]:+.2f} % | "
                f"{100 * r.sd[k]:.2f} % | {r.cover[k]}/{r.seeds} |"
            )


if __name__ == "__main__":
    main()
