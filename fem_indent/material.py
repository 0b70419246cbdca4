"""Elastic and Wiechert (Prony) viscoelastic materials, and the recursive incremental update.

Stress and strain are 4-vectors (xx, yy, xy, zz) with engineering shear gamma_xy; zz is the
out-of-plane component (plane strain: strain_zz = 0) or the hoop component (axisymmetric).
Tension is positive; units MPa and mm/mm.

Wiechert model (seed eqs. 17-18): the relaxation modulus is the same function of time for every
tensor component, C_ijkl(t) = C(t) D0_ijkl with C(t) = C_inf + sum_m C_m exp(-t/tau_m) and D0 the
isotropic tensor of unit Young's modulus and Poisson's ratio nu. The stress is
sigma = D0 (C_inf e + sum_m h_m) with one internal (arm) strain-stress h_m per arm; for strain
that is linear in time over a step dt (eq. 19) the recursion (eqs. 20-22)

    h_m(n+1) = a_m h_m(n) + C_m b_m (e(n+1) - e(n)),  a_m = exp(-dt/tau_m),  b_m = (tau_m/dt)(1 - a_m)

is exact, and the step's tangent modulus is C_eff(dt) = C_inf + sum_m C_m b_m (eq. 21); dt = 0 is
the instantaneous response (b_m = 1, a_m = 1).
"""

from __future__ import annotations

from dataclasses import dataclass

import numba as nb
import numpy as np

from contactlab import numba_cache

numba_cache.install()  # processes that compile side by side (contactlab/numba_cache.py)


def unit_elasticity(nu: float) -> np.ndarray:
    """(4, 4) isotropic elasticity matrix for E = 1 (order xx, yy, xy (engineering), zz)."""
    lam = nu / ((1.0 + nu) * (1.0 - 2.0 * nu))
    g = 1.0 / (2.0 * (1.0 + nu))
    d = np.zeros((4, 4))
    for i in (0, 1, 3):
        for j in (0, 1, 3):
            d[i, j] = lam
        d[i, i] = lam + 2.0 * g
    d[2, 2] = g
    return d


@dataclass(frozen=True)
class Wiechert:
    """Generalised Maxwell (Wiechert) solid: C_inf [MPa], arms C_m [MPa] with tau_m [s], Poisson nu."""

    C_inf: float
    C: tuple[float, ...]
    tau: tuple[float, ...]
    nu: float

    @property
    def n_arms(self) -> int:
        return len(self.C)

    @property
    def C_instant(self) -> float:
        """Instantaneous modulus C(0) = C_inf + sum C_m [MPa]."""
        return self.C_inf + float(sum(self.C))

    def relaxation(self, t: np.ndarray | float) -> np.ndarray:
        """Relaxation modulus C(t) [MPa] (eq. 17)."""
        t = np.asarray(t, dtype=float)
        out = np.full(t.shape, self.C_inf)
        for c, tau in zip(self.C, self.tau, strict=True):
            out = out + c * np.exp(-t / tau)
        return out

    def step_coefficients(self, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """(a_m, C_m b_m) of the recursion over a step dt [s] (dt = 0: the instantaneous response)."""
        tau = np.asarray(self.tau, dtype=float)
        c = np.asarray(self.C, dtype=float)
        if dt == 0.0:
            return np.ones_like(tau), c.copy()
        x = dt / tau
        a = np.exp(-x)
        b = -np.expm1(-x) / x
        return a, c * b

    def effective_modulus(self, dt: float) -> float:
        """Tangent modulus of a step, C_eff(dt) = C_inf + sum C_m b_m [MPa] (eq. 21)."""
        _, cb = self.step_coefficients(dt)
        return self.C_inf + float(cb.sum())


@nb.njit(cache=True)
def prony_update(h: np.ndarray, de: np.ndarray, a: np.ndarray, cb: np.ndarray) -> None:
    """In place: h[m, g, :] = a[m] h[m, g, :] + cb[m] de[g, :].

    h: (M, G, 4) arm stresses (per unit D0) at G Gauss points; de: (G, 4) strain increments.
    """
    M, G, K = h.shape
    for m in range(M):
        am = a[m]
        cm = cb[m]
        for g in range(G):
            for k in range(K):
                h[m, g, k] = am * h[m, g, k] + cm * de[g, k]


def prony_history(model: Wiechert, times: np.ndarray, strain: np.ndarray) -> np.ndarray:
    """Scalar stress sigma(t_k) = C_inf e(t_k) + sum_m h_m(t_k) by the recursion, for a strain
    history sampled at ``times`` (piecewise linear between samples; a repeated time is a jump).

    times: (n,) s, non-decreasing, strain: (n,) with strain[0] applied at times[0] from zero.
    Returns (n,) stress in MPa (per unit D0 component).
    """
    times = np.asarray(times, dtype=float)
    strain = np.asarray(strain, dtype=float)
    h = np.zeros((model.n_arms, 1, 1))
    out = np.empty(times.size)
    e_prev, t_prev = 0.0, times[0]
    for k in range(times.size):
        a, cb = model.step_coefficients(float(times[k] - t_prev))
        de = np.array([[strain[k] - e_prev]])
        prony_update(h, de, a, cb)
        out[k] = model.C_inf * strain[k] + h[:, 0, 0].sum()
        e_prev, t_prev = strain[k], times[k]
    return out
