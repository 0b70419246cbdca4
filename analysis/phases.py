"""The protocol phases of a force log and the times the drive reversed.

Phases found from the forces (:func:`detect_phases`): ``none`` (no contact), ``indentation``
(F_N rising), ``hold``, ``slide`` (F_x of the first sign), ``return`` (the opposite sign),
``pull_off`` (after the last sliding phase); :func:`reversal_time` puts the boundary between a
slide and its return where F_x leaves its plateau.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

__all__ = ["detect_phases", "reversal_time", "smooth", "noise_sigma", "runs"]


def smooth(x: np.ndarray, w: int) -> np.ndarray:
    """Centred rolling median over w samples (w <= 1: a copy)."""
    if w <= 1:
        return x.copy()
    return pd.Series(x).rolling(w, center=True, min_periods=1).median().to_numpy()


def noise_sigma(x: np.ndarray) -> float:
    """Robust sigma of white noise on x, from the MAD of its sample-to-sample differences."""
    d = np.diff(x[np.isfinite(x)])
    if d.size < 3:
        return 0.0
    return float(1.4826 * np.median(np.abs(d - np.median(d))) / math.sqrt(2.0))


def runs(mask: np.ndarray) -> list[tuple[int, int]]:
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
    fxs = smooth(np.nan_to_num(Fx), w)
    fns = smooth(np.nan_to_num(FN), w)
    scale = float(np.percentile(np.abs(fxs), 99)) if n else 0.0
    sx = noise_sigma(Fx)
    sn = noise_sigma(FN)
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
    for a, b in runs(active):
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

    Where F_x leaves its plateau: a hinge, a constant P followed by a straight drop (an elastic
    unloading at constant speed), fitted by least squares to F_x from before the drop to where it
    has fallen to 0.2 of the plateau; the knee time minimises the squared misfit, to a fraction of
    a sample. The fit uses the plateau samples themselves, so neither noise nor a slow unloading
    pulls the knee late. Falls back to the last plateau sample when the drop is too fast to fit
    (fewer than two samples on it), and to the zero crossing without a plateau.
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
    t_zero = tt[iz] + (tt[iz + 1] - tt[iz]) * x[iz] / (x[iz] - x[iz + 1]) if x[iz] != x[iz + 1] else tt[iz]
    if P_mid <= 0:
        return float(t_zero)
    j = iz  # the last sample near the plateau before the zero crossing
    while j > 0 and x[j] < 0.9 * P_mid:
        j -= 1
    below = np.flatnonzero(x[j : iz + 2] <= 0.2 * P_mid)
    end = j + int(below[0]) if below.size else iz + 1  # the drop's last sample of the fit
    if end - j < 3:  # too few samples on the drop: the last plateau sample
        return float(tt[j])
    start = max(0, j - max(end - j, 20))
    tk = _hinge_knee(tt[start : end + 1], x[start : end + 1])
    return float(tk) if math.isfinite(tk) else float(tt[j])


def _hinge_misfit(t: np.ndarray, x: np.ndarray, tk: float) -> float:
    """Squared misfit of the best hinge knee'd at tk: x = P before tk, P + s (t - tk) after."""
    design = np.stack([np.ones_like(t), np.maximum(t - tk, 0.0)], axis=1)
    coef, *_ = np.linalg.lstsq(design, x, rcond=None)
    r = x - design @ coef
    return float(r @ r)


def _hinge_knee(t: np.ndarray, x: np.ndarray) -> float:
    """Knee time of the least-squares hinge (constant, then a straight line) through x(t)."""
    from scipy.optimize import minimize_scalar

    if t.size < 5:
        return math.nan
    cand = t[1:-2]
    sse = np.array([_hinge_misfit(t, x, tk) for tk in cand])
    k = int(np.argmin(sse))
    lo = cand[max(k - 1, 0)]
    hi = cand[min(k + 1, cand.size - 1)]
    if hi <= lo:
        return float(cand[k])
    res = minimize_scalar(lambda tk: _hinge_misfit(t, x, tk), bounds=(lo, hi), method="bounded")
    return float(res.x) if res.fun <= sse[k] else float(cand[k])
