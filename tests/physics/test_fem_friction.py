"""Friction, equilibrium and the contact procedure.

References: an independent saddle-point solve (global K with Lagrange multipliers, scipy spsolve)
for the frictionless punch; the local-nonlinear law (seed eqs. 4-5) node by node; Coulomb's cone
for eps = 0; plane-strain Hertz for a cylinder (b = sqrt(4 P R / (pi E*)), p0 = 2 P / (pi b)).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from fem_indent import default_config, run_indent
from fem_indent.assembly import internal_force
from fem_indent.contact import OPEN, SLIP, STICK, friction_force
from fem_indent.solver import IndentModel

F = 10500.0


def saddle_point_frictionless(cfg):
    """Frictionless flat punch at t = 0 by one global solve: returns (delta, lam_n per contact node)."""
    model = IndentModel(cfg)
    K = (model.K_layer + model.visco.effective_modulus(0.0) * model.K_sub).tocsr()
    n = model.free.size
    N = model.N
    rows = model.cpos[N:]
    C = sp.csr_matrix(
        (np.ones(2 * N), (np.r_[np.arange(N), np.arange(N)], np.r_[rows, np.full(N, n)])), shape=(N, n + 1)
    )
    Kd = sp.bmat([[K, None], [None, sp.csr_matrix((1, 1))]])
    A = sp.bmat([[Kd, C.T], [C, None]]).tocsc()
    rhs = np.zeros(A.shape[0])
    rhs[n] = model.load_model
    lu = spla.splu(A)
    sol = lu.solve(rhs)
    for _ in range(2):  # iterative refinement: the reference itself to round-off
        sol += lu.solve(rhs - A @ sol)
    return sol[n], sol[n + 1 :]


def test_mu_zero_reproduces_the_frictionless_solution_to_round_off():
    cfg = default_config().replace({"contact.mu": 0.0, "time.end": 0.0, "time.output_times": [0.0]})
    res = run_indent(cfg)
    delta, lam = saddle_point_frictionless(cfg)
    st = res.snapshots[0].contact
    assert abs(st.delta / delta - 1.0) < 1e-10, f"delta {st.delta!r} vs {delta!r}"
    err = np.abs(st.lam_n - lam).max() / np.abs(lam).max()
    assert err < 1e-10, f"multipliers differ by {err:.2e} (relative)"
    assert np.all(st.lam_t == 0.0)


def test_equilibrium_multipliers_carry_the_load_and_nodes_balance():
    res = run_indent(default_config())
    model = res.model
    for snap in res.snapshots:
        total = 2.0 * snap.contact.lam_n.sum()  # half model
        assert abs(total / F - 1.0) < 1e-10, f"t = {snap.time}: sum of multipliers {total!r} vs load {F}"
        f_int = internal_force(model.gd, snap.stress, model.n_dof)
        f_c = np.zeros(model.n_dof)
        f_c[model.cdofs] = snap.contact.forces()
        resid = (f_int - f_c)[model.free]
        assert np.abs(resid).max() < 1e-8 * F, f"t = {snap.time}: nodal residual {np.abs(resid).max():.2e} N/mm"


def test_seed_case_stays_in_micro_slip_and_obeys_the_law_node_by_node():
    cfg = default_config()
    res = run_indent(cfg)
    eps, mu = cfg.contact.eps, cfg.contact.mu
    for snap in res.snapshots:
        st = snap.contact
        closed = st.status != OPEN
        assert np.all(closed), "the flat punch face stays in full contact"
        ut = st.ux - st.ref
        assert np.all(np.abs(ut) < eps), f"t = {snap.time}: max |u_t| = {np.abs(ut).max():.4f} >= eps"
        assert np.all(st.status == STICK), "a node left the micro-slip branch"
        law = friction_force(ut, st.lam_n, mu, eps)
        law[model_fixed(res)] = 0.0
        err = np.abs(st.lam_t - law).max() / np.abs(law).max()
        assert err < 1e-10, f"t = {snap.time}: tangential forces differ from the law by {err:.2e}"
    row = res.summary_table.iloc[-1]
    assert row["n_slip"] == 0 and row["u_t_max_mm"] < eps


def model_fixed(res):
    return res.model.fixed[2 * res.model.cnodes]


def test_coulomb_eps_zero_respects_the_cone_and_slips_at_the_edge():
    cfg = default_config().replace(
        {"contact.eps": 0.0, "contact.mu": 0.3, "time.end": 10.0, "time.dt": 1.0, "time.output_times": [0.0, 10.0]}
    )
    res = run_indent(cfg)
    for snap in res.snapshots:
        st = snap.contact
        closed = st.status != OPEN
        cone = 0.3 * st.lam_n[closed]
        lt = np.abs(st.lam_t[closed])
        assert np.all(lt <= cone * (1 + 1e-9) + 1e-9 * F), "tangential force outside the Coulomb cone"
        slip = st.status[closed] == SLIP
        assert slip.any() and (~slip).any(), "expected slip near the edge and stick at the centre"
        assert np.allclose(lt[slip], cone[slip], rtol=1e-9), "slip nodes must sit on the cone"
        xs = res.model.cx[closed]
        assert xs[slip].min() > xs[~slip].max() - 1e-9, "slip zone must be at the edge"
    assert res.events > 0


def test_cylinder_contact_grows_by_events_to_the_hertz_width():
    R, P, E, nu = 2000.0, 1000.0, 2404.0, 0.33
    cfg = default_config().replace(
        {
            "geometry.indenter": "cylinder",
            "geometry.indenter_radius": R,
            "geometry.half_width": 4000.0,
            "geometry.depth": 4000.0,
            "geometry.layer_thickness": 0.0,
            "substrate.C_inf": E,
            "substrate.prony": [],
            "contact.mu": 0.0,
            "load.force": P,
            "time.end": 0.0,
            "time.output_times": [0.0],
        }
    )
    res = run_indent(cfg)
    b = np.sqrt(4.0 * P * R / (np.pi * E / (1.0 - nu**2)))
    row = res.summary_table.iloc[0]
    x = res.model.cx
    h_el = np.diff(x).max()
    assert abs(row["contact_width_mm"] / 2.0 - b) <= 1.5 * h_el, (
        f"contact half-width {row['contact_width_mm'] / 2} vs {b}"
    )
    assert res.events >= np.sum(res.snapshots[0].contact.status != OPEN) - 1
    p0 = 2.0 * P / (np.pi * b)
    s = res.surface
    assert abs(s["sigma_n_MPa"].iloc[0] / p0 - 1.0) < 0.03, f"p(0) = {s['sigma_n_MPa'].iloc[0]:.3f} vs Hertz {p0:.3f}"
    assert abs(res.summary_table["contact_force"].iloc[0] / P - 1.0) < 1e-10


def test_cylinder_creep_grows_the_contact_and_keeps_the_law():
    """Viscoelastic creep under a cylinder: contact events during the time steps, the micro-slip law
    and the load balance hold at every output time, and the contact only grows."""
    cfg = default_config().replace(
        {
            "geometry.indenter": "cylinder",
            "geometry.indenter_radius": 3000.0,
            "time.end": 30.0,
            "time.dt": 1.0,
            "time.output_times": [0.0, 10.0, 30.0],
        }
    )
    res = run_indent(cfg)
    widths = res.summary_table["contact_width_mm"].to_numpy()
    assert widths[2] > widths[0], f"contact should grow under creep: {widths}"
    assert np.all(np.diff(widths) >= 0.0)
    assert res.snapshots[2].events > res.snapshots[0].events, "contact events during the time steps"
    for snap in res.snapshots:
        st = snap.contact
        closed = st.status != OPEN
        assert abs(2.0 * st.lam_n.sum() / F - 1.0) < 1e-10
        assert np.all(st.lam_n >= -1e-9 * F) and np.all(st.lam_n[~closed] == 0.0)
        ut = np.where(closed, st.ux - st.ref, 0.0)
        law = np.where(closed, friction_force(ut, st.lam_n, 0.3, 0.75), 0.0)
        law[res.model.fixed[2 * res.model.cnodes]] = 0.0
        assert np.abs(st.lam_t - law).max() < 1e-9 * np.abs(law).max()
        gap = res.model.cphi - st.delta - st.uy
        assert np.all(gap[closed] > -1e-9) and np.all(gap[~closed] >= -1e-9), "penetration"
