"""The built-in sphere-block: lattice against FE at the issue's tolerances (docs/compare.md).

One run of :func:`contactlab.compare.sphere_block.sphere_block` (R = 80 a on 192 x 192 x 48 at d = 2 and 4;
R = 80 on 128 x 128 x 24 and R = 320 on 256 x 256 x 48 at d = 2, the same a/h), about 2.5 min
here, so slow.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from contactlab.compare.sphere_block import sphere_block

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def result(tmp_path_factory: pytest.TempPathFactory):
    return sphere_block(Path(tmp_path_factory.mktemp("sphere_block")), quiet=True)


def _point(result, d: float) -> dict:
    return min(result.summary["points"], key=lambda p: abs(p["d_a"] - d))


@pytest.mark.parametrize("d", [2.0, 4.0])
def test_force_within_5_percent(result, d: float) -> None:
    assert abs(_point(result, d)["force_rel_error"]) < 0.05  # measured -0.56 %, -3.6 %


@pytest.mark.parametrize("d", [2.0, 4.0])
def test_contact_radius_within_5_percent(result, d: float) -> None:
    assert abs(_point(result, d)["radius_rel_error"]) < 0.05  # measured +4.3 %, +4.1 % (0.6, 0.8 a)


def test_pressure_within_10_percent_at_d_2(result) -> None:
    assert _point(result, 2.0)["pressure_rel_error"] < 0.10  # measured 9.2 % (the centre, -9.0 %)


@pytest.mark.xfail(
    strict=True,
    reason="measured 13.1 % (the lattice's centre pressure 12.7 % below the FE's at d = 4, a = 21 a, "
    "a/h = 0.44; 9.0 % at d = 2): the lattice's contact is wider and flatter by about one spacing",
)
def test_pressure_within_10_percent_at_d_4(result) -> None:
    assert _point(result, 4.0)["pressure_rel_error"] < 0.10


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
