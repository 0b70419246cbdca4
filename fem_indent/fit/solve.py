"""Least squares over named parameters (scipy.optimize.least_squares) and their 95 % intervals
from the Jacobian.

A positive parameter (a modulus, a time, a work of adhesion) is fitted as its logarithm, so its
interval is exp(x +- 1.96 sd) and never reaches zero; a time of contact is fitted as itself. The
residuals are whitened by the caller (each divided by its channel's standard deviation), so that
cov = s^2 (J^T J)^-1 with s^2 = sum(r^2) / (n - p) is the parameters' covariance.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

#: two-sided 95 % of the normal distribution
Z95 = 1.959963984540054
#: a fitted value this close to a bound (fraction of the log-range, or of the range) is at it
AT_BOUND = 1e-3
#: the forward-difference step of a Jacobian computed in batches (in the fitted variable: 0.1 % of
#: a logarithm's value; 0.1 % of a linear one's magnitude, at least 1e-3)
DIFF_STEP = 1e-3


@dataclass(frozen=True)
class Parameter:
    """One fitted parameter: its name, unit, starting value, bounds and whether it is fitted as
    its logarithm (then 0 < low < start < high)."""

    name: str
    unit: str
    start: float
    low: float
    high: float
    log: bool = True

    def to_x(self, v: float) -> float:
        return float(np.log(v)) if self.log else float(v)

    def to_value(self, x: float) -> float:
        return float(np.exp(x)) if self.log else float(x)


@dataclass
class Solution:
    """The outcome: values, 95 % intervals (low95, high95), the relative standard deviation of each,
    the whitened residuals, s (their RMS over n - p), nfev, converged, message, the parameters at a
    bound and the correlation matrix (in the fitted variables)."""

    values: dict[str, float]
    low95: dict[str, float]
    high95: dict[str, float]
    rel_sd: dict[str, float]
    residual: np.ndarray
    s: float
    nfev: int
    converged: bool
    message: str
    at_bound: list[str] = field(default_factory=list)
    correlation: list[list[float]] = field(default_factory=list)


def solve(
    residuals: Callable[[dict[str, float]], np.ndarray],
    params: Sequence[Parameter],
    *,
    max_nfev: int = 400,
    on_eval: Callable[[float], None] | None = None,
    batch: Callable[[list[dict[str, float]]], None] | None = None,
) -> Solution:
    """Minimise sum(residuals(values)^2) over ``params`` from their start values.

    residuals(values) returns the whitened residuals (dimensionless) of a parameter set;
    on_eval(rms) is called after each evaluation with the RMS of its residuals (a progress bar).
    Intervals are NaN where J^T J is singular (a parameter the data does not determine).
    batch(sets): prepares the residuals of several parameter sets at once (runs them side by
    side); given, the Jacobian is forward differences whose points are prepared in one batch."""
    from scipy.optimize import least_squares

    names = [p.name for p in params]

    def values_of(x: np.ndarray) -> dict[str, float]:
        return {p.name: p.to_value(xi) for p, xi in zip(params, x, strict=True)}

    def fun(x: np.ndarray) -> np.ndarray:
        r = np.asarray(residuals(values_of(x)), dtype=float)
        r = np.where(np.isfinite(r), r, 1e6)
        if on_eval is not None:
            on_eval(float(np.sqrt(np.mean(r**2))))
        return r

    x0 = np.array([p.to_x(p.start) for p in params])
    lo = np.array([p.to_x(p.low) for p in params])
    hi = np.array([p.to_x(p.high) for p in params])
    x0 = np.clip(x0, lo + 1e-9 * (hi - lo), hi - 1e-9 * (hi - lo))
    jac: Any = "2-point"
    if batch is not None:

        def jac(x: np.ndarray) -> np.ndarray:
            f0 = fun(x)
            pts, steps = [], []
            for i, p in enumerate(params):
                h = DIFF_STEP * (1.0 if p.log else max(abs(x[i]), 1.0))
                h = -h if x[i] + h > hi[i] else h
                xi = x.copy()
                xi[i] += h
                pts.append(xi)
                steps.append(h)
            batch([values_of(xi) for xi in pts])
            return np.column_stack([(fun(xi) - f0) / h for xi, h in zip(pts, steps, strict=True)])

    res = least_squares(fun, x0, jac=jac, bounds=(lo, hi), method="trf", x_scale="jac", max_nfev=max_nfev)
    n, k = res.fun.size, len(params)
    s2 = float(np.sum(res.fun**2) / max(1, n - k))
    J = res.jac
    try:
        cov = s2 * np.linalg.inv(J.T @ J)
        sd = np.sqrt(np.clip(np.diag(cov), 0.0, None))
        if not np.all(np.isfinite(sd)):
            raise np.linalg.LinAlgError
        corr = (cov / np.outer(sd, sd)).tolist() if np.all(sd > 0) else []
    except np.linalg.LinAlgError:
        sd = np.full(k, np.nan)
        corr = []
    vals = values_of(res.x)
    low95, high95, rel = {}, {}, {}
    for p, x, s in zip(params, res.x, sd, strict=True):
        low95[p.name] = p.to_value(x - Z95 * s)
        high95[p.name] = p.to_value(x + Z95 * s)
        rel[p.name] = float(s) if p.log else float(s / abs(p.to_value(x))) if p.to_value(x) else float("nan")
    span = hi - lo
    at = [nm for nm, x, a, b, w in zip(names, res.x, lo, hi, span, strict=True) if min(x - a, b - x) < AT_BOUND * w]
    converged = bool(res.status > 0)
    return Solution(
        vals, low95, high95, rel, res.fun, float(np.sqrt(s2)), int(res.nfev), converged, res.message, at, corr
    )
