"""The seed's reported trends (Figs. 5, 7, 9, 11-23) on three values of each parameter.

Reference: El-Shafei's section V (text and figures). Runs are short (t = 0..10 s, dt = 1 s) so
the test stays fast; the direction of every trend is checked at t = 0 and t = 10 s, and creep must
raise every maximum of a layered case in time.
"""

from __future__ import annotations

import numpy as np
import pytest

from fem_indent import default_config, run_indent

Q = ("sigma_n_max_MPa", "u_n_max_mm", "sigma_t_max_MPa", "u_t_max_mm")
BASE = {"time.end": 10.0, "time.dt": 1.0, "time.output_times": [0.0, 10.0]}


def maxima(changes):
    cfg = default_config().replace({**BASE, **changes})
    return run_indent(cfg).summary_table.set_index("time_s")[list(Q)]


def direction(rows, q, t):
    v = np.array([r.loc[t, q] for r in rows])
    d = np.diff(v)
    return "up" if np.all(d > 0) else ("down" if np.all(d < 0) else "mixed")


CS = 1876.0 + 528.0
CASES = {
    # study: (changes per value, expected directions for sigma_n, u_n, sigma_t, u_t; None = not checked)
    "layer-thickness": (
        [{"geometry.layer_thickness": v * 500.0} for v in (0.0, 0.02, 0.04)],
        ("up", "down", "up", "down"),
    ),
    "layer-stiffness": ([{"layer.E": v * CS} for v in (1.0, 3.0, 10.0)], ("up", "down", None, "down")),
    "micro-slip": ([{"contact.eps": v} for v in (0.5, 1.25, 2.0)], ("up", None, "down", "up")),
    "friction": ([{"contact.mu": v} for v in (0.1, 0.4, 0.8)], ("down", "down", "up", "down")),
}


@pytest.mark.parametrize("study", list(CASES))
def test_seed_trends(study):
    changes, expected = CASES[study]
    rows = [maxima(c) for c in changes]
    for q, want in zip(Q, expected, strict=True):
        if want is None:
            continue
        for t in (0.0, 10.0):
            got = direction(rows, q, t)
            assert got == want, f"{study}: {q} at t = {t:g} s {got}, the seed reports {want}"
    for r, c in zip(rows, changes, strict=True):
        if c.get("geometry.layer_thickness", 10.0) > 0:
            grow = r.loc[10.0] > r.loc[0.0]
            assert grow.all(), f"{study} {c}: creep must raise every maximum in time ({grow.to_dict()})"
    if study == "micro-slip":  # Fig. 17: eps > 1 mm does not influence the depth
        u = [r.loc[10.0, "u_n_max_mm"] for r in rows[1:]]
        assert abs(u[1] / u[0] - 1.0) < 1e-3
