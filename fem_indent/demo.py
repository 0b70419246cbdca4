"""The demo's FE stage: the seed's case, the unlayered case beside it, the layer-thickness study."""

from __future__ import annotations

from pathlib import Path

from fem_indent.config import default_config
from fem_indent.simulation import INDENT, run_indent


def demo(out_dir: Path, quiet: bool = False) -> list[Path]:
    """The seed's case (h/H = 0.02) and the unlayered case, then the layer-thickness study.

    Writes into out_dir: surface.csv, summary.csv, fields_<t>.vtu (the paper case), profiles.png
    (Figs. 4, 6, 8, 10 for h/H = 0 and 0.02 at t = 0 and 60 s), study.csv and
    study_layer-thickness.png (Figs. 5, 7, 9, 11). Returns the PNG paths.
    """
    # the run session (tqdm, 0.1 s), numba kernels, scipy and pandas (over 1 s): not wanted by `import fem_indent`
    from contactlab.session import execute
    from fem_indent.results import plot_profiles
    from fem_indent.study import write_study

    out = Path(out_dir)
    cfg = default_config()
    res = execute(INDENT, cfg, out, force=True, argv=["indent", "(demo)"], figures=False)
    flat = run_indent(cfg.replace({"geometry.layer_thickness": 0.0}))
    a = cfg.geometry.indenter_half_width
    figs = [
        plot_profiles(
            {"h/H=0": flat.surface, "h/H=0.02": res.surface},
            a,
            out / "profiles.png",
            title="Seed case: surface response at t = 0 and 60 s (Figs. 4, 6, 8, 10)",
            punch=(cfg.geometry.mode, cfg.load.force),
        )
    ]
    figs += write_study("layer-thickness", cfg, out, csv_name="study.csv", profiles=False)
    return [f for f in figs if Path(f).suffix == ".png"]


def section(out_dir: Path):
    """The FE stage's part of ``report.html`` (:class:`contactlab.commands.ReportSection`): the seed
    case at each output time with units, its centre pressure beside the closed-form punch's
    (Sadowsky's on a frictionless half-plane of the same load) and the edge stress said to depend
    on the mesh; the run's counters apart; a caption per figure."""
    import json

    import pandas as pd

    from contactlab import theory
    from contactlab.commands import ReportSection, ReportTable, cell

    out = Path(out_dir)
    cfg = default_config()
    g = cfg.geometry
    summ = pd.read_csv(out / "summary.csv")
    surf = pd.read_csv(out / "surface.csv")
    run = json.loads((out / "run.json").read_text()) if (out / "run.json").is_file() else {}
    a = g.indenter_half_width
    times = summ["time_s"].tolist()
    P = cfg.load.force
    p_centre_ref = (
        float(theory.sadowsky_pressure(0.0, a, P))
        if g.mode == "plane-strain"
        else float(theory.flat_punch_axisymmetric_pressure(0.0, a, P))
    )
    centre = [float(surf[(surf["time_s"] == t)].sort_values("x_mm")["sigma_n_MPa"].iloc[0]) for t in times]
    load_u = "N/mm" if g.mode == "plane-strain" else "N"

    def row(name: str, col: str, digits: int = 4) -> list[str]:
        return [name, *[cell(v, digits) for v in summ[col]]]

    ref = "Sadowsky" if g.mode == "plane-strain" else "Boussinesq"
    table = ReportTable(
        f"the seed's case: a flat punch of half-width {a:g} mm on a {g.layer_thickness:g} mm layer, {g.mode}",
        ["quantity", *[f"t = {t:g} s" for t in times]],
        [
            row(f"applied load ({load_u})", "load"),
            row("indenter penetration (mm)", "depth_mm"),
            ["pressure at the centre x = 0, FE (MPa)", *[cell(c) for c in centre]],
            [
                f"pressure at the centre, {ref}'s punch on a frictionless half-space (MPa)",
                *[cell(p_centre_ref) for _ in times],
            ],
            row("largest pressure sigma_n, at the punch's edge: set by the mesh (MPa)", "sigma_n_max_MPa"),
            row("largest |sigma_t|, at the edge: set by the mesh (MPa)", "sigma_t_max_MPa"),
            row("largest |u_n| (mm)", "u_n_max_mm"),
            row("largest |u_t| (mm)", "u_t_max_mm"),
            row("contact width 2 x_c (mm)", "contact_width_mm"),
            row("nodes in micro-slip, the stick state (count)", "n_stick"),
            row("nodes in macro-slip (count)", "n_slip"),
        ],  # fmt: skip
        note="The pressure under a rigid flat punch is singular at its edge (as 1/sqrt(a - x)): the FE's largest "
        "sigma_n and sigma_t sit at the edge node and grow as the mesh is refined, so they are the mesh's "
        "numbers, not the solid's. Away from the edge the FE follows the closed-form punch of the same load "
        f"(profiles.png, dotted); the layer ({cfg.layer.E:g} MPa over a {cfg.substrate.C_inf:g} MPa substrate) and "
        "the finite depth make the difference at the centre.",
    )
    perf = ReportTable(
        "the run",
        ["counter", "value"],
        [
            ["degrees of freedom", cell(run.get("dof"))],
            ["time steps", cell(run.get("steps"))],
            ["contact events", cell(run.get("contact_events"))],
            ["wall time of the run (s)", cell(run.get("wall_s"), 3)],
        ],
        kind="performance",
    )
    captions = {
        "profiles.png": "The surface of the seed's case and of the unlayered solid at t = 0 and 60 s (the FE "
        "paper's Figs. 4, 6, 8, 10): pressure sigma_n beside the closed-form punch's, vertical displacement "
        "u_n, tangential stress sigma_T and relative tangential displacement u_T against x/a; the edge "
        "values depend on the mesh.",
        "study_layer-thickness.png": "The layer-thickness study (the FE paper's Figs. 5, 7, 9, 11): the largest "
        "sigma_n, u_n, sigma_T and u_T against the layer's thickness over the solid's depth h/H at t = 0 and "
        "60 s (the stress maxima at the punch's edge, set by the mesh).",
    }
    return ReportSection([table, perf], captions)
