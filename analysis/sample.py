"""The bundled sample experiment: where it lies (:func:`sample_dir`, from the core), how it is made
(:func:`write_sample`, from the model in :mod:`analysis.sample_model`) and its analysis for the
demo (:func:`demo_frames`).

    python -m analysis.sample [OUT_DIR]     # rewrite the sample (default: data_samples/)

The sample: the force log every 1 s (``forces.csv``), about 100 camera frames of the contact spot
from below (``frames/t_<seconds>.jpg``: dark spot, 30 % vignetting, edge roughness, optical blur,
sensor noise, JPEG), the calibration, and the truth (``truth.json``, ``truth_area.csv`` with the
true area of every frame), and the default configurations of both simulators (``slide.toml``,
``indent.toml``). Deterministic.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import pandas as pd

from analysis.figures import area_figure, default_zoom, figure2, figure3, friction_figure, snapshots_from_changes
from analysis.sample_model import SampleExperiment, simulate
from analysis.synthetic import draw_frame
from contactlab.errors import InputError
from contactlab.rundir import write_bytes, write_csv, write_json, write_text
from contactlab.samples import sample_dir

PX_PER_MM = 40.0
SHAPE = (480, 640)  # rows, cols
START_X_PX = 200.0  # spot centre before sliding; the camera is fixed to the rubber
JPEG_QUALITY = 90


def frame_times(history: pd.DataFrame, truth: dict) -> np.ndarray:
    """80 frames over the whole run and 20 more around the start of sliding (for the zoom)."""
    t_end = float(history["t_s"].iloc[-1])
    even = np.linspace(0.0, t_end, 80).round()
    t0 = truth["phase_start_s"]["slide"]
    dense = t0 + np.arange(0.0, 400.0, 20.0)
    return np.unique(np.concatenate([even, dense]))


def write_sample(out: Path, params: SampleExperiment | None = None) -> dict:
    params = params or SampleExperiment()
    history, truth = simulate(params)
    out.mkdir(parents=True, exist_ok=True)
    write_csv(out / "forces.csv", history[["t_s", "Fx_N", "Fy_N", "Fz_N"]].round(6))
    rows = []
    frames_dir = out / "frames"
    frames_dir.mkdir(exist_ok=True)
    for old in frames_dir.glob("*.jpg"):
        old.unlink()
    by_time = history.set_index("t_s")
    for i, t in enumerate(frame_times(history, truth)):
        state = by_time.loc[t]
        radius_px = float(state["a_mm"]) * PX_PER_MM
        stretch = 1.04 if state["phase"] in ("slide", "return") else 1.0
        centre = (START_X_PX + float(state["x_mm"]) * PX_PER_MM, SHAPE[0] / 2 - 10.0)
        image, mask = draw_frame(
            shape=SHAPE,
            center=centre,
            # sliding stretches the spot along x, keeping its area
            radius=(radius_px * stretch, radius_px / stretch),
            polarity="dark",
            background=170.0,
            contrast=0.4,
            vignetting=0.3,
            roughness=0.04,
            blur=1.5,
            noise=3.0,
            seed=1000 + i,
        )
        ok, buf = cv2.imencode(".jpg", image, [cv2.IMWRITE_JPEG_QUALITY, JPEG_QUALITY])
        name = f"t_{int(t):05d}.jpg"
        write_bytes(frames_dir / name, buf.tobytes())
        rows.append(
            {
                "frame": name,
                "t_s": t,
                "phase": state["phase"],
                "area_px": int(mask.sum()),
                "area_mm2": mask.sum() / PX_PER_MM**2,
                "model_area_mm2": float(state["area_mm2"]),
            }
        )
    write_csv(out / "truth_area.csv", pd.DataFrame(rows))
    calibration = {
        "px_per_mm": PX_PER_MM,
        "radius_mm": params.radius,
        "modulus_MPa": params.modulus,
        "poisson": params.poisson,
        "depth_mm": params.depth,
        "velocity_mm_per_s": params.velocity,
        "frame_time": "seconds from the start of the force log, in the file name t_<seconds>.jpg",
    }
    write_json(out / "calibration.json", calibration)
    write_json(out / "truth.json", json.loads(json.dumps(truth, default=float)))
    write_default_configs(out)
    return truth


def write_default_configs(out: Path) -> None:
    """``slide.toml`` and ``indent.toml``: the simulators' full default configurations, commented."""
    # the adhesion package: 0.1 s; the fem_indent package: 0.1 s to import, not wanted by `import analysis.sample`
    from adhesion.config import schema as slide_schema
    from fem_indent.config import schema as indent_schema

    write_text(out / "slide.toml", slide_schema().to_toml())
    write_text(out / "indent.toml", indent_schema().to_toml())


def read_calibration(sample_dir: str | Path) -> dict:
    """The calibration of an experiment folder: ``calibration.json`` or ``calibration.toml``.

    Keys (all optional): px_per_mm, interval_s, radius_mm, modulus_MPa, poisson, depth_mm,
    polarity, direction, reference (an image file name in the folder).
    """
    import json
    import tomllib

    d = Path(sample_dir)
    for name in ("calibration.json", "calibration.toml"):
        p = d / name
        if p.is_file():
            try:
                return json.loads(p.read_text()) if p.suffix == ".json" else tomllib.loads(p.read_text())
            except (json.JSONDecodeError, tomllib.TOMLDecodeError) as exc:
                raise InputError(f"{p}: not readable ({exc})") from exc
    return {}


def demo_frames(sample_dir: Path, out_dir: Path, quiet: bool = True) -> list[Path]:
    """Analyse a sample experiment folder into out_dir; returns the PNG figures written.

    sample_dir holds ``frames/`` (images) or one video file, ``forces.csv`` and a calibration
    (:func:`read_calibration`); :func:`analysis.synthetic.write_experiment` writes such a folder.
    Writes ``out_dir/frames/`` (area.csv, summary.json, changes/, area.png) and ``out_dir/curves/``
    (curves.csv, summary.json, curves.png, zoom.png, friction.png).
    """
    import numpy as np

    # scipy: 0.2 s; the frame pipeline: 0.16 s to import, not wanted by `import analysis.sample`
    from analysis.curves import analyse_curves
    from analysis.frames import VIDEO_SUFFIXES, analyse_frames, change_snapshots

    sample_dir, out_dir = Path(sample_dir), Path(out_dir)
    cal = read_calibration(sample_dir)
    source: Path | None = sample_dir / "frames" if (sample_dir / "frames").is_dir() else None
    if source is None:
        vids = sorted(p for p in sample_dir.iterdir() if p.suffix.lower() in VIDEO_SUFFIXES)
        source = vids[0] if vids else None
    if source is None:
        raise InputError(f"{sample_dir}: no frames/ folder and no video file")
    ref = cal.get("reference")
    fdir, cdir = out_dir / "frames", out_dir / "curves"
    res = analyse_frames(
        source, px_per_mm=cal.get("px_per_mm"), interval=cal.get("interval_s"),
        reference=sample_dir / ref if ref else None, polarity=cal.get("polarity", "auto"),
        direction=cal.get("direction", "+x"), changes_dir=fdir / "changes", changes_every=1, progress=not quiet,
    )  # fmt: skip
    res.save(fdir)
    figs = [area_figure(res.table, fdir / "area.png")]
    forces = sample_dir / "forces.csv"
    if forces.is_file():
        cur = analyse_curves(
            forces, fdir / "area.csv", radius=cal.get("radius_mm"), modulus=cal.get("modulus_MPa"),
            poisson=cal.get("poisson", 0.5), depth=cal.get("depth_mm"), velocity=cal.get("velocity_mm_per_s"),
        )  # fmt: skip
        cur.save(cdir)
        cur.label = "sample experiment" if sample_dir.name == "data_samples" else sample_dir.name  # the legend's
        figs.insert(0, figure2([(cur.label, cur.curves, cur.summary)], cdir / "curves.png"))
        window = default_zoom(cur.curves, cur.summary)
        tab = res.table
        inwin = tab.loc[tab["ok"] & (tab["t_s"] >= window[0]) & (tab["t_s"] <= window[1])]
        if len(inwin) >= 2:  # six frames of the window against the first of them, as in the seed's Fig. 3
            pick = inwin.iloc[np.linspace(0, len(inwin) - 1, min(6, len(inwin))).round().astype(int)]
            pics = change_snapshots(source, pick["frame"].tolist(), reference=sample_dir / ref if ref else None,
                                    polarity=res.summary["polarity"] or "auto")  # fmt: skip
            snaps = list(zip(pick["t_s"].tolist(), pics, strict=False))
        else:
            snaps = snapshots_from_changes(fdir, window)
        figs.insert(1, figure3(cur.curves, cdir / "zoom.png", window=window, snapshots=snaps, summary=cur.summary,
                               px_per_mm=cal.get("px_per_mm")))  # fmt: skip
        figs.insert(2, friction_figure([(cur.label, cur.curves, cur.summary)], cdir / "friction.png",
                                       velocity=cal.get("velocity_mm_per_s")))  # fmt: skip
    return figs


if __name__ == "__main__":
    target = Path(sys.argv[1]) if len(sys.argv) > 1 else sample_dir()
    write_sample(target)
    size = sum(f.stat().st_size for f in target.rglob("*") if f.is_file())
    print(f"wrote the sample experiment to {target} ({size / 1e6:.1f} MB)")


def demo_section(out_dir: Path) -> Any:
    """The experiment stage's part of ``report.html`` (:class:`contactlab.commands.ReportSection`):
    friction per sliding phase (static and kinetic, stick-slip period, amplitude and energy per
    cycle), the contact against Hertz, adhesion in J/m^2 beside N/mm with the pull-off beside the
    JKR and DMT predictions and the Tabor parameter, the sample's truth beside each where it has
    one; the frames' counters apart; a caption per figure."""
    from analysis.landmarks import Z0_NM
    from contactlab.commands import ReportSection, ReportTable, cell

    out_dir = Path(out_dir)
    s = json.loads((out_dir / "curves" / "summary.json").read_text())
    fr = json.loads((out_dir / "frames" / "summary.json").read_text())
    truth_path = sample_dir() / "truth.json"
    truth = json.loads(truth_path.read_text()) if truth_path.is_file() else {}
    tp = truth.get("parameters", {})
    phases = s.get("phases", [])
    names = [p["phase"] for p in phases]

    def row(name: str, key: str, scale: float = 1.0, digits: int = 4) -> list[str]:
        return [name] + [cell(p.get(key), digits, scale) for p in phases]

    seen = [", ".join(p.get("stick_slip_seen_in") or []) or "not seen" for p in phases]
    friction = ReportTable(
        "friction, per sliding phase",
        ["quantity", *names],
        [
            row("kinetic shear stress tau0 = F_x/A on the plateau (MPa)", "tau0_MPa"),
            row("static friction: the stiction peak of F_x (N)", "static_friction_N"),
            row("kinetic friction: F_x on the stationary plateau (N)", "kinetic_friction_N"),
            row("static friction coefficient mu_s = F_x,peak / F_N (-)", "mu_static"),
            row("kinetic friction coefficient mu_k = |F_x| / F_N, plateau median (-)", "mu_kinetic"),
            ["stick-slip seen in", *seen],
            ["shape of the F_x sawtooth", *[p["stick_slip_Fx"].get("shape", "-") for p in phases]],
            row("stick-slip period (s)", "stick_slip_period_s"),
            row("stick-slip amplitude: the F_x jump at each slip (N)", "stick_slip_amplitude_N", digits=3),
            row("sliding per stick-slip cycle, v T (mm)", "stick_slip_slip_length_mm", digits=3),
            row("energy dissipated per cycle, |F_x| v T (J)", "energy_per_cycle_N_mm", scale=1e-3, digits=3),
            row("mean contact area on the plateau (mm^2)", "A_mean_mm2"),
        ],
        note=(
            f"Sample's truth: tau0 = {cell(tp.get('tau0'))} MPa, stiction peak {cell(truth.get('stiction_peak_N'))} N, "
            f"stick-slip every {cell(tp.get('stick_slip_period'))} s (an area jump of "
            f"{cell(100 * tp.get('stick_slip_area', float('nan')), 3)} % at each slip). F_x = tau0 A follows the "
            "area: it falls while the contact shrinks and jumps at each slip. The energy per cycle is the "
            "drive's work over one period, all of it dissipated in steady sliding."
            if truth
            else ""
        ),
    )
    hz = s.get("indentation", {})
    contact = ReportTable(
        "contact",
        ["quantity", "value"],
        [
            ["start of sliding (s)", cell(s.get("slide_start_s"))],
            ["reversals of the sliding direction (s)", cell(s.get("reversal_times_s"))],
            ["contact area at the end of the indentation (mm^2)", cell(hz.get("A_end_mm2"))],
            ["Hertz's area pi R d at that depth (mm^2)", cell(hz.get("A_hertz_mm2"))],
            ["area over Hertz's (-)", cell(hz.get("A_end_over_hertz"))],
            ["F_N at the end of the indentation (N)", cell(hz.get("FN_end_N"))],
            ["Hertz's force at that depth (N)", cell(hz.get("FN_hertz_N"))],
            ["mu from the lattice paper's eq. (11), from tau0 (-)", cell(s.get("mu_eq11"))],
        ],
    )
    ad = s.get("adhesion", {})
    w_rows = [
        ["from the loading: JKR through A and F_N at the end of the indentation",
         cell(ad.get("w_loading_jkr_J_per_m2"), 3), cell(ad.get("w_loading_jkr_N_per_mm"), 3)],
        ["from the pull-off force, JKR: |F| / (1.5 pi R)",
         cell(ad.get("w_pull_off_jkr_J_per_m2"), 3), cell(ad.get("w_pull_off_jkr_N_per_mm"), 3)],
        ["from the pull-off force, DMT: |F| / (2 pi R)",
         cell(ad.get("w_pull_off_dmt_J_per_m2"), 3), cell(ad.get("w_pull_off_dmt_N_per_mm"), 3)],
    ]  # fmt: skip
    if tp:
        for k, name in (("w_loading", "sample's truth, loading"), ("w_unloading", "sample's truth, unloading")):
            w_rows.append([name, cell(tp.get(k), 3, 1e3), cell(tp.get(k), 3)])
    work = ReportTable("work of adhesion w", ["estimate", "w (J/m^2)", "w (N/mm)"], w_rows)
    pull = ReportTable(
        "pull-off",
        ["quantity", "value"],
        [
            ["pull-off force, measured (N)", cell(ad.get("pull_off_force_N"), 3)],
            ["JKR prediction -1.5 pi R w from the loading's w (N)", cell(ad.get("pull_off_jkr_predicted_N"), 3)],
            ["DMT prediction -2 pi R w from the loading's w (N)", cell(ad.get("pull_off_dmt_predicted_N"), 3)],
            [
                "adhesion hysteresis: w from the pull-off (JKR) over w from the loading (-)",
                cell(ad.get("adhesion_hysteresis"), 3),
            ],
            [
                f"Tabor parameter (R w^2 / (E*^2 z0^3))^(1/3), z0 = {Z0_NM:g} nm, "
                f"w from the {ad.get('tabor_from', '-')} (-)",
                cell(ad.get("tabor_parameter"), 3),
            ],
        ],  # fmt: skip
        note="A Tabor parameter above 5 is JKR's regime (soft, strongly adhesive), below 0.1 DMT's. The pull-off "
        "measured is far above the JKR prediction from the loading's w: the adhesion is hysteretic, w on "
        "unloading is larger than on loading, as the sample's truth has it.",
    )
    frames = ReportTable(
        "the frames analysis",
        ["counter", "value"],
        [
            ["frames read", cell(fr.get("frames"))],
            ["frames with contact", cell(fr.get("frames_with_contact"))],
            ["frames that could not be read", cell(fr.get("frames_bad"))],
            ["calibration (px/mm)", cell(fr.get("px_per_mm"))],
        ],
        kind="performance",
    )
    captions = {
        "curves.png": "The sample experiment over time (the lattice paper's Fig. 2): normal force F_N, friction "
        "force F_x, contact area A, pressure p = F_N/A, shear stress tau = F_x/A and friction coefficient "
        "mu = |F_x|/F_N; the kinetic tau0 plateaus dashed, the static friction peak marked, reversals dotted.",
        "zoom.png": "A stretch of steady sliding (Fig. 3): F_x, A and tau with the numbered times of the "
        "snapshots beside; each snapshot shows, against snapshot 1 on one crop, the contact that came in "
        "(red) and left (blue), its time, the sliding direction and a scale bar. The 400 s stick-slip "
        "sawtooth is plain in F_x and A.",
        "friction.png": "What a tribologist reads first: (a) the friction coefficient against the normal force on "
        "each sliding phase's plateau, the static (peak) value starred; (b) the friction force against the "
        "sliding distance, with the static peak and the kinetic (stationary) level of each phase.",
        "area.png": "What the frames analysis measured in every frame: the contact area, the leading and trailing "
        "edges and the centroid along the sliding direction, and the area that came into and left contact "
        "since the previous frame.",
    }
    return ReportSection([friction, contact, work, pull, frames], captions)
