"""Figures like the seed's Figs. 6-10 and an optional movie of the maps (OpenCV VideoWriter).

- :func:`plot_timeseries` (Figs. 7, 10): Fx, FN, A (and A_adh), tau and mu against time, the
  protocol phases marked.
- :func:`plot_maps` (Fig. 6): maps of the in-plane velocity, the height z(x, y), the adhesion
  state and the local mu(x, y) around the ball, with the central cross-sections v_x(x) coloured
  by the adhesion state and z(x) coloured by the local mu.
- :func:`plot_sequence` (Fig. 9): the contact region at equal time intervals.
- :func:`write_movie`: one frame of the maps per snapshot.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure

from contactlab.rundir import atomic_path, save_figure

PHASE_COLORS = {
    "approach": "#dddddd",
    "hold": "#f3e6c8",
    "slide": "#d9ecd9",
    "return": "#d6e4f0",
    "pull_off": "#f0d6d6",
}


def _phases(ax, ts: pd.DataFrame) -> None:
    if ts.empty:
        return
    ph = ts["phase"].to_numpy()
    t = ts["t"].to_numpy()
    start = 0
    for i in range(1, len(ph) + 1):
        if i == len(ph) or ph[i] != ph[start]:
            ax.axvspan(t[start], t[min(i, len(t) - 1)], color=PHASE_COLORS.get(ph[start], "white"), lw=0, zorder=0)
            start = i


#: plot_waves' margins: one row of panels with colour bars, titles above
WAVES_MARGINS = {"left": 0.05, "right": 0.98, "top": 0.9, "bottom": 0.11}


def _save(fig: Figure, path: Path, **margins: float) -> Path:
    """Save with fixed margins (fractions of the figure, matplotlib's subplots_adjust): a figure
    is drawn once, where ``bbox_inches="tight"`` or a layout engine would draw it about twice."""
    FigureCanvasAgg(fig)
    fig.subplots_adjust(**margins)
    return save_figure(fig, path)


def plot_timeseries(ts: pd.DataFrame, path: Path, title: str = "") -> Path:
    """Fx, FN, A/A_adh, tau and mu over time (phases shaded: approach, hold, slide, return, pull-off)."""
    fig = Figure(figsize=(9, 10))
    axes = fig.subplots(5, 1, sharex=True)
    t = ts["t"]
    spec = [
        ("Fx", "F_x [k1 a]"),
        ("FN", "F_N [k1 a]"),
        ("A", "A [a^2]"),
        ("tau", "tau = F_x/A [k1/a]"),
        ("mu", "mu = F_x/F_N"),
    ]
    for ax, (col, lab) in zip(axes, spec, strict=True):
        _phases(ax, ts)
        ax.plot(t, ts[col], lw=0.9, color="k")
        if col == "A":
            ax.plot(t, ts["A_adh"], lw=0.9, color="tab:red", label="A_adh (glued)")
            ax.legend(loc="upper right", fontsize=8)
        if col == "mu":
            m = ts["mu"].to_numpy(dtype=float)
            fin = m[np.isfinite(m)]
            if fin.size:
                lo, hi = np.percentile(fin, [2, 98])
                pad = 0.1 * (hi - lo + 1e-12)
                ax.set_ylim(lo - pad, hi + pad)
        ax.axhline(0, color="0.5", lw=0.5)
        ax.set_ylabel(lab)
    axes[-1].set_xlabel("t [1/gamma]")
    if title:
        axes[0].set_title(title)
    return _save(fig, path, left=0.1, right=0.97, top=0.96, bottom=0.05, hspace=0.12)


def _window(snap: dict, X: float, Y: float, half: int) -> tuple[slice, slice, np.ndarray, np.ndarray]:
    ny, nx = snap["uz"].shape
    i0, i1 = max(int(X) - half, 0), min(int(X) + half + 1, nx)
    j0, j1 = max(int(Y) - half, 0), min(int(Y) + half + 1, ny)
    return slice(j0, j1), slice(i0, i1), np.arange(i0, i1), np.arange(j0, j1)


def _colored_line(ax, x, y, c, cmap, vmin, vmax):
    pts = np.column_stack([x, y]).reshape(-1, 1, 2)
    seg = np.concatenate([pts[:-1], pts[1:]], axis=1)
    lc = LineCollection(seg, cmap=cmap, norm=None)
    lc.set_array(np.asarray(c[:-1], dtype=float))
    lc.set_clim(vmin, vmax)
    lc.set_linewidth(2.0)
    ax.add_collection(lc)
    ax.set_xlim(x.min(), x.max())
    if np.isfinite(y).any():
        lo, hi = np.nanmin(y), np.nanmax(y)
        ax.set_ylim(lo - 0.1 * (hi - lo + 1e-9), hi + 0.1 * (hi - lo + 1e-9))


def draw_maps(fig: Figure, snap: dict, X: float, Y: float, half: int, title: str = "") -> None:
    """Fig. 6 layout on ``fig``: (a) v_x, (b) z, (c) v_x(x) section, (d) z(x) section, (e) adhesion, (f) mu."""
    sj, si, xs, ys = _window(snap, X, Y, half)
    ext = (xs[0] - 0.5, xs[-1] + 0.5, ys[0] - 0.5, ys[-1] + 0.5)
    axs = fig.subplots(3, 2)
    vx = snap["vx"][sj, si]
    z = snap["uz"][sj, si]
    glued = snap["glued"][sj, si].astype(float) + snap["contact"][sj, si].astype(float)
    mu = snap["mu_local"][sj, si].astype(float)
    vlim = float(np.nanpercentile(np.abs(vx), 99.5)) or 1e-9
    im = axs[0, 0].imshow(vx, origin="lower", extent=ext, cmap="jet", vmin=-vlim, vmax=vlim)
    fig.colorbar(im, ax=axs[0, 0], shrink=0.8)
    axs[0, 0].set_title("(a) velocity v_x [a gamma]", fontsize=9)
    im = axs[0, 1].imshow(z, origin="lower", extent=ext, cmap="jet")
    fig.colorbar(im, ax=axs[0, 1], shrink=0.8)
    axs[0, 1].set_title("(b) height z [a]", fontsize=9)
    jc = int(round(Y)) - ys[0]
    jc = min(max(jc, 0), len(ys) - 1)
    _colored_line(axs[1, 0], xs.astype(float), vx[jc], glued[jc], "jet", 0, 2)
    axs[1, 0].set_title("(c) v_x(x) at y = Y, colour: adhesion state", fontsize=9)
    mul = np.nan_to_num(mu[jc], nan=0.0)
    mlim = float(np.nanpercentile(np.abs(mu), 95)) if np.isfinite(mu).any() else 1.0
    _colored_line(axs[1, 1], xs.astype(float), z[jc], mul, "jet", -mlim, mlim)
    axs[1, 1].set_title("(d) z(x) at y = Y, colour: local mu", fontsize=9)
    im = axs[2, 0].imshow(glued, origin="lower", extent=ext, cmap="jet", vmin=0, vmax=2)
    fig.colorbar(im, ax=axs[2, 0], shrink=0.8, ticks=[0, 1, 2])
    axs[2, 0].set_title("(e) adhesion: 0 free, 1 contact, 2 glued", fontsize=9)
    im = axs[2, 1].imshow(mu, origin="lower", extent=ext, cmap="jet", vmin=-mlim, vmax=mlim)
    fig.colorbar(im, ax=axs[2, 1], shrink=0.8)
    axs[2, 1].set_title("(f) local mu = -f_x/f_z", fontsize=9)
    if title:
        fig.suptitle(title, fontsize=10)


def plot_maps(snap: dict, X: float, Y: float, half: int, path: Path, title: str = "") -> Path:
    fig = Figure(figsize=(10, 11))
    draw_maps(fig, snap, X, Y, half, title)
    return _save(fig, path, left=0.07, right=0.97, top=0.93, bottom=0.04, hspace=0.3, wspace=0.25)


def plot_sequence(snaps: list[dict], positions: list[tuple[float, float]], half: int, path: Path) -> Path:
    """The contact region (height, glued nodes outlined) at equal intervals (Fig. 9)."""
    n = len(snaps)
    cols = min(n, 4)
    rows = int(math.ceil(n / cols))
    fig = Figure(figsize=(3.2 * cols, 3.0 * rows))
    axs = np.atleast_1d(fig.subplots(rows, cols)).ravel()
    zmin = min(float(s["uz"].min()) for s in snaps)
    zmax = max(float(s["uz"].max()) for s in snaps)
    for ax, s, (X, Y) in zip(axs, snaps, positions, strict=False):
        sj, si, xs, ys = _window(s, X, Y, half)
        ext = (xs[0] - 0.5, xs[-1] + 0.5, ys[0] - 0.5, ys[-1] + 0.5)
        ax.imshow(s["uz"][sj, si], origin="lower", extent=ext, cmap="jet", vmin=zmin, vmax=zmax)
        g = s["glued"][sj, si]
        if g.any():
            ax.contour(xs, ys, g, levels=[0.5], colors="white", linewidths=0.8)
        c = s["contact"][sj, si]
        if c.any():
            ax.contour(xs, ys, c, levels=[0.5], colors="k", linewidths=0.6)
        ax.set_title(f"t = {s['t']:.1f} ({s['phase']})", fontsize=8)
        ax.tick_params(labelsize=6)
    for ax in axs[n:]:
        ax.axis("off")
    fig.suptitle("contact region: height z (colour), contact (black), glued (white)", fontsize=9)
    return _save(fig, path, left=0.06, right=0.98, top=1 - 0.55 / fig.get_figheight(), bottom=0.05, hspace=0.35)


def write_movie(snaps: list[dict], positions: list[tuple[float, float]], half: int, path: Path, fps: int = 8) -> Path:
    """movie.mp4: the Fig. 6 maps, one frame per snapshot (cv2.VideoWriter, mp4v)."""
    import cv2

    writer = None
    with atomic_path(path) as tmp:
        try:
            for s, (X, Y) in zip(snaps, positions, strict=True):
                fig = Figure(figsize=(8, 9), dpi=80)
                canvas = FigureCanvasAgg(fig)
                draw_maps(fig, s, X, Y, half, title=f"t = {s['t']:.1f} ({s['phase']})")
                canvas.draw()
                img = np.asarray(canvas.buffer_rgba())[:, :, :3]
                h, w = img.shape[:2]
                h2, w2 = h - h % 2, w - w % 2
                frame = cv2.cvtColor(np.ascontiguousarray(img[:h2, :w2]), cv2.COLOR_RGB2BGR)
                if writer is None:
                    writer = cv2.VideoWriter(str(tmp), cv2.VideoWriter_fourcc(*"mp4v"), fps, (w2, h2))
                    if not writer.isOpened():
                        raise RuntimeError("OpenCV could not open an mp4v video writer")
                writer.write(frame)
        finally:
            if writer is not None:
                writer.release()
    return Path(path)


def plot_waves(
    probe: dict, cfg, path: Path, component: str = "vx", phase: str = "slide", timeseries: pd.DataFrame | None = None
) -> Path:
    """waves.png: left the x-t diagram of ``component`` on the central line y = (ny-1)/2 during
    ``phase`` (waves: inclined stripes, slope dx/dt = their speed), middle log10 P(k, omega) of the
    stationary part (:func:`adhesion.waves.space_time_spectrum`) with the free-wave branch
    omega0(k) at ky = 0 (white), the top of the band over all ky (dashed) and omega = k V (the
    field carried with the ball, dotted); k in rad/a, omega in rad per time unit. With the
    ``timeseries`` (its rows are the probe's), right: the contact seen from the ball over the last
    12 time units of the stationary window (:func:`adhesion.waves.ball_frame`), the waves of local
    slip as stripes, with the velocity :func:`adhesion.waves.contact_waves` measures (dashed).
    """
    # numba kernels: 1 s to import, not wanted by `import adhesion.render`
    from adhesion import waves as W

    t = np.asarray(probe["t"], dtype=float)
    ph = np.asarray(probe["phase"])
    x = np.asarray(probe["x"], dtype=float)
    v = np.asarray(probe[component], dtype=float)
    ball_view = timeseries is not None
    fig = Figure(figsize=(18.5 if ball_view else 12.5, 5))
    axes = fig.subplots(1, 3 if ball_view else 2, gridspec_kw={"wspace": 0.4})
    ax1, ax2 = axes[0], axes[1]
    if ball_view:
        _plot_contact_waves(axes[2], probe, timeseries, component, phase)
    rows = ph == phase
    if rows.sum() < 8:
        rows = np.ones_like(rows, dtype=bool)
    vv = v[rows]
    lim = float(np.nanpercentile(np.abs(vv), 99)) or 1e-12
    im = ax1.imshow(
        vv,
        origin="lower",
        aspect="auto",
        cmap="RdBu_r",
        vmin=-lim,
        vmax=lim,
        extent=(x[0] - 0.5, x[-1] + 0.5, t[rows][0], t[rows][-1]),
        interpolation="nearest",
    )
    fig.colorbar(im, ax=ax1, shrink=0.85, label=f"{component} [a gamma]")
    ax1.set_xlabel("x [a]")
    ax1.set_ylabel("t [1/gamma]")
    ax1.set_title(f"{component} on the line y = (ny-1)/2 ({phase})", fontsize=9)
    try:
        t0, t1 = W.stationary_interval(probe, phase)
        k, om, P = W.space_time_spectrum(t, x, v, window=(t0, t1))
    except ValueError as exc:
        ax2.text(0.5, 0.5, f"no spectrum: {exc}", ha="center", va="center", fontsize=8, transform=ax2.transAxes)
        return _save(fig, path, **WAVES_MARGINS)
    logp = np.log10(P.T + P.max() * 1e-12)
    ax2.imshow(
        logp,
        origin="lower",
        aspect="auto",
        cmap="viridis",
        vmin=float(logp.max()) - 6,
        vmax=float(logp.max()),
        extent=(k[0], k[-1], om[0], om[-1]),
        interpolation="nearest",
    )
    kk = np.linspace(-np.pi, np.pi, 401)
    br = W.model_branches(kk, cfg)
    for b in np.unique(np.round(br, 12), axis=1).T:
        ax2.plot(kk, b, color="w", lw=0.8)
        ax2.plot(kk, -b, color="w", lw=0.8)
    _, hi = W.band_edges(kk, cfg, nky=9)
    ax2.plot(kk, hi, "w--", lw=0.7)
    ax2.plot(kk, -hi, "w--", lw=0.7)
    V = cfg.protocol.velocity
    ax2.plot(kk, kk * V, "w:", lw=0.8)
    ax2.set_xlim(k[0], k[-1])
    ax2.set_ylim(om[0], om[-1])
    ax2.set_xlabel("k [rad/a]")
    ax2.set_ylabel("omega [rad gamma]")
    ax2.set_title(
        f"log10 P(k, omega), t = {t0:.0f}..{t1:.0f}; white: omega0(k) at ky = 0, dashed: band top, dotted: kV",
        fontsize=8,
    )
    return _save(fig, path, **WAVES_MARGINS)


def _plot_contact_waves(ax, probe: dict, timeseries: pd.DataFrame, component: str, phase: str, span: float = 12.0):
    """The ball-frame x-t diagram of the contact (see :func:`plot_waves`) on ``ax``."""
    # numba kernels: 1 s to import, not wanted by `import adhesion.render`
    from adhesion import waves as W

    try:
        a = W.contact_waves(probe, timeseries, component, phase)
        t, xi, v, _, r_c = W.ball_frame(probe, timeseries, component, phase, half_width=a["half_width"] + 6)
    except ValueError as exc:
        ax.text(0.5, 0.5, f"no ball-frame view: {exc}", ha="center", va="center", fontsize=8, transform=ax.transAxes)
        return
    sel = t >= t[-1] - span
    t, v = t[sel], v[sel] - v[sel].mean(axis=0)
    lim = float(np.nanpercentile(np.abs(v), 99)) or 1e-12
    ax.imshow(
        v,
        origin="lower",
        aspect="auto",
        cmap="RdBu_r",
        vmin=-lim,
        vmax=lim,
        extent=(xi[0] - 0.5, xi[-1] + 0.5, t[0], t[-1]),
        interpolation="nearest",
    )
    for edge in (-r_c, r_c):
        ax.axvline(edge, color="k", lw=0.6, ls=":")
    ax.set_xlim(xi[0] - 0.5, xi[-1] + 0.5)
    ax.set_xlabel("x - X [a] (ball frame; dotted: contact radius)")
    ax.set_ylabel("t [1/gamma]")
    if a["resolved"] and a["coherent"]:
        c = a["velocity"]
        x0 = xi[-1] - 2 if c < 0 else xi[0] + 2
        tt = np.array([t[0], t[-1]])
        ax.plot(x0 + c * (tt - t[0]), tt, "k--", lw=0.9)
        ax.set_title(
            f"waves of local slip: {c:+.2f} a gamma = {a['speed_over_drive']:.0f} V, "
            f"{100 * a['rearward_share']:.0f} % running rear-ward",
            fontsize=8,
        )
    else:
        ax.set_title(
            f"no coherent slip waves resolved with the probe every {a['probe_interval']:.2g}\n"
            "(the defaults' need run.sample_every <= 4)",
            fontsize=8,
        )
