"""Where the bundled sample experiment and the documented configurations lie (``data_samples``:
data only; how it is made is :mod:`analysis.sample`)."""

from __future__ import annotations

from importlib import resources
from pathlib import Path


def sample_dir() -> Path:
    """The bundled sample's folder, from a clone or an install: frames/, forces.csv,
    calibration.json, truth.json, truth_area.csv and the documented *.toml."""
    return Path(str(resources.files("data_samples")))
