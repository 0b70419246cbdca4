"""Time grid, load histories and the run bookkeeping of the solver."""

from __future__ import annotations

import numpy as np

from fem_indent import default_config, run_indent
from fem_indent.solver import load_at, penetration_at, penetration_breaks, time_grid


def test_time_grid_hits_output_times_and_end():
    g = time_grid(10.0, 0.7, (0.0, 3.0, 10.0))
    assert g[0] == 0.0 and g[-1] == 10.0 and 3.0 in g
    assert np.all(np.diff(g) > 0) and np.diff(g).max() <= 0.7 + 1e-12
    assert np.array_equal(time_grid(2.0, 0.5, (0.0, 2.0)), [0.0, 0.5, 1.0, 1.5, 2.0])


def test_ramp_history_and_uneven_output_times():
    cfg = default_config().replace(
        {
            "load.history": "ramp",
            "load.ramp_time": 4.0,
            "time.end": 6.0,
            "time.dt": 1.0,
            "time.output_times": [0.0, 2.5, 6.0],
        }
    )
    assert load_at(cfg, 2.0, 100.0) == 50.0 and load_at(cfg, 5.0, 100.0) == 100.0
    res = run_indent(cfg)
    s = res.summary_table
    assert list(s["time_s"]) == [0.0, 2.5, 6.0]
    assert list(s["load"]) == [0.0, 10500.0 * 2.5 / 4.0, 10500.0]
    assert np.allclose(s["contact_force"], s["load"], rtol=1e-10, atol=1e-9)
    assert s["depth_mm"].iloc[0] == 0.0 and s["depth_mm"].iloc[2] > s["depth_mm"].iloc[1] > 0.0
    assert len(res.model._factors) == 2  # dt = 1 s and the 0.5 s steps around t = 2.5 s


def test_step_size_converges():
    """The exact recursion leaves only the piecewise-linear strain error: halving dt changes little."""
    base = default_config().replace({"time.end": 20.0, "time.output_times": [20.0]})
    d = [run_indent(base.replace({"time.dt": dt})).summary_table["depth_mm"].iloc[0] for dt in (2.0, 1.0, 0.5)]
    assert abs(d[2] - d[1]) < 0.5 * abs(d[1] - d[0])
    assert abs(d[2] / d[1] - 1.0) < 1e-3


def test_penetration_histories_and_their_rows():
    """Penetration control: the prescribed depth at each step end, the turning points on the
    grid, one history row per step end, and the summary's load the reaction of the history."""
    base = default_config().replace(
        {
            "load.control": "penetration",
            "load.penetration": 2.0,
            "load.penetration_rate": 0.5,
            "contact.mu": 0.0,
            "substrate.prony": [],
            "time.end": 7.0,
            "time.dt": 0.75,
            "time.output_times": [0.0, 4.0, 7.0],
        }
    )
    cfg = base.replace({"load.penetration_history": "ramp-unload", "load.penetration_final": -0.5})
    assert penetration_breaks(cfg) == (4.0, 9.0)
    assert [penetration_at(cfg, t) for t in (0.0, 2.0, 4.0, 6.0, 10.0)] == [0.0, 1.0, 2.0, 1.0, -0.5]
    ramp = base.replace({"load.penetration_history": "ramp"})
    assert penetration_at(ramp, 2.0) == 1.0 and penetration_at(ramp, 6.0) == 2.0
    assert penetration_at(base.replace({"load.penetration_history": "step"}), 0.0) == 2.0
    res = run_indent(cfg)
    h = res.history
    assert list(h.columns) == ["time_s", "depth_mm", "load", "contact_width_mm"]
    assert 4.0 in set(h["time_s"]) and len(h) == res.steps + 1
    assert np.allclose(h["depth_mm"], [penetration_at(cfg, t) for t in h["time_s"]], rtol=0, atol=1e-12)
    assert h["load"].iloc[0] == 0.0 and h["load"].max() == h.loc[h["time_s"] == 4.0, "load"].iloc[0]
    s = res.summary_table
    assert list(s["time_s"]) == [0.0, 4.0, 7.0]
    assert np.array_equal(s["load"], h.set_index("time_s").loc[[0.0, 4.0, 7.0], "load"])
    assert np.array_equal(s["load"], s["contact_force"])
