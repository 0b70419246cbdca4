"""fem_indent: frictional indentation of an elastically layered viscoelastic solid (FE seed, sections II-V).

Public API::

    from fem_indent import default_config, run_indent
    cfg = default_config().replace({"contact.mu": 0.5})   # or load_config("case.toml", ["time.end=30"])
    res = run_indent(cfg)           # IndentResult
    res.summary                     # DataFrame, one row per output time (summary.csv columns, docs/outputs.md)
    res.surface                     # DataFrame, top-surface profiles (surface.csv columns, docs/outputs.md)
    res.history                     # DataFrame, one row per step end: time_s, depth_mm, load, contact_width_mm
    res.save("run-dir")             # surface.csv, summary.csv, history.csv, fields_<t>.vtu, surface.png

    cfg = lab_sphere_config()       # the lab's sphere into rubber under penetration control

Heavy modules (numba kernels, scipy, matplotlib) are imported on first use, so importing the
package (and ``contactlab --help``) stays fast.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from fem_indent.cases import lab_sphere_config
from fem_indent.config import SCHEMA, IndentConfig, default_config, load_config, schema

if TYPE_CHECKING:
    import pandas as pd

__all__ = [
    "SCHEMA",
    "IndentConfig",
    "IndentResult",
    "default_config",
    "demo",
    "lab_sphere_config",
    "load_config",
    "run_indent",
    "run_study",
    "schema",
]


@dataclass
class IndentResult:
    """Outcome of one run: the config, the model (mesh, dofs), snapshots at the output times,
    the history rows (one per step end), the tables and timing facts (seconds: assembly,
    factorization, time loop, total)."""

    config: IndentConfig
    model: Any
    snapshots: list
    timings: dict = field(default_factory=dict)
    steps: int = 0
    events: int = 0
    history_rows: list = field(default_factory=list)

    @property
    def surface(self) -> pd.DataFrame:
        from fem_indent.results import surface_frame

        return surface_frame(self.snapshots, self.model)

    @property
    def summary(self) -> pd.DataFrame:
        from fem_indent.results import summary_frame

        return summary_frame(self.snapshots, self.model)

    @property
    def history(self) -> pd.DataFrame:
        """time_s, depth_mm, load, contact_width_mm at every step end (history.csv, docs/outputs.md)."""
        from fem_indent.results import history_frame

        return history_frame(self.history_rows)

    @property
    def dof(self) -> int:
        """Number of displacement degrees of freedom (free and prescribed)."""
        return int(self.model.n_dof)

    def save(self, path: str | Path, figures: bool = True) -> list[Path]:
        """Write surface.csv, summary.csv, history.csv, fields_<t>.vtu per output time and surface.png into ``path``."""
        from fem_indent.results import fields_name, write_history, write_tables, write_vtu

        out = Path(path)
        out.mkdir(parents=True, exist_ok=True)
        files = write_tables(out, self.snapshots, self.model)
        files.append(write_history(out, self.history_rows))
        for snap in self.snapshots:
            files.append(write_vtu(out / fields_name(snap.time), snap, self.model))
        if figures:
            files.append(self.plot(out / "surface.png"))
        return files

    def plot(self, path: str | Path) -> Path:
        """Figs. 4, 6, 8, 10 of the seed for this run (sigma_n, u_n, sigma_t, u_t against x/a)."""
        from fem_indent.results import plot_profiles

        g = self.config.geometry
        a = (
            g.indenter_half_width
            if g.indenter == "flat"
            else max(float(self.summary["contact_width_mm"].max()) / 2, 1.0)
        )
        label = f"h/H={g.layer_thickness / g.depth:g}"
        return plot_profiles({label: self.surface}, a, path, title="fem_indent: surface response")


def run_indent(
    cfg: IndentConfig | None = None,
    on_output: Callable[[Any, Any], None] | None = None,
    progress: Callable[[float], None] | None = None,
    on_step: Callable[[dict[str, float]], None] | None = None,
) -> IndentResult:
    """Run one indentation (defaults: the seed's case study).

    on_output(snapshot, model) is called at each output time when it is reached, on_step(row)
    with each history row (time_s, depth_mm, load, contact_width_mm) at every step end. Raises
    :class:`contactlab.errors.RunFailure` naming the time and increment if the contact procedure
    does not settle (snapshots reached so far have been passed to ``on_output``).
    """
    from contactlab.errors import RunFailure
    from fem_indent.contact import ContactNotSettled
    from fem_indent.solver import simulate

    cfg = cfg if cfg is not None else default_config()
    try:
        out = simulate(cfg, on_output=on_output, progress=progress, on_step=on_step)
    except ContactNotSettled as exc:
        raise RunFailure(f"contact procedure did not settle: {exc}") from None
    return IndentResult(cfg, out.model, out.snapshots, out.timings, out.steps, out.events, out.history)


def run_study(
    name: str, base: IndentConfig | None = None, progress: Callable[[str], None] | None = None
) -> pd.DataFrame:
    """One of the seed's parametric studies (see :mod:`fem_indent.study`); returns its DataFrame."""
    from fem_indent.study import run_study as _run

    return _run(name, base if base is not None else default_config(), progress=progress)


def demo(out_dir: Path, quiet: bool = False) -> list[Path]:
    """The seed's case (h/H = 0.02) and the unlayered case, then the layer-thickness study.

    Writes into out_dir: surface.csv, summary.csv, fields_<t>.vtu (the paper case), profiles.png
    (Figs. 4, 6, 8, 10 for h/H = 0 and 0.02 at t = 0 and 60 s), study.csv and
    study_layer-thickness.png (Figs. 5, 7, 9, 11). Returns the PNG paths.
    """
    from fem_indent.results import plot_profiles
    from fem_indent.study import write_study

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    cfg = default_config()
    res = run_indent(cfg)
    res.save(out, figures=False)
    flat = run_indent(cfg.replace({"geometry.layer_thickness": 0.0}))
    a = cfg.geometry.indenter_half_width
    figs = [
        plot_profiles(
            {"h/H=0": flat.surface, "h/H=0.02": res.surface},
            a,
            out / "profiles.png",
            title="Seed case: surface response at t = 0 and 60 s (Figs. 4, 6, 8, 10)",
        )
    ]
    figs += write_study("layer-thickness", cfg, out, csv_name="study.csv", profiles=False)
    return [f for f in figs if Path(f).suffix == ".png"]
