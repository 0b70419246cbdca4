"""`contactlab demo` end to end on the sample experiment: the analysis recovers the model's truth."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import pytest

from analysis.sample import sample_dir
from contactlab.demo import run_demo


@pytest.fixture(scope="module")
def experiment(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("demo")
    reports = run_demo(out, quiet=True, only=("experiment",))
    assert [r.status for r in reports] == ["ok"], reports[0].message
    assert (out / "report.html").is_file()
    return out / "experiment"


def test_report_lists_the_experiment_figures(experiment: Path):
    html = (experiment.parent / "report.html").read_text()
    assert "curves/curves.png" in html and "frames/area.png" in html


def test_frame_areas_match_the_truth(experiment: Path):
    area = pd.read_csv(experiment / "frames" / "area.csv")
    truth = pd.read_csv(sample_dir() / "truth_area.csv")
    merged = area.merge(truth, on="t_s", suffixes=("", "_true"))
    assert len(merged) == len(truth) and merged["ok"].all()
    empty = merged["area_px_true"] == 0
    assert (merged.loc[empty, "area_px"] == 0).all(), "frames without contact must give 0"
    big = merged["area_px_true"] > 5000
    rel = (merged["area_px"] / merged["area_px_true"] - 1).abs()
    assert rel[big].max() < 0.01, f"area error up to {rel[big].max():.4f} on spots > 5000 px"
    mid = (merged["area_px_true"] > 500) & ~big
    assert (rel[mid] < 0.03).all(), f"area error up to {rel[mid].max():.4f} on spots of 500-5000 px"


def test_landmarks_match_the_truth(experiment: Path):
    summary = json.loads((experiment / "curves" / "summary.json").read_text())
    truth = json.loads((sample_dir() / "truth.json").read_text())
    for tau0 in summary["tau0_MPa"]:
        assert abs(abs(tau0) / truth["tau0_MPa"]["slide"] - 1) < 0.02, f"tau0 {tau0} vs {truth['tau0_MPa']}"
    assert abs(summary["stiction_time_s"] - truth["stiction_time_s"]) <= 5
    assert abs(summary["reversal_times_s"][0] - truth["reversal_times_s"][0]) <= 5
    assert all(summary["stick_slip"]), "the sample has a stick-slip sawtooth in both sliding phases"


def test_a_signal_keeps_the_stages_done_and_says_what_is_left(tmp_path, monkeypatch):
    """SIGINT/SIGTERM during the demo: report.html keeps the stages done, and the message names
    the stages not done and how to run them (here one after the other: CONTACTLAB_FORK=0)."""
    import signal

    from contactlab import demo as D
    from contactlab.commands import DemoStage
    from contactlab.errors import Interrupted

    def ok(out_dir, quiet):
        return []

    def stopped(out_dir, quiet):
        raise Interrupted(signal.SIGTERM)

    stages = [DemoStage("one", "first", ok, "s.json", 1), DemoStage("two", "second", stopped, "s.json", 2),
              DemoStage("three", "third", ok, "s.json", 3)]  # fmt: skip
    monkeypatch.setattr(D, "demo_stages", lambda: stages)
    monkeypatch.setenv("CONTACTLAB_FORK", "0")
    with pytest.raises(Interrupted) as caught:
        D.run_demo(tmp_path, quiet=True)
    assert caught.value.signum == signal.SIGTERM
    assert "stages done: one; not done: two, three" in str(caught.value)
    assert "--only two --only three" in str(caught.value)
    assert "first" in (tmp_path / "report.html").read_text()


def test_samples_writes_the_bundled_files(tmp_path):
    """`contactlab samples --out DIR`: what a wheel user needs for the README's examples."""
    from contactlab.cli import main

    out = tmp_path / "s"
    assert main(["samples", "--out", str(out), "--quiet"]) == 0
    for name in ("forces.csv", "calibration.json", "truth.json", "slide.toml", "indent.toml", "sweep_indent.toml"):
        assert (out / name).read_bytes() == (sample_dir() / name).read_bytes(), name
    assert len(list((out / "frames").glob("t_*.jpg"))) == len(list((sample_dir() / "frames").glob("t_*.jpg")))
    assert not list(out.rglob("*.py")), "the sample's folder holds data only"
    info = json.loads((out / "run.json").read_text())
    assert info["status"] == "ok" and "forces.csv" in info["owned_files"]
