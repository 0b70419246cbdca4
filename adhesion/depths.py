"""One slide at several indentations, compared as the experiment compares them (seed Fig. 2).

:func:`compare` runs a configuration at each depth d and returns one row per run (stationary
tau, A, glued area A_adh, Fx, FN, mu, stiction ratio, the stick-slip verdict and the row sawtooth of
:mod:`adhesion.observe`); :func:`plot_depths` draws Fx, A_adh, tau over time for every d and
Fx / <Fx> in the stationary window, where the sawtooth at small d and the flat slide at large d
are seen side by side.

``python -m adhesion.depths --depths 0,0.8,2.4 --out runs/depths`` writes ``depths.csv``,
``depths.png`` and each run's directory (``d0``, ``d0.8``, ...); ``--set key=value`` changes
the configuration of every run. The sweep over d with statistics lives in the sweep tooling;
this is the figure.
"""

from __future__ import annotations

import argparse
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import pandas as pd
from matplotlib.figure import Figure

from adhesion import run_slide, schema
from adhesion.observe import stationary_window
from adhesion.render import _save

ROW_KEYS = (
    "tau_stationary",
    "A_stationary",
    "A_adh_stationary",
    "Fx_stationary",
    "FN_stationary",
    "mu_stationary",
    "stiction_ratio",
    "stick_slip",
    "stick_slip_period",
    "row_sawtooth",
)


def compare(cfg: Any, depths: Iterable[float], out_dir: str | Path | None = None) -> tuple[pd.DataFrame, dict]:
    """Run ``cfg`` at each indentation d (a); returns (one row per d, {d: SlideResult}).

    With ``out_dir`` each run is saved into ``out_dir/d<d>`` as ``contactlab slide`` would.
    """
    rows, results = [], {}
    for d in depths:
        res = run_slide(cfg.replace({"protocol.indentation": float(d)}))
        results[float(d)] = res
        if out_dir is not None:
            res.save(Path(out_dir) / f"d{float(d):g}")
        rows.append({"d": float(d), **{k: res.summary.get(k) for k in ROW_KEYS}})
    return pd.DataFrame(rows), results


def plot_depths(results: dict, path: str | Path, window: float = 160.0) -> Path:
    """Fx, A_adh and tau over the slide for every d (the seed's Fig. 2 b, c, e) and Fx/<Fx> over
    the last ``window`` time units of the slide (1/gamma), offset by d for legibility."""
    fig = Figure(figsize=(10, 10))
    ax_fx, ax_a, ax_tau, ax_zoom = fig.subplots(4, 1)
    colors = [
        (0.85 - 0.7 * i / max(len(results) - 1, 1), 0.2, 0.15 + 0.7 * i / max(len(results) - 1, 1))
        for i in range(len(results))
    ]
    for (d, res), c in zip(sorted(results.items()), colors, strict=True):
        ts = res.timeseries
        s = ts[ts["phase"].isin(["hold", "slide"])]
        ax_fx.plot(s["t"], s["Fx"], lw=0.8, color=c, label=f"d = {d:g}")
        ax_a.plot(s["t"], s["A_adh"], lw=0.8, color=c, label=f"d = {d:g}")
        ax_tau.plot(s["t"], s["tau"], lw=0.8, color=c, label=f"d = {d:g}")
        w = stationary_window(ts)
        w = w[w["t"] >= w["t"].iloc[-1] - window]
        ax_zoom.plot(w["t"] - w["t"].iloc[0], w["Fx"] / w["Fx"].mean() + 0.5 * len(ax_zoom.lines), lw=0.8, color=c,
                     label=f"d = {d:g}")  # fmt: skip
    for ax in (ax_fx, ax_a, ax_tau, ax_zoom):
        ax.legend(loc="upper right", fontsize=8)
    ax_fx.set_ylabel("F_x [k1 a]")
    for ax in (ax_fx, ax_a):
        ax.set_xlabel("t [1/gamma]")
    ax_a.set_ylabel("A_adh (glued) [a^2]")
    ax_tau.set_ylabel("tau = F_x/A [k1/a]")
    ax_tau.set_xlabel("t [1/gamma] (hold, slide)")
    ax_zoom.set_ylabel("F_x/<F_x> [-], offset by 0.5 per d")
    ax_zoom.set_xlabel(f"t [1/gamma], the last {window:g} of the slide")
    ax_fx.set_title("the same slide at several indentations")
    fig.subplots_adjust(hspace=0.35)
    return _save(fig, Path(path))


def _parse_depths(text: str) -> Sequence[float]:
    return [float(x) for x in text.split(",") if x.strip()]


def main(argv: list[str] | None = None) -> None:  # pragma: no cover - a measurement, run by hand
    ap = argparse.ArgumentParser(prog="python -m adhesion.depths", description=__doc__.splitlines()[0])
    ap.add_argument("--depths", default="0,0.8,2.4", help="comma-separated indentations d [a]")
    ap.add_argument("--out", required=True, help="output directory")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="configuration change")
    args = ap.parse_args(argv)
    cfg = schema().load(overrides=args.set)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    table, results = compare(cfg, _parse_depths(args.depths), out)
    table.to_csv(out / "depths.csv", index=False)
    plot_depths(results, out / "depths.png")
    print(table.to_string(index=False))


if __name__ == "__main__":  # pragma: no cover
    main()
