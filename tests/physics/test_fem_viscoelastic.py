"""Viscoelastic indentation against the correspondence principle and its elastic limits.

References (docs/fem_indent.md, contactlab.theory.sls_creep_ratio): homogeneous Wiechert substrate,
frictionless flat punch under constant load: tractions constant in time, penetration creeping as
delta(t)/delta(0) = 1 + (C1/C_inf)(1 - exp(-t/tau_c)), tau_c = tau (1 + C1/C_inf);
delta(60)/delta(0) = 1.2814 for the seed's values. With a layer: t = 0+ is the elastic solution with
substrate modulus C_inf + C1, t -> infinity the elastic solution with C_inf.
"""

from __future__ import annotations

import numpy as np

from contactlab.theory import sls_creep_ratio
from fem_indent import default_config, run_indent

C_INF, C1, TAU = 1876.0, 528.0, 5.278


def profile(res, t):
    s = res.surface
    s = s[np.isclose(s["time_s"], t)]
    return s["x_mm"].to_numpy(), s["sigma_n_MPa"].to_numpy()


def test_creep_of_a_homogeneous_substrate_follows_the_correspondence_principle():
    times = [0.0, 5.0, 10.0, 20.0, 60.0]
    cfg = default_config().replace({"contact.mu": 0.0, "geometry.layer_thickness": 0.0, "time.output_times": times})
    res = run_indent(cfg)
    d = res.summary_table["depth_mm"].to_numpy()
    ratio = d / d[0]
    assert abs(ratio[-1] / 1.2814 - 1.0) < 2e-3, f"delta(60)/delta(0) = {ratio[-1]:.6f}, expected 1.2814"
    ref = sls_creep_ratio(np.array(times), C_INF, C1, TAU)
    err = np.abs(ratio / ref - 1.0).max()
    assert err < 2e-3, f"creep curve off by {err:.2e} (relative)"
    x0, p0 = profile(res, 0.0)
    x1, p1 = profile(res, 60.0)
    inside = x0 <= 200.0
    change = np.abs(p1[inside] / p0[inside] - 1.0).max()
    assert change < 5e-3, f"pressure changed by {change:.2e} between t = 0 and 60 s"


def _elastic_twin(cfg, modulus):
    return cfg.replace({"substrate.C_inf": modulus, "substrate.prony": [], "time.end": 0.0, "time.output_times": [0.0]})


def _compare(a, ta, b, tb, what):
    da = a.summary_table.set_index("time_s")["depth_mm"]
    db = b.summary_table.set_index("time_s")["depth_mm"]
    derr = abs(da.loc[ta] / db.loc[tb] - 1.0)
    assert derr < 5e-3, f"{what}: depth {da.loc[ta]:.6f} vs elastic {db.loc[tb]:.6f} ({derr:.2e})"
    xa, pa = profile(a, ta)
    xb, pb = profile(b, tb)
    m = xa <= 0.9 * 200.0
    perr = np.abs(pa[m] / pb[m] - 1.0).max()
    assert perr < 5e-3, f"{what}: pressure on |x| <= 0.9a differs by {perr:.2e}"
    return derr, perr


def test_layered_limits_equal_the_elastic_solutions():
    """t = 0: elastic with C_inf + C1; t = 150 s >> tau_c: elastic with C_inf (both frictionless and with friction)."""
    for mu in (0.0, 0.3):
        cfg = default_config().replace(
            {"contact.mu": mu, "time.end": 150.0, "time.dt": 1.0, "time.output_times": [0.0, 150.0]}
        )
        visco = run_indent(cfg)
        inst = run_indent(_elastic_twin(cfg, C_INF + C1))
        long = run_indent(_elastic_twin(cfg, C_INF))
        _compare(visco, 0.0, inst, 0.0, f"mu={mu} t=0 vs C_inf+C1")
        _compare(visco, 150.0, long, 0.0, f"mu={mu} t=150 s vs C_inf")
