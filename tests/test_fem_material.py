"""Wiechert (Prony) recursion against closed forms, and the numba kernel against a NumPy twin."""

from __future__ import annotations

import numpy as np

from fem_indent.material import Wiechert, prony_history, prony_update, unit_elasticity

SEED = Wiechert(1876.0, (528.0,), (5.278,), 0.33)
TWO = Wiechert(1000.0, (400.0, 250.0), (0.7, 12.0), 0.3)


def test_step_strain_relaxation_is_exact_for_any_dt():
    for model in (SEED, TWO):
        e0 = 1e-3
        t = np.concatenate(([0.0], np.cumsum(np.random.default_rng(1).uniform(0.05, 3.0, 40))))
        sigma = prony_history(model, t, np.full(t.size, e0))
        exact = e0 * model.relaxation(t)
        err = np.abs(sigma / exact - 1.0).max()
        assert err < 1e-10, f"step relaxation off by {err:.2e}"


def test_ramp_strain_response_is_exact_for_piecewise_linear_strain():
    for model in (SEED, TWO):
        rate = 2e-4  # 1/s
        t = np.linspace(0.0, 60.0, 37)
        sigma = prony_history(model, t, rate * t)
        exact = model.C_inf * rate * t
        for c, tau in zip(model.C, model.tau, strict=True):
            exact = exact + c * rate * tau * (1.0 - np.exp(-t / tau))
        err = np.abs(sigma[1:] / exact[1:] - 1.0).max()
        assert err < 1e-10, f"ramp response off by {err:.2e}"


def test_effective_modulus_limits():
    assert SEED.effective_modulus(0.0) == SEED.C_instant
    assert abs(SEED.effective_modulus(1e9) - SEED.C_inf) < 1e-5
    a, cb = SEED.step_coefficients(0.5)
    assert np.allclose(a, np.exp(-0.5 / 5.278)) and np.allclose(cb, 528.0 * 5.278 / 0.5 * (1 - np.exp(-0.5 / 5.278)))


def test_prony_kernel_matches_numpy_twin():
    rng = np.random.default_rng(0)
    h = rng.normal(size=(2, 50, 4))
    de = rng.normal(size=(50, 4))
    a = np.array([0.3, 0.9])
    cb = np.array([5.0, 7.0])
    twin = a[:, None, None] * h + cb[:, None, None] * de[None]
    prony_update(h, de, a, cb)
    assert np.allclose(h, twin, rtol=1e-14, atol=0.0)


def test_unit_elasticity_is_isotropic_plane_strain():
    nu = 0.3
    D = unit_elasticity(nu)
    # uniaxial stress in x (plane stress part): invert the 3D relation on (xx, yy, zz)
    C = D[np.ix_([0, 1, 3], [0, 1, 3])]
    S = np.linalg.inv(C)
    assert np.isclose(S[0, 0], 1.0) and np.isclose(S[0, 1], -nu)
    assert np.isclose(D[2, 2], 1.0 / (2 * (1 + nu)))
