"""Elastic waves along x: dispersion vs the kernels, the space-time spectrum, the waves of a slide.

References: the Bloch dynamical matrix of the stencil (adhesion.waves module doc), checked against
the compiled force kernel (flat_forces) on small periodic lattices and against the frequency of a
single plane-wave mode integrated by the kernels' own time loop. The waves of a slide: with the
default gluing the contact's waves are waves of local slip, not free waves (last tests; their
speed and direction in test_adhesion_contact_waves); the lattice's own waves are radiated with
sparse gluing and an undamped interior.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import adhesion_model

from adhesion import kernels as K
from adhesion import lattice as L
from adhesion import run_slide
from adhesion import simulate as S
from adhesion import waves as W
from adhesion.config import schema
from adhesion.kernels.halo import _periodic_halo
from adhesion.model import initial_state

#: a periodic strip of 4 rows, undamped, the ball (R = 1) away; the foundation stays the default
STRIP = {
    "ball.radius": 1.0,
    "lattice.damping": 0.0,
    "lattice.thermostat": "none",
    "lattice.sides": "periodic",
    "lattice.ny": 4,
}


def _model(**kv):
    return adhesion_model(STRIP, **kv)


# --------------------------------------------------------------------------- dispersion


@pytest.mark.parametrize("k2,kf", [(0.5, 0.05), (1.0, 0.0), (0.25, 0.3)])
def test_layer_closed_forms_equal_the_bloch_matrix(k2, kf):
    k = np.linspace(0, np.pi, 17)
    b = W.branches(k, "layer", "componentwise", 1.0, k2, kf)
    w = W.layer_componentwise_omega0(k, 1.0, k2, kf)
    assert np.allclose(b, w[:, None], rtol=1e-12, atol=1e-12), "three identical componentwise branches"
    c = W.branches(k, "layer", "central", 1.0, k2, kf)
    ref = np.sort(
        np.sqrt(np.stack([kf + (2 + 2 * k2) * (1 - np.cos(k)), kf + 2 * k2 * (1 - np.cos(k)), kf + 0 * k], 1)), axis=1
    )
    assert np.allclose(c, ref, rtol=1e-12, atol=1e-12)


def test_long_wave_speed_is_the_sound_speed():
    """omega0^2 = kf + c^2 k^2 + O(k^4): c from the elastic constants (lattice.analytic_constants)."""
    for geometry, springs in (("layer", "componentwise"), ("layer", "central")):
        c = W.sound_speeds(geometry, springs, 1.0, 0.5)
        k = 1e-3
        w = W.branches(k, geometry, springs, 1.0, 0.5, 0.0)[0]
        speeds = sorted(w[w > 1e-12] / k)
        assert abs(speeds[-1] / c["longitudinal"] - 1) < 1e-6
        assert abs(speeds[0] / c["transverse"] - 1) < 1e-6
    c = W.sound_speeds("block", "componentwise", 1.0, 0.5)
    assert abs(c["transverse"] - math.sqrt(3.0)) < 1e-12


@pytest.mark.parametrize(
    "geometry,springs,k2",
    [
        ("layer", "componentwise", 0.5),
        ("layer", "central", 0.5),
        ("block", "componentwise", 0.5),
        ("block", "central", 1.0),
    ],
)
def test_bloch_matrix_against_the_force_kernel(geometry, springs, k2):
    """Column (plane l, component c) of D(k): minus the kernel's force under u_lc = A cos(k x).

    f(x=0) = -A Re D and f(x=1) = -A (Re D cos k - Im D sin k) give the complex entries. Central
    springs are nonlinear: A = 1e-6 keeps the error at ~1e-6 relative."""
    nx, nz, kf = 12, 3, 0.05 if geometry == "layer" else 0.0
    m = _model(
        **{
            "lattice.geometry": geometry,
            "lattice.springs": springs,
            "lattice.nx": nx,
            "lattice.nz": nz,
            "lattice.k2": k2,
            "lattice.foundation": 0.05,
        }
    )
    NZ, NY, NX = m.grid.shape
    x, _, _ = m.grid.rest_positions()
    planes = [0] if geometry == "layer" else list(range(1, nz + 1))  # padded plane index of each mobile plane
    A = 1e-6
    for mk in range(1, nx // 2):
        q = 2 * np.pi * mk / nx
        D = W.bloch_matrix(q, geometry, springs, 1.0, k2, kf, nz)
        Dk = np.zeros_like(D)
        for lp, pk in enumerate(planes):
            for c in range(3):
                u = np.zeros((3, m.grid.size))
                sel = np.zeros(m.grid.shape, dtype=bool)
                sel[pk] = True
                u[c] = np.where(sel, A * np.cos(q * x), 0.0).ravel()
                _periodic_halo(u[0], u[1], u[2], NX, NY, NZ)
                f = L.flat_forces(m.grid, u, m.kind, springs, 1.0, k2, kf).reshape(3, NZ, NY, NX)
                for lq, qk in enumerate(planes):
                    f0 = f[:, qk, 2, 1] / A  # node at rest x = 0
                    f1 = f[:, qk, 2, 2] / A  # x = 1
                    re = -f0
                    im = (f1 + re * math.cos(q)) / math.sin(q)
                    Dk[3 * lq : 3 * lq + 3, 3 * lp + c] = re + 1j * im
        err = np.abs(Dk - D).max()
        assert err < 1e-5 * np.abs(D).max(), f"{geometry}/{springs} k = {q:.3f}: |D_kernel - D_bloch| = {err:.2e}"


@pytest.mark.parametrize("comp", [0, 2])
@pytest.mark.parametrize("gamma", [0.0, 0.3])
def test_plane_wave_frequency_from_the_time_loop(comp, gamma):
    """A single plane wave u_c = A cos(k x) of the damped layer, run by the kernels' time loop:
    the zeros of its amplitude are pi/omega apart. Reference: the BAOAB map of the mode
    (integrator_frequency); tolerance 1e-5 relative (zero spacing by linear interpolation over
    ~6 half periods; measured <= 1.5e-6). The continuous damped frequency sqrt(omega0^2 -
    (gamma/2)^2) differs by (omega dt)^2/24 (6.5e-4 at the k = 2.16 mode, measured 6.7e-4):
    tolerance 1.5e-3."""
    nx = 32
    m = _model(
        **{
            "lattice.nx": nx,
            "lattice.damping": gamma,
            "lattice.foundation": 0.05,
            "protocol.hold_time": 0.0,
        }
    )
    NZ, NY, NX = m.grid.shape
    x, _, _ = m.grid.rest_positions()
    dt = m.p[K.P_DT]
    ph = m.phases[0]
    mob = (m.kind.ravel() == L.KIND_MOBILE) | (m.kind.ravel() == L.KIND_THERMO)
    for mk in (2, 5, 11):
        q = 2 * np.pi * mk / nx
        st = initial_state(m)
        shape = np.cos(q * x).ravel()
        u = st.U[st.cur]
        u[comp] = 1e-3 * shape
        _periodic_halo(u[0], u[1], u[2], NX, NY, NZ)
        w0 = float(W.layer_componentwise_omega0(q, 1.0, 0.5, 0.05))
        nsteps = int(6.5 * math.pi / w0 / dt) + 2
        proj = [float(u[comp][mob] @ shape[mob])]
        for _ in range(nsteps):
            S.advance(m, st, 1, ph, ball=False)
            proj.append(float(st.U[st.cur][comp][mob] @ shape[mob]))
        a = np.array(proj)
        i = np.flatnonzero(np.sign(a[:-1]) != np.sign(a[1:]))
        zeros = (i + a[i] / (a[i] - a[i + 1])) * dt
        omega = math.pi / float(np.mean(np.diff(zeros)))
        ref = float(W.integrator_frequency(w0, gamma, 1.0, dt))
        assert abs(omega / ref - 1) < 1e-5, f"k = {q:.3f}: omega = {omega:.6f}, BAOAB {ref:.6f}"
        assert abs(omega / float(W.damped(w0, gamma)) - 1) < 1.5e-3


def test_damped_frequency_and_overdamping():
    w0 = np.array([0.1, 0.5, 2.0])
    w = W.damped(w0, 1.0)
    assert np.isnan(w[0]) and np.isnan(w[1]), "omega0 <= gamma/2m: overdamped, no oscillation"
    assert abs(w[2] - math.sqrt(4 - 0.25)) < 1e-12
    # the integrator's frequency tends to the continuous one as dt -> 0
    assert abs(W.integrator_frequency(2.0, 1.0, 1.0, 1e-4) / math.sqrt(3.75) - 1) < 1e-7
    assert np.isnan(W.integrator_frequency(0.1, 1.0, 1.0, 0.05))


# --------------------------------------------------------------------------- spectrum


@pytest.mark.parametrize("sign", [1, -1])
def test_space_time_spectrum_recovers_a_plane_wave(sign):
    """v = cos(k0 x - omega0 t), k0 and omega0 off the bins: the peak within one bin, at
    k omega > 0 for a wave running to +x (sign = +1), < 0 for one running to -x."""
    t = np.arange(400) * 0.5
    x = np.arange(96, dtype=float)
    k0, w0 = 0.93, sign * 1.37
    v = np.cos(k0 * x[None, :] - w0 * t[:, None]) + 0.3
    k, om, P = W.space_time_spectrum(t, x, v)
    dk, dw = k[1] - k[0], om[1] - om[0]
    assert abs(dk - 2 * np.pi / 96) < 1e-12 and abs(dw - 2 * np.pi / 200) < 1e-12
    i, j = np.unravel_index(np.argmax(P), P.shape)
    assert abs(abs(k[i]) - k0) <= dk and abs(abs(om[j]) - abs(w0)) <= dw
    assert np.sign(k[i] * om[j]) == sign
    # the mirror (-k, -omega) holds the same power, (k, -omega) none of it
    i2, j2 = np.argmin(np.abs(k + k[i])), np.argmin(np.abs(om + om[j]))
    assert math.isclose(P[i2, j2], P[i, j], rel_tol=1e-9)
    i3 = np.argmin(np.abs(k + k[i]))
    assert P[i3, j] < 1e-3 * P[i, j]
    # the mean is removed: nothing at omega = 0
    assert P[:, np.argmin(np.abs(om))].max() < 1e-3 * P[i, j]
    # the window: half the rows, half the frequency resolution
    k, om, P = W.space_time_spectrum(t, x, v, window=(0.0, 99.75))
    assert abs((om[1] - om[0]) - 2 * np.pi / 100) < 1e-12


def test_space_time_spectrum_rejects_bad_input():
    t = np.arange(10.0)
    x = np.arange(8.0)
    with pytest.raises(ValueError, match="shape"):
        W.space_time_spectrum(t, x, np.zeros((8, 10)))
    with pytest.raises(ValueError, match="uniform"):
        W.space_time_spectrum(np.r_[t[:5], t[5:] + 0.5], x, np.zeros((10, 8)))


# --------------------------------------------------------------------------- the pipeline


def test_free_lattice_ridge_lies_on_the_branch():
    """A periodic layer, displacement uniform in y (ky = 0) holding every k with equal amplitude
    (random phases), damping 0.05: the probe's spectrum ridge per k against omega0(k). The x Hann
    window mixes neighbouring k bins (weights 1/4), so equal amplitudes keep each bin's own mode
    on top. The free decay of a mode peaks at its damped
    frequency omega_d (0.03 % to 0.6 % below omega0 here) and the ridge is read to a bin
    (d omega = 0.0157): tolerance 1.5 bins + 1 % omega0 (measured max deviation 0.82 bin)."""
    nx = 64
    m = _model(**{"lattice.nx": nx, "lattice.damping": 0.05, "lattice.foundation": 0.05, "protocol.hold_time": 0.0})
    NZ, NY, NX = m.grid.shape
    st = initial_state(m)
    rng = np.random.default_rng(3)
    kk = 2 * np.pi * np.arange(1, nx // 2) / nx
    ph0 = rng.uniform(0, 2 * np.pi, kk.size)
    xs = np.arange(nx)
    prof = np.cos(kk[:, None] * xs[None, :] + ph0[:, None]).sum(axis=0)  # every k, equal amplitude
    u = st.U[st.cur].reshape(3, NZ, NY, NX)
    u[0, 0, 1:-1, 1:-1] = 1e-3 * prof[None, :]
    _periodic_halo(st.U[st.cur][0], st.U[st.cur][1], st.U[st.cur][2], NX, NY, NZ)
    ph = m.phases[0]
    every, n = 5, 1600  # probe every 0.25 time units, T = 400
    rows = []
    for _ in range(n):
        S.advance(m, st, every, ph, ball=False)
        rows.append(S.probe(m, st)["vx"].astype(float))
    t = np.arange(1, n + 1) * every * m.p[K.P_DT]
    k, om, P = W.space_time_spectrum(t, np.arange(nx, dtype=float), np.array(rows))
    dw = om[1] - om[0]
    pos = k > 0
    w_peak = np.abs(om[np.argmax(P[pos], axis=1)])
    w0 = W.layer_componentwise_omega0(k[pos], 1.0, 0.5, 0.05)
    dev = np.abs(w_peak - w0)
    assert np.all(dev <= 1.5 * dw + 0.01 * w0), f"max deviation {dev.max():.4f} (bin {dw:.4f})"


SLIDE = {
    "lattice.nx": 64,
    "lattice.ny": 48,
    "ball.radius": 16.0,
    "protocol.slide_distance": 10.0,
    "protocol.hold_time": 5.0,
    "protocol.approach_time": 10.0,
    "run.sample_every": 5,
    "run.snapshot_every": 0,
    "protocol.return": False,
    "protocol.pull_off": False,
}


@pytest.fixture(scope="module")
def slide_analysis():
    res = run_slide(schema().defaults().replace(SLIDE))
    return res, W.wave_analysis(res, component="vx")


#: the literal eq. (8) at f_crit = 0.6 on the soft drive K = 100 with the ball damped at 200: few
#: glued nodes, so the contact edges ring little and the radiated waves dominate the spectrum
SPARSE_GLUE = {
    "ball.release": "displacement",
    "ball.attach_fraction": 1.0,
    "ball.detach_force": 0.6,
    "ball.drive_stiffness": 100.0,
    "ball.damping": 200.0,
}


def test_slide_waves_with_an_undamped_interior_are_the_lattice_waves():
    """The same slide with damping only on the boundary nodes (lattice.damp_interior = false) and
    sparse gluing (SPARSE_GLUE): the contact radiates the lattice's own waves. Measured on this
    run: the ridge within 5.1 % of omega0(k) (median), 85 % of the wave-region power inside the
    free-wave band, 7.5 % above it. With the default gluing (the force rule at f_crit = 0.4, half
    the contact glued, its nodes letting go and gluing again all over the contact) the undamped
    interior does not help: the ridge is 104 % off the branch, 18 % of the power is in the band and
    78 % above it (the default 200 x 200 run: 99 %, 19 %, 79 %). With gamma on every node (the
    seed's eq. 4; gamma = m = k1 = 1, so the modes have Q of order 1) the sparse gluing's ridge is
    18 % off the branch, with 31 % of the power in the band and 31 % above it. Tolerances: 10 %,
    70 %, 15 %."""
    res = run_slide(schema().defaults().replace({**SLIDE, **SPARSE_GLUE, "lattice.damp_interior": False}))
    a = W.wave_analysis(res, component="vx")
    print({k: round(a[k], 3) for k in ("median_rel_dev", "power_in_continuum", "power_above_band")})
    assert a["median_rel_dev"] < 0.10
    assert a["power_in_continuum"] > 0.70
    assert a["power_above_band"] < 0.15


def test_slide_waves_are_not_the_lattices_free_waves(slide_analysis):
    """With the default gluing the waves in the contact are not free waves of the lattice: on this
    run 99.9 % of the vx power lies in the wave region |omega| > 2 k V, 90 % above the free-wave
    band (top 2.84), 0.9 % within 10 % of the ky = 0 branch, the ridge 98 % off it (median), all
    centred within the contact. They are the waves of local slip that run from the contact's
    leading edge to its trailing edge (Schallamach waves, the seed's "series of local slips";
    test_adhesion_contact_waves), pulses of release and gluing whose frequencies, about 4.4, no
    free wave has."""
    res, a = slide_analysis
    p = res.probe
    assert p["vx"].shape == (len(res.timeseries), 64) and p["vz"].shape == p["vx"].shape
    assert np.array_equal(p["t"], res.timeseries["t"].to_numpy())
    assert a["power_wave_region"] > 0.9
    assert a["power_above_band"] > 0.2
    assert a["power_in_branch_band"] < 0.2
    assert a["median_rel_dev"] > 0.5 and not a["on_branch"]
    X = res.timeseries.loc[res.timeseries["phase"] == "slide", "X"].to_numpy()
    footprint = math.sqrt(2 * 16.0 * 1.0) + 3.0
    assert X[len(X) // 2] - footprint < a["x_centroid"] < X[-1] + footprint
    assert a["x_rms"] < 2 * footprint
