"""The FE seed's parametric studies as sweeps: ``contactlab study NAME`` and ``--builtin fe-studies``.

The studies themselves (their parameter, values and figures) are defined in
:mod:`fem_indent.study`; here they become sweep points over a base case, run through the sweep
engine (one run directory each under ``runs/``, in parallel, resumable), and their tables and
figures are written from the runs' own files: ``study.csv`` (for one study: the varied
parameter's column, ``time_s`` and the summary columns; for ``all``: ``study``, ``parameter``,
``value`` first) and ``study_<name>.csv`` / ``study_<name>.png``, and for ``layer-thickness``
with a flat punch ``profiles_layer-thickness.png``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from contactlab.config import Config
from contactlab.rundir import write_csv
from contactlab.sweep.spec import SweepSpec, parse_spec, point_id


def study_names(name: str) -> list[str]:
    """The studies that ``name`` (one of them, or ``all``) stands for."""
    # fem_indent and its studies: 40 ms to import, not wanted by `import contactlab.sweep.studies`
    from fem_indent.study import STUDIES

    return list(STUDIES) if name == "all" else [name]


def study_spec(names: Sequence[str], base_file: Path | None, base: Config, schemas: Mapping[str, Any]) -> SweepSpec:
    """The indent runs of the studies ``names`` over ``base`` (read from ``base_file``, or the
    defaults); a run shared by two studies (the seed's case) runs once."""
    # fem_indent and its studies: 40 ms to import, not wanted by `import contactlab.sweep.studies`
    from fem_indent.study import STUDIES

    runs = [dict(STUDIES[n].changes(base, v)) for n in names for v in STUDIES[n].values]
    data: dict[str, Any] = {"command": "indent", "runs": runs}
    if base_file is not None:
        data["base"] = str(base_file)
    where = "study " + ", ".join(names)
    return parse_spec(data, where, schemas, merge_duplicates=True)


def _run_dir(out: Path, spec: SweepSpec, cfg: Config) -> Path:
    return out / "runs" / point_id(spec.command, cfg)


def write_study_outputs(
    spec: SweepSpec, out: Path, names: Sequence[str], base: Config, csv_name: str = "study.csv"
) -> list[Path]:
    """Tables and figures of the studies ``names`` from the runs under ``out/runs``; returns the files."""
    # fem_indent and its studies: 40 ms to import, not wanted by `import contactlab.sweep.studies`
    from fem_indent.study import STUDIES
    from fem_indent.study import write_study_outputs as write_one

    files: list[Path] = []
    tagged: list = []
    for name in names:
        s = STUDIES[name]
        rows, surfaces = [], {}
        for value in s.values:
            rd = _run_dir(out, spec, base.replace(s.changes(base, value)))
            if not (rd / "summary.csv").is_file():  # that run failed: results.csv says why
                continue
            df = pd.read_csv(rd / "summary.csv")
            df.insert(0, s.column, value)
            rows.append(df)
            if name == "layer-thickness" and value in (0.0, 0.02):
                surfaces[value] = pd.read_csv(rd / "surface.csv")
        if rows:
            df = pd.concat(rows, ignore_index=True)
            files += write_one(name, df, surfaces, base, out, csv_name, tagged if len(names) > 1 else None)
    if tagged:
        files.append(write_csv(out / csv_name, pd.concat(tagged, ignore_index=True)))
    return files
