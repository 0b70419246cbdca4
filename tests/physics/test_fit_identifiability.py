"""Identifiability of ``contactlab fit`` (issue 35, :mod:`fem_indent.fit.identifiability`): records
made by the FE's own viscoelastic run (refinement 2.5, 5 thicknesses wide, the FE's steps as
samples; the fit: refinement 3 and 1.5, 4 thicknesses, its own 60 ramp steps), 1 % force noise, 10
seeds. The issue's tolerances: E within 2 %; one arm's C and tau within 5 %; two arms' within
10 %; the 95 % intervals cover the truth in at least 9 of 10 seeds. docs/fit.md has the figures.
"""

from __future__ import annotations

import pytest

from fem_indent.fit.identifiability import CASES, fit_unit, run_case


@pytest.fixture(scope="module")
def unit():
    return fit_unit()


@pytest.mark.slow
@pytest.mark.parametrize("case", list(CASES))
def test_known_material_is_recovered_with_intervals_that_cover_it(case: str, unit) -> None:
    truth, _, tol = CASES[case]
    r = run_case(case, unit)
    report = f"{case}: largest errors { ({k: round(100 * v, 2) for k, v in r.worst.items()}) } %, coverage {r.cover}"
    assert r.clean, f"{case}: a fit ended unconverged or at a bound"
    assert r.worst["E"] < 0.02, report
    assert all(r.worst[k] < tol for k in truth if k != "E"), report
    assert all(c >= 9 for c in r.cover.values()), report
