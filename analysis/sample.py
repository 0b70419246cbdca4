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
