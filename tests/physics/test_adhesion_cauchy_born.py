"""The block lattice's Cauchy-Born stress (:mod:`adhesion.cauchy_born`) against independent references:
its small-strain limit against the closed-form elastic constants of the stencils
(:func:`adhesion.lattice.analytic_constants`, :func:`adhesion.lattice.isotropic_moduli`), its
uniaxial-strain response against the hand-summed springs, and its consistency with the lattice's
virial stress (:func:`adhesion.lattice.stress`) and with rotations. Fast (well under a second)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from adhesion import cauchy_born as cb
from adhesion import lattice as L


@pytest.mark.parametrize("springs", ["central", "componentwise"])
@pytest.mark.parametrize("k2", [1.0, 0.5, 0.25])
def test_small_strain_limit_is_the_lattices_elastic_constants(springs: str, k2: float) -> None:
    got = cb.small_strain_constants(1.0, k2, springs)
    ref = L.analytic_constants("block", springs, 1.0, k2)
    for key in ("C11", "C12", "C44"):
        assert got[key] == pytest.approx(ref[key], abs=1e-6), (key, got, ref)


def test_lateral_free_compression_gives_the_isotropic_blocks_E_and_nu() -> None:
    E, nu = L.isotropic_moduli("block", "central", 1.0, 1.0)  # 5/2 and 1/4
    assert cb.small_strain_modulus("uniaxial-stress") == pytest.approx(E, abs=1e-6)
    e = -1e-6
    s = cb.deformation(e, "uniaxial-stress")[0, 0]
    assert -(s - 1.0) / e == pytest.approx(nu, abs=1e-6)
    # the small-strain slopes of the contact paths: C11 + 2 C12 r for lateral strains r e
    assert cb.small_strain_modulus("uniaxial-strain") == pytest.approx(3.0, abs=1e-6)
    assert cb.small_strain_modulus("hertz-sphere") == pytest.approx(3.0 + 2 * 0.5, abs=1e-6)
    assert cb.small_strain_modulus("hertz-cylinder") == pytest.approx(3.0 + 1.0, abs=1e-6)


@pytest.mark.parametrize("k2", [1.0, 0.5])
@pytest.mark.parametrize("stretch", [0.8, 0.9, 0.97, 1.1])
def test_uniaxial_strain_is_the_springs_summed_by_hand(k2: float, stretch: float) -> None:
    # F = diag(1, 1, l): the two z springs carry k1 (l - 1); the eight xz/yz diagonals, length
    # sqrt(1 + l^2), carry k2 (sqrt(1 + l^2) - sqrt 2) at the angle whose cosine is l/sqrt(1 + l^2)
    lam = stretch
    ref = (lam - 1.0) + 4.0 * k2 * lam * (1.0 - math.sqrt(2.0) / math.sqrt(1.0 + lam * lam))
    P = cb.piola_stress(np.diag([1.0, 1.0, lam]), 1.0, k2)
    assert P[2, 2] == pytest.approx(ref, abs=1e-13)
    assert abs(P[0, 1]) < 1e-13 and abs(P[0, 2]) < 1e-13


def test_the_small_strain_softening_is_the_expansions() -> None:
    # P_zz = (k1 + 2 k2) e + (3/2) k2 e^2 + O(e^3) along uniaxial strain, so 1 - secant = -(3/2) k2 e / (k1 + 2 k2)
    for k2 in (1.0, 0.5):
        e = -1e-4
        assert cb.shortfall(e, "uniaxial-strain", 1.0, k2) / -e == pytest.approx(1.5 * k2 / (1 + 2 * k2), rel=1e-3)


def test_piola_stress_is_the_lattices_virial_stress_at_finite_strain() -> None:
    rng = np.random.default_rng(3)
    for _ in range(5):
        G = 0.15 * rng.standard_normal((3, 3))
        F = np.eye(3) + G
        tau = L.stress(G, "block", "central", 1.0, 0.7)  # (1/2) sum f (x) F r0 per undeformed cell
        np.testing.assert_allclose(cb.piola_stress(F, 1.0, 0.7) @ F.T, tau, atol=1e-13)
        np.testing.assert_allclose(cb.cauchy_stress(F, 1.0, 0.7), tau / np.linalg.det(F), atol=1e-13)


def test_central_springs_are_rotation_invariant_and_componentwise_springs_are_linear() -> None:
    th = 0.4
    Q = np.array([[math.cos(th), -math.sin(th), 0.0], [math.sin(th), math.cos(th), 0.0], [0.0, 0.0, 1.0]])
    F = np.diag([0.97, 0.97, 0.9])
    np.testing.assert_allclose(cb.piola_stress(Q @ F), Q @ cb.piola_stress(F), atol=1e-13)
    assert np.abs(cb.piola_stress(Q)).max() < 1e-13  # a rotation stresses no central spring
    assert cb.secant_ratio(-0.1, "hertz-sphere", springs="componentwise") == pytest.approx(1.0, abs=1e-9)


def test_the_central_block_softens_in_compression_most_with_the_sides_free() -> None:
    for e in (-0.05, -0.1, -0.15):
        s = {p: cb.shortfall(e, p) for p in cb.PATHS}
        assert 0 < s["hertz-cylinder"] < s["hertz-sphere"] < s["uniaxial-strain"] < s["uniaxial-stress"], s
    # the surface centre of the sphere-block at d = 4 (p0/E* = 0.165: e_zz = -2/3 of it): 2.6 %
    assert cb.shortfall(-0.11, "hertz-sphere") == pytest.approx(0.0264, abs=5e-4)
    # in true stress the same state stiffens: the area shrinks faster than the springs soften
    assert cb.shortfall(-0.11, "hertz-sphere", measure="cauchy") < 0
