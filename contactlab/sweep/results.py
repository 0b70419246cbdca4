"""A sweep's files: which runs are complete, the figures collected from them, ``results.csv``.

A run counts as done only when its ``run.json`` says exit code 0: a run that failed, was killed
or is half written is redone in a clean directory.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import pandas as pd

from contactlab.config import toml_value
from contactlab.rundir import write_csv
from contactlab.sweep.spec import Point, SweepSpec

#: the fixed columns of results.csv before the parameters and after them
ID_COLUMNS = ["id"]
STATUS_COLUMNS = ["status", "wall_s", "error"]


def run_info(run_dir: Path) -> dict[str, Any] | None:
    """The run's ``run.json``, or None when there is none or it cannot be read."""
    try:
        return json.loads((run_dir / "run.json").read_text())
    except (OSError, ValueError):
        return None


def is_complete(run_dir: Path) -> bool:
    """True when the run finished with exit code 0."""
    info = run_info(run_dir)
    return bool(info) and info.get("exit_code") == 0 and info.get("status") == "ok"


def _scalar(v: Any) -> bool:
    return v is None or isinstance(v, bool | int | float | str)


def collect_figures(run_dir: Path, keys: Iterable[str] | None = None) -> dict[str, Any]:
    """The run's summary figures: every scalar of ``summary.json``, or the last row of
    ``summary.csv`` (the last output time); ``keys`` keeps only those (missing ones are NaN)."""
    figures: dict[str, Any] = {}
    js, cs = run_dir / "summary.json", run_dir / "summary.csv"
    if js.is_file():
        figures = {k: v for k, v in json.loads(js.read_text()).items() if _scalar(v)}
    elif cs.is_file():
        table = pd.read_csv(cs)
        if not table.empty:
            figures = {k: (v.item() if hasattr(v, "item") else v) for k, v in table.iloc[-1].items()}
    if keys is not None:
        figures = {k: figures.get(k, math.nan) for k in keys}
    return {k: (math.nan if v is None else v) for k, v in figures.items()}


def _cell(v: Any) -> Any:
    return v if _scalar(v) else toml_value(v)


def result_row(spec: SweepSpec, point: Point, outcome: Mapping[str, Any], figures: Mapping[str, Any]) -> dict:
    """One row of results.csv: id, the varied parameters, status, wall_s, error, the figures."""
    row: dict[str, Any] = {"id": point.id}
    row.update({k: _cell(point.params.get(k, math.nan)) for k in spec.varied})
    ok = outcome.get("exit_code") == 0
    row["status"] = "ok" if ok else "failed"
    row["wall_s"] = outcome.get("wall_s", math.nan)
    row["error"] = "" if ok else (outcome.get("message") or f"exit code {outcome.get('exit_code')}")
    row.update(figures)
    return row


def write_results(path: Path, spec: SweepSpec, rows: Mapping[str, dict]) -> Path:
    """Rewrite results.csv atomically, rows in the SPEC's order (runs not yet done are left out)."""
    ordered = [rows[p.id] for p in spec.points if p.id in rows]
    fixed = ID_COLUMNS + list(spec.varied) + STATUS_COLUMNS
    extra = list(dict.fromkeys(k for r in ordered for k in r if k not in fixed))
    return write_csv(path, pd.DataFrame(ordered, columns=fixed + extra))
