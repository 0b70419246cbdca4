"""Waves of local slip in the contact (Schallamach waves) with the default set, against the seed.

The lattice seed sees elastic waves in the contact zone during steady shear (section 3.3: the
attachment of new areas, the separation at the trailing edge and local slips "combine to
propagate elastic waves in the contact zone", Schallamach waves [26], "a series of local
slips"; section 3.4: its simulation's Video S9 "clearly shows the propagation of elastic waves in
the contact area (Shallamach waves)"). Schallamach's waves of detachment cross the contact from
its leading to its trailing edge, much faster than the sliding.

What the default gluing does (``adhesion.waves.contact_waves``, the line probe through the
ball seen from the ball): the glued nodes let go and glue again in trains of pulses that run
from the leading edge to the trailing edge at about 50 times the drive's speed. Measured on the
mirrored half of the default layer, slide 20, probe every 0.1: velocity -2.80, -2.53, -2.61 a
per time unit at d = 0, 1.2, 4 (drive +0.05), 69-78 % of the moving power running rear-ward;
-2.44 at dt = 0.025; on the way back +2.67 (towards the new trailing edge); without gluing 1.4 %
of the power moves at all. They are not the lattice's free waves (their frequencies, about 4.4,
lie above the free-wave band, top 2.84: ``test_adhesion_waves``), and they run at about twice
the long-wave sound speed sqrt((k1 + 2 k2)/m) = 1.41; four times the node mass slows them to
0.55 times (1/2 for a speed set by sqrt(k1/m)).
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from adhesion import run_slide, schema
from adhesion import waves as W

#: the default slide on the mirrored half of the default layer, probed every 0.1 time units
BASE = {
    "lattice.ny": 100,
    "lattice.symmetry": "y",
    "protocol.slide_distance": 20.0,
    "protocol.return": False,
    "protocol.pull_off": False,
    "run.snapshot_every": 0,
    "run.sample_every": 2,
}
DEPTHS = (0.0, 1.2, 4.0)


def _waves(over: dict, phase: str = "slide") -> dict:
    res = run_slide(schema().defaults().replace({**BASE, **over}))
    return W.contact_waves(res, phase=phase)


@pytest.fixture(scope="module")
def by_depth():
    return {d: _waves({"protocol.indentation": d}) for d in DEPTHS}


# ----------------------------------------------------------------------------- the analysis
def _pulse_probe(velocity: float, drive: float = 0.05, noise: float = 0.3, seed: int = 0):
    """A probe and time series with pulses f(x - X - velocity t) inside |x - X| < 12 in noise."""
    rng = np.random.default_rng(seed)
    t = np.arange(3000) * 0.1
    x = np.arange(120, dtype=float)
    X = 40.0 + drive * t
    xi = x[None, :] - X[:, None]
    phase = t[:, None] - xi / velocity
    v = np.sin(4.4 * phase) + 0.5 * np.sin(6.1 * phase + 1.0)
    v = np.where(np.abs(xi) < 12, v, 0.0) + noise * rng.standard_normal(v.shape)
    probe = {"t": t, "phase": np.full(t.size, "slide"), "x": x, "vx": v, "vz": v}
    ts = pd.DataFrame({"t": t, "phase": "slide", "X": X, "A": np.full(t.size, np.pi * 12.0**2)})
    return probe, ts


@pytest.mark.parametrize("velocity", [-2.5, -4.0, 3.0])
def test_contact_waves_finds_the_velocity_and_direction_of_a_pulse_train(velocity):
    """Pulses of known velocity in the ball frame, in noise: velocity within 2 %, the moving power
    on the right side (rear-ward for velocity < 0 with the ball moving +x) but for the noise's
    half (the noise holds about an eighth of the power). Slower pulses at these frequencies would
    have wavelengths under 2 a, which the lattice cannot tell from faster ones."""
    probe, ts = _pulse_probe(velocity)
    a = W.contact_waves(probe, ts)
    assert a["velocity"] == pytest.approx(velocity, rel=0.02)
    assert a["resolved"] and a["correlations"][0] > 0.5
    if velocity < 0:
        assert a["rearward_share"] > 0.85 and a["propagating"]
    else:
        assert a["rearward_share"] < 0.15 and not a["propagating"]


def test_contact_waves_sees_no_pulses_in_noise():
    probe, ts = _pulse_probe(-2.5, noise=1.0)
    probe["vx"] = np.random.default_rng(1).standard_normal(probe["vx"].shape)
    a = W.contact_waves(probe, ts)
    assert 0.4 < a["rearward_share"] < 0.6
    assert a["semblance"] < 3.0 / (2 * a["half_width"] + 1)
    assert not a["propagating"]


def test_contact_waves_needs_a_moving_ball_and_the_series():
    probe, ts = _pulse_probe(-2.5, drive=0.0)
    with pytest.raises(ValueError, match="does not move"):
        W.contact_waves(probe, ts)
    with pytest.raises(ValueError, match="time series"):
        W.contact_waves(probe)
    with pytest.raises(ValueError, match="rows"):
        W.contact_waves(probe, ts.iloc[:-1])


def test_slant_stack_peaks_at_the_pulse_slowness():
    t = np.arange(2000) * 0.1
    xi = np.arange(-8, 9, dtype=float)
    v = np.sin(3.0 * (t[:, None] - xi[None, :] / -2.0))
    p = np.linspace(-1, 1, 401)
    s = W.slant_stack(t, xi, v, p, omega_min=0.5)
    assert p[np.argmax(s)] == pytest.approx(-0.5, abs=0.005)
    assert s.max() > 0.95  # 1 but for the leakage of a line between frequency bins


# ----------------------------------------------------------------------------- the lattice
def test_slip_waves_run_from_the_leading_to_the_trailing_edge(by_depth):
    """At every d: most of the moving power runs rear-ward (> 60 %; measured 69-78 %) at more
    than 20 times the drive's speed (measured 51-56), the pulses resolved and alike over a node
    (correlation > 0.3; measured 0.46-0.62)."""
    for d, a in by_depth.items():
        print(d, round(a["velocity"], 3), round(a["rearward_share"], 3), [round(c, 2) for c in a["correlations"]])
        assert a["propagating"], d
        assert a["rearward_share"] > 0.6, d
        assert a["velocity"] < 0 and a["speed_over_drive"] > 20, d


def test_slip_wave_speed_does_not_depend_on_the_contact(by_depth):
    """The contact radius grows from 13 to 25 a between d = 0 and 4; the speed stays within 10 %
    of its mean (measured -2.80, -2.53, -2.61: within 6 %): a property of the lattice and the
    gluing, not of the contact's size."""
    v = np.array([by_depth[d]["velocity"] for d in DEPTHS])
    r = np.array([by_depth[d]["contact_radius"] for d in DEPTHS])
    assert r.max() / r.min() > 1.5
    assert np.all(np.abs(v / v.mean() - 1) < 0.1)


def test_slip_wave_speed_is_converged_in_dt(by_depth):
    """dt = 0.025 (probe still every 0.1) against dt = 0.05 at d = 1.2: within 10 % (measured
    -2.44 against -2.53)."""
    fine = _waves({"protocol.indentation": 1.2, "run.dt": 0.025, "run.sample_every": 4})
    assert fine["propagating"]
    assert fine["velocity"] == pytest.approx(by_depth[1.2]["velocity"], rel=0.1)


def test_on_the_way_back_they_run_the_other_way():
    """After the reversal the trailing edge is at +x: the pulses run towards +x, more than 60 %
    of the moving power (measured 73 %), at the same speed within 10 % (measured +2.67 against
    -2.53)."""
    res = run_slide(schema().defaults().replace({**BASE, "protocol.indentation": 1.2, "protocol.return": True}))
    fwd, back = W.contact_waves(res, phase="slide"), W.contact_waves(res, phase="return")
    assert back["ball_velocity"] < 0 and back["propagating"]
    assert back["velocity"] > 0 and back["rearward_share"] > 0.6
    assert back["velocity"] == pytest.approx(-fwd["velocity"], rel=0.1)
    assert res.summary["slip_wave_velocity"] == fwd["velocity"] and res.summary["slip_wave_propagating"]


def test_the_default_probe_interval_does_not_resolve_them():
    """Probed every time unit (run.sample_every = 20) the pulses, 0.4 per node, are aliased: no
    coherent stripes (semblance and correlation low), and summary.json says nothing about them."""
    res = run_slide(schema().defaults().replace({**BASE, "protocol.indentation": 1.2, "run.sample_every": 20}))
    a = W.contact_waves(res)
    assert not a["coherent"] and not a["propagating"]
    assert res.summary["slip_wave_velocity"] is None


def test_no_slip_waves_without_gluing():
    """f_crit = 0 (nothing glues): the contact only carries the static field with the ball; less
    than 5 % of the power moves in the ball's frame (measured 1.4 %) and nothing propagates."""
    a = _waves({"protocol.indentation": 1.2, "ball.detach_force": 0.0})
    assert a["moving_share"] < 0.05
    assert not a["propagating"]


def test_slip_wave_speed_is_set_by_inertia(by_depth):
    """Four times the node mass (gamma and k1 unchanged): the rear-ward pulses slow to 1/2 within
    20 % (measured 0.55), as a speed set by sqrt(k1/m) like the sound speed; pulses set by
    the relaxation of overdamped nodes (k1/gamma) would keep their speed."""
    heavy = _waves({"protocol.indentation": 1.2, "lattice.mass": 4.0})
    ratio = heavy["velocity_rearward"] / by_depth[1.2]["velocity"]
    print(ratio, heavy["velocity_rearward"])
    assert ratio == pytest.approx(0.5, rel=0.2)
