"""The built-in sphere-block: lattice against FE at the issue's tolerances, where the linear FE is the
reference (a/R <= 0.2), and the Cauchy-Born account of the centre pressure (docs/compare.md).

One run of :func:`contactlab.compare.sphere_block.sphere_block` (R = 80 a on 192 x 192 x 48 at d = 1, 2
and 4; R = 80 on 128 x 128 x 24 and R = 320 on 256 x 256 x 48 at d = 2, the same a/h), about 90 s of
CPU and 2.5-3 min of wall time on a loaded 2-core machine, so slow; then the pair form on two of its runs
(a few seconds).
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from contactlab.compare.sphere_block import sphere_block

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def work(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return Path(tmp_path_factory.mktemp("sphere_block"))


@pytest.fixture(scope="module")
def result(work: Path):
    return sphere_block(work, quiet=True)


def _point(result, d: float) -> dict:
    return min(result.summary["points"], key=lambda p: abs(p["d_a"] - d))


@pytest.mark.parametrize("d", [2.0, 4.0])
def test_force_within_5_percent(result, d: float) -> None:
    assert abs(_point(result, d)["force_rel_error"]) < 0.05  # measured -0.56 %, -3.6 %


@pytest.mark.parametrize("d", [2.0, 4.0])
def test_contact_radius_within_5_percent(result, d: float) -> None:
    assert abs(_point(result, d)["radius_rel_error"]) < 0.05  # measured +4.3 %, +4.1 % (0.6, 0.8 a)


def test_every_depth_says_where_the_linear_fe_is_its_reference(result) -> None:
    pts = [_point(result, d) for d in (1.0, 2.0, 4.0)]
    assert [p["regime"] for p in pts] == ["linear", "linear", "large-strain"]  # a/R 0.130, 0.180, 0.253
    assert pts[1]["a_over_R"] <= 0.2 < pts[2]["a_over_R"]
    strains = [p["surface_strain"] for p in pts]  # p0/E*: 0.079, 0.113, 0.166
    assert 0 < strains[0] < strains[1] < strains[2]
    assert result.summary["validity"]["large_strain_depths_mm"] == [pts[2]["depth_mm"]]


def test_pressure_within_10_percent_where_the_linear_fe_is_the_reference(result) -> None:
    linear = [p for p in result.summary["points"] if p["a_over_R"] <= 0.2]
    assert len(linear) == 2  # d = 1 and 2
    for p in linear:
        assert p["pressure_rel_error"] < 0.10, p["d_a"]  # measured 6.7 %, 9.2 %


@pytest.mark.parametrize(
    "case",
    [
        pytest.param(
            "sphere-block R80 h24",
            marks=pytest.mark.xfail(
                strict=True,
                reason="measured 10.2 % (the centre, -10.2 %) at a/R 0.193 on the thin block (128 x 128 x 24, "
                "a/h 0.64); Cauchy-Born predicts 2.1 %",
            ),
        ),
        "sphere-block R320 h48",  # measured 5.4 % at a/R 0.097
    ],
)
def test_pressure_within_10_percent_where_the_linear_fe_is_the_reference_discreteness_pair(result, case) -> None:
    brief = result.summary["discreteness"][case]
    assert brief["a_over_R"][0] <= 0.2 and brief["regime"] == ["linear"]
    assert brief["pressure_rel_error"] < 0.10


_CB_MEASURED = {
    1.0: "predicted 1.2 % from p0/E* (2.3 % at the lattice's own strain under the axis), measured 6.4 %",
    2.0: "predicted 1.75 % (3.3 % at the lattice's own strain), measured 9.0 %",
    4.0: "predicted 2.7 % (5.4 % at the lattice's own strain), measured 12.7 %",
}


@pytest.mark.parametrize(
    "d",
    [pytest.param(d, marks=pytest.mark.xfail(strict=True, reason=f"{why}: the softening is not the cause"))
     for d, why in _CB_MEASURED.items()],
)  # fmt: skip
def test_the_cauchy_born_softening_accounts_for_the_centre_shortfall(result, d: float) -> None:
    cb = _point(result, d)["cauchy_born"]
    assert cb["accounts"], cb  # within a third of the measured shortfall


@pytest.mark.parametrize("d", [1.0, 2.0, 4.0])
def test_the_lattices_softening_is_less_than_half_of_the_centre_shortfall(result, d: float) -> None:
    cb = _point(result, d)["cauchy_born"]
    measured = cb["measured_centre_shortfall"]
    assert measured > 0.05  # 6.4 %, 9.0 %, 12.7 %
    assert 0 < cb["predicted_centre_shortfall"] < 0.25 * measured  # 1.2 %, 1.75 %, 2.7 %
    assert 0 < cb["lattice_predicted_centre_shortfall"] < 0.5 * measured  # 2.3 %, 3.3 %, 5.4 %


@pytest.mark.parametrize("d", [1.0, 2.0, 4.0])
def test_the_surface_contracts_as_the_balls_tilted_push_predicts(result, d: float) -> None:
    lc = _point(result, d)["cauchy_born"]["lateral_contraction"]
    # the lattice's surface e_rr under the axis over the linear contact's: 0.66, 0.59, 0.44; the
    # horizontal part of the ball's push (Cerruti): 0.69, 0.58, 0.40
    assert lc["lattice_over_linear"] == pytest.approx(lc["tilt_prediction"], abs=0.05)
    assert lc["lattice_over_linear"] < 0.7


def test_fe_is_the_bonded_layer_hertz(result) -> None:
    assert result.summary["force_vs_reference"]["fe"] < 0.02  # measured 0.51 %


def test_larger_ball_at_the_same_a_over_h_within_2_percent(result) -> None:
    disc = result.summary["discreteness"]
    small, large = (disc[k] for k in disc["same_a_over_h"])
    assert small["a_over_h"][0] == pytest.approx(large["a_over_h"][0], rel=0.03)
    assert large["contact_radius_a"][0] > 1.8 * small["contact_radius_a"][0]
    assert large["force_rel_error"] < 0.02  # measured 0.09 % (R = 80: 2.35 %)
    assert large["force_rel_error"] < small["force_rel_error"]
    assert large["pressure_rel_error"] < small["pressure_rel_error"]  # 5.4 % against 10.2 %


def test_the_pair_form_on_the_builtins_runs_says_the_same(result, work: Path, tmp_path: Path, capsys) -> None:
    """docs/compare.md's and the README's pair: the built-in's FE run and its d = 4 lattice run."""
    from contactlab.cli import main

    capsys.readouterr()
    code = main(["compare", str(work / "fe_R80_h48"), str(work / "lattice_R80_h48_d4"), "--out", str(tmp_path / "o")])
    assert code == 0
    line = capsys.readouterr().out.strip()
    (s,) = json.loads((tmp_path / "o" / "summary.json").read_text()).values()
    (p,) = s["points"]
    ref = _point(result, 4.0)
    for key in ("force_rel_error", "radius_rel_error", "pressure_rel_error", "a_over_R", "surface_strain"):
        assert p[key] == pytest.approx(ref[key], rel=1e-9), key
    assert p["regime"] == "large-strain"
    assert p["cauchy_born"]["predicted_centre_shortfall"] == pytest.approx(
        ref["cauchy_born"]["predicted_centre_shortfall"], rel=1e-9
    )
    assert "LARGE-STRAIN a/R 0.25" in line and "Cauchy-Born" in line
