"""adhesion.observe.fluctuation_correlations against series of known correlation and lag."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from adhesion.observe import fluctuation_correlations


def _frame(**cols: np.ndarray) -> pd.DataFrame:
    n = next(iter(cols.values())).size
    return pd.DataFrame({"t": np.arange(n, dtype=float), "phase": "slide", **cols})


def test_finds_the_coefficient_and_the_lag_of_a_delayed_copy():
    """Y(t) = -X(t - 3) + noise: the largest |cross-correlation| at lag +3 (Y follows X), negative;
    a trend on both does not count; the same-time coefficient of white noise is near 0."""
    rng = np.random.default_rng(1)
    n = 4000
    x = rng.normal(size=n + 3)
    y = -x[:-3] + 0.5 * rng.normal(size=n)
    t = np.arange(n)
    ts = _frame(Fx=x[3:] + 0.01 * t, FN=y + 0.02 * t, A=rng.normal(size=n), A_adh=np.ones(n))
    ts = pd.concat([ts.assign(phase="hold"), ts])  # only the slide counts
    c = fluctuation_correlations(ts, fraction=1.0)
    assert c["Fx~FN"]["lag"] == 3.0
    assert c["Fx~FN"]["r_lag"] == pytest.approx(-1 / math.sqrt(1.25), abs=0.03)
    assert abs(c["Fx~FN"]["r"]) < 0.05
    assert abs(c["Fx~A"]["r"]) < 0.05
    assert math.isnan(c["Fx~A_adh"]["r"])  # a constant series has no fluctuation
    assert set(c) == {"Fx~FN", "Fx~A", "Fx~A_adh", "FN~A", "FN~A_adh", "A~A_adh"}


def test_too_short_a_window_gives_nan():
    c = fluctuation_correlations(_frame(Fx=np.arange(10.0), FN=np.ones(10), A=np.ones(10), A_adh=np.ones(10)))
    assert all(math.isnan(v["r"]) for v in c.values())
