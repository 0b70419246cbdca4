"""The built-in cylinder-block: lattice against the plane-strain FE at the issue's tolerances
(docs/compare.md): force per unit length within 3 %, p(x) for |x| <= 0.8 a within 5 %, for the
frictionless and the full-stick contact.

One run of :func:`contactlab.compare.cylinder.cylinder_block`: a cylinder R = 320 a on the periodic block
384 x 4 x 64 pressed to d = 1, and R = 160 on 192 x 4 x 32 to d = 0.5 (the same a/h and a/R, the
contact half as many spacings wide), each frictionless and in full stick; about 60 s here, so slow.
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from contactlab.compare.commands import compare_pair
from contactlab.compare.cylinder import CONTACTS, cylinder_block
from contactlab.compare.runs import check_same_problem, read_fe_run, read_lattice_run

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def work(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return Path(tmp_path_factory.mktemp("cylinder_block"))


@pytest.fixture(scope="module")
def result(work: Path):
    return cylinder_block(work, quiet=True)


def _point(result, contact: str) -> dict:
    (p,) = result.summary[contact]["points"]
    return p


@pytest.mark.parametrize("contact", CONTACTS)
def test_force_per_length_within_3_percent(result, contact: str) -> None:
    assert abs(_point(result, contact)["force_rel_error"]) < 0.03  # measured +0.82 %, -1.28 %


@pytest.mark.parametrize("contact", CONTACTS)
def test_pressure_within_5_percent(result, contact: str) -> None:
    assert _point(result, contact)["pressure_rel_error"] < 0.05  # measured 3.1 %, 2.8 % (the centre)


@pytest.mark.parametrize("contact", CONTACTS)
def test_the_discrepancy_shrinks_with_the_contact_in_spacings(result, contact: str) -> None:
    """The main case against the one of half its size in spacings (the same a/h and a/R):
    measured F +2.0 % -> +0.82 % and p 3.6 % -> 3.1 % frictionless, F -1.7 % -> -1.3 % and
    p 3.6 % -> 2.8 % in full stick."""
    disc = result.summary["discreteness"]
    large, small = disc[f"cylinder-block {contact}"], disc[f"cylinder-block R160 h32 {contact}"]
    assert large["a_over_h"][0] == pytest.approx(small["a_over_h"][0], rel=0.2)
    assert large["fe_contact_half_width_a"][0] > 1.6 * small["fe_contact_half_width_a"][0]
    assert large["force_rel_error"] < small["force_rel_error"]
    assert large["pressure_rel_error"] < small["pressure_rel_error"]


def test_stick_glues_the_contact_and_frictionless_none(result, work: Path) -> None:
    """Full stick glues every node under the cylinder (4 rows of 2 a nodes), frictionless none."""
    glued = {}
    for c in CONTACTS:
        ts = pd.read_csv(work / f"lattice_R320_h64_{c}_d1" / "timeseries.csv")
        glued[c] = float(ts["A_adh"].iloc[-1])
    assert glued["frictionless"] == 0
    assert glued["stick"] >= 0.9 * 4 * 2 * result.summary["stick"]["contact_half_width_a"][0]


@pytest.mark.parametrize("contact", CONTACTS)
def test_the_pair_form_reads_the_cylinder_runs_back(result, work: Path, contact: str) -> None:
    """``contactlab compare FE_RUN LATTICE_RUN`` on the built-in's runs: L = FE depth / nz = 0.1 mm
    and E = the FE's 1 MPa by default, the same numbers, force per length in N/mm."""
    fe = read_fe_run(work / f"fe_R320_h64_{contact}")
    lat = read_lattice_run(work / f"lattice_R320_h64_{contact}_d1")
    check_same_problem(fe, lat)
    _, _, summ, panel = compare_pair(fe, lat)
    assert summ["units"]["length_mm"] == pytest.approx(0.1)
    assert panel["reference"] is None and panel["lattice"].indenter == "cylinder"
    for key in ("force_rel_error", "pressure_rel_error", "radius_rel_error"):
        assert summ[key] == pytest.approx(result.summary[contact][key], rel=1e-9)
