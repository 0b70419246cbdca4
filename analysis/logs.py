"""Reading the force and contact-area logs (or a lattice run) and merging them in time.

Conventions (the force log of docs/outputs.md): ``t_s`` (s), ``Fx_N`` (> 0 resists sliding in
+x, the first sliding direction), ``Fy_N``, ``Fz_N`` (> 0 compressive; F_N = Fz); the area log
``t_s, area_mm2`` (what ``contactlab frames`` writes). Missing or misnamed columns raise
InputError (exit 2) listing the columns found.

Bad cells: a cell that is not a number (text) or is infinite counts as missing, and is counted
per column in the frame's ``attrs["quality"]`` (:func:`quality`; ``curves`` writes it into
summary.json's ``input_quality`` and warns). A force row without a usable F_x or F_N is dropped
before merging and phase finding, so that a block of bad rows is a gap in time that joins the
samples on either side (a sliding phase stays one phase) instead of a run of zeros or NaN that
splits it; an area row without a usable area is dropped likewise. A column with no number at all,
or a time column with a bad cell, is refused (InputError). :func:`check_overlap` refuses force and
area logs that do not overlap in time.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pandas as pd

from contactlab.errors import InputError

__all__ = [
    "parse_columns",
    "read_forces",
    "read_area",
    "read_lattice_run",
    "merge_forces_area",
    "quality",
    "describe_quality",
    "check_overlap",
]


def parse_columns(spec: str | None) -> dict[str, str]:
    """``"t=Time,Fx=Fx raw,Fz=Load"`` -> {"t": "Time", ...}.

    Keys: t, Fx, Fy, Fz (or FN), d (depth, mm), frame of the force log; A and t_area of the area log.
    """
    out: dict[str, str] = {}
    if not spec:
        return out
    allowed = ("t", "Fx", "Fy", "Fz", "FN", "A", "t_area", "d", "frame")
    for part in spec.split(","):
        if not part.strip():
            continue
        if "=" not in part:
            raise InputError(f"--columns {spec!r}: each item must be KEY=COLUMN (keys {', '.join(allowed)})")
        k, v = (s.strip() for s in part.split("=", 1))
        if k not in allowed:
            raise InputError(f"--columns: unknown key {k!r}; allowed keys: {', '.join(allowed)}")
        out[k] = v
    return out


def _read_csv(path: str | Path, what: str) -> pd.DataFrame:
    p = Path(path)
    if not p.is_file():
        raise InputError(f"{what} {p}: no such file")
    try:
        df = pd.read_csv(p)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise InputError(f"{what} {p}: not a readable CSV ({exc})") from exc
    df.columns = [str(c).strip() for c in df.columns]
    if df.empty:
        raise InputError(f"{what} {p}: a header ({', '.join(map(str, df.columns))}) but no rows")
    return df


def _time_seconds(col: pd.Series, name: str, where: str) -> np.ndarray:
    """A time column as seconds: numbers as they are, timestamps as seconds since the first row.
    An empty, non-numeric or infinite time is refused (a row without a time has no place)."""
    numbers = pd.to_numeric(col, errors="coerce")
    if pd.api.types.is_numeric_dtype(col) or numbers.notna().mean() > 0.5:  # numbers, maybe a few bad cells
        t = numbers.to_numpy(dtype=float)
    else:
        import warnings

        try:
            with warnings.catch_warnings():  # pandas warns that it guesses the format of each cell
                warnings.simplefilter("ignore")
                ts = pd.to_datetime(col)
        except (ValueError, TypeError) as exc:
            raise InputError(f"{where}: time column {name!r} is neither numbers (s) nor timestamps") from exc
        t = (ts - ts.iloc[0]).dt.total_seconds().to_numpy(dtype=float)
    bad = np.flatnonzero(~np.isfinite(t))
    if bad.size:
        raise InputError(
            f"{where}: time column {name!r} has {bad.size} empty, non-numeric or infinite values "
            f"(first in data row {int(bad[0]) + 1}); every row needs a time"
        )
    return t


def _numbers(df: pd.DataFrame, name: str, where: str, counts: dict) -> np.ndarray:
    """Column ``name`` as floats; text and infinite cells become NaN and are counted in ``counts``
    (``non_numeric``, ``non_finite``, ``empty``: per column). A column without one number is refused."""
    raw = df[name]
    x = pd.to_numeric(raw, errors="coerce").to_numpy(float, copy=True)
    empty = raw.isna().to_numpy()
    text = np.isnan(x) & ~empty
    inf = np.isinf(x)
    if raw.size and not np.isfinite(x).any():
        example = next((str(v) for v in raw if not pd.isna(v)), "")
        what = f"e.g. {example!r}" if example else "all empty"
        raise InputError(f"{where}: column {name!r} holds no finite number ({raw.size} cells, {what})")
    for kind, mask in (("non_numeric", text), ("non_finite", inf), ("empty", empty)):
        if mask.any():
            counts.setdefault(kind, {})[name] = int(mask.sum())
    x[inf] = np.nan
    return x


def quality(frame: pd.DataFrame) -> dict:
    """What :func:`read_forces` or :func:`read_area` found wrong in a log: ``rows`` (read),
    ``rows_dropped`` and per column ``non_numeric``, ``non_finite`` and ``empty`` cell counts."""
    return dict(frame.attrs.get("quality", {"rows": len(frame), "rows_dropped": 0}))


def describe_quality(q: dict) -> str:
    """One line for a warning: the bad cells by kind and column, and the rows dropped ('' if none)."""
    parts = []
    for kind, label in (("non_numeric", "non-numeric"), ("non_finite", "infinite"), ("empty", "empty")):
        cols = q.get(kind, {})
        if cols:
            n = sum(cols.values())
            where = ", ".join(f"{c} {k}" for c, k in cols.items())
            parts.append(f"{n} {label} cell{'s' if n != 1 else ''} ({where})")
    if not parts and not q.get("rows_dropped"):
        return ""
    out = ", ".join(parts) or "no bad cells"
    return out + f"; {q.get('rows_dropped', 0)} of {q.get('rows', 0)} rows dropped"


def _need(df: pd.DataFrame, wanted: Mapping[str, str], where: str) -> None:
    missing = [f"{k} (column {v!r})" for k, v in wanted.items() if v not in df.columns]
    if missing:
        raise InputError(
            f"{where}: missing column(s) {', '.join(missing)}; columns found: {', '.join(map(str, df.columns))}"
            f"; name others with --columns KEY=COLUMN"
        )


def read_forces(
    source: str | Path | pd.DataFrame, columns: Mapping[str, str] | None = None, fz_sign: float = 1.0
) -> pd.DataFrame:
    """Read a force log into ``t_s, Fx_N, Fy_N, FN_N`` (+ ``d_mm`` and ``frame`` when named).

    Default columns ``t_s`` (or ``timestamp``/``time`` holding timestamps), ``Fx_N``, ``Fy_N``
    (optional: 0 when absent), ``Fz_N`` (or ``FN_N``); others via ``columns`` (keys t, Fx, Fy, Fz
    or FN, d (depth mm), frame). fz_sign = -1 for loggers where compression is negative.
    Missing columns raise InputError (exit 2) listing the columns found.
    """
    where = f"--forces {source}" if not isinstance(source, pd.DataFrame) else "forces"
    df = source.copy() if isinstance(source, pd.DataFrame) else _read_csv(source, "--forces")
    cols = dict(columns or {})
    if "t" not in cols:
        cols["t"] = next((c for c in ("t_s", "timestamp", "time") if c in df.columns), "t_s")
    cols.setdefault("Fx", "Fx_N")
    if "FN" not in cols and "Fz" not in cols:
        cols["Fz"] = "Fz_N" if "Fz_N" in df.columns or "FN_N" not in df.columns else "FN_N"
    required = {k: cols[k] for k in ("t", "Fx", "Fz", "FN") if k in cols}
    if "Fy" in cols:
        required["Fy"] = cols["Fy"]
    for k in ("d", "frame"):
        if k in cols:
            required[k] = cols[k]
    _need(df, required, where)
    counts: dict = {}
    out = pd.DataFrame({"t_s": _time_seconds(df[cols["t"]], cols["t"], where)})
    out["Fx_N"] = _numbers(df, cols["Fx"], where, counts)
    fy = cols.get("Fy", "Fy_N")
    out["Fy_N"] = _numbers(df, fy, where, counts) if fy in df.columns else 0.0
    fn = cols.get("FN", cols.get("Fz"))
    out["FN_N"] = fz_sign * _numbers(df, fn, where, counts)
    if "d" in cols:
        out["d_mm"] = _numbers(df, cols["d"], where, counts)
    if "frame" in cols:
        out["frame"] = df[cols["frame"]].to_numpy()
    usable = np.isfinite(out["Fx_N"].to_numpy()) & np.isfinite(out["FN_N"].to_numpy())
    rows = len(out)
    out = out.loc[usable].sort_values("t_s", kind="stable").reset_index(drop=True)
    if out.empty:
        raise InputError(f"{where}: no row has both {cols['Fx']!r} and {fn!r} as numbers")
    out.attrs["quality"] = {"rows": rows, "rows_dropped": int(rows - usable.sum()), **counts}
    return out


def read_area(source: str | Path | pd.DataFrame, columns: Mapping[str, str] | None = None) -> pd.DataFrame:
    """Read an area log into ``t_s, area_mm2`` (rows with ok = False or NaN area dropped).

    Default columns ``t_s`` and ``area_mm2`` (``contactlab frames``' area.csv); others via
    ``columns`` keys t and A (the force log's t key is not reused here unless named ``t_area``).
    """
    where = f"--area {source}" if not isinstance(source, pd.DataFrame) else "area"
    df = source.copy() if isinstance(source, pd.DataFrame) else _read_csv(source, "--area")
    cols = {"t": "t_s", "A": "area_mm2"}
    if columns:
        cols.update({k: v for k, v in columns.items() if k in ("A",)})
        if "t_area" in columns:
            cols["t"] = columns["t_area"]
    _need(df, cols, where)
    counts: dict = {}
    t = _time_seconds(df[cols["t"]], cols["t"], where)
    area = pd.to_numeric(df[cols["A"]], errors="coerce").to_numpy(float)
    if len(df) and not np.isfinite(area).any():
        raise InputError(
            f"{where}: column {cols['A']!r} holds no finite number (did `frames` run without --px-per-mm?)"
        )
    out = pd.DataFrame({"t_s": t, "area_mm2": _numbers(df, cols["A"], where, counts)})
    rows = len(out)
    if "ok" in df.columns:
        ok = df["ok"].astype(str).str.lower().isin(("true", "1", "1.0"))
        out = out.loc[ok.to_numpy()]
    out = out.dropna()
    if out.empty:
        raise InputError(
            f"{where}: no usable rows (every {cols['A']} NaN or ok = False; did `frames` run without --px-per-mm?)"
        )
    out = out.sort_values("t_s", kind="stable").reset_index(drop=True)
    counts.pop("empty", None)  # frames writes an empty area for a frame it could not measure: expected
    out.attrs["quality"] = {"rows": rows, "rows_dropped": rows - len(out), **counts}
    return out


def read_lattice_run(run_dir: str | Path) -> tuple[pd.DataFrame, pd.DataFrame, pd.Series, dict]:
    """A lattice run directory -> (forces, area, phases, facts) in lattice units.

    Reads ``timeseries.csv`` (t, phase, X, Y, Z, Fx, Fy, FN, A, ...) and, when present,
    ``config.toml`` for the ball radius and the indentation depth.
    """
    d = Path(run_dir)
    ts_path = d / "timeseries.csv"
    if not ts_path.is_file():
        raise InputError(f"--run {d}: no timeseries.csv (is it a `contactlab slide` run directory?)")
    ts = _read_csv(ts_path, "--run")
    _need(ts, {k: k for k in ("t", "Fx", "FN", "A")}, f"--run {ts_path}")
    forces = pd.DataFrame(
        {
            "t_s": ts["t"].to_numpy(float),
            "Fx_N": ts["Fx"].to_numpy(float),
            "Fy_N": ts["Fy"].to_numpy(float) if "Fy" in ts else 0.0,
            "FN_N": ts["FN"].to_numpy(float),
        }
    )
    if "Z" in ts.columns:
        forces["Z"] = ts["Z"].to_numpy(float)
    area = pd.DataFrame({"t_s": forces["t_s"], "area_mm2": ts["A"].to_numpy(float)})
    phases = ts["phase"].astype(str) if "phase" in ts.columns else None
    facts: dict = {}
    cfg = d / "config.toml"
    if cfg.is_file():
        import tomllib

        try:
            conf = tomllib.loads(cfg.read_text())
            facts["radius"] = conf.get("ball", {}).get("radius")
            facts["depth"] = conf.get("protocol", {}).get("indentation")
        except tomllib.TOMLDecodeError:
            pass
    return forces, area, phases, facts


def check_overlap(forces: pd.DataFrame, area: pd.DataFrame, where_f: str, where_a: str) -> int:
    """Refuse (InputError naming both logs and their time ranges) force and area logs that do not
    overlap in time, or where no force sample lies within the merge tolerance of an area sample.
    Returns how many force samples get no area (NaN A: p and tau are NaN there)."""
    tf, ta = forces["t_s"].to_numpy(float), area["t_s"].to_numpy(float)
    ranges = f"{where_f} (t = {tf.min():g} to {tf.max():g} s) and {where_a} (t = {ta.min():g} to {ta.max():g} s)"
    if tf.max() < ta.min() or ta.max() < tf.min():
        raise InputError(f"{ranges} do not overlap in time; do both logs use the same clock (--columns t=, t_area=)?")
    merged = merge_forces_area(forces[["t_s"]], area)
    missing = int(merged["A_mm2"].isna().sum())
    if missing == len(merged):
        raise InputError(f"{ranges}: no force sample lies near an area sample in time; nothing to divide")
    return missing


def merge_forces_area(forces: pd.DataFrame, area: pd.DataFrame | None, tolerance: float | None = None) -> pd.DataFrame:
    """Each force sample gets the area of the nearest area sample in time (pandas.merge_asof).

    tolerance (s): largest time distance accepted (default 1.5 x the coarser sampling interval);
    force samples further from any area sample get NaN area.
    """
    f = forces.sort_values("t_s", kind="stable").reset_index(drop=True)
    if area is None:
        f["A_mm2"] = np.nan
        return f
    a = area[["t_s", "area_mm2"]].dropna().sort_values("t_s", kind="stable")
    if tolerance is None:
        dt_f = float(np.median(np.diff(f["t_s"]))) if len(f) > 1 else 0.0
        dt_a = float(np.median(np.diff(a["t_s"]))) if len(a) > 1 else 0.0
        tolerance = 1.5 * max(dt_f, dt_a, 1e-9)
    m = pd.merge_asof(
        f, a.rename(columns={"area_mm2": "A_mm2"}), on="t_s", direction="nearest", tolerance=float(tolerance)
    )
    return m
