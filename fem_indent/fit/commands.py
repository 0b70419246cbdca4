"""``contactlab fit``: the material behind an indentation record (docs/fit.md)."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from contactlab.commands import Command, Context
from contactlab.errors import InputError, RunFailure


def _positive(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not v > 0 or v != v or v == float("inf"):
        raise argparse.ArgumentTypeError(f"{text!r}: must be a finite number > 0")
    return v


def _nu(text: str) -> float:
    v = _positive(text)
    if not v < 0.5:
        raise argparse.ArgumentTypeError(f"{text!r}: Poisson's ratio must be in (0, 0.5)")
    return v


def _arms(text: str) -> int:
    if text not in ("0", "1", "2", "3"):
        raise argparse.ArgumentTypeError(f"{text!r}: 0, 1, 2 or 3 Prony arms")
    return int(text)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "record",
        metavar="RECORD",
        help="a force log CSV (t_s, FN_N or Fz_N or F_N > 0 compressive, and d_mm or d where it has a depth "
        "channel) or a contactlab curves run directory",
    )
    p.add_argument(
        "--area",
        metavar="CSV|DIR",
        help="a frames area log (t_s, area_mm2) or a contactlab frames run directory: the contact radius a = "
        "sqrt(A/pi)",
    )
    g = p.add_argument_group("the indenter and the layer")
    g.add_argument("--indenter", choices=("sphere", "cylinder"), default="sphere", help="rigid indenter (sphere)")
    g.add_argument("--radius", type=_positive, required=True, metavar="MM", help="indenter radius R (mm)")
    g.add_argument(
        "--thickness",
        type=_positive,
        required=True,
        metavar="MM",
        help="layer thickness h (mm), bonded to a rigid base",
    )
    g.add_argument("--nu", type=_nu, required=True, help="the layer's Poisson's ratio (given, not fitted)")
    g.add_argument("--half-width", type=_positive, metavar="MM", help="the model's radius (mm; default 4 h)")
    g.add_argument(
        "--top-layer",
        type=_positive,
        metavar="MM",
        help="a top layer of its own (mm, elastic, part of h) whose modulus E_layer is fitted too; each residual "
        "is then an FE run (slower: docs/fit.md)",
    )
    g.add_argument("--top-nu", type=_nu, default=0.48, help="the top layer's Poisson's ratio (0.48)")
    g = p.add_argument_group("the depth history (a log without a depth channel)")
    g.add_argument(
        "--speed", type=_positive, metavar="MM_S", help="approach speed (mm/s); a depth channel, where given, decides"
    )
    g.add_argument("--depth", type=_positive, metavar="MM", help="programmed depth below the contact (mm)")
    g.add_argument("--contact-time", type=float, metavar="S", help="time of the first contact (s; default: fitted)")
    g = p.add_argument_group("what is fitted")
    g.add_argument(
        "--window",
        choices=("loading", "hold"),
        default="hold",
        help="the data: the loading ramp only, or the ramp and the hold (default)",
    )
    g.add_argument("--until", type=float, metavar="S", help="end of the hold's data (s; default: the record's end)")
    g.add_argument("--arms", type=_arms, default=0, help="Prony arms (C, tau) beside the long-time modulus, 0-3 (0)")
    g.add_argument("--no-adhesion", action="store_true", help="no work of adhesion even with frames")
    g.add_argument(
        "--radius-error",
        type=_positive,
        default=0.01,
        metavar="FRACTION",
        help="standard deviation of a measured contact radius, relative (0.01)",
    )
    g.add_argument("--max-nfev", type=int, default=400, metavar="N", help="most residual evaluations of a fit (400)")
    g = p.add_argument_group("the FE")
    g.add_argument(
        "--refinement",
        type=_positive,
        default=3.0,
        help="mesh refinement of the FE (3; the contact radius is extrapolated from it and half of it: docs/fit.md)",
    )
    g.add_argument("--no-extrapolate", action="store_true", help="the contact radius of the one mesh, not extrapolated")
    g.add_argument("--steps", type=int, default=60, metavar="N", help="penetration increments of the FE's ramp (60)")
    g.add_argument("--no-check", action="store_true", help="skip the FE run of the fitted material")
    g.add_argument(
        "--workers", type=int, default=2, metavar="N", help="FE runs side by side with --top-layer (2: two cores)"
    )


def _prepare(args: argparse.Namespace, config: Any) -> Any:
    """Read and check the record and the window before the run directory is touched."""
    from fem_indent.fit.driver import FitOptions, window_of
    from fem_indent.fit.model import Setup
    from fem_indent.fit.record import read_record

    if args.steps < 10:
        raise InputError(f"--steps {args.steps}: at least 10 increments on the ramp")
    if args.max_nfev < 10:
        raise InputError(f"--max-nfev {args.max_nfev}: at least 10")
    if args.workers < 1:
        raise InputError(f"--workers {args.workers}: at least 1")
    if args.top_layer is not None and not args.top_layer < args.thickness:
        raise InputError(f"--top-layer {args.top_layer:g}: must be thinner than --thickness {args.thickness:g} mm")
    rec = read_record(args.record, args.area)
    setup = Setup(
        args.indenter, args.radius, args.thickness, args.nu, args.half_width or 4.0 * args.thickness,
        top_layer_mm=args.top_layer or 0.0, top_nu=args.top_nu, refinement=args.refinement, ramp_steps=args.steps,
        extrapolate=not args.no_extrapolate,
    )  # fmt: skip
    opts = FitOptions(
        arms=args.arms, window=args.window, until_s=args.until, speed_mm_s=args.speed, depth_mm=args.depth,
        contact_time_s=args.contact_time, adhesion=not args.no_adhesion, radius_error=args.radius_error,
        check=not args.no_check, max_nfev=args.max_nfev, workers=args.workers,
    )  # fmt: skip
    window_of(rec, opts)
    return rec, setup, opts


def _fit(ctx: Context) -> int:
    from contactlab.progress import progress
    from fem_indent.fit import outputs
    from fem_indent.fit.driver import fit_record

    assert ctx.run_dir is not None
    rec, setup, opts = ctx.prepared
    rd = ctx.run_dir
    bar = progress(total=None, desc="fit", unit="eval")

    def on_eval(model: str, rms: float) -> None:
        bar.set_postfix_str(f"{model}: residual RMS {rms:.4g}", refresh=False)
        bar.update(1)

    try:
        with rd.stage("fit"):
            rep = fit_record(rec, setup, opts, on_eval)
    finally:
        bar.close()
    with rd.stage("outputs"):
        outputs.write(rd, rep)
    rd.record(dof=rep.unit.dof, timings=rep.timings)
    bad = []
    for f in (rep.finite, rep.half):
        if f is None:
            continue
        if not f.solution.converged:
            bad.append(f"the {f.model} fit did not converge ({f.solution.message})")
        if f.solution.at_bound:
            bad.append(f"the {f.model} fit has {', '.join(f.solution.at_bound)} at a bound (fewer --arms?)")
    if bad:
        raise RunFailure("; ".join(bad) + f"; what it found is in {rd.path / 'fit.json'}")
    from fem_indent.fit.driver import undetermined

    for f in (rep.finite, rep.half):
        if f is not None and undetermined(f):
            spans = ", ".join(
                f"{k} in [{f.solution.low95[k]:.3g}, {f.solution.high95[k]:.3g}]" for k in undetermined(f)
            )
            print(
                f"contactlab fit: warning: the record does not determine the {f.model} fit's {spans}", file=sys.stderr
            )
    v, h = rep.finite.solution, rep.half.solution if rep.half is not None else None
    line = f"E = {v.values['E']:.4g} MPa [{v.low95['E']:.4g}, {v.high95['E']:.4g}]"
    if h is not None:
        line += f" (half space {h.values['E']:.4g})"
    if "E_layer" in v.values:
        line += f", E_layer = {v.values['E_layer']:.4g} MPa [{v.low95['E_layer']:.4g}, {v.high95['E_layer']:.4g}]"
    if "w" in v.values:
        line += f", w = {1000 * v.values['w']:.3g} J/m^2 [{1000 * v.low95['w']:.3g}, {1000 * v.high95['w']:.3g}]"
        if h is not None and "w" in h.values:
            line += f" (half space {1000 * h.values['w']:.3g})"
    print(
        f"{line}; residual RMS {rep.finite.rms_force_N:.3g} N -> {rd.path}",
        file=sys.stderr if ctx.quiet else sys.stdout,
    )
    return 0


COMMANDS = [
    Command(
        "fit",
        "the material behind an indentation record: FE (finite layer) and half-space fits side by side",
        _fit,
        add_arguments=add_arguments,
        prepare=_prepare,
        inputs=(("record", "RECORD"), ("area", "--area")),
        figures=True,
        description=(
            "Fits the long-time modulus E, up to three Prony arms (C, tau), a top layer's modulus and, with "
            "frames, the work of "
            "adhesion w to a sphere (or cylinder) indentation record into a layer bonded to a rigid base, by "
            "least squares over the FE's response under penetration control along the record's depth history, "
            "and the half-space Hertz/JKR fit of the same data beside it. Writes fit.json (values, 95 % "
            "intervals, residual RMS, the window, the method, both fits), fit.csv, fit.png and config.toml "
            "(contactlab indent runs it to reproduce the fitted curve). Exit 2 for bad input, 1 for a fit that "
            "does not converge or ends at a bound (what it found is kept). docs/fit.md."
        ),
    ),
]
