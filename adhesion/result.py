"""One slide run's outcome (:class:`SlideResult`): the Result of the run protocol
(:mod:`contactlab.protocol`) for the lattice."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

from contactlab.rundir import RunDir


@dataclass
class SlideResult:
    """The outcome of one run, built from what :func:`adhesion.simulate.run` returns (``raw``).

    config: the configuration; timeseries: one row per sample (DataFrame, docs/outputs.md);
    summary: summary.json's flat dict (mu, tau, stick-slip, slip waves, the run's facts);
    snapshots: the field snapshots; ``probe``: the line probe, one row per time-series row
    (:func:`adhesion.checkpoint.probe_arrays`): ``t`` (1/gamma), ``phase``, ``step``, ``x`` (a, rest x
    of the nodes), ``vx``, ``vz`` (rows, nx) surface velocities (a gamma) on the central line
    y = (ny - 1)/2; see :mod:`adhesion.waves`. The time series and the summary are computed on
    first use: ``contactlab slide`` writes them in a child process and never needs them here.
    """

    config: Any
    raw: dict = field(repr=False)

    @property
    def snapshots(self) -> list[dict]:
        return self.raw["snapshots"]

    @property
    def probe(self) -> dict:
        return self.raw["probe"]

    @property
    def complete(self) -> bool:
        return bool(self.raw["complete"])

    @cached_property
    def timeseries(self) -> Any:
        # numba kernels: 1 s to import, not wanted by `import adhesion`
        from adhesion import observe

        return observe.timeseries_frame(self.raw["rows"])

    @cached_property
    def summary(self) -> dict[str, Any]:
        # numba kernels: 1 s to import, not wanted by `import adhesion`
        from adhesion import observe

        out, ts = self.raw, self.timeseries
        extra = {
            "complete": out["complete"],
            "wall_s": out["wall_s"],
            "compile_s": out["compile_s"],
            **out["facts"],
            "t_end": float(ts["t"].iloc[-1]) if len(ts) else 0.0,
        }
        extra.update(_slip_wave_summary(out["probe"], ts))
        return observe.summary(ts, out["steps"], out["node_steps_per_s"], extra)

    @property
    def tables(self) -> dict[str, Any]:
        """timeseries.csv's table, by name."""
        return {"timeseries": self.timeseries}

    def save(
        self, rundir: str | Path | RunDir, figures: bool | None = None, movie: bool | None = None, force: bool = False
    ) -> list[Path]:
        """Write the run directory as ``contactlab slide`` does: config.toml and run.json (into a
        new or empty directory, or with ``force`` over an earlier run's own files), then
        timeseries.csv, snapshots.npz, waves.npz, summary.json and the figures.

        figures/movie default to run.figures/run.movie. Returns the PNG paths written.
        """
        # adhesion.outputs: 2 ms, the run session with tqdm: 0.1 s to import, not wanted by `import adhesion`
        from adhesion.outputs import write_outputs
        from contactlab.session import RunSession

        if isinstance(rundir, RunDir):
            return write_outputs(self, rundir.path, figures=figures, movie=movie)
        with RunSession("slide", rundir, config=self.config, argv=["slide", "(saved from Python)"], force=force) as rd:
            with rd.stage("outputs"):
                return write_outputs(self, rd.path, figures=figures, movie=movie)


def slide_result(out: dict[str, Any]) -> SlideResult:
    """The :class:`SlideResult` of a finished :func:`adhesion.simulate.run`. ``out`` without its
    ``model`` and ``state`` (which only go into ``raw``) is enough: what ``contactlab slide`` hands
    to the child that writes a run's files."""
    return SlideResult(out["config"], out)


def _slip_wave_summary(probe: dict, ts: Any) -> dict[str, Any]:
    """summary.json's ``slip_wave_velocity`` (a gamma, ball frame), ``slip_wave_rearward_share``
    and ``slip_wave_propagating`` of the slide (:func:`adhesion.waves.contact_waves`); None where
    there is no slide or the probe does not resolve coherent pulses (``run.sample_every`` at most
    4 with the defaults)."""
    # numba kernels: 1 s to import, not wanted by `import adhesion`
    from adhesion.waves import contact_waves

    out: dict[str, Any] = {"slip_wave_velocity": None, "slip_wave_rearward_share": None, "slip_wave_propagating": None}
    try:
        a = contact_waves(probe, ts)
    except ValueError:
        return out
    except Exception as exc:  # an analysis must not lose a finished run
        # tqdm: 0.1 s to import, not wanted by `import adhesion`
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
    # numba kernels: 1 s to import, not wanted by `import adhesion`
    from adhesion.observe import mu_infinity as _mu

    ts = getattr(result_or_timeseries, "timeseries", result_or_timeseries)
    return _mu(ts, fraction=fraction)
