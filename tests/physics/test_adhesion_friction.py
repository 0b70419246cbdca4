"""The default gluing (ball.release = 'force') against the lattice seed's experimental findings.

The seed's experiment (section 3.1, Fig. 2, eq. 10): in steady sliding the tangential stress
tau = Fx/A is a constant tau0 that does not depend on the indentation, the same on the way back;
Fx has a stiction spike at the start of sliding; a stick-slip sawtooth at small indentation
gives way to steady sliding with small fluctuations at large indentation, because the contact's
advancing edge matters less as the contact grows. Its simulation (Fig. 8): mu(t -> inf) changes
sign at d_c ~ 0.79. Measured on the default 200 x 200 layer (run as its mirrored half,
``lattice.symmetry = 'y'``, which gives the whole layer's series to 1e-14, in half the time):
tau = 0.0661, 0.0686, 0.0720 at d = 0, 0.8, 2.4 while A grows 2.1x; stiction ratio 2.8-3.0;
Fx's sawtooth at the lattice period a/V 11.9 % of Fx at d = 0 (stick-slip, coherence 0.53 against
the detector's 0.5) and 3.7 % at d = 2.4 (steady, 0.13); FN = -4.5 at d = 0.6 and +6.4 at
d = 1.0; the return at -0.0684 against +0.0687.

Stick-slip (second part): the detector against known signals, and what the glue sawtooth is.

The detector (:func:`adhesion.observe.stick_slip`) must find a sawtooth of known period in noise
(period within 5 %) and call broadband noise and a drifting steady force steady. On the lattice
with the literal eq. (8) (``ball.release = 'displacement'``) and the ball damped at 200 (damping
ratio 0.32), a large f_crit brings a glue sawtooth that is classical stick-slip of the ball on its
drive:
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

#: the default slide without return and pull-off, on the mirrored half of the default layer
DEFAULT = {
    "lattice.ny": 100,
    "lattice.symmetry": "y",
    "protocol.return": False,
    "protocol.pull_off": False,
    "run.snapshot_every": 0,
}
DEPTHS = (0.0, 0.6, 0.8, 1.0, 2.4)


@pytest.fixture(scope="module")
def runs():
    return {d: run_slide(schema().defaults().replace({**DEFAULT, "protocol.indentation": d})) for d in DEPTHS}


def test_stationary_shear_stress_does_not_depend_on_the_indentation(runs):
    """tau0 within +-10 % over d = 0..2.4 (measured: +9 %) while the contact area doubles."""
    tau = np.array([runs[d].summary["tau_stationary"] for d in DEPTHS])
    area = np.array([runs[d].summary["A_stationary"] for d in DEPTHS])
    print(dict(zip(DEPTHS, tau.round(4), strict=True)))
    assert area.max() / area.min() > 1.8
    assert tau.max() / tau.min() < 1.2 and np.all(np.abs(tau / tau.mean() - 1) < 0.1)


def test_stiction_spike_at_the_start_of_sliding(runs):
    for d in DEPTHS:
        s = runs[d].summary
        assert s["stiction_ratio"] > 2.0, (d, s["stiction_ratio"])


def test_stick_slip_at_small_indentation_fades_at_large(runs):
    """The sawtooth of Fx at a/V (the advancing edge jumping row by row): at d = 0 a stick-slip
    cycle by the detector and at least twice the relative amplitude it has at d = 2.4."""
    small, large = runs[0.0].summary, runs[2.4].summary
    print(small["row_sawtooth"], large["row_sawtooth"], small["stick_slip_period"])
    assert small["stick_slip"] and not large["stick_slip"]
    assert small["stick_slip_period"] == pytest.approx(1.0 / 0.05, rel=0.05)
    assert small["row_sawtooth"] > 2.0 * large["row_sawtooth"]


def test_mu_changes_sign_near_the_seeds_critical_indentation(runs):
    """The stationary FN is adhesive below d_c and compressive above: d_c in (0.6, 1.0), the
    seed's 0.79 within 0.2."""
    assert runs[0.6].summary["FN_stationary"] < 0 < runs[1.0].summary["FN_stationary"]
    assert runs[0.6].summary["mu_stationary"] < 0 < runs[1.0].summary["mu_stationary"]


def test_the_return_slides_at_minus_tau0():
    """After the reversal (its own stiction spike decays over about 10 a) the return slides at
    -tau0: the last fifth of each phase, within 5 % (measured 0.3 %)."""
    res = run_slide(schema().defaults().replace({**DEFAULT, "protocol.indentation": 0.8, "protocol.return": True}))
    fwd = stationary_window(res.timeseries, "slide", fraction=0.2)
    back = stationary_window(res.timeseries, "return", fraction=0.2)
    tau_fwd = fwd["Fx"].mean() / fwd["A"].mean()
    tau_back = back["Fx"].mean() / back["A"].mean()
    print(tau_fwd, tau_back)
    assert tau_back == pytest.approx(-tau_fwd, rel=0.05)


def _default_at(d: float, dt: float) -> dict:
    """Summary of the default slide (mirrored half) at depth d and time step dt, sampled every 1/gamma."""
    over = {**DEFAULT, "protocol.indentation": d, "run.dt": dt, "run.sample_every": round(1.0 / dt)}
    return run_slide(schema().defaults().replace(over)).summary


def test_the_gluing_friction_converges_in_dt():
    """eq. (8) is checked every ball.glue_interval = 0.05, whatever dt: tau0 at d = 1 with dt = 0.025
    and 0.0125 within 3 % (measured 0.0658 and 0.0661; at d = 0 and 2.4: 0.0620 / 0.0623 and
    0.0691 / 0.0689; the default dt = 0.05, one step per check, is 4-6 % above). Checked every step instead, tau0
    fell with dt: 0.066, 0.038, 0.021 at dt = 0.05, 0.025, 0.0125 (d = 0): the friction was the
    energy each check's release and re-gluing dissipates, at a rate set by the time step."""
    coarse, fine = (_default_at(1.0, dt)["tau_stationary"] for dt in (0.025, 0.0125))
    print(coarse, fine)
    assert coarse == pytest.approx(fine, rel=0.03)


@pytest.mark.xfail(
    strict=True,
    reason="measured: the d = 0 sawtooth is not converged in dt; at glue_interval 0.05 its coherence is "
    "0.53, 0.47, 0.32 and row_sawtooth 0.119, 0.099, 0.081 at dt = 0.05, 0.025, 0.0125 (d = 2.4: 0.037, "
    "0.031, 0.021), so the detector's stick-slip at d = 0 holds at the default dt only",
)
def test_stick_slip_at_small_indentation_survives_a_finer_time_step():
    assert _default_at(0.0, 0.0125)["stick_slip"]


# ----------------------------------------------------------------------------- stick-slip
#: a smaller layer and slide for the drive's stick-slip
LAYER = {
    "lattice.nx": 100,
    "lattice.ny": 70,
    "protocol.slide_distance": 20.0,
    "protocol.return": False,
    "protocol.pull_off": False,
    "run.snapshot_every": 0,
}
#: the literal eq. (8) with a large f_crit and the ball damped at 200 (damping ratio 0.32)
SLIDE = {**LAYER, "ball.detach_force": 1.0, "ball.release": "displacement", "ball.damping": 200.0}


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
