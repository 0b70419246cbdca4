"""Closed-form contact-mechanics references as plain functions, one home for all packages.

``adhesion``, ``fem_indent``, ``analysis`` and the tests compare against these; each function is
named for what it returns. The lattice's own elastic constants (what k1, k2 give as E and nu)
are not references and stay in :mod:`adhesion.lattice`.

Conventions, unless a docstring says otherwise:

- Any consistent unit system (e.g. mm, N, MPa = N/mm^2; or lattice units a = k1 = 1).
- ``E_star`` is the contact (plane-strain / indentation) modulus, ``E / (1 - nu^2)`` for a rigid
  indenter on an elastic body (see :func:`reduced_modulus`).
- Forces are positive when compressive (the indenter pushes into the body); an adhesive pull is
  negative. Depths ``d`` are positive into the body. ``w`` is the work of adhesion (energy per area).
- Pressures ``p > 0`` are compressive; ``q`` is the tangential traction.

References: K. L. Johnson, *Contact Mechanics* (1985) ch. 2, 4, 5; Johnson, Kendall & Roberts,
Proc. R. Soc. A 324 (1971); D. Maugis, J. Colloid Interface Sci. 150 (1992) with the
dimensionless form of Johnson & Greenwood, J. Colloid Interface Sci. 192 (1997); M. Sadowsky,
ZAMM 8 (1928); E. K. Dimitriadis et al., Biophys. J. 82 (2002) 2798; the lattice seed's eq. (11).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

__all__ = [
    "reduced_modulus",
    "hertz_force",
    "hertz_depth",
    "hertz_radius",
    "hertz_radius_from_force",
    "hertz_area",
    "hertz_pressure",
    "jkr_force",
    "jkr_depth",
    "jkr_radius_from_force",
    "jkr_zero_load_radius",
    "jkr_pull_off_force",
    "jkr_pull_off_radius",
    "dmt_pull_off_force",
    "tabor_parameter",
    "maugis_dugdale",
    "sadowsky_pressure",
    "flat_punch_axisymmetric_force",
    "flat_punch_axisymmetric_pressure",
    "bonded_punch_tractions",
    "bonded_layer_hertz_factor",
    "thin_layer_displacement",
    "constrained_modulus",
    "sls_creep_ratio",
    "mu_eq11",
    "tau0_from_mu_eq11",
]


def reduced_modulus(E1: float, nu1: float, E2: float = np.inf, nu2: float = 0.0) -> float:
    """Reduced (contact) modulus E* from 1/E* = (1 - nu1^2)/E1 + (1 - nu2^2)/E2 (E2 = inf: rigid indenter)."""
    inv = (1.0 - nu1**2) / E1
    if np.isfinite(E2):
        inv += (1.0 - nu2**2) / E2
    return 1.0 / inv


# --------------------------------------------------------------------------------------- Hertz
def hertz_force(d: ArrayLike, R: float, E_star: float) -> np.ndarray:
    """Hertz normal force F = (4/3) E* sqrt(R) d^(3/2) of a sphere of radius R pressed to depth d.

    d < 0 (no contact) gives 0.
    """
    d = np.clip(np.asarray(d, dtype=float), 0.0, None)
    return 4.0 / 3.0 * E_star * np.sqrt(R) * d**1.5


def hertz_depth(F: ArrayLike, R: float, E_star: float) -> np.ndarray:
    """Hertz depth d = (3F / (4 E* sqrt(R)))^(2/3) under force F >= 0."""
    F = np.clip(np.asarray(F, dtype=float), 0.0, None)
    return (3.0 * F / (4.0 * E_star * np.sqrt(R))) ** (2.0 / 3.0)


def hertz_radius(d: ArrayLike, R: float) -> np.ndarray:
    """Hertz contact radius a = sqrt(R d)."""
    return np.sqrt(R * np.clip(np.asarray(d, dtype=float), 0.0, None))


def hertz_radius_from_force(F: ArrayLike, R: float, E_star: float) -> np.ndarray:
    """Hertz contact radius a = (3 F R / (4 E*))^(1/3)."""
    F = np.clip(np.asarray(F, dtype=float), 0.0, None)
    return np.cbrt(3.0 * F * R / (4.0 * E_star))


def hertz_area(d: ArrayLike, R: float) -> np.ndarray:
    """Hertz contact area A = pi a^2 = pi R d (the lattice seed's A ~ pi R d during indentation)."""
    return np.pi * R * np.clip(np.asarray(d, dtype=float), 0.0, None)


def hertz_pressure(r: ArrayLike, a: float, F: float) -> np.ndarray:
    """Hertz pressure p(r) = p0 sqrt(1 - r^2/a^2), p0 = 3F/(2 pi a^2); 0 outside r > a."""
    r = np.asarray(r, dtype=float)
    p0 = 3.0 * F / (2.0 * np.pi * a**2)
    return p0 * np.sqrt(np.clip(1.0 - (r / a) ** 2, 0.0, None))


# ----------------------------------------------------------------------------------------- JKR
def jkr_force(a: ArrayLike, R: float, E_star: float, w: float) -> np.ndarray:
    """JKR force at contact radius a: F = 4 E* a^3/(3R) - sqrt(8 pi w E* a^3)."""
    a = np.asarray(a, dtype=float)
    return 4.0 * E_star * a**3 / (3.0 * R) - np.sqrt(8.0 * np.pi * w * E_star * a**3)


def jkr_depth(a: ArrayLike, R: float, E_star: float, w: float) -> np.ndarray:
    """JKR depth at contact radius a: d = a^2/R - sqrt(2 pi a w / E*) (negative: a neck in tension)."""
    a = np.asarray(a, dtype=float)
    return a**2 / R - np.sqrt(2.0 * np.pi * a * w / E_star)


def jkr_radius_from_force(F: ArrayLike, R: float, E_star: float, w: float) -> np.ndarray:
    """JKR contact radius on the stable branch: a^3 = (3R/4E*)(F + 3 pi w R + sqrt(6 pi w R F + (3 pi w R)^2)).

    Defined for F >= -3/2 pi w R (the force-controlled pull-off); NaN below it.
    """
    F = np.asarray(F, dtype=float)
    s = 3.0 * np.pi * w * R
    disc = 6.0 * np.pi * w * R * F + s**2
    with np.errstate(invalid="ignore"):
        a3 = 3.0 * R / (4.0 * E_star) * (F + s + np.sqrt(disc))
    return np.where(disc >= 0, np.cbrt(a3), np.nan)


def jkr_zero_load_radius(R: float, E_star: float, w: float) -> float:
    """JKR contact radius at zero load: a0 = (9 pi w R^2 / (2 E*))^(1/3)."""
    return float(np.cbrt(9.0 * np.pi * w * R**2 / (2.0 * E_star)))


def jkr_pull_off_force(R: float, w: float, control: str = "force") -> float:
    """JKR pull-off force (negative = tensile).

    control = "force": -3/2 pi w R (minimum of F(a)); "displacement": -5/6 pi w R (the
    instability where dd/da = 0, reached by a displacement-controlled, rigid machine).
    """
    if control == "force":
        return -1.5 * np.pi * w * R
    if control == "displacement":
        return -5.0 / 6.0 * np.pi * w * R
    raise ValueError(f"control = {control!r}: must be 'force' or 'displacement'")


def jkr_pull_off_radius(R: float, E_star: float, w: float, control: str = "force") -> float:
    """JKR contact radius at pull-off.

    Force control: a_c = (9 pi w R^2 / (8 E*))^(1/3) = a0 / 4^(1/3) (where dF/da = 0);
    displacement control: a_c = (pi w R^2 / (8 E*))^(1/3) = a0 / 36^(1/3) (where dd/da = 0).
    """
    if control == "force":
        return float(np.cbrt(9.0 * np.pi * w * R**2 / (8.0 * E_star)))
    if control == "displacement":
        return float(np.cbrt(np.pi * w * R**2 / (8.0 * E_star)))
    raise ValueError(f"control = {control!r}: must be 'force' or 'displacement'")


def dmt_pull_off_force(R: float, w: float) -> float:
    """DMT (Derjaguin-Muller-Toporov) pull-off force -2 pi w R (the Maugis-Dugdale small-lambda limit)."""
    return -2.0 * np.pi * w * R


# ------------------------------------------------------------------------------ Maugis-Dugdale
def tabor_parameter(R: float, E_star: float, w: float, sigma0: float) -> float:
    """Maugis' parameter lambda = 2 sigma0 (9 R / (16 pi w E*^2))^(1/3) (sigma0: Dugdale stress).

    lambda -> infinity is JKR, lambda -> 0 is DMT.
    """
    return float(2.0 * sigma0 * np.cbrt(9.0 * R / (16.0 * np.pi * w * E_star**2)))


def _md_m(A: float, lam: float) -> float:
    """Solve the Maugis-Dugdale energy balance for m = c/a >= 1 at dimensionless radius A."""

    def g(m: float) -> float:
        s = np.sqrt(m * m - 1.0)
        at = np.arctan(s)
        return 0.5 * lam * A * A * (s + (m * m - 2.0) * at) + 4.0 * lam * lam * A / 3.0 * (s * at - m + 1.0) - 1.0

    from scipy.optimize import brentq  # here: scipy.optimize takes a second to import

    hi = 2.0
    while g(hi) < 0.0:
        hi *= 2.0
        if hi > 1e12:
            raise ValueError(f"Maugis-Dugdale: no solution for A = {A}, lambda = {lam}")
    return float(brentq(g, 1.0, hi, xtol=1e-14, rtol=1e-13, maxiter=500))


def maugis_dugdale(
    a: ArrayLike, R: float, E_star: float, w: float, sigma0: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Maugis-Dugdale adhesive sphere: force, depth and cohesive-zone radius at contact radius a.

    Dimensionless form of Johnson & Greenwood (1997): A = a (4E*/(3 pi w R^2))^(1/3),
    m = c/a from the energy balance, Pbar = A^3 - lambda A^2 (sqrt(m^2-1) + m^2 arctan sqrt(m^2-1)),
    Delta = A^2 - (4/3) lambda A sqrt(m^2-1); F = Pbar pi w R, d = Delta (9 pi^2 w^2 R / (16 E*^2))^(1/3).
    Returns (F, d, c), arrays shaped like a.
    """
    a = np.atleast_1d(np.asarray(a, dtype=float))
    lam = tabor_parameter(R, E_star, w, sigma0)
    sa = np.cbrt(3.0 * np.pi * w * R**2 / (4.0 * E_star))
    sd = np.cbrt(9.0 * np.pi**2 * w**2 * R / (16.0 * E_star**2))
    F = np.empty_like(a)
    d = np.empty_like(a)
    c = np.empty_like(a)
    for i, ai in enumerate(a):
        A = ai / sa
        m = _md_m(A, lam)
        s = np.sqrt(m * m - 1.0)
        at = np.arctan(s)
        F[i] = (A**3 - lam * A * A * (s + m * m * at)) * np.pi * w * R
        d[i] = (A * A - 4.0 / 3.0 * lam * A * s) * sd
        c[i] = m * ai
    return F, d, c


# ----------------------------------------------------------------------------------- punches
def sadowsky_pressure(x: ArrayLike, a: float, P: float) -> np.ndarray:
    """Rigid frictionless flat punch of half-width a on a half-plane (plane strain), load P per thickness.

    p(x) = P / (pi sqrt(a^2 - x^2)) for |x| < a, 0 outside (singular at the edges).
    """
    x = np.asarray(x, dtype=float)
    inside = np.abs(x) < a
    with np.errstate(invalid="ignore", divide="ignore"):
        p = P / (np.pi * np.sqrt(a * a - x * x))
    return np.where(inside, p, 0.0)


def flat_punch_axisymmetric_force(d: ArrayLike, a: float, E_star: float) -> np.ndarray:
    """Boussinesq flat circular punch of radius a: F = 2 a E* d."""
    return 2.0 * a * E_star * np.asarray(d, dtype=float)


def flat_punch_axisymmetric_pressure(r: ArrayLike, a: float, F: float) -> np.ndarray:
    """Boussinesq flat circular punch pressure p(r) = F / (2 pi a sqrt(a^2 - r^2)), 0 for r >= a."""
    r = np.asarray(r, dtype=float)
    inside = np.abs(r) < a
    with np.errstate(invalid="ignore", divide="ignore"):
        p = F / (2.0 * np.pi * a * np.sqrt(a * a - r * r))
    return np.where(inside, p, 0.0)


def bonded_punch_tractions(x: ArrayLike, a: float, P: float, nu: float) -> tuple[np.ndarray, np.ndarray]:
    """Rigid flat punch fully bonded to a half-plane (plane strain), load P per thickness.

    p(x), q(x) = [2(1-nu)/sqrt(3-4nu)] P {cos, sin}(eta ln((a+x)/(a-x))) / (pi sqrt(a^2-x^2)),
    eta = ln(3-4nu)/(2 pi) (Johnson 1985, eq. 5.52). q > 0 points to +x (inward shear is odd in x).
    Returns (p, q), 0 outside |x| < a.
    """
    x = np.asarray(x, dtype=float)
    inside = np.abs(x) < a
    eta = np.log(3.0 - 4.0 * nu) / (2.0 * np.pi)
    amp = 2.0 * (1.0 - nu) / np.sqrt(3.0 - 4.0 * nu)
    with np.errstate(invalid="ignore", divide="ignore"):
        base = amp * P / (np.pi * np.sqrt(a * a - x * x))
        phase = eta * np.log((a + x) / (a - x))
        p = base * np.cos(phase)
        q = base * np.sin(phase)
    return np.where(inside, p, 0.0), np.where(inside, q, 0.0)


# -------------------------------------------------------------------------------- thin layers
def bonded_layer_hertz_factor(chi: ArrayLike, nu: float) -> np.ndarray:
    """F / F_Hertz for a paraboloid on an elastic layer of thickness h bonded to a rigid base.

    Dimitriadis et al., Biophys. J. 82 (2002) 2798, eq. (12): a series in chi = sqrt(R d)/h to
    chi^4, fitted for chi up to about 1,

        1 - 2 a0/pi chi + 4 a0^2/pi^2 chi^2 - 8/pi^3 (a0^3 + 4 pi^2/15 b0) chi^3
          - 16 a0/pi^4 (a0^3 + 3 pi^2/5 b0) chi^4,

    with a0 = -(1.2876 - 1.4678 nu + 1.3442 nu^2)/(1 - nu) and
    b0 = (0.6387 - 1.0277 nu + 1.5164 nu^2)/(1 - nu). The sign of the chi^4 term is the one that
    gives the paper's incompressible form 1 + 1.133 chi + 1.283 chi^2 + 0.769 chi^3 + 0.0975 chi^4
    (it adds 0.006 at chi = 0.37, nu = 1/4).
    """
    chi = np.asarray(chi, dtype=float)
    a0 = -(1.2876 - 1.4678 * nu + 1.3442 * nu**2) / (1.0 - nu)
    b0 = (0.6387 - 1.0277 * nu + 1.5164 * nu**2) / (1.0 - nu)
    pi = np.pi
    return (
        1.0
        - 2.0 * a0 / pi * chi
        + 4.0 * a0**2 / pi**2 * chi**2
        - 8.0 / pi**3 * (a0**3 + 4.0 * pi**2 / 15.0 * b0) * chi**3
        - 16.0 * a0 / pi**4 * (a0**3 + 3.0 * pi**2 / 5.0 * b0) * chi**4
    )


def constrained_modulus(E: float, nu: float) -> float:
    """Oedometric (constrained, uniaxial-strain) modulus M = E (1 - nu) / ((1 + nu)(1 - 2 nu))."""
    return E * (1.0 - nu) / ((1.0 + nu) * (1.0 - 2.0 * nu))


def thin_layer_displacement(p: ArrayLike, h: float, E: float, nu: float) -> np.ndarray:
    """Compression of a thin layer of thickness h bonded to a rigid base: u = (1+nu)(1-2nu) h p / (E (1-nu))."""
    return np.asarray(p, dtype=float) * h / constrained_modulus(E, nu)


def sls_creep_ratio(t: ArrayLike, C_inf: float, C1: float, tau: float) -> np.ndarray:
    """Creep of a standard linear solid (one Maxwell arm C1, tau beside C_inf) under a step load.

    delta(t)/delta(0+) = 1 + (C1/C_inf)(1 - exp(-t/tau_c)), tau_c = tau (1 + C1/C_inf).
    """
    t = np.asarray(t, dtype=float)
    tau_c = tau * (1.0 + C1 / C_inf)
    return 1.0 + C1 / C_inf * (1.0 - np.exp(-t / tau_c))


# ------------------------------------------------------------------------------ lattice seed
def mu_eq11(tau0: ArrayLike, E: float, nu: float, R: float, d0: ArrayLike) -> np.ndarray:
    """Friction coefficient of a Hertzian contact sliding at constant shear stress (lattice seed eq. 11).

    mu = 3 pi (1 - nu^2) tau0 / (4 E) sqrt(R / d0) = (tau0 pi R d0) / F_Hertz(d0). Valid for d0 > 0 when
    adhesion adds little to F_N; d0 <= 0 gives inf.
    """
    d0 = np.asarray(d0, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        mu = 3.0 * np.pi * (1.0 - nu**2) * np.asarray(tau0, dtype=float) / (4.0 * E) * np.sqrt(R / d0)
    return np.where(d0 > 0, mu, np.inf)


def tau0_from_mu_eq11(mu: ArrayLike, E: float, nu: float, R: float, d0: ArrayLike) -> np.ndarray:
    """Inverse of :func:`mu_eq11`: tau0 = 4 E mu sqrt(d0/R) / (3 pi (1 - nu^2))."""
    return (
        4.0 * E * np.asarray(mu, dtype=float) * np.sqrt(np.asarray(d0, dtype=float) / R) / (3.0 * np.pi * (1 - nu**2))
    )
