"""fem_indent.fit without the FE: the hereditary integral, the JKR reading on the half space, the
record's depth history and its refusals, and the least squares with its intervals (half-space
records of known truth)."""

from __future__ import annotations

import numpy as np
import pytest

from contactlab import theory
from contactlab.errors import InputError
from fem_indent.fit.adhesion import halfspace_curve, jkr_at, w_reading
from fem_indent.fit.driver import FitOptions, fit_model, window_of
from fem_indent.fit.halfspace import hertz_viscoelastic_force, prony_response
from fem_indent.fit.model import Setup
from fem_indent.fit.record import Protocol, Record, protocol_from_depth
from fem_indent.fit.response import halfspace_response
from fem_indent.fit.solve import Parameter, solve

R, NU = 22.0, 0.48


def test_prony_response_is_exact_on_a_ramp() -> None:
    """sigma(t) = E r t + C r tau (1 - exp(-t / tau)) for x = r t (exact for any sampling)."""
    t = np.concatenate(([0.0], np.geomspace(0.01, 50.0, 37)))
    E, C, tau, r = 2.0, 3.0, 4.0, 0.5
    got = prony_response(t, r * t, E, [C], [tau])
    want = E * r * t + C * r * tau * (1 - np.exp(-t / tau))
    assert np.allclose(got, want, rtol=1e-12, atol=1e-12), "the Prony update is exact for piecewise-linear x"


def test_prony_response_relaxes_a_held_step() -> None:
    """A ramp then a hold relaxes as C exp(-(t - t1) / tau) of what the ramp built."""
    t = np.linspace(0.0, 30.0, 301)
    x = np.minimum(t, 10.0)
    s = prony_response(t, x, 1.0, [2.0], [5.0])
    built = 2.0 * 5.0 * (1 - np.exp(-10.0 / 5.0))
    hold = t >= 10.0
    want = 10.0 + built * np.exp(-(t[hold] - 10.0) / 5.0)
    assert np.allclose(s[hold], want, rtol=1e-10)


def test_jkr_on_the_half_space_curve_is_jkr() -> None:
    """The Barber superposition on Hertz's curve reproduces JKR's d(a), F(a) to 0.5 % and the
    reading of its radii gives back w to 1 %."""
    E, w = 0.324, 2e-5
    Es = theory.reduced_modulus(E, NU)
    c = halfspace_curve(R, NU, 0.3)
    depth = np.array([0.05, 0.1, 0.2])
    F, a = jkr_at(c, E, w, depth)
    a_want = np.array([_jkr_radius(d, Es, w) for d in depth])
    assert np.allclose(a, a_want, rtol=5e-3), f"JKR radius {a} vs {a_want}"
    assert np.allclose(F, theory.jkr_force(a_want, R, Es, w), rtol=5e-3)
    back = w_reading(c, E, depth, a_want)
    assert np.allclose(back, w, rtol=1e-2), f"w read back {back}"


def _jkr_radius(d: float, Es: float, w: float) -> float:
    from scipy.optimize import brentq

    return brentq(lambda a: float(theory.jkr_depth(a, R, Es, w)) - d, 0.3 * np.sqrt(R * d), 3 * np.sqrt(R * d))


def test_protocol_from_a_depth_channel() -> None:
    t = np.arange(0.0, 400.0, 1.0)
    d = np.clip(0.001 * (t - 50.0), 0.0, 0.2)
    p = protocol_from_depth(t, d, hold=True, source="log.csv")
    assert p.t_contact_s == pytest.approx(50.0, abs=0.5)
    assert p.speed_mm_s == pytest.approx(0.001, rel=1e-3)
    assert p.depth_mm == pytest.approx(0.2, rel=1e-3)
    assert p.hold_s == pytest.approx(150.0, abs=2.0)


def test_a_depth_going_backwards_is_refused() -> None:
    t = np.arange(0.0, 300.0, 1.0)
    d = np.clip(0.001 * (t - 50.0), 0.0, 0.2)
    d[120:140] -= 0.02
    with pytest.raises(InputError, match="goes backwards at t = 120 s"):
        protocol_from_depth(t, d, hold=True, source="log.csv")


def test_a_record_without_depth_or_speed_is_refused() -> None:
    t = np.arange(0.0, 300.0, 1.0)
    rec = Record("log.csv", t, np.clip(t - 50, 0, None) ** 1.5, None, np.zeros(0), np.zeros(0))
    with pytest.raises(InputError, match="no depth channel .* --speed"):
        window_of(rec, FitOptions())


def _halfspace_record(E: float, C: list[float], tau: list[float], seed: int, noise: float = 0.01) -> Record:
    """A Lee-Radok record: contact at 20 s, 0.002 mm/s to 0.3 mm, held to 600 s, 1 Hz, noise a
    fraction of the largest force."""
    t = np.arange(0.0, 600.0, 1.0)
    d = np.clip(0.002 * (t - 20.0), 0.0, 0.3)
    F = hertz_viscoelastic_force(t, d, R, NU, E, C, tau)
    rng = np.random.default_rng(seed)
    F = F + noise * F.max() * rng.standard_normal(t.size)
    return Record("synthetic", t, F, d, np.zeros(0), np.zeros(0))


@pytest.mark.parametrize("seed", [1, 2])
def test_one_arm_on_the_half_space_is_recovered(seed: int) -> None:
    """Hertz + one Prony arm, 1 % noise: E within 2 %, C and tau within 5 %, inside their intervals."""
    truth = {"E": 0.3, "C1": 0.2, "tau1": 40.0}
    rec = _halfspace_record(0.3, [0.2], [40.0], seed)
    setup = Setup("sphere", R, 25.0, NU, 100.0)
    opts = FitOptions(arms=1)
    win = window_of(rec, opts)
    fit = fit_model(halfspace_response(setup, win.protocol.depth_mm), win, opts)
    v = fit.solution.values
    assert v["E"] == pytest.approx(truth["E"], rel=0.02)
    assert v["C1"] == pytest.approx(truth["C1"], rel=0.05)
    assert v["tau1"] == pytest.approx(truth["tau1"], rel=0.05)
    for k, x in truth.items():
        assert fit.solution.low95[k] < x < fit.solution.high95[k], f"{k} = {x} outside its interval"
    assert fit.solution.converged and not fit.solution.at_bound


def test_solve_reports_a_parameter_at_its_bound() -> None:
    """A decay the data cannot have (the truth is elastic) drives the arm to a bound."""
    params = [Parameter("a", "-", 1.0, 0.1, 10.0), Parameter("b", "-", 0.5, 0.1, 2.0)]
    x = np.linspace(0, 1, 50)
    got = solve(lambda v: v["a"] * x + v["b"] - (3.0 * x + 5.0), params)
    assert got.at_bound == ["b"], got.at_bound
    assert Protocol(0.0, 1.0, 1.0, 0.0).ramp_s == 1.0


def test_a_cylinder_is_fitted_on_the_finite_layer_alone() -> None:
    """Plane strain (N/mm): a record made by the FE itself is fitted back (E within 1 %), with no
    half-space fit and no adhesion."""
    from fem_indent.fit.driver import fit_record
    from fem_indent.fit.model import fe_config, run_fe

    setup = Setup("cylinder", 10.0, 10.0, 0.45, 40.0, refinement=0.5, ramp_steps=12, extrapolate=False)
    run = run_fe(fe_config(setup, {"E": 0.8}, Protocol(0.0, 0.01, 0.2, 10.0)))
    t = np.concatenate(([0.0, 1.0, 2.0], 3.0 + run.t_s[run.t_s > 0]))
    F = np.concatenate((np.zeros(3), run.force_N[run.t_s > 0]))
    d = np.concatenate((np.zeros(3), run.depth_mm[run.t_s > 0]))
    F = F + 0.005 * F.max() * np.random.default_rng(0).standard_normal(F.size)
    rep = fit_record(Record("cyl", t, F, d, np.array([10.0]), np.array([1.0])), setup, FitOptions(check=False))
    assert rep.half is None and "w" not in rep.finite.solution.values
    assert rep.finite.solution.values["E"] == pytest.approx(0.8, rel=0.01)


def test_the_loading_window_ends_at_the_ramp() -> None:
    rec = _halfspace_record(0.3, [], [], 1)
    loading, hold = window_of(rec, FitOptions(window="loading")), window_of(rec, FitOptions())
    assert loading.t_s[-1] == pytest.approx(170.0) and loading.protocol.hold_s == 0.0
    assert hold.t_s[-1] == 599.0 and hold.protocol.hold_s == pytest.approx(429.0)
    fit = fit_model(halfspace_response(Setup("sphere", R, 25.0, NU, 100.0), 0.3), loading, FitOptions(window="loading"))
    assert fit.solution.values["E"] == pytest.approx(0.3, rel=0.01)


def test_fit_png_keeps_the_figure_rules(tmp_path) -> None:
    """fit.png (force, residuals, radius panels) against contactlab.figures' rules, on a JKR record
    with frames fitted on a small mesh."""
    import matplotlib

    matplotlib.use("Agg")
    from contactlab import figures
    from fem_indent.fit.driver import fit_record
    from fem_indent.fit.outputs import plot

    Es, w = theory.reduced_modulus(0.3, NU), 2e-5
    t = np.arange(0.0, 300.0, 1.0)
    d = np.clip(0.002 * (t - 20.0), 0.0, 0.2)
    c = halfspace_curve(R, NU, 0.2)
    F, _ = jkr_at(c, 0.3, w, d)
    ft = np.array([80.0, 150.0, 250.0])
    fa = np.array([_jkr_radius(min(0.002 * (x - 20.0), 0.2), Es, w) for x in ft])
    rec = Record("jkr", t, F + 1e-3 * np.random.default_rng(0).standard_normal(t.size), d, ft, fa)
    setup = Setup("sphere", R, 25.0, NU, 100.0, refinement=0.5, ramp_steps=12)
    rep = fit_record(rec, setup, FitOptions(check=False))
    seen = {}
    with figures.observe(lambda fig, path: seen.setdefault("fit.png", fig)):
        plot(rep, tmp_path / "fit.png")
    assert figures.problems(seen["fit.png"], "fit.png") == []
    h = rep.half.solution
    assert h.low95["w"] < w < h.high95["w"], f"the half space reads JKR's own w: {h.values['w']:.3g}"


def test_an_arm_the_record_cannot_resolve_is_flagged() -> None:
    """An elastic record fitted with one arm: the arm ends at a bound or with an interval over a
    factor 10 (fit.json's undetermined, a warning on the command line)."""
    from fem_indent.fit.driver import undetermined

    rec = _halfspace_record(0.3, [], [], 4)
    opts = FitOptions(arms=1)
    win = window_of(rec, opts)
    fit = fit_model(halfspace_response(Setup("sphere", R, 25.0, NU, 100.0), 0.3), win, opts)
    assert fit.solution.at_bound or {"C1", "tau1"} & set(undetermined(fit)), fit.solution.values
