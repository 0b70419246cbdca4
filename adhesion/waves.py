"""Elastic waves of the lattice along the sliding direction: dispersion, space-time spectra, the check.

Lattice units throughout (a = k1 = m = 1 unless given): wavenumber k in rad/a, angular frequency
omega in rad per time unit (1/gamma for the default damping), velocities in a per time unit.

Free waves along x (ky = 0) of the linearised lattice, u ∝ exp(i (k x - omega t)):

- ``layer``, componentwise springs: every displacement component obeys
  m omega0^2 = kf + (2 k1 + 4 k2)(1 - cos k a) (the 2 x-bonds give 2 k1 (1 - cos k), the 4
  diagonals 4 k2 (1 - cos k), the y-bonds nothing at ky = 0, the foundation kf);
- ``layer``, central springs (about the unstressed lattice): longitudinal u_x
  m omega0^2 = kf + (2 k1 + 2 k2)(1 - cos k), transverse u_y kf + 2 k2 (1 - cos k), out of plane
  u_z kf (an unstressed central spring has no transverse stiffness);
- ``block`` (nz mobile planes on a fixed bottom plane, open top): the 3 nz x 3 nz Bloch dynamical
  matrix of the stencil (:func:`bloch_matrix`), nz branches per polarisation.

A damping force -gamma v on every node makes each mode a damped oscillator,
m u'' + gamma u' + m omega0^2 u = 0: it oscillates at omega_d = sqrt(omega0^2 - (gamma/2m)^2)
(overdamped, no oscillation, where omega0 < gamma/2m). The *velocity* power spectrum of a mode
driven by broadband forcing (or started by an impulse) is
omega^2 / ((omega0^2 - omega^2)^2 + (gamma omega/m)^2), whose maximum lies at omega0 exactly, for
any damping; so the ridge of P(k, omega) of a velocity is compared with omega0(k), and omega_d is
reported beside it.

Sign conventions of the spectrum: P(k, omega) is the power of the component exp(i (k x - omega t)),
so a wave running towards +x (the sliding direction) has k omega > 0.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from adhesion import lattice as L

# --------------------------------------------------------------------------- dispersion


def layer_componentwise_omega0(
    k: np.ndarray | float, k1: float = 1.0, k2: float = 0.5, kf: float = 0.05, mass: float = 1.0
) -> np.ndarray:
    """Undamped frequency omega0(k) (rad/time) of the componentwise layer, k along x (rad/a).

    m omega0^2 = kf + (2 k1 + 4 k2)(1 - cos k a); the same for u_x, u_y and u_z.
    """
    k = np.asarray(k, dtype=float)
    return np.sqrt((kf + (2 * k1 + 4 * k2) * (1 - np.cos(k))) / mass)


def bloch_matrix(
    k: float, geometry: str, springs: str, k1: float, k2: float, kf: float = 0.0, nz: int = 1, ky: float = 0.0
) -> np.ndarray:
    """Dynamical (stiffness) matrix D(k) (3 nz x 3 nz, Hermitian, k1/a^2 units) for waves (k, ky).

    Degrees of freedom: (plane l, component c) -> 3 l + c, l = 0 (layer, or the block's lowest
    mobile plane) .. nz - 1 (the block's top, open, plane). A bond with rest vector e from plane l
    acts with the stiffness matrix B = k I (componentwise) or k e e^T / |e|^2 (central, about the
    unstressed lattice) and the Bloch phase exp(i (k e_x + ky e_y)): D_ll += B,
    D_ll' -= B exp(i (k e_x + ky e_y)) for a mobile neighbour plane l' = l + e_z; a bond to the
    fixed bottom adds to D_ll only, a bond to the open top is absent. The layer adds kf I (the
    foundation). m omega0^2 are its eigenvalues. ky = 0: waves along x (the sliding direction).
    """
    return bloch_matrices(np.array([float(k)]), geometry, springs, k1, k2, kf, nz, ky)[0]


def bloch_matrices(
    ks: np.ndarray, geometry: str, springs: str, k1: float, k2: float, kf: float = 0.0, nz: int = 1, ky: float = 0.0
) -> np.ndarray:
    """:func:`bloch_matrix` for every wavenumber of ``ks`` at once: shape (len(ks), 3 nz, 3 nz)."""
    if geometry not in L.GEOMETRIES or springs not in L.SPRINGS:
        raise ValueError(f"geometry {geometry!r} / springs {springs!r}: must be in {L.GEOMETRIES} / {L.SPRINGS}")
    ks = np.asarray(ks, dtype=float)
    rest, nearest = L.stencil(geometry)
    nzm = 1 if geometry == "layer" else nz
    D = np.zeros((ks.size, 3 * nzm, 3 * nzm), dtype=complex)
    for e, nn in zip(rest, nearest, strict=True):
        kb = k1 if nn else k2
        B = kb * np.eye(3) if springs == "componentwise" else kb * np.outer(e, e) / (e @ e)
        ph = np.exp(1j * (ks * e[0] + ky * e[1]))[:, None, None]
        for lp in range(nzm):
            lq = lp + int(e[2])
            if geometry == "block" and lq >= nzm:
                continue  # the open top: no node there
            D[:, 3 * lp : 3 * lp + 3, 3 * lp : 3 * lp + 3] += B
            if lq >= 0:
                D[:, 3 * lp : 3 * lp + 3, 3 * lq : 3 * lq + 3] -= B * ph
    if geometry == "layer":
        D += kf * np.eye(3)
    return D


def branches(
    k: np.ndarray | float,
    geometry: str = "layer",
    springs: str = "componentwise",
    k1: float = 1.0,
    k2: float = 0.5,
    kf: float = 0.05,
    mass: float = 1.0,
    nz: int = 1,
    ky: float = 0.0,
) -> np.ndarray:
    """Undamped branches omega0(k) (rad/time), shape (len(k), 3 nz), each row ascending.

    The layer's closed forms are in the module doc; this is the eigenvalue form of the same
    stencil (:func:`bloch_matrix`), valid for every geometry and spring law (central springs
    linearised about the unstressed lattice).
    """
    ks = np.atleast_1d(np.asarray(k, dtype=float))
    lam = np.linalg.eigvalsh(bloch_matrices(ks, geometry, springs, k1, k2, kf, nz, ky))
    return np.sqrt(np.clip(lam, 0.0, None) / mass)


def damped(omega0: np.ndarray | float, gamma: float, mass: float = 1.0) -> np.ndarray:
    """Oscillation frequency sqrt(omega0^2 - (gamma/2m)^2) (rad/time) of a mode with damping gamma.

    NaN where the mode is overdamped (omega0 < gamma/2m: it decays without oscillating).
    """
    w2 = np.asarray(omega0, dtype=float) ** 2 - (gamma / (2 * mass)) ** 2
    with np.errstate(invalid="ignore"):
        return np.where(w2 > 0, np.sqrt(np.where(w2 > 0, w2, 0.0)), np.nan)


def integrator_frequency(omega0: np.ndarray | float, gamma: float, mass: float, dt: float) -> np.ndarray:
    """Oscillation frequency (rad/time) of one mode under the kernels' BAOAB step (module doc of
    :mod:`adhesion.kernels`): the phase of the eigenvalues of its one-step map over dt.

    Tends to :func:`damped` as dt -> 0 (the difference is O((omega0 dt)^2)); NaN where overdamped.
    """
    w0 = np.atleast_1d(np.asarray(omega0, dtype=float))
    c1 = math.exp(-gamma * dt / mass)
    out = np.empty_like(w0)
    for i, w in enumerate(w0):
        # v <- v - dt w^2 u; u <- u + dt/2 v; v <- c1 v; u <- u + dt/2 v
        kick = np.array([[1.0, 0.0], [-dt * w * w, 1.0]])
        drift = np.array([[1.0, dt / 2], [0.0, 1.0]])
        ou = np.array([[1.0, 0.0], [0.0, c1]])
        lam = np.linalg.eigvals(drift @ ou @ drift @ kick)
        out[i] = abs(np.angle(lam[0])) / dt if abs(lam[0].imag) > 1e-14 else np.nan
    return out if np.ndim(omega0) else out[0]


def sound_speeds(
    geometry: str = "layer", springs: str = "componentwise", k1: float = 1.0, k2: float = 0.5, mass: float = 1.0
) -> dict[str, float]:
    """Long-wavelength sound speeds (a per time unit) from the elastic constants of
    :func:`adhesion.lattice.analytic_constants`: c_L = sqrt(C11/rho), c_T = sqrt(C44/rho), with
    rho = m / a^dim. For componentwise springs both equal sqrt((k1 + 2 k2)/m) (layer) or
    sqrt((k1 + 4 k2)/m) (block), and u_z travels at the same speed.
    """
    c = L.analytic_constants(geometry, springs, k1, k2)
    return {"longitudinal": math.sqrt(c["C11"] / mass), "transverse": math.sqrt(c["C44"] / mass)}


def model_branches(k: np.ndarray | float, cfg: Any, ky: float = 0.0) -> np.ndarray:
    """:func:`branches` with the lattice parameters of a slide configuration (kf only for the layer)."""
    lat = cfg.lattice
    kf = lat.foundation if lat.geometry == "layer" else 0.0
    return branches(k, lat.geometry, lat.springs, lat.k1, lat.k2, kf, lat.mass, lat.nz, ky)


def band_edges(k: np.ndarray | float, cfg: Any, nky: int = 33) -> tuple[np.ndarray, np.ndarray]:
    """Lowest and highest free-wave frequency (rad/time) at wavenumber k along x over all ky.

    A line probe along x sees waves of every ky (oblique waves): at fixed k their frequencies
    fill [omega_lo(k), omega_hi(k)] (ky on a grid of nky points in [0, pi]; undamped).
    """
    ks = np.atleast_1d(np.asarray(k, dtype=float))
    lo = np.full(ks.size, np.inf)
    hi = np.zeros(ks.size)
    for q in np.linspace(0.0, np.pi, nky):
        b = model_branches(ks, cfg, ky=float(q))
        lo = np.minimum(lo, b.min(axis=1))
        hi = np.maximum(hi, b.max(axis=1))
    return lo, hi


def effective_damping(cfg: Any) -> float:
    """gamma of the interior nodes: lattice.damping, or 0 with lattice.damp_interior = false."""
    return float(cfg.lattice.damping) if cfg.lattice.damp_interior else 0.0


# --------------------------------------------------------------------------- spectrum


def space_time_spectrum(
    t: np.ndarray, x: np.ndarray, v: np.ndarray, window: tuple[float, float] | None = None, hann: bool = True
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """2D power spectrum P(k, omega) of a field v(t, x) sampled on uniform grids.

    t (nt,) time, x (nx,) position (a), v (nt, nx); window: the time interval [t0, t1] used (None:
    all). The time mean at every x is removed (the static field), then Hann windows along t and
    x (hann=True) taper the ends. Returns k (nx,) rad/a and omega (nt',) rad/time, both ascending
    (zero at index n//2), and P (nx, nt') = |sum v exp(-i (k x - omega t))|^2 / (nx nt' W), W the
    mean square of the window, so P is the power of the component exp(i (k x - omega t)): a wave
    running towards +x has k omega > 0. P(-k, -omega) = P(k, omega) for a real field.
    """
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    v = np.asarray(v, dtype=float)
    if v.shape != (t.size, x.size):
        raise ValueError(f"v has shape {v.shape}, expected (len(t), len(x)) = {(t.size, x.size)}")
    if window is not None:
        sel = (t >= window[0]) & (t <= window[1])
        t, v = t[sel], v[sel]
    if t.size < 4 or x.size < 4:
        raise ValueError(f"space_time_spectrum needs at least 4 samples in t and x (got {t.size} x {x.size})")
    dt = np.diff(t)
    dx = np.diff(x)
    if np.ptp(dt) > 1e-6 * abs(dt.mean()) or np.ptp(dx) > 1e-6 * abs(dx.mean()):
        raise ValueError("space_time_spectrum needs uniform sampling in t and x")
    if not np.isfinite(v).all():
        raise ValueError("space_time_spectrum: v holds non-finite values")
    v = v - v.mean(axis=0, keepdims=True)
    nt, nx = v.shape
    wt = np.hanning(nt) if hann else np.ones(nt)
    wx = np.hanning(nx) if hann else np.ones(nx)
    W = float((wt**2).mean() * (wx**2).mean())
    F = np.fft.fft2(v * wt[:, None] * wx[None, :])  # sum v exp(-i (w' t + k x)), w' = -omega
    P = np.abs(F) ** 2 / (nt * nx * W)
    k = 2 * np.pi * np.fft.fftfreq(nx, d=dx.mean())
    omega = -2 * np.pi * np.fft.fftfreq(nt, d=dt.mean())
    ik = np.argsort(k, kind="stable")
    iw = np.argsort(omega, kind="stable")
    return k[ik], omega[iw], P.T[np.ix_(ik, iw)]


# --------------------------------------------------------------------------- the analysis


def _probe_of(result_or_probe: Any) -> dict:
    p = getattr(result_or_probe, "probe", result_or_probe)
    if not isinstance(p, dict) or "vx" not in p:
        raise ValueError("wave_analysis needs a SlideResult or its probe dict (t, phase, x, vx, vz)")
    return p


def stationary_interval(probe: dict, phase: str = "slide", fraction: float = 0.5) -> tuple[float, float]:
    """[t0, t1] of the last ``fraction`` of the rows of ``phase`` (as adhesion.observe.stationary_window)."""
    t = np.asarray(probe["t"], dtype=float)
    idx = np.flatnonzero(np.asarray(probe["phase"]) == phase)
    if idx.size < 8:
        raise ValueError(f"wave_analysis: only {idx.size} probe rows in phase {phase!r} (need at least 8)")
    n = max(int(round(idx.size * fraction)), 8)
    return float(t[idx[-n]]), float(t[idx[-1]])


def wave_analysis(
    result_or_probe: Any,
    cfg: Any | None = None,
    component: str = "vx",
    phase: str = "slide",
    fraction: float = 0.5,
    power_share: float = 0.9,
    band: float = 0.1,
    long_wave_k: float = 0.6,
) -> dict[str, Any]:
    """Are the waves on the central line the lattice's elastic waves? A quantitative answer.

    The spectrum (:func:`space_time_spectrum`) of ``component`` ("vx" or "vz") over the last
    ``fraction`` of ``phase`` is taken on k > 0 (omega > 0: waves towards +x, < 0: towards -x).

    - Wave region: |omega| > 2 k V, V = protocol.velocity: it excludes the quasi-static field
      carried with the ball, v(x - V t), which lies on omega = k V.
    - k range used: the k bins (0 < k < pi) that, ranked by their wave-region power, together
      hold ``power_share`` of it; ridge omega_peak(k) = the |omega| of largest wave-region power.
    - Branch: omega0(k) at ky = 0 (:func:`model_branches`, the nearest branch where there are
      several), the maximum of a velocity spectrum (module doc); ``omega_damped`` beside it.

    Returns (fractions of the wave-region power unless said otherwise):
    ``median_rel_dev``, ``max_rel_dev`` of |omega_peak - omega0| / omega0 over the k range,
    ``median_rel_dev_damped`` (against omega_d where not overdamped), ``power_in_branch_band``
    (within +-``band`` omega0 of the ky = 0 branch, all k > 0), ``power_in_continuum`` (within
    [omega_lo (1 - band), omega_hi (1 + band)] of :func:`band_edges`: free waves of any ky),
    ``power_above_band`` (above omega_hi (1 + band): no free wave of the lattice has it),
    ``power_wave_region`` and ``power_on_kV`` (within 2 bins of omega = k V) as shares of the
    whole spectrum (k > 0), ``power_on_washboard`` (within 1 bin of the washboard frequency
    n 2 pi V / a, n = 1, 2, 3; ``washboard_chance``: the share of the (k, omega) plane that mask
    covers, what a flat spectrum would put there),
    ``ridge_spread`` = std/mean of omega_peak over the k range (near 0: a k-independent line,
    i.e. a vibration localised in x, not a propagating wave), ``ridge_median_omega``,
    ``x_centroid``, ``x_rms`` (a) of the temporal power above the band along the line, ``nyquist``
    = pi / (probe interval) (a vibration above it is aliased), the long-wave figures (ridge phase
    velocity omega/k at the smallest k used and group velocity = slope of a line fit of
    omega_peak(k) over k <= ``long_wave_k``, with the branch's values and the sound speed) and
    ``on_branch`` = median_rel_dev < band and power_in_branch_band > 0.5.
    """
    p = _probe_of(result_or_probe)
    if cfg is None:
        cfg = getattr(result_or_probe, "config", None)
    if cfg is None:
        raise ValueError("wave_analysis needs the run's configuration (cfg) for the branch and the drive speed")
    if component not in ("vx", "vz"):
        raise ValueError(f"component {component!r}: must be 'vx' or 'vz'")
    V = float(cfg.protocol.velocity)
    mass = float(cfg.lattice.mass)
    gamma = effective_damping(cfg)
    t0, t1 = stationary_interval(p, phase, fraction)
    k, om, P = space_time_spectrum(p["t"], p["x"], p[component], window=(t0, t1))
    pos = (k > 0) & (k < np.pi - 1e-12)
    kp, Pp = k[pos], P[pos]
    dk, dw = float(k[1] - k[0]), float(om[1] - om[0])
    aw = np.abs(om)[None, :]
    wave = aw > 2 * kp[:, None] * V
    Pw = np.where(wave, Pp, 0.0)
    Ek = Pw.sum(axis=1)
    all_power, wave_power = float(Pp.sum()), float(Ek.sum())
    if wave_power <= 0:
        raise ValueError("wave_analysis: no power in the wave region |omega| > 2 k V")
    order = np.argsort(Ek)[::-1]
    cum = np.cumsum(Ek[order])
    sel = np.sort(order[: int(np.searchsorted(cum, power_share * cum[-1]) + 1)])
    br = model_branches(kp, cfg)  # (nk, nbranch), ky = 0
    w_peak = np.abs(om[np.argmax(Pw[sel], axis=1)])
    w_br = np.array([br[s][np.argmin(np.abs(br[s] - w))] for s, w in zip(sel, w_peak, strict=True)])
    rel = np.abs(w_peak - w_br) / w_br
    w_d = damped(w_br, gamma, mass)
    ok_d = np.isfinite(w_d)
    near = np.min(np.abs(aw[..., None] - br[:, None, :]) / br[:, None, :], axis=2) <= band
    lo, hi = band_edges(kp, cfg)
    cont = (aw >= lo[:, None] * (1 - band)) & (aw <= hi[:, None] * (1 + band))
    above = aw > hi[:, None] * (1 + band)
    kv = np.abs(aw - kp[:, None] * V) <= 2 * dw
    w_wash = 2 * np.pi * V
    wash = np.zeros_like(wave)
    for n in (1, 2, 3):
        wash |= np.abs(aw - n * w_wash) <= dw

    def share(mask: np.ndarray) -> float:
        return float(np.where(mask, Pw, 0.0).sum()) / wave_power

    # where along the line the power above the band sits (temporal spectrum at every x)
    tt = np.asarray(p["t"], dtype=float)
    rows = (tt >= t0) & (tt <= t1)
    v = np.asarray(p[component], dtype=float)[rows]
    v = v - v.mean(axis=0)
    Ft = np.fft.rfft(v * np.hanning(v.shape[0])[:, None], axis=0)
    wt = 2 * np.pi * np.fft.rfftfreq(v.shape[0], d=float(np.diff(tt[rows]).mean()))
    ex = (np.abs(Ft[wt > hi.max() * (1 + band)]) ** 2).sum(axis=0)
    x = np.asarray(p["x"], dtype=float)
    xc = float((ex * x).sum() / ex.sum()) if ex.sum() > 0 else math.nan
    xr = float(np.sqrt((ex * (x - xc) ** 2).sum() / ex.sum())) if ex.sum() > 0 else math.nan
    lat = cfg.lattice
    cs = sound_speeds(lat.geometry, lat.springs, lat.k1, lat.k2, mass)
    out: dict[str, Any] = {
        "component": component,
        "phase": phase,
        "t_window": [t0, t1],
        "dk": dk,
        "domega": dw,
        "nyquist": float(np.pi / np.diff(tt[rows]).mean()),
        "band_top": float(hi.max()),
        "drive_speed": V,
        "k_used": [float(q) for q in kp[sel]],
        "k_range": [float(kp[sel].min()), float(kp[sel].max())],
        "n_k_used": int(sel.size),
        "omega_peak": [float(q) for q in w_peak],
        "omega_branch": [float(q) for q in w_br],
        "omega_damped": [float(q) for q in w_d],
        "median_rel_dev": float(np.median(rel)),
        "max_rel_dev": float(np.max(rel)),
        "median_rel_dev_damped": float(np.median(np.abs(w_peak[ok_d] - w_d[ok_d]) / w_d[ok_d]))
        if ok_d.any()
        else math.nan,
        "ridge_median_omega": float(np.median(w_peak)),
        "ridge_spread": float(np.std(w_peak) / np.mean(w_peak)),
        "band": band,
        "power_wave_region": wave_power / all_power,
        "power_on_kV": float(np.where(kv, Pp, 0.0).sum()) / all_power,
        "power_in_branch_band": share(near),
        "power_in_continuum": share(cont),
        "power_above_band": share(above),
        "power_on_washboard": share(wash),
        "washboard_chance": float(wash[:, np.abs(om) > 0].mean()) if wash.size else math.nan,
        "washboard_omega": w_wash,
        "x_centroid": xc,
        "x_rms": xr,
        "sound_speed_longitudinal": cs["longitudinal"],
        "sound_speed_transverse": cs["transverse"],
    }
    small = sel[kp[sel] <= long_wave_k]
    if small.size >= 2:
        ks_ = kp[small]
        ws_ = np.abs(om[np.argmax(Pw[small], axis=1)])
        wb = np.array([b[np.argmin(np.abs(b - w))] for b, w in zip(model_branches(ks_, cfg), ws_, strict=True)])
        out.update(
            {
                "long_wave_k": [float(ks_[0]), float(ks_[-1])],
                "phase_velocity_ridge": float(ws_[0] / ks_[0]),
                "phase_velocity_branch": float(wb[0] / ks_[0]),
                "group_velocity_ridge": float(np.polyfit(ks_, ws_, 1)[0]),
                "group_velocity_branch": float(np.polyfit(ks_, wb, 1)[0]),
            }
        )
    out["on_branch"] = bool(out["median_rel_dev"] < band and out["power_in_branch_band"] > 0.5)
    return out


# --------------------------------------------------------------------------- waves of local slip


def ball_frame(
    probe: dict,
    timeseries: Any,
    component: str = "vx",
    phase: str = "slide",
    fraction: float = 0.5,
    half_width: int | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, float, float]:
    """The line probe seen from the ball over the contact, in the stationary part of ``phase``.

    Returns t (nt,), xi (2h + 1,) = x - X (a, integers), v (nt, 2h + 1) (``component`` linearly
    interpolated along the line at X(t) + xi, the ball's x from the time series, whose rows are
    the probe's), the ball's velocity U (a per time unit, from a line fit of X(t)) and the contact
    radius r_c = sqrt(<A>/pi) (a). h = half_width, by default 0.8 r_c (at least 3), limited to
    what stays on the lattice.
    """
    if component not in ("vx", "vz"):
        raise ValueError(f"component {component!r}: must be 'vx' or 'vz'")
    t = np.asarray(probe["t"], dtype=float)
    if len(timeseries) != t.size:
        raise ValueError(f"the time series has {len(timeseries)} rows, the probe {t.size}")
    t0, t1 = stationary_interval(probe, phase, fraction)
    rows = (t >= t0) & (t <= t1) & (np.asarray(probe["phase"]) == phase)
    tw = t[rows]
    X = np.asarray(timeseries["X"], dtype=float)[rows]
    area = float(np.asarray(timeseries["A"], dtype=float)[rows].mean())
    r_c = math.sqrt(max(area, 0.0) / math.pi)
    U = float(np.polyfit(tw, X, 1)[0])
    x = np.asarray(probe["x"], dtype=float)
    h = int(half_width) if half_width is not None else max(int(0.8 * r_c), 3)
    h = min(h, int(math.floor(min(X.min() - x[0], x[-1] - X.max()))))
    if h < 3:
        raise ValueError(f"ball_frame: the ball comes within {h} a of the lattice's ends (need 3)")
    xi = np.arange(-h, h + 1, dtype=float)
    val = np.asarray(probe[component], dtype=float)[rows]
    v = np.stack([np.interp(Xn + xi, x, row) for Xn, row in zip(X, val, strict=True)])
    return tw, xi, v, U, r_c


def slant_stack(
    t: np.ndarray, xi: np.ndarray, v: np.ndarray, slowness: np.ndarray, omega_min: float = 0.0
) -> np.ndarray:
    """Semblance S(p) of v(t, xi) along the lines t - p xi = const, for each slowness p (time/a).

    S(p) = sum_omega |sum_xi V(omega, xi) exp(i omega p xi)|^2 / (n_xi sum_omega sum_xi |V|^2)
    over |omega| > omega_min, V the temporal Fourier transform of each column (mean removed): 1
    when every column is the same signal delayed by p xi, 1/n_xi on average for unrelated
    columns. A pulse v = f(t - xi/c) gives its maximum at p = 1/c (c in a per time unit, + along
    +xi; p = 0: all columns at once). t uniform.
    """
    v = np.asarray(v, dtype=float)
    v = v - v.mean(axis=0, keepdims=True)
    F = np.fft.rfft(v, axis=0)  # sum_t v exp(-i omega t)
    om = 2 * np.pi * np.fft.rfftfreq(v.shape[0], d=float(np.median(np.diff(t))))
    keep = om > omega_min
    F, om = F[keep], om[keep]
    norm = xi.size * float((np.abs(F) ** 2).sum())
    if norm == 0:
        return np.zeros(np.size(slowness))
    out = np.empty(np.size(slowness))
    for i, q in enumerate(np.atleast_1d(slowness)):
        out[i] = float((np.abs((F * np.exp(1j * np.outer(om, q * xi))).sum(axis=1)) ** 2).sum()) / norm
    return out


def _lagged_correlation(a: np.ndarray, b: np.ndarray, lags: np.ndarray) -> np.ndarray:
    """sum_t a(t) b(t + lag) / sqrt(sum a^2 sum b^2) for each lag (samples), over the overlap."""
    nt = a.shape[0]
    norm = math.sqrt(float((a * a).sum()) * float((b * b).sum())) or 1.0
    out = np.empty(lags.size)
    for i, lag in enumerate(lags):
        out[i] = float((a[: nt - lag] * b[lag:]).sum() if lag >= 0 else (a[-lag:] * b[: nt + lag]).sum()) / norm
    return out


def contact_waves(
    result_or_probe: Any,
    timeseries: Any | None = None,
    component: str = "vx",
    phase: str = "slide",
    fraction: float = 0.5,
    half_width: int | None = None,
    max_shift: int = 8,
) -> dict[str, Any]:
    """Waves of local slip in the contact (Schallamach waves): which way they run, how fast.

    In steady sliding the glued nodes let go and glue again in trains of pulses that cross the
    contact (the seed's "series of local slips"); seen from the ball (:func:`ball_frame`) they
    are inclined stripes of ``component``. The measures, over the last ``fraction`` of ``phase``:

    - ``rearward_share``: of the power of the ball-frame spectrum (:func:`space_time_spectrum`)
      with |omega| > ``omega_min`` = 4 pi |U| / a (twice the washboard frequency; the field
      carried with the ball sits at omega = 0), the share running towards the trailing edge
      (k omega of the sign opposite to U); 0.5 for waves running both ways alike.
      ``moving_share``: that power's share of the whole.
    - ``velocity_rearward`` and ``velocity_forward`` (a per time unit, ball frame, + along +x):
      1/p at the maximum of the slant stack (:func:`slant_stack`, same omega range) over the
      slownesses p of each sign with |p| <= min(pi / omega_peak, 1/(2 |U|)) (a longer delay per
      node is the lattice's alias of a faster stripe), ``semblance_rearward`` and
      ``semblance_forward`` there (about ``semblance_floor`` = 1/n_xi for unrelated columns).
      ``velocity``, ``semblance`` and ``delay_per_node`` = |p| belong to the larger semblance;
      pulses that run towards the trailing edge have velocity * U < 0.
    - ``correlations``: the correlation of the column at xi with the one s nodes further along
      the stripes, delayed by s |p|, s = 1..``max_shift``: how far the pulses stay alike.

    ``resolved``: the delay per node is at least one probe interval (with the defaults it is
    about 0.4: ``run.sample_every`` <= 4 at dt = 0.05; the default 20 aliases the pulses).
    ``coherent``: semblance > 3 / n_xi and a one-node correlation > 0.3 (an aliased probe gives
    neither). ``propagating``: coherent, resolved, rearward_share > 0.5 and velocity * U < 0.
    Also ``speed_over_drive`` = |velocity / U|, ``omega_peak`` and ``wavelength`` = 2 pi / |k| at
    the strongest line of the spectrum, ``contact_radius``, ``half_width``, ``probe_interval``.
    Raises ValueError when the ball does not move in ``phase`` or the probe has too few rows there.
    """
    p = _probe_of(result_or_probe)
    if timeseries is None:
        timeseries = getattr(result_or_probe, "timeseries", None)
    if timeseries is None:
        raise ValueError("contact_waves needs the run's time series (the ball's X and the contact area A)")
    t, xi, v, U, r_c = ball_frame(p, timeseries, component, phase, fraction, half_width)
    if abs(U) < 1e-9:
        raise ValueError(f"contact_waves: the ball does not move in phase {phase!r}")
    direction = 1.0 if U > 0 else -1.0
    dt = float(np.median(np.diff(t)))
    v = v - v.mean(axis=0, keepdims=True)
    k, om, P = space_time_spectrum(t, xi, v)
    omega_min = 4 * math.pi * abs(U)
    moving = (np.abs(om)[None, :] > omega_min) & (k[:, None] != 0)
    kw = k[:, None] * om[None, :]
    total = float(P[moving].sum())
    rear = float(P[moving & (kw * direction < 0)].sum()) / total if total > 0 else math.nan
    ik, iw = np.unravel_index(int(np.argmax(np.where(moving, P, 0.0))), P.shape)
    omega_peak = abs(float(om[iw]))
    # the velocities: the best slant stack towards each edge. On a lattice a stripe delayed by
    # more than half a period per node is the alias of a faster one (k and k - 2 pi/a are one
    # wave), so |p| < pi / omega_peak, and the speed stays above 2 |U|
    p_max = min(math.pi / omega_peak if omega_peak > 0 else math.inf, 1.0 / (2 * abs(U)))
    slowness = np.linspace(-p_max, p_max, 401)
    semblance = slant_stack(t, xi, v, slowness, omega_min)
    rearward = slowness * direction < 0
    forward = slowness * direction > 0
    i_rear = int(np.flatnonzero(rearward)[np.argmax(semblance[rearward])])
    i_front = int(np.flatnonzero(forward)[np.argmax(semblance[forward])])
    best = i_rear if semblance[i_rear] >= semblance[i_front] else i_front
    velocity = float(1.0 / slowness[best])
    # how far the pulses stay alike: the column at xi against the one s nodes further along the
    # stripes, delayed by s |slowness| (the nearest sample)
    n = xi.size
    max_shift = max(1, min(int(max_shift), n - 2))
    corrs: list[float] = []
    for s in range(1, max_shift + 1):
        a, b = (v[:, : n - s], v[:, s:]) if velocity > 0 else (v[:, s:], v[:, : n - s])
        lag = int(round(s * abs(slowness[best]) / dt))
        corrs.append(float(_lagged_correlation(a, b, np.array([lag]))[0]))
    delay = float(abs(slowness[best]))  # per node
    resolved = delay >= dt
    out: dict[str, Any] = {
        "component": component,
        "phase": phase,
        "t_window": [float(t[0]), float(t[-1])],
        "probe_interval": dt,
        "ball_velocity": U,
        "contact_radius": r_c,
        "half_width": int(xi[-1]),
        "omega_min": omega_min,
        "moving_share": total / float(P.sum()) if P.sum() > 0 else math.nan,
        "rearward_share": rear,
        "omega_peak": omega_peak,
        "wavelength": 2 * math.pi / abs(float(k[ik])) if k[ik] != 0 else math.nan,
        "semblance": float(semblance[best]),
        "velocity_rearward": float(1.0 / slowness[i_rear]),
        "semblance_rearward": float(semblance[i_rear]),
        "velocity_forward": float(1.0 / slowness[i_front]),
        "semblance_forward": float(semblance[i_front]),
        "semblance_floor": 1.0 / n,
        "delay_per_node": delay,
        "correlations": corrs,
        "velocity": velocity,
        "speed_over_drive": abs(velocity / U),
        "resolved": bool(resolved),
    }
    out["coherent"] = bool(semblance[best] > 3.0 / n and corrs[0] > 0.3)
    out["propagating"] = bool(out["coherent"] and resolved and rear > 0.5 and velocity * U < 0)
    return out
