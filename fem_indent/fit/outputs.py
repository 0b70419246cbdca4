"""What a fit writes (docs/fit.md): fit.json (the summary), fit.csv (the data and both models at
every sample), fit.png (data, both models and their residuals; the contact radius where frames
gave one) and config.toml, which ``contactlab indent`` runs to reproduce the fitted curve (the
FE's clock starts at the contact); and the fit's section of a report."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from contactlab.commands import ReportSection, ReportTable, cell
from contactlab.config import Config
from contactlab.rundir import RunDir
from fem_indent.fit.driver import FitReport, fitted_values, summary
from fem_indent.fit.model import fe_config


def reproduce_config(rep: FitReport) -> Config:
    """The ``indent`` configuration of the finite-layer fit along the fitted depth history."""
    fit = rep.finite
    return fe_config(rep.setup, fitted_values(fit), replace(fit.protocol, t_contact_s=0.0))


def table(rep: FitReport) -> Any:
    """fit.csv: t_s (s), depth_mm (mm, the finite-layer fit's history), force_N (the record),
    finite_layer_N, half_space_N (the fits; N), and their residuals (model - record, N)."""
    import pandas as pd

    w = rep.window
    cols: dict[str, Any] = {
        "t_s": w.t_s,
        "depth_mm": rep.finite.protocol.depth_at(w.t_s),
        "force_N": w.force_N,
        "finite_layer_N": rep.finite.force_N,
        "finite_layer_residual_N": rep.finite.force_N - w.force_N,
    }
    if rep.half is not None:
        cols["half_space_N"] = rep.half.force_N
        cols["half_space_residual_N"] = rep.half.force_N - w.force_N
    return pd.DataFrame(cols)


def plot(rep: FitReport, target: Path) -> Path:
    """fit.png: the force against time (record, both fits, the FE check), the residuals, and the
    contact radius against depth (frames, both fits) where frames were read."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from contactlab.figures import save

    w = rep.window
    frames = w.radius_mm.size > 0
    fig, axes = plt.subplots(1, 3 if frames else 2, figsize=(15 if frames else 10.5, 4.2), constrained_layout=True)
    ax = axes[0]
    ax.plot(w.t_s, w.force_N, ".", ms=3, color="0.55", label="record")
    ax.plot(w.t_s, rep.finite.force_N, "-", color="C0", label="finite layer (FE)")
    if rep.half is not None:
        ax.plot(w.t_s, rep.half.force_N, "--", color="C3", label="half space (Hertz/JKR)")
    if rep.check_t_s is not None:
        ax.plot(rep.check_t_s, rep.check_force_N, ":", color="k", label="FE run of the fit (no adhesion)")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("F (N)")
    ax.legend(fontsize=8)
    ax.set_title("force", fontsize=10)
    ax = axes[1]
    ax.plot(w.t_s, rep.finite.force_N - w.force_N, ".", ms=3, color="C0", label="finite layer (FE)")
    if rep.half is not None:
        ax.plot(w.t_s, rep.half.force_N - w.force_N, ".", ms=3, color="C3", label="half space (Hertz/JKR)")
    ax.axhline(0.0, color="0.3", lw=0.8, label="zero")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("model - record (N)")
    ax.legend(fontsize=8)
    ax.set_title("residuals", fontsize=10)
    if frames:
        ax = axes[2]
        from fem_indent.fit.adhesion import jkr_at

        d_fr = rep.finite.protocol.depth_at(w.frame_t_s)
        ax.plot(d_fr, w.radius_mm, "o", color="0.3", label="frames")
        grid = np.linspace(0.02, 1.0, 60) * w.protocol.depth_mm
        for f, style, col, name in ((rep.finite, "-", "C0", "finite layer"), (rep.half, "--", "C3", "half space")):
            if f is None or f.response is None:
                continue
            v = f.solution.values
            _, a_w = jkr_at(f.response.curve, v["E"], v.get("w", 0.0), grid)
            _, a_0 = jkr_at(f.response.curve, v["E"], 0.0, grid)
            ax.plot(grid, a_w, style, color=col, label=f"{name}, fitted w" if "w" in v else name)
            if "w" in v:
                ax.plot(grid, a_0, style, color=col, lw=0.8, alpha=0.6, label=f"{name}, no adhesion")
        ax.set_xlabel("d (mm)")
        ax.set_ylabel("contact radius a (mm)")
        ax.legend(fontsize=8)
        ax.set_title("contact radius at the frames", fontsize=10)
    path = save(fig, target)
    plt.close(fig)
    return path


def write(rd: RunDir, rep: FitReport) -> list[Path]:
    """fit.json, fit.csv, config.toml and fit.png into the run directory; the figures written."""
    rd.write_json("fit.json", summary(rep))
    rd.write_csv("fit.csv", table(rep), index=False)
    rd.write_text("config.toml", reproduce_config(rep).to_toml())
    return [plot(rep, rd.path / "fit.png")]


def _row(name: str, unit: str, key: str, s: dict[str, Any], scale: float = 1.0) -> list[str]:
    out = [f"{name} ({unit})"]
    for part in ("finite_layer", "half_space"):
        f = s.get(part)
        if not f or key not in f["values"]:
            out.append("-")
            continue
        lo, hi = cell(f["low95"][key], 3, scale), cell(f["high95"][key], 3, scale)
        out.append(f"{cell(f['values'][key], 4, scale)} [{lo}, {hi}]")
    return out


def section(out_dir: Path) -> ReportSection:
    """The fit's section of report.html, read from fit.json in out_dir."""
    import json

    s = json.loads((Path(out_dir) / "fit.json").read_text())
    rows = [_row("E", "MPa", "E", s)]
    for k in (1, 2, 3):
        if f"C{k}" in s["finite_layer"]["values"]:
            rows += [_row(f"C{k}", "MPa", f"C{k}", s), _row(f"tau{k}", "s", f"tau{k}", s)]
    if "w" in s["finite_layer"]["values"]:
        rows.append(_row("w", "J/m^2", "w", s, 1000.0))
    tab = ReportTable(
        "the fitted material, finite layer beside half space (95 % intervals)",
        ["quantity", "finite layer (FE)", "half space (Hertz/JKR)"],
        rows,
        note=f"FE run of the fitted material against the fitted curve: {cell(s['fe_check_rel_rms'], 2)} of the "
        f"largest force (RMS).",
    )
    setup, effect = s["setup"], s.get("layer_effect") or {}
    notes = []
    if effect.get("E_finite_over_half_space"):
        ratios = [f"E x {1 / effect['E_finite_over_half_space']:.3g}"]
        if effect.get("w_finite_over_half_space"):
            ratios.append(f"w x {1 / effect['w_finite_over_half_space']:.3g}")
        notes.append(
            f"The same data read on a half space: {', '.join(ratios)} of the finite layer's "
            f"({setup['thickness_mm']:g} mm of rubber on a {setup['base']} base under a {setup['radius_mm']:g} mm "
            f"{setup['indenter']}): the base stiffens the contact, which a half space reads as a stiffer "
            "rubber, and widens the contact without adhesion, whose part of the measured radius a half space "
            "reads as adhesion."
        )
    return ReportSection(
        tables=[tab],
        captions={"fit.png": "the record, both fits and their residuals; the frames' contact radius beside both"},
        notes=notes,
    )
