"""Half-space references for a sphere: Hertz with a Prony (Wiechert) modulus by Lee and Radok's
hereditary integral, and the non-adhesive F(d), a(d) curves the JKR reading starts from.

Units mm, N, s, MPa; the depth d > 0 below the undeformed surface, the force F > 0 compressive.
Lee-Radok holds while the contact radius does not shrink (loading and a hold at constant depth).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from contactlab import theory


def prony_response(
    t: np.ndarray, x: np.ndarray, E_inf: float, C: Sequence[float] = (), tau: Sequence[float] = ()
) -> np.ndarray:
    """sigma(t_k) = int_0^t E(t - s) dx(s) with E(t) = E_inf + sum_m C_m exp(-t/tau_m), for x
    sampled at the non-decreasing times t and linear between samples (exact; x[0] applied at t[0]
    from zero). t in s, moduli in MPa; returns the same units as E x."""
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    c = np.asarray(C, dtype=float)
    ta = np.asarray(tau, dtype=float)
    h = np.zeros(c.size)
    out = np.empty(t.size)
    x_prev, t_prev = 0.0, t[0] if t.size else 0.0
    for k in range(t.size):
        dt = t[k] - t_prev
        dx = x[k] - x_prev
        if c.size:
            if dt > 0.0:
                r = dt / ta
                a = np.exp(-r)
                b = -np.expm1(-r) / r
            else:
                a = np.ones_like(ta)
                b = np.ones_like(ta)
            h = a * h + c * b * dx
        out[k] = E_inf * x[k] + h.sum()
        x_prev, t_prev = x[k], t[k]
    return out


def hertz_viscoelastic_force(
    t: np.ndarray,
    depth: np.ndarray,
    R: float,
    nu: float,
    E_inf: float,
    C: Sequence[float] = (),
    tau: Sequence[float] = (),
) -> np.ndarray:
    """Force (N) of a rigid sphere of radius R (mm) pressed into a viscoelastic half space along the
    depth history depth(t) (mm; <= 0: no contact), Lee-Radok: F = 4 sqrt(R) / (3 (1 - nu^2))
    int E(t - s) d/ds[d^(3/2)] ds. Elastic when C is empty (Hertz)."""
    x = np.clip(np.asarray(depth, dtype=float), 0.0, None) ** 1.5
    k = 4.0 * np.sqrt(R) / (3.0 * (1.0 - nu**2))
    return k * prony_response(t, x, E_inf, C, tau)


def hertz_curves(d: np.ndarray, R: float, nu: float, E: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """The elastic half space's non-adhesive F(d) (N) and a(d) = sqrt(R d) (mm) at depths d > 0 (mm)."""
    return theory.hertz_force(d, R, theory.reduced_modulus(E, nu)), theory.hertz_radius(d, R)
