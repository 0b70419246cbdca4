"""The fit's forward model against independent references, on the lab's layer (R = 22 mm into
25 mm of nu = 0.48 rubber bonded to a rigid base) at a small mesh.

- The FE's own viscoelastic run (the Prony arm in the FE) against the bonded-layer Hertz force of
  Dimitriadis et al. (contactlab.theory) carried through Lee and Radok's hereditary integral:
  within 1 % over the ramp and the hold (0.25 % measured at refinement 1).
- The fit's forward model (one elastic FE run and the hereditary integral) against the FE's own
  viscoelastic run of the same material: within 0.2 % of the largest force, RMS (1e-4 measured).
"""

from __future__ import annotations

import numpy as np

from contactlab import theory
from fem_indent.fit.halfspace import hertz_curves, prony_response
from fem_indent.fit.model import Setup, fe_config, run_fe
from fem_indent.fit.record import Protocol
from fem_indent.fit.response import fe_response, predict

R, H, NU = 22.0, 25.0, 0.48
MATERIAL = {"E": 0.3, "C1": 0.3, "tau1": 10.0}
PROTOCOL = Protocol(0.0, 0.01, 0.3, 60.0)  # 30 s down to 0.3 mm, 60 s held


def _setup() -> Setup:
    return Setup("sphere", R, H, NU, 4 * H, refinement=1.0, ramp_steps=20, max_steps=60)


def test_fe_viscoelastic_run_follows_lee_radok_on_the_bonded_layer() -> None:
    run = run_fe(fe_config(_setup(), MATERIAL, PROTOCOL))
    F1, _ = hertz_curves(run.depth_mm, R, NU)
    F1 = F1 * theory.bonded_layer_hertz_factor(np.sqrt(R * run.depth_mm) / H, NU)
    ref = prony_response(run.t_s, F1, MATERIAL["E"], [MATERIAL["C1"]], [MATERIAL["tau1"]])
    on = run.depth_mm > 0.1
    dev = np.abs(run.force_N[on] / ref[on] - 1).max()
    assert dev < 0.01, f"FE vs bonded-layer Lee-Radok: {100 * dev:.2f} % (allowed 1 %)"
    top = run.force_N[np.argmin(np.abs(run.t_s - PROTOCOL.ramp_s))]
    assert run.force_N[-1] < 0.8 * top, "the arm relaxes over the hold (to 0.5 + 0.5 exp(-6) of it)"


def test_the_fits_forward_model_is_the_fes_own_viscoelastic_run() -> None:
    setup = _setup()
    unit = fe_response(setup, PROTOCOL.depth_mm, PROTOCOL.speed_mm_s)
    run = run_fe(fe_config(setup, MATERIAL, PROTOCOL))
    model, _ = predict(unit, MATERIAL, PROTOCOL, run.t_s, np.zeros(0))
    rel = np.sqrt(np.mean((model - run.force_N) ** 2)) / run.force_N.max()
    assert rel < 2e-3, f"correspondence vs the FE's viscoelastic run: {rel:.2e} of the largest force"
