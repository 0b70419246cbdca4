"""``contactlab compare``: FE and lattice side by side.

- ``contactlab compare --out DIR [--problems NAME,...]``: the built-in problems
  (:mod:`contactlab.compare.problems`); their run directories go to ``DIR/runs/<problem>/``.
- ``contactlab compare FE_RUN LATTICE_RUN --out DIR [--length-scale MM_PER_A] [--modulus MPA]``:
  an ``indent`` run beside a ``slide`` indentation of the same indenter, in the FE run's units.
  Without --length-scale the lattice's thickness is the FE's (L = FE depth / lattice nz); without
  --modulus the lattice's E is the FE's solid's (the layer's, or the substrate's C_inf).

Both write compare.csv, summary.json, compare.png (docs/outputs.md).
"""

from __future__ import annotations

import argparse
import math
import time
from typing import Any

from contactlab.commands import Command, Context
from contactlab.errors import InputError


def _args(p: argparse.ArgumentParser) -> None:
    p.add_argument("runs", nargs="*", metavar="RUN", help="FE_RUN LATTICE_RUN: an indent run and a slide run")
    p.add_argument(
        "--problems",
        metavar="NAME,...",
        help="built-in problems to run (default: all available): sphere-block, cylinder-block, lab-sphere",
    )
    p.add_argument("--length-scale", type=float, metavar="MM_PER_A", help="mm per lattice spacing")
    p.add_argument("--modulus", type=float, metavar="MPA", help="Young's modulus the lattice maps onto")


def _positive(name: str, v: float | None) -> None:
    if v is not None and not (math.isfinite(v) and v > 0):
        raise InputError(f"{name} {v:g}: must be a finite number > 0")


def _prepare(a: argparse.Namespace, config: Any = None) -> dict[str, Any]:
    """Every input checked before the output directory is touched."""
    from contactlab.compare.problems import PROBLEMS, available

    _positive("--length-scale", a.length_scale)
    _positive("--modulus", a.modulus)
    if a.runs:
        if len(a.runs) != 2:
            raise InputError(
                f"compare: give two runs, FE_RUN LATTICE_RUN (got {len(a.runs)}), or none for the built-ins"
            )
        if a.problems:
            raise InputError("--problems chooses built-in problems; it does not go with FE_RUN LATTICE_RUN")
        from contactlab.compare.runs import check_same_problem, read_fe_run, read_lattice_run

        fe = read_fe_run(a.runs[0])
        lat = read_lattice_run(a.runs[1])
        check_same_problem(fe, lat)
        return {"pair": (fe, lat)}
    if a.length_scale is not None or a.modulus is not None:
        raise InputError("--length-scale and --modulus map a given lattice run: they need FE_RUN LATTICE_RUN")
    names = available()
    if a.problems:
        names = [n.strip() for n in a.problems.split(",") if n.strip()]
        for n in names:
            if n not in PROBLEMS:
                raise InputError(f"--problems {n}: no such problem (choose from {', '.join(available())})")
            if not PROBLEMS[n].available:
                raise InputError(f"--problems {n}: not available yet, it needs {PROBLEMS[n].waits_for}")
        if not names:
            raise InputError(f"--problems: name at least one of {', '.join(available())}")
    return {"problems": names}


def compare_pair(fe_run: Any, lat_run: Any, length_mm: float | None = None, modulus: float | None = None):
    """The explicit comparison of two checked runs: (rows, summary, panel)."""
    from adhesion.units import is_isotropic, units_for
    from contactlab.compare.discrepancy import bonded_layer_hertz, compare_curves
    from contactlab.compare.runs import fe_curves, fe_modulus, lattice_curves

    fcfg, lcfg = fe_run.config, lat_run.config
    E_fe, nu_fe = fe_modulus(fcfg)
    L = length_mm if length_mm is not None else float(fcfg.geometry.depth) / lcfg.lattice.nz
    units = units_for(lcfg, L, modulus if modulus is not None else E_fe)
    fe = fe_curves(fe_run)
    lat = lattice_curves(lat_run, units)
    g = fcfg.geometry
    elastic = not list(fcfg.substrate.prony)
    ref = (
        bonded_layer_hertz(g.indenter_radius, E_fe, nu_fe, g.depth)
        if g.indenter == "sphere" and g.layer_thickness == 0 and elastic
        else None
    )
    name = f"{fe_run.path.name} vs {lat_run.path.name}"
    rows, summ = compare_curves(name, fe, lat, ref)
    lat_lat = lcfg.lattice
    summ.update(
        {
            "fe_run": str(fe_run.path),
            "lattice_run": str(lat_run.path),
            "units": units.to_dict(),
            "lattice_isotropic": is_isotropic(lat_lat.geometry, lat_lat.springs, lat_lat.k1, lat_lat.k2),
            "fe_E_MPa": E_fe,
            "fe_nu": nu_fe,
            "lattice_nu": units.nu,
            "lattice_size": lat.extra["size"],
            "fe_mesh": {"dof": fe.extra["dof"]},
            "fe_wall_s": fe.extra["wall_s"],
            "lattice_wall_s": lat.extra["wall_s"],
        }
    )
    return name, rows, summ, {"label": name, "fe": fe, "lattice": lat, "reference": ref, "points": summ["points"]}


def _run(ctx: Context) -> int:
    import logging

    from contactlab.compare import report
    from contactlab.compare.problems import PROBLEMS

    rd = ctx.run_dir
    assert rd is not None
    log = logging.getLogger("contactlab.compare")
    rows: list[dict] = []
    summaries: dict[str, Any] = {}
    panels: list[dict] = []
    if "pair" in ctx.prepared:
        fe, lat = ctx.prepared["pair"]
        with rd.stage("compare"):
            name, r, s, pan = compare_pair(fe, lat, ctx.args.length_scale, ctx.args.modulus)
        rows, summaries, panels = r, {name: s}, [pan]
    else:
        for name in ctx.prepared["problems"]:
            t = time.perf_counter()
            c = time.process_time()
            with rd.stage(name):
                res = PROBLEMS[name].run(rd.path / "runs" / name, ctx.quiet)
            res.summary["wall_s"] = time.perf_counter() - t
            res.summary["cpu_s"] = time.process_time() - c
            rows += res.rows
            summaries[name] = res.summary
            panels += res.panels
            log.info("compare %s: %.1f s", name, res.summary["wall_s"])
    with rd.stage("outputs"):
        report.write_csv(rd.path / "compare.csv", rows)
        report.write_summary(rd.path / "summary.json", summaries)
        report.plot(rd.path / "compare.png", panels)
    for name, s in summaries.items():
        print(summary_line(name, s) + f" -> {rd.path}")
    return 0


def summary_points(s: dict[str, Any]) -> list[dict[str, Any]]:
    """The compared points of one problem's summary: its ``points``, or those of its contacts
    (cylinder-block's ``frictionless`` and ``stick``), each with ``contact`` where it has one."""
    if s.get("points"):
        return list(s["points"])
    out = []
    for contact in ("frictionless", "stick"):
        for p in (s.get(contact) or {}).get("points", []):
            out.append({**p, "contact": contact})
    return out


def summary_line(name: str, s: dict[str, Any]) -> str:
    """The command's one line for a problem: its headline discrepancies, then per depth the centre
    pressure's beside the lattice's Cauchy-Born prediction, a large-strain point (a/R > 0.2, where
    the linear FE is no reference) marked LARGE-STRAIN with its a/R."""
    from contactlab.compare.validity import summary_line_part

    parts = [f"{k.split('_')[0]} {s[k]:.1%}" for k in ("force_rel_error", "radius_rel_error", "pressure_rel_error")
             if s.get(k) is not None]  # fmt: skip
    line = f"{name}: " + (", ".join(parts) if parts else "FE beside the reference")
    by_contact: dict[str, list] = {}
    for p in summary_points(s):
        by_contact.setdefault(p.get("contact", ""), []).append(p)
    for contact, pts in by_contact.items():
        part = summary_line_part(pts)
        if part:
            line += f"; {contact + ' ' if contact else ''}{part}"
    return line


COMMANDS = [
    Command(
        name="compare",
        help="FE and lattice on the same contact problems, side by side",
        run=_run,
        add_arguments=_args,
        prepare=_prepare,
        figures=True,
        inputs=(("runs", "RUN"),),
        description="With no runs: the built-in problems (sphere-block, cylinder-block, lab-sphere; --problems to "
        "choose), each run both ways and against its closed form where there is one. With FE_RUN LATTICE_RUN: "
        "an indent run beside a slide indentation of the same indenter (sphere or cylinder), in the FE run's "
        "units. Writes compare.csv, summary.json, compare.png.",
    )
]
