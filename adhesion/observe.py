"""Observables of a sliding run: the time series as a DataFrame, stationary values, the summary.

Columns (CONTRACT.md): ``t`` (1/gamma), ``phase``, ball position ``X, Y, Z`` (a), forces of the
substrate on the ball reported as the experiment reports them ``Fx, Fy`` (k1 a; Fx > 0 resists
sliding in +x), ``FN`` (> 0 pushes the ball up, < 0 adhesive pull), contact and glued areas
``A, A_adh`` (a^2), ``tau = Fx/A`` (k1/a), ``mu = Fx/FN``; extra: drive position ``Xd, Zd`` and
``step``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pandas as pd

from adhesion.simulate import COLUMNS


def timeseries_frame(rows: list[dict[str, Any]]) -> pd.DataFrame:
    """The time series (one row per sample) with the columns above."""
    return pd.DataFrame(rows, columns=list(COLUMNS))


def stationary_window(ts: pd.DataFrame, phase: str = "slide", fraction: float = 0.5) -> pd.DataFrame:
    """The last ``fraction`` of the rows of a phase (the stationary sliding regime)."""
    sel = ts[ts["phase"] == phase]
    if sel.empty:
        return sel
    n = max(int(round(len(sel) * fraction)), 1)
    return sel.iloc[-n:]


def mu_infinity(ts: pd.DataFrame, phase: str = "slide", fraction: float = 0.5) -> float:
    """mu(t -> infinity) of one run: <Fx>/<FN> over the stationary part of the slide.

    The ratio of the window means (not the mean of the ratio, which diverges where FN crosses
    zero); its sign is that of FN: negative when the adhesive pull dominates.
    """
    w = stationary_window(ts, phase, fraction)
    if w.empty:
        return math.nan
    fn = float(w["FN"].mean())
    return float(w["Fx"].mean()) / fn if fn != 0 else math.nan


def stick_slip_index(ts: pd.DataFrame, phase: str = "slide", fraction: float = 0.5) -> float:
    """Relative fluctuation of the contact area in the stationary slide: std(A)/mean(A)."""
    w = stationary_window(ts, phase, fraction)
    if w.empty or w["A"].mean() == 0:
        return math.nan
    return float(w["A"].std() / w["A"].mean())


#: a stationary Fx with at least this share of its variance in one line spectrum (fundamental and
#: three harmonics) is a stick-slip cycle; steady sliding measured 0.08-0.41 (the default gluing at
#: d = 0..4), the ball's stick-slip on its drive 0.84-0.97
STICK_SLIP_COHERENCE = 0.5
#: ... with a 5-95 % range of at least this fraction of its mean (a small periodic ripple, such as
#: the lattice's washboard, is not stick-slip) and at least this many cycles in the window (a slow
#: drift puts its power in the lowest lines)
STICK_SLIP_AMPLITUDE = 0.2
MIN_CYCLES = 3


def _detrended(ts: pd.DataFrame, column: str, phase: str, fraction: float):
    """(window, t, column values, the values less their linear trend), or None when the stationary
    window has fewer than 16 rows or a non-finite value."""
    w = stationary_window(ts, phase, fraction)
    if len(w) < 16:
        return None
    t = w["t"].to_numpy(float)
    y = w[column].to_numpy(float)
    if not np.all(np.isfinite(y)):
        return None
    return w, t, y, y - np.polyval(np.polyfit(t, y, 1), t)


def stick_slip(
    ts: pd.DataFrame, column: str = "Fx", phase: str = "slide", fraction: float = 0.5, harmonics: int = 4
) -> dict[str, Any]:
    """Is the stationary slide a periodic stick-slip cycle? Period and amplitude of ``column``.

    The window (:func:`stationary_window`) is detrended and Hann-windowed; ``coherence`` is the
    share of its power within one bin of the strongest line and of its first ``harmonics - 1``
    multiples (a sawtooth holds 6/pi^2 of its variance in the fundamental alone, broadband
    fluctuations a few per cent per line). ``detected``: coherence >= STICK_SLIP_COHERENCE, a
    relative amplitude >= STICK_SLIP_AMPLITUDE and at least MIN_CYCLES cycles in the window.
    ``period`` (1/gamma): the first maximum of the autocorrelation after its first zero, NaN when
    not detected; ``amplitude``: the 5-95 % range of the column (its units), ``relative_amplitude``
    that range over |mean|. Needs at least 16 samples.
    """
    out: dict[str, Any] = {
        "detected": False,
        "period": math.nan,
        "amplitude": math.nan,
        "relative_amplitude": math.nan,
        "coherence": math.nan,
    }
    window = _detrended(ts, column, phase, fraction)
    if window is None:
        return out
    _, t, y, x = window
    power = np.abs(np.fft.rfft(x * np.hanning(x.size))) ** 2
    power[0] = 0.0
    total = float(power.sum())
    lo, hi = np.percentile(y, [5, 95])
    out["amplitude"] = float(hi - lo)
    out["relative_amplitude"] = float((hi - lo) / abs(y.mean())) if y.mean() != 0 else math.nan
    if total <= 0.0:
        return out
    line = int(np.argmax(power))
    lines = np.zeros(power.size, dtype=bool)
    for h in range(1, harmonics + 1):
        lines[max(h * line - 1, 1) : h * line + 2] = True
    out["coherence"] = float(power[lines].sum() / total)
    out["detected"] = bool(
        out["coherence"] >= STICK_SLIP_COHERENCE
        and line >= MIN_CYCLES
        and out["relative_amplitude"] >= STICK_SLIP_AMPLITUDE
    )
    if out["detected"]:
        ac = np.correlate(x, x, "full")[x.size - 1 :]
        neg = np.flatnonzero(ac < 0)
        if neg.size and neg[0] < x.size // 2:
            lag = neg[0] + int(np.argmax(ac[neg[0] : x.size // 2]))
            out["period"] = float(lag * np.median(np.diff(t)))
    return out


def row_sawtooth(
    ts: pd.DataFrame, column: str = "Fx", phase: str = "slide", fraction: float = 0.5, harmonics: int = 4
) -> float:
    """Relative amplitude of ``column`` at the lattice period: the contact advancing row by row.

    The drive moves one lattice spacing a every a/V; this is sqrt(sum_h |c_h|^2)/|mean| over the
    Fourier amplitudes c_h of the detrended stationary window at h V/a, h = 1..``harmonics``,
    with V the drive's speed in the window (from ``Xd``). Broadband noise of relative size s
    gives about 2 s sqrt(harmonics / rows). NaN without a moving drive or with fewer than 16 rows.
    """
    window = _detrended(ts, column, phase, fraction)
    if window is None or "Xd" not in window[0]:
        return math.nan
    w, t, y, x = window
    speed = abs(float(np.polyfit(t, w["Xd"].to_numpy(float), 1)[0]))
    if speed == 0.0 or y.mean() == 0:
        return math.nan
    amps = [2.0 * abs(np.sum(x * np.exp(-2j * np.pi * h * speed * t))) / x.size for h in range(1, harmonics + 1)]
    return float(math.sqrt(sum(a * a for a in amps)) / abs(y.mean()))


def summary(ts: pd.DataFrame, steps: int, node_steps_per_s: float, extra: dict[str, Any] | None = None) -> dict:
    """summary.json: stationary tau and mu, stiction peak, A_max, pull-off force, speed.

    ``Fx_peak``: the largest Fx in the first half of the slide (the stiction spike);
    ``stiction_ratio`` = Fx_peak / stationary Fx; ``pull_off_force``: the largest adhesive pull
    max(-FN) during the pull-off (k1 a, >= 0; NaN without a pull-off phase);
    ``A_adh_stationary``: the glued area in the stationary window (a^2);
    ``stick_slip``, ``stick_slip_period``, ``stick_slip_coherence``: :func:`stick_slip` of Fx;
    ``glue_fluctuation``: std(A_adh)/mean(A) in the stationary window; ``row_sawtooth``:
    :func:`row_sawtooth` of Fx.
    """
    w = stationary_window(ts)
    slide = ts[ts["phase"] == "slide"]
    first = slide.iloc[: max(len(slide) // 2, 1)] if not slide.empty else slide
    pull = ts[ts["phase"] == "pull_off"]
    fx_stat = float(w["Fx"].mean()) if not w.empty else math.nan
    ss = stick_slip(ts)
    fx_peak = float(first["Fx"].max()) if not first.empty else math.nan
    out = {
        "tau_stationary": float(w["Fx"].mean() / w["A"].mean()) if not w.empty and w["A"].mean() > 0 else math.nan,
        "mu_stationary": mu_infinity(ts),
        "Fx_stationary": fx_stat,
        "FN_stationary": float(w["FN"].mean()) if not w.empty else math.nan,
        "A_stationary": float(w["A"].mean()) if not w.empty else math.nan,
        "A_adh_stationary": float(w["A_adh"].mean()) if not w.empty else math.nan,
        "Fx_peak": fx_peak,
        "Fx_peak_t": float(first.loc[first["Fx"].idxmax(), "t"]) if not first.empty else math.nan,
        "stiction_ratio": fx_peak / fx_stat if fx_stat and not math.isnan(fx_stat) else math.nan,
        "A_max": float(ts["A"].max()) if not ts.empty else math.nan,
        "A_adh_max": float(ts["A_adh"].max()) if not ts.empty else math.nan,
        "pull_off_force": float(max(-pull["FN"].min(), 0.0)) if not pull.empty else math.nan,
        "stick_slip_index": stick_slip_index(ts),
        "stick_slip": ss["detected"],
        "stick_slip_period": ss["period"],
        "stick_slip_coherence": ss["coherence"],
        "row_sawtooth": row_sawtooth(ts),
        "glue_fluctuation": float(w["A_adh"].std() / w["A"].mean()) if not w.empty and w["A"].mean() > 0 else math.nan,
        "steps": int(steps),
        "node_steps_per_s": float(node_steps_per_s),
    }
    if extra:
        out.update(extra)
    return {k: (None if isinstance(v, float) and not np.isfinite(v) else v) for k, v in out.items()}
