"""Identifiability of ``contactlab fit`` (issue 35): records made by the FE's own viscoelastic run
(:mod:`fem_indent.fit.synthetic`: refinement 4, 5 thicknesses wide, the FE's steps as samples;
the fit: refinement 3, 4 thicknesses, its own 60 ramp steps), 1 % force noise (of the largest
force), 10 seeds, fitted with the fit's defaults and the right number of arms. The issue's
tolerances: E within 2 %; one arm's C and tau within 5 %; two arms' within 10 %; the 95 %
intervals cover the truth in at least 9 of 10 seeds. docs/fit.md has the measured figures.
"""

from __future__ import annotations

import pytest

from fem_indent.fit.driver import FitOptions, fit_model, window_of
from fem_indent.fit.model import Setup
from fem_indent.fit.response import fe_response
from fem_indent.fit.synthetic import Generator, clean_record, noisy

#: (truth, generator, tolerance on the arms)
CASES = {
    "one arm": ({"E": 0.5, "C1": 0.4, "tau1": 30.0}, Generator(speed_mm_s=0.03, end_s=300.0), 0.05),
    "two arms": (
        {"E": 0.3, "C1": 0.3, "tau1": 10.0, "C2": 0.3, "tau2": 100.0},
        Generator(speed_mm_s=0.03, end_s=500.0),
        0.10,
    ),
}
SEEDS = range(10)


@pytest.fixture(scope="module")
def unit():
    """The fit's unit response with its defaults (refinement 3, half width 4 h)."""
    return fe_response(Setup("sphere", 22.0, 25.0, 0.48, 100.0), 0.3, 0.03)


@pytest.mark.slow
@pytest.mark.parametrize("case", list(CASES))
def test_known_material_is_recovered_with_intervals_that_cover_it(case: str, unit) -> None:
    truth, gen, tol = CASES[case]
    t, d, F = clean_record(truth, gen)
    opts = FitOptions(arms=len(truth) // 2)
    cover = dict.fromkeys(truth, 0)
    worst = dict.fromkeys(truth, 0.0)
    for seed in SEEDS:
        sol = fit_model(unit, window_of(noisy(t, d, F, 0.01, seed), opts), opts).solution
        assert sol.converged and not sol.at_bound, f"seed {seed}: {sol.message}, at bound {sol.at_bound}"
        for k, x in truth.items():
            cover[k] += sol.low95[k] < x < sol.high95[k]
            worst[k] = max(worst[k], abs(sol.values[k] / x - 1))
    report = f"{case}: worst errors { ({k: round(100 * v, 2) for k, v in worst.items()}) } %, coverage {cover}"
    assert worst["E"] < 0.02, report
    assert all(worst[k] < tol for k in truth if k != "E"), report
    assert all(c >= 9 for c in cover.values()), report
