"""The fit of the bundled sample experiment, as ``contactlab demo``'s fit stage runs it (docs/fit.md,
"On the bundled sample").

The stage (``fem_indent/registration.py``) runs ``contactlab fit`` itself, as a user types it, on
the sample's force log and its area log: the lab sphere (radius and nu from the sample's
calibration) on the lab's bonded rubber layer (``fem_indent.lab_sphere_config``'s thickness), the
depth from the calibration's approach speed and depth, the data window ending before the slide.
"""

from __future__ import annotations

import json
from pathlib import Path


def sample_argv(sample: Path, out_dir: Path) -> list[str]:
    """``contactlab fit``'s arguments for the sample folder ``sample`` (forces.csv, truth_area.csv,
    calibration.json, truth.json: the slide's start) into ``out_dir``."""
    from fem_indent import lab_sphere_config

    cal = json.loads((sample / "calibration.json").read_text())
    slide_s = float(json.loads((sample / "truth.json").read_text())["phase_start_s"]["slide"])
    thickness_mm = float(lab_sphere_config().geometry.depth)
    return [
        "fit", str(sample / "forces.csv"), "--area", str(sample / "truth_area.csv"),
        "--radius", f"{cal['radius_mm']:g}", "--thickness", f"{thickness_mm:g}", "--nu", f"{cal['poisson']:g}",
        "--speed", f"{cal['velocity_mm_per_s']:g}", "--depth", f"{cal['depth_mm']:g}", "--until", f"{slide_s - 1:g}",
        "--out", str(out_dir),
    ]  # fmt: skip
