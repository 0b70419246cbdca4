"""adhesion: a mass-spring Langevin lattice slid on by an adhesive rigid ball (lattice seed, section 2.2).

Public API::

    from adhesion import schema, default_config, run_slide, mu_infinity, demo
    cfg = default_config().replace({"protocol.indentation": 0.5})
    res = run_slide(cfg)                # SlideResult
    res.timeseries                      # DataFrame: t, phase, X, Y, Z, Fx, Fy, FN, A, A_adh, tau, mu, ...
    res.summary["mu_stationary"]        # = mu_infinity(res.timeseries)
    res.save("out/")                    # timeseries.csv, snapshots.npz, waves.npz, summary.json, figures
    res.probe["vx"]                     # (rows, nx) surface v_x on the central line y = (ny-1)/2

Lattice units a = k1 = m = 1, time 1/gamma; see :mod:`adhesion.config` for every key.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from adhesion.config import defaults as default_config
from adhesion.config import schema

__all__ = ["SlideResult", "default_config", "demo", "mu_infinity", "run_slide", "schema", "slide_result"]


@dataclass
class SlideResult:
    """The outcome of one run: configuration, time series, field snapshots, summary, final state.

    ``probe``: the line probe, one row per time-series row (:func:`adhesion.simulate.probe_arrays`):
    ``t`` (1/gamma), ``phase``, ``step``, ``x`` (a, rest x of the nodes), ``vx``, ``vz`` (rows, nx)
    surface velocities (a gamma) on the central line y = (ny - 1)/2; see :mod:`adhesion.waves`.
    """

    config: Any
    timeseries: Any
    snapshots: list[dict] = field(repr=False)
    summary: dict
    complete: bool = True
    raw: dict = field(default_factory=dict, repr=False)
    probe: dict = field(default_factory=dict, repr=False)

    def save(self, path: str | Path, figures: bool | None = None, movie: bool | None = None) -> list[Path]:
        """Write timeseries.csv, snapshots.npz, summary.json and the figures into ``path``.

        figures/movie default to run.figures/run.movie. Returns the PNG paths written.
        """
        from adhesion.commands import write_outputs

        return write_outputs(self, Path(path), figures=figures, movie=movie)


def run_slide(
    cfg: Any,
    out_dir: str | Path | None = None,
    resume: str | Path | None = None,
    quiet: bool = True,
    stop_after_steps: int | None = None,
) -> SlideResult:
    """Run one sliding simulation (``contactlab slide``) and return its :class:`SlideResult`.

    out_dir: checkpoints go there (checkpoint.npz); resume: a run directory to continue from
    (its saved configuration is used and ``cfg`` may be None); stop_after_steps: stop early, as
    an interruption would, after this many steps (the checkpoint lets a later call resume).
    Raises contactlab.RunFailure on a non-finite state (series and last good state kept).
    """
    from adhesion import simulate

    out = simulate.run(
        cfg,
        out_dir=Path(out_dir) if out_dir else None,
        resume=Path(resume) if resume else None,
        quiet=quiet,
        stop_after_steps=stop_after_steps,
    )
    return slide_result(out)


def slide_result(out: dict[str, Any]) -> SlideResult:
    """The :class:`SlideResult` of a finished :func:`adhesion.simulate.run`: the time series as a
    DataFrame and the summary (mu, stick-slip, slip waves, ...). ``out`` without its ``model`` and
    ``state`` (which only go into ``raw``) is enough: what ``contactlab slide`` hands to the child
    that writes a run's files."""
    from adhesion import observe

    ts = observe.timeseries_frame(out["rows"])
    extra = {
        "complete": out["complete"],
        "wall_s": out["wall_s"],
        "compile_s": out["compile_s"],
        **out["facts"],
        "t_end": float(ts["t"].iloc[-1]) if len(ts) else 0.0,
    }
    extra.update(_slip_wave_summary(out["probe"], ts))
    summ = observe.summary(ts, out["steps"], out["node_steps_per_s"], extra)
    return SlideResult(out["config"], ts, out["snapshots"], summ, out["complete"], out, out["probe"])


def _slip_wave_summary(probe: dict, ts: Any) -> dict[str, Any]:
    """summary.json's ``slip_wave_velocity`` (a gamma, ball frame), ``slip_wave_rearward_share``
    and ``slip_wave_propagating`` of the slide (:func:`adhesion.waves.contact_waves`); None where
    there is no slide or the probe does not resolve coherent pulses (``run.sample_every`` at most
    4 with the defaults)."""
    from adhesion.waves import contact_waves

    out: dict[str, Any] = {"slip_wave_velocity": None, "slip_wave_rearward_share": None, "slip_wave_propagating": None}
    try:
        a = contact_waves(probe, ts)
    except ValueError:
        return out
    except Exception as exc:  # an analysis must not lose a finished run
        from contactlab.progress import log

        log.warning("slip-wave analysis skipped: %s: %s", type(exc).__name__, exc)
        return out
    if a["resolved"] and a["coherent"]:
        out.update(
            slip_wave_velocity=a["velocity"],
            slip_wave_rearward_share=a["rearward_share"],
            slip_wave_propagating=a["propagating"],
        )
    return out


def mu_infinity(result_or_timeseries: Any, fraction: float = 0.5) -> float:
    """mu(t -> infinity) of one run: <Fx>/<FN> over the last ``fraction`` of the slide phase."""
    from adhesion.observe import mu_infinity as _mu

    ts = getattr(result_or_timeseries, "timeseries", result_or_timeseries)
    return _mu(ts, fraction=fraction)


def demo_config() -> Any:
    """The demo's short run: the default layer, smaller and shorter, a ball of half the default
    radius on 70 x 56 nodes sliding 12 a. It keeps the seed's phenomena: the shear stress tau of
    the stationary slide is the default ball's within a few per cent (tau0 is a property of the
    interface, not of the load or the contact's size) and mu = Fx/FN is positive."""
    return default_config().replace(
        {
            "lattice.nx": 70,
            "lattice.ny": 56,
            "ball.radius": 40.0,
            "protocol.slide_distance": 12.0,
            "protocol.hold_time": 5.0,
            "run.snapshot_every": 1000,
            "protocol.pull_off_height": 4.0,
        }
    )


def demo(out_dir: str | Path, quiet: bool = True) -> list[Path]:
    """A short representative sliding run into ``out_dir``; returns the PNG figures written."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    cfg = demo_config()
    from contactlab.rundir import write_text

    write_text(out / "config.toml", cfg.to_toml())
    res = run_slide(cfg, quiet=quiet)
    return res.save(out, figures=True, movie=False)
