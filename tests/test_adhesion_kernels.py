"""Each numba kernel of adhesion.kernels against a plain NumPy twin.

The package's face holds the entry points only; the building blocks are imported here from the
submodules that define them (the kernels' test surface, see adhesion/kernels/__init__.py).
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest
from conftest import adhesion_model

from adhesion import kernels as K
from adhesion import lattice as L
from adhesion import machine as M
from adhesion.ball import pair_force
from adhesion.kernels.ball import ball_node_force, holding_force
from adhesion.kernels.halo import _mirror_halo, _periodic_halo
from adhesion.kernels.noise import gauss
from adhesion.kernels.params import I_MIRROR, P_C1, P_C1I, P_C2, P_MASS
from adhesion.model import initial_state
from adhesion.simulate import advance


def model(**kv):
    """A small layer (9 x 8) with the ball away, then ``kv``."""
    return adhesion_model({"lattice.nx": 9, "lattice.ny": 8}, **kv)


# ----------------------------------------------------------------------------- NumPy twins
def np_forces(u, kind, geometry, springs, k1, k2, kf):
    """Spring + foundation forces by shifted copies of the padded arrays (no loops over nodes)."""
    shape = kind.shape
    u = u.reshape(3, *shape)
    w = (kind > 0).astype(float)
    f = np.zeros_like(u)
    rest, nearest = L.stencil(geometry)
    if geometry == "layer":
        core = (slice(None), slice(None), slice(1, -1), slice(1, -1))
    else:
        core = (slice(None), slice(1, -1), slice(1, -1), slice(1, -1))
    uc = u[core]
    for e, near in zip(rest.astype(int), nearest, strict=True):
        di, dj, dk = e
        if geometry == "layer":
            sl = (slice(None), slice(None), slice(1 + dj, shape[1] - 1 + dj), slice(1 + di, shape[2] - 1 + di))
        else:
            sl = (
                slice(None),
                slice(1 + dk, shape[0] - 1 + dk),
                slice(1 + dj, shape[1] - 1 + dj),
                slice(1 + di, shape[2] - 1 + di),
            )
        un = u[sl]
        wn = w[sl[1:]]
        k = (k1 if near else k2) * wn
        if springs == "central":
            d = np.array(e, float).reshape(3, 1, 1, 1) + (un - uc)
            r = np.sqrt((d**2).sum(axis=0))
            f[core] += k * (r - np.linalg.norm(e)) / r * d
        else:
            f[core] += k * (un - uc)
    if geometry == "layer":
        f[core] -= kf * uc
    return f.reshape(3, -1)


def np_mix(z):
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return z ^ (z >> np.uint64(31))


def np_gauss(seed, counter):
    with np.errstate(over="ignore"):
        c = np.asarray(counter, dtype=np.uint64)
        base = np_mix(np.uint64(seed) * np.uint64(0x9E3779B97F4A7C15) + c * np.uint64(2))
        h1 = np_mix(base ^ np.uint64(0x632BE59BD9B4E019))
        h2 = np_mix(base + np.uint64(0x9E3779B97F4A7C15))
    u1 = ((h1 >> np.uint64(11)).astype(float) + 1.0) / 2.0**53
    u2 = (h2 >> np.uint64(11)).astype(float) / 2.0**53
    return np.sqrt(-2 * np.log(u1)) * np.cos(2 * np.pi * u2)


def np_step(m, u, v, step, seed):
    """One BAOAB step (one force evaluation form) of the lattice alone."""
    p = m.p
    kind = m.kind
    f = np_forces(u, kind, m.grid.geometry, m.cfg.lattice.springs, p[K.P_K1], p[K.P_K2], p[K.P_KF])
    mob = kind.ravel() >= 2
    mob &= kind.ravel() != 4
    dt = p[K.P_DT]
    a = v + dt / p[P_MASS] * f
    n = np.arange(u.shape[1])
    cnt = (step * u.shape[1] + n) * 3
    xi = np.stack([np_gauss(seed, cnt + c) for c in range(3)])
    therm = kind.ravel() == 3
    b = np.where(therm, p[P_C1] * a + p[P_C2] * xi, p[P_C1I] * a)
    un = u + 0.5 * dt * (a + b)
    return np.where(mob, un, u), np.where(mob, b, v)


# ----------------------------------------------------------------------------- tests
def test_the_package_face_is_what_the_drivers_use():
    """adhesion.kernels exports no private name, and exactly the names the lattice's modules
    outside the package reach as ``K.name``."""
    used = set()
    for path in Path(K.__file__).parent.parent.glob("*.py"):
        used |= set(re.findall(r"\bK\.([A-Za-z_][A-Za-z_0-9]*)", path.read_text()))
    assert not [n for n in K.__all__ if n.startswith("_")]
    assert set(K.__all__) == used
    assert all(hasattr(K, n) for n in K.__all__)


@pytest.mark.parametrize("geometry", ["layer", "block"])
@pytest.mark.parametrize("springs", ["componentwise", "central"])
@pytest.mark.parametrize("sides", ["open", "fixed", "periodic"])
def test_forces_kernel_matches_numpy(geometry, springs, sides):
    m = model(**{"lattice.geometry": geometry, "lattice.springs": springs, "lattice.sides": sides, "lattice.nz": 4})
    rng = np.random.default_rng(0)
    u = 0.1 * rng.standard_normal((3, m.grid.size))
    u[:, m.kind.ravel() <= 1] = 0.0
    NZ, NY, NX = m.grid.shape
    if sides == "periodic":
        _periodic_halo(u[0], u[1], u[2], NX, NY, NZ)
    f = L.flat_forces(m.grid, u, m.kind, springs, 1.0, 0.5, m.p[K.P_KF])
    g = np_forces(u, m.kind, geometry, springs, 1.0, 0.5, m.p[K.P_KF])
    mob = m.kind.ravel() >= 2
    mob &= m.kind.ravel() != 4
    assert np.abs(f[:, mob] - g[:, mob]).max() < 1e-13


def test_gauss_matches_numpy_twin_and_is_standard_normal():
    from numba import njit

    @njit
    def many(seed, n):
        out = np.empty(n)
        for i in range(n):
            out[i] = gauss(seed, i)
        return out

    x = many(7, 200000)
    assert np.abs(x - np_gauss(7, np.arange(200000))).max() < 1e-12  # the same hash; libm may differ in the last bit
    assert abs(x.mean()) < 0.01 and abs(x.var() - 1) < 0.01


@pytest.mark.parametrize("springs", ["componentwise", "central"])
@pytest.mark.parametrize(
    ("geometry", "sides", "ny"),
    [
        ("layer", "fixed", 8),
        ("block", "open", 8),
        ("block", "periodic", 8),
        ("block", "open", 37),
        ("block", "periodic", 37),
    ],
)
def test_one_langevin_step_matches_numpy(springs, geometry, sides, ny):
    """The run kernel (the block's weight-free componentwise and once-per-spring central forms
    included) against the NumPy twin of the spring sum. ny = 37 gives the central block three
    bands of rows (K.CENTRAL_BAND_ROWS = 16), so the tension tiles meet at band borders."""
    m = model(
        **{
            "lattice.ny": ny,
            "lattice.geometry": geometry,
            "lattice.nz": 5,
            "lattice.springs": springs,
            "lattice.temperature": 0.3,
            "lattice.thermostat": "boundary",
            "lattice.sides": sides,
            "lattice.damp_interior": False,
        }
    )
    if geometry == "block" and springs == "central":
        # 35 mobile rows in bands of 16: two full bands and one of 3, whose tiles meet at two borders
        assert m.tension.shape[:2] == ({8: 1, 37: 3}[ny], 2)
    st = initial_state(m)
    rng = np.random.default_rng(1)
    mob = (m.kind.ravel() == L.KIND_MOBILE) | (m.kind.ravel() == L.KIND_THERMO)
    st.U[st.cur][:, mob] = 0.1 * rng.standard_normal((3, mob.sum()))
    st.V[st.cur][:, mob] = 0.1 * rng.standard_normal((3, mob.sum()))
    if sides == "periodic":
        _periodic_halo(*st.U[st.cur], *m.grid.shape[::-1])
    st.step = 17
    u0, v0 = st.U[st.cur].copy(), st.V[st.cur].copy()
    advance(m, st, 1, m.phases[0], ball=False)
    u1, v1 = np_step(m, u0, v0, 17, m.cfg.run.seed)
    assert np.abs(st.U[st.cur][:, mob] - u1[:, mob]).max() < 1e-13
    assert np.abs(st.V[st.cur][:, mob] - v1[:, mob]).max() < 1e-13
    assert not st.U[st.cur][:, m.kind.ravel() == L.KIND_ABSENT].any()  # the halo stays at rest


def test_potential_energy_matches_numpy():
    m = model(**{"lattice.springs": "central", "lattice.sides": "fixed"})
    rng = np.random.default_rng(2)
    u = 0.05 * rng.standard_normal((3, m.grid.size))
    u[:, m.kind.ravel() <= 1] = 0.0
    e = L.flat_energy(m.grid, u, m.kind, "central", 1.0, 0.5, 0.05)
    # twin: sum over directed bonds, half each (fixed neighbours fully), plus foundation
    shape = m.kind.shape
    uu = u.reshape(3, *shape)
    rest, nearest = L.stencil("layer")
    tot = 0.5 * 0.05 * (uu[:, 0, 1:-1, 1:-1] ** 2).sum()
    for e_, near in zip(rest.astype(int), nearest, strict=True):
        di, dj, _ = e_
        un = uu[:, 0, 1 + dj : shape[1] - 1 + dj, 1 + di : shape[2] - 1 + di]
        kn = m.kind[0, 1 + dj : shape[1] - 1 + dj, 1 + di : shape[2] - 1 + di]
        d = np.array(e_, float).reshape(3, 1, 1) + un - uu[:, 0, 1:-1, 1:-1]
        ext = np.sqrt((d**2).sum(axis=0)) - np.linalg.norm(e_)
        wgt = np.where(kn == 1, 1.0, np.where(kn == 0, 0.0, 0.5))
        tot += (wgt * 0.5 * (1.0 if near else 0.5) * ext**2).sum()
    assert abs(e - tot) < 1e-13 * max(1, abs(tot))


def test_ball_node_force_matches_pair_force():
    from numba import njit

    @njit
    def f(h, R):
        return ball_node_force(0.0, 0.0, -(R + h), R, 1.0, 0.1, 0.5, 0.3, 10.0)

    for h in np.linspace(-0.2, 2.0, 23):
        fx, fy, fz = f(h, 80.0)
        ref = pair_force(h, 1.0, 0.1, 0.5, 0.3)
        assert fx == 0 and fy == 0
        assert math.isclose(-fz, ref, rel_tol=1e-12, abs_tol=1e-15), (h, fz, ref)


@pytest.mark.parametrize("springs", ["componentwise", "central"])
@pytest.mark.parametrize("geometry", ["layer", "block"])
def test_holding_force_is_the_pull_off_and_tangential_part_of_the_node_force(geometry, springs):
    """ball.release = 'force': the force the ball must exert to hold a node, from the NumPy twin."""
    m = model(**{"lattice.geometry": geometry, "lattice.springs": springs, "lattice.nz": 3})
    rng = np.random.default_rng(1)
    u = 0.2 * rng.standard_normal((3, m.grid.size))
    u[:, m.kind.ravel() <= 1] = 0.0
    f = np_forces(u, m.kind, geometry, springs, 1.0, 0.5, m.p[K.P_KF])
    NZ, NY, NX = m.grid.shape
    ksurf = NZ - 2 if geometry == "block" else 0
    w = (m.kind > 0).astype(float).ravel()
    central, block = springs == "central", geometry == "block"
    for n in ((ksurf * NY + 3) * NX + 4, (ksurf * NY + 1) * NX + 1, (ksurf * NY + NY - 2) * NX + NX - 2):
        for normal in rng.standard_normal((4, 3)):
            e = normal / np.linalg.norm(normal)
            fn = float(f[:, n] @ e)
            ft = f[:, n] - fn * e
            want = math.hypot(np.linalg.norm(ft), max(fn, 0.0))
            got = holding_force(
                u[0], u[1], u[2], w, n, *(3.0 * normal), (1, NX, NX * NY), 1.0, 0.5, m.p[K.P_KF], central, block
            )
            assert math.isclose(got, want, rel_tol=1e-12, abs_tol=1e-14), (n, got, want)


def test_surface_max_and_contact_kernels_match_numpy():
    m = model(**{"lattice.nx": 30, "lattice.ny": 30, "ball.radius": 5.0})
    NZ, NY, NX = m.grid.shape
    rng = np.random.default_rng(4)
    u = 0.2 * rng.standard_normal((3, m.grid.size))
    assert K.surface_max_uz(u[2], NX, NY, 0) == u[2].reshape(NY, NX)[1:-1, 1:-1].max()
    glue = np.zeros(NY * NX, dtype=np.int8)
    glue[5 * NX + 7] = 1
    X, Y, Z = 14.5, 14.5, 5.1
    fmap = np.zeros((3, NY * NX))
    nc, ng = K.ball_contact(
        u[0], u[1], u[2], glue, NX, NY, 0, X, Y, Z, 5.0, 1.0, 0.1, 0.5, 0.3, 3.0, 0.5, 1, NX - 1, 1, NY - 1, fmap
    )
    x, y, z = (a.ravel() for a in m.grid.rest_positions())
    rx, ry, rz = x + u[0] - X, y + u[1] - Y, z + u[2] - Z
    h = np.sqrt(rx**2 + ry**2 + rz**2) - 5.0
    inner = np.zeros((NY, NX), bool)
    inner[1:-1, 1:-1] = True
    inner = inner.ravel()
    assert ng == 1
    assert nc == int(((h < 0.5) & inner & (glue == 0)).sum()) + 1
    fr = np.where(h <= 3.0, pair_force(h, 1.0, 0.1, 0.5, 0.3), 0.0)
    ref_z = -fr * rz / (h + 5.0)
    sel = inner & (glue == 0)
    assert np.abs(fmap[2][sel] - ref_z[sel]).max() < 1e-12


# ----------------------------------------------------------------------------- two-step sweep
def pair_model(sides="open", symmetry="none", nz=12, **kv):
    """A componentwise block with sources on its boundary; nz = 12 > K.PAIR_SLOTS - 1 makes each
    band's window of the middle step wrap once."""
    return model(
        **{
            "lattice.geometry": "block",
            "lattice.springs": "componentwise",
            "lattice.nx": 9,
            "lattice.ny": 10,
            "lattice.nz": nz,
            "lattice.sides": sides,
            "lattice.symmetry": symmetry,
            "lattice.thermostat": "boundary",
            "lattice.temperature": 0.3,
            "lattice.damp_interior": False,
        }
        | kv
    )


def with_bands(m, rows):
    """Give the two-step sweep bands of ``rows`` rows (the last one shorter where they do not divide)."""
    _, NY, NX = m.grid.shape
    m.ring = np.zeros((-(-(NY - 2) // rows), 6, K.PAIR_SLOTS * (rows + 2) * NX))
    m.ip[K.I_PAIRS] = 1  # a lattice this small fits in the cache, where build_model leaves them off
    return m


def excited(m, amplitude=0.1):
    st = initial_state(m)
    rng = np.random.default_rng(3)
    mob = (m.kind.ravel() == L.KIND_MOBILE) | (m.kind.ravel() == L.KIND_THERMO)
    st.U[st.cur][:, mob] = amplitude * rng.standard_normal((3, mob.sum()))
    st.V[st.cur][:, mob] = amplitude * rng.standard_normal((3, mob.sum()))
    NX, NY, NZ = m.grid.shape[::-1]
    if m.cfg.lattice.sides == "periodic":
        _periodic_halo(*st.U[st.cur], NX, NY, NZ)
    mx, my = m.ip[I_MIRROR] & 1, m.ip[I_MIRROR] & 2
    if mx or my:
        _mirror_halo(*st.U[st.cur], NX, NY, NZ, bool(mx), bool(my))
    st.step = 17
    return st


def test_componentwise_block_steps_in_pairs_and_matches_numpy_over_two_steps():
    """Two steps of the two-step sweep (A -> ring -> B, three bands) against two steps of the NumPy twin."""
    m = with_bands(pair_model(sides="periodic"), 3)
    assert m.ring.shape[2] > 1 and m.ip[K.I_PAIRS] == 1
    st = excited(m)
    u, v = st.U[st.cur].copy(), st.V[st.cur].copy()
    for step in (17, 18):
        u, v = np_step(m, u, v, step, m.cfg.run.seed)
        _periodic_halo(*u, *m.grid.shape[::-1])
    done, bad = advance(m, st, 2, m.phases[0], ball=False)
    assert (done, bad) == (2, -1)
    mob = m.kind.ravel() >= L.KIND_MOBILE
    assert np.abs(st.U[st.cur][:, mob] - u[:, mob]).max() < 1e-13
    assert np.abs(st.V[st.cur][:, mob] - v[:, mob]).max() < 1e-13


@pytest.mark.parametrize(
    "sides, symmetry, rows",
    [
        ("open", "none", 3),
        ("fixed", "none", 8),
        ("periodic", "none", 3),
        ("periodic", "none", 8),
        ("open", "y", 4),
        ("fixed", "xy", 3),
    ],
)
def test_two_step_sweep_is_bit_for_bit_the_one_step_sweep(sides, symmetry, rows):
    """Seven steps (three pairs and a single one) in bands of 3, 4 or 8 rows against seven single
    sweeps: the same numbers, bit for bit, for every kind of side and mirror plane."""
    runs = []
    for pairs in (1, 0):
        m = with_bands(pair_model(sides, symmetry), rows)
        m.ip[K.I_PAIRS] = pairs
        st = excited(m)
        done, bad = advance(m, st, 7, m.phases[0], ball=False)
        runs.append((done, bad, *st.present(), st.ball.copy(), st.fball.copy()))
    (d1, b1, u1, v1, ball1, f1), (d0, b0, u0, v0, ball0, f0) = runs
    assert (d1, b1) == (d0, b0) == (7, -1)
    assert np.array_equal(u1, u0)
    assert np.array_equal(v1, v0)
    assert np.array_equal(ball1, ball0) and np.array_equal(f1, f0)


_CACHED_PAIRS_VS_SINGLES = """
import sys
import numpy as np
sys.path.insert(0, sys.argv[1])
from test_adhesion_kernels import K, advance, excited, pair_model, with_bands
runs = []
for pairs in (1, 0):
    m = with_bands(pair_model("periodic", "none"), 3)
    m.ip[K.I_PAIRS] = pairs
    st = excited(m)
    advance(m, st, 7, m.phases[0], ball=False)
    runs.append(st.present())
print(int(np.array_equal(runs[0][0], runs[1][0]) and np.array_equal(runs[0][1], runs[1][1])))
"""


def test_two_step_sweep_is_bit_for_bit_the_one_step_sweep_from_the_on_disk_cache():
    """The same comparison in a fresh process, which loads the kernels compiled above from numba's
    cache. Compiled once more, code can come out with other roundings (with reassoc the cross sums
    of _row_w_block_at were reassociated differently in the cached run_chunk: 220 of 5544 values
    differed at 6e-17), and the comparison within one process does not see that."""
    import subprocess
    import sys
    from pathlib import Path

    out = subprocess.run(
        [sys.executable, "-c", _CACHED_PAIRS_VS_SINGLES, str(Path(__file__).parent)],
        capture_output=True,
        text=True,
        check=True,
    )
    assert out.stdout.strip().splitlines()[-1] == "1", out.stderr[-2000:]


@pytest.mark.parametrize("dt, first_of_pair", [(1.3, False), (1.4, True), (1.8, True)])
def test_a_pair_that_blows_up_stops_where_single_steps_stop(dt, first_of_pair):
    """Above the stability limit the state grows to overflow; the failed pair is redone one step
    at a time from its untouched start, so the run stops at the same step, names the same node
    and keeps the same last good state as single steps. The three dt make it fail in the first
    and in the second step of a pair (pairs start at even steps of the chunk)."""
    runs = []
    for pairs in (1, 0):
        m = with_bands(pair_model(nz=6), 4)
        m.p[K.P_DT] = dt  # past the check build_model makes: this test wants the blow-up
        m.ip[K.I_PAIRS] = pairs
        st = excited(m, 1e-3)
        done, bad = advance(m, st, 4000, m.phases[0], ball=False)
        runs.append((done, bad, *st.present()))
    (d1, b1, u1, v1), (d0, b0, u0, v0) = runs
    assert 0 < d0 < 4000 and b0 >= 0
    assert (d0 % 2 == 0) == first_of_pair
    assert (d1, b1) == (d0, b0)
    assert np.array_equal(u1, u0) and np.array_equal(v1, v0)
    assert np.isfinite(u1).all() and np.isfinite(v1).all()


def test_pairs_are_chosen_for_a_block_well_over_the_last_level_cache(monkeypatch):
    """Two steps a sweep pay where the state streams from memory (13 words a node against
    M.PAIRS_ABOVE_CACHE times the cache), and are kept where the cache size cannot be read."""
    small, mid, large = L.Grid("block", 64, 64, 16), L.Grid("block", 128, 128, 32), L.Grid("block", 192, 192, 48)
    monkeypatch.setattr(M, "last_level_cache_bytes", lambda: 32 << 20)
    assert M.PAIRS_ABOVE_CACHE == 2.0
    assert not M.pairs_pay(small, np.float64)
    assert not M.pairs_pay(mid, np.float64)  # 57 MiB: 1.8 times the cache
    assert M.pairs_pay(large, np.float64) and M.pairs_pay(large, np.float32)  # 187 MiB, 93 MiB
    monkeypatch.setattr(M, "last_level_cache_bytes", lambda: None)
    assert M.pairs_pay(small, np.float64)
