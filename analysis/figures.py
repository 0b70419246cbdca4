"""The experiment figures of the lattice seed (section 3.1): Fig. 2's six panels and a Fig. 3 zoom.

- :func:`figure2`: F_N, F_x, A, p, tau, mu against time, one line per run (several runs overlaid,
  as the seed overlays d0 = 0 ... 1 mm), with each run's tau0 plateaus and reversals marked.
- :func:`figure3`: F_x, A and tau over a time window with numbered dashed lines at the snapshot
  times, beside the numbered change overlays (red = came into contact, blue = left).
- :func:`area_figure`: what ``contactlab frames`` measured: area, edges, areas gained and lost.

All functions write a PNG atomically and return its path; matplotlib runs headless (Agg).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from contactlab.errors import InputError

__all__ = ["figure2", "figure3", "area_figure", "default_zoom"]

_PANELS = [
    ("FN_N", "$F_N$ (N)", "(a)"),
    ("Fx_N", "$F_x$ (N)", "(b)"),
    ("A_mm2", "$A$ (mm$^2$)", "(c)"),
    ("p_MPa", "$p = F_N/A$ (MPa)", "(d)"),
    ("tau_MPa", r"$\tau = F_x/A$ (MPa)", "(e)"),
    ("mu", r"$\mu = |F_x|/F_N$", "(f)"),
]


def _figure(figsize):
    from matplotlib.figure import Figure

    return Figure(figsize=figsize, dpi=110, layout="constrained")


def _save(fig, path: str | Path) -> Path:
    # contactlab.rundir (subprocess, platform, ...): 45 ms to import, not wanted by `import analysis.figures`
    from contactlab.rundir import save_figure

    return save_figure(fig, path, dpi=fig.dpi)


def _tscale(unit: str) -> tuple[float, str]:
    return (60.0, "t (min)") if unit == "min" else (1.0, "t (s)")


def figure2(
    runs: Sequence[tuple[str, pd.DataFrame, dict | None]],
    path: str | Path,
    time_unit: str = "s",
    title: str = "",
    lattice_units: bool = False,
) -> Path:
    """Fig. 2 of the lattice seed: six panels over time, every run overlaid.

    runs: (label, curves, summary or None); curves with the ``curves.csv`` columns. A summary
    adds its tau0 plateaus (dashed, panel e) and reversal times (dotted, all panels).
    """
    fig = _figure((12, 7.2))
    axes = fig.subplots(2, 3, sharex=True).ravel()
    div, xlabel = _tscale(time_unit)
    cmap = __import__("matplotlib").colormaps["viridis"]
    n = max(1, len(runs))
    for k, (label, df, summary) in enumerate(runs):
        color = cmap(0.85 * k / max(1, n - 1)) if n > 1 else "C0"
        t = df["t_s"].to_numpy(float) / div
        for ax, (col, _, _) in zip(axes, _PANELS, strict=True):
            y = df[col].to_numpy(float)
            if col == "mu":
                y = np.where(np.abs(y) < 50, y, np.nan)  # mu blows up where F_N ~ 0: keep the axis useful
            ax.plot(t, y, lw=1.0, color=color, label=label or None)
        if summary:
            for ph in summary.get("phases", []):
                t0, t1 = ph["plateau_t_s"]
                if np.isfinite(ph["tau0_MPa"]) and np.isfinite(t0):
                    axes[4].hlines(ph["tau0_MPa"], t0 / div, t1 / div, colors="k", linestyles="--", lw=0.8)
                if np.isfinite(ph.get("stiction_time_s", np.nan)):
                    axes[1].plot(ph["stiction_time_s"] / div, ph["stiction_peak_N"], "v", color=color, ms=5)
            for tr in summary.get("reversal_times_s", []):
                for ax in axes:
                    ax.axvline(tr / div, color=color, ls=":", lw=0.8)
    for ax, (_, lab, tag) in zip(axes, _PANELS, strict=True):
        if lattice_units and not lab.startswith(r"$\mu"):
            lab = lab.split(" (")[0] + " (lattice units)"
        ax.set_ylabel(lab)
        ax.text(0.02, 0.94, tag, transform=ax.transAxes, va="top", fontweight="bold")
        ax.grid(alpha=0.3)
    for ax in axes[3:]:
        ax.set_xlabel(r"t (1/$\gamma$)" if lattice_units else xlabel)
    if any(label for label, _, _ in runs):
        axes[2].legend(fontsize=8, loc="best")
    if title:
        fig.suptitle(title)
    return _save(fig, path)


def default_zoom(curves: pd.DataFrame, summary: dict | None, fraction: float = 0.12) -> tuple[float, float]:
    """A window in the first sliding phase's stationary part: three stick-slip periods, or else
    about ``fraction`` of the phase."""
    if summary and summary.get("phases"):
        ph = summary["phases"][0]
        a, b = ph["plateau_t_s"]
        if not (np.isfinite(a) and np.isfinite(b)) or b <= a:
            a, b = ph["t_start_s"], ph["t_end_s"]
        span = (b - a) * fraction / 0.5
        periods = [ph.get(k, {}).get("period_s", np.nan) for k in ("stick_slip_A", "stick_slip_Fx")]
        periods = [p for p in periods if np.isfinite(p)]
        if ph.get("stick_slip") and periods:  # three periods of the stick-slip
            span = min(b - a, 3.0 * max(periods))
        mid = a + 0.35 * (b - a)
        return float(mid), float(min(b, mid + span))
    t = curves["t_s"].to_numpy(float)
    return float(t[0]), float(t[0] + fraction * (t[-1] - t[0]))


def figure3(
    curves: pd.DataFrame,
    path: str | Path,
    window: tuple[float, float] | None = None,
    snapshots: Sequence[tuple[float, np.ndarray | str | Path]] = (),
    summary: dict | None = None,
    time_unit: str = "s",
) -> Path:
    """Fig. 3 of the lattice seed: F_x, A, tau zoomed on ``window`` (s), numbered change snapshots.

    snapshots: (time s, BGR image or PNG path) of change overlays; each gets a number, shown as a
    dashed line on the curves and above its picture.
    """
    import cv2

    if window is None:
        window = default_zoom(curves, summary)
    t0, t1 = window
    sel = (curves["t_s"] >= t0) & (curves["t_s"] <= t1)
    df = curves.loc[sel]
    div, xlabel = _tscale(time_unit)
    snaps = [(t, s) for t, s in snapshots if t0 <= t <= t1][:8]
    ncol = 2 if snaps else 1
    fig = _figure((11 if snaps else 7, 7))
    gs = fig.add_gridspec(3, ncol, width_ratios=[1.4, 1] if snaps else [1])
    axes = [fig.add_subplot(gs[i, 0]) for i in range(3)]
    for ax, (col, lab) in zip(
        axes, [("Fx_N", "$F_x$ (N)"), ("A_mm2", "$A$ (mm$^2$)"), ("tau_MPa", r"$\tau$ (MPa)")], strict=True
    ):
        ax.plot(df["t_s"] / div, df[col], lw=1.0, color="C0")
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
        for k, (ts, _) in enumerate(snaps, start=1):
            ax.axvline(ts / div, color="0.3", ls="--", lw=0.8)
            if ax is axes[0]:
                ax.text(ts / div, 1.01, str(k), transform=ax.get_xaxis_transform(), ha="center", va="bottom")
    axes[-1].set_xlabel(xlabel)
    if snaps:
        nr = int(np.ceil(len(snaps) / 2))
        sub = gs[:, 1].subgridspec(nr, 2)
        for k, (ts, img) in enumerate(snaps):
            ax = fig.add_subplot(sub[k // 2, k % 2])
            pic = cv2.imread(str(img)) if not isinstance(img, np.ndarray) else img
            if pic is not None:
                ax.imshow(pic[..., ::-1] if pic.ndim == 3 else pic, cmap="gray")
            ax.set_title(f"{k + 1}: t = {ts / div:.4g}", fontsize=8)
            ax.axis("off")
    fig.suptitle("contact changes: red came into contact, blue left it" if snaps else "zoom")
    return _save(fig, path)


def area_figure(table: pd.DataFrame, path: str | Path, time_unit: str = "s") -> Path:
    """Area, leading/trailing edges and the areas gained / lost per frame (``contactlab frames``)."""
    div, xlabel = _tscale(time_unit)
    mm = table["area_mm2"].notna().any()
    fig = _figure((8, 7))
    ax = fig.subplots(3, 1, sharex=True)
    t = table["t_s"] / div
    ax[0].plot(t, table["area_mm2" if mm else "area_px"], ".-", ms=2, lw=0.8)
    ax[0].set_ylabel("A (mm$^2$)" if mm else "A (px)")
    bad = ~table["ok"].astype(bool)
    if bad.any():
        ax[0].plot(t[bad], np.zeros(int(bad.sum())), "rx", label=f"{int(bad.sum())} bad frames")
        ax[0].legend(fontsize=8)
    u = "mm" if mm else "px"
    ax[1].plot(t, table[f"lead_{u}"], lw=0.8, label="leading edge")
    ax[1].plot(t, table[f"trail_{u}"], lw=0.8, label="trailing edge")
    ax[1].plot(t, table[f"centroid_x_{u}"], lw=0.8, ls="--", label="centroid x")
    ax[1].set_ylabel(f"x ({u})")
    ax[1].legend(fontsize=8)
    unit2 = "mm2" if mm else "px"
    ax[2].plot(t, table[f"came_{unit2}"], color="r", lw=0.8, label="came into contact")
    ax[2].plot(t, table[f"left_{unit2}"], color="b", lw=0.8, label="left contact")
    ax[2].set_ylabel("changed area (" + ("mm$^2$" if mm else "px") + ")")
    ax[2].legend(fontsize=8)
    ax[2].set_xlabel(xlabel)
    for a in ax:
        a.grid(alpha=0.3)
    return _save(fig, path)


def snapshots_from_changes(frames_dir: str | Path, window: tuple[float, float], n: int = 6) -> list[tuple[float, Path]]:
    """Up to n change overlays of a ``frames`` output directory inside window, evenly picked."""
    d = Path(frames_dir)
    area = d / "area.csv"
    if not area.is_file():
        raise InputError(f"--changes {d}: no area.csv (is it a `contactlab frames` output directory?)")
    tab = pd.read_csv(area)
    items = []
    for r in tab.itertuples():
        p = d / "changes" / f"change_{int(r.frame):06d}.png"
        if window[0] <= r.t_s <= window[1] and p.is_file():
            items.append((float(r.t_s), p))
    if len(items) > n:
        idx = [round(i * (len(items) - 1) / (n - 1)) for i in range(n)]
        items = [items[i] for i in idx]
    return items
