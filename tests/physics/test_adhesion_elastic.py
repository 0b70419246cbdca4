"""Elastic constants and long-wavelength sound speeds of the lattices against their closed forms
(:func:`adhesion.lattice.analytic_constants`; docs/adhesion.md, Validation)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import UNDAMPED, adhesion_model

from adhesion import kernels as K
from adhesion import lattice as L
from adhesion import simulate as S
from adhesion.kernels.halo import _periodic_halo
from adhesion.model import initial_state


def model(**kv):
    """An undamped lattice with the ball away, then ``kv``."""
    return adhesion_model(UNDAMPED, **kv)


def _voigt(C):
    return C[0, 0, 0, 0], C[0, 0, 1, 1], C[0, 1, 0, 1]


@pytest.mark.parametrize("springs", ["central", "componentwise"])
@pytest.mark.parametrize("geometry", ["layer", "block"])
@pytest.mark.parametrize("k2", [0.5, 1.0])
def test_elastic_constants_from_homogeneous_strain(geometry, springs, k2):
    C = L.elastic_constants(geometry, springs, 1.0, k2)
    ref = L.analytic_constants(geometry, springs, 1.0, k2)
    c11, c12, c44 = _voigt(C)
    assert abs(c11 - ref["C11"]) < 1e-8, (geometry, springs, c11, ref)
    assert abs(c12 - ref["C12"]) < 1e-8, (geometry, springs, c12, ref)
    assert abs(c44 - ref["C44"]) < 1e-8, (geometry, springs, c44, ref)
    dim = C.shape[0]
    # cubic symmetry: every axis alike
    for a in range(dim):
        assert abs(C[a, a, a, a] - c11) < 1e-8
        for b in range(dim):
            if a != b:
                assert abs(C[a, a, b, b] - c12) < 1e-8
                assert abs(C[a, b, a, b] - c44) < 1e-8


def test_2d_central_half_k2_is_isotropic():
    c11, c12, c44 = _voigt(L.elastic_constants("layer", "central", 1.0, 0.5))
    assert abs(c11 - 1.5) < 1e-8 and abs(c12 - 0.5) < 1e-8 and abs(c44 - 0.5) < 1e-8
    assert abs((c11 - c12) - 2 * c44) < 1e-8, "isotropy C11 - C12 = 2 C44"
    # a rotated strain sees the same modulus: uniaxial strain at 30 degrees
    th = math.radians(30)
    n = np.array([math.cos(th), math.sin(th)])
    G = 1e-5 * np.outer(n, n)
    sig = (L.stress(G, "layer", "central", 1, 0.5) - L.stress(-G, "layer", "central", 1, 0.5)) / 2e-5
    assert abs(n @ sig @ n - 1.5) < 1e-8


def test_3d_central_isotropic_only_for_k2_equal_k1():
    c11, c12, c44 = _voigt(L.elastic_constants("block", "central", 1.0, 1.0))
    assert abs((c11 - c12) - 2 * c44) < 1e-8
    E, nu = L.isotropic_moduli("block", "central", 1.0, 1.0)
    assert abs(E - 2.5) < 1e-12 and abs(nu - 0.25) < 1e-12
    c11, c12, c44 = _voigt(L.elastic_constants("block", "central", 1.0, 0.5))
    assert abs(2 * c44 / (c11 - c12) - 2 / 3) < 1e-8, "Zener ratio 2/3 for k2 = k1/2"


def test_stability_limit_matches_design_notes():
    assert abs(L.omega_max("block", "central", 1, 0.5) - 2 * math.sqrt(2)) < 1e-9
    assert abs(L.stability_dt("block", "central", 1, 0.5) - 1 / math.sqrt(2)) < 1e-9
    assert abs(L.stability_dt("layer", "componentwise", 1, 0.5) - 1 / math.sqrt(2)) < 1e-9
    assert abs(L.omega_max("layer", "central", 1, 0.5) - math.sqrt(6)) < 1e-9


def _standing_wave_omega(springs, comp, nx=64):
    m = model(
        **{
            "lattice.nx": nx,
            "lattice.ny": 6,
            "lattice.sides": "periodic",
            "lattice.springs": springs,
            "ball.radius": 1.0,
            "lattice.k2": 0.5,
        }
    )
    st = initial_state(m)
    NZ, NY, NX = m.grid.shape
    x, _, _ = m.grid.rest_positions()
    q = 2 * math.pi / nx
    shape = np.cos(q * x).ravel()
    A = 1e-4
    u = st.U[st.cur]
    u[comp] = A * shape
    _periodic_halo(u[0], u[1], u[2], NX, NY, NZ)
    f = L.flat_forces(m.grid, u, m.kind, springs, 1.0, 0.5, 0.0)
    st.V[st.cur] = -0.5 * m.p[K.P_DT] * f  # leapfrog start: v(-dt/2) for v(0) = 0
    mob = (m.kind.ravel() >= 2) & (m.kind.ravel() != 4)
    ph = m.phases[0]
    proj = [float(u[comp][mob] @ shape[mob])]
    dt = m.p[K.P_DT]
    while True:
        S.advance(m, st, 1, ph, ball=False)
        proj.append(float(st.U[st.cur][comp][mob] @ shape[mob]))
        if proj[-1] <= 0:
            break
    # linear interpolation of the first zero: quarter period
    n = len(proj) - 1
    t0 = (n - 1 + proj[-2] / (proj[-2] - proj[-1])) * dt
    return (math.pi / 2) / t0, q


@pytest.mark.parametrize(
    "springs,comp,c_ref",
    [
        ("central", 0, math.sqrt(1.5)),  # longitudinal sqrt(C11/rho)
        ("central", 1, math.sqrt(0.5)),  # transverse sqrt(C44/rho)
        ("componentwise", 0, math.sqrt(2.0)),
        ("componentwise", 1, math.sqrt(2.0)),
        ("componentwise", 2, math.sqrt(2.0)),  # out of plane, k1 + 2 k2
    ],
)
def test_sound_speed_2d_from_the_time_integration(springs, comp, c_ref):
    omega, q = _standing_wave_omega(springs, comp)
    c = omega / q
    assert abs(c / c_ref - 1) < 0.01, f"{springs} component {comp}: c = {c:.5f}, analytic {c_ref:.5f}"


@pytest.mark.parametrize("springs", ["central", "componentwise"])
@pytest.mark.parametrize("k2", [0.5, 1.0])
def test_sound_speed_3d_bulk_from_the_kernel_forces(springs, k2):
    nx = 64
    m = model(
        **{
            "lattice.geometry": "block",
            "lattice.nx": nx,
            "lattice.ny": 6,
            "lattice.nz": 6,
            "lattice.sides": "periodic",
            "lattice.springs": springs,
            "ball.radius": 1.0,
            "lattice.k2": k2,
        }
    )
    st = initial_state(m)
    NZ, NY, NX = m.grid.shape
    x, _, _ = m.grid.rest_positions()
    q = 2 * math.pi / nx
    ref = L.analytic_constants("block", springs, 1.0, k2)
    for comp, cref in ((0, math.sqrt(ref["C11"])), (1, math.sqrt(ref["C44"])), (2, math.sqrt(ref["C44"]))):
        u = np.zeros_like(st.U[0])
        u[comp] = 1e-6 * np.sin(q * x).ravel()
        u[:, : NY * NX] = 0.0  # the fixed bottom layer
        u[:, -NY * NX :] = 0.0
        _periodic_halo(u[0], u[1], u[2], NX, NY, NZ)
        f = L.flat_forces(m.grid, u, m.kind, springs, 1.0, k2, 0.0)
        kk = np.arange(NZ)[:, None, None] * np.ones((1, NY, NX))
        ii = np.ones((NZ, NY, 1)) * np.arange(NX)[None, None, :]
        jj = np.ones((NZ, 1, NX)) * np.arange(NY)[None, :, None]
        sel = ((kk >= 2) & (kk <= NZ - 3) & (ii >= 1) & (ii <= NX - 2) & (jj >= 1) & (jj <= NY - 2)).ravel()
        sel &= np.abs(u[comp]) > 0.5e-6
        omega2 = -(f[comp][sel] / u[comp][sel])
        assert np.ptp(omega2) < 1e-6 * omega2.mean()
        c = math.sqrt(omega2.mean()) / q
        assert abs(c / cref - 1) < 0.01, f"{springs} k2={k2} comp {comp}: c = {c}, analytic {cref}"
