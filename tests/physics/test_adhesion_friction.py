"""The default gluing (ball.release = 'force', attach_fraction 0.5) against the lattice seed's findings.

The seed's experiment (section 3.1, Fig. 2, eq. 10): in steady sliding the tangential stress
tau = Fx/A is a constant tau0 that does not depend on the indentation, the same on the way back;
Fx has a stiction spike at the start of sliding; a stick-slip sawtooth at small indentation
gives way to steady sliding with small fluctuations at large indentation. Its simulation (Fig. 8):
mu(t -> inf) changes sign at d_c ~ 0.79. Measured on the default 200 x 200 layer (run as its
mirrored half, ``lattice.symmetry = 'y'``, which gives the whole layer's series to 1e-14, in half
the time), with the ball carrying its glued nodes whole (their inertia, damping and noise act on
it, issue 22): tau = 0.254, 0.268, 0.271, 0.283, 0.290 at d = 0, 0.8, 1, 2.4, 4 while A grows
3.8x; FN = -11.8 at d = 0.6 and +0.65 at d = 1.0 (d_c = 0.98); no stick-slip at any d (coherence
0.03-0.08). The stiction spike of Fx is gone (its peak, smoothed over 1 a of sliding, 2-7 % above
the stationary Fx); the glued area still peaks at the start.

Where the friction comes from: a glued node is released above f_crit and glues again only at a
load of at most alpha f_crit (``ball.attach_fraction``), so in steady sliding the glued nodes'
loads spread between alpha f_crit and f_crit and their holding load is (1 + alpha)/2 f_crit A_adh.
The ball also takes the reaction of the nodes it carries: their damping (gamma V each) and, most
of it, their inertia as they glue (a node glues with its own velocity, released nodes spring back
and are caught again): about as much again, so Fx ~ 1.4 f_crit A_adh. With alpha = 1
(eq. 8 as written) a released node glues again at the next check still loaded near f_crit: the
nodes flicker, only about f_crit dt/V of a flicker cycle is spent glued, and checked every step
the friction falls with dt.

Stick-slip (second part): the detector against known signals, and what the glue sawtooth is.

The detector (:func:`adhesion.observe.stick_slip`) must find a sawtooth of known period in noise
(period within 5 %) and call broadband noise and a drifting steady force steady. On the lattice
with the literal eq. (8) (``ball.release = 'displacement'``, attach_fraction 1) and the soft drive
K = 100, f_crit = 1 with the ball damped at 200 was a glue sawtooth of the ball on its drive
before the ball carried its glued nodes whole; now it slides steadily, as the overdamped ball
and f_crit = 0.6 do. With the hysteresis (attach_fraction 0.5) and the stiff drive, the literal
eq. (8) at f_crit = 1 does stick and slip at d = 0 with the ball at the drive's speed: the
gluing's own cycle, the one the seed describes, at the cost of a tau0 that falls with d. That set,
on a 100 x 80 layer under R = 40, ships as data_samples/slide_stick_slip.toml (last tests).
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from adhesion import run_slide, schema
from adhesion.observe import STICK_SLIP_COHERENCE, fluctuation_correlations, stationary_window, stick_slip

#: the default slide without return and pull-off, on the mirrored half of the default layer
DEFAULT = {
    "lattice.ny": 100,
    "lattice.symmetry": "y",
    "protocol.return": False,
    "protocol.pull_off": False,
    "run.snapshot_every": 200,
}
DEPTHS = (0.0, 0.6, 0.8, 1.0, 2.4, 4.0)


def holding_share(res) -> tuple[float, float]:
    """(the glued nodes' holding load in x / (f_crit A_adh), Fx / (f_crit A_adh)) in the stationary
    window: the holding load is the spring reaction the glued nodes pass on (the snapshots'
    fx_local), without their damping and inertia, which the ball also takes."""
    cfg = res.config
    images = 2.0 if cfg.get("lattice.symmetry") == "y" else 1.0
    t_start = stationary_window(res.timeseries)["t"].iloc[0]
    snaps = [s for s in res.snapshots if s["phase"] == "slide" and s["t"] >= t_start]
    hold = np.mean([images * s["fx_local"][s["glued"].astype(bool)].sum() for s in snaps])
    glued = np.mean([images * s["glued"].astype(bool).sum() for s in snaps])
    fcrit = cfg.get("ball.detach_force")
    w = stationary_window(res.timeseries)
    return hold / (fcrit * glued), w["Fx"].mean() / (fcrit * w["A_adh"].mean())


@pytest.fixture(scope="module")
def runs():
    return {d: run_slide(schema().defaults().replace({**DEFAULT, "protocol.indentation": d})) for d in DEPTHS}


def test_stationary_shear_stress_does_not_depend_on_the_indentation(runs):
    """tau0 within +-10 % of its mean over d = 0..4 (measured: -6 % to +7 %) while the contact
    area grows 3.8x."""
    tau = np.array([runs[d].summary["tau_stationary"] for d in DEPTHS])
    area = np.array([runs[d].summary["A_stationary"] for d in DEPTHS])
    print(dict(zip(DEPTHS, tau.round(4), strict=True)))
    assert area.max() / area.min() > 1.8
    assert tau.max() / tau.min() < 1.2 and np.all(np.abs(tau / tau.mean() - 1) < 0.1)


def test_the_friction_is_the_mean_holding_force_of_the_glued_nodes(runs):
    """The glued nodes' holding load is (1 + alpha)/2 f_crit A_adh within 10 %: each is loaded from
    at most alpha f_crit, where it glued, to f_crit, where it lets go (measured 0.70-0.72 against
    0.75; it counts only the x part of each node's load). Fx is more: the ball also takes the
    carried nodes' damping and inertia (measured Fx = 1.39-1.46 f_crit A_adh); that part is
    between a third and two thirds of Fx at every d."""
    law = (1.0 + 0.5) / 2.0
    for d in DEPTHS:
        hold, total = holding_share(runs[d])
        print(d, hold, total)
        assert hold == pytest.approx(law, rel=0.1), d
        assert 1.0 / 3.0 < 1.0 - hold / total < 2.0 / 3.0, d


@pytest.mark.parametrize("alpha", [0.25, 1.0])
def test_the_holding_force_law_follows_the_attach_fraction(alpha):
    """The same law at other attach fractions, d = 1 (measured 0.590 against 0.625 at alpha = 0.25,
    0.956 against 1 at alpha = 1; Fx itself is 1.12 and 5.1 f_crit A_adh there)."""
    res = run_slide(
        schema().defaults().replace({**DEFAULT, "protocol.indentation": 1.0, "ball.attach_fraction": alpha})
    )
    hold, total = holding_share(res)
    print(alpha, hold, total)
    assert hold == pytest.approx((1.0 + alpha) / 2.0, rel=0.1)


def test_the_glued_area_peaks_at_the_start_of_sliding_but_fx_does_not(runs):
    """When the slide starts more of the contact is glued than in steady sliding (A_adh peaks at
    more than 1.3 times its stationary value; measured 1.66-1.86), but since the ball carries its
    glued nodes whole Fx has no stiction spike any more: the reaction of the nodes caught again
    as they spring back grows as the steady release sets in and makes up for the lost glued area
    (Fx's peak, smoothed over 1 a of sliding, within 10 % of the stationary Fx; measured 1.02-1.06;
    before, the summary's stiction_ratio was 1.41-1.52)."""
    for d in DEPTHS:
        ts = runs[d].timeseries
        slide = ts[ts["phase"] == "slide"]
        first = slide.iloc[: len(slide) // 2]
        w = stationary_window(ts)
        glued = first["A_adh"].max() / w["A_adh"].mean()
        per_a = max(int(round(1.0 / (0.05 * (w["t"].iloc[1] - w["t"].iloc[0])))), 1)  # samples per a at V = 0.05
        fx = slide["Fx"].rolling(per_a, center=True, min_periods=1).mean().iloc[: len(slide) // 2].max()
        print(d, glued, fx / w["Fx"].mean(), runs[d].summary["stiction_ratio"])
        assert glued > 1.3, d
        assert fx / w["Fx"].mean() < 1.1, d


def test_steady_sliding_at_large_indentation(runs):
    """At d = 2.4 and 4 the slide is steady and the ball follows the drive (with the drive's
    K = 100 instead of 1000 the whole contact glues and lets go in cycles at d = 4: coherence 0.97,
    period 105)."""
    for d in (2.4, 4.0):
        s = runs[d].summary
        print(d, s["stick_slip_coherence"], s["row_sawtooth"])
        assert not s["stick_slip"] and s["stick_slip_coherence"] < STICK_SLIP_COHERENCE


def test_fx_fn_and_the_glued_area_fluctuate_together(runs):
    """The seed's Fig. 10: in steady sliding F_x, F_N and the strongly adhesive area vary together.

    With the defaults, over the stationary window (400 samples, 1/gamma apart) less its trend: when
    more of the contact is glued, Fx is larger and the adhesive pull too (FN lower), at the same
    time. Measured on this layer at d = 0..4: corr(Fx, A_adh) = +0.22 to +0.27 and corr(Fx, FN) =
    -0.19 to -0.27, both largest at lag 0, while A, smooth to a few nodes, hardly follows (|corr(Fx,
    A)| <= 0.10); on the mirrored half of 100 x 80 (R = 40) at d = 0, 1, 2.4 with and without a
    thermostat (three seeds): +0.11 to +0.31 and -0.20 to -0.34. The correlations are real but
    weak: most of Fx's fluctuation is the catching of single nodes. Required at every d: corr(Fx,
    A_adh) > 0.1 and corr(Fx, FN) < -0.1 (about two standard errors, 1/sqrt(400) = 0.05, inside
    the measured range), at lag 0 within one sample; over d their means beyond +-0.15."""
    fx_glued, fx_fn = [], []
    for d in DEPTHS:
        c = fluctuation_correlations(runs[d].timeseries)
        print(d, {k: (round(v["r"], 3), v["lag"]) for k, v in c.items()})
        assert c["Fx~A_adh"]["r"] > 0.1 and abs(c["Fx~A_adh"]["lag"]) <= 1.0, d
        assert c["Fx~FN"]["r"] < -0.1 and abs(c["Fx~FN"]["lag"]) <= 1.0, d
        assert runs[d].summary["corr_Fx_A_adh"] == pytest.approx(c["Fx~A_adh"]["r"], rel=1e-12)
        fx_glued.append(c["Fx~A_adh"]["r"])
        fx_fn.append(c["Fx~FN"]["r"])
    assert np.mean(fx_glued) > 0.15 and np.mean(fx_fn) < -0.15


def test_mu_changes_sign_near_the_seeds_critical_indentation(runs):
    """The stationary FN is adhesive below d_c and compressive above: d_c in (0.6, 1.0), the
    seed's 0.79 within 0.2 (measured FN = -6.0 at d = 0.8 and +0.65 at d = 1.0: d_c = 0.98 by the
    mu-vs-depth sweep; 0.91 before the ball carried its glued nodes whole)."""
    assert runs[0.6].summary["FN_stationary"] < 0 < runs[1.0].summary["FN_stationary"]
    assert runs[0.6].summary["mu_stationary"] < 0 < runs[1.0].summary["mu_stationary"]


def test_the_return_slides_at_minus_tau0():
    """After the reversal (its own stiction spike decays over about 10 a) the return slides at
    -tau0: the last fifth of each phase, within 5 % (measured 0.3 %: 0.2670 and -0.2662)."""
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
    """Checked every step, tau0 at dt = 0.05 and 0.0125 within 3 % (measured 0.2706 and 0.2753;
    0.1349 and 0.1341 before the ball carried its glued nodes whole): the attach fraction and the
    carried nodes' reaction, not the time step, set it."""
    coarse, fine = (_tau_checked_every_step(dt, 0.5) for dt in (0.05, 0.0125))
    print(coarse, fine)
    assert coarse == pytest.approx(fine, rel=0.03)


def test_eq_8_as_written_has_a_friction_converged_in_dt_now_that_the_ball_catches_its_nodes():
    """With attach_fraction = 1 and a check every step, tau0 at dt = 0.05 and 0.025 within 3 %
    (measured 0.3585 and 0.3589). The released nodes still flicker (released above f_crit, glued
    again at the next check), but the ball takes the inertia of every node it catches again, so the
    flicker costs the ball momentum at each capture and its friction is a material law. Before the
    ball carried its glued nodes whole the capture was free and tau0 fell with dt (0.069 ->
    0.040), to zero in the continuum limit."""
    coarse, fine = (_tau_checked_every_step(dt, 1.0) for dt in (0.05, 0.025))
    print(coarse, fine)
    assert fine == pytest.approx(coarse, rel=0.03)


def test_the_glued_share_falls_with_the_sliding_speed_and_tau0_does_not(runs):
    """The speed acts through the glued share, and since the ball carries its glued nodes whole no
    longer makes tau0 fall.

    A released node glues again only once its load has relaxed below alpha f_crit, which takes a
    time of its own, while a glued node is loaded to f_crit in a time ~1/V; so the faster the
    slide, the smaller the glued share A_adh/A, and the holding law (1 + alpha)/2 f_crit A_adh
    holds at every V. But the reaction of the carried nodes (their damping, gamma V each, and the
    catching of released nodes) grows with V. d = 0, V = 0.025, 0.05, 0.1 (measured: tau0 0.243,
    0.254, 0.296, before the ball carried its glued nodes whole 0.175, 0.127, 0.081; A_adh/A 0.61,
    0.46, 0.30; holding load 0.72, 0.70, 0.68 f_crit A_adh). Required:
    A_adh/A falls with V, the holding law within 10 % at every V, tau0 at V = 0.05 within 10 % of
    V = 0.025 and more than 10 % above it at V = 0.1."""
    slow = run_slide(
        schema()
        .defaults()
        .replace({**DEFAULT, "protocol.indentation": 0.0, "protocol.velocity": 0.025, "protocol.slide_distance": 20.0})
    )
    fast = run_slide(schema().defaults().replace({**DEFAULT, "protocol.indentation": 0.0, "protocol.velocity": 0.1}))
    series = [slow, runs[0.0], fast]
    tau = [r.summary["tau_stationary"] for r in series]
    share = [r.summary["A_adh_stationary"] / r.summary["A_stationary"] for r in series]
    hold = [holding_share(r)[0] for r in series]
    print(tau, share, hold, [r.summary["stiction_ratio"] for r in series])
    assert share[0] > share[1] > share[2]
    assert tau[1] == pytest.approx(tau[0], rel=0.1) and tau[2] > 1.1 * tau[1]
    for r, h in zip(series, hold, strict=True):
        glued = r.summary["A_adh_stationary"]
        assert glued == pytest.approx(stationary_window(r.timeseries)["A_adh"].mean(), rel=1e-12)
        assert h == pytest.approx(0.75, rel=0.1)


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


@pytest.mark.parametrize(
    "over",
    [{}, {"ball.damping": 2000.0}, {"ball.detach_force": 0.6}],
    ids=["fcrit_1_damped_200", "overdamped", "fcrit_0.6"],
)
def test_steady_sliding_without_the_ball_slipping(over):
    """The literal eq. (8) on the soft drive slides steadily with the ball at the drive's speed.
    Before the ball carried its glued nodes whole, f_crit = 1 with the ball damped at 200 was a
    glue sawtooth of the ball on its drive (coherence 0.88, the ball from -1.2 V to 3.5 V); now
    it is steady (measured coherence 0.075, the ball at 0.95-1.06 V), like the overdamped ball
    (0.086) and f_crit = 0.6 (0.096)."""
    res = run_slide(schema().defaults().replace({**SLIDE, **over}))
    s = res.summary
    v = _ball_speed(res) / res.config.get("protocol.velocity")
    print(s["stick_slip_coherence"], v.min(), v.max())
    assert not s["stick_slip"] and s["stick_slip_coherence"] < 0.35
    assert np.all(np.abs(v - 1.0) < 0.1), "the ball follows the drive"


# ------------------------------------------------------- the shipped stick-slip configuration
#: data_samples/slide_stick_slip.toml as shipped (the mirrored half of 100 x 80, R = 40, slide 24 a:
#: 13 cycles in the stationary window), without snapshots
STICK_SLIP_SMALL = ["run.snapshot_every=0"]


def test_the_shipped_stick_slip_set_is_stick_slip_at_dt_and_dt_over_2_and_the_defaults_are_not():
    """The best dt-converged stick-slip set of the scans, shipped as data_samples/slide_stick_slip.toml
    (the literal eq. 8 with the default hysteresis, f_crit = 1, d = 0): stick-slip by the detector at
    dt = 0.05 and 0.025 with the same period, the ball at the drive's speed; the same slide with
    the default gluing is not (measured: coherence 0.975 and 0.966, period 17.25 and 17.08, the
    ball at 0.90-1.18 V; defaults 0.11). At d = 4 the set is not stick-slip and its tau0 is 97 %
    lower (0.0021 against 0.075 at d = 0, dt = 0.05): only a ring of the sphere can glue."""
    from analysis.sample import sample_dir

    path = sample_dir() / "slide_stick_slip.toml"
    periods, shallow = [], {}
    for dt in (0.05, 0.025):
        fine = [f"run.dt={dt}", f"ball.glue_interval={dt}", f"run.sample_every={round(1.0 / dt)}"]
        res = run_slide(schema().load(path, STICK_SLIP_SMALL + fine))
        ss = stick_slip(res.timeseries)
        v = _ball_speed(res) / res.config.get("protocol.velocity")
        print(dt, ss, v.min(), v.max())
        assert ss["detected"] and ss["coherence"] > 0.8
        assert v.min() > 0.8 and v.max() < 1.25
        periods.append(ss["period"])
        shallow = shallow if dt != 0.05 else res.summary
    assert periods[1] == pytest.approx(periods[0], rel=0.05)
    cfg = schema().load(path, STICK_SLIP_SMALL)
    defaults = cfg.replace({k: schema().defaults().get(k) for k in ("ball.release", "ball.detach_force")})
    ss = stick_slip(run_slide(defaults).timeseries)
    print(ss)
    assert not ss["detected"] and ss["coherence"] < STICK_SLIP_COHERENCE
    # what the set costs: at d = 4 it is not stick-slip, and only a ring of the sphere can glue
    deep = run_slide(cfg.replace({"protocol.indentation": 4.0})).summary
    print(deep["stick_slip_coherence"], deep["tau_stationary"], shallow["tau_stationary"])
    assert not deep["stick_slip"]
    assert deep["tau_stationary"] < 0.8 * shallow["tau_stationary"]
