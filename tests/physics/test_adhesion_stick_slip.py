"""Stick-slip on the lattice: the detector against known signals, and what the glue sawtooth is.

The detector (:func:`adhesion.observe.stick_slip`) must find a sawtooth of known period in noise
(period within 5 %) and call broadband noise and a drifting steady force steady. On the lattice
with the literal eq. (8) (``ball.release = 'displacement'``) and the ball damped at 200 (damping
ratio 0.32), the glue sawtooth that a large f_crit brings is classical stick-slip of the ball on its drive:
the ball stands still and then slips faster than the drive (measured on this run: its velocity
swings from -1.2 V to 3.5 V, coherence 0.88). With the same gluing and an overdamped drive
(ball.damping = 2000, damping ratio 3.2, the default) the ball follows the drive within 1 %
and the slide is steady (coherence 0.10), like f_crit = 0.6 (0.25).
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from adhesion import run_slide, schema
from adhesion.observe import STICK_SLIP_COHERENCE, stationary_window, stick_slip

SLIDE = {
    "lattice.nx": 100,
    "lattice.ny": 70,
    "protocol.slide_distance": 20.0,
    "protocol.return": False,
    "protocol.pull_off": False,
    "run.snapshot_every": 0,
    "ball.detach_force": 1.0,
    "ball.release": "displacement",
    "ball.damping": 200.0,
}


def _series(fx: np.ndarray, dt: float = 1.0) -> pd.DataFrame:
    t = dt * np.arange(fx.size)
    return pd.DataFrame({"t": t, "phase": "slide", "Fx": fx})


@pytest.mark.parametrize("period", [9.0, 26.0, 47.0])
def test_detector_finds_a_sawtooth_in_noise(period):
    rng = np.random.default_rng(3)
    t = np.arange(800.0)
    fx = 20.0 + 15.0 * ((t / period) % 1.0) + rng.normal(0.0, 2.0, t.size)
    s = stick_slip(_series(fx))
    print(s)
    # the sawtooth holds 82 % of the variance, 87 % of that in its first four lines
    assert s["detected"] and s["coherence"] > 0.6
    assert s["period"] == pytest.approx(period, rel=0.05)
    assert s["amplitude"] == pytest.approx(0.9 * 15.0, rel=0.15)


@pytest.mark.parametrize("drift", [0.0, 0.02])
def test_detector_calls_noise_and_drift_steady(drift):
    rng = np.random.default_rng(5)
    t = np.arange(800.0)
    fx = 7.0 + drift * t + rng.normal(0.0, 1.7, t.size)
    s = stick_slip(_series(fx))
    assert not s["detected"] and s["coherence"] < STICK_SLIP_COHERENCE / 2
    assert np.isnan(s["period"])


@pytest.mark.parametrize(
    "shape",
    [
        lambda t: 0.8 + 0.1 * np.sqrt(t / 800.0),  # still settling: smooth, all its power in the lowest lines
        lambda t: 5.0 + 0.05 * np.sin(2 * np.pi * t / 20.0),  # a 2 % washboard ripple
    ],
    ids=["settling", "ripple"],
)
def test_detector_calls_smooth_settling_and_small_ripples_steady(shape):
    s = stick_slip(_series(shape(np.arange(800.0))))
    assert not s["detected"], s


def _ball_speed(res) -> np.ndarray:
    w = stationary_window(res.timeseries)
    return np.diff(w["X"].to_numpy()) / np.diff(w["t"].to_numpy())


def test_glue_sawtooth_is_the_ball_slipping_on_its_drive():
    res = run_slide(schema().defaults().replace(SLIDE))
    s = res.summary
    v = _ball_speed(res) / res.config.get("protocol.velocity")
    print(s["stick_slip_coherence"], s["stick_slip_period"], v.min(), v.max())
    assert s["stick_slip"] and s["stick_slip_coherence"] > 0.7
    assert v.max() > 2.0 and v.min() < 0.5, "the ball stops and slips faster than the drive"
    assert s["glue_fluctuation"] > 0.1


@pytest.mark.parametrize(
    "over", [{"ball.damping": 2000.0}, {"ball.detach_force": 0.6}], ids=["overdamped", "fcrit_0.6"]
)
def test_steady_sliding_without_the_ball_slipping(over):
    res = run_slide(schema().defaults().replace({**SLIDE, **over}))
    s = res.summary
    v = _ball_speed(res) / res.config.get("protocol.velocity")
    print(s["stick_slip_coherence"], v.min(), v.max())
    assert not s["stick_slip"] and s["stick_slip_coherence"] < 0.35
    assert np.all(np.abs(v - 1.0) < 0.05), "the ball follows the drive"
