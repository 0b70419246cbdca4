"""The seed's parametric studies (section V.A-D) over a base case.

- ``layer-thickness``: h/H = 0, 0.01, 0.02, 0.04, 0.06 (Figs. 4-11)
- ``layer-stiffness``: Cl/Cs = 1, 2, 3, 4, 6, 8, 10 with Cs = C_inf + sum C_m (Figs. 12-15)
- ``micro-slip``: eps = 0.5 ... 2.0 mm in steps of 0.25 (Figs. 16-19)
- ``friction``: mu = 0 ... 0.8 in steps of 0.1 (Figs. 20-23)

Every other key comes from the base case (the seed keeps h/H = 0.02 and Cl/Cs = 3, the defaults).
``study.csv`` has the varied parameter's column, ``time_s`` and the summary columns.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from contactlab.config import Config
from contactlab.errors import InputError
from contactlab.rundir import write_csv
from fem_indent.config import default_config
from fem_indent.simulation import run_indent


@dataclass(frozen=True)
class Study:
    name: str
    column: str  # the varied parameter's column in study.csv
    label: str  # axis label
    values: tuple[float, ...]
    figures: str  # the seed's figure numbers

    def changes(self, base: Config, value: float) -> dict[str, float]:
        """Config changes for one value of the parameter."""
        if self.name == "layer-thickness":
            return {"geometry.layer_thickness": value * base.geometry.depth}
        if self.name == "layer-stiffness":
            cs = base.substrate.C_inf + sum(a["C"] for a in base.substrate.prony)
            return {"layer.E": value * cs}
        if self.name == "micro-slip":
            return {"contact.eps": value}
        return {"contact.mu": value}


STUDIES: dict[str, Study] = {
    s.name: s
    for s in (
        Study("layer-thickness", "h_over_H", "h/H", (0.0, 0.01, 0.02, 0.04, 0.06), "5, 7, 9, 11"),
        Study("layer-stiffness", "Cl_over_Cs", "Cl/Cs", (1.0, 2.0, 3.0, 4.0, 6.0, 8.0, 10.0), "12-15"),
        Study("micro-slip", "eps_mm", "micro-slip parameter eps (mm)", (0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0), "16-19"),
        Study("friction", "mu", "coefficient of friction mu", tuple(round(0.1 * k, 1) for k in range(9)), "20-23"),
    )
}
NAMES = (*STUDIES, "all")


def run_study(
    name: str, base: Config | None = None, progress: Callable[[str], None] | None = None, keep: dict | None = None
) -> pd.DataFrame:
    """Run study ``name`` over ``base`` (default: the seed's case); one row per value and output time.

    keep: if given, receives {value: IndentResult} (for profile figures).
    """
    base = base if base is not None else default_config()

    if name not in STUDIES:
        raise InputError(f"study {name!r}: must be one of {', '.join(NAMES)}")
    study = STUDIES[name]
    rows = []
    for v in study.values:
        cfg = base.replace(study.changes(base, v))
        if progress is not None:
            progress(f"{name}: {study.column} = {v:g}")
        res = run_indent(cfg)
        if keep is not None:
            keep[v] = res
        df = res.summary_table
        df.insert(0, study.column, v)
        rows.append(df)
    return pd.concat(rows, ignore_index=True)


def write_study(
    name: str,
    base: Config,
    out_dir: str | Path,
    csv_name: str = "study.csv",
    progress: Callable[[str], None] | None = None,
    profiles: bool = True,
) -> list[Path]:
    """Run a study (or ``all``) and write its CSV and figures into out_dir; returns the files."""

    out = Path(out_dir)
    names = list(STUDIES) if name == "all" else [name]
    if name not in NAMES:
        raise InputError(f"study {name!r}: must be one of {', '.join(NAMES)}")
    files: list[Path] = []
    frames: list = []
    for n in names:
        keep: dict = {}
        df = run_study(n, base, progress=progress, keep=keep)
        surfaces = {v: r.surface for v, r in keep.items()} if profiles else {}
        files += write_study_outputs(n, df, surfaces, base, out, csv_name, frames if name == "all" else None)
    if name == "all":
        files.append(write_csv(out / csv_name, pd.concat(frames, ignore_index=True)))
    return files


def write_study_outputs(
    name: str,
    df: pd.DataFrame,
    surfaces: dict,
    base: Config,
    out: Path,
    csv_name: str = "study.csv",
    tagged: list | None = None,
) -> list[Path]:
    """One study's table and figures from its summary rows ``df`` (the study's column first).

    surfaces: {value: surface table} for the profile figure of ``layer-thickness`` (flat punch);
    tagged: when given (``all``), the table goes to ``study_<name>.csv`` and a copy with
    ``study, parameter, value`` first is appended for the combined ``study.csv``; else to csv_name.
    """
    # numba kernels, scipy and pandas: over 1 s to import, not wanted by `import fem_indent.study`
    from fem_indent.results import plot_maxima, plot_profiles

    s = STUDIES[name]
    times = [t for t in (0.0, 60.0) if t in base.time.output_times] or list(base.time.output_times)
    files: list[Path] = []
    if tagged is not None:
        files.append(write_csv(out / f"study_{name}.csv", df))
        t = df.rename(columns={s.column: "value"})
        t.insert(0, "parameter", s.column)
        t.insert(0, "study", name)
        tagged.append(t)
    else:
        files.append(write_csv(out / csv_name, df))
    title = f"Study {name} (seed Figs. {s.figures})"
    files.append(plot_maxima(df, s.column, s.label, out / f"study_{name}.png", title, times))
    cases = {f"h/H={v:g}": surfaces[v] for v in (0.0, 0.02) if v in surfaces}
    if name == "layer-thickness" and base.geometry.indenter == "flat" and cases:
        files.append(
            plot_profiles(
                cases,
                base.geometry.indenter_half_width,
                out / "profiles_layer-thickness.png",
                "Surface response, h/H = 0 and 0.02 (seed Figs. 4, 6, 8, 10)",
                times,
                punch=(base.geometry.mode, base.load.force) if base.load.control == "force" else None,
            )
        )
    return files


QUANTITIES = ("sigma_n_max_MPa", "u_n_max_mm", "sigma_t_max_MPa", "u_t_max_mm")


def trend(values: pd.Series | list[float], flat: float = 0.01) -> str:
    """Word for how a sequence changes along the parameter: ``increases``, ``decreases``, ``flat``
    (total change below ``flat`` relative), or ``rises then falls`` / ``falls then rises``."""
    import numpy as np

    v = np.asarray(values, dtype=float)
    scale = max(np.abs(v).max(), 1e-300)
    if (v.max() - v.min()) / scale < flat:
        return "flat"
    d = np.diff(v)
    tol = 1e-3 * scale
    if np.all(d >= -tol):
        return "increases"
    if np.all(d <= tol):
        return "decreases"
    k = int(np.argmax(v)) if v[0] < v.max() and v[-1] < v.max() else int(np.argmin(v))
    return "rises then falls" if v[k] == v.max() else "falls then rises"


def trend_table(df: pd.DataFrame, column: str, times: tuple[float, ...] = (0.0, 60.0)) -> pd.DataFrame:
    """Trend of each maximum against the study parameter at each time, and whether it grows in time."""
    import numpy as np

    rows = []
    for q in QUANTITIES:
        row = {"quantity": q}
        for t in times:
            g = df[np.isclose(df["time_s"], t)].sort_values(column)
            row[f"vs {column} at t={t:g}"] = trend(g[q]) if len(g) else ""
        if len(times) >= 2:
            a = df[np.isclose(df["time_s"], times[0])].sort_values(column)[q].to_numpy()
            b = df[np.isclose(df["time_s"], times[-1])].sort_values(column)[q].to_numpy()
            if a.size and a.size == b.size:
                grow = b > a * (1 + 1e-6)
                row["grows in time"] = (
                    "all" if grow.all() else ("none" if not grow.any() else f"{grow.sum()}/{grow.size}")
                )
        rows.append(row)
    return pd.DataFrame(rows)
