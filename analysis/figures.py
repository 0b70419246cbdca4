"""The experiment figures of the lattice seed (section 3.1): Fig. 2's six panels and a Fig. 3 zoom.

- :func:`figure2`: F_N, F_x, A, p, tau, mu against time, one line per run (several runs overlaid,
  as the seed overlays d0 = 0 ... 1 mm), with each run's tau0 plateaus and reversals marked.
- :func:`figure3`: F_x, A and tau over a time window with numbered dashed lines at the snapshot
  times, beside the numbered change overlays (red = came into contact, blue = left).
- :func:`friction_figure`: mu against F_N and F_x against the sliding distance, the static
  (peak) and kinetic (stationary) friction of each sliding phase marked.
- :func:`area_figure`: what ``contactlab frames`` measured: area, edges, areas gained and lost.

All functions write a PNG atomically and return its path; matplotlib runs headless (Agg).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from contactlab.errors import InputError

__all__ = ["figure2", "figure3", "friction_figure", "area_figure", "default_zoom"]

_PANELS = [
    ("FN_N", "$F_N$ (N)", "(a)"),
    ("Fx_N", "$F_x$ (N)", "(b)"),
    ("A_mm2", "$A$ (mm$^2$)", "(c)"),
    ("p_MPa", "$p = F_N/A$ (MPa)", "(d)"),
    ("tau_MPa", r"$\tau = F_x/A$ (MPa)", "(e)"),
    ("mu", r"$\mu = |F_x|/F_N$ (-)", "(f)"),
]

#: the lattice's units of each panel (a = k1 = m = 1)
_LATTICE_UNITS = {"FN_N": "k$_1$a", "Fx_N": "k$_1$a", "A_mm2": "a$^2$", "p_MPa": "k$_1$/a", "tau_MPa": "k$_1$/a"}
#: the lattice's time unit, as its configuration names it (adhesion.config: 1/gamma, gamma = 1 by default)
LATTICE_TIME = r"t (1/$\gamma$)"


def _figure(figsize):
    from matplotlib.figure import Figure

    return Figure(figsize=figsize, dpi=110, layout="constrained")


def _save(fig, path: str | Path) -> Path:
    # contactlab.rundir (subprocess, platform, ...): 45 ms to import, not wanted by `import analysis.figures`
    from contactlab.rundir import save_figure

    return save_figure(fig, path, dpi=fig.dpi)


def _tscale(unit: str) -> tuple[float, str]:
    return (60.0, "t (min)") if unit == "min" else (1.0, "t (s)")


def _figure_legend(fig, axes, ncol: int = 6) -> None:
    """One legend above the panels with every label drawn in them, once each."""
    handles: dict[str, object] = {}
    for ax in axes:
        for h, lab in zip(*ax.get_legend_handles_labels(), strict=True):
            handles.setdefault(lab, h)
    if handles:
        fig.legend(list(handles.values()), list(handles), loc="outside upper center", ncol=min(ncol, len(handles)))


def figure2(
    runs: Sequence[tuple[str, pd.DataFrame, dict | None]],
    path: str | Path,
    time_unit: str = "s",
    title: str = "",
    lattice_units: bool = False,
) -> Path:
    """Fig. 2 of the lattice seed: six panels over time, every run overlaid.

    runs: (label, curves, summary or None); curves with the ``curves.csv`` columns. A summary
    adds its tau0 plateaus (dashed, panel e), its static friction peaks (triangles, panel b) and
    reversal times (dotted, all panels); one legend above the panels names them all.
    """
    fig = _figure((12, 7.6))
    axes = fig.subplots(2, 3, sharex=True).ravel()
    div, xlabel = _tscale(time_unit)
    cmap = __import__("matplotlib").colormaps["viridis"]
    n = max(1, len(runs))
    for k, (label, df, summary) in enumerate(runs):
        color = cmap(0.85 * k / max(1, n - 1)) if n > 1 else "C0"
        name = label or "measured"
        t = df["t_s"].to_numpy(float) / div
        for ax, (col, _, _) in zip(axes, _PANELS, strict=True):
            y = df[col].to_numpy(float)
            if col == "mu":
                y = np.where(np.abs(y) < 50, y, np.nan)  # mu blows up where F_N ~ 0: keep the axis useful
            ax.plot(t, y, lw=1.0, color=color, label=name)
        if summary:
            for ph in summary.get("phases", []):
                t0, t1 = ph["plateau_t_s"]
                if np.isfinite(ph["tau0_MPa"]) and np.isfinite(t0):
                    axes[4].hlines(ph["tau0_MPa"], t0 / div, t1 / div, colors="k", linestyles="--", lw=1.0,
                                   label=r"$\tau_0$ plateau (kinetic)")  # fmt: skip
                if np.isfinite(ph.get("stiction_time_s", np.nan)):
                    axes[1].plot(ph["stiction_time_s"] / div, ph["stiction_peak_N"], "v", color=color, ms=6,
                                 mec="k", label="static friction (peak)")  # fmt: skip
            for tr in summary.get("reversal_times_s", []):
                for ax in axes:
                    ax.axvline(tr / div, color=color, ls=":", lw=0.9, label="reversal")
    for ax, (col, lab, tag) in zip(axes, _PANELS, strict=True):
        if lattice_units and col in _LATTICE_UNITS:
            lab = lab.split(" (")[0] + f" ({_LATTICE_UNITS[col]})"
        ax.set_ylabel(lab)
        ax.text(0.02, 0.94, tag, transform=ax.transAxes, va="top", fontweight="bold")
        ax.grid(alpha=0.3)
    for ax in axes[3:]:
        ax.set_xlabel(LATTICE_TIME if lattice_units else xlabel)
    _figure_legend(fig, axes)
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


def _common_crop(pics: Sequence[np.ndarray], margin: float = 0.15) -> tuple[slice, slice] | None:
    """One crop for a sequence of change maps (BGR): the box of everything that is not the plain
    background (the spot, red and blue changes) in any of them, with ``margin`` of its size
    around; None when the pictures differ in size or show nothing."""
    if not pics or len({p.shape[:2] for p in pics}) != 1:
        return None
    keep = np.zeros(pics[0].shape[:2], dtype=bool)
    for p in pics:
        q = p.astype(float) if p.ndim == 3 else np.repeat(p[..., None].astype(float), 3, axis=2)
        grey = q.mean(axis=2)
        colour = q.max(axis=2) - q.min(axis=2) > 60  # red, blue
        dark_or_bright = np.abs(grey - np.median(grey)) > 0.25 * max(float(np.median(grey)), 1.0)
        keep |= colour | dark_or_bright
    rows, cols = np.flatnonzero(keep.any(axis=1)), np.flatnonzero(keep.any(axis=0))
    if rows.size == 0 or cols.size == 0:
        return None
    h, w = keep.shape
    mr, mc = int(margin * (rows[-1] - rows[0] + 1)), int(margin * (cols[-1] - cols[0] + 1))
    return (
        slice(max(rows[0] - mr, 0), min(rows[-1] + mr + 1, h)),
        slice(max(cols[0] - mc, 0), min(cols[-1] + mc + 1, w)),
    )


def _scale_bar(ax, px_per_mm: float, width_px: int) -> None:
    """A white-on-black bar of a round length in mm at the lower left of a picture."""
    target = 0.25 * width_px / px_per_mm
    length = float(10 ** np.floor(np.log10(target)))
    for f in (5.0, 2.0):
        if f * length <= target:
            length *= f
            break
    L = length * px_per_mm
    x0, y0 = 0.06 * width_px, ax.get_ylim()[0] - 0.06 * abs(ax.get_ylim()[0] - ax.get_ylim()[1])
    ax.plot([x0, x0 + L], [y0, y0], color="w", lw=3, solid_capstyle="butt", gid="guide")
    ax.text(x0 + L / 2, y0, f"{length:g} mm", color="w", ha="center", va="bottom", fontsize=8)


def figure3(
    curves: pd.DataFrame,
    path: str | Path,
    window: tuple[float, float] | None = None,
    snapshots: Sequence[tuple[float, np.ndarray | str | Path]] = (),
    summary: dict | None = None,
    time_unit: str = "s",
    px_per_mm: float | None = None,
) -> Path:
    """Fig. 3 of the lattice seed: F_x, A, tau zoomed on ``window`` (s), numbered change snapshots.

    snapshots: (time s, BGR image or PNG path) of change overlays; each gets a number, shown as a
    dashed line on the curves and above its picture with its time and the sliding direction (an
    arrow, from the phase at that time); all pictures on one crop, with a scale bar when
    ``px_per_mm`` is given; a legend says what red and blue are.
    """
    import cv2
    from matplotlib.patches import Patch

    if window is None:
        window = default_zoom(curves, summary)
    t0, t1 = window
    sel = (curves["t_s"] >= t0) & (curves["t_s"] <= t1)
    df = curves.loc[sel]
    div, xlabel = _tscale(time_unit)
    snaps = [(t, s) for t, s in snapshots if t0 <= t <= t1][:8]
    ncol = 2 if snaps else 1
    fig = _figure((11 if snaps else 7, 7.4))
    gs = fig.add_gridspec(3, ncol, width_ratios=[1.4, 1] if snaps else [1])
    axes = [fig.add_subplot(gs[0, 0])]
    axes += [fig.add_subplot(gs[i, 0], sharex=axes[0]) for i in (1, 2)]
    for ax, (col, lab) in zip(
        axes, [("Fx_N", "$F_x$ (N)"), ("A_mm2", "$A$ (mm$^2$)"), ("tau_MPa", r"$\tau = F_x/A$ (MPa)")], strict=True
    ):
        ax.plot(df["t_s"] / div, df[col], lw=1.0, color="C0", label=lab.split(" (")[0])
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
        for k, (ts, _) in enumerate(snaps, start=1):
            ax.axvline(ts / div, color="0.3", ls="--", lw=0.8, label="snapshot (numbered)")
            if ax is axes[0]:
                ax.text(ts / div, 1.01, str(k), transform=ax.get_xaxis_transform(), ha="center", va="bottom")
        if snaps:
            ax.legend(loc="upper right", fontsize=8, handles=ax.get_legend_handles_labels()[0][:2])
    for ax in axes[:-1]:
        ax.tick_params(labelbottom=False)
    axes[-1].set_xlabel(xlabel)
    if snaps:
        pics = [cv2.imread(str(img)) if not isinstance(img, np.ndarray) else img for _, img in snaps]
        crop = _common_crop([p for p in pics if p is not None])
        phase = curves["phase"].to_numpy(object) if "phase" in curves.columns else None
        tt = curves["t_s"].to_numpy(float)
        nr = int(np.ceil(len(snaps) / 2))
        sub = gs[:, 1].subgridspec(nr, 2)
        for k, ((ts, _), pic) in enumerate(zip(snaps, pics, strict=True)):
            ax = fig.add_subplot(sub[k // 2, k % 2])
            ax.axis("off")
            if pic is None:
                continue
            if crop is not None:
                pic = pic[crop]
            ax.imshow(pic[..., ::-1] if pic.ndim == 3 else pic, cmap="gray")
            where = ""
            if phase is not None and tt.size:
                ph = str(phase[int(np.clip(np.searchsorted(tt, ts), 0, tt.size - 1))])
                where = {"slide": "  sliding \u2192", "return": "  sliding \u2190"}.get(ph, f"  ({ph})")
            ax.set_title(f"{k + 1}: t = {ts / div:.4g} {xlabel[3:-1]}{where}", fontsize=8)
            if px_per_mm:
                _scale_bar(ax, px_per_mm, pic.shape[1])
        fig.legend(
            handles=[Patch(color="red", label="came into contact"), Patch(color="blue", label="left contact")],
            loc="outside lower right", ncol=2,
        )  # fmt: skip
        fig.suptitle("contact changes against snapshot 1 (one crop for all)")
    else:
        fig.suptitle(f"zoom on t = {t0 / div:.4g} to {t1 / div:.4g} {xlabel[3:-1]}")
    return _save(fig, path)


def friction_figure(
    runs: Sequence[tuple[str, pd.DataFrame, dict | None]],
    path: str | Path,
    velocity: float | None = None,
    lattice_units: bool = False,
) -> Path:
    """What a tribologist reads first: (a) mu against F_N over every sliding phase (the
    stationary plateau's points, the static peak marked), (b) F_x against the sliding distance
    (velocity x time since the phase began; without a ``velocity`` (mm/s) against that time),
    with the static friction peak and the kinetic (stationary) level of each phase.
    """
    fig = _figure((11, 4.4))
    ax_mu, ax_fx = fig.subplots(1, 2)
    fu, lu = ("k$_1$a", "a") if lattice_units else ("N", "mm")
    tu = r"1/$\gamma$" if lattice_units else "s"
    markers = "o^sDv<>"
    for k, (label, df, summary) in enumerate(runs):
        t = df["t_s"].to_numpy(float)
        Fx = df["Fx_N"].to_numpy(float)
        FN = df["FN_N"].to_numpy(float)
        for j, ph in enumerate((summary or {}).get("phases", [])):
            c = f"C{(k * 2 + j) % 10}"
            name = f"{label + ': ' if label else ''}{ph['phase']}"
            inside = (t >= ph["t_start_s"]) & (t <= ph["t_end_s"])
            a, b = ph["plateau_t_s"]
            plat = inside & (t >= a) & (t <= b) if np.isfinite(a) and np.isfinite(b) else inside
            mu = np.abs(Fx) / FN
            ok = plat & np.isfinite(mu) & (np.abs(mu) < 50)
            step = max(1, int(ok.sum() // 400))
            ax_mu.plot(FN[ok][::step], mu[ok][::step], markers[j % len(markers)], ms=3, alpha=0.5, color=c,
                       label=f"{name}, kinetic (plateau)")  # fmt: skip
            s = (t[inside] - ph["t_start_s"]) * (velocity if velocity else 1.0)
            ax_fx.plot(s, np.abs(Fx[inside]), lw=0.8, color=c, label=f"{name}: |F$_x$|")
            peak, tp = ph.get("stiction_peak_N", np.nan), ph.get("stiction_time_s", np.nan)
            if np.isfinite(peak) and np.isfinite(tp):
                i = int(np.argmin(np.abs(t - tp)))
                if FN[i] > 0:
                    ax_mu.plot(FN[i], abs(peak) / FN[i], "*", ms=12, mec="k", color=c, label=f"{name}, static (peak)")
                ax_fx.plot((tp - ph["t_start_s"]) * (velocity if velocity else 1.0), abs(peak), "v", ms=8, mec="k",
                           color=c, label=f"{name}: static friction (peak)")  # fmt: skip
            kin = ph.get("Fx_stationary_N", np.nan)
            if np.isfinite(kin):
                ax_fx.axhline(abs(kin), color=c, ls="--", lw=1.0, label=f"{name}: kinetic friction (stationary)")
    ax_mu.set_xlabel(f"$F_N$ ({fu})")
    ax_mu.set_ylabel(r"$\mu = |F_x|/F_N$ (-)")
    ax_mu.set_title("(a) friction coefficient against the normal force")
    ax_fx.set_xlabel(f"sliding distance ({lu})" if velocity else f"time since the phase began ({tu})")
    ax_fx.set_ylabel(f"$|F_x|$ ({fu})")
    ax_fx.set_title("(b) friction force against " + ("the sliding distance" if velocity else "time"))
    for ax in (ax_mu, ax_fx):
        ax.grid(alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=8, loc="best")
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
