"""``contactlab slide``: one lattice sliding run, with checkpoints and ``--resume DIR``."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from contactlab import rates
from contactlab.commands import Command, Context


def _schema():
    from adhesion.config import schema

    return schema()


def _simulation():
    from adhesion.simulation import SLIDE

    return SLIDE


def _resumed_config(run_dir: Path):
    """The configuration saved in ``run_dir/checkpoint.npz``, checked before ``--out`` is touched."""
    from adhesion.simulation import SLIDE

    return SLIDE.resumed_config(run_dir)


def _continues(args: argparse.Namespace, config: Any) -> bool:
    """``--resume DIR --out DIR``: the run goes on in its own directory (--force keeps its files)."""
    return bool(args.resume) and Path(args.resume).resolve() == Path(args.out).resolve()


def _add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--resume",
        metavar="DIR",
        default=None,
        help="continue the run whose checkpoint.npz is in DIR with its saved configuration (CONFIG and "
        "--set are refused with it); give --out DIR --force to continue in place",
    )


def _run(ctx: Context) -> int:
    from adhesion.simulation import SLIDE

    resume = Path(ctx.args.resume) if ctx.args.resume else None
    work, key = slide_work(ctx.config)
    known = rates.measured(key)
    line = rates.estimate_line("slide", work, "node-steps", known or TYPICAL_RATE[key.split(":")[0]], known is not None)
    if line and resume is None:
        print(line, file=sys.stderr)
    res = SLIDE.run(ctx.config, ctx.run_dir, quiet=ctx.quiet, resume=resume)
    if work >= REMEMBER_ABOVE and res.raw.get("node_steps_per_s"):
        rates.remember(key, res.raw["node_steps_per_s"])
    if not ctx.quiet:
        print(_one_line(ctx.run_dir.path))
    return 0


#: node-steps per second of a sliding run where this machine has measured none (a 2-core machine,
#: docs/performance.md: the 200 x 200 layer with its ball and observation, the bench blocks)
TYPICAL_RATE = {"layer-componentwise": 4.0e7, "layer-central": 3.0e7, "block-componentwise": 1.5e8,
                "block-central": 6.0e7}  # fmt: skip
#: runs this large measure a rate worth keeping (node-steps; smaller ones are all overhead)
REMEMBER_ABOVE = 1.0e8


def slide_work(cfg: Any) -> tuple[float, str]:
    """A slide's size in node-steps (mobile nodes x steps) and the key its rate is kept under
    (geometry-springs:size class, a decade of nodes)."""
    from adhesion.config import protocol_time  # the schema's module: 0.1 s that --help does without

    lat = cfg.lattice
    nodes = lat.nx * lat.ny * (lat.nz if lat.geometry == "block" else 1)
    steps = protocol_time(cfg) / cfg.run.dt
    return float(nodes * steps), f"{lat.geometry}-{lat.springs}:1e{len(str(nodes)) - 1}"


def _one_line(out: Path) -> str:
    """The run's result in one line, from the summary.json its writer left (lattice units)."""
    import json

    s = json.loads((out / "summary.json").read_text())

    def num(key: str, fmt: str = ".3g") -> str:
        v = s.get(key)
        return "none" if v is None else format(v, fmt)

    slip = "stick-slip" if s.get("stick_slip") else "steady sliding"
    return (
        f"t = {num('t_end', '.6g')} (1/gamma): tau0 {num('tau_stationary')} k1/a, mu {num('mu_stationary')}, "
        f"stiction ratio {num('stiction_ratio')}, pull-off {num('pull_off_force')} k1 a, {slip}; "
        f"{num('node_steps_per_s', '.3g')} node-steps/s -> {out}"
    )


#: every key of a slide run's summary.json (docs/outputs.md; :func:`adhesion.observe.summary` and
#: the facts :func:`adhesion.slide_result` adds): what a sweep's ``[collect] keys`` may name
SUMMARY_KEYS = (
    "tau_stationary", "mu_stationary", "Fx_stationary", "FN_stationary", "A_stationary", "A_adh_stationary",
    "Fx_peak", "Fx_peak_t", "stiction_ratio", "A_max", "A_adh_max", "pull_off_force",
    "stick_slip_index", "stick_slip", "stick_slip_period", "stick_slip_coherence", "row_sawtooth",
    "glue_fluctuation", "corr_Fx_FN", "corr_Fx_A", "corr_Fx_A_adh", "corr_FN_A", "corr_FN_A_adh", "corr_A_A_adh",
    "steps", "node_steps_per_s", "complete", "wall_s", "compile_s", "mobile_nodes", "adhesion_energy_used",
    "adhesion_length_used", "interaction_cutoff", "glue_interval_used", "t_end",
    "slip_wave_velocity", "slip_wave_rearward_share", "slip_wave_propagating",
)  # fmt: skip

COMMANDS = [
    Command(
        name="slide",
        help="one lattice sliding run (adhesive ball on a Langevin mass-spring lattice)",
        run=_run,
        add_arguments=_add_arguments,
        schema=_schema,
        sweepable=True,
        figures=True,
        resumed_config=_resumed_config,
        continues=_continues,
        inputs=(("resume", "--resume"),),
        simulation=_simulation,
        summary_keys=SUMMARY_KEYS,
        description=(
            "Approach, hold, slide, return and pull-off of an adhesive rigid ball on a mass-spring lattice "
            "(lattice seed, section 2.2). Writes timeseries.csv, snapshots.npz, waves.npz, summary.json, figures, "
            "checkpoint.npz (every run.checkpoint_every steps and on SIGINT/SIGTERM) and, with run.movie, "
            "movie.mp4. --resume DIR continues a checkpointed run to the same series as an uninterrupted one."
        ),
    )
]
