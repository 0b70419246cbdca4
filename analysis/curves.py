"""Forces + contact area -> p, tau, mu curves, the protocol phases and the friction landmarks.

Input conventions (the force log of ``CONTRACT.md``): ``t_s`` (s), ``Fx_N`` (> 0 resists sliding
in +x, the first sliding direction), ``Fy_N``, ``Fz_N`` (> 0 compressive; F_N = Fz); the area log
``t_s, area_mm2`` (what ``contactlab frames`` writes). Output ``curves.csv``: ``t_s, Fx_N, Fy_N,
FN_N, A_mm2, p_MPa = FN/A, tau_MPa = Fx/A, mu = |Fx|/FN, phase`` (N/mm^2 = MPa). On a lattice run
the same names carry lattice units (a = k1 = 1).

Phases found from the data (unless given): ``none`` (no contact), ``indentation`` (F_N rising),
``hold``, ``slide`` (F_x of the first sign), ``return`` (the opposite sign), ``pull_off`` (after the
last sliding phase). Landmarks (see :func:`landmarks`): tau0 of every sliding phase from its
stationary plateau, the stiction spike, stick-slip (sawtooth in F_x, jumps in A: period and
amplitude), reversal times, A against Hertz pi R d during indentation, and mu from the lattice
seed's eq. (11) with tau0.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.signal import find_peaks

from contactlab import stickslip, theory
from contactlab.errors import InputError

__all__ = [
    "CURVES_COLUMNS",
    "parse_columns",
    "read_forces",
    "read_area",
    "read_lattice_run",
    "merge_forces_area",
    "detect_phases",
    "landmarks",
    "compute_curves",
    "CurvesResult",
    "analyse_curves",
]

CURVES_COLUMNS = ["t_s", "Fx_N", "Fy_N", "FN_N", "A_mm2", "p_MPa", "tau_MPa", "mu", "phase"]
SLIDING = ("slide", "return")


# ------------------------------------------------------------------------------------- input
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
    return df


def _time_seconds(col: pd.Series, name: str, where: str) -> np.ndarray:
    """A time column as seconds: numbers as they are, timestamps as seconds since the first row."""
    if pd.api.types.is_numeric_dtype(col):
        return col.to_numpy(dtype=float)
    try:
        ts = pd.to_datetime(col)
    except (ValueError, TypeError) as exc:
        raise InputError(f"{where}: time column {name!r} is neither numbers (s) nor timestamps") from exc
    return (ts - ts.iloc[0]).dt.total_seconds().to_numpy(dtype=float)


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
    out = pd.DataFrame({"t_s": _time_seconds(df[cols["t"]], cols["t"], where)})
    out["Fx_N"] = pd.to_numeric(df[cols["Fx"]], errors="coerce").to_numpy(float)
    fy = cols.get("Fy", "Fy_N")
    out["Fy_N"] = pd.to_numeric(df[fy], errors="coerce").to_numpy(float) if fy in df.columns else 0.0
    fn = cols.get("FN", cols.get("Fz"))
    out["FN_N"] = fz_sign * pd.to_numeric(df[fn], errors="coerce").to_numpy(float)
    if "d" in cols:
        out["d_mm"] = pd.to_numeric(df[cols["d"]], errors="coerce").to_numpy(float)
    if "frame" in cols:
        out["frame"] = df[cols["frame"]].to_numpy()
    if out["t_s"].isna().any():
        raise InputError(f"{where}: time column {cols['t']!r} has empty or non-numeric values")
    return out.sort_values("t_s", kind="stable").reset_index(drop=True)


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
    out = pd.DataFrame(
        {
            "t_s": _time_seconds(df[cols["t"]], cols["t"], where),
            "area_mm2": pd.to_numeric(df[cols["A"]], errors="coerce").to_numpy(float),
        }
    )
    if "ok" in df.columns:
        ok = df["ok"].astype(str).str.lower().isin(("true", "1", "1.0"))
        out = out.loc[ok.to_numpy()]
    out = out.dropna()
    if out.empty:
        raise InputError(
            f"{where}: no usable rows (every {cols['A']} NaN or ok = False; did `frames` run without --px-per-mm?)"
        )
    return out.sort_values("t_s", kind="stable").reset_index(drop=True)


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


# ------------------------------------------------------------------------------------ phases
def _smooth(x: np.ndarray, w: int) -> np.ndarray:
    if w <= 1:
        return x.copy()
    return pd.Series(x).rolling(w, center=True, min_periods=1).median().to_numpy()


def _noise(x: np.ndarray) -> float:
    d = np.diff(x[np.isfinite(x)])
    if d.size < 3:
        return 0.0
    return float(1.4826 * np.median(np.abs(d - np.median(d))) / math.sqrt(2.0))


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """Half-open index ranges [a, b) where mask is True."""
    m = np.concatenate([[False], np.asarray(mask, bool), [False]])
    d = np.diff(m.astype(np.int8))
    return list(zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1), strict=True))


def detect_phases(t: np.ndarray, Fx: np.ndarray, FN: np.ndarray, A: np.ndarray | None = None) -> np.ndarray:
    """Label each sample none / indentation / hold / slide / return / pull_off from the forces.

    Sliding: |F_x| (rolling median) above a quarter of its 99th percentile, extended back to
    where it leaves the baseline; the first sign is "slide", the opposite sign "return", the
    boundary between them at the reversal (see :func:`reversal_time`). Indentation: from first
    contact (A > 0, else F_N above noise) to the maximum of F_N before sliding; hold: from there to
    sliding; pull_off: after the last sliding phase while in contact; none: no contact.
    """
    n = t.size
    labels = np.full(n, "none", dtype=object)
    if n == 0:
        return labels
    w = max(3, min(15, n // 200 * 2 + 3))
    fxs = _smooth(np.nan_to_num(Fx), w)
    fns = _smooth(np.nan_to_num(FN), w)
    scale = float(np.percentile(np.abs(fxs), 99)) if n else 0.0
    sx = _noise(Fx)
    sn = _noise(FN)
    contact = np.zeros(n, bool)
    fn_scale = float(np.percentile(np.abs(fns), 99))
    fn_thr = max(5 * sn, 0.02 * fn_scale)
    if A is not None and np.isfinite(A).any():
        contact = np.nan_to_num(A) > 0
        contact |= np.abs(fns) > fn_thr
    else:
        contact = np.abs(fns) > fn_thr
    active = np.zeros(n, bool)
    if scale > max(8 * sx, 1e-300):
        active = np.abs(fxs) > max(0.25 * scale, 5 * sx)
    base = max(4 * sx, 0.03 * scale)
    segs = []
    for a, b in _runs(active):
        if b - a < 3:
            continue
        s = np.sign(np.median(fxs[a:b]))
        while a > 0 and s * fxs[a - 1] > base:
            a -= 1
        while b < n and s * fxs[b] > base:
            b += 1
        if segs and segs[-1][2] == s and a - segs[-1][1] <= max(3, w):
            segs[-1] = (segs[-1][0], b, s)
        else:
            segs.append((a, b, s))
    if segs:
        first_sign = segs[0][2]
        # join opposite-sign neighbours at the reversal
        bounds = [[a, b, s] for a, b, s in segs]
        for k in range(len(bounds) - 1):
            a0, b0, s0 = bounds[k]
            a1, b1, s1 = bounds[k + 1]
            if s0 != s1 and a1 - b0 <= max(10, 4 * w):
                tr = reversal_time(t, Fx, a0, a1 + (b1 - a1) // 2, s0)
                cut = int(np.searchsorted(t, tr)) if math.isfinite(tr) else (b0 + a1) // 2
                cut = min(max(cut, a0 + 1), b1 - 1)
                bounds[k][1], bounds[k + 1][0] = cut, cut
        for a, b, s in bounds:
            labels[a:b] = "slide" if s == first_sign else "return"
        first = bounds[0][0]
        last = bounds[-1][1]
    else:
        first = last = n
    pre = np.flatnonzero(contact[:first])
    if pre.size:
        c0 = pre[0]
        k_max = c0
        if first > c0:  # the end of the rise: first sample within noise of the pre-sliding maximum
            top = float(np.max(fns[c0:first]))
            k_max = c0 + int(np.argmax(fns[c0:first] >= top - max(3 * sn, 0.005 * abs(top))))
        labels[c0 : k_max + 1] = "indentation"
        labels[k_max + 1 : first] = "hold"
        if not segs:  # no sliding: the hold ends where F_N falls clearly below its maximum (unloading)
            top = float(fns[k_max])
            below = np.flatnonzero(fns[k_max:] < top - max(5 * sn, 0.1 * abs(top)))
            if below.size:
                last = k_max + int(below[0])
                while last > k_max + 1 and fns[last - 1] < top - max(3 * sn, 0.005 * abs(top)):
                    last -= 1
        labels[:first][~contact[:first]] = "none"
    if last < n:
        post = np.flatnonzero(contact[last:])
        if post.size:
            end = last + post[-1] + 1
            labels[last:end] = "pull_off"
    return labels


def reversal_time(t: np.ndarray, Fx: np.ndarray, a: int, b: int, sign: float) -> float:
    """Time the drive reversed between sample a (in the first phase) and b (in the next one).

    The plateau level P just before the drop, a line fitted to F_x while it falls from 0.8 P to
    0.2 P (an elastic unloading at constant speed), and its intersection with P: the knee, where
    the unloading began. Falls back to the zero crossing when the drop is too fast to fit.
    """
    x = sign * np.nan_to_num(Fx[a:b])
    tt = t[a:b]
    if x.size < 4:
        return math.nan
    zc = np.flatnonzero((x[:-1] > 0) & (x[1:] <= 0))
    if zc.size == 0:
        return math.nan
    iz = int(zc[0])
    P_mid = float(np.median(x[: iz + 1][x[: iz + 1] > 0])) if np.any(x[: iz + 1] > 0) else 0.0
    j = iz
    while j > 0 and x[j] < 0.9 * P_mid:
        j -= 1
    w = max(3, min(20, j // 5 + 1))
    P = float(np.median(x[max(0, j - w) : j + 1]))
    drop = np.arange(j, iz + 2)
    drop = drop[drop < x.size]
    sel = drop[(x[drop] <= 0.8 * P) & (x[drop] >= 0.2 * P)]
    t_zero = tt[iz] + (tt[iz + 1] - tt[iz]) * x[iz] / (x[iz] - x[iz + 1]) if x[iz] != x[iz + 1] else tt[iz]
    if sel.size >= 2 and P > 0:
        slope, icpt = np.polyfit(tt[sel], x[sel], 1)
        if slope < 0:
            tk = (P - icpt) / slope
            if tt[max(0, j - w)] - 1e-9 <= tk <= t_zero + 1e-9:
                return float(tk)
    # too few samples on the drop: the last plateau sample
    return float(tt[j]) if P > 0 else float(t_zero)


# --------------------------------------------------------------------------------- landmarks
def _plateau(y: np.ndarray, w: int) -> tuple[float, int, int]:
    """Stationary plateau of y: (level, start, end) over the longest run near the late-phase median."""
    ok = np.isfinite(y)
    if ok.sum() < 3:
        return math.nan, 0, 0
    ys = _smooth(np.where(ok, y, np.nan), w)
    n = y.size
    late = y[n // 2 :][np.isfinite(y[n // 2 :])]
    m = float(np.median(late)) if late.size else float(np.nanmedian(y))
    for _ in range(2):
        dev = np.abs(y[ok] - m)
        sig = 1.4826 * float(np.median(dev))
        band = max(3 * sig / math.sqrt(max(w, 1)) * 2.0, 0.03 * abs(m), 1e-300)
        near = np.abs(ys - m) < band
        near &= np.isfinite(ys)
        runs = _runs(near)
        if not runs:
            return m, 0, n
        a, b = max(runs, key=lambda r: r[1] - r[0])
        seg = y[a:b][np.isfinite(y[a:b])]
        if seg.size:
            m = float(np.mean(seg))
    return m, int(a), int(b)


def stick_slip(t: np.ndarray, x: np.ndarray) -> dict:
    """Stick-slip of one signal over a plateau (:func:`contactlab.stickslip.detect`): a sawtooth that
    rises slowly and drops fast at a regular period.

    Returns the summary's record: ``detected``, ``n`` (drops found), ``period_s`` (NaN unless
    detected), ``amplitude`` (the median drop, x's units), ``interval_cv`` (std / mean of the
    intervals between drops), ``coherence`` and ``asymmetry`` (median rise over drop time).
    """
    r = stickslip.detect(t, x)
    return {
        "detected": r.is_stick_slip,
        "n": r.cycles,
        "period_s": r.period,
        "amplitude": r.amplitude,
        "interval_cv": r.interval_cv,
        "coherence": r.coherence,
        "asymmetry": r.asymmetry,
    }


def landmarks(
    df: pd.DataFrame,
    radius: float | None = None,
    modulus: float | None = None,
    poisson: float = 0.5,
    depth: float | None = None,
) -> dict:
    """Landmarks of a curves table (columns of ``CURVES_COLUMNS``); see the module docstring.

    radius (mm), modulus E (MPa), poisson nu, depth d0 (mm): for the Hertz comparison during
    indentation and eq. (11), mu = 3 pi (1 - nu^2) tau0 / (4E) sqrt(R/d0).
    Returns the summary dict (JSON-ready; NaN where a landmark is absent).
    """
    t = df["t_s"].to_numpy(float)
    Fx = df["Fx_N"].to_numpy(float)
    FN = df["FN_N"].to_numpy(float)
    A = df["A_mm2"].to_numpy(float)
    tau = df["tau_MPa"].to_numpy(float)
    ph = df["phase"].to_numpy(object)
    n = t.size
    sx = _noise(Fx)
    phases_out = []
    is_sliding = np.isin(ph, SLIDING)
    runs = []
    for a, b in _runs(is_sliding):  # split into runs of one label
        k = a
        for i in range(a + 1, b + 1):
            if i == b or ph[i] != ph[k]:
                runs.append((k, i))
                k = i
    reversals = []
    for k, (a, b) in enumerate(runs):
        name = str(ph[a])
        seg_t, seg_fx, seg_tau, seg_A = t[a:b], Fx[a:b], tau[a:b], A[a:b]
        sign = float(np.sign(np.nanmedian(seg_fx))) or 1.0
        m = b - a
        w = max(3, min(25, m // 40 * 2 + 1))
        P_abs = float(np.nanpercentile(np.abs(seg_fx), 90)) if m else math.nan
        prom = max(5 * sx, 0.05 * P_abs)
        pk, _ = find_peaks(_smooth(sign * np.nan_to_num(seg_fx), 3), prominence=prom)
        pk = [p for p in pk if sign * seg_fx[p] > 0.5 * P_abs]
        stiction = {"value_N": math.nan, "t_s": math.nan}
        start = 0
        if pk:
            p = int(pk[0])
            lo, hi = max(0, p - 2), min(m, p + 3)
            p = lo + int(np.argmax(sign * np.nan_to_num(seg_fx[lo:hi])))
            stiction = {"value_N": float(seg_fx[p]), "t_s": float(seg_t[p])}
            start = p
        tail = seg_tau[start:]
        tau0, pa, pb = _plateau(tail, w) if tail.size >= 3 else (math.nan, 0, 0)
        pa, pb = pa + start, pb + start
        fx0, _, _ = _plateau(seg_fx[start:], w) if m - start >= 3 else (math.nan, 0, 0)
        mu_seg = np.abs(seg_fx[pa:pb]) / FN[a:b][pa:pb]
        mu_seg = mu_seg[np.isfinite(mu_seg)]
        plateau = slice(pa, pb)
        pl_fx = sign * seg_fx[plateau]
        pl_t = seg_t[plateau]
        ss_fx = stick_slip(pl_t, pl_fx)
        ss_A = stick_slip(pl_t, -seg_A[plateau])  # the area jumps ahead at each slip: -A is the sawtooth
        phases_out.append(
            {
                "phase": name,
                "t_start_s": float(seg_t[0]),
                "t_end_s": float(t[b - 1]),
                "tau0_MPa": float(tau0),
                "plateau_t_s": [float(seg_t[pa]), float(seg_t[pb - 1])] if pb > pa else [math.nan, math.nan],
                "Fx_stationary_N": float(fx0),
                "mu_stationary": float(np.median(mu_seg)) if mu_seg.size else math.nan,
                "A_mean_mm2": float(np.nanmean(seg_A[plateau])) if pb > pa else math.nan,
                "stiction_peak_N": stiction["value_N"],
                "stiction_time_s": stiction["t_s"],
                "stick_slip": bool(ss_fx["detected"] or ss_A["detected"]),
                "stick_slip_Fx": ss_fx,
                "stick_slip_A": ss_A,
            }
        )
        if k > 0 and str(ph[runs[k - 1][0]]) != name and runs[k - 1][1] == a:
            reversals.append(float(t[a]))
    summary: dict = {
        "phases": phases_out,
        "phase_names": [p["phase"] for p in phases_out],
        "tau0_MPa": [p["tau0_MPa"] for p in phases_out],
        "tau0_abs_mean_MPa": float(np.nanmean([abs(p["tau0_MPa"]) for p in phases_out])) if phases_out else math.nan,
        "stick_slip": [p["stick_slip"] for p in phases_out],
        "stiction_peak_N": phases_out[0]["stiction_peak_N"] if phases_out else math.nan,
        "stiction_time_s": phases_out[0]["stiction_time_s"] if phases_out else math.nan,
        "reversal_times_s": reversals,
        "slide_start_s": phases_out[0]["t_start_s"] if phases_out else math.nan,
        "Fx_peak_N": float(np.nanmax(np.abs(Fx))) if n else math.nan,
        "A_max_mm2": float(np.nanmax(A)) if np.isfinite(A).any() else math.nan,
        "FN_max_N": float(np.nanmax(FN)) if n else math.nan,
    }
    po = ph == "pull_off"
    # the most tensile normal force of the pull-off (<= 0; 0 when F_N never turned adhesive), from a
    # 5-sample rolling median so that noise does not deepen the minimum
    if po.any():
        fn_po = _smooth(np.where(po, FN, np.nan), 5)[po]
        summary["pull_off_force_N"] = float(min(0.0, np.nanmin(fn_po)))
        summary["pull_off_time_s"] = float(t[po][int(np.nanargmin(fn_po))])
    else:
        summary["pull_off_force_N"] = summary["pull_off_time_s"] = math.nan
    # indentation: A against Hertz pi R d, F_N against Hertz
    ind = np.flatnonzero(np.isin(ph, ("indentation", "approach")) & np.isfinite(A) & (A > 0))
    hz: dict = {}
    if ind.size >= 3:
        ti, Ai, Fi = t[ind], A[ind], FN[ind]
        okA = np.isfinite(Ai)
        if okA.sum() >= 3:
            slope, icpt = np.polyfit(ti[okA], Ai[okA], 1)
            pred = slope * ti[okA] + icpt
            ss = float(np.sum((Ai[okA] - Ai[okA].mean()) ** 2))
            hz["A_rate_mm2_per_s"] = float(slope)
            hz["A_linear_r2"] = float(1 - np.sum((Ai[okA] - pred) ** 2) / ss) if ss > 0 else math.nan
            hz["A_end_mm2"] = float(Ai[okA][-1])
        hz["FN_end_N"] = float(Fi[-1])
        hz["t_end_s"] = float(ti[-1])
        if "d_mm" in df.columns and np.isfinite(df["d_mm"].to_numpy(float)[ind]).sum() >= 3 and okA.sum() >= 3:
            di = df["d_mm"].to_numpy(float)[ind]
            good = okA & np.isfinite(di)
            hz["R_from_A_vs_d_mm"] = float(np.polyfit(di[good], Ai[good], 1)[0] / np.pi)
        if radius is not None and depth is not None and depth > 0:
            hz["A_hertz_mm2"] = float(theory.hertz_area(depth, radius))
            if "A_end_mm2" in hz:
                hz["A_end_over_hertz"] = hz["A_end_mm2"] / hz["A_hertz_mm2"]
            if modulus is not None:
                Es = theory.reduced_modulus(modulus, poisson)
                hz["FN_hertz_N"] = float(theory.hertz_force(depth, radius, Es))
                hz["FN_end_over_hertz"] = hz["FN_end_N"] / hz["FN_hertz_N"] if hz["FN_hertz_N"] > 0 else math.nan
        if radius is not None and "A_end_mm2" in hz and hz["A_end_mm2"] > 0 and hz["FN_end_N"] > 0:
            a_c = math.sqrt(hz["A_end_mm2"] / math.pi)
            hz["E_star_from_hertz_MPa"] = 3 * hz["FN_end_N"] * radius / (4 * a_c**3)
    summary["indentation"] = hz
    tau0 = summary["tau0_abs_mean_MPa"]
    if modulus is not None and radius is not None and depth is not None and math.isfinite(tau0):
        summary["mu_eq11"] = float(theory.mu_eq11(tau0, modulus, poisson, radius, depth))
    else:
        summary["mu_eq11"] = math.nan
    summary["inputs"] = {"radius_mm": radius, "modulus_MPa": modulus, "poisson": poisson, "depth_mm": depth}
    return summary


# ------------------------------------------------------------------------------------ driver
def compute_curves(
    forces: pd.DataFrame,
    area: pd.DataFrame | None = None,
    radius: float | None = None,
    modulus: float | None = None,
    poisson: float = 0.5,
    depth: float | None = None,
    phases: pd.Series | np.ndarray | None = None,
    tolerance: float | None = None,
) -> tuple[pd.DataFrame, dict]:
    """Merge forces and area, compute p, tau, mu, find the phases and the landmarks.

    forces: ``t_s, Fx_N, Fy_N`` and ``FN_N`` or ``Fz_N`` (N; see :func:`read_forces`); area:
    ``t_s, area_mm2`` (mm^2) or None (then the force log may carry ``A_mm2``); phases: labels
    aligned with ``forces`` to use instead of detecting them. Returns (curves, summary): curves
    with ``CURVES_COLUMNS`` (+ ``d_mm`` when the force log had a depth column), summary as
    :func:`landmarks`. p and tau are NaN where A <= 0; mu NaN where |F_N| is within noise of 0.
    """
    f = forces.copy()
    if "FN_N" not in f.columns:
        if "Fz_N" not in f.columns:
            raise InputError(f"forces: need FN_N or Fz_N; columns found: {', '.join(map(str, f.columns))}")
        f["FN_N"] = f["Fz_N"]
    if "Fy_N" not in f.columns:
        f["Fy_N"] = 0.0
    if phases is not None:
        f["phase_given"] = np.asarray(phases, dtype=object)
    if area is not None:
        m = merge_forces_area(f.drop(columns=[c for c in ("A_mm2",) if c in f.columns]), area, tolerance)
    else:
        m = f.sort_values("t_s", kind="stable").reset_index(drop=True)
        if "A_mm2" not in m.columns:
            m["A_mm2"] = np.nan
    A = m["A_mm2"].to_numpy(float)
    FN = m["FN_N"].to_numpy(float)
    Fx = m["Fx_N"].to_numpy(float)
    with np.errstate(divide="ignore", invalid="ignore"):
        good_A = np.isfinite(A) & (A > 0)
        m["p_MPa"] = np.where(good_A, FN / A, np.nan)
        m["tau_MPa"] = np.where(good_A, Fx / A, np.nan)
        fn_thr = max(5 * _noise(FN), 1e-3 * float(np.nanmax(np.abs(FN))) if np.isfinite(FN).any() else 0.0, 1e-300)
        m["mu"] = np.where(np.abs(FN) > fn_thr, np.abs(Fx) / FN, np.nan)
    if "phase_given" in m.columns:
        m["phase"] = m.pop("phase_given").astype(str)
    else:
        m["phase"] = detect_phases(m["t_s"].to_numpy(float), Fx, FN, A)
    cols = CURVES_COLUMNS + [c for c in ("d_mm",) if c in m.columns]
    curves = m[cols].copy()
    summary = landmarks(curves, radius=radius, modulus=modulus, poisson=poisson, depth=depth)
    return curves, summary


class CurvesResult:
    """Curves of one or more runs and their landmarks; ``save`` writes curves.csv and summary.json."""

    def __init__(self, curves: pd.DataFrame, summary: dict, label: str = "") -> None:
        self.curves = curves
        self.summary = summary
        self.label = label

    def save(self, out_dir: str | Path) -> list[Path]:
        from contactlab.rundir import write_csv, write_json

        out = Path(out_dir)
        return [write_csv(out / "curves.csv", self.curves), write_json(out / "summary.json", self.summary)]


def analyse_curves(
    forces: str | Path | pd.DataFrame | None = None,
    area: str | Path | pd.DataFrame | None = None,
    run: str | Path | None = None,
    columns: Mapping[str, str] | None = None,
    radius: float | None = None,
    modulus: float | None = None,
    poisson: float = 0.5,
    depth: float | None = None,
    fz_sign: float = 1.0,
) -> CurvesResult:
    """Read the inputs (files or DataFrames, or a lattice run directory) and compute the curves."""
    if run is not None:
        fdf, adf, phases, facts = read_lattice_run(run)
        radius = radius if radius is not None else facts.get("radius")
        depth = depth if depth is not None else facts.get("depth")
        curves, summary = compute_curves(
            fdf, adf, radius=radius, modulus=modulus, poisson=poisson, depth=depth, phases=phases, tolerance=1e-9
        )
        summary["units"] = "lattice (a = k1 = m = 1): columns keep their SI names"
        summary["source"] = {"run": str(run)}
        return CurvesResult(curves, summary, label=Path(run).name)
    if forces is None:
        raise InputError("curves: give --forces F.csv (with --area A.csv) or --run DIR")
    fdf = read_forces(forces, columns, fz_sign=fz_sign)
    adf = read_area(area, columns) if area is not None else None
    if adf is None:
        raise InputError("curves: --area A.csv is required with --forces (the contact area log)")
    curves, summary = compute_curves(fdf, adf, radius=radius, modulus=modulus, poisson=poisson, depth=depth)
    summary["units"] = "SI: s, N, mm^2, MPa"
    summary["source"] = {"forces": str(forces), "area": str(area)}
    label = Path(str(forces)).stem if not isinstance(forces, pd.DataFrame) else ""
    return CurvesResult(curves, summary, label=label)
