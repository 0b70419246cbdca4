"""One FE indentation's outcome (:class:`IndentResult`): the Result of the run protocol
(:mod:`contactlab.protocol`) for the FE solver."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from contactlab.rundir import RunDir, json_safe
from fem_indent.config import IndentConfig

if TYPE_CHECKING:
    import pandas as pd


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
        # numba kernels, scipy and pandas: over 1 s to import, not wanted by `import fem_indent`
        from fem_indent.results import surface_frame

        return surface_frame(self.snapshots, self.model)

    @property
    def summary_table(self) -> pd.DataFrame:
        """One row per output time (summary.csv, docs/outputs.md)."""
        # numba kernels, scipy and pandas: over 1 s to import, not wanted by `import fem_indent`
        from fem_indent.results import summary_frame

        return summary_frame(self.snapshots, self.model)

    @property
    def summary(self) -> dict[str, Any]:
        """The run's flat summary: summary.csv's last row (the last output time) and the run's
        facts (dof, steps, contact_events)."""
        table = self.summary_table
        last = {str(k): v for k, v in table.iloc[-1].items()} if len(table) else {}
        return json_safe({**last, "dof": self.dof, "steps": self.steps, "contact_events": self.events})

    @property
    def tables(self) -> dict[str, pd.DataFrame]:
        """surface.csv, summary.csv and history.csv's tables, by name."""
        return {"surface": self.surface, "summary": self.summary_table, "history": self.history}

    @property
    def history(self) -> pd.DataFrame:
        """time_s, depth_mm, load, contact_width_mm at every step end (history.csv, docs/outputs.md)."""
        # numba kernels, scipy and pandas: over 1 s to import, not wanted by `import fem_indent`
        from fem_indent.results import history_frame

        return history_frame(self.history_rows)

    @property
    def dof(self) -> int:
        """Number of displacement degrees of freedom (free and prescribed)."""
        return int(self.model.n_dof)

    def save(self, rundir: str | Path | RunDir, figures: bool = True, force: bool = False) -> list[Path]:
        """Write the run directory as ``contactlab indent`` does: config.toml and run.json (into a new
        or empty directory, or with ``force`` over an earlier run's own files), surface.csv,
        summary.csv, history.csv, fields_<t>.vtu per output time and (``figures``) surface.png.
        Returns the files written."""
        # the run session with tqdm: 0.1 s to import, not wanted by `import fem_indent`
        from contactlab.session import RunSession

        if isinstance(rundir, RunDir):
            return self.write(rundir.path, figures)
        with RunSession(
            "indent", rundir, config=self.config, argv=["indent", "(saved from Python)"], force=force
        ) as rd:
            rd.record(dof=self.dof, steps=self.steps, contact_events=self.events, timings=self.timings)
            return self.write(rd.path, figures)

    def write(self, path: str | Path, figures: bool = True) -> list[Path]:
        """The run's files (not config.toml and run.json: :meth:`save`) into ``path``."""
        # numba kernels, scipy and pandas: over 1 s to import, not wanted by `import fem_indent`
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
        # numba kernels, scipy and pandas: over 1 s to import, not wanted by `import fem_indent`
        from fem_indent.results import plot_profiles

        g = self.config.geometry
        a = (
            g.indenter_half_width
            if g.indenter == "flat"
            else max(float(self.summary_table["contact_width_mm"].max()) / 2, 1.0)
        )
        label = f"h/H={g.layer_thickness / g.depth:g}"
        ld = self.config.load
        punch = (g.mode, ld.force) if g.indenter == "flat" and getattr(ld, "control", "force") == "force" else None
        return plot_profiles({label: self.surface}, a, path, title="fem_indent: surface response", punch=punch)
