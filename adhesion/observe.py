"""Observables of a sliding run: the time series as a DataFrame, stationary values, the summary.

Columns (docs/outputs.md): ``t`` (1/gamma), ``phase``, ball position ``X, Y, Z`` (a), forces of the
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

from adhesion.checkpoint import COLUMNS
from contactlab import stickslip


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
#: three harmonics) can be a stick-slip cycle (:mod:`contactlab.stickslip`)
STICK_SLIP_COHERENCE = stickslip.MIN_COHERENCE
#: ... with a 5-95 % range of at least this fraction of its mean (a small periodic ripple, such as
#: the lattice's washboard, is not stick-slip) and at least this many cycles in the window (a slow
#: drift puts its power in the lowest lines)
STICK_SLIP_AMPLITUDE = 0.2
MIN_CYCLES = stickslip.MIN_CYCLES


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
    """Is the stationary slide a stick-slip cycle? :func:`contactlab.stickslip.detect` on ``column``.

    The window is :func:`stationary_window`; a cycle also needs a 5-95 % range of at least
    STICK_SLIP_AMPLITUDE of |mean|. Returns ``detected``, ``period`` (1/gamma, NaN when not
    detected), ``amplitude`` (the 5-95 % range, the column's units), ``relative_amplitude`` (that
    range over |mean|), ``coherence`` (the spectral share of the line spectrum), ``asymmetry``
    (median rise time over drop time) and ``cycles`` (drops found). Needs at least 16 finite
    samples (else not detected, NaN).
    """
    w = stationary_window(ts, phase, fraction)
    y = w[column].to_numpy(float) if len(w) else np.array([])
    if y.size < stickslip.MIN_SAMPLES or not np.all(np.isfinite(y)):
        r = stickslip.StickSlip()
    else:
        r = stickslip.detect(w["t"].to_numpy(float), y, min_relative_spread=STICK_SLIP_AMPLITUDE, harmonics=harmonics)
    return {
        "detected": r.is_stick_slip,
        "period": r.period,
        "amplitude": r.spread,
        "relative_amplitude": r.relative_spread,
        "coherence": r.coherence,
        "asymmetry": r.asymmetry,
        "cycles": r.cycles,
    }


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


#: the series whose fluctuations the seed's Fig. 10 shows varying together
FLUCTUATING = ("Fx", "FN", "A", "A_adh")


def fluctuation_correlations(
    ts: pd.DataFrame,
    columns: tuple[str, ...] = FLUCTUATING,
    phase: str = "slide",
    fraction: float = 0.5,
    max_lag: float = 20.0,
) -> dict[str, dict[str, float]]:
    """How the fluctuations of the stationary slide's series vary together (the seed's Fig. 10).

    Each column over :func:`stationary_window` less its linear trend. For every pair ``"X~Y"`` of
    ``columns`` (in that order): ``r``, the Pearson coefficient of the two at the same time;
    ``lag`` (1/gamma), the shift of the largest |cross-correlation| within +-``max_lag``, positive
    when Y follows X (the coefficient of X(t) with Y(t + lag)); ``r_lag``, the coefficient there
    (signed). NaN where a window has fewer than 16 finite rows or a series is constant.
    """
    series = {c: _detrended(ts, c, phase, fraction) for c in columns}
    out: dict[str, dict[str, float]] = {}
    for i, a in enumerate(columns):
        for b in columns[i + 1 :]:
            key = f"{a}~{b}"
            wa, wb = series[a], series[b]
            nan = {"r": math.nan, "lag": math.nan, "r_lag": math.nan}
            if wa is None or wb is None:
                out[key] = nan
                continue
            t, x, y = wa[1], wa[3], wb[3]
            sx, sy = float(np.sqrt(np.mean(x * x))), float(np.sqrt(np.mean(y * y)))
            # a constant series (to round-off of its trend fit) has no fluctuation
            if sx <= 1e-12 * np.abs(wa[2]).max() or sy <= 1e-12 * np.abs(wb[2]).max():
                out[key] = nan
                continue
            dt = float(np.median(np.diff(t)))
            k = min(int(max_lag / dt), x.size // 4) if dt > 0 else 0
            # c(l) = <x(t) y(t + l)> over the overlap, normalized by the whole series' rms
            lags = np.arange(-k, k + 1)
            cc = np.array(
                [np.mean(x[: x.size - l] * y[l:]) if l >= 0 else np.mean(x[-l:] * y[: y.size + l]) for l in lags]
            ) / (sx * sy)
            best = int(np.argmax(np.abs(cc)))
            out[key] = {"r": float(cc[k]), "lag": float(lags[best] * dt), "r_lag": float(cc[best])}
    return out


def summary(ts: pd.DataFrame, steps: int, node_steps_per_s: float, extra: dict[str, Any] | None = None) -> dict:
    """summary.json: stationary tau and mu, stiction peak, A_max, pull-off force, speed.

    ``Fx_peak``: the largest Fx in the first half of the slide (the stiction spike);
    ``stiction_ratio`` = Fx_peak / stationary Fx; ``pull_off_force``: the largest adhesive pull
    max(-FN) during the pull-off (k1 a, >= 0; NaN without a pull-off phase);
    ``A_adh_stationary``: the glued area in the stationary window (a^2);
    ``stick_slip``, ``stick_slip_period``, ``stick_slip_coherence``: :func:`stick_slip` of Fx;
    ``glue_fluctuation``: std(A_adh)/mean(A) in the stationary window; ``row_sawtooth``:
    :func:`row_sawtooth` of Fx; ``corr_<X>_<Y>``: the Pearson coefficient of the stationary
    fluctuations of X and Y, for X, Y in Fx, FN, A, A_adh (:func:`fluctuation_correlations`).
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
        **{f"corr_{pair.replace('~', '_')}": c["r"] for pair, c in fluctuation_correlations(ts, max_lag=0.0).items()},
        "steps": int(steps),
        "node_steps_per_s": float(node_steps_per_s),
    }
    if extra:
        out.update(extra)
    return {k: (None if isinstance(v, float) and not np.isfinite(v) else v) for k, v in out.items()}
