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


def summary(ts: pd.DataFrame, steps: int, node_steps_per_s: float, extra: dict[str, Any] | None = None) -> dict:
    """summary.json: stationary tau and mu, stiction peak, A_max, pull-off force, speed.

    ``Fx_peak``: the largest Fx in the first half of the slide (the stiction spike);
    ``stiction_ratio`` = Fx_peak / stationary Fx; ``pull_off_force``: the largest adhesive pull
    max(-FN) during the pull-off (k1 a, >= 0; NaN without a pull-off phase).
    """
    w = stationary_window(ts)
    slide = ts[ts["phase"] == "slide"]
    first = slide.iloc[: max(len(slide) // 2, 1)] if not slide.empty else slide
    pull = ts[ts["phase"] == "pull_off"]
    fx_stat = float(w["Fx"].mean()) if not w.empty else math.nan
    fx_peak = float(first["Fx"].max()) if not first.empty else math.nan
    out = {
        "tau_stationary": float(w["Fx"].mean() / w["A"].mean()) if not w.empty and w["A"].mean() > 0 else math.nan,
        "mu_stationary": mu_infinity(ts),
        "Fx_stationary": fx_stat,
        "FN_stationary": float(w["FN"].mean()) if not w.empty else math.nan,
        "A_stationary": float(w["A"].mean()) if not w.empty else math.nan,
        "Fx_peak": fx_peak,
        "Fx_peak_t": float(first.loc[first["Fx"].idxmax(), "t"]) if not first.empty else math.nan,
        "stiction_ratio": fx_peak / fx_stat if fx_stat and not math.isnan(fx_stat) else math.nan,
        "A_max": float(ts["A"].max()) if not ts.empty else math.nan,
        "A_adh_max": float(ts["A_adh"].max()) if not ts.empty else math.nan,
        "pull_off_force": float(max(-pull["FN"].min(), 0.0)) if not pull.empty else math.nan,
        "stick_slip_index": stick_slip_index(ts),
        "steps": int(steps),
        "node_steps_per_s": float(node_steps_per_s),
    }
    if extra:
        out.update(extra)
    return {k: (None if isinstance(v, float) and not np.isfinite(v) else v) for k, v in out.items()}
