"""adhesion.units and contactlab.compare.field: the lattice -> physical mapping, the pressure field and binning."""

from __future__ import annotations

import math

import numpy as np
import pytest

from adhesion.units import Units, is_isotropic, lattice_moduli
from contactlab.compare.field import SurfaceField, binned, contact_radius


def test_the_isotropic_block_has_E_5_2_and_nu_1_4() -> None:
    E, nu = lattice_moduli("block", "central", 1.0, 1.0)
    assert E == pytest.approx(2.5, rel=1e-12)
    assert nu == pytest.approx(0.25, rel=1e-12)
    assert is_isotropic("block", "central", 1.0, 1.0)
    assert not is_isotropic("block", "central", 1.0, 0.5)


def test_scales_follow_from_length_modulus_and_density() -> None:
    u = Units(length_mm=0.1, modulus_MPa=1.0, E_lattice=2.5, nu=0.25, mass=1.0, density=1000.0)
    assert u.stress_MPa == pytest.approx(0.4)
    assert u.force_N == pytest.approx(0.4 * 0.01)
    assert u.stiffness_N_per_mm == pytest.approx(0.04)
    # the shear wave speed is the same in both unit systems: c_t = sqrt(C44 / rho), C44 = k2 = 1 (a = m = 1)
    c_lattice = 1.0  # a per sqrt(m/k1)
    c_phys = math.sqrt(1.0 * u.stress_MPa * 1e6 / 1000.0)  # m/s
    assert c_lattice * u.length_mm * 1e-3 / u.time_s == pytest.approx(c_phys, rel=1e-12)


def test_binned_means_and_centres() -> None:
    c = np.array([0.2, 0.7, 1.1, 1.9, 3.5])
    v = np.array([1.0, 3.0, 5.0, 7.0, 9.0])
    b = binned(c, v, 1.0)
    assert np.allclose(b.centre, [0.45, 1.5, 3.5])
    assert np.allclose(b.value, [2.0, 6.0, 9.0])
    assert list(b.count) == [2, 2, 1]


def test_contact_radius_of_a_sampled_hertz_field() -> None:
    # a quarter about the mirror planes x = y = -1/2, Hertz pressure of radius 20.3
    j, i = np.mgrid[0:60, 0:60].astype(float)
    r = np.hypot(i + 0.5, j + 0.5)
    p = np.sqrt(np.clip(1 - (r / 20.3) ** 2, 0, None))
    f = SurfaceField(r, p, np.zeros_like(p), np.zeros_like(p), images=4)
    assert contact_radius(f) == pytest.approx(20.3, abs=0.15)
    assert f.force == pytest.approx(2 / 3 * math.pi * 20.3**2, rel=0.01)
