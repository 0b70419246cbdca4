"""What ``contactlab compare`` writes: ``compare.csv``, ``summary.json`` and ``compare.png``.

compare.csv: ``problem, quantity, x, fe, lattice, reference`` (docs/outputs.md), then
``depth_mm`` (the depth a profile row is at; for force and contact_radius rows the depth x)
and ``experiment`` (the sample experiment's value where a problem has one); empty where a
column does not apply. compare.png: one row of panels per problem (and per lattice case of
the sphere-block): F(d), a(d), p(r), u_z(r), large-strain points marked.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from contactlab.compare.validity import LINEAR_A_OVER_R

COLUMNS = ["problem", "quantity", "x", "fe", "lattice", "reference", "depth_mm", "experiment"]


def write_csv(path: Path, rows: Sequence[dict[str, Any]]) -> Path:
    """compare.csv (atomic)."""
    from contactlab.rundir import write_csv as _write

    frame = pd.DataFrame(list(rows), columns=COLUMNS)
    return _write(path, frame, index=False)


def write_summary(path: Path, summaries: dict[str, Any]) -> Path:
    """summary.json: one object per problem (strict JSON, null for NaN)."""
    from contactlab.rundir import write_json

    return write_json(path, summaries)


def _profile_line(ax, prof, which: str, label: str, style: str, **kw) -> None:
    y = prof.pressure_MPa if which == "p" else prof.deflection_mm
    ax.plot(prof.r_mm, y, style, label=label, **kw)


def _large_strain(pan: dict[str, Any], lat: Any) -> np.ndarray:
    """Which lattice states of a panel are large-strain points (its ``points``' ``regime``)."""
    n = 0 if lat is None else len(lat.depth_mm)
    pts = pan.get("points") or []
    if len(pts) != n:
        return np.zeros(n, dtype=bool)
    return np.array([p.get("regime") == "large-strain" for p in pts], dtype=bool)


def _point_label(pan: dict[str, Any], j: int) -> str:
    """The lattice profile's legend: its centre pressure's discrepancy with the Cauchy-Born
    prediction beside it, a large-strain point marked with its a/R."""
    pts = pan.get("points") or []
    if j >= len(pts):
        return "lattice"
    p = pts[j]
    cb = p.get("cauchy_born") or {}
    meas, pred = cb.get("measured_centre_shortfall"), cb.get("predicted_centre_shortfall")
    mark = f" LARGE STRAIN a/R {p['a_over_R']:.2f}" if p.get("regime") == "large-strain" else ""
    if meas is None or pred is None:
        return f"lattice{mark}"
    return f"lattice{mark}: centre {-meas:+.1%} (Cauchy-Born {-pred:+.1%})"


def plot(path: Path, panels: Sequence[dict[str, Any]]) -> Path:
    """compare.png: a row of four panels per entry of ``panels`` (label, fe, lattice, reference,
    optional layer, experiment and the summary's ``points``: a large-strain point is boxed in F(d)
    and a(d), and the p(r) legend gives each depth's centre discrepancy beside the Cauchy-Born
    prediction)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from contactlab.rundir import save_figure

    n = len(panels)
    fig, axes = plt.subplots(n, 4, figsize=(17, 4.6 * n), squeeze=False)
    for row, pan in zip(axes, panels, strict=True):
        fe, lat, ref = pan["fe"], pan.get("lattice"), pan.get("reference")
        exp = pan.get("experiment")
        unit = "N/mm" if fe.indenter == "cylinder" else "N"
        d = fe.depth_mm
        ax = row[0]
        ax.plot(d, fe.force_N, "-", color="C0", lw=2.5, alpha=0.7, label="FE", zorder=2)
        if ref is not None:
            ax.plot(d, ref.force(d), "--", color="k", lw=1.4, label=ref.name, zorder=3)
        if pan.get("layer") is not None:  # on top: where it lies on the FE, the FE shows round it
            ax.plot(d, pan["layer"].force(d), ":", color="C2", lw=2.2, label=pan["layer"].name, zorder=4)
        large = _large_strain(pan, lat)
        if lat is not None:
            ax.plot(lat.depth_mm, lat.force_N, "o", color="C3", label="lattice")
            if large.any():
                ax.plot(lat.depth_mm[large], lat.force_N[large], "s", mfc="none", mec="k", ms=10,
                        label=f"large strain (a/R > {LINEAR_A_OVER_R:g})")  # fmt: skip
        if exp is not None:
            ax.plot(exp["force_depth_mm"], exp["force_N"], ".", ms=2, color="C1", label="experiment (loading)")
        ax.set(xlabel="depth d [mm]", ylabel=f"force F [{unit}]", title=pan["label"])
        ax.legend(fontsize=8)
        ax = row[1]
        ax.plot(d, fe.radius_mm, "-", color="C0", lw=2, alpha=0.8, label="FE (outermost contact node)")
        if ref is not None:
            ax.plot(d, ref.radius(d), "--", color="k", lw=1.4, label="sqrt(R d)", zorder=3)
        if lat is not None:
            ax.plot(lat.depth_mm, lat.radius_mm, "o", color="C3", label="lattice")
            if large.any():
                ax.plot(lat.depth_mm[large], lat.radius_mm[large], "s", mfc="none", mec="k", ms=10,
                        label=f"large strain (a/R > {LINEAR_A_OVER_R:g})")  # fmt: skip
        if exp is not None:
            ax.plot(exp["frame_depth_mm"], exp["frame_radius_mm"], "s", color="C1", label="experiment frames")
            top = max(float(np.max(exp["frame_depth_mm"])) * 1.6, 0.05)
            ax.set_xlim(0, top)
            sel = d <= top
            ax.set_ylim(0, float(np.max(fe.radius_mm[sel])) * 1.3 if sel.any() else None)
        ax.set(xlabel="depth d [mm]", ylabel="contact radius a [mm]")
        ax.legend(fontsize=8)
        profs = lat.profiles if lat is not None else [max(fe.profiles, key=lambda p: p.depth_mm)]
        for k, which in ((2, "p"), (3, "u")):
            ax = row[k]
            for j, lp in enumerate(profs):
                fp = min(fe.profiles, key=lambda p: abs(p.depth_mm - lp.depth_mm))
                c = f"C{j}"
                sel = fp.r_mm <= 2.5 * max(float(lp.r_mm[lp.pressure_MPa > 0].max(initial=1e-9)), 1e-9)
                ax.plot(fp.r_mm[sel], (fp.pressure_MPa if which == "p" else fp.deflection_mm)[sel], "-", color=c,
                        label=f"FE d = {fp.depth_mm:.3g} mm")  # fmt: skip
                if lat is not None:
                    y = lp.pressure_MPa if which == "p" else lp.deflection_mm
                    top = float(fp.r_mm[sel].max())
                    label = _point_label(pan, j) if which == "p" else "lattice"
                    ax.plot(lp.r_mm[lp.r_mm <= top], y[lp.r_mm <= top], ".", color=c, label=label)
                if which == "p" and ref is not None and ref.pressure is not None:
                    ax.plot(fp.r_mm[sel], ref.pressure(fp.r_mm[sel], fp.depth_mm), "--", color=c, lw=1.2,
                            label=f"{ref.name} d = {fp.depth_mm:.3g} mm")  # fmt: skip
            coord = "x" if fe.indenter == "cylinder" else "r"
            ax.set(xlabel=f"{coord} [mm]", ylabel="pressure p [MPa]" if which == "p" else "deflection u_z [mm]")
            if which == "p":  # room above the profiles for the legend's discrepancies
                ax.set_ylim(top=1.9 * max(ax.get_ylim()[1], 1e-12))
                ax.legend(fontsize=8, loc="upper right")
            else:
                ax.legend(fontsize=8)
    fig.tight_layout()
    out = save_figure(fig, path)
    plt.close(fig)
    return out
