"""contactlab.theory: analytic references checked against each other and against quadrature."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import minimize_scalar

from contactlab import theory as th

R, ES, W = 10.0, 2.0, 0.05


def test_reduced_modulus_rigid_and_two_bodies():
    assert th.reduced_modulus(1.0, 0.5) == pytest.approx(4.0 / 3.0, rel=1e-14)
    assert th.reduced_modulus(2.0, 0.0, 2.0, 0.0) == pytest.approx(1.0, rel=1e-14)


def test_bonded_layer_hertz_factor_is_the_published_incompressible_series():
    """Dimitriadis et al. (2002) eq. (13), nu = 1/2; a half-space (chi = 0) is Hertz."""
    chi = np.array([0.0, 0.1, 0.3, 0.6, 1.0])
    published = 1 + 1.133 * chi + 1.283 * chi**2 + 0.769 * chi**3 + 0.0975 * chi**4
    assert np.allclose(th.bonded_layer_hertz_factor(chi, 0.5), published, rtol=5e-4)
    assert th.bonded_layer_hertz_factor(0.0, 0.25) == 1.0


def test_hertz_inverse_pairs_and_pressure_integral():
    d = np.array([0.01, 0.1, 1.0])
    F = th.hertz_force(d, R, ES)
    assert np.allclose(th.hertz_depth(F, R, ES), d, rtol=1e-12)
    assert np.allclose(th.hertz_radius_from_force(F, R, ES), th.hertz_radius(d, R), rtol=1e-12)
    assert np.allclose(th.hertz_area(d, R), np.pi * th.hertz_radius(d, R) ** 2, rtol=1e-12)
    a = float(th.hertz_radius(1.0, R))
    total, _ = quad(lambda r: 2 * np.pi * r * th.hertz_pressure(r, a, float(F[-1])), 0, a)
    assert total == pytest.approx(F[-1], rel=1e-8), "Hertz pressure must integrate to the load"
    assert th.hertz_force(-1.0, R, ES) == 0.0


def test_jkr_reduces_to_hertz_without_adhesion():
    a = np.linspace(0.1, 2.0, 7)
    assert np.allclose(th.jkr_force(a, R, ES, 0.0), th.hertz_force(a**2 / R, R, ES), rtol=1e-12)
    assert np.allclose(th.jkr_depth(a, R, ES, 0.0), a**2 / R, rtol=1e-12)


def test_jkr_radius_from_force_inverts_force():
    a = np.linspace(1.05, 3.0, 9) * th.jkr_pull_off_radius(R, ES, W)
    F = th.jkr_force(a, R, ES, W)
    assert np.allclose(th.jkr_radius_from_force(F, R, ES, W), a, rtol=1e-9)
    assert th.jkr_radius_from_force(0.0, R, ES, W) == pytest.approx(th.jkr_zero_load_radius(R, ES, W), rel=1e-12)
    assert np.isnan(th.jkr_radius_from_force(2 * th.jkr_pull_off_force(R, W), R, ES, W))


@pytest.mark.parametrize("control", ["force", "displacement"])
def test_jkr_pull_off_is_the_extremum(control):
    """Force control: min over a of F(a); displacement control: F where d(a) is minimal."""
    if control == "force":
        res = minimize_scalar(
            lambda a: th.jkr_force(a, R, ES, W), bounds=(1e-6, 5.0), method="bounded", options={"xatol": 1e-12}
        )
        Fmin = float(res.fun)
    else:
        res = minimize_scalar(
            lambda a: th.jkr_depth(a, R, ES, W), bounds=(1e-6, 5.0), method="bounded", options={"xatol": 1e-12}
        )
        Fmin = float(th.jkr_force(res.x, R, ES, W))
    assert Fmin == pytest.approx(th.jkr_pull_off_force(R, W, control), rel=1e-6)
    assert res.x == pytest.approx(th.jkr_pull_off_radius(R, ES, W, control), rel=1e-4)


def test_maugis_dugdale_limits():
    """Large lambda tends to JKR, small lambda gives the DMT pull-off -2 pi w R."""
    a = np.linspace(0.5, 3.0, 6) * th.jkr_zero_load_radius(R, ES, W)
    sig_jkr = 200.0 / th.tabor_parameter(R, ES, W, 1.0)  # lambda = 200
    F, d, c = th.maugis_dugdale(a, R, ES, W, sig_jkr)
    assert np.allclose(F, th.jkr_force(a, R, ES, W), rtol=2e-2, atol=2e-2 * np.pi * W * R)
    assert np.all(c >= a)
    sig_dmt = 0.02 / th.tabor_parameter(R, ES, W, 1.0)
    aa = np.linspace(1e-3, 0.3, 40) * th.jkr_zero_load_radius(R, ES, W)
    F, _, _ = th.maugis_dugdale(aa, R, ES, W, sig_dmt)
    assert F.min() == pytest.approx(th.dmt_pull_off_force(R, W), rel=3e-2)


def test_sadowsky_and_bonded_punch_carry_the_load():
    a, P = 200.0, 10500.0
    tot, _ = quad(lambda x: th.sadowsky_pressure(x, a, P), -a, a, limit=200)
    assert tot == pytest.approx(P, rel=1e-6)
    for nu in (0.3, 0.45):
        tot, _ = quad(lambda x, nu=nu: th.bonded_punch_tractions(x, a, P, nu)[0], -a, a, limit=400)
        assert tot == pytest.approx(P, rel=1e-4), "bonded punch normal traction must carry P"
        shear, _ = quad(lambda x, nu=nu: th.bonded_punch_tractions(x, a, P, nu)[1], -a, a, limit=400)
        assert abs(shear) < 1e-6 * P, "bonded punch shear is odd: no net tangential force"
    p, q = th.bonded_punch_tractions(np.array([0.0]), a, P, 0.5)
    assert p[0] == pytest.approx(th.sadowsky_pressure(0.0, a, P), rel=1e-12) and q[0] == 0.0


def test_flat_punch_axisymmetric_integral():
    a, F = 2.0, 3.0
    tot, _ = quad(lambda r: 2 * np.pi * r * th.flat_punch_axisymmetric_pressure(r, a, F), 0, a, limit=200)
    assert tot == pytest.approx(F, rel=1e-6)


def test_thin_layer_and_creep():
    assert th.thin_layer_displacement(1.0, 10.0, 7212.0, 0.3) == pytest.approx(
        (1.3 * 0.4 * 10.0) / (7212.0 * 0.7), rel=1e-12
    )
    assert th.sls_creep_ratio(60.0, 1876.0, 528.0, 5.278) == pytest.approx(1.2814, abs=2e-4)


def test_eq11_equals_tau0_pi_R_d_over_hertz():
    E, nu, Rb, d0, tau0 = 1.5, 0.5, 10.0, np.array([0.2, 0.6, 1.0]), 0.05
    mu = th.mu_eq11(tau0, E, nu, Rb, d0)
    direct = tau0 * th.hertz_area(d0, Rb) / th.hertz_force(d0, Rb, th.reduced_modulus(E, nu))
    assert np.allclose(mu, direct, rtol=1e-12)
    assert np.allclose(th.tau0_from_mu_eq11(mu, E, nu, Rb, d0), tau0, rtol=1e-12)
    assert np.isinf(th.mu_eq11(tau0, E, nu, Rb, 0.0))
