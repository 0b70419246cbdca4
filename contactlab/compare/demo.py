"""The demo's compare stage: the lab sphere (coarse FE mesh) beside Hertz and the sample
experiment, in a few seconds; writes compare.csv, summary.json, compare.png and headline.json
(the report's numbers)."""

from __future__ import annotations

from pathlib import Path

from contactlab.rundir import write_json


def demo(out_dir: Path, quiet: bool = True) -> list[Path]:
    from contactlab.compare import report
    from contactlab.compare.problems import lab_sphere

    res = lab_sphere(out_dir / "runs" / "lab-sphere", quiet, coarse=True)
    report.write_csv(out_dir / "compare.csv", res.rows)
    report.write_summary(out_dir / "summary.json", {res.name: res.summary})
    png = report.plot(out_dir / "compare.png", res.panels)
    s, e = res.summary, res.summary["experiment"]
    write_json(
        out_dir / "headline.json",
        {
            "FE / Hertz at 1 mm": s["fe_over_hertz_at_1mm"],
            "FE exceeds Hertz": s["fe_exceeds_hertz"],
            "FE vs bonded-layer Hertz (max)": s["fe_over_bonded_layer_hertz_max"],
            "experiment area over FE": [round(x, 4) for x in e["area_excess_over_fe"]],
            "JKR w, half-space [N/mm]": [float(f"{x:.3g}") for x in e["w_jkr_half_space_N_per_mm"]],
            "JKR w, FE [N/mm]": [float(f"{x:.3g}") for x in e["w_jkr_fe_N_per_mm"]],
            "sample's true w [N/mm]": e["w_sample_truth_N_per_mm"],
            "FE dof": s["fe_mesh"]["dof"],
            "wall_s": s["wall_s"],
        },
    )
    return [png]


def section(out_dir: Path):
    """The compare stage's part of ``report.html`` (:class:`contactlab.commands.ReportSection`):
    the FE against Hertz and the bonded-layer Hertz, and per frame of the sample's indentation the
    contact radius measured beside the FE's and Hertz's, the excess area over the FE and the work
    of adhesion JKR gives it (J/m^2 beside N/mm); the run's counters apart; the figure's caption."""
    import json

    from contactlab.commands import ReportSection, ReportTable, cell

    s = json.loads((Path(out_dir) / "summary.json").read_text())["lab-sphere"]
    e = s["experiment"]
    fit = ReportTable(
        "the lab's sphere on the sample's bonded layer: FE against the closed forms",
        ["quantity", "value"],
        [
            ["FE force over Hertz's (half-space) at d = 1 mm (-)", cell(s.get("fe_over_hertz_at_1mm"), 3)],
            ["FE force above Hertz's at every depth", cell(s.get("fe_exceeds_hertz"))],
            ["largest |FE / bonded-layer Hertz - 1| (-)", cell(s.get("fe_over_bonded_layer_hertz_max"), 3)],
        ],
        note="The layer is bonded to a rigid base, so it is stiffer than a half-space: the FE lies above Hertz and "
        "on the bonded-layer Hertz (compare.png: the green dots over the FE's line).",
    )
    rows = []
    for p in e["points"]:
        rows.append([
            f"{p['frame']} at d = {p['depth_mm']:.3g} mm",
            cell(p["radius_experiment_mm"], 4), cell(p["radius_fe_mm"], 4), cell(p["radius_hertz_mm"], 4),
            cell(100 * p["area_excess_over_fe"], 3),
            cell(p["w_jkr_half_space_N_per_mm"], 3, 1e3), cell(p["w_jkr_half_space_N_per_mm"], 3),
            cell(p["w_jkr_fe_N_per_mm"], 3, 1e3),
        ])  # fmt: skip
    w_true = e.get("w_sample_truth_N_per_mm")
    frames = ReportTable(
        "the sample's indentation, frame by frame",
        ["frame", "contact radius, measured (mm)", "FE (mm)", "Hertz (mm)", "excess area over the FE (%)",
         "w, JKR on a half-space (J/m^2)", "w, JKR on a half-space (N/mm)", "w, JKR on the FE's layer (J/m^2)"],
        rows,
        note=f"The excess area over the FE is (a_measured / a_FE)^2 - 1: the contact adhesion adds. The sample's true "
        f"work of adhesion on loading is {cell(w_true, 3, 1e3)} J/m^2 = {cell(w_true, 3)} N/mm; JKR on a half-space "
        "recovers it (the sample was made so), JKR on the FE's bonded layer gives far less, because the layer's "
        "own stiffening already explains most of the area above Hertz's.",
    )  # fmt: skip
    mesh = s.get("fe_mesh", {})
    perf = ReportTable(
        "the run",
        ["counter", "value"],
        [["FE degrees of freedom", cell(mesh.get("dof"))], ["FE wall time (s)", cell(s.get("fe_wall_s"), 3)],
         ["wall time of the problem (s)", cell(s.get("wall_s"), 3)]],
        kind="performance",
    )  # fmt: skip
    captions = {
        "compare.png": "The lab's sphere (R = 22 mm) on the sample's layer: force F against depth d (FE, Hertz on a "
        "half-space, Hertz on the bonded layer, the experiment's loading), contact radius a(d) (FE, sqrt(R d), "
        "the experiment's frames), and at d = 1 mm the pressure p(r) beside Hertz's and the deflection u_z(r)."
    }
    return ReportSection([fit, frames, perf], captions)
