"""compare's validity marks and predictions per point (:mod:`contactlab.compare.validity`), against
the linear contact's closed forms and a quadrature of the half-space's Cerruti solution. Fast."""

from __future__ import annotations

import math

import numpy as np
import pytest

from contactlab.compare import validity as V
from contactlab.compare.commands import summary_line


def test_regime_is_linear_up_to_a_over_R_0_2() -> None:
    assert V.regime(0.13) == "linear" and V.regime(0.2) == "linear"
    assert V.regime(0.2001) == "large-strain" and V.regime(0.26) == "large-strain"


@pytest.mark.parametrize("nu", [0.1, 0.25, 0.4])
def test_hertz_centre_strain_is_hookes_law_of_the_surface_stresses(nu: float) -> None:
    E, p0 = 2.0, 0.3
    s_zz, s_rr = -p0, -(1 + 2 * nu) * p0 / 2  # a sphere's surface centre
    e_zz = (s_zz - 2 * nu * s_rr) / E
    e_rr = (s_rr - nu * (s_rr + s_zz)) / E
    assert V.hertz_centre_strain(p0, E, nu) == pytest.approx(e_zz, rel=1e-12)
    assert V.linear_lateral_strain(e_zz, "sphere") == pytest.approx(e_rr, rel=1e-12)
    s_xx, s_yy = -p0, -2 * nu * p0  # a cylinder's, plane strain
    assert V.hertz_centre_strain(p0, E, nu) == pytest.approx((s_zz - nu * (s_xx + s_yy)) / E, rel=1e-12)
    assert V.linear_lateral_strain(e_zz, "cylinder") == pytest.approx((s_xx - nu * (s_yy + s_zz)) / E, rel=1e-12)


def _cerruti_centre_strain(nu: float, a_over_R: float, ns: int = 300, nth: int = 160) -> float:
    """e_xx at the centre of a half-space (E = 1) under the outward traction q = p r/R, p the
    Hertz pressure of p0 = 1 over a = 1: the surface Cerruti solution summed over the contact."""
    c = (1 + nu) / (2 * math.pi)

    def gxx(x, y):
        r = np.hypot(x, y)
        return c * (2 * (1 - nu) / r + 2 * nu * x * x / r**3)

    def gxy(x, y):
        r = np.hypot(x, y)
        return c * 2 * nu * x * y / r**3

    h = 1e-6
    s = (np.arange(ns) + 0.5) / ns
    th = (np.arange(nth) + 0.5) / nth * 2 * math.pi
    S, T = np.meshgrid(s, th, indexing="ij")
    q = np.sqrt(1 - S**2) * S * a_over_R * S * (1 / ns) * (2 * math.pi / nth)
    X, Y = -S * np.cos(T), -S * np.sin(T)
    dgxx = (gxx(X + h, Y) - gxx(X - h, Y)) / (2 * h)
    dgxy = (gxy(X + h, Y) - gxy(X - h, Y)) / (2 * h)
    return float(np.sum(dgxx * q * np.cos(T) + dgxy * q * np.sin(T)))


@pytest.mark.parametrize("nu", [0.1, 0.25, 0.4])
def test_the_tilted_push_takes_back_lateral_contraction_as_cerruti_says(nu: float) -> None:
    aR = 0.13
    e_p = V.linear_lateral_strain(V.hertz_centre_strain(1.0, 1.0, nu), "sphere")
    ratio = (e_p + _cerruti_centre_strain(nu, aR)) / e_p
    assert V.tilt_lateral_ratio(aR, nu) == pytest.approx(ratio, abs=2e-3)


def _point(d_mm: float, a_mm: float, centre: float) -> dict:
    return {"depth_mm": d_mm, "radius_fe_mm": a_mm, "pressure_rel_error_at_centre": centre}


def test_assess_marks_the_point_and_predicts_its_centre_shortfall() -> None:
    lat = {"springs": {"springs": "central", "k1": 1.0, "k2": 1.0}, "surface_strain_lateral": -0.01, "stick": False}
    p = _point(0.4, 2.08, -0.127)
    out = V.assess(p, indenter="sphere", radius_mm=8.0, E=1.0, nu=0.25, p0_fe=0.176, lattice=lat)
    assert out["regime"] == "large-strain" and out["a_over_R"] == pytest.approx(0.26)
    assert out["surface_strain"] == pytest.approx(0.176 * 0.9375)
    cb = out["cauchy_born"]
    assert cb["path"] == "hertz-sphere" and cb["strain_zz"] == pytest.approx(-0.625 * 0.176)
    assert 0.02 < cb["predicted_centre_shortfall"] < 0.03 and cb["measured_centre_shortfall"] == pytest.approx(0.127)
    assert cb["accounts"] is False and cb["lattice_strain"] is None
    assert cb["lateral_contraction"]["tilt_prediction"] == pytest.approx(V.tilt_lateral_ratio(0.26, 0.25))
    # a prediction within a third of the measured shortfall accounts for it
    close = V.assess(_point(0.4, 2.08, -0.025), indenter="sphere", radius_mm=8.0, E=1.0, nu=0.25, p0_fe=0.176)
    assert close["cauchy_born"]["accounts"] is True
    # full stick keeps the lateral strain: uniaxial strain under the centre
    stick = V.assess(p, indenter="cylinder", radius_mm=8.0, E=1.0, nu=0.25, p0_fe=0.1, lattice={**lat, "stick": True})
    assert stick["cauchy_born"]["path"] == "uniaxial-strain" and "lateral_contraction" not in stick["cauchy_born"]
    # no FE profile at the depth: marked, nothing predicted
    none = V.assess(p, indenter="sphere", radius_mm=8.0, E=1.0, nu=0.25, p0_fe=None)
    assert none["regime"] == "large-strain" and none["cauchy_born"] is None


def test_the_summary_line_marks_large_strain_points_beside_the_prediction() -> None:
    pts = []
    for d, a, c in ((0.11, 1.04, -0.064), (0.41, 2.02, -0.127)):
        p = _point(d, a, c)
        p.update(V.assess(p, indenter="sphere", radius_mm=8.0, E=1.0, nu=0.25, p0_fe=0.08 + 0.2 * (d - 0.11)))
        pts.append(p)
    line = summary_line("sphere-block", {"force_rel_error": 0.036, "pressure_rel_error": 0.13, "points": pts})
    assert line.startswith("sphere-block: force 3.6%, pressure 13.0%")
    assert "d 0.11 mm: centre p -6.4% (Cauchy-Born -" in line
    assert "d 0.41 mm LARGE-STRAIN a/R 0.25: centre p -12.7% (Cauchy-Born -" in line
    assert line.count("LARGE-STRAIN") == 1 and "\n" not in line
