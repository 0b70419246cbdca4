"""The JKR reading on any non-adhesive contact curve: the FE's finite layer or the half space.

A frictionless, linear elastic contact of a sphere obeys Barber's theorem whatever the body: the
slope S = dF/dd of its non-adhesive F(d) is the stiffness of the flat punch of the same contact
radius a. Adhesion adds that punch pulled back by Delta (JKR's superposition), and the energy
balance fixes Delta by the work of adhesion w:

    d = d_na(a) - Delta,   F = F_na(a) - S(a) Delta,   w = Delta^2 (dS/da) / (4 pi a),

with d_na(a), F_na(a) the non-adhesive depth and force of radius a. On the half space
(S = 2 E* a) this is JKR exactly (Delta = sqrt(2 pi a w / E*)); on the FE's layer it is the
finite-layer JKR reading (Shull's). Units mm, N, MPa; w in N/mm (1 N/mm = 1000 J/m^2); d > 0
below the undeformed surface, F > 0 compressive. A :class:`ContactCurve` is at unit modulus
(E = 1 MPa): the force and stiffness scale with E, the radius does not.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: points of the depth grid a curve is tabulated on, and its extent (fractions of the deepest depth)
GRID_POINTS = 2000
GRID_FROM, GRID_TO = 1e-4, 1.6


@dataclass(frozen=True)
class ContactCurve:
    """A non-adhesive sphere contact at unit modulus on a grid of depths: d (mm, increasing),
    F (N per MPa), a (mm), S = dF/dd (N/mm per MPa) and dS/da (N/mm^2 per MPa)."""

    d: np.ndarray
    F: np.ndarray
    a: np.ndarray
    S: np.ndarray
    dS_da: np.ndarray

    @classmethod
    def tabulate(cls, d: np.ndarray, F: np.ndarray, a: np.ndarray) -> ContactCurve:
        S = np.gradient(F, d)
        with np.errstate(divide="ignore", invalid="ignore"):  # a flat a(d): no slope (NaN), no reading
            dS_da = np.gradient(S, d) / np.gradient(a, d)
        return cls(d, F, a, S, dS_da)


def depth_grid(d_max: float) -> np.ndarray:
    """The depths (mm) a curve reaching d_max is tabulated at (geometric, finer at small depths)."""
    return np.geomspace(GRID_FROM * d_max, GRID_TO * d_max, GRID_POINTS)


def halfspace_curve(R: float, nu: float, d_max: float) -> ContactCurve:
    """Hertz's half space at E = 1: F = 4 sqrt(R) d^1.5 / (3 (1 - nu^2)), a = sqrt(R d)."""
    d = depth_grid(d_max)
    Es = 1.0 / (1.0 - nu**2)
    a = np.sqrt(R * d)
    return ContactCurve(d, 4.0 * Es * np.sqrt(R) * d**1.5 / 3.0, a, 2.0 * Es * a, np.full(d.size, 2.0 * Es))


def smooth_curve(
    d_force: np.ndarray,
    force: np.ndarray,
    d_radius: np.ndarray,
    radius: np.ndarray,
    R: float,
    nu: float,
    thickness: float,
    d_max: float,
) -> ContactCurve:
    """A :class:`ContactCurve` through sampled non-adhesive F(d) (N per MPa of modulus) and a(d)
    (mm) of a layer of the given thickness (mm): each as its ratio to Hertz's, a polynomial in
    chi = sqrt(R d) / h (cubic for F, quadratic for a; Dimitriadis' series has this form), least
    squares over the samples deeper than a tenth of d_max (the first nodes in contact are coarse),
    so that the slopes Barber's theorem needs are smooth."""
    Es = 1.0 / (1.0 - nu**2)

    def ratio_fit(dd: np.ndarray, ratio: np.ndarray, deg: int) -> np.poly1d:
        keep = (dd > 0.1 * d_max) & np.isfinite(ratio)
        if keep.sum() < deg + 2:
            raise ValueError(f"too few samples ({int(keep.sum())}) for the curve's fit")
        return np.poly1d(np.polyfit(np.sqrt(R * dd[keep]) / thickness, ratio[keep], deg))

    d_force = np.asarray(d_force, dtype=float)
    d_radius = np.asarray(d_radius, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        rf = ratio_fit(d_force, np.asarray(force) / (4.0 * Es * np.sqrt(R) * d_force**1.5 / 3.0), 3)
        ra = ratio_fit(d_radius, np.asarray(radius) / np.sqrt(R * d_radius), 2)
    d = depth_grid(d_max)
    chi = np.sqrt(R * d) / thickness
    F = 4.0 * Es * np.sqrt(R) * d**1.5 / 3.0 * rf(chi)
    a = np.sqrt(R * d) * ra(chi)
    return ContactCurve.tabulate(d, F, a)


def jkr_branch(curve: ContactCurve, E: float, w: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The adhesive contact's stable branch under depth control: (d, F, a) with d increasing
    (module docstring), E in MPa, w in N/mm; w = 0 gives the non-adhesive curve."""
    if w <= 0.0:
        return curve.d, E * curve.F, curve.a
    with np.errstate(invalid="ignore", divide="ignore"):
        delta = np.sqrt(4.0 * np.pi * curve.a * w / (E * curve.dS_da))
    d = curve.d - delta
    F = E * (curve.F - curve.S * delta)
    ok = np.isfinite(d) & np.isfinite(F)
    d, F, a = d[ok], F[ok], curve.a[ok]
    start = int(np.argmin(d))  # below it the unstable branch
    d, F, a = d[start:], F[start:], a[start:]
    keep = np.concatenate(([True], np.diff(d) > 0))
    return d[keep], F[keep], a[keep]


def jkr_at(curve: ContactCurve, E: float, w: float, depth: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Force (N) and contact radius (mm) at the depths ``depth`` (mm) on loading: none where
    depth <= 0 (the contact jumps in at d = 0 on the way down)."""
    d, F, a = jkr_branch(curve, E, w)
    depth = np.asarray(depth, dtype=float)
    on = depth > 0.0
    return np.where(on, np.interp(depth, d, F), 0.0), np.where(on, np.interp(depth, d, a), 0.0)


def w_reading(curve: ContactCurve, E: float, depth: np.ndarray, radius: np.ndarray) -> np.ndarray:
    """The work of adhesion (N/mm) a measured contact radius (mm) at a depth (mm) implies against
    the non-adhesive curve: Delta = d_na(a) - d, w = Delta^2 E dS/da / (4 pi a); NaN where the
    contact is not larger than the non-adhesive one at that depth or has no radius."""
    radius = np.asarray(radius, dtype=float)
    depth = np.asarray(depth, dtype=float)
    d_na = np.interp(radius, curve.a, curve.d, left=np.nan, right=np.nan)
    slope = np.interp(d_na, curve.d, curve.dS_da)
    delta = d_na - depth
    with np.errstate(invalid="ignore", divide="ignore"):
        w = delta**2 * E * slope / (4.0 * np.pi * radius)
    return np.where((delta > 0) & (radius > 0), w, np.nan)
