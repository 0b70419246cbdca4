"""The bundled sample experiment and the documented configurations (see the README)."""

from __future__ import annotations

from importlib import resources
from pathlib import Path


def sample_dir() -> Path:
    """This folder, from a clone or an install: frames/, forces.csv, calibration.json, truth, *.toml."""
    return Path(str(resources.files("data_samples")))
