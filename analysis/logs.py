"""Reading the force and contact-area logs (or a lattice run) and merging them in time.

Conventions (the force log of docs/outputs.md): ``t_s`` (s), ``Fx_N`` (> 0 resists sliding in
+x, the first sliding direction), ``Fy_N``, ``Fz_N`` (> 0 compressive; F_N = Fz); the area log
``t_s, area_mm2`` (what ``contactlab frames`` writes). Missing or misnamed columns raise
InputError (exit 2) listing the columns found.

Logs as labs write them (:func:`analysis.tables.read_table`): the delimiter (, ; tab | whitespace)
and the decimal mark (. ,) are sniffed, a preamble (``#`` lines or free text) above the header, a
units row under it (``s,N,N,N``, ``[ms];[kN]``: s, ms, us, min, h; N, mN, kN; mm^2, um^2, cm^2,
m^2 are converted, as are units in a column's name: ``t_ms``, ``Time [ms]``), a delimiter at the
end of the data rows and footer lines are read past. Time is numbers (s, or the unit named), or
time stamps: a time of day (a log across midnight gains a day), a date day first when written
dd.mm.yyyy or when a first field is over 12, ISO 8601 with a UTC offset (a DST switch changes the
offset, not the seconds). When both logs have time stamps they share one clock. Exact duplicate
rows are dropped and counted (``duplicate_rows``). Refused (InputError, one line): time that goes
back by more than two samples (two acquisitions appended: the row is named), the header repeated
below it, rows with more fields than the header, no header, no rows of numbers.

Bad cells: a cell that is not a number (text) or is infinite counts as missing, and is counted
per column in the frame's ``attrs["quality"]`` (:func:`quality`; ``curves`` writes it into
summary.json's ``input_quality`` and warns). A force row without a usable F_x or F_N is dropped
before merging and phase finding, so that a block of bad rows is a gap in time that joins the
samples on either side (a sliding phase stays one phase) instead of a run of zeros or NaN that
splits it; an area row without a usable area is dropped likewise. A column with no number at all,
or a time column with a bad cell, is refused (InputError). :func:`check_overlap` refuses force and
area logs that do not overlap in time (or barely: one in ms beside one in s), :func:`check_sign`
compression logged as negative without ``--fz-sign -1``.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pandas as pd

from analysis.tables import MISSING, read_table, unit_token
from contactlab.errors import InputError

__all__ = [
    "parse_columns",
    "read_table",
    "read_forces",
    "read_area",
    "read_lattice_run",
    "merge_forces_area",
    "quality",
    "describe_quality",
    "align_clocks",
    "check_overlap",
    "check_sign",
    "typical_step",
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
    """A CSV this project wrote (a lattice run's timeseries.csv): plain pandas."""
    p = Path(path)
    if not p.is_file():
        raise InputError(f"{what} {p}: no such file")
    try:
        df = pd.read_csv(p)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise InputError(f"{what} {p}: not a readable CSV ({' '.join(str(exc).split())})") from exc
    df.columns = [str(c).strip() for c in df.columns]
    if df.empty:
        raise InputError(f"{what} {p}: a header ({', '.join(map(str, df.columns))}) but no rows")
    return df


# ------------------------------------------------------------------------------------- units
_SCALES = {
    "time": {"s": 1.0, "sec": 1.0, "secs": 1.0, "second": 1.0, "seconds": 1.0, "ms": 1e-3, "msec": 1e-3,
             "us": 1e-6, "µs": 1e-6, "μs": 1e-6, "min": 60.0, "h": 3600.0, "hr": 3600.0},
    "force": {"N": 1.0, "mN": 1e-3, "kN": 1e3, "cN": 1e-2, "uN": 1e-6, "µN": 1e-6, "μN": 1e-6, "newton": 1.0,
              "newtons": 1.0},
    "area": {"mm2": 1.0, "mm^2": 1.0, "mm²": 1.0, "um2": 1e-6, "um^2": 1e-6, "um²": 1e-6, "µm2": 1e-6, "µm^2": 1e-6,
             "µm²": 1e-6, "μm2": 1e-6, "μm²": 1e-6, "cm2": 100.0, "cm^2": 100.0, "cm²": 100.0, "m2": 1e6,
             "m^2": 1e6, "m²": 1e6},
}  # fmt: skip
_NAME_UNIT = re.compile(r"(?:[\[(]\s*([^\])]+?)\s*[\])]|_([A-Za-zµμ]+[0-9²^]*))\s*$")


def _unit_scale(kind: str, column: str, units: Mapping[str, str]) -> tuple[float, str]:
    """(factor onto s, N or mm^2; the unit) of a column of kind time, force or area: from the
    units row, else from its name (``t_ms``, ``Time [ms]``, ``Fz (kN)``); (1, "") when neither
    names a unit of that kind."""
    table = _SCALES[kind]
    row = unit_token(units.get(column, ""))
    hit = _NAME_UNIT.search(column)
    for u in (row, *(hit.groups() if hit else ())):
        if u:
            factor = table.get(u, table.get(u.lower()))
            if factor is not None:
                return factor, u
    return 1.0, ""


# ------------------------------------------------------------------------------------- time
_TOD = r"(\d{1,2}):(\d{2})(?::(\d{2}(?:\.\d*)?))?\s*([AaPp][Mm])?"
_DMY = r"(\d{1,2})([./-])(\d{1,2})\2(\d{4}|\d{2})(?:[ T]+(.+))?"
_OFFSET = r"(?:Z|[+-]\d{2}:?\d{2})$"


def _row(k: int, rows: np.ndarray, lines: np.ndarray | None) -> str:
    """How a message names row k of a read log: its data row (1-based) and its line in the file."""
    return f"data row {int(rows[k])}" + (f", line {int(lines[k])}" if lines is not None else "")


def _parse_datetimes(s: pd.Series, utc: bool) -> pd.Series:
    """Time stamps: ISO 8601 if most cells are, else each cell's own format (month first if
    ambiguous); cells that are none are NaT."""
    import warnings

    with warnings.catch_warnings():  # pandas warns that it guesses the format of each cell
        warnings.simplefilter("ignore")
        ts = pd.to_datetime(s, format="ISO8601", errors="coerce", utc=utc)
        if ts.notna().sum() < s.notna().sum():
            try:
                other = pd.to_datetime(s, format="mixed", errors="coerce", utc=utc)
            except (ValueError, TypeError):
                other = ts
            if other.notna().sum() > ts.notna().sum():
                ts = other
    return ts


def _epoch_s(ts: pd.Series) -> np.ndarray:
    zero = pd.Timestamp(0, tz=ts.dt.tz) if ts.dt.tz is not None else pd.Timestamp(0)
    return (ts - zero).dt.total_seconds().to_numpy(dtype=float)


def _dates(s: pd.Series, utc: bool) -> tuple[np.ndarray, bool, str]:
    """d.m.y, d/m/y or d-m-y dates (and a time after them) -> (epoch s, day first, why): day
    first when a first field is over 12, month first when a second one is, else day first for
    '.' and '-' (dd.mm.yyyy), and for '/' the reading whose time runs forward most smoothly."""
    parts = s.str.extract(_DMY)
    a, b = pd.to_numeric(parts[0]), pd.to_numeric(parts[2])
    y = pd.to_numeric(parts[3])
    y = y.where(y >= 100, y + 2000)
    rest = parts[4].fillna("00:00:00")

    def epoch(day: pd.Series, month: pd.Series) -> np.ndarray:
        iso = (y.astype("Int64").astype(str) + "-" + month.astype("Int64").astype(str).str.zfill(2) + "-"
               + day.astype("Int64").astype(str).str.zfill(2) + " " + rest)  # fmt: skip
        return _epoch_s(_parse_datetimes(iso.where(parts[0].notna()), utc))

    seps = set(parts[1].dropna())
    if (a > 12).any():
        return epoch(a, b), True, "a first field over 12"
    if (b > 12).any():
        return epoch(b, a), False, "a second field over 12"
    if seps - {"/"}:
        return epoch(a, b), True, f"dd{next(iter(seps - {'/'}))}mm{next(iter(seps - {'/'}))}yyyy"
    day_first, month_first = epoch(a, b), epoch(b, a)

    def rough(e: np.ndarray) -> tuple[int, float]:
        d = np.diff(e[np.isfinite(e)])
        return (int((d < 0).sum()), float(np.abs(d).max()) if d.size else 0.0)

    if rough(day_first) < rough(month_first):
        return day_first, True, "the time runs forward smoothly so"
    if rough(month_first) < rough(day_first):
        return month_first, False, "the time runs forward smoothly so"
    return month_first, False, "dd/mm and mm/dd read alike"


def _time_seconds(
    col: pd.Series,
    name: str,
    where: str,
    rows: np.ndarray | None = None,
    lines: np.ndarray | None = None,
    decimal: str = ".",
    scale: float = 1.0,
) -> tuple[np.ndarray, dict]:
    """A time column as seconds -> (t, its clock): numbers times ``scale`` (s per unit); time
    stamps as seconds since the first row. A time of day gains a day where it falls back by
    more than 12 h (midnight), numbers where they fall back from the last seconds of a day (within
    three samples of 86400 s) to its first (seconds of the day); dates with a UTC offset are
    compared in UTC (a DST switch changes the offset, not the seconds). clock: ``kind`` (numbers,
    time_of_day, datetime, datetime_utc), ``t0`` (the first row's seconds of the day, or since
    1970), and how the format was read.
    An empty, non-numeric or infinite time is refused (a row without a time has no place)."""
    rows = np.arange(1, len(col) + 1) if rows is None else rows
    numbers = pd.to_numeric(col, errors="coerce")
    if decimal == "," and not pd.api.types.is_numeric_dtype(col):
        numbers = pd.to_numeric(col.astype(str).str.replace(",", ".", regex=False), errors="coerce")
    clock: dict = {"kind": "numbers"}
    if pd.api.types.is_numeric_dtype(col) or numbers.notna().mean() > 0.5:  # numbers, maybe a few bad cells
        t = numbers.to_numpy(dtype=float) * scale
        ok = np.flatnonzero(np.isfinite(t))
        step = typical_step(t[ok])
        d = np.diff(t[ok])
        wrap = (np.abs(d + 86400.0) <= 3 * step) & (t[ok][:-1] >= 86400.0 - 3 * step) if step > 0 else d < -np.inf
        if wrap.any():  # seconds of the day across midnight: the day goes on
            t[ok] = t[ok] + 86400.0 * np.concatenate([[0], np.cumsum(wrap)])
            clock["format"] = "seconds of the day"
            clock["midnights"] = int(wrap.sum())
    else:
        s = col.astype("string").str.strip()
        s = s.where(~s.str.lower().isin(MISSING) & col.notna().to_numpy())
        s = s.str.replace(r"(\d:\d{2}),(\d)", r"\1.\2", regex=True)  # a decimal comma in the seconds
        vals = s.dropna()
        if vals.str.fullmatch(_TOD).mean() > 0.5:
            parts = s.str.extract(_TOD)
            hour = pd.to_numeric(parts[0]).to_numpy(float)
            ampm = parts[3].fillna("").str.lower().to_numpy(dtype=str)
            hour = np.where((ampm == "pm") & (hour < 12), hour + 12, np.where((ampm == "am") & (hour == 12), 0, hour))
            sod = hour * 3600 + pd.to_numeric(parts[1]).to_numpy(float) * 60
            sod = sod + np.nan_to_num(pd.to_numeric(parts[2]).to_numpy(float))
            ok = np.flatnonzero(np.isfinite(sod))
            t = np.full(sod.shape, np.nan)
            if ok.size:
                back = np.diff(sod[ok]) < -43200  # midnight: the clock starts the day again
                days = np.concatenate([[0], np.cumsum(back)])
                t[ok] = sod[ok] + 86400.0 * days - sod[ok[0]]
                clock = {"kind": "time_of_day", "t0": float(sod[ok[0]]), "format": "time of day"}
                if days[-1]:
                    clock["midnights"] = int(days[-1])
        elif vals.empty:
            t = np.full(len(col), np.nan)
        else:
            utc = bool(vals.str.contains(_OFFSET).any())
            if vals.str.fullmatch(_DMY).mean() > 0.5:
                e, day_first, why = _dates(s, utc)
                clock["format"] = f"{'day' if day_first else 'month'} first ({why})"
            else:
                ts = _parse_datetimes(s, utc)
                if ts.notna().sum() <= 0.5 * len(vals):
                    raise InputError(f"{where}: time column {name!r} is neither numbers (s) nor timestamps "
                                     f"(e.g. {vals.iloc[0]!r})")  # fmt: skip
                e = _epoch_s(ts)
                clock["format"] = "ISO 8601 with UTC offsets" if utc else "time stamps"
            ok = np.flatnonzero(np.isfinite(e))
            t = e - (e[ok[0]] if ok.size else 0.0)
            clock.update(kind="datetime_utc" if utc else "datetime", t0=float(e[ok[0]]) if ok.size else 0.0)
    bad = np.flatnonzero(~np.isfinite(t))
    if bad.size:
        raise InputError(
            f"{where}: time column {name!r} has {bad.size} empty, non-numeric or infinite values "
            f"(first in {_row(int(bad[0]), rows, lines)}: {col.iloc[int(bad[0])]!r}); every row needs a time"
        )
    return t, clock


def typical_step(t: np.ndarray) -> float:
    """The typical sampling interval of times t (s): the median of the positive steps (repeated
    time stamps do not make it 0); 0 if no step is positive."""
    d = np.diff(np.asarray(t, dtype=float))
    d = d[np.isfinite(d) & (d > 0)]
    return float(np.median(d)) if d.size else 0.0


def _check_time_order(t: np.ndarray, col: pd.Series, where: str, rows: np.ndarray, lines: np.ndarray | None,
                      clock: dict) -> int:  # fmt: skip
    """Refuse time that goes back by more than two typical steps (two acquisitions appended, or
    naive local time at the end of summer time), naming the row; returns how many smaller steps
    back (jitter) there were: sorting mends those."""
    col = col.reset_index(drop=True)
    d = np.diff(t)
    step = typical_step(t)
    back = np.flatnonzero(d < -2 * step) if step > 0 else np.flatnonzero(d < 0)
    if back.size:
        k = int(back[0]) + 1
        if clock.get("kind") == "numbers":
            what = f"from {t[k - 1]:g} s to {t[k]:g} s"
        else:
            what = f"from {col.iloc[k - 1]!r} to {col.iloc[k]!r} ({d[k - 1]:g} s)"
        hint = ""
        if clock.get("kind") in ("datetime", "time_of_day") and abs(-d[k - 1] - 3600) <= 36 + 2 * step:
            hint = ("; or local time set back an hour at the end of summer time? write the time stamps with "
                    "their UTC offset (ISO 8601, e.g. 2026-10-25T02:30:00+01:00)")  # fmt: skip
        raise InputError(
            f"{where}: time {col.name!r} goes back {what} at {_row(k, rows, lines)}: two acquisitions appended? "
            f"split the file there and give each part as its own --forces/--area pair{hint}"
        )
    return int((d < 0).sum())


def _numbers(
    df: pd.DataFrame, name: str, where: str, counts: dict, decimal: str = ".", scale: float = 1.0
) -> np.ndarray:
    """Column ``name`` as floats (times ``scale``: its unit onto N or mm^2); text and infinite
    cells become NaN and are counted in ``counts`` (``non_numeric``, ``non_finite``, ``empty``:
    per column). A column without one number is refused."""
    raw = df[name]
    conv = raw
    if decimal == "," and not pd.api.types.is_numeric_dtype(raw):
        conv = raw.astype("string").str.replace(",", ".", regex=False)
    x = pd.to_numeric(conv, errors="coerce").to_numpy(float, copy=True)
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
    return x * scale if scale != 1.0 else x


def quality(frame: pd.DataFrame) -> dict:
    """What :func:`read_forces` or :func:`read_area` found wrong in a log: ``rows`` (read),
    ``rows_dropped`` (with the duplicates), ``duplicate_rows`` (exact copies of an earlier row)
    and per column ``non_numeric``, ``non_finite`` and ``empty`` cell counts; ``format`` says how
    a lab's file was read (delimiter, decimal, units, time format; only what is not a plain CSV)."""
    return dict(frame.attrs.get("quality", {"rows": len(frame), "rows_dropped": 0}))


def describe_quality(q: dict) -> str:
    """One line for a warning: the bad cells by kind and column, the duplicate rows and the rows
    dropped ('' if none)."""
    parts = []
    for kind, label in (("non_numeric", "non-numeric"), ("non_finite", "infinite"), ("empty", "empty")):
        cols = q.get(kind, {})
        if cols:
            n = sum(cols.values())
            where = ", ".join(f"{c} {k}" for c, k in cols.items())
            parts.append(f"{n} {label} cell{'s' if n != 1 else ''} ({where})")
    if q.get("duplicate_rows"):
        n = q["duplicate_rows"]
        parts.append(f"{n} exact duplicate row{'s' if n != 1 else ''}")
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


_TIME_NAMES = ("t_s", "timestamp", "time")


def _default_time(df: pd.DataFrame) -> str:
    """The time column when none is named: t_s, timestamp or time (in any case), else t_s."""
    low = {str(c).lower(): c for c in df.columns}
    return next((c for c in _TIME_NAMES if c in df.columns), next((low[c] for c in _TIME_NAMES if c in low), "t_s"))


def _load(source: str | Path | pd.DataFrame, what: str, wanted: set[str], example: str) -> tuple[pd.DataFrame, dict]:
    """Read a log (a file: :func:`read_table`; a DataFrame as it is); info: rows (data row
    numbers), lines (the file's lines; None), format, units, decimal, read (rows), dup (the exact
    duplicates of an earlier row: dropped by :func:`_time`)."""
    if isinstance(source, pd.DataFrame):
        df, lines, info = source.copy().reset_index(drop=True), None, {"format": {}, "units": {}, "decimal": "."}
    else:
        df, lines, info = read_table(source, what, wanted, example)
    first = df.iloc[:, 0] if df.shape[1] else pd.Series(dtype=float)
    info["dup"] = df.duplicated().to_numpy() if first.duplicated().any() else np.zeros(len(df), bool)
    info["read"], info["duplicates"] = len(df), int(info["dup"].sum())
    info["rows"] = np.arange(1, len(df) + 1)
    info["lines"] = lines
    return df, info


def _time(df: pd.DataFrame, name: str, where: str, info: dict) -> tuple[pd.DataFrame, np.ndarray, dict]:
    """The time column in s (:func:`_time_seconds`, its unit from the units row or its name),
    its order checked (:func:`_check_time_order`: on the rows without their exact duplicates,
    naming the row of the file where time goes back); -> (the rows without the duplicates, their
    time, the clock)."""
    scale, unit = _unit_scale("time", name, info["units"])
    rows, lines = info["rows"], info["lines"]
    t, clock = _time_seconds(df[name], name, where, rows, lines, info["decimal"], scale)
    if unit and scale != 1.0 and clock["kind"] == "numbers":
        info["format"].setdefault("units", {})[name] = unit
    keep = ~info["dup"]
    try:
        _check_time_order(t, df[name], where, rows, lines, clock)
    except InputError as exc:  # unless only the duplicates (a block written twice) go back
        if keep.all():
            raise
        try:
            _check_time_order(t[keep], df[name][keep], where, rows[keep], lines[keep] if lines is not None else None,
                              clock)  # fmt: skip
        except InputError:
            raise exc from None
    jitter = int((np.diff(t[keep]) < 0).sum())
    fmt = info["format"]
    if "format" in clock:
        fmt["time"] = clock["format"] + (f", {clock['midnights']} midnight(s) crossed" if "midnights" in clock else "")
    if jitter:
        fmt["rows_out_of_order"] = jitter
    if keep.all():
        return df, t, clock
    return df.loc[keep].reset_index(drop=True), t[keep], clock


def _scaled(df: pd.DataFrame, name: str, kind: str, where: str, counts: dict, info: dict) -> np.ndarray:
    scale, unit = _unit_scale(kind, name, info["units"])
    if unit and scale != 1.0:
        info["format"].setdefault("units", {})[name] = unit
    return _numbers(df, name, where, counts, info["decimal"], scale)


def _finish(out: pd.DataFrame, info: dict, counts: dict, clock: dict) -> pd.DataFrame:
    q = {"rows": info["read"], "rows_dropped": int(info["read"] - len(out))}
    if info["duplicates"]:
        q["duplicate_rows"] = info["duplicates"]
    q.update(counts)
    if info["format"]:
        q["format"] = info["format"]
    out.attrs["quality"] = q
    out.attrs["clock"] = clock
    return out


def read_forces(
    source: str | Path | pd.DataFrame, columns: Mapping[str, str] | None = None, fz_sign: float = 1.0
) -> pd.DataFrame:
    """Read a force log into ``t_s, Fx_N, Fy_N, FN_N`` (s, N; + ``d_mm`` and ``frame`` when named).

    Default columns ``t_s`` (or ``timestamp``/``time`` holding timestamps), ``Fx_N``, ``Fy_N``
    (optional: 0 when absent), ``Fz_N`` (or ``FN_N``); others via ``columns`` (keys t, Fx, Fy, Fz
    or FN, d (depth mm), frame). fz_sign = -1 for loggers where compression is negative.
    A file is read as labs write it (:func:`read_table`; units onto s and N); exact duplicate
    rows are dropped and counted; time that goes back (two acquisitions appended) is refused.
    Missing columns raise InputError (exit 2) listing the columns found.
    """
    where = f"--forces {source}" if not isinstance(source, pd.DataFrame) else "forces"
    cols = dict(columns or {})
    wanted = {*_TIME_NAMES, "Fx_N", "Fy_N", "Fz_N", "FN_N"} | {v for k, v in cols.items() if k not in ("A", "t_area")}
    df, info = _load(source, "--forces", wanted, "t_s,Fx_N,Fy_N,Fz_N")
    if "t" not in cols:
        cols["t"] = _default_time(df)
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
    df, t, clock = _time(df, cols["t"], where, info)
    out = pd.DataFrame({"t_s": t})
    out["Fx_N"] = _scaled(df, cols["Fx"], "force", where, counts, info)
    fy = cols.get("Fy", "Fy_N")
    out["Fy_N"] = _scaled(df, fy, "force", where, counts, info) if fy in df.columns else 0.0
    fn = cols.get("FN", cols.get("Fz"))
    out["FN_N"] = fz_sign * _scaled(df, fn, "force", where, counts, info)
    if "d" in cols:
        out["d_mm"] = _numbers(df, cols["d"], where, counts, info["decimal"])
    if "frame" in cols:
        out["frame"] = df[cols["frame"]].to_numpy()
    usable = np.isfinite(out["Fx_N"].to_numpy()) & np.isfinite(out["FN_N"].to_numpy())
    out = out.loc[usable].sort_values("t_s", kind="stable").reset_index(drop=True)
    if out.empty:
        raise InputError(f"{where}: no row has both {cols['Fx']!r} and {fn!r} as numbers")
    out = _finish(out, info, counts, clock)
    out.attrs["columns"] = {"t": cols["t"], "Fx": cols["Fx"], "FN": fn, "fz_sign": fz_sign}
    return out


def read_area(source: str | Path | pd.DataFrame, columns: Mapping[str, str] | None = None) -> pd.DataFrame:
    """Read an area log into ``t_s, area_mm2`` (s, mm^2; rows with ok = False or NaN area dropped).

    Default columns ``t_s`` (or ``timestamp``/``time``) and ``area_mm2`` (``contactlab frames``'
    area.csv); others via ``columns`` keys t_area and A (the force log's t key is not reused
    here). A file is read as labs write it (:func:`read_table`; units onto s and mm^2); exact
    duplicate rows are dropped and counted; time that goes back is refused.
    """
    where = f"--area {source}" if not isinstance(source, pd.DataFrame) else "area"
    columns = columns or {}
    wanted = {*_TIME_NAMES, "area_mm2", "frame", "ok"} | {columns[k] for k in ("A", "t_area") if k in columns}
    df, info = _load(source, "--area", wanted, "t_s,area_mm2")
    cols = {"t": columns.get("t_area", _default_time(df)), "A": columns.get("A", "area_mm2")}
    _need(df, cols, where)
    counts: dict = {}
    df, t, clock = _time(df, cols["t"], where, info)
    raw = df[cols["A"]]
    if info["decimal"] == "," and not pd.api.types.is_numeric_dtype(raw):
        raw = raw.astype("string").str.replace(",", ".", regex=False)
    if len(df) and not np.isfinite(pd.to_numeric(raw, errors="coerce").to_numpy(float)).any():
        raise InputError(
            f"{where}: column {cols['A']!r} holds no finite number (did `frames` run without --px-per-mm?)"
        )
    out = pd.DataFrame({"t_s": t, "area_mm2": _scaled(df, cols["A"], "area", where, counts, info)})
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
    return _finish(out, info, counts, clock)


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
            facts["velocity"] = conf.get("protocol", {}).get("velocity")
            facts["lattice_velocity"] = facts["velocity"]
        except tomllib.TOMLDecodeError:
            pass
    return forces, area, phases, facts


def align_clocks(forces: pd.DataFrame, area: pd.DataFrame) -> pd.DataFrame:
    """The area log on the force log's clock when both have time stamps of the same kind (each
    is read as seconds since its own first row): its ``t_s`` shifted by the difference of their
    first rows (s; times of day within +-12 h). Otherwise the area log as it is."""
    cf, ca = forces.attrs.get("clock", {}), area.attrs.get("clock", {})
    kind = cf.get("kind")
    if kind in (None, "numbers") or kind != ca.get("kind"):
        return area
    shift = float(ca["t0"] - cf["t0"])
    if kind == "time_of_day":
        shift = (shift + 43200.0) % 86400.0 - 43200.0
    if shift == 0.0:
        return area
    out = area.copy()
    out["t_s"] = out["t_s"] + shift
    out.attrs = {**area.attrs, "clock": {**ca, "shifted_s": shift}}
    return out


def check_overlap(forces: pd.DataFrame, area: pd.DataFrame, where_f: str, where_a: str) -> int:
    """Refuse (InputError naming both logs and their time ranges) force and area logs that do not
    overlap in time, that overlap over less than 5 % of the longer one's span (one in ms, or
    min, beside one in s), or where no force sample lies within the merge tolerance of an area
    sample. Returns how many force samples get no area (NaN A: p and tau are NaN there)."""
    tf, ta = forces["t_s"].to_numpy(float), area["t_s"].to_numpy(float)
    ranges = f"{where_f} (t = {tf.min():g} to {tf.max():g} s) and {where_a} (t = {ta.min():g} to {ta.max():g} s)"
    if tf.max() < ta.min() or ta.max() < tf.min():
        raise InputError(f"{ranges} do not overlap in time; do both logs use the same clock (--columns t=, t_area=)?")
    span_f, span_a = float(np.ptp(tf)), float(np.ptp(ta))
    overlap = min(tf.max(), ta.max()) - max(tf.min(), ta.min())
    longer, shorter = max(span_f, span_a), min(span_f, span_a)
    if shorter > 0 and overlap < 0.05 * longer:
        which = where_a if span_a > span_f else where_f
        raise InputError(
            f"{ranges} barely overlap in time ({overlap:g} s, {100 * overlap / longer:.2g} % of the longer): "
            f"{which.split(' ', 1)[0]} spans {longer / shorter:.3g} times as long; is one log in ms (or min) and "
            "the other in s? write both in s, or name the unit in a units row under the header (e.g. ms)"
        )
    merged = merge_forces_area(forces[["t_s"]], area)
    missing = int(merged["A_mm2"].isna().sum())
    if missing == len(merged):
        raise InputError(f"{ranges}: no force sample lies near an area sample in time; nothing to divide")
    return missing


def _ranks(x: np.ndarray) -> np.ndarray:
    return pd.Series(x).rank().to_numpy(float)


def check_sign(forces: pd.DataFrame, area: pd.DataFrame, where: str, fz_sign: float = 1.0) -> None:
    """Refuse compression read as negative: F_N (N) below 0 in most samples in contact (A over
    10 % of its largest) and falling as the area grows (a rank correlation of F_N with A below
    -0.3 while the contact is loaded, from the first contact to 90 % of the largest area; over
    all the contact if that is too short), or below 0 in 95 % of them and uncorrelated with A (a
    log without its loading). A log of mostly tensile (adhesive) contact, where F_N grows with A,
    is not refused. The message suggests --fz-sign -1, or leaving it out when it
    was given."""
    m = merge_forces_area(forces[["t_s", "FN_N"]], area)
    A, FN = m["A_mm2"].to_numpy(float), m["FN_N"].to_numpy(float)
    ok = np.isfinite(A) & np.isfinite(FN)
    if ok.sum() < 10 or not (A[ok] > 0).any():
        return
    amax = float(A[ok].max())
    contact = ok & (A > 0.1 * amax)
    n = int(contact.sum())
    if n < 10:
        return
    negative = float(np.mean(FN[contact] < 0))
    if negative <= 0.5:
        return
    idx = np.flatnonzero(contact)
    top = idx[np.argmax(A[idx] >= 0.9 * amax)]
    load = idx[idx <= top]
    sel = load if load.size >= 5 else idx
    if np.ptp(A[sel]) == 0 or np.ptp(FN[sel]) == 0:
        return
    rho = float(np.corrcoef(_ranks(A[sel]), _ranks(FN[sel]))[0, 1])
    if not (rho < -0.3 or (negative > 0.95 and abs(rho) < 0.3)):
        return
    col = forces.attrs.get("columns", {}).get("FN", "F_N")
    how = "falls as the area grows" if rho < -0.3 else "bears no relation to the area"
    fact = (f"{where}: F_N (column {col!r}{', times --fz-sign -1' if fz_sign < 0 else ''}) is negative in "
            f"{100 * negative:.0f} % of the {n} samples in contact and {how} (rank correlation {rho:.2f})")  # fmt: skip
    if fz_sign < 0:
        raise InputError(f"{fact}: this logger already writes compression as positive; leave out --fz-sign -1")
    raise InputError(f"{fact}: compression is logged as negative; give --fz-sign -1")


def merge_forces_area(forces: pd.DataFrame, area: pd.DataFrame | None, tolerance: float | None = None) -> pd.DataFrame:
    """Each force sample gets the area of the nearest area sample in time (pandas.merge_asof).

    tolerance (s): largest time distance accepted (default 1.5 x the coarser typical sampling
    interval, each the median of its positive steps: repeated time stamps do not shrink it);
    force samples further from any area sample get NaN area.
    """
    f = forces.sort_values("t_s", kind="stable").reset_index(drop=True)
    if area is None:
        f["A_mm2"] = np.nan
        return f
    a = area[["t_s", "area_mm2"]].dropna().sort_values("t_s", kind="stable")
    if tolerance is None:
        tolerance = 1.5 * max(typical_step(f["t_s"].to_numpy()), typical_step(a["t_s"].to_numpy()), 1e-9)
    m = pd.merge_asof(
        f, a.rename(columns={"area_mm2": "A_mm2"}), on="t_s", direction="nearest", tolerance=float(tolerance)
    )
    return m
