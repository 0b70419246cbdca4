"""What ``contactlab compare`` writes: ``compare.csv``, ``summary.json`` and ``compare.png``.

compare.csv: ``problem, quantity, x, fe, lattice, reference`` (docs/outputs.md), then
``depth_mm`` (the depth a profile row is at; for force and contact_radius rows the depth x)
and ``experiment`` (the sample experiment's value where a problem has one); empty where a
column does not apply. compare.png: one row of panels per problem (and per lattice case of
the sphere-block): F(d), a(d), p(r), u_z(r).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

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


def plot(path: Path, panels: Sequence[dict[str, Any]]) -> Path:
    """compare.png: a row of four panels per entry of ``panels`` (label, fe, lattice, reference,
    optional layer and experiment)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from contactlab.rundir import save_figure

    n = len(panels)
    fig, axes = plt.subplots(n, 4, figsize=(15, 3.3 * n), squeeze=False)
    for row, pan in zip(axes, panels, strict=True):
        fe, lat, ref = pan["fe"], pan.get("lattice"), pan.get("reference")
        exp = pan.get("experiment")
        unit = "N/mm" if fe.indenter == "cylinder" else "N"
        d = fe.depth_mm
        ax = row[0]
        ax.plot(d, fe.force_N, "-", color="C0", label="FE")
        if ref is not None:
            ax.plot(d, ref.force(d), "--", color="k", lw=1, label=ref.name)
        if pan.get("layer") is not None:
            ax.plot(d, pan["layer"].force(d), ":", color="C2", label=pan["layer"].name)
        if lat is not None:
            ax.plot(lat.depth_mm, lat.force_N, "o", color="C3", label="lattice")
        if exp is not None:
            ax.plot(exp["force_depth_mm"], exp["force_N"], ".", ms=2, color="C1", label="experiment (loading)")
        ax.set(xlabel="d [mm]", ylabel=f"F [{unit}]", title=pan["label"])
        ax.legend(fontsize=7)
        ax = row[1]
        ax.plot(d, fe.radius_mm, "-", color="C0", label="FE (outermost contact node)")
        if ref is not None:
            ax.plot(d, ref.radius(d), "--", color="k", lw=1, label="sqrt(R d)")
        if lat is not None:
            ax.plot(lat.depth_mm, lat.radius_mm, "o", color="C3", label="lattice")
        if exp is not None:
            ax.plot(exp["frame_depth_mm"], exp["frame_radius_mm"], "s", color="C1", label="experiment frames")
            top = max(float(np.max(exp["frame_depth_mm"])) * 1.6, 0.05)
            ax.set_xlim(0, top)
            sel = d <= top
            ax.set_ylim(0, float(np.max(fe.radius_mm[sel])) * 1.3 if sel.any() else None)
        ax.set(xlabel="d [mm]", ylabel="a [mm]")
        ax.legend(fontsize=7)
        profs = lat.profiles if lat is not None else [max(fe.profiles, key=lambda p: p.depth_mm)]
        for k, which in ((2, "p"), (3, "u")):
            ax = row[k]
            for j, lp in enumerate(profs):
                fp = min(fe.profiles, key=lambda p: abs(p.depth_mm - lp.depth_mm))
                c = f"C{j}"
                sel = fp.r_mm <= 2.5 * max(float(lp.r_mm[lp.pressure_MPa > 0].max(initial=1e-9)), 1e-9)
                ax.plot(fp.r_mm[sel], (fp.pressure_MPa if which == "p" else fp.deflection_mm)[sel], "-", color=c,
                        label=f"FE d = {fp.depth_mm:.3g}")  # fmt: skip
                if lat is not None:
                    y = lp.pressure_MPa if which == "p" else lp.deflection_mm
                    top = float(fp.r_mm[sel].max())
                    ax.plot(lp.r_mm[lp.r_mm <= top], y[lp.r_mm <= top], ".", color=c, label="lattice")
                if which == "p" and ref is not None and ref.pressure is not None:
                    ax.plot(fp.r_mm[sel], ref.pressure(fp.r_mm[sel], fp.depth_mm), "--", color=c, lw=0.8)
            coord = "x" if fe.indenter == "cylinder" else "r"
            ax.set(xlabel=f"{coord} [mm]", ylabel="p [MPa]" if which == "p" else "u_z [mm]")
            ax.legend(fontsize=7)
    fig.tight_layout()
    out = save_figure(fig, path)
    plt.close(fig)
    return out
