"""The default gluing (ball.release = 'force', attach_fraction 0.5) against the lattice seed's findings.

The seed's experiment (section 3.1, Fig. 2, eq. 10): in steady sliding the tangential stress
tau = Fx/A is a constant tau0 that does not depend on the indentation, the same on the way back;
Fx has a stiction spike at the start of sliding; a stick-slip sawtooth at small indentation
gives way to steady sliding with small fluctuations at large indentation. Its simulation (Fig. 8):
mu(t -> inf) changes sign at d_c ~ 0.79. Measured on the default 200 x 200 layer (run as its
mirrored half, ``lattice.symmetry = 'y'``, which gives the whole layer's series to 1e-14, in half
the time): tau = 0.127, 0.134, 0.141, 0.145 at d = 0, 0.8, 2.4, 4 while A grows 3.8x; stiction
ratio 1.41-1.52; FN = -10.0 at d = 0.6 and +3.2 at d = 1.0; the return at -0.1334 against
+0.1337; no stick-slip at any d (coherence 0.08-0.41).

Where the friction comes from: a glued node is released above f_crit and glues again only at a
load of at most alpha f_crit (``ball.attach_fraction``), so in steady sliding the glued nodes'
loads spread between alpha f_crit and f_crit and Fx ~ (1 + alpha)/2 f_crit A_adh. With alpha = 1
(eq. 8 as written) a released node glues again at the next check still loaded near f_crit: the
nodes flicker, only about f_crit dt/V of a flicker cycle is spent glued, and checked every step
the friction falls with dt (measured 0.069 and 0.040 at dt = 0.05 and 0.025), to zero in the
continuum limit.

Stick-slip (second part): the detector against known signals, and what the glue sawtooth is.

The detector (:func:`adhesion.observe.stick_slip`) must find a sawtooth of known period in noise
(period within 5 %) and call broadband noise and a drifting steady force steady. On the lattice
with the literal eq. (8) (``ball.release = 'displacement'``, attach_fraction 1), the soft drive
K = 100 and the ball damped at 200 (damping ratio 0.32), a large f_crit brings a glue sawtooth that
is classical stick-slip of the ball on its drive: the ball stands still and then slips faster
than the drive (measured on this run: its velocity swings from -1.2 V to 3.5 V, coherence 0.88).
With the same gluing and an overdamped drive (ball.damping = 2000, damping ratio 3.2) the ball
follows the drive within 1 % and the slide is steady (coherence 0.10), like f_crit = 0.6 (0.25).
With the hysteresis (attach_fraction 0.5) and the stiff drive, the literal eq. (8) at f_crit = 1
does stick and slip at d = 0 with the ball at the drive's speed: the gluing's own cycle, the one
the seed describes, at the cost of a tau0 that falls with d (last test).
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
DEPTHS = (0.0, 0.6, 0.8, 1.0, 2.4, 4.0)


@pytest.fixture(scope="module")
def runs():
    return {d: run_slide(schema().defaults().replace({**DEFAULT, "protocol.indentation": d})) for d in DEPTHS}


def test_stationary_shear_stress_does_not_depend_on_the_indentation(runs):
    """tau0 within +-10 % of its mean over d = 0..4 (measured: -5 % to +8 %) while the contact
    area grows 3.8x."""
    tau = np.array([runs[d].summary["tau_stationary"] for d in DEPTHS])
    area = np.array([runs[d].summary["A_stationary"] for d in DEPTHS])
    print(dict(zip(DEPTHS, tau.round(4), strict=True)))
    assert area.max() / area.min() > 1.8
    assert tau.max() / tau.min() < 1.2 and np.all(np.abs(tau / tau.mean() - 1) < 0.1)


def test_the_friction_is_the_mean_holding_force_of_the_glued_nodes(runs):
    """Fx = (1 + alpha)/2 f_crit A_adh within 10 %: each glued node is loaded from at most
    alpha f_crit, where it glued, to f_crit, where it lets go (measured 0.694-0.727 against 0.75;
    Fx counts only the x part of each node's load)."""
    law = (1.0 + 0.5) / 2.0
    for d in DEPTHS:
        w = stationary_window(runs[d].timeseries)
        ratio = w["Fx"].mean() / (0.4 * w["A_adh"].mean())
        print(d, ratio)
        assert ratio == pytest.approx(law, rel=0.1), d


@pytest.mark.parametrize("alpha", [0.25, 1.0])
def test_the_holding_force_law_follows_the_attach_fraction(alpha):
    """The same law at other attach fractions, d = 1 (measured 0.590 against 0.625 at alpha =
    0.25, 0.974 against 1 at alpha = 1)."""
    res = run_slide(
        schema().defaults().replace({**DEFAULT, "protocol.indentation": 1.0, "ball.attach_fraction": alpha})
    )
    w = stationary_window(res.timeseries)
    ratio = w["Fx"].mean() / (0.4 * w["A_adh"].mean())
    print(alpha, ratio)
    assert ratio == pytest.approx((1.0 + alpha) / 2.0, rel=0.1)


def test_stiction_spike_at_the_start_of_sliding(runs):
    """Fx peaks at the start of sliding at more than 1.3 times its stationary value (measured
    1.41-1.52): more nodes are glued when the slide starts than in steady sliding."""
    for d in DEPTHS:
        s = runs[d].summary
        assert s["stiction_ratio"] > 1.3, (d, s["stiction_ratio"])


def test_steady_sliding_at_large_indentation(runs):
    """At d = 2.4 and 4 the slide is steady and the ball follows the drive (with the drive's
    K = 100 instead of 1000 the whole contact glues and lets go in cycles at d = 4: coherence 0.97,
    period 105)."""
    for d in (2.4, 4.0):
        s = runs[d].summary
        print(d, s["stick_slip_coherence"], s["row_sawtooth"])
        assert not s["stick_slip"] and s["stick_slip_coherence"] < STICK_SLIP_COHERENCE


@pytest.mark.xfail(
    strict=True,
    reason="measured: with the default gluing no d shows stick-slip; at d = 0 the coherence is 0.28 (0.5 needed) "
    "and Fx's sawtooth at the lattice period a/V is 3.9 % of Fx against 3.3 % at d = 2.4. The former default "
    "(attach_fraction 1) passed only at dt = 0.05: its d = 0 coherence fell to 0.32 at dt = 0.0125. The literal "
    "eq. (8) with the same hysteresis does stick and slip at d = 0 (the last test), with a tau0 35 % lower at d = 4",
)
def test_stick_slip_at_small_indentation(runs):
    small, large = runs[0.0].summary, runs[2.4].summary
    print(small["stick_slip_coherence"], small["row_sawtooth"], large["row_sawtooth"])
    assert small["stick_slip"]
    assert small["row_sawtooth"] > 2.0 * large["row_sawtooth"]


def test_mu_changes_sign_near_the_seeds_critical_indentation(runs):
    """The stationary FN is adhesive below d_c and compressive above: d_c in (0.6, 1.0), the
    seed's 0.79 within 0.2 (measured FN = -3.9 at d = 0.8 and +3.2 at d = 1.0: d_c ~ 0.91)."""
    assert runs[0.6].summary["FN_stationary"] < 0 < runs[1.0].summary["FN_stationary"]
    assert runs[0.6].summary["mu_stationary"] < 0 < runs[1.0].summary["mu_stationary"]


def test_the_return_slides_at_minus_tau0():
    """After the reversal (its own stiction spike decays over about 10 a) the return slides at
    -tau0: the last fifth of each phase, within 5 % (measured 0.25 %)."""
    res = run_slide(schema().defaults().replace({**DEFAULT, "protocol.indentation": 0.8, "protocol.return": True}))
    fwd = stationary_window(res.timeseries, "slide", fraction=0.2)
    back = stationary_window(res.timeseries, "return", fraction=0.2)
    tau_fwd = fwd["Fx"].mean() / fwd["A"].mean()
    tau_back = back["Fx"].mean() / back["A"].mean()
    print(tau_fwd, tau_back)
    assert tau_back == pytest.approx(-tau_fwd, rel=0.05)


def _tau_checked_every_step(dt: float, attach_fraction: float) -> float:
    """tau0 of the default slide (mirrored half) at d = 1, eq. (8) checked every step of dt."""
    over = {
        **DEFAULT,
        "protocol.indentation": 1.0,
        "run.dt": dt,
        "run.sample_every": round(1.0 / dt),
        "ball.glue_interval": dt,
        "ball.attach_fraction": attach_fraction,
    }
    return run_slide(schema().defaults().replace(over)).summary["tau_stationary"]


def test_the_gluing_friction_converges_in_dt():
    """Checked every step, tau0 at dt = 0.05 and 0.0125 within 3 % (measured 0.1349 and 0.1341;
    0.1346 at dt = 0.025): the attach fraction, not the time step, sets it."""
    coarse, fine = (_tau_checked_every_step(dt, 0.5) for dt in (0.05, 0.0125))
    print(coarse, fine)
    assert coarse == pytest.approx(fine, rel=0.03)


def test_eq_8_as_written_has_a_friction_set_by_the_time_step():
    """With attach_fraction = 1 and a check every step, halving dt cuts tau0 by more than a
    quarter (measured 0.069 -> 0.040): the flicker of the released nodes, not a material law."""
    coarse, fine = (_tau_checked_every_step(dt, 1.0) for dt in (0.05, 0.025))
    print(coarse, fine)
    assert fine < 0.75 * coarse


def test_tau0_falls_with_the_sliding_speed(runs):
    """The gluing's friction weakens with the sliding speed, and all of that is in the glued share.

    A released node glues again only once its load has relaxed below alpha f_crit, which takes a
    time of its own, while a glued node is loaded to f_crit in a time ~1/V; so the faster the
    slide, the smaller the glued share A_adh/A, and Fx = (1 + alpha)/2 f_crit A_adh holds at
    every V. d = 0, V = 0.025, 0.05, 0.1 (measured: tau0 0.175, 0.127, 0.081; A_adh/A 0.61, 0.46,
    0.29; Fx/(f_crit A_adh) 0.717, 0.70, 0.688 against 0.75; stiction ratio 1.37, 1.51, 1.92).
    Required: each halving of V raises tau0 by more than 20 %, the law holds within 10 % and the
    stiction spike grows with V."""
    slow = run_slide(
        schema()
        .defaults()
        .replace({**DEFAULT, "protocol.indentation": 0.0, "protocol.velocity": 0.025, "protocol.slide_distance": 20.0})
    )
    fast = run_slide(schema().defaults().replace({**DEFAULT, "protocol.indentation": 0.0, "protocol.velocity": 0.1}))
    series = [slow, runs[0.0], fast]
    tau = [r.summary["tau_stationary"] for r in series]
    stiction = [r.summary["stiction_ratio"] for r in series]
    print(tau, stiction)
    assert tau[0] > 1.2 * tau[1] > 1.2 * 1.2 * tau[2]
    assert stiction[0] < stiction[1] < stiction[2]
    for r in series:
        glued = r.summary["A_adh_stationary"]
        assert glued == pytest.approx(stationary_window(r.timeseries)["A_adh"].mean(), rel=1e-12)
        assert r.summary["Fx_stationary"] / (0.4 * glued) == pytest.approx(0.75, rel=0.1)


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
SLIDE = {
    **LAYER,
    "ball.detach_force": 1.0,
    "ball.release": "displacement",
    "ball.attach_fraction": 1.0,
    "ball.drive_stiffness": 100.0,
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


# ------------------------------------------------------- the literal eq. (8) with the hysteresis
#: eq. (8) as written (k1 |r - r0| against f_crit = 1) with the default attach fraction and drive
EQ8 = {**DEFAULT, "ball.release": "displacement", "ball.detach_force": 1.0}


def _eq8_slide(d: float, dt: float):
    over = {
        **EQ8,
        "protocol.indentation": d,
        "run.dt": dt,
        "run.sample_every": round(1.0 / dt),
        "ball.glue_interval": dt,
    }
    return run_slide(schema().defaults().replace(over))


def test_literal_eq_8_with_the_hysteresis_sticks_and_slips_at_small_indentation():
    """With the literal eq. (8), attach_fraction 0.5 and the stiff drive, d = 0 is a stick-slip of
    the gluing itself, converged in dt, while the ball moves at the drive's speed: the glued patch
    is dragged and loaded until its nodes let go together, and glues again unloaded (measured:
    coherence 0.96 and 0.95 at dt = 0.05 and 0.025, period 17.0 both, Fx's 5-95 % range 1.6
    times its mean, the ball at 0.92-1.11 V). With attach_fraction 1 the same slide is steady
    (coherence 0.12). At d = 4 it is not stick-slip (coherence 0.41), but tau0 there is 35 %
    below d = 0 (0.0235 against 0.0360): only a zone of the sphere of height f_crit/k1 can glue."""
    periods = []
    for dt in (0.05, 0.025):
        res = _eq8_slide(0.0, dt)
        ss = stick_slip(res.timeseries)
        v = _ball_speed(res) / res.config.get("protocol.velocity")
        print(dt, ss, v.min(), v.max())
        assert ss["detected"] and ss["coherence"] > 0.8 and ss["relative_amplitude"] > 1.0
        assert v.min() > 0.8 and v.max() < 1.2, "the ball does not stop: the sawtooth is the gluing's"
        periods.append(ss["period"])
    assert periods[1] == pytest.approx(periods[0], rel=0.05)
    deep, shallow = _eq8_slide(4.0, 0.05).summary, res.summary
    print(deep["stick_slip_coherence"], deep["tau_stationary"], shallow["tau_stationary"])
    assert not deep["stick_slip"]
    assert deep["tau_stationary"] < 0.8 * shallow["tau_stationary"]
