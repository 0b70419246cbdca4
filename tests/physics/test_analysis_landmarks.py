"""Friction landmarks from synthetic force logs with a known truth (issue 5 tolerances).

tau0 within 2 %, stiction and reversal times within 5 s; eq. (11) against its closed form; A
against Hertz pi R d during indentation; stick-slip found when present and not when absent.
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from analysis.curves import compute_curves
from analysis.synthetic import Protocol, synthetic_experiment
from contactlab import theory

R, E, NU, D0, TAU0 = 100.0, 1.2, 0.5, 0.4, 0.045


@pytest.mark.parametrize("noise", [0.0, 0.05, 0.15])
@pytest.mark.parametrize("jumps", [0.0, 0.08])
def test_tau0_stiction_reversal(noise, jumps):
    proto = Protocol(indentation=100, hold=40, slide=900, ret=900, pull_off=90, rest=20)
    log, area, truth = synthetic_experiment(
        proto, R=R, d0=D0, E=E, nu=NU, tau0=TAU0, stiction=0.35, jumps=jumps, noise=noise, seed=4, w=0.002
    )
    curves, s = compute_curves(log, area, radius=R, modulus=E, poisson=NU, depth=D0)
    assert s["phase_names"] == ["slide", "return"]
    for name, tau0 in zip(s["phase_names"], s["tau0_MPa"], strict=True):
        sign = 1 if name == "slide" else -1
        assert tau0 == pytest.approx(sign * TAU0, rel=0.02), f"{name}: tau0 {tau0} vs {sign * TAU0}"
    assert abs(s["stiction_time_s"] - truth["stiction_time_s"]) <= 5.0
    assert s["stiction_peak_N"] == pytest.approx(truth["stiction_peak_N"], rel=0.05)
    assert len(s["reversal_times_s"]) == 1
    assert abs(s["reversal_times_s"][0] - truth["reversal_times_s"][0]) <= 5.0
    assert abs(s["slide_start_s"] - truth["slide_start_s"]) <= 5.0
    assert s["stick_slip"] == [jumps > 0, jumps > 0]
    if jumps > 0:
        assert s["phases"][0]["stick_slip_A"]["period_s"] == pytest.approx(60.0, abs=2.0)
    assert s["mu_eq11"] == pytest.approx(float(theory.mu_eq11(TAU0, E, NU, R, D0)), rel=0.02)
    assert s["pull_off_force_N"] == pytest.approx(theory.jkr_pull_off_force(R, 0.002), rel=0.05 + noise)


def test_eq11_matches_measured_mu_for_hertzian_sliding():
    """With F_N = Hertz and F_x = tau0 pi R d0 (no shrink), |Fx|/F_N equals eq. (11)."""
    from analysis.synthetic import contact_history, force_log, protocol_phases

    proto = Protocol(indentation=60, hold=20, slide=600, ret=600, pull_off=60, rest=10)
    t = np.arange(0, proto.total, 1.0)
    d, A, FN = contact_history(t, proto, R=R, d0=D0, E=E, nu=NU, shrink=0.0, growth=0.0)
    log, _ = force_log(t, A, FN, protocol_phases(t, proto), TAU0, stiction=0.0)
    import pandas as pd

    curves, s = compute_curves(log, pd.DataFrame({"t_s": t, "area_mm2": A}), radius=R, modulus=E, poisson=NU, depth=D0)
    assert s["phases"][0]["mu_stationary"] == pytest.approx(s["mu_eq11"], rel=1e-3)
    assert np.isnan(s["stiction_peak_N"]), "no stiction spike when static = kinetic strength"


def test_area_against_hertz_during_indentation():
    log, area, truth = synthetic_experiment(R=R, d0=D0, E=E, nu=NU, tau0=TAU0, noise=0.02)
    log["d_mm"] = truth["depth_mm"]
    from analysis.curves import compute_curves as cc

    curves, s = cc(log, area, radius=R, modulus=E, poisson=NU, depth=D0)
    ind = s["indentation"]
    assert ind["A_end_over_hertz"] == pytest.approx(1.0, rel=0.02)
    assert ind["A_linear_r2"] > 0.99
    assert ind["R_from_A_vs_d_mm"] == pytest.approx(R, rel=0.01)
    assert ind["E_star_from_hertz_MPa"] == pytest.approx(theory.reduced_modulus(E, NU), rel=0.03)


def test_indentation_only_log_gives_jkr_pull_off():
    """No sliding: indentation, hold and pull-off are found; the pull-off force is JKR's -3/2 pi w R."""
    w = 0.003
    proto = Protocol(indentation=100, hold=50, slide=0, ret=0, pull_off=100, rest=30)
    log, area, truth = synthetic_experiment(proto, R=R, d0=D0, E=E, nu=NU, w=w, tau0=TAU0, noise=0.01, seed=2)
    curves, s = compute_curves(log, area, radius=R, modulus=E, poisson=NU, depth=D0)
    assert s["phase_names"] == [] and s["reversal_times_s"] == []
    ph = curves["phase"].to_numpy()
    for name in ("indentation", "hold", "pull_off"):
        assert name in ph, name
    t_pull = curves.loc[curves["phase"] == "pull_off", "t_s"].min()
    assert abs(t_pull - 150.0) <= 5.0, "pull-off starts at the end of the hold"
    assert s["pull_off_force_N"] == pytest.approx(theory.jkr_pull_off_force(R, w), rel=0.03)
    assert s["indentation"]["A_end_over_hertz"] == pytest.approx(1.0, rel=0.02)


def test_fx_sawtooth_period_and_amplitude():
    """Stick-slip as a sawtooth in F_x at constant area: period and amplitude recovered within 5 %."""
    import pandas as pd

    from analysis.synthetic import force_log, protocol_phases

    proto = Protocol(indentation=60, hold=20, slide=900, ret=0, pull_off=0, rest=20)
    t = np.arange(0, proto.total, 1.0)
    ph = protocol_phases(t, proto)
    A = np.where(t >= 10, 150.0, 0.0)
    FN = np.where(t >= 10, 5.0, 0.0)
    log, _ = force_log(t, A, FN, ph, TAU0, stiction=0.0)
    period, amp = 45.0, 0.4
    saw = amp * (np.mod(t - 80.0, period) / period - 0.5)
    log["Fx_N"] = np.where(ph == "slide", log["Fx_N"] + np.where(log["Fx_N"] >= TAU0 * 150 * 0.999, saw, 0), 0)
    curves, s = compute_curves(log, pd.DataFrame({"t_s": t, "area_mm2": A}))
    ss = s["phases"][0]["stick_slip_Fx"]
    assert s["stick_slip"] == [True] and ss["detected"]
    assert ss["period_s"] == pytest.approx(period, rel=0.05)
    assert ss["amplitude"] == pytest.approx(amp, rel=0.05)


@pytest.mark.parametrize("unloading_s", [20.0, 150.0, 400.0])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_reversal_where_fx_leaves_its_plateau_in_noise(unloading_s, seed):
    """A force log at 1 Hz with 4 mN of Gaussian noise on a small contact (F_x about 0.3 N): the
    reversal is found within two samples of the truth however slowly F_x unloads (20 to 400 s
    from its plateau to zero; the former knee fit came out 3 s late at 150 s and 20-28 s late at
    400 s)."""
    import pandas as pd

    from analysis.synthetic import contact_history, force_log, protocol_phases

    proto = Protocol(indentation=200, hold=100, slide=3000, ret=3000, pull_off=200, rest=50)
    t = np.arange(0, proto.total, 1.0)
    d, A, FN = contact_history(t, proto, R=22.0, d0=0.2, E=0.324, nu=0.48)
    tau0 = 0.025
    log, truth = force_log(t, A, FN, protocol_phases(t, proto), tau0, stiction=0.3,
                           shear_rate=tau0 * A.max() / unloading_s, noise=0.004, seed=seed)  # fmt: skip
    curves, s = compute_curves(log, pd.DataFrame({"t_s": t, "area_mm2": A}))
    assert len(s["reversal_times_s"]) == 1
    assert abs(s["reversal_times_s"][0] - truth["reversal_times_s"][0]) <= 2.0


@pytest.mark.parametrize("way", [1.0, -1.0])
@pytest.mark.parametrize("seed", [0, 1])
def test_fx_stick_slip_either_way_in_noise(way, seed):
    """An F_x sawtooth of its own (not the sample model's), 1 Hz, in Gaussian noise of a fifth
    of its drop, on a contact of constant area: the classic one (slow rise, fast drop: way = 1)
    and the one an F_x = tau0 A shows when the area shrinks while it sticks and jumps at each
    slip (slow fall, fast rise: way = -1) are both found in F_x alone, with their shape, the
    period within 2 % and the drop within 15 %."""
    from analysis.synthetic import force_log, protocol_phases

    proto = Protocol(indentation=60, hold=20, slide=1500, ret=0, pull_off=0, rest=20)
    t = np.arange(0, proto.total, 1.0)
    ph = protocol_phases(t, proto)
    A = np.where(t >= 10, 150.0, 0.0)
    FN = np.where(t >= 10, 5.0, 0.0)
    log, _ = force_log(t, A, FN, ph, TAU0, stiction=0.0)
    period, drop = 130.0, 0.2
    saw = way * drop * (np.mod(t - 95.0, period) / period - 0.5)
    noise = np.random.default_rng(seed).normal(0.0, drop / 5, t.size)
    on = (ph == "slide") & (log["Fx_N"].to_numpy() >= TAU0 * 150 * 0.999)
    log["Fx_N"] = np.where(on, log["Fx_N"] + saw + noise, log["Fx_N"])
    _, s = compute_curves(log, pd.DataFrame({"t_s": t, "area_mm2": A}))
    ss = s["phases"][0]["stick_slip_Fx"]
    assert ss["detected"] and s["stick_slip"] == [True] and s["stick_slip_seen_in"] == [["Fx"]]
    assert ss["shape"] == ("slow rise, fast drop" if way > 0 else "slow fall, fast rise")
    assert ss["period_s"] == pytest.approx(period, rel=0.02)
    assert ss["amplitude"] == pytest.approx(drop, rel=0.15)
    assert s["stick_slip_period_s"] == [pytest.approx(period, rel=0.02)]


def test_the_bundled_samples_fx_sawtooth_is_stick_slip():
    """The sample experiment's F_x = tau0 A falls slowly while the area shrinks and jumps at each
    slip, every 400 s: the report used to say stick-slip from the area alone. F_x alone (its area
    log the truth, so that only the force log is tested) gives the period within 1 % and the drop
    within 20 % of tau0 times the area's jump, in both sliding phases; with the sample's speed
    the energy per cycle is the kinetic friction times the 0.4 mm slid per cycle."""
    from contactlab.samples import sample_dir

    d = sample_dir()
    truth = json.loads((d / "truth.json").read_text())
    area = pd.read_csv(d / "truth_area.csv")
    cal = json.loads((d / "calibration.json").read_text())
    v = cal["velocity_mm_per_s"]
    _, s = compute_curves(pd.read_csv(d / "forces.csv"), area[["t_s", "area_mm2"]], radius=22.0, modulus=0.324,
                          poisson=0.48, depth=0.2, velocity=v)  # fmt: skip
    P = truth["parameters"]
    for ph in s["phases"]:
        ss = ph["stick_slip_Fx"]
        assert ss["detected"], (ph["phase"], ss)
        assert ss["shape"] == "slow fall, fast rise"
        assert ss["period_s"] == pytest.approx(truth["stick_slip_period_s"], rel=0.01)
        jump = P["tau0"] * ph["A_mean_mm2"] * P["stick_slip_area"]
        assert ss["amplitude"] == pytest.approx(jump, rel=0.2)
        assert "Fx" in ph["stick_slip_seen_in"]
        assert ph["energy_per_cycle_N_mm"] == pytest.approx(ph["kinetic_friction_N"] * v * 400.0, rel=0.01)
    assert s["static_friction_N"][0] == pytest.approx(truth["stiction_peak_N"], rel=0.05)
