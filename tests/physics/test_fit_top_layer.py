"""A top layer of its own (``--top-layer``): every residual an FE run, the Jacobian's columns FE
runs side by side. A record made by the FE (2 mm of E_layer = 1.5 MPa over 23 mm of E = 0.3 MPa,
nu = 0.48, bonded; 30 steps to 0.4 mm, then held) with 1 % force noise, fitted on another time
grid (20 steps): both moduli within 3 %, inside their 95 % intervals (measured: 0.1 % and 1.5 %;
the intervals +-3 % and +-9 %). The half space reads one modulus between the two."""

from __future__ import annotations

import numpy as np
import pytest

from fem_indent.fit.driver import FitOptions, fit_record
from fem_indent.fit.model import Setup, fe_config, run_fe
from fem_indent.fit.record import Protocol, Record

TRUTH = {"E": 0.3, "E_layer": 1.5}


def _record() -> Record:
    gen = Setup("sphere", 22.0, 25.0, 0.48, 100.0, top_layer_mm=2.0, refinement=1.0, ramp_steps=30, max_steps=60)
    run = run_fe(fe_config(gen, TRUTH, Protocol(0.0, 0.01, 0.4, 20.0)))
    on = run.t_s > 0
    t = np.concatenate((np.arange(0.0, 10.0, 1.0), 10.0 + run.t_s[on]))
    F = np.concatenate((np.zeros(10), run.force_N[on]))
    d = np.concatenate((np.zeros(10), run.depth_mm[on]))
    F = F + 0.01 * F.max() * np.random.default_rng(0).standard_normal(F.size)
    return Record("top layer", t, F, d, np.zeros(0), np.zeros(0))


@pytest.mark.slow
def test_the_top_layers_modulus_is_recovered() -> None:
    setup = Setup("sphere", 22.0, 25.0, 0.48, 100.0, top_layer_mm=2.0, refinement=1.0, ramp_steps=20)
    rep = fit_record(_record(), setup, FitOptions())
    s = rep.finite.solution
    assert s.converged and not s.at_bound, s.message
    for k, x in TRUTH.items():
        assert s.values[k] == pytest.approx(x, rel=0.03), f"{k}: {s.values[k]} vs {x}"
        assert s.low95[k] < x < s.high95[k], f"{k} = {x} outside [{s.low95[k]}, {s.high95[k]}]"
    assert TRUTH["E"] < rep.half.solution.values["E"] < TRUTH["E_layer"]
    assert rep.timings["fe_runs"] > 5, "every residual an FE run"
