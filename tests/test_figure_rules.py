"""The rules of a figure fit for a paper or a talk (contactlab.figures), checked on every Figure
object the code builds: the demo's four stages (the sample experiment's curves, zoom and area, the
lattice run's time series, maps, sequence and waves, the FE profiles and study, compare.png), the
mu-vs-depth sweep figure and the experiment's friction figures, each walked as it is saved.
Also: the checker catches what it is for, and ``--figure-format`` writes every format asked."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from matplotlib.figure import Figure

from contactlab import figures


def _caught(monkeypatch, build) -> dict[str, Figure]:
    """The figures ``build()`` saves in this process, by file name (children forked off: none)."""
    monkeypatch.setenv("CONTACTLAB_FORK", "0")
    seen: dict[str, Figure] = {}
    with figures.observe(lambda fig, path: seen.__setitem__(Path(path).name, fig)):
        build()
    return seen


def _assert_rules(seen: dict[str, Figure], expected: set[str]) -> None:
    assert expected <= set(seen), f"figures not built: {sorted(expected - set(seen))}"
    found = [p for name, fig in sorted(seen.items()) for p in figures.problems(fig, name)]
    assert not found, f"{len(found)} breaches of the figure rules:\n" + "\n".join(found)


@pytest.fixture(scope="module")
def demo_figures(tmp_path_factory) -> dict[str, Figure]:
    """Every figure of ``contactlab demo``'s stages, run one after the other in this process."""
    from contactlab.registry import demo_stages

    mp = pytest.MonkeyPatch()
    out = tmp_path_factory.mktemp("demo")
    try:
        return _caught(mp, lambda: [s.run(out / s.name, True) for s in demo_stages()])
    finally:
        mp.undo()


def test_every_demo_figure_keeps_the_rules(demo_figures):
    _assert_rules(
        demo_figures,
        {"curves.png", "zoom.png", "area.png", "friction.png", "timeseries.png", "maps.png", "sequence.png",
         "waves.png", "profiles.png", "study_layer-thickness.png", "compare.png"},
    )  # fmt: skip


def test_the_mu_vs_depth_figure_keeps_the_rules(tmp_path, monkeypatch):
    from contactlab.sweep.builtins import _finish_mu

    d = np.linspace(0.0, 3.0, 9)
    fn = 2.0 * (d - 0.9)
    pd.DataFrame(
        {"protocol.indentation": d, "status": "ok", "mu_stationary": 0.3 * np.abs(d) / (d - 0.9), "FN_stationary": fn}
    ).to_csv(tmp_path / "results.csv", index=False)
    seen = _caught(monkeypatch, lambda: _finish_mu(None, tmp_path))
    _assert_rules(seen, {"mu_vs_depth.png"})


def test_the_checker_finds_what_the_rules_forbid():
    fig = Figure(figsize=(4, 3))
    ax = fig.subplots()
    ax.plot([0, 1], [0, 1])
    ax.plot([0, 1], [1, 0])
    ax.imshow(np.eye(3), cmap="jet")
    ax.set_xlabel("time")
    ax.set_title("tiny", fontsize=6)
    found = " ".join(figures.problems(fig))
    for what in ("x axis without", "y axis without", "no legend", "jet", "without a colour bar", "6 pt"):
        assert what in found, (what, found)
    good = Figure(figsize=(4, 3))
    ax = good.subplots()
    ax.plot([0, 1], [0, 1], label="a")
    ax.plot([0, 1], [1, 0], label="b")
    ax.axhline(0.5, color="0.5", gid="guide")
    ax.legend()
    ax.set(xlabel="t (s)", ylabel="F (N)")
    im = ax.imshow(np.eye(3), cmap="viridis", extent=(0, 1, 0, 1))
    good.colorbar(im, ax=ax, label="p (MPa)")
    assert figures.problems(good) == []


def test_figure_format_writes_every_format_asked(tmp_path, monkeypatch, cli):
    monkeypatch.delenv(figures.ENV, raising=False)
    fig = Figure(figsize=(2, 2))
    fig.subplots().plot([0, 1], [0, 1])
    assert figures.save(fig, tmp_path / "a.png") == tmp_path / "a.png"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.png"]
    monkeypatch.setenv(figures.ENV, "svg,pdf")
    assert figures.save(fig, tmp_path / "b.png") == tmp_path / "b.svg"
    assert (tmp_path / "b.svg").read_text().lstrip().startswith("<?xml")
    assert (tmp_path / "b.pdf").read_bytes().startswith(b"%PDF")
    assert not (tmp_path / "b.png").exists()
    bad = cli("frames", "data_samples/frames", "--out", tmp_path / "x", "--figure-format", "png,gif")
    assert bad.returncode == 2 and "gif is not one of png, svg, pdf" in bad.stderr, bad.stderr


def test_figure_format_reaches_the_command(tmp_path, cli):
    from contactlab.samples import sample_dir

    out = tmp_path / "frames"
    done = cli("frames", sample_dir() / "frames", "--px-per-mm", "40", "--out", out, "--figure-format", "png,svg,pdf",
               "--quiet")  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert {p.name for p in out.glob("area.*")} >= {"area.png", "area.svg", "area.pdf"}
    assert json.loads((out / "run.json").read_text())["status"] == "ok"
