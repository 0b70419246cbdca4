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
