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
    """The protocol's phases as bands, each labelled with its phase (one legend entry a phase)."""
    if ts.empty:
        return
    ph = ts["phase"].to_numpy()
    t = ts["t"].to_numpy()
    start = 0
    for i in range(1, len(ph) + 1):
        if i == len(ph) or ph[i] != ph[start]:
            ax.axvspan(t[start], t[min(i, len(t) - 1)], color=PHASE_COLORS.get(ph[start], "white"), lw=0, zorder=0,
                       label=f"phase: {str(ph[start]).replace('_', '-')}")  # fmt: skip
            start = i


def _figure_legend(fig: Figure, axes, **kwargs) -> None:
    """One legend for the whole figure: every label drawn in ``axes``, once each."""
    handles: dict[str, object] = {}
    for ax in axes:
        for h, lab in zip(*ax.get_legend_handles_labels(), strict=True):
            handles.setdefault(lab, h)
    if handles:
        fig.legend(list(handles.values()), list(handles), **kwargs)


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
    fig = Figure(figsize=(9, 10.6))
    axes = fig.subplots(5, 1, sharex=True)
    t = ts["t"]
    spec = [
        ("Fx", "F_x [k1 a]", "F_x (on the ball, > 0 resists sliding)"),
        ("FN", "F_N [k1 a]", "F_N (> 0 pushes the ball up)"),
        ("A", "A [a^2]", "A (contact area)"),
        ("tau", "tau = F_x/A [k1/a]", "tau = F_x/A"),
        ("mu", "mu = F_x/F_N [-]", "mu = F_x/F_N"),
    ]
    for ax, (col, lab, name) in zip(axes, spec, strict=True):
        _phases(ax, ts)
        ax.plot(t, ts[col], lw=0.9, color="k", label=name if col != "A" else "A (contact area, black)")
        if col == "A":
            ax.plot(t, ts["A_adh"], lw=0.9, color="tab:red", label="A_adh (glued area, red)")
        if col == "mu":
            m = ts["mu"].to_numpy(dtype=float)
            fin = m[np.isfinite(m)]
            if fin.size:
                lo, hi = np.percentile(fin, [2, 98])
                pad = 0.1 * (hi - lo + 1e-12)
                ax.set_ylim(lo - pad, hi + pad)
        ax.axhline(0, color="0.5", lw=0.5, gid="guide")
        ax.set_ylabel(lab)
        ax.text(0.01, 0.92, name if col != "A" else "A (black), A_adh (glued, red)", transform=ax.transAxes,
                va="top", fontsize=8)  # fmt: skip
    axes[-1].set_xlabel("t [1/gamma]")
    if title:
        axes[0].set_title(title)
    _figure_legend(fig, axes, loc="lower center", ncol=4, fontsize=8, bbox_to_anchor=(0.5, 0.0))
    return _save(fig, path, left=0.1, right=0.97, top=0.96, bottom=0.12, hspace=0.12)


def _window(snap: dict, X: float, Y: float, half: int) -> tuple[slice, slice, np.ndarray, np.ndarray]:
    ny, nx = snap["uz"].shape
    i0, i1 = max(int(X) - half, 0), min(int(X) + half + 1, nx)
    j0, j1 = max(int(Y) - half, 0), min(int(Y) + half + 1, ny)
    return slice(j0, j1), slice(i0, i1), np.arange(i0, i1), np.arange(j0, j1)


def _colored_line(ax, x, y, c, cmap, vmin, vmax, norm=None):
    pts = np.column_stack([x, y]).reshape(-1, 1, 2)
    seg = np.concatenate([pts[:-1], pts[1:]], axis=1)
    lc = LineCollection(seg, cmap=cmap, norm=norm)
    lc.set_array(np.asarray(c[:-1], dtype=float))
    if norm is None:
        lc.set_clim(vmin, vmax)
    lc.set_linewidth(2.0)
    ax.add_collection(lc)
    ax.set_xlim(x.min(), x.max())
    if np.isfinite(y).any():
        lo, hi = np.nanmin(y), np.nanmax(y)
        ax.set_ylim(lo - 0.1 * (hi - lo + 1e-9), hi + 0.1 * (hi - lo + 1e-9))
    return lc


#: the adhesion state of a surface node: its colour and name (maps.png (c) and (e))
STATES = (("#d9d9d9", "free"), ("#4c9be8", "in contact"), ("#d1495b", "glued"))


def _states():
    """(colour map, norm, legend handles) of the three adhesion states."""
    from matplotlib.colors import BoundaryNorm, ListedColormap
    from matplotlib.patches import Patch

    cmap = ListedColormap([c for c, _ in STATES], name="adhesion_states")
    return cmap, BoundaryNorm([-0.5, 0.5, 1.5, 2.5], 3), [Patch(color=c, label=n) for c, n in STATES]


def draw_maps(fig: Figure, snap: dict, X: float, Y: float, half: int, title: str = "") -> None:
    """Fig. 6 layout on ``fig``: (a) v_x, (b) z, (c) v_x(x) section, (d) z(x) section, (e) adhesion, (f) mu.

    Signed fields on a diverging map centred on 0, the height on a sequential one, the adhesion
    state (free, in contact, glued) in three colours with their legend; x, y in a."""
    sj, si, xs, ys = _window(snap, X, Y, half)
    ext = (xs[0] - 0.5, xs[-1] + 0.5, ys[0] - 0.5, ys[-1] + 0.5)
    axs = fig.subplots(3, 2)
    vx = snap["vx"][sj, si]
    z = snap["uz"][sj, si]
    glued = snap["glued"][sj, si].astype(float) + snap["contact"][sj, si].astype(float)
    mu = snap["mu_local"][sj, si].astype(float)
    states, state_norm, state_handles = _states()
    vlim = float(np.nanpercentile(np.abs(vx), 99.5)) or 1e-9
    im = axs[0, 0].imshow(vx, origin="lower", extent=ext, cmap="RdBu_r", vmin=-vlim, vmax=vlim)
    fig.colorbar(im, ax=axs[0, 0], shrink=0.8, label="v_x [a gamma]")
    axs[0, 0].set_title("(a) velocity v_x", fontsize=9)
    im = axs[0, 1].imshow(z, origin="lower", extent=ext, cmap="viridis")
    fig.colorbar(im, ax=axs[0, 1], shrink=0.8, label="z [a]")
    axs[0, 1].set_title("(b) height z", fontsize=9)
    jc = int(round(Y)) - ys[0]
    jc = min(max(jc, 0), len(ys) - 1)
    lc = _colored_line(axs[1, 0], xs.astype(float), vx[jc], glued[jc], states, 0, 2, norm=state_norm)
    lc.set_gid("states")
    axs[1, 0].legend(handles=state_handles, fontsize=8, loc="lower right", title="adhesion state", title_fontsize=8)
    axs[1, 0].set_title("(c) v_x(x) on the line y = Y, colour: adhesion state", fontsize=9)
    axs[1, 0].set(xlabel="x [a]", ylabel="v_x [a gamma]")
    mul = np.nan_to_num(mu[jc], nan=0.0)
    mlim = float(np.nanpercentile(np.abs(mu), 95)) if np.isfinite(mu).any() else 1.0
    mlim = mlim if mlim > 0 else 1.0
    axs[1, 1].plot(xs, z[jc], color="0.75", lw=3.5, zorder=0, gid="guide")  # under the line where mu ~ 0 is white
    lc = _colored_line(axs[1, 1], xs.astype(float), z[jc], mul, "RdBu_r", -mlim, mlim)
    fig.colorbar(lc, ax=axs[1, 1], shrink=0.8, label="local mu [-]")
    axs[1, 1].set_title("(d) z(x) on the line y = Y, colour: local mu", fontsize=9)
    axs[1, 1].set(xlabel="x [a]", ylabel="z [a]")
    im = axs[2, 0].imshow(glued, origin="lower", extent=ext, cmap=states, norm=state_norm, interpolation="nearest")
    im.set_gid("states")
    axs[2, 0].legend(handles=state_handles, fontsize=8, loc="upper right", title="adhesion state", title_fontsize=8)
    axs[2, 0].set_title("(e) adhesion state of each surface node", fontsize=9)
    im = axs[2, 1].imshow(mu, origin="lower", extent=ext, cmap="RdBu_r", vmin=-mlim, vmax=mlim)
    fig.colorbar(im, ax=axs[2, 1], shrink=0.8, label="local mu = -f_x/f_z [-]")
    axs[2, 1].set_title("(f) local mu", fontsize=9)
    for ax in (axs[0, 0], axs[0, 1], axs[2, 0], axs[2, 1]):
        ax.set(xlabel="x [a]", ylabel="y [a]")
    if title:
        fig.suptitle(title, fontsize=10)


def plot_maps(snap: dict, X: float, Y: float, half: int, path: Path, title: str = "") -> Path:
    fig = Figure(figsize=(10, 11))
    draw_maps(fig, snap, X, Y, half, title)
    return _save(fig, path, left=0.09, right=0.97, top=0.93, bottom=0.05, hspace=0.35, wspace=0.3)


def plot_sequence(snaps: list[dict], positions: list[tuple[float, float]], half: int, path: Path) -> Path:
    """The contact region (height, glued nodes outlined) at equal intervals (Fig. 9): one colour
    scale for all (its bar at the right), the time and phase over each panel, x and y in a."""
    from matplotlib.lines import Line2D

    n = len(snaps)
    cols = min(n, 4)
    rows = int(math.ceil(n / cols))
    fig = Figure(figsize=(3.4 * cols + 1.2, 3.1 * rows + 0.6))
    axs = np.atleast_1d(fig.subplots(rows, cols, squeeze=False)).ravel()
    zmin = min(float(s["uz"].min()) for s in snaps)
    zmax = max(float(s["uz"].max()) for s in snaps)
    im = None
    for ax, s, (X, Y) in zip(axs, snaps, positions, strict=False):
        sj, si, xs, ys = _window(s, X, Y, half)
        ext = (xs[0] - 0.5, xs[-1] + 0.5, ys[0] - 0.5, ys[-1] + 0.5)
        im = ax.imshow(s["uz"][sj, si], origin="lower", extent=ext, cmap="viridis", vmin=zmin, vmax=zmax)
        g = s["glued"][sj, si]
        if g.any():
            ax.contour(xs, ys, g, levels=[0.5], colors="white", linewidths=0.8).set_gid("guide")
        c = s["contact"][sj, si]
        if c.any():
            ax.contour(xs, ys, c, levels=[0.5], colors="k", linewidths=0.6).set_gid("guide")
        ax.set_title(f"t = {s['t']:.1f} 1/gamma ({s['phase']})", fontsize=8)
        ax.set(xlabel="x [a]", ylabel="y [a]")
    for ax in axs[n:]:
        ax.axis("off")
    if im is not None:
        fig.colorbar(im, ax=list(axs[:n]), shrink=0.8, label="height z [a]")
    fig.legend(
        handles=[Line2D([], [], color="k", lw=0.8, label="contact edge"),
                 Line2D([], [], color="w", lw=1.2, label="glued edge", path_effects=None)],
        loc="lower left", ncol=2, fontsize=8, facecolor="0.6",
    )  # fmt: skip
    fig.suptitle("contact region: height z (colour), contact edge (black), glued edge (white)", fontsize=9)
    return _save(fig, path, left=0.06, right=0.86, top=1 - 0.55 / fig.get_figheight(), bottom=0.16, hspace=0.45)


def write_movie(snaps: list[dict], positions: list[tuple[float, float]], half: int, path: Path, fps: int = 8) -> Path:
    """movie.mp4: the Fig. 6 maps, one frame per snapshot (cv2.VideoWriter, mp4v)."""
    import cv2

    writer = None
    with atomic_path(path) as tmp:
        try:
            for s, (X, Y) in zip(snaps, positions, strict=True):
                fig = Figure(figsize=(8, 9), dpi=80)
                canvas = FigureCanvasAgg(fig)
                draw_maps(fig, s, X, Y, half, title=f"t = {s['t']:.1f} 1/gamma ({s['phase']})")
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
    im2 = ax2.imshow(
        logp,
        origin="lower",
        aspect="auto",
        cmap="viridis",
        vmin=float(logp.max()) - 6,
        vmax=float(logp.max()),
        extent=(k[0], k[-1], om[0], om[-1]),
        interpolation="nearest",
    )
    fig.colorbar(im2, ax=ax2, shrink=0.85, label="log10 P(k, omega) [-] (relative)")
    kk = np.linspace(-np.pi, np.pi, 401)
    br = W.model_branches(kk, cfg)
    for b in np.unique(np.round(br, 12), axis=1).T:
        ax2.plot(kk, b, color="w", lw=0.8, label="free waves omega0(k), ky = 0")
        ax2.plot(kk, -b, color="w", lw=0.8, label="free waves omega0(k), ky = 0")
    _, hi = W.band_edges(kk, cfg, nky=9)
    ax2.plot(kk, hi, "w--", lw=0.7, label="top of the band (all ky)")
    ax2.plot(kk, -hi, "w--", lw=0.7, label="top of the band (all ky)")
    V = cfg.protocol.velocity
    ax2.plot(kk, kk * V, "w:", lw=0.8, label="omega = k V (carried with the ball)")
    ax2.set_xlim(k[0], k[-1])
    ax2.set_ylim(om[0], om[-1])
    ax2.set_xlabel("k [rad/a]")
    ax2.set_ylabel("omega [rad gamma]")
    handles = dict(zip(*reversed(ax2.get_legend_handles_labels()), strict=True))
    ax2.legend(list(handles.values()), list(handles), fontsize=8, loc="upper center", facecolor="0.3",
               labelcolor="w", framealpha=0.8)  # fmt: skip
    ax2.set_title(f"spectrum of the stationary slide, t = {t0:.0f}..{t1:.0f} 1/gamma", fontsize=9)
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
    im = ax.imshow(
        v,
        origin="lower",
        aspect="auto",
        cmap="RdBu_r",
        vmin=-lim,
        vmax=lim,
        extent=(xi[0] - 0.5, xi[-1] + 0.5, t[0], t[-1]),
        interpolation="nearest",
    )
    ax.figure.colorbar(im, ax=ax, shrink=0.85, label=f"{component} less its mean [a gamma]")
    for edge in (-r_c, r_c):
        ax.axvline(edge, color="k", lw=0.6, ls=":", label="contact radius")
    ax.set_xlim(xi[0] - 0.5, xi[-1] + 0.5)
    ax.set_xlabel("x - X [a] (the ball's frame)")
    ax.set_ylabel("t [1/gamma]")
    ax.set_title(_contact_waves_title(a), fontsize=8)
    if a["resolved"] and a["coherent"]:
        c = a["velocity"]
        x0 = xi[-1] - 2 if c < 0 else xi[0] + 2
        tt = np.array([t[0], t[-1]])
        ax.plot(x0 + c * (tt - t[0]), tt, "k--", lw=0.9, label=f"measured velocity {c:+.2f} a gamma")
    handles = dict(zip(*reversed(ax.get_legend_handles_labels()), strict=True))
    ax.legend(list(handles.values()), list(handles), fontsize=8, loc="upper right", framealpha=0.7)


def _contact_waves_title(a: dict) -> str:
    """What the ball-frame panel shows, without contradicting itself: coherent pulses and their
    speed; pulses the probe is too coarse to resolve (and the ``run.sample_every`` that would);
    or, with a probe fine enough, that the slip is not organised into coherent pulses."""
    dt = a["probe_interval"]
    if a["resolved"] and a["coherent"]:
        return (
            f"waves of local slip: {a['velocity']:+.2f} a gamma = {a['speed_over_drive']:.0f} V, "
            f"{100 * a['rearward_share']:.0f} % running rear-ward"
        )
    if not a["resolved"]:
        return (
            f"slip pulses not resolved: the probe every {dt:.2g} 1/gamma is longer than\n"
            f"their delay per node ({a['delay_per_node']:.2g}); a smaller run.sample_every resolves them"
        )
    return (
        f"no coherent slip waves: the probe every {dt:.2g} 1/gamma resolves them,\n"
        f"but the local slip is not organised into pulses (semblance {a['semblance']:.2g})"
    )
