"""The condensed contact procedure on problems with closed-form answers (independent springs)."""

from __future__ import annotations

import numpy as np
import pytest

from fem_indent.contact import OPEN, SLIP, STICK, CondensedContact, ContactNotSettled, friction_force, indenter_profile


def test_friction_law_and_profiles():
    u = np.array([-2.0, -0.5, 0.0, 0.25, 1.0, 3.0])
    lam = np.full(6, 10.0)
    f = friction_force(u, lam, 0.3, 1.0)
    assert np.allclose(f, [3.0, 1.5, 0.0, -0.75, -3.0, -3.0])  # opposes u_t, saturates at mu lam_n
    x = np.array([0.0, 100.0, 200.0, 250.0])
    assert np.array_equal(indenter_profile(x, "flat", 200.0, 0.0), [0.0, 0.0, 0.0, np.inf])
    phi = indenter_profile(x, "cylinder", 0.0, 300.0)
    assert np.allclose(phi[:3], 300.0 - np.sqrt(300.0**2 - x[:3] ** 2))


def winkler(N=40, g=1e-3, R=500.0, h=2.0):
    x = h * np.arange(N)
    phi = indenter_profile(x, "cylinder", 0.0, R)
    return x, phi, g * np.eye(2 * N)


def test_contact_grows_event_by_event_to_the_winkler_solution():
    x, phi, G = winkler()
    g = G[0, 0]
    P = 3000.0
    cc = CondensedContact(phi, np.zeros(phi.size, bool), 0.0, 0.75, P, 1000)
    st = cc.step(G, cc.initial_state(), np.zeros(2 * phi.size), 0.0, P)
    # closed form: lam_i = (delta - phi_i)/g on phi_i < delta, sum = P
    ps = np.sort(phi)
    for k in range(1, ps.size + 1):
        delta = (g * P + ps[:k].sum()) / k
        if k == ps.size or delta <= ps[k]:
            break
    lam = np.where(phi < delta, (delta - phi) / g, 0.0)
    assert abs(st.delta / delta - 1.0) < 1e-12
    assert np.abs(st.lam_n - lam).max() < 1e-9 * P
    n_closed = int(np.sum(st.status != OPEN))
    assert n_closed == int(np.sum(phi < delta))
    assert st.events == n_closed - 1  # node 0 touches at the start; one event per new contact
    assert [e[1] for e in st.event_log] == ["contact"] * (n_closed - 1)
    assert abs(st.lam_n.sum() / P - 1.0) < 1e-12


def test_micro_and_macro_slip_of_independent_springs():
    N, g, P, mu, eps = 5, 1e-3, 500.0, 0.3, 0.75
    phi = np.zeros(N)
    G = g * np.eye(2 * N)
    cc = CondensedContact(phi, np.zeros(N, bool), mu, eps, P, 100)
    st = cc.step(G, cc.initial_state(), np.zeros(2 * N), 0.0, P)
    assert np.allclose(st.lam_n, P / N) and np.allclose(st.lam_t, 0.0)
    a = np.array([0.0, 0.1, 0.5, 2.0, -3.0])
    drift = np.concatenate((a, np.zeros(N)))
    st2 = cc.step(G, st, drift, P, 0.0)
    ln = P / N
    k = mu * ln / eps
    stick = np.abs(a) < eps * (1 + k * g)
    lt = np.where(stick, -k * a / (1 + k * g), -mu * ln * np.sign(a))
    assert np.allclose(st2.lam_t, lt, rtol=1e-10, atol=1e-12)
    assert np.array_equal(st2.status, np.where(stick, STICK, SLIP))
    ut = st2.ux - st2.ref
    assert np.allclose(st2.lam_t, friction_force(ut, st2.lam_n, mu, eps), rtol=1e-10, atol=1e-12)
    assert st2.events == int(np.sum(~stick))
    # going back: the drift reverses, the slipping nodes return to micro-slip
    st3 = cc.step(G, st2, -drift, P, 0.0)
    assert np.all(st3.status == STICK) and np.allclose(st3.lam_t, 0.0, atol=1e-9)


def test_too_many_events_stop_the_step():
    x, phi, G = winkler()
    cc = CondensedContact(phi, np.zeros(phi.size, bool), 0.0, 0.75, 3000.0, 3)
    with pytest.raises(ContactNotSettled, match="more than 3 contact events"):
        cc.step(G, cc.initial_state(), np.zeros(2 * phi.size), 0.0, 3000.0)


def test_separation_when_a_node_is_pulled_away():
    """Flat punch on independent springs; a drift pulls two nodes down: they separate, lam_n >= 0."""
    N, g, P = 6, 1e-3, 600.0
    cc = CondensedContact(np.zeros(N), np.zeros(N, bool), 0.0, 0.75, P, 100)
    st = cc.step(g * np.eye(2 * N), cc.initial_state(), np.zeros(2 * N), 0.0, P)
    drift_y = np.array([0.0, 0.0, 0.0, 0.0, -0.05, -0.2])
    st2 = cc.step(g * np.eye(2 * N), st, np.concatenate((np.zeros(N), drift_y)), P, 0.0)
    # closed form: lam_i = (delta + uf_i)/g on the closed nodes, uf = -g P/N + drift, sum = P
    uf = -g * P / N + drift_y
    closed = np.ones(N, bool)
    for _ in range(N):
        delta = (g * P - uf[closed].sum()) / closed.sum()
        lam = np.where(closed, (delta + uf) / g, 0.0)
        if np.all(lam >= -1e-12):
            break
        closed &= lam > 0
    assert np.array_equal(st2.status != OPEN, closed)
    assert np.allclose(st2.lam_n, lam, rtol=1e-10, atol=1e-9)
    assert [e[1] for e in st2.event_log] == ["separation"] * int(np.sum(~closed))
    assert np.all(st2.lam_n >= 0.0) and abs(st2.lam_n.sum() / P - 1.0) < 1e-12
