"""contactlab.stickslip: the one stick-slip detector against signals whose answer is known.

A sawtooth that rises slowly and drops fast, at a regular period, is stick-slip: its period is
recovered within 2 % and its drop within 15 % in Gaussian noise of up to a seventh of the drop
(exactly without noise).
White noise, a drift (a ramp in noise, a pure ramp, a random walk), a smooth sinusoidal
modulation of 1 % and 20 % (clean and in noise), a symmetric triangle and a sawtooth run
backwards (slow drop, fast rise) are not.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from contactlab.stickslip import MIN_ASYMMETRY, detect, detect_either_way, time_asymmetry

T = np.arange(800.0)  # 1 Hz


def _sawtooth(period: float, drop: float, t: np.ndarray = T) -> np.ndarray:
    """Rises by ``drop`` over each period, then falls back at once."""
    return drop * ((t / period) % 1.0)


@pytest.mark.parametrize("period", [9.0, 26.0, 47.0, 60.0, 200.0])
@pytest.mark.parametrize("noise", [0.0, 1.0, 2.0])
def test_sawtooth_in_noise_is_found_with_its_period_and_drop(period, noise):
    rng = np.random.default_rng(int(period) + int(10 * noise))
    x = 20.0 + _sawtooth(period, 15.0) + rng.normal(0.0, noise, T.size)
    r = detect(T, x)
    assert r.is_stick_slip, r
    assert r.period == pytest.approx(period, rel=0.02)
    if noise == 0.0:
        assert r.amplitude == pytest.approx(15.0, rel=1e-6)
    assert r.amplitude == pytest.approx(15.0, rel=0.15)
    assert r.asymmetry > MIN_ASYMMETRY


def test_period_in_the_unit_of_t_and_a_missed_drop_does_not_change_it():
    t = 0.05 * np.arange(2000)  # 20 Hz, seconds
    x = 1.0 + _sawtooth(4.0, 0.3, t)
    r = detect(t, x)
    assert r.is_stick_slip and r.period == pytest.approx(4.0, rel=1e-3)
    assert r.cycles == 24


def test_sawtooth_on_a_drift_is_found():
    x = 5.0 + 0.01 * T + _sawtooth(40.0, 1.0) + np.random.default_rng(1).normal(0.0, 0.1, T.size)
    r = detect(T, x)
    assert r.is_stick_slip and r.period == pytest.approx(40.0, rel=0.02)


@pytest.mark.parametrize("seed", range(5))
def test_white_noise_is_not_stick_slip(seed):
    r = detect(T, 7.0 + np.random.default_rng(seed).normal(0.0, 1.7, T.size))
    assert not r.is_stick_slip and r.coherence < 0.25
    assert math.isnan(r.period)


@pytest.mark.parametrize("seed", range(5))
def test_drift_is_not_stick_slip(seed):
    rng = np.random.default_rng(seed)
    assert not detect(T, 7.0 + 0.02 * T + rng.normal(0.0, 1.7, T.size)).is_stick_slip, "a ramp in noise"
    assert not detect(T, np.cumsum(rng.normal(0.0, 1.0, T.size))).is_stick_slip, "a random walk"
    assert not detect(T, 3.0 + 0.01 * T).is_stick_slip, "a pure ramp"
    assert not detect(T, 0.8 + 0.1 * np.sqrt(T / 800.0)).is_stick_slip, "settling"


@pytest.mark.parametrize("depth", [0.01, 0.20])
@pytest.mark.parametrize("period", [20.0, 47.0, 100.0])
@pytest.mark.parametrize("noise", [0.0, 0.02])
def test_smooth_sinusoidal_modulation_is_not_stick_slip(depth, period, noise):
    """Periodic, regular and coherent, but symmetric in time: the asymmetry tells it apart."""
    rng = np.random.default_rng(7)
    x = 5.0 * (1.0 + depth * np.sin(2 * np.pi * T / period)) + rng.normal(0.0, noise, T.size)
    r = detect(T, x)
    assert not r.is_stick_slip, r
    assert abs(r.asymmetry) < 0.25


def test_symmetric_triangle_and_reversed_sawtooth_are_not_stick_slip():
    triangle = 5.0 + np.abs((T / 40.0) % 1.0 - 0.5)
    assert not detect(T, triangle).is_stick_slip
    backwards = 20.0 - _sawtooth(47.0, 15.0)  # drops slowly, jumps up
    r = detect(T, backwards)
    assert not r.is_stick_slip and r.asymmetry < -1.0
    assert detect(T, -backwards).is_stick_slip, "the same signal turned over is a sawtooth"


def test_a_drop_over_a_third_of_the_period_is_still_a_sawtooth():
    """Like the lattice's gluing cycle: a rise over 11 samples, a drop in two stages over 6."""
    one = np.concatenate([np.linspace(3.0, 35.0, 11), [26.0, 17.0, 16.0, 11.0, 6.0, 3.5]])
    x = np.tile(one, 48)[: T.size] + np.random.default_rng(2).normal(0.0, 0.5, T.size)
    r = detect(T, x)
    assert r.is_stick_slip and r.period == pytest.approx(17.0, rel=0.02)
    assert 20.0 < r.amplitude <= 32.0


def test_time_asymmetry_of_a_clean_sawtooth_is_two_over_root_three():
    x = _sawtooth(400.0, 1.0, np.arange(40000.0))
    assert time_asymmetry(x, 100) == pytest.approx(2.0 / math.sqrt(3.0), rel=0.02)
    assert time_asymmetry(np.sin(np.arange(40000.0) / 50.0), 80) == pytest.approx(0.0, abs=0.01)


def test_coarse_samples_of_a_sawtooth_in_steps():
    """An area from frames 137 s apart, held between them at 1 Hz, with a 400 s sawtooth."""
    t = np.arange(2400.0)
    frame_t = np.floor(t / 137.0) * 137.0
    x = -(1.0 - 0.03 * ((frame_t / 400.0) % 1.0))  # the area falls in steps and jumps back up
    r = detect(t, x)
    assert r.is_stick_slip and r.period == pytest.approx(400.0, rel=0.05)


def test_thresholds_and_short_or_bad_input():
    x = 20.0 + _sawtooth(47.0, 15.0)
    assert not detect(T, x, min_amplitude=20.0).is_stick_slip
    assert not detect(T, x, min_relative_spread=1.0).is_stick_slip
    assert detect(T, x, min_relative_spread=0.2).is_stick_slip
    assert not detect(T[:15], x[:15]).is_stick_slip
    bad = x.copy()
    bad[::50] = np.nan
    assert detect(T, bad).is_stick_slip, "non-finite samples are dropped"
    assert detect(T, x).as_dict()["is_stick_slip"] is True


@pytest.mark.parametrize("seed", range(6))
def test_prominent_peaks_are_scipys(seed):
    """The detector's own peak finder picks exactly scipy.signal.find_peaks' peaks, plateaus and
    rounded (quantized) signals included."""
    from scipy.signal import find_peaks

    from contactlab.stickslip import prominent_peaks

    rng = np.random.default_rng(seed)
    t = np.arange(3000)
    signals = [
        np.cumsum(rng.normal(size=t.size)),  # a random walk
        (t % 97) / 97.0 + 0.2 * rng.normal(size=t.size),  # a sawtooth in noise
        np.round(np.sin(t / 40.0) * 5 + rng.normal(size=t.size)),  # quantized: plateaus everywhere
        np.repeat(rng.normal(size=t.size // 10), 10),  # steps of 10 equal samples
    ]
    for x in signals:
        for prominence in (0.0, 0.5, 2.0, 0.5 * float(np.ptp(x))):
            np.testing.assert_array_equal(prominent_peaks(x, prominence), find_peaks(x, prominence=prominence)[0])
            np.testing.assert_array_equal(prominent_peaks(-x, prominence), find_peaks(-x, prominence=prominence)[0])
    assert prominent_peaks(np.array([1.0, 2.0]), 0.0).size == 0


def test_either_way_finds_the_sawtooth_that_falls_slowly_and_says_so():
    rng = np.random.default_rng(3)
    x = _sawtooth(50.0, 10.0) + rng.normal(0.0, 1.0, T.size)
    r, way = detect_either_way(T, x)
    assert r.is_stick_slip and way == 1 and r.period == pytest.approx(50.0, rel=0.02)
    r, way = detect_either_way(T, -x)
    assert r.is_stick_slip and way == -1 and r.period == pytest.approx(50.0, rel=0.02)
    assert r.amplitude == pytest.approx(10.0, rel=0.15)
    r, _ = detect_either_way(T, np.sin(2 * np.pi * T / 50.0))
    assert not r.is_stick_slip, "a sinusoid is stick-slip neither way"
