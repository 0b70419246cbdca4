"""Run results as DataFrames and files: surface.csv, summary.csv, fields_<t>.vtu and figures.

Columns (docs/outputs.md):
- surface: ``time_s, x_mm, sigma_n_MPa, sigma_t_MPa, u_n_mm, u_t_mm, state`` per top-surface
  node and output time; sigma_n > 0 compressive, sigma_t the tangential traction on the solid
  (+x, away from the symmetry plane), u_n the vertical displacement (negative downward), u_t the
  relative tangential displacement (u_x outside the contact), state open / stick / slip.
- summary: ``time_s, depth_mm, load, sigma_n_max_MPa, sigma_t_max_MPa, u_n_max_mm, u_t_max_mm,
  contact_width_mm, n_stick, n_slip`` plus ``contact_force`` (sum of the multipliers, full
  model) and ``events`` (contact events so far). u_t_max is over the nodes in contact;
  contact_width is the full width 2 x_c (plane strain) or diameter (axisymmetric).
- history: ``time_s, depth_mm, load, contact_width_mm`` at every step end (t = 0 included): the
  F(d) and a(d) curves of a run. load is the applied force (force control) or the indenter's
  reaction, the sum of the multipliers (penetration control), full model.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from contactlab import theory
from contactlab.rundir import atomic_path, save_figure, write_csv
from fem_indent.solver import HISTORY_COLUMNS, IndentModel, Snapshot, summary_row, surface_table

SURFACE_COLUMNS = ["time_s", "x_mm", "sigma_n_MPa", "sigma_t_MPa", "u_n_mm", "u_t_mm", "state"]
SUMMARY_COLUMNS = [
    "time_s",
    "depth_mm",
    "load",
    "sigma_n_max_MPa",
    "sigma_t_max_MPa",
    "u_n_max_mm",
    "u_t_max_mm",
    "contact_width_mm",
    "n_stick",
    "n_slip",
]


def surface_frame(snapshots: Sequence[Snapshot], model: IndentModel) -> pd.DataFrame:
    """surface.csv rows for the given snapshots."""
    parts = []
    for snap in snapshots:
        tab = surface_table(snap, model)
        df = pd.DataFrame(tab)
        df.insert(0, "time_s", snap.time)
        parts.append(df)
    if not parts:
        return pd.DataFrame(columns=SURFACE_COLUMNS)
    return pd.concat(parts, ignore_index=True)[SURFACE_COLUMNS]


def summary_frame(snapshots: Sequence[Snapshot], model: IndentModel) -> pd.DataFrame:
    """summary.csv rows (one per output time)."""
    rows = [summary_row(s, model) for s in snapshots]
    if not rows:
        return pd.DataFrame(columns=SUMMARY_COLUMNS)
    df = pd.DataFrame(rows)
    return df[SUMMARY_COLUMNS + [c for c in df.columns if c not in SUMMARY_COLUMNS]]


def history_frame(rows: Sequence[Mapping[str, float]]) -> pd.DataFrame:
    """history.csv rows (one per step end, :data:`fem_indent.solver.HISTORY_COLUMNS`)."""
    return pd.DataFrame(list(rows), columns=HISTORY_COLUMNS)


def write_history(out_dir: str | Path, rows: Sequence[Mapping[str, float]]) -> Path:
    """(Re)write history.csv with the rows so far."""
    return write_csv(Path(out_dir) / "history.csv", history_frame(rows))


def fields_name(t: float) -> str:
    """File name of the field output at time t [s]: ``fields_<t>.vtu`` (``%g`` formatting)."""
    return f"fields_{t:g}.vtu"


def write_vtu(path: str | Path, snap: Snapshot, model: IndentModel) -> Path:
    """Displacement (point data, mm) and element-mean stresses (cell data, MPa) for ParaView."""
    import meshio

    mesh = model.mesh
    pts = np.column_stack((mesh.nodes, np.zeros(mesh.n_nodes)))
    disp = np.column_stack((snap.u[0::2], snap.u[1::2], np.zeros(mesh.n_nodes)))
    s = snap.stress.reshape(-1, 4, 4).mean(axis=1)
    sxx, syy, sxy, szz = s[:, 0], s[:, 1], s[:, 2], s[:, 3]
    mises = np.sqrt(0.5 * ((sxx - syy) ** 2 + (syy - szz) ** 2 + (szz - sxx) ** 2) + 3.0 * sxy**2)
    cell = {
        "stress_xx": sxx,
        "stress_yy": syy,
        "stress_xy": sxy,
        "stress_zz": szz,
        "von_mises": mises,
        "material": mesh.material.astype(np.int32),
    }
    m = meshio.Mesh(
        pts,
        [("quad", mesh.elements.astype(np.int64))],
        point_data={"displacement": disp},
        cell_data={k: [v] for k, v in cell.items()},
    )
    target = Path(path)
    with atomic_path(target) as tmp:
        meshio.write(tmp, m, file_format="vtu")
    return target


def write_tables(out_dir: str | Path, snapshots: Sequence[Snapshot], model: IndentModel) -> list[Path]:
    """(Re)write surface.csv and summary.csv with every snapshot so far."""
    out = Path(out_dir)
    return [
        write_csv(out / "surface.csv", surface_frame(snapshots, model)),
        write_csv(out / "summary.csv", summary_frame(snapshots, model)),
    ]


# ------------------------------------------------------------------------------------- figures
def _with_unit(label: str) -> str:
    """A parameter's axis label with its unit; a ratio gets (-)."""
    return label if re.search(r"[\[(][^\[\]()]*[\])]", label) else f"{label} (-)"


def plot_profiles(
    cases: Mapping[str, pd.DataFrame],
    a: float,
    path: str | Path,
    title: str = "",
    times: Sequence[float] | None = None,
    punch: tuple[str, float] | None = None,
) -> Path:
    """The seed's Figs. 4, 6, 8, 10: sigma_n, u_n, sigma_t, u_t against x/a, one line per case and time.

    cases: label -> surface DataFrame (surface.csv columns); a: indenter half-width (x/a scale), mm.
    punch: (mode, load) of a rigid flat punch (``plane-strain``: N/mm, ``axisymmetric``: N): the
    closed-form pressure on a frictionless elastic half-space of that load (Sadowsky's
    P / (pi sqrt(a^2 - x^2)), Boussinesq's F / (2 pi a sqrt(a^2 - r^2))) beside the FE's, whose
    peak at the edge, where the exact pressure is singular, depends on the mesh (said on the panel).
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(10, 8.2), layout="constrained")
    axes = fig.subplots(2, 2)
    panels = [
        ("sigma_n_MPa", r"$\sigma_n$ (MPa)", "Fig. 4: indentation pressure", 1.0),
        ("u_n_mm", r"$u_n$ (mm)", "Fig. 6: indentation depth", 2.5),
        ("sigma_t_MPa", r"$\sigma_T$ (MPa)", "Fig. 8: tangential stress", 1.0),
        ("u_t_mm", r"$u_T$ (mm)", "Fig. 10: relative tangential displacement", 1.0),
    ]
    styles = ["-", "--", "-.", ":"]
    for ax, (col, label, name, xmax) in zip(axes.ravel(), panels, strict=True):
        for ci, (case, df) in enumerate(cases.items()):
            for ti, (t, grp) in enumerate(df.groupby("time_s")):
                if times is not None and not any(abs(t - tt) < 1e-9 for tt in times):
                    continue
                g = grp[grp["x_mm"] <= xmax * a * (1 + 1e-9)]
                lab = f"FE {case}, t = {t:g} s"
                ax.plot(g["x_mm"] / a, g[col], styles[ti % len(styles)], color=f"C{ci}", label=lab)
        ax.set_xlabel("x/a (-)")
        ax.set_ylabel(label)
        ax.set_title(name, fontsize=10)
        ax.grid(alpha=0.3)
    if punch is not None:
        mode, load = punch
        ax = axes[0, 0]
        top = ax.get_ylim()[1]
        xa = np.linspace(0.0, 0.995, 400)
        if mode == "axisymmetric":
            p = theory.flat_punch_axisymmetric_pressure(xa * a, a, load)
            ref = "Boussinesq punch (half-space, frictionless)"
        else:
            p = theory.sadowsky_pressure(xa * a, a, load)
            ref = "Sadowsky punch (half-plane, frictionless)"
        ax.plot(xa, p, color="k", lw=1.2, ls=(0, (1, 1)), label=ref)
        ax.set_ylim(top=top)
        ax.text(0.04, 0.55, "the FE's edge peak depends on the mesh:\nthe exact pressure is singular at x = a",
                transform=ax.transAxes, ha="left", fontsize=8)  # fmt: skip
    handles: dict[str, object] = {}
    for ax in axes.ravel():
        for h, lab in zip(*ax.get_legend_handles_labels(), strict=True):
            handles.setdefault(lab, h)
    fig.legend(list(handles.values()), list(handles), loc="outside lower center", ncol=3, fontsize=8)
    if title:
        fig.suptitle(title)
    return save_figure(fig, path)


def plot_maxima(
    study: pd.DataFrame, param: str, label: str, path: str | Path, title: str = "", times: Sequence[float] = (0.0, 60.0)
) -> Path:
    """The seed's Figs. 5/7/9/11-23: sigma_n max, u_n max (as -|u_n|), sigma_t max, u_t max against a parameter."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(10, 7.9), layout="constrained")
    axes = fig.subplots(2, 2)
    panels = [
        ("sigma_n_max_MPa", r"$\sigma_n$[max] (MPa)", 1.0),
        ("u_n_max_mm", r"$U_n$[max] (mm)", -1.0),
        ("sigma_t_max_MPa", r"$\sigma_T$[max] (MPa)", 1.0),
        ("u_t_max_mm", r"$U_T$[max] (mm)", 1.0),
    ]
    for ax, (col, ylabel, sign) in zip(axes.ravel(), panels, strict=True):
        for ti, t in enumerate(times):
            g = study[np.isclose(study["time_s"], t)].sort_values(param)
            ax.plot(g[param], sign * g[col], "o-" if ti == 0 else "s--", label=f"t = {t:g} s")
        ax.set_xlabel(_with_unit(label))
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
    handles = dict(zip(*reversed(axes[0, 0].get_legend_handles_labels()), strict=True))
    fig.legend(list(handles.values()), list(handles), loc="outside lower center", ncol=len(handles))
    if title:
        fig.suptitle(title)
    return save_figure(fig, path)
