"""Elastic frictionless flat punch: Sadowsky profile, refinement convergence, bonded limit.

References: Sadowsky (1928) p(x) = P / (pi sqrt(a^2 - x^2)) on a half-plane (contactlab.theory);
a refined solution of our own on the seed's finite domain. The edge value is a mesh artefact
(a square-root singularity sampled by the edge element), so p is compared on |x| <= 0.9a only.
"""

from __future__ import annotations

import numpy as np
import pytest

from contactlab.theory import sadowsky_pressure
from fem_indent import default_config, run_indent

A = 200.0
F = 10500.0


def elastic(**changes):
    base = {
        "contact.mu": 0.0,
        "geometry.layer_thickness": 0.0,
        "substrate.prony": [],
        "time.end": 0.0,
        "time.output_times": [0.0],
    }
    base.update(changes)
    return default_config().replace(base)


def pressure(res):
    s = res.surface
    s = s[s["time_s"] == s["time_s"].max()]
    return s["x_mm"].to_numpy(), s["sigma_n_MPa"].to_numpy()


@pytest.mark.parametrize("ref, tol", [(1.0, 0.03), (2.0, 0.02)])
def test_sadowsky_profile_on_a_large_domain(ref, tol):
    """Domain 20a x 20a, so the half-plane solution applies; error must fall with refinement."""
    res = run_indent(
        elastic(
            **{
                "geometry.half_width": 4000.0,
                "geometry.depth": 4000.0,
                "mesh.refinement": ref,
                "mesh.edge_grading": 0.35,
            }
        )
    )
    x, p = pressure(res)
    m = x <= 0.9 * A
    err = np.abs(p[m] / sadowsky_pressure(x[m], A, F) - 1.0).max()
    assert err < tol, f"refinement {ref}: max relative error of p on |x| <= 0.9a = {err:.4f} (tol {tol})"
    # the multipliers carry the load (half model: F/2) and the pressure integrates to it
    assert abs(res.summary_table["contact_force"].iloc[-1] / F - 1.0) < 1e-10


def test_penetration_and_pressure_converge_under_refinement():
    """Seed domain (W = H = 500 mm): penetration sequence converges; p matches the refined solution."""
    depths, profiles = [], []
    for ref in (1.0, 2.0, 4.0):
        res = run_indent(elastic(**{"mesh.refinement": ref, "mesh.edge_grading": 0.35}))
        depths.append(res.summary_table["depth_mm"].iloc[-1])
        profiles.append(pressure(res))
    d1, d2, d4 = depths
    assert abs(d4 - d2) < 0.6 * abs(d2 - d1), f"penetration not converging: {depths}"
    rate = np.log2(abs(d2 - d1) / abs(d4 - d2))
    d_inf = d4 + (d4 - d2) / (2**rate - 1.0)
    assert abs(d4 / d_inf - 1.0) < 2e-3, f"depth {d4} vs extrapolated {d_inf} (sequence {depths})"
    (x1, p1), (x4, p4) = profiles[0], profiles[2]
    m = x1 <= 0.9 * A
    err = np.abs(p1[m] / np.interp(x1[m], x4, p4) - 1.0).max()
    assert err < 0.03, f"refinement 1 vs 4: p differs by {err:.4f} on |x| <= 0.9a"


def test_bonded_limit_eps_to_zero_with_large_mu():
    """eps -> 0 with large mu approaches the fully bonded punch (independent saddle-point solve)."""
    import scipy.sparse as sp
    import scipy.sparse.linalg as spla

    from fem_indent.solver import IndentModel

    cfg = elastic()
    model = IndentModel(cfg)
    K = (model.K_layer + model.visco.effective_modulus(0.0) * model.K_sub).tocsr()
    # bonded: punch nodes u_x = 0 (tied), u_y = -delta; unknowns: free dofs + delta, load row
    n = model.free.size
    ok = model.cpos >= 0
    N = model.N
    rows_t = [model.cpos[i] for i in range(N) if ok[i]]
    rows_n = [model.cpos[N + i] for i in range(N)]
    C = sp.lil_matrix((len(rows_t) + N, n + 1))
    for k, r in enumerate(rows_t):
        C[k, r] = 1.0
    for k, r in enumerate(rows_n):
        C[len(rows_t) + k, r] = 1.0
        C[len(rows_t) + k, n] = 1.0  # u_y + delta = 0
    Kd = sp.bmat([[K, None], [None, sp.csr_matrix((1, 1))]])
    A_ = sp.bmat([[Kd, C.T.tocsr()], [C.tocsr(), None]]).tocsc()
    # load: the multipliers on the normal rows are forces; the delta column carries sum lambda = P
    rhs = np.zeros(A_.shape[0])
    rhs[n] = model.load_model
    sol = spla.spsolve(A_, rhs)
    delta_bonded = sol[n]
    lam_bonded = sol[n + 1 + len(rows_t) :]
    depths, lams = [], []
    for eps in (1e-2, 1e-3, 1e-4):
        res = run_indent(cfg.replace({"contact.mu": 5.0, "contact.eps": eps}))
        depths.append(res.summary_table["depth_mm"].iloc[-1])
        lams.append(res.snapshots[-1].contact.lam_n)
        assert res.summary_table["n_slip"].iloc[-1] == 0
    errs = [abs(d / delta_bonded - 1.0) for d in depths]
    # the micro-slip compliance eps / (mu lambda_n) vanishes linearly with eps
    assert errs[1] < 0.2 * errs[0] and errs[2] < 0.2 * errs[1], f"not approaching the bonded depth: {errs}"
    assert errs[2] < 1e-6, f"eps = 1e-4, mu = 5: depth {depths[2]} vs bonded {delta_bonded} ({errs[2]:.2e})"
    lerr = np.abs(lams[2] - lam_bonded).max() / np.abs(lam_bonded).max()
    assert lerr < 1e-5, f"eps = 1e-4: normal forces differ from the bonded ones by {lerr:.2e}"


def test_thin_layer_on_a_rigid_base_is_in_uniaxial_strain_under_the_centre():
    """h << a, substrate ~rigid: at x = 0 the layer is in uniaxial strain, p = M delta / h with the
    constrained modulus M = E (1 - nu) / ((1 + nu)(1 - 2 nu)) (thin-layer limit,
    contactlab.theory.constrained_modulus)."""
    from contactlab.theory import constrained_modulus

    E, nu, h = 7212.0, 0.3, 10.0
    res = run_indent(elastic(**{"geometry.layer_thickness": h, "substrate.C_inf": 1e8, "layer.E": E, "layer.nu": nu}))
    x, p = pressure(res)
    delta = res.summary_table["depth_mm"].iloc[0]
    ratio = p[0] * h / (constrained_modulus(E, nu) * delta)
    assert abs(ratio - 1.0) < 0.01, f"p(0) h / (M delta) = {ratio:.4f}"


def test_bbar_removes_volumetric_locking():
    """Near incompressibility the full 2 x 2 Gauss Q4 locks; B-bar converges as nu -> 0.5 and
    agrees with full integration at the seed's nu = 0.33."""

    def depth(nu, integ):
        return run_indent(elastic(**{"substrate.nu": nu, "mesh.integration": integ})).summary_table["depth_mm"].iloc[0]

    assert abs(depth(0.4999, "bbar") / depth(0.499, "bbar") - 1.0) < 0.01
    assert depth(0.4999, "full") / depth(0.499, "full") < 0.8, "full integration should show locking"
    assert abs(depth(0.33, "bbar") / depth(0.33, "full") - 1.0) < 0.005
