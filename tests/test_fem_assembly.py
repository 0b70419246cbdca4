"""Q4 element matrices, assembly and the Gauss-point kernels (each against a NumPy twin)."""

from __future__ import annotations

import numpy as np

from fem_indent.assembly import (
    assemble,
    element_stiffness,
    gauss_data,
    gauss_strain,
    internal_force,
    relaxation_force,
)
from fem_indent.material import unit_elasticity
from fem_indent.mesh import layered_strip


def small_mesh():
    return layered_strip(50.0, 40.0, 4.0, 20.0, 0.25)


def test_stiffness_is_symmetric_with_rigid_body_null_space():
    m = small_mesh()
    gd = gauss_data(m)
    D = np.broadcast_to(unit_elasticity(0.3), (m.n_elements, 4, 4))
    ke = element_stiffness(gd, D)
    assert np.allclose(ke, ke.transpose(0, 2, 1), atol=1e-12)
    ev = np.linalg.eigvalsh(ke)
    assert np.all(np.abs(ev[:, :3]) < 1e-9 * ev[:, -1:]) and np.all(ev[:, 3:] > 1e-9 * ev[:, -1:])
    K = assemble(gd.edofs, ke, 2 * m.n_nodes)
    x, y = m.nodes[:, 0], m.nodes[:, 1]
    for mode in (np.c_[np.ones_like(x), 0 * x], np.c_[0 * x, np.ones_like(x)], np.c_[-y, x]):
        assert np.abs(K @ mode.ravel()).max() < 1e-9


def test_patch_uniform_strain_and_kernel_twins():
    m = small_mesh()
    gd = gauss_data(m)
    x, y = m.nodes[:, 0], m.nodes[:, 1]
    exx, eyy, gxy = 1e-3, -4e-4, 2.5e-4
    u = np.c_[exx * x + gxy * y, eyy * y].ravel()
    out = np.zeros((gd.B.shape[0], 4))
    gauss_strain(gd.B, gd.edofs, u, out)
    assert np.allclose(out, [exx, eyy, gxy, 0.0], atol=1e-15)
    twin = np.einsum("gkj,gj->gk", gd.B, u[gd.edofs[gd.element]])
    assert np.allclose(out, twin, rtol=1e-13, atol=1e-18)
    # relaxation force kernel == B^T D (sum coef h) w summed, NumPy twin
    rng = np.random.default_rng(3)
    gp = np.flatnonzero(rng.random(gd.B.shape[0]) < 0.6).astype(np.int64)
    h = rng.normal(size=(2, gp.size, 4))
    coef = np.array([0.2, 0.7])
    D = unit_elasticity(0.33)
    f = np.zeros(2 * m.n_nodes)
    relaxation_force(gd.B, gd.w, gd.edofs, gp, h, coef, D, f)
    s = np.einsum("m,mgk->gk", coef, h) @ D.T
    stress = np.zeros((gd.B.shape[0], 4))
    stress[gp] = s
    assert np.allclose(f, internal_force(gd, stress, 2 * m.n_nodes), rtol=1e-12, atol=1e-12)


def test_axisymmetric_hoop_strain_and_ring_weights():
    m = small_mesh()
    gd = gauss_data(m, axisymmetric=True)
    c = 1e-3
    x = m.nodes[:, 0]
    u = np.c_[c * x, 0 * x].ravel()  # uniform radial expansion: e_rr = e_tt = c
    out = np.zeros((gd.B.shape[0], 4))
    gauss_strain(gd.B, gd.edofs, u, out)
    assert np.allclose(out, [c, 0.0, 0.0, c], atol=1e-14)
    assert np.isclose(gd.w.sum(), np.pi * 50.0**2 * 40.0)  # volume of the cylinder


def test_bbar_passes_the_patch_test_and_keeps_rigid_modes():
    m = small_mesh()
    for axi in (False, True):
        gd = gauss_data(m, axisymmetric=axi, bbar=True)
        x, y = m.nodes[:, 0], m.nodes[:, 1]
        e = (1e-3, -4e-4, 2.5e-4)
        # axisymmetric: shear from u_z = g r keeps the hoop strain u_r / r uniform
        u = (np.c_[e[0] * x, e[1] * y + e[2] * x] if axi else np.c_[e[0] * x + e[2] * y, e[1] * y]).ravel()
        out = np.zeros((gd.B.shape[0], 4))
        gauss_strain(gd.B, gd.edofs, u, out)
        assert np.allclose(out, [e[0], e[1], e[2], e[0] if axi else 0.0], atol=1e-14)
    gd = gauss_data(m, bbar=True)
    ke = element_stiffness(gd, np.broadcast_to(unit_elasticity(0.3), (m.n_elements, 4, 4)))
    K = assemble(gd.edofs, ke, 2 * m.n_nodes)
    for mode in (np.c_[np.ones_like(x), 0 * x], np.c_[0 * x, np.ones_like(x)], np.c_[-y, x]):
        assert np.abs(K @ mode.ravel()).max() < 1e-9
