"""Write the bundled sample experiment into ``data_samples/`` (or another folder).

    python data_samples/make_sample.py [OUT_DIR]

From the model in :mod:`data_samples.model`: the force log every 1 s (``forces.csv``), about
100 camera frames of the contact spot from below (``frames/t_<seconds>.jpg``: dark spot, 30 %
vignetting, edge roughness, optical blur, sensor noise, JPEG), the calibration, and the truth
(``truth.json``, ``truth_area.csv`` with the true area of every frame), and the default
configurations of both simulators (``slide.toml``, ``indent.toml``). Deterministic.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import cv2
import numpy as np
import pandas as pd

from analysis.synthetic import draw_frame
from contactlab.rundir import write_bytes, write_csv, write_json, write_text
from data_samples.model import SampleExperiment, simulate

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
    from adhesion.config import schema as slide_schema
    from fem_indent.config import schema as indent_schema

    write_text(out / "slide.toml", slide_schema().to_toml())
    write_text(out / "indent.toml", indent_schema().to_toml())


if __name__ == "__main__":
    target = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parent
    write_sample(target)
    size = sum(f.stat().st_size for f in target.rglob("*") if f.is_file())
    print(f"wrote the sample experiment to {target} ({size / 1e6:.1f} MB)")
