"""Stick-slip detection: is a signal a regular sawtooth, rising slowly and dropping fast?

One detector for the simulated and the measured series (``adhesion.observe`` on a lattice
run's F_x, ``analysis.curves`` on a sliding phase's F_x and contact area). Stick-slip is the
contact sticking while the load builds up (a slow rise) and slipping when it lets go (a fast
drop), over and over at a regular period. :func:`detect` asks four things of a signal x(t):

1. coherence: the linearly detrended, Hann-windowed signal holds at least ``min_coherence`` of its
   power within one bin of its strongest spectral line and of the first ``harmonics - 1``
   multiples of it (a sawtooth holds 6/pi^2 of its variance in the fundamental alone; broadband
   noise a few per cent per line), with at least ``min_cycles`` cycles in the window (a slow
   drift puts its power in the lowest lines);
2. cycles: at least ``min_cycles`` drops, found as peaks and troughs of the detrended signal smoothed over
   about a twelfth of the period of that line (:func:`prominent_peaks` on x and -x, each
   with a prominence of at least half the smoothed signal's 5-95 % range);
3. regularity: the intervals between drops vary by less than ``max_interval_cv`` (std / mean);
4. asymmetry: the rise is slow and the drop fast, measured by :func:`time_asymmetry` (minus the
   skewness of the increments over a lag: 1.15 for a clean sawtooth at a quarter period, 0 for
   anything that looks the same run backwards), the largest over lags from one sample to a
   quarter of the line's period, of at least ``min_asymmetry``. This is what
   tells a sawtooth from a smooth periodic modulation, such as a sinusoid or a symmetric
   triangle, which the first three let through; unlike rise and drop times read off the peaks it
   works on coarse samples too (a contact area from frames a third of a period apart).

:func:`detect_either_way` asks it of x and of -x, for a force whose sawtooth may run either way.

Callers add thresholds on the size: ``min_amplitude`` (the drop, the signal's units) and
``min_relative_spread`` (the 5-95 % range over |mean|). A signal that drops slowly and rises fast
(a contact area that jumps ahead at each slip) is detected as ``detect(t, -x)``.

Pure function over arrays; t in any time unit (``period`` comes in the same unit), sampled
about uniformly (the spectrum assumes it). Needs at least 16 finite samples.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
from numpy.typing import ArrayLike

__all__ = [
    "MIN_COHERENCE",
    "MIN_CYCLES",
    "MAX_INTERVAL_CV",
    "MIN_ASYMMETRY",
    "MIN_SAMPLES",
    "StickSlip",
    "detect",
    "detect_either_way",
    "line_coherence",
    "prominent_peaks",
    "time_asymmetry",
]

#: share of the detrended power in one line spectrum (fundamental and three harmonics) above
#: which a signal can be stick-slip; steady lattice sliding measured 0.08-0.41, the ball's
#: stick-slip on its drive 0.84-0.97
MIN_COHERENCE = 0.5
#: cycles in the window, counted both as the index of the strongest line and as drops
MIN_CYCLES = 3
#: largest std / mean of the intervals between drops
MAX_INTERVAL_CV = 0.35
#: smallest asymmetry (:func:`time_asymmetry`, the largest over the lags): a clean sawtooth has
#: 1.15 or more, one in noise of a seventh of its drop about 1, the lattice's gluing cycle (a
#: drop over a third of its period) 0.8; a sinusoid, a triangle or noise 0 (within 0.3)
MIN_ASYMMETRY = 0.4
MIN_SAMPLES = 16


@dataclass(frozen=True)
class StickSlip:
    """What :func:`detect` found. Times in the unit of t, amplitudes in the unit of x.

    is_stick_slip: all criteria met (module docstring). period: the mean interval between drops
    (NaN unless is_stick_slip); amplitude: the median drop, each the step between straight lines
    fitted to the rises before and after it, or the drop of the smoothed signal where the rises
    are too coarse for lines or the drop is not a step (NaN without two drops); spread: the 5-95 % range of
    x; relative_spread: spread / |mean x| (NaN when the mean is 0); coherence: the spectral share
    of criterion 1 (NaN when the detrended signal is flat); cycles: drops found; interval_cv:
    std / mean of the intervals between them; asymmetry: the largest :func:`time_asymmetry` over
    lags from one sample to a quarter of the line's period (NaN when it cannot be measured);
    line_cycles: index of the strongest spectral line (cycles in the window).
    """

    is_stick_slip: bool = False
    period: float = math.nan
    amplitude: float = math.nan
    spread: float = math.nan
    relative_spread: float = math.nan
    coherence: float = math.nan
    cycles: int = 0
    interval_cv: float = math.nan
    asymmetry: float = math.nan
    line_cycles: int = 0

    def as_dict(self) -> dict:
        return asdict(self)


def line_coherence(x: np.ndarray, harmonics: int = 4) -> tuple[float, int]:
    """(coherence, index of the strongest line) of a detrended signal: the share of its
    Hann-windowed power within one bin of the strongest line and its multiples up to
    ``harmonics``. NaN and 0 when x has no power."""
    power = np.abs(np.fft.rfft(x * np.hanning(x.size))) ** 2
    power[0] = 0.0
    total = float(power.sum())
    if total <= 0.0:
        return math.nan, 0
    line = int(np.argmax(power))
    lines = np.zeros(power.size, dtype=bool)
    for h in range(1, harmonics + 1):
        lines[max(h * line - 1, 1) : h * line + 2] = True
    return float(power[lines].sum() / total), line


def prominent_peaks(x: np.ndarray, prominence: float) -> np.ndarray:
    """Indices of the local maxima of x whose prominence is at least ``prominence``.

    The same peaks as ``scipy.signal.find_peaks(x, prominence=prominence)[0]`` (a flat peak at the
    middle of its plateau, rounded down; none at the ends; the prominence is the peak's height
    above the higher of the lowest points on either side before a higher sample), checked
    against it in the tests. Written here because importing scipy.signal costs about a second,
    more than a small run's whole simulation.
    """
    x = np.asarray(x, dtype=float)
    if x.size < 3:
        return np.array([], dtype=int)
    change = np.flatnonzero(np.diff(x) != 0.0)
    starts = np.concatenate([[0], change + 1])  # runs of equal samples
    ends = np.concatenate([change, [x.size - 1]])
    level = x[starts]
    inner = np.arange(1, level.size - 1)
    top = inner[(level[inner - 1] < level[inner]) & (level[inner + 1] < level[inner])]
    found = []
    for r in top:
        p = int((starts[r] + ends[r]) // 2)
        h = x[p]
        higher_left = np.flatnonzero(x[:p] > h)
        left_min = x[(higher_left[-1] + 1 if higher_left.size else 0) : p + 1].min()
        higher_right = np.flatnonzero(x[p:] > h)
        right_min = x[p : p + higher_right[0] if higher_right.size else x.size].min()
        if h - max(left_min, right_min) >= prominence:
            found.append(p)
    return np.asarray(found, dtype=int)


def _running_mean(x: np.ndarray, w: int) -> np.ndarray:
    if w <= 1:
        return x
    pad = w // 2
    xp = np.pad(x, pad, mode="edge")
    c = np.cumsum(np.concatenate([[0.0], xp]))
    return (c[w:] - c[:-w]) / w


def _line_at(t: np.ndarray, x: np.ndarray, lo: int, hi: int) -> tuple[float, float] | None:
    """Slope and intercept of a straight line through x[lo:hi] against t, or None (< 2 samples)."""
    if hi - lo < 2:
        return None
    slope, icpt = np.polyfit(t[lo:hi], x[lo:hi], 1)
    return float(slope), float(icpt)


def _cycles(t: np.ndarray, x: np.ndarray, xs: np.ndarray, w: int) -> tuple[np.ndarray, list]:
    """Drops of the smoothed signal xs: (indices of the peaks before them, drop heights)."""
    lo, hi = np.percentile(xs, [5, 95])
    prominence = 0.5 * float(hi - lo)
    if not prominence > 0:
        return np.array([], dtype=int), []
    peaks = prominent_peaks(xs, prominence)
    troughs = prominent_peaks(-xs, prominence)
    heights = []
    kept = []
    dt = float(np.median(np.diff(t)))
    for p in peaks:
        after = troughs[troughs > p]
        if not after.size:
            continue
        q = int(after[0])
        later_peaks = peaks[peaks > p]
        if later_peaks.size and later_peaks[0] < q:  # two peaks without a trough between them
            continue
        kept.append(int(p))
        before = troughs[troughs < p]
        # the drop: the step between the rises before and after it, each a straight line fitted
        # to the raw samples away from the corners (which the smoothing rounds)
        prev_q = int(before[-1]) if before.size else -1
        next_p = int(later_peaks[0]) if later_peaks.size else x.size
        left = _line_at(t, x, prev_q + w + 1 if prev_q >= 0 else max(p - 4 * w - 4, 0), p - w)
        right = _line_at(t, x, q + w + 1, next_p - w if next_p < x.size else min(q + 4 * w + 6, x.size))
        t_slip = 0.5 * (t[p] + t[q])
        smoothed = float(xs[p] - xs[q])
        fitted, rise_per_sample = math.nan, 0.0
        if left is not None and right is not None:
            fitted = (left[0] * t_slip + left[1]) - (right[0] * t_slip + right[1])
            rise_per_sample = 0.5 * abs(left[0] + right[0]) * dt
        # rises too coarse for a line (a few samples a cycle: steps, not ramps) or a drop that is
        # not a step (the lines then meet above and below the samples) keep the smoothed drop
        local = float(np.ptp(x[max(p - w, 0) : q + w + 1]))  # the raw samples around the drop
        heights.append(fitted if 0.5 * smoothed <= fitted <= 1.05 * (local + rise_per_sample) else smoothed)
    return np.asarray(kept, dtype=int), heights


def time_asymmetry(x: np.ndarray, lag: int) -> float:
    """Minus the skewness of the increments x[i + lag] - x[i]: about 2/sqrt(3) = 1.15 for a
    sawtooth that rises slowly and drops fast at lag = a quarter period (its increments are small
    and positive three quarters of the time, large and negative one quarter), its negative for the
    reverse, 0 for any signal that looks the same run backwards (a sinusoid, a symmetric triangle,
    noise, a random walk). Noise of variance s^2 scales it by (1 + 2 s^2 / var(signal
    increments))^(-3/2). NaN when the increments do not vary."""
    if lag < 1 or lag >= x.size - 2:
        return math.nan
    inc = x[lag:] - x[:-lag]
    inc = inc - inc.mean()
    var = float(np.mean(inc * inc))
    if not var > 0:
        return math.nan
    return float(-np.mean(inc**3) / var**1.5)


def _largest_time_asymmetry(x: np.ndarray, quarter: float) -> float:
    """The largest :func:`time_asymmetry` over six lags spaced evenly in log from one sample to
    ``quarter`` (a quarter of the period in samples): a clean sawtooth shows it at every lag, noise
    hides it at the short ones and a drop that takes several samples (the lattice's gluing cycle
    drops over a third of its period) at the long ones."""
    lags = np.unique(np.rint(np.geomspace(1.0, max(quarter, 1.0), 6)).astype(int))
    values = [time_asymmetry(x, int(lag)) for lag in lags]
    values = [v for v in values if math.isfinite(v)]
    return max(values) if values else math.nan


def detect(
    t: ArrayLike,
    x: ArrayLike,
    *,
    min_coherence: float = MIN_COHERENCE,
    min_cycles: int = MIN_CYCLES,
    max_interval_cv: float = MAX_INTERVAL_CV,
    min_asymmetry: float = MIN_ASYMMETRY,
    min_amplitude: float = 0.0,
    min_relative_spread: float = 0.0,
    harmonics: int = 4,
) -> StickSlip:
    """Is x(t) a stick-slip sawtooth (slow rise, fast drop, regular period)? See the module docstring.

    Non-finite samples are dropped; fewer than MIN_SAMPLES left gives the empty result.
    """
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    ok = np.isfinite(t) & np.isfinite(x)
    t, x = t[ok], x[ok]
    if x.size < MIN_SAMPLES:
        return StickSlip()
    lo, hi = np.percentile(x, [5, 95])
    mean = float(x.mean())
    spread = float(hi - lo)
    relative = spread / abs(mean) if mean != 0 else math.nan
    xd = x - np.polyval(np.polyfit(t, x, 1), t)
    if float(np.ptp(xd)) <= 1e-9 * max(float(np.max(np.abs(x))), 1e-300):  # a straight line, to rounding
        return StickSlip(spread=spread, relative_spread=relative)
    coherence, line = line_coherence(xd, harmonics)
    if line == 0:
        return StickSlip(spread=spread, relative_spread=relative)
    w = 2 * int(x.size / line / 12) + 1  # smoothing: about a twelfth of the line's period
    peaks, heights = _cycles(t, xd, _running_mean(xd, w), w)
    cycles = int(peaks.size)
    interval_cv = math.nan
    period = math.nan
    if cycles >= 2:
        iv = np.diff(t[peaks])
        interval_cv = float(np.std(iv) / np.mean(iv)) if np.mean(iv) > 0 else math.inf
        span = float(t[peaks[-1]] - t[peaks[0]])
        n_iv = max(int(round(span / float(np.median(iv)))), 1)  # a drop missed does not halve the period
        period = span / n_iv
    asym = _largest_time_asymmetry(xd, x.size / line / 4.0)
    amplitude = float(np.median(heights)) if len(heights) >= 2 else math.nan
    found = bool(
        coherence >= min_coherence
        and line >= min_cycles
        and cycles >= min_cycles
        and interval_cv < max_interval_cv
        and asym >= min_asymmetry
        and amplitude >= min_amplitude
        and (min_relative_spread <= 0 or relative >= min_relative_spread)
    )
    return StickSlip(
        is_stick_slip=found,
        period=period if found else math.nan,
        amplitude=amplitude,
        spread=spread,
        relative_spread=relative,
        coherence=coherence,
        cycles=cycles,
        interval_cv=interval_cv,
        asymmetry=asym,
        line_cycles=line,
    )


def detect_either_way(t: ArrayLike, x: ArrayLike, **kwargs: float) -> tuple[StickSlip, int]:
    """:func:`detect` on x and on -x: (the result, +1 or -1: the orientation it was found in).

    +1: the classic stick-slip of a force, a slow rise while the contact sticks and a fast drop
    when it slips; -1: a slow fall and a fast jump up, as a force that follows the contact area
    (F_x = tau0 A) shows when the area shrinks while it sticks and jumps ahead at each slip. Where
    neither is stick-slip the orientation with the larger asymmetry is returned."""
    up = detect(t, x, **kwargs)
    down = detect(t, -np.asarray(x, dtype=float), **kwargs)
    if up.is_stick_slip != down.is_stick_slip:
        return (up, 1) if up.is_stick_slip else (down, -1)
    a_up = up.asymmetry if math.isfinite(up.asymmetry) else -math.inf
    a_down = down.asymmetry if math.isfinite(down.asymmetry) else -math.inf
    return (up, 1) if a_up >= a_down else (down, -1)
