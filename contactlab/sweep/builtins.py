"""The built-in sweeps: ``mu-vs-depth`` (the lattice seed's Fig. 8) and ``fe-studies`` (the FE
seed's four parametric studies), each a SPEC plus what it writes from the results.

- ``mu-vs-depth``: ``slide`` runs at 15 indentations d through the sign change of mu on the
  mirrored half of the default layer (no return, no pull-off). ``mu_vs_depth.png`` shows
  mu(t -> inf) = <Fx>/<FN> of the stationary slide against d with the seed's three regimes
  (weak: adhesive FN < 0 and mu < 0; intermediate: FN near 0, where mu passes through its
  instability; strong: mu nearly independent of d); ``summary.json`` holds ``d_c``, the depth
  where the stationary FN changes sign (linear interpolation between the bracketing depths),
  and the regimes' bounds.
- ``fe-studies``: the ``indent`` runs of the four studies of :mod:`fem_indent.study` (runs
  shared between studies, such as the base case, run once); ``study.csv`` and
  ``study_<name>.csv`` / ``study_<name>.png`` as ``contactlab study all`` writes them
  (:mod:`contactlab.sweep.studies`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from contactlab.rundir import save_figure, write_json
from contactlab.sweep.spec import SweepSpec, parse_spec
from fem_indent.config import default_config

#: the depths of mu-vs-depth (lattice units a): dense around the default's d_c (0.98)
MU_DEPTHS = (0.0, 0.2, 0.4, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.6, 2.0, 2.4, 3.2, 4.0)

#: |mu| above this multiple of the strong regime's |mu| marks the intermediate regime around d_c
INSTABILITY_FACTOR = 2.0


@dataclass(frozen=True)
class Builtin:
    """A named sweep: its spec (from the sweepable commands' schemas) and what it writes after the runs."""

    name: str
    help: str
    spec: Callable[[Mapping[str, Any]], SweepSpec]
    finish: Callable[[SweepSpec, Path], list[Path]]


def _mu_spec() -> dict[str, Any]:
    return {
        "command": "slide",
        "set": {
            "lattice.ny": 100,
            "lattice.symmetry": "y",
            "protocol.return": False,
            "protocol.pull_off": False,
            "run.figures": False,
        },
        "grid": {"protocol.indentation": list(MU_DEPTHS)},
        "collect": {
            "keys": [
                "mu_stationary", "FN_stationary", "Fx_stationary", "tau_stationary", "A_stationary",
                "A_adh_stationary", "stick_slip",
            ]
        },
    }  # fmt: skip


def sign_change(x: np.ndarray, y: np.ndarray) -> float:
    """The first x where y changes sign from negative to positive, by linear interpolation (NaN if none)."""
    for i in range(len(x) - 1):
        if y[i] < 0 <= y[i + 1]:
            return float(x[i] + (x[i + 1] - x[i]) * (-y[i]) / (y[i + 1] - y[i]))
    return math.nan


def mu_regimes(d: np.ndarray, mu: np.ndarray, fn: np.ndarray) -> dict[str, Any]:
    """d_c and the three regimes of the seed's Fig. 8 from the stationary mu and FN against d.

    strong: the deepest third of the depths sets |mu|_strong (median); intermediate: the depths
    next to d_c whose |mu| exceeds INSTABILITY_FACTOR |mu|_strong; weak: below them.
    """
    order = np.argsort(d)
    d, mu, fn = d[order], mu[order], fn[order]
    d_c = sign_change(d, fn)
    deep = np.abs(mu[-max(1, len(d) // 3) :])
    mu_strong = float(np.nanmedian(deep))
    wild = np.abs(mu) > INSTABILITY_FACTOR * mu_strong
    lo = hi = d_c
    if math.isfinite(d_c):
        below, above = d[d <= d_c], d[d > d_c]
        lo = float(below[-1]) if below.size else d_c
        hi = float(above[0]) if above.size else d_c
        for k in np.flatnonzero(d <= d_c)[::-1]:
            if not wild[k]:
                break
            lo = float(d[k])
        for k in np.flatnonzero(d > d_c):
            if not wild[k]:
                break
            hi = float(d[k])
    return {
        "d_c": d_c,
        "mu_strong": float(np.nanmedian(mu[-max(1, len(d) // 3) :])),
        "weak_below": lo,
        "strong_above": hi,
    }


def _finish_mu(spec: SweepSpec, out: Path) -> list[Path]:
    import pandas as pd
    from matplotlib.figure import Figure

    res = pd.read_csv(out / "results.csv")
    ok = res[res["status"] == "ok"].sort_values("protocol.indentation")
    d = ok["protocol.indentation"].to_numpy(float)
    mu = ok["mu_stationary"].to_numpy(float)
    fn = ok["FN_stationary"].to_numpy(float)
    reg = mu_regimes(d, mu, fn)
    fig = Figure(figsize=(6.5, 4.5), layout="constrained")
    ax = fig.subplots()
    span = (d.min(), d.max()) if d.size else (0.0, 1.0)
    if math.isfinite(reg["d_c"]):
        ax.axvspan(span[0], reg["weak_below"], color="tab:red", alpha=0.12, label="weak")
        ax.axvspan(reg["weak_below"], reg["strong_above"], color="tab:green", alpha=0.12, label="intermediate")
        ax.axvspan(reg["strong_above"], span[1], color="tab:blue", alpha=0.12, label="strong")
        ax.axvline(reg["d_c"], color="k", lw=0.8, ls="--", label="$d_c$: F_N = 0, the pole of mu")
        ax.annotate(f"$d_c$ = {reg['d_c']:.3g}", (reg["d_c"], 0.0), xytext=(5, 5), textcoords="offset points")
    below = fn < 0  # the two branches of mu = Fx/FN either side of its pole at d_c, drawn apart
    ax.plot(d[below], mu[below], "o-", color="k", label="mu, F_N < 0 (adhesive pull)")
    ax.plot(d[~below], mu[~below], "s-", color="0.35", label="mu, F_N > 0 (compressive)")
    ax.axhline(0.0, color="0.5", lw=0.6, gid="guide")
    lim = 6 * max(abs(reg["mu_strong"]), 1e-3)
    ax.set_ylim(-lim, lim)
    ax.set_xlabel("indentation d (a)")
    ax.set_ylabel(r"$\mu(t\to\infty) = \langle F_x\rangle / \langle F_N\rangle$ (-)")
    ax.set_title("mu against indentation (lattice seed, Fig. 8b)")
    ax.legend(loc="lower right", fontsize=8)
    png = save_figure(fig, out / "mu_vs_depth.png")
    summary = {**reg, "depths": d.tolist(), "mu": mu.tolist(), "FN": fn.tolist()}
    js = write_json(out / "summary.json", {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
                                           for k, v in summary.items()})  # fmt: skip
    return [png, js]


def _fe_studies_spec(schemas: Mapping[str, Any]) -> SweepSpec:
    # fem_indent's studies and pandas: 0.3 s to import, not wanted by `contactlab --help`
    from contactlab.sweep.studies import study_names, study_spec

    return study_spec(study_names("all"), None, default_config(), schemas)


def _finish_fe(spec: SweepSpec, out: Path) -> list[Path]:
    # fem_indent's studies and pandas: 0.3 s to import, not wanted by `contactlab --help`
    from contactlab.sweep.studies import study_names, write_study_outputs

    return write_study_outputs(spec, out, study_names("all"), default_config())


def _mu_depth_spec(schemas: Mapping[str, Any]) -> SweepSpec:
    return parse_spec(_mu_spec(), "--builtin mu-vs-depth", schemas)


BUILTINS: dict[str, Builtin] = {
    b.name: b
    for b in (
        Builtin(
            "mu-vs-depth",
            "mu(t -> inf) against the indentation, d_c and the seed's three regimes (lattice Fig. 8)",
            _mu_depth_spec,
            _finish_mu,
        ),
        Builtin("fe-studies", "the FE seed's four parametric studies (Figs. 5-23)", _fe_studies_spec, _finish_fe),
    )
}


def builtin_spec(name: str, schemas: Mapping[str, Any]) -> SweepSpec:
    """The SweepSpec of a built-in sweep."""
    return BUILTINS[name].spec(schemas)
