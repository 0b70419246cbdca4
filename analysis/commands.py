"""The ``contactlab frames`` and ``contactlab curves`` subcommands (thin layers over the API)."""

from __future__ import annotations

import argparse
import logging
import math
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from contactlab.commands import Command, Context
from contactlab.errors import InputError, RunFailure

log = logging.getLogger("contactlab")


def _window(text: str) -> tuple[float, float]:
    try:
        a, b = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"--zoom {text!r}: must be T0,T1 in seconds") from None
    return a, b


# ------------------------------------------------------------------------------------- frames
def _frames_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("source", metavar="SOURCE", help="video file (AVI, MP4, ...), folder of images, or a quoted glob")
    p.add_argument("--px-per-mm", type=float, default=None, help="calibration, pixels per mm (mm columns need it)")
    p.add_argument(
        "--reference",
        default=None,
        metavar="IMG",
        help="frame without contact; default: the median of the frames before the first contact",
    )
    p.add_argument("--reference-frames", type=int, default=8, help="at most this many pre-contact frames (default 8)")
    p.add_argument(
        "--polarity",
        choices=("auto", "bright", "dark"),
        default="auto",
        help="contact brighter or darker than the background (default: detected)",
    )
    p.add_argument(
        "--interval",
        type=float,
        default=None,
        metavar="SECONDS",
        help="time between frames; with numbered files t = interval x number",
    )
    p.add_argument("--t0", type=float, default=0.0, metavar="SECONDS", help="time added to every frame (default 0)")
    p.add_argument(
        "--time-from",
        choices=("auto", "interval", "name", "video", "clock", "index"),
        default="auto",
        help="frame times: interval, the number in the file name (s), the video clock, the force "
        "log clock (--clock), or the index; auto picks the first available in that order",
    )
    p.add_argument(
        "--clock",
        default=None,
        metavar="FORCES.csv",
        help="a log with columns frame, t_s giving each frame number's time",
    )
    p.add_argument("--roi", default=None, metavar="X,Y,W,H", help="only look for contact inside this box (pixels)")
    p.add_argument(
        "--base-frame",
        type=int,
        default=None,
        metavar="N",
        help="map changes against frame N instead of the previous frame",
    )
    p.add_argument(
        "--direction",
        choices=("+x", "-x", "+y", "-y"),
        default="+x",
        help="sliding direction in the image, for the leading/trailing edges (default +x)",
    )
    p.add_argument(
        "--changes-every",
        type=int,
        default=10,
        metavar="N",
        help="write a change overlay PNG every N frames into changes/ (0 = none; default 10)",
    )
    p.add_argument(
        "--min-area",
        type=int,
        default=30,
        metavar="PX",
        help="smallest contact patch and largest hole filled, px (default 30)",
    )
    p.add_argument(
        "--k-sigma",
        type=float,
        default=6.0,
        help="contact candidates beyond k noise sigmas of the denoised ratio (default 6)",
    )
    p.add_argument(
        "--light",
        choices=("plane", "gain", "none"),
        default="plane",
        help="correct each frame's light against the reference: brightness and tilt (plane, default), "
        "brightness only (gain), or not at all (none)",
    )
    p.add_argument(
        "--min-cnr",
        type=float,
        default=1.0,
        help="flag frames whose per-pixel contrast-to-noise ratio is below this (quality low_cnr; default 1)",
    )
    p.add_argument(
        "--min-contrast",
        type=float,
        default=0.04,
        help="smallest relative intensity change counted as contact (default 0.04)",
    )
    p.add_argument("--open-px", type=int, default=0, help="radius of a morphological opening, px (default 0)")
    p.add_argument(
        "--speck-px",
        type=int,
        default=None,
        help="largest speck of dust, px: a spot up to this size beside a larger contact, or where no contact "
        "was in the frame before, is dust (default 400, or 4 x --min-area if larger)",
    )
    p.add_argument("--time-unit", choices=("s", "min"), default="s", help="time axis of the figure")  # fmt: skip


#: the command-line flag of each FrameOptions field (errors of the library name the field)
FRAME_OPTION_FLAGS = {
    "px_per_mm": "--px-per-mm", "reference": "--reference", "polarity": "--polarity", "interval": "--interval",
    "t0": "--t0", "time_from": "--time-from", "clock": "--clock", "roi": "--roi", "base_frame": "--base-frame",
    "direction": "--direction", "reference_frames": "--reference-frames", "changes_every": "--changes-every",
    "min_area_px": "--min-area", "k_sigma": "--k-sigma", "min_contrast": "--min-contrast", "open_px": "--open-px",
    "light": "--light", "min_cnr": "--min-cnr", "speck_px": "--speck-px",
}  # fmt: skip


def frame_options(a: argparse.Namespace) -> Any:
    """The :class:`~analysis.frames.FrameOptions` of the ``frames`` flags; a bad value raises
    InputError naming its flag."""
    from analysis.frames import FrameOptions, OptionError

    with flag_errors(OptionError):
        return FrameOptions(
            px_per_mm=a.px_per_mm, reference=a.reference, polarity=a.polarity, interval=a.interval, t0=a.t0,
            time_from=a.time_from, clock=a.clock, roi=a.roi, base_frame=a.base_frame, direction=a.direction,
            reference_frames=a.reference_frames, changes_every=a.changes_every, min_area_px=a.min_area,
            k_sigma=a.k_sigma, min_contrast=a.min_contrast, open_px=a.open_px, light=a.light, min_cnr=a.min_cnr,
            speck_px=a.speck_px,
        )  # fmt: skip


@contextmanager
def flag_errors(option_error: type) -> Iterator[None]:
    """Re-raise a library OptionError as an InputError that names the command-line flag."""
    try:
        yield
    except option_error as exc:
        flag = FRAME_OPTION_FLAGS.get(exc.option, exc.option)
        raise InputError(f"{flag} {exc.value}: {exc.why}") from exc


def _prepare_frames(a: argparse.Namespace, config: Any = None) -> Any:
    """Check the frames options against the source before the run directory is touched (numbers
    finite and in range, --roi inside the frame, --base-frame inside the frames, --time-from name
    on numbered names, --reference and --clock readable); returns the FrameOptions."""
    from analysis.frames import OptionError, check_options

    opts = frame_options(a)
    with flag_errors(OptionError):
        check_options(a.source, opts)
    return opts


def _run_frames(ctx: Context) -> int:
    from analysis.figures import area_figure
    from analysis.frames import FramesInterrupted, FramesWriteFailed, OptionError, analyse_frames
    from contactlab.errors import Interrupted

    a = ctx.args
    rd = ctx.run_dir
    opts = ctx.prepared if ctx.prepared is not None else frame_options(a)
    try:
        with rd.stage("frames"), flag_errors(OptionError):
            res = analyse_frames(a.source, opts, changes_dir=rd.path / "changes", progress=not ctx.quiet,
                                 log_file=rd.path / "log.txt")  # fmt: skip
    except FramesWriteFailed as exc:
        exc.result.save(rd.path)
        rd.record(frames=len(exc.result.table), stopped_at_frame=exc.result.summary["stopped_at_frame"])
        raise RunFailure(f"{exc}; area.csv and summary.json hold the frames measured before it") from None
    except FramesInterrupted as exc:
        res = exc.result
        res.save(rd.path)
        s = res.summary
        rd.record(frames=s["frames"], frames_bad=s["frames_bad"], stopped_at_frame=s["stopped_at_frame"])
        raise Interrupted(
            exc.signum, f"{exc}; area.csv and summary.json hold them (rerun with --force to measure every frame)"
        ) from None
    res.save(rd.path)
    s = res.summary
    rd.record(
        frames=s["frames"], frames_bad=s["frames_bad"], incomplete=s["incomplete"], frames_warnings=len(s["warnings"])
    )
    for w in s["warnings"]:
        log.warning("frames: %s: %s", a.source, w)
    if s["frames_ok"] == 0:
        raise RunFailure(f"frames: none of the {s['frames']} frames of {a.source} could be read")
    with rd.stage("figures"):
        area_figure(res.table, rd.path / "area.png", time_unit=a.time_unit)
    if not ctx.quiet:
        print(f"{s['frames']} frames ({s['frames_bad']} bad), contact in {s['frames_with_contact']}; "
              f"area.csv, summary.json, {s['overlays']} overlays in {rd.path}")  # fmt: skip
    return 0


# ------------------------------------------------------------------------------------- curves
def _curves_args(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--forces",
        action="append",
        default=[],
        metavar="F.csv",
        help="force log (t_s, Fx_N, Fy_N, Fz_N); repeat with --area for several runs overlaid",
    )
    p.add_argument(
        "--area",
        action="append",
        default=[],
        metavar="A.csv",
        help="area log (t_s, area_mm2: the area.csv of `contactlab frames`), one per --forces",
    )
    p.add_argument(
        "--run",
        action="append",
        default=[],
        metavar="DIR",
        help="a `contactlab slide` run directory (timeseries.csv, lattice units); repeatable",
    )
    p.add_argument(
        "--length-scale",
        type=float,
        default=None,
        metavar="MM_PER_A",
        help="map --run's lattice onto mm, N, s, MPa: mm per lattice spacing, with --modulus the Young's "
        "modulus its own maps onto (without them, curves.csv and summary.json name the lattice units)",
    )
    p.add_argument("--label", action="append", default=[], help="legend label per run (default: file names)")
    p.add_argument(
        "--columns",
        default=None,
        metavar="KEY=COL,...",
        help="other column names: t, Fx, Fy, Fz (or FN), d (mm), frame of the force log; A, t_area of the area log",
    )
    p.add_argument(
        "--fz-sign",
        type=float,
        choices=(1.0, -1.0),
        default=1.0,
        help="-1 when the logger reports compression as negative Fz",
    )
    p.add_argument("--radius", type=float, default=None, metavar="MM", help="indenter radius R")
    p.add_argument("--modulus", type=float, default=None, metavar="MPA", help="Young's modulus E of the elastomer")
    p.add_argument(
        "--poisson", type=float, default=None, metavar="NU", help="Poisson ratio (default 0.5; a mapped lattice's own)"
    )
    p.add_argument(
        "--depth",
        action="append",
        type=float,
        default=[],
        metavar="MM",
        help="indentation depth d0; one value, or one per run",
    )
    p.add_argument(
        "--velocity",
        type=float,
        default=None,
        metavar="MM_PER_S",
        help="the sliding speed: the sliding distance of friction.png and the energy per stick-slip cycle "
        "(a lattice run: its own, mapped with --length-scale)",
    )
    p.add_argument("--px-per-mm", type=float, default=None, metavar="S",
                   help="the frames' calibration, for the scale bar of zoom.png's snapshots")  # fmt: skip
    p.add_argument("--zoom", type=_window, default=None, metavar="T0,T1", help="window of the Fig. 3 zoom, s")
    p.add_argument(
        "--changes",
        default=None,
        metavar="DIR",
        help="a `frames` output directory: its change overlays become the zoom's snapshots",
    )
    p.add_argument("--time-unit", choices=("s", "min"), default="s", help="time axis of the figures")  # fmt: skip


def _check_zoom(zoom: tuple[float, float] | None, t: Any) -> None:
    """Refuse a --zoom that is not finite, reversed or outside the first run's time range (s)."""
    if zoom is None:
        return
    a, b = zoom
    if not (math.isfinite(a) and math.isfinite(b)):
        raise InputError(f"--zoom {a:g},{b:g}: T0 and T1 must be finite times in s")
    if b <= a:
        raise InputError(f"--zoom {a:g},{b:g}: T0 must be before T1")
    lo, hi = float(t.min()), float(t.max())
    if b < lo or a > hi:
        raise InputError(f"--zoom {a:g},{b:g}: outside the first run's times ({lo:g} to {hi:g} s)")


def _prepare_curves(a: argparse.Namespace, config: Any) -> dict[str, Any]:
    """Every input of ``curves`` read and checked before its run directory is touched: the
    options, the logs (bad cells counted; logs that do not overlap refused) and --zoom."""
    from analysis.curves import check_parameters, parse_columns, read_inputs
    from contactlab.errors import Interrupted
    from contactlab.session import terminate_like_interrupt

    if not a.forces and not a.run:
        raise InputError("curves: give --forces F.csv --area A.csv, or --run DIR")
    if len(a.area) != len(a.forces):
        raise InputError(f"curves: {len(a.forces)} --forces but {len(a.area)} --area; give one --area per --forces")
    n_runs = len(a.forces) + len(a.run)
    if len(a.depth) not in (0, 1, n_runs):
        raise InputError(f"--depth: give one value or one per run ({n_runs}), not {len(a.depth)}")
    check_parameters(a.radius, a.modulus, a.poisson, list(a.depth), a.length_scale)
    for name, v in (("--velocity", a.velocity), ("--px-per-mm", a.px_per_mm)):
        if v is not None and not (math.isfinite(v) and v > 0):
            raise InputError(f"{name} {v:g}: must be a finite number > 0")
    if a.length_scale is not None and not a.run:
        raise InputError("--length-scale maps a lattice run: give --run DIR")
    depths = a.depth * n_runs if len(a.depth) == 1 else (a.depth or [None] * n_runs)
    cols = parse_columns(a.columns)
    reading = ""
    try:  # SIGINT and SIGTERM alike say which log was being read (nothing is written yet)
        with terminate_like_interrupt():
            inputs = []
            for f, ar in zip(a.forces, a.area, strict=True):
                reading = f"--forces {f} and --area {ar}"
                inputs.append(read_inputs(f, ar, columns=cols, fz_sign=a.fz_sign))
            for run in a.run:
                reading = f"--run {run}"
                inputs.append(read_inputs(run=run, length_scale=a.length_scale, modulus=a.modulus))
    except KeyboardInterrupt as exc:
        raise Interrupted(
            _signum(exc),
            f"while reading {reading}; nothing was written in --out {a.out}: the same command again "
            "(with --force if it holds an earlier run) redoes it",
        ) from None
    _check_zoom(a.zoom, inputs[0].forces["t_s"])
    if a.changes and not (Path(a.changes) / "area.csv").is_file():
        raise InputError(f"--changes {a.changes}: no area.csv (is it a `contactlab frames` output directory?)")
    return {"inputs": inputs, "depths": depths}


def _signum(exc: KeyboardInterrupt) -> int:
    """The signal behind a KeyboardInterrupt (Ctrl-C when it is not an Interrupted)."""
    import signal

    from contactlab.errors import Interrupted

    return exc.signum if isinstance(exc, Interrupted) else int(signal.SIGINT)


#: the modules whose frames on the stack of an interrupted ``curves`` say it was finding landmarks
_LANDMARK_MODULES = ("analysis.landmarks", "analysis.phases")


def _curves_stage(exc: BaseException, stage: str) -> str:
    """Where in ``stage`` an interruption landed: ``curves_of`` merges the logs, then finds the
    phases and landmarks; the frames it was in tell which."""
    if stage != "merging":
        return stage
    tb = exc.__traceback__
    while tb is not None:
        if tb.tb_frame.f_globals.get("__name__") in _LANDMARK_MODULES:
            return "landmarks"
        tb = tb.tb_next
    return stage


#: what each stage of ``curves`` was doing, for the message of an interruption
_CURVES_STAGES = {
    "merging": "merging forces and area (p, tau, mu)",
    "landmarks": "finding the phases and landmarks",
    "writing": "writing curves.csv and summary.json",
    "figures": "drawing the figures (curves.png, zoom.png)",
}


def _run_curves(ctx: Context) -> int:
    import logging

    from analysis.curves import curves_of
    from analysis.figures import default_zoom, figure2, figure3, friction_figure
    from analysis.lattice_run import lattice_named
    from analysis.logs import describe_quality
    from contactlab.errors import Interrupted

    a = ctx.args
    rd = ctx.run_dir
    inputs, depths = ctx.prepared["inputs"], ctx.prepared["depths"]
    log = logging.getLogger("contactlab.curves")
    for inp in inputs:  # what was wrong in the logs: warned here (stderr and log.txt), counted in summary.json
        for what in ("forces", "area"):
            line = describe_quality(inp.quality.get(what, {}))
            if line:
                log.warning("--%s %s: %s", what, inp.source.get(what), line)
        if inp.quality.get("forces_without_area"):
            n, m = inp.quality["forces_without_area"], len(inp.forces)
            log.warning("--forces %s: %d of %d samples have no area sample near them in time (p, tau NaN there)",
                        inp.source.get("forces"), n, m)  # fmt: skip
    stage, run_k = "merging", 0
    try:
        with rd.stage("curves"):
            results = []
            for run_k, inp in enumerate(inputs):
                results.append(curves_of(inp, radius=a.radius, modulus=a.modulus, poisson=a.poisson,
                                         depth=depths[run_k], velocity=a.velocity))  # fmt: skip
        for k, lab in enumerate(a.label[: len(results)]):
            results[k].label = lab
        import pandas as pd

        if len(results) == 1:
            curves, summary = results[0].curves, dict(results[0].summary)
        else:
            curves = pd.concat([r.curves.assign(run=r.label or str(i)) for i, r in enumerate(results)],
                               ignore_index=True)  # fmt: skip
            summary = dict(results[0].summary)
            summary["runs"] = [{"label": r.label, **r.summary} for r in results]
        lattice = all(inp.lattice and inp.units is None for inp in inputs)
        # the files name the units their numbers are in; the figures read the frames' own names
        stage = "writing"
        rd.write_csv("curves.csv", lattice_named(curves) if lattice else curves)
        rd.write_json("summary.json", lattice_named(summary) if lattice else summary)
        stage = "figures"
        with rd.stage("figures"):
            figure2([(r.label, r.curves, r.summary) for r in results], rd.path / "curves.png", time_unit=a.time_unit,
                    lattice_units=lattice)  # fmt: skip
            first = results[0]
            window = a.zoom or default_zoom(first.curves, first.summary)
            from analysis.figures import snapshots_from_changes

            snaps = snapshots_from_changes(a.changes, window) if a.changes else []
            px = a.px_per_mm
            if px is None and a.changes and (Path(a.changes) / "summary.json").is_file():
                import json

                px = json.loads((Path(a.changes) / "summary.json").read_text()).get("px_per_mm")
            figure3(first.curves, rd.path / "zoom.png", window=window, snapshots=snaps, summary=first.summary,
                    time_unit=a.time_unit, px_per_mm=px)  # fmt: skip
            velocity = first.summary.get("inputs", {}).get("velocity_mm_per_s")
            friction_figure([(r.label, r.curves, r.summary) for r in results], rd.path / "friction.png",
                            velocity=velocity, lattice_units=lattice)  # fmt: skip
    except KeyboardInterrupt as exc:  # SIGINT or SIGTERM: say which stage it stopped in and how to redo it
        where = _curves_stage(exc, stage)
        which = f" (run {run_k + 1} of {len(inputs)})" if where in ("merging", "landmarks") and len(inputs) > 1 else ""
        kept = ("curves.csv and summary.json are written; " if stage == "figures" else
                "curves.csv, summary.json and the figures are not all written; ")  # fmt: skip
        raise Interrupted(
            _signum(exc),
            f"while {_CURVES_STAGES[where]}{which}; {kept}run again with --out {rd.path} --force to redo it",
        ) from None
    if not ctx.quiet:
        print(_one_line(results[0].summary, lattice, rd.path))
    return 0


def _g(v: Any, fmt: str = ".4g") -> str:
    """A number for the one-line result: ``none`` for a missing or undefined (NaN) one."""
    return "none" if v is None or (isinstance(v, float) and not math.isfinite(v)) else format(v, fmt)


def _one_line(s: dict, lattice: bool, out: Path) -> str:
    """The curves' result in one line: tau0 per sliding phase, the stiction spike, the reversals,
    mu of eq. (11); in the lattice's units for a --run without --length-scale."""
    t, tau_u, f_u = ("t", "k1/a", "k1 a") if lattice else ("s", "MPa", "N")
    tau = ", ".join(f"{p['phase']} {_g(p['tau0_MPa'])}" for p in s["phases"]) or "no sliding phase"
    peak = s.get("stiction_peak_N")
    stiction = "no stiction spike"
    if _g(peak) != "none":
        stiction = f"stiction {_g(peak)} {f_u} at t = {_g(s.get('stiction_time_s'))} {t}"
    reversals = ", ".join(_g(r) for r in s.get("reversal_times_s") or []) or "none"
    return (
        f"tau0 ({tau_u}): {tau}; {stiction}; reversals at t = {reversals} {t}; "
        f"mu(eq. 11) = {_g(s.get('mu_eq11'))}; outputs in {out}"
    )


COMMANDS = [
    Command(
        name="frames",
        help="contact area from a video, a folder of images or a glob",
        run=_run_frames,
        add_arguments=_frames_args,
        prepare=_prepare_frames,
        figures=True,
        inputs=(("source", "SOURCE"), ("reference", "--reference"), ("clock", "--clock")),
        description="Contact area per frame (flat-field, robust threshold, clean-up), change maps (red: came "
        "into contact, blue: left) and their areas. Writes area.csv, summary.json, changes/*.png, area.png. "
        "Unreadable, truncated or damaged frames get ok = False, NaN area and the reason; the run goes on. "
        "SIGINT or SIGTERM writes area.csv and summary.json of the frames measured so far.",
    ),
    Command(
        name="curves",
        help="p, tau, mu curves and their landmarks from forces and area (or a lattice run)",
        run=_run_curves,
        add_arguments=_curves_args,
        prepare=_prepare_curves,
        figures=True,
        inputs=(("forces", "--forces"), ("area", "--area"), ("run", "--run"), ("changes", "--changes")),
        description="Merges forces and area on time, computes p = FN/A, tau = Fx/A, mu = |Fx|/FN, finds the "
        "phases, tau0 per sliding phase, the stiction spike, stick-slip, reversals, A against Hertz and mu "
        "from eq. (11). Writes curves.csv, summary.json, curves.png (Fig. 2 panels), zoom.png (Fig. 3), "
        "friction.png (mu against F_N, F_x against the sliding distance).",
    ),
]
