"""The bundled sample experiment: present, small, consistent with its truth, reproducible."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from analysis.sample import sample_dir, write_sample


def test_sample_is_complete_and_small():
    root = sample_dir()
    frames = sorted((root / "frames").glob("t_*.jpg"))
    assert 90 <= len(frames) <= 110
    for name in ("forces.csv", "calibration.json", "truth.json", "truth_area.csv", "slide.toml", "indent.toml"):
        assert (root / name).is_file(), name
    size = sum(f.stat().st_size for f in root.rglob("*") if f.is_file())
    assert size < 10e6, f"sample is {size / 1e6:.1f} MB"


def test_force_log_is_1hz_with_contract_columns():
    forces = pd.read_csv(sample_dir() / "forces.csv")
    assert list(forces.columns) == ["t_s", "Fx_N", "Fy_N", "Fz_N"]
    assert np.allclose(np.diff(forces["t_s"]), 1.0)


def test_truth_area_matches_model_area():
    truth = pd.read_csv(sample_dir() / "truth_area.csv")
    contact = truth["model_area_mm2"] > 1.0
    rel = (truth.loc[contact, "area_mm2"] / truth.loc[contact, "model_area_mm2"] - 1).abs()
    assert rel.max() < 0.02, f"drawn spots differ from the model area by up to {rel.max():.3f}"


def test_bundled_configs_are_the_defaults():
    from adhesion.config import schema as slide_schema
    from fem_indent.config import schema as indent_schema

    for name, schema in (("slide.toml", slide_schema()), ("indent.toml", indent_schema())):
        assert schema.load(sample_dir() / name) == schema.defaults(), f"{name}: rerun python -m analysis.sample"


def test_generator_is_deterministic(tmp_path: Path):
    write_sample(tmp_path)
    root = sample_dir()
    assert (tmp_path / "forces.csv").read_text() == (root / "forces.csv").read_text()
    assert json.loads((tmp_path / "truth.json").read_text()) == json.loads((root / "truth.json").read_text())
    pd.testing.assert_frame_equal(pd.read_csv(tmp_path / "truth_area.csv"), pd.read_csv(root / "truth_area.csv"))
