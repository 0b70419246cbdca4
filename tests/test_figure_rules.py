"""The rules of a figure fit for a paper or a talk (contactlab.figures), checked on every Figure
object the code builds: the demo's five stages (the sample experiment's curves, zoom, friction
and area, the lattice run's time series, maps, sequence and waves, the FE profiles and study, fit.png,
compare.png) and the mu-vs-depth sweep figure, each walked as it is saved. Also: the checker
catches what it is for, ``--figure-format`` writes every format asked, and the same demo's
report tables give every number its unit and every figure a caption that says what it shows."""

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
def demo_run(tmp_path_factory) -> tuple[Path, dict[str, Figure]]:
    """Every figure of ``contactlab demo``'s stages, run one after the other in this process,
    and the directory they wrote into."""
    from contactlab.registry import demo_stages

    mp = pytest.MonkeyPatch()
    out = tmp_path_factory.mktemp("demo")
    try:
        return out, _caught(mp, lambda: [s.run(out / s.name, True) for s in demo_stages()])
    finally:
        mp.undo()


def test_every_demo_figure_keeps_the_rules(demo_run):
    _assert_rules(
        demo_run[1],
        {"curves.png", "zoom.png", "area.png", "friction.png", "timeseries.png", "maps.png", "sequence.png",
         "waves.png", "profiles.png", "study_layer-thickness.png", "fit.png", "compare.png"},
    )  # fmt: skip


def _is_number(text: str) -> bool:
    try:
        float(str(text).split(",")[0])
    except ValueError:
        return False
    return True


def test_every_number_of_the_demo_report_has_its_unit_and_every_figure_a_caption(demo_run):
    """report.html's rule, on what each demo stage says of itself: a number's unit is in its
    column's header or its row's name (``(-)`` for a dimensionless one), and every figure the
    stage shows has a caption that says what it shows, not its file name."""
    from contactlab.figures import has_unit
    from contactlab.registry import demo_stages

    out, seen = demo_run
    bad = []
    for stage in demo_stages():
        sec = stage.describe(out / stage.name)
        for t in sec.tables:
            assert len(t.columns) >= 2 and all(len(r) == len(t.columns) for r in t.rows), t.title
            for r in t.rows:
                for head, value in zip(t.columns[1:], r[1:], strict=True):
                    if _is_number(value) and not (has_unit(r[0]) or has_unit(head)) and t.kind == "physics":
                        bad.append(f"{stage.name}: {t.title}: {r[0]!r} = {value} without a unit")
        for name in {p.name for p in (out / stage.name).rglob("*.png") if p.name in seen}:
            cap = sec.captions.get(name, "")
            if len(cap.split()) < 8 or name in cap:
                bad.append(f"{stage.name}: {name} has no caption saying what it shows ({cap!r})")
    assert not bad, "\n".join(bad)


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


def test_the_curves_figures_keep_the_rules_in_lattice_units_and_without_snapshots(tmp_path, monkeypatch):
    """The curves figures of a lattice run (its units on every axis) and a zoom without change
    snapshots, from the sample's force log (the labels are what is checked)."""
    from analysis.curves import compute_curves
    from analysis.figures import figure2, figure3, friction_figure
    from contactlab.samples import sample_dir

    d = sample_dir()
    curves, s = compute_curves(pd.read_csv(d / "forces.csv"), pd.read_csv(d / "truth_area.csv")[["t_s", "area_mm2"]])

    def build():
        figure2([("run", curves, s)], tmp_path / "curves.png", lattice_units=True)
        friction_figure([("run", curves, s)], tmp_path / "friction.png", lattice_units=True)
        figure3(curves, tmp_path / "zoom.png", summary=s)

    _assert_rules(_caught(monkeypatch, build), {"curves.png", "friction.png", "zoom.png"})
