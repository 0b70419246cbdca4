"""NVE energy and momentum conservation, Langevin equipartition, reproducibility."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import UNDAMPED, adhesion_model

from adhesion import kernels as K
from adhesion import lattice as L
from adhesion import simulate as S
from adhesion.config import schema
from adhesion.machine import SERIAL_BELOW
from adhesion.model import initial_state


def model(**kv):
    """An undamped lattice with the ball away, then ``kv``."""
    return adhesion_model(UNDAMPED, **kv)


def _smooth_field(m, amp, rng):
    """A smooth random displacement (a few long waves per component), zero on fixed nodes."""
    x, y, z = (a.ravel() for a in m.grid.rest_positions())
    u = np.zeros((3, m.grid.size))
    nx, ny = m.grid.nx, m.grid.ny
    for c in range(3):
        for _ in range(3):
            kx, ky = rng.integers(1, 3, size=2)
            ph = rng.uniform(0, 2 * np.pi)
            u[c] += amp * np.sin(2 * np.pi * kx * x / nx + ph) * np.cos(2 * np.pi * ky * y / ny)
    u[:, m.kind.ravel() <= 1] = 0.0
    return u


def _energies(m, st, springs, kf):
    """(discrete shadow energy, plain energy) of the leapfrog state.

    After a step the buffers hold u_{n+1} (cur) and u_n (the other) and v_{n+1/2}; the
    invariant of leapfrog for a harmonic system is KE(v_{n+1/2}) + u_n.K.u_{n+1}/2
    = KE + (PE(u_n) + PE(u_{n+1}))/2 - PE(u_{n+1} - u_n)/2, exact for linear springs.
    The plain energy uses the on-step velocity v_{n+1} = v_{n+1/2} + dt/2 f(u_{n+1}).
    """
    g = m.grid
    un, u1 = st.U[1 - st.cur], st.U[st.cur]
    v = st.V[st.cur]
    mob = m.kind.ravel() >= 2
    ke_half = 0.5 * float((v[:, mob] ** 2).sum())
    pe1 = L.flat_energy(g, u1, m.kind, springs, 1.0, 0.5, kf)
    pe0 = L.flat_energy(g, un, m.kind, springs, 1.0, 0.5, kf)
    d = u1 - un
    pe_d = L.flat_energy(g, d, m.kind, "componentwise" if springs == "componentwise" else springs, 1.0, 0.5, kf)
    if springs == "central":
        # quadratic form of the central lattice at rest (small d): K d . d / 2 from the forces
        f = L.flat_forces(g, d * 1e3, m.kind, springs, 1.0, 0.5, kf) / 1e3
        pe_d = -0.5 * float((f[:, mob] * d[:, mob]).sum())
    shadow = ke_half + 0.5 * (pe0 + pe1) - 0.5 * pe_d
    f1 = L.flat_forces(g, u1, m.kind, springs, 1.0, 0.5, kf)
    von = v + 0.5 * m.p[K.P_DT] * f1
    plain = 0.5 * float((von[:, mob] ** 2).sum()) + pe1
    return shadow, plain


@pytest.mark.parametrize(
    "springs,geometry",
    [("componentwise", "layer"), ("central", "layer"), ("central", "block"), ("componentwise", "block")],
)
def test_nve_energy_conserved_1e4_steps(springs, geometry):
    """The integrator's conserved energy (the leapfrog shadow energy) to 1e-6 over 1e4 steps at dt = 0.05.

    The energy with on-step velocities is not conserved by any explicit scheme: it fluctuates,
    bounded, at O((omega dt)^2); that bound is checked too.
    """
    kv = {
        "lattice.nx": 24,
        "lattice.ny": 24,
        "lattice.springs": springs,
        "lattice.geometry": geometry,
        "run.dt": 0.05,
        "lattice.sides": "open",
    }
    if geometry == "layer":
        kv["lattice.foundation"] = 0.05
    else:
        kv.update({"lattice.nz": 6, "lattice.nx": 16, "lattice.ny": 16})
    m = model(**kv)
    kf = m.p[K.P_KF]
    st = initial_state(m)
    rng = np.random.default_rng(3)
    amp = 1e-4 if springs == "central" else 0.1  # the central shadow energy is exact only as amp -> 0
    st.U[st.cur] = _smooth_field(m, amp, rng)
    st.U[1 - st.cur] = st.U[st.cur]
    ph = m.phases[0]
    sh, pl = [], []
    for _ in range(100):
        # the last step on its own: the other buffer then holds u_n (after two steps in one sweep,
        # the componentwise block's, it holds u_{n-1})
        S.advance(m, st, 99, ph, ball=False)
        S.advance(m, st, 1, ph, ball=False)
        a, b = _energies(m, st, springs, kf)
        sh.append(a)
        pl.append(b)
    sh, pl = np.array(sh), np.array(pl)
    rel = np.abs(sh / sh[0] - 1).max()
    assert rel < 1e-6, f"shadow energy drifts by {rel:.2e} over 1e4 steps"
    # the plain energy fluctuates at O((omega dt)^2) (bounded, velocity Verlet) without drift
    wmax = L.omega_max(geometry, springs, 1.0, 0.5, kf)
    fluct = np.abs(pl / pl[0] - 1).max()
    assert fluct < (wmax * 0.05) ** 2 / 4, fluct
    print(springs, geometry, "shadow", rel, "plain", fluct)


@pytest.mark.parametrize("springs", ["componentwise", "central"])
def test_momentum_conserved_in_a_free_lattice(springs):
    m = model(**{"lattice.nx": 20, "lattice.ny": 20, "lattice.springs": springs, "lattice.sides": "open"})
    st = initial_state(m)
    rng = np.random.default_rng(5)
    mob = m.kind.ravel() >= 2
    st.U[st.cur][:, mob] = 0.05 * rng.standard_normal((3, mob.sum()))
    st.V[st.cur][:, mob] = 0.05 * rng.standard_normal((3, mob.sum()))
    P0 = st.V[st.cur][:, mob].sum(axis=1)
    S.advance(m, st, 2000, m.phases[0], ball=False)
    P1 = st.V[st.cur][:, mob].sum(axis=1)
    assert np.abs(P1 - P0).max() < 1e-11, (P0, P1)
    assert np.abs(st.V[st.cur][:, mob]).max() > 1e-3  # it did move


def _exact_u2_componentwise(m, T):
    """<u^2> per node (one component) of a componentwise lattice from the inverse stiffness."""
    g = m.grid
    NZ, NY, NX = g.shape
    n = g.size
    rng_u = np.eye(n)
    kind = m.kind.ravel()
    mob = np.flatnonzero(kind >= 2)
    Kmat = np.zeros((mob.size, mob.size))
    for a, idx in enumerate(mob):
        e = np.zeros((3, n))
        e[0, idx] = 1.0
        f = L.flat_forces(g, e, m.kind, "componentwise", 1.0, 0.5, m.p[K.P_KF])
        Kmat[:, a] = -f[0, mob]
    del rng_u
    return T * np.diag(np.linalg.inv(Kmat)), mob


@pytest.mark.parametrize("which", ["all", "boundary"])
def test_langevin_equipartition(which):
    T = 0.2
    kv = {
        "lattice.nx": 12,
        "lattice.ny": 12,
        "lattice.springs": "componentwise",
        "lattice.foundation": 0.2,
        "lattice.temperature": T,
        "lattice.damping": 1.0,
        "lattice.thermostat": which,
        "run.dt": 0.1,
        "lattice.sides": "open",
    }
    if which == "boundary":
        kv["lattice.damp_interior"] = False
    m = model(**kv)
    st = initial_state(m)
    u2_exact, mob = _exact_u2_componentwise(m, T)
    kind = m.kind.ravel()
    therm = kind[mob] == 3
    ph = m.phases[0]
    S.advance(m, st, 4000, ph, ball=False)
    su2 = np.zeros((3, mob.size))
    sv2 = np.zeros((3, mob.size))
    ns = 0
    for _ in range(6000):
        S.advance(m, st, 5, ph, ball=False)
        u = st.U[st.cur][:, mob]
        v = st.V[st.cur][:, mob]
        su2 += u * u
        sv2 += v * v
        ns += 1
    u2 = su2 / ns
    v2 = sv2 / ns
    sel = therm if which == "boundary" else slice(None)
    ratio_u = u2[:, sel].mean() / u2_exact[sel].mean()
    ratio_v = v2[:, sel].mean() / T
    print(f"equipartition {which}: <u^2>/exact = {ratio_u:.4f}, <v^2>/(kT/m) = {ratio_v:.4f}")
    assert abs(ratio_u - 1) < 0.02, f"<u^2>/exact = {ratio_u:.4f} ({which})"
    assert abs(ratio_v - 1) < 0.02, f"<v^2>/(kT/m) = {ratio_v:.4f} ({which})"


def test_same_seed_same_threads_identical_series():
    """Same seed: the same series, on one thread (run.threads = 1) or all of them; another seed
    differs. 96 x 96 = 9216 nodes, above adhesion.machine.SERIAL_BELOW, so the parallel path runs."""
    over = [
        "lattice.nx=96",
        "lattice.ny=96",
        "ball.radius=10",
        "protocol.slide_distance=4",
        "protocol.hold_time=2",
        "protocol.approach_time=5",
        "lattice.temperature=0.01",
        "protocol.pull_off=false",
        "ball.detach_force=0.3",
        "ball.adhesion_energy=0.05",
        "run.snapshot_every=0",
    ]
    cfg = schema().load(None, over)
    assert 96 * 96 >= SERIAL_BELOW
    a = S.run(cfg)["rows"]
    b = S.run(cfg)["rows"]
    assert a == b
    c = S.run(cfg.replace({"run.threads": 1}))["rows"]
    assert a == c, "the series does not depend on the thread count"
    d = S.run(cfg.replace({"run.seed": 2}))["rows"]
    assert a != d
