"""The driver: resume reproduces the uninterrupted series; a non-finite state stops with its step and node;
a mirror-symmetric half or quarter gives the whole lattice's series."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from adhesion import run_slide
from adhesion.config import schema
from contactlab.errors import RunFailure

SMALL = [
    "lattice.nx=48",
    "lattice.ny=40",
    "ball.radius=12",
    "protocol.slide_distance=4",
    "protocol.hold_time=2",
    "protocol.approach_time=5",
    "lattice.temperature=0.005",
    "ball.adhesion_energy=0.3",
    "ball.detach_force=0.6",
    "run.snapshot_every=100",
    "run.checkpoint_every=600",
    "protocol.pull_off_height=2",
    "protocol.indentation=0.8",
]


@pytest.mark.parametrize("extra", [[], ["ball.glue_interval=0.35"]], ids=["every-step", "every-7-steps"])
def test_resume_reproduces_the_uninterrupted_series(tmp_path, extra):
    """Also with eq. (8) checked every 7 steps: the checkpoint at step 900 falls between two checks."""
    cfg = schema().load(None, SMALL + extra)
    full = run_slide(cfg, out_dir=tmp_path / "a")
    part = run_slide(cfg, out_dir=tmp_path / "b", stop_after_steps=900)
    assert not part.complete and part.summary["steps"] == 900
    assert (tmp_path / "b" / "checkpoint.npz").exists()
    rest = run_slide(None, out_dir=tmp_path / "b", resume=tmp_path / "b")
    assert rest.complete
    pd.testing.assert_frame_equal(full.timeseries, rest.timeseries, check_exact=True)
    assert len(full.snapshots) == len(rest.snapshots)
    for a, b in zip(full.snapshots, rest.snapshots, strict=True):
        assert np.array_equal(a["uz"], b["uz"]) and np.array_equal(a["glued"], b["glued"])
    assert full.probe["vx"].shape == (len(full.timeseries), 48)
    for f in ("t", "phase", "step", "x", "vx", "vz"):
        assert np.array_equal(full.probe[f], rest.probe[f]), f"line probe {f} after resume"
    assert np.abs(full.probe["vx"]).max() > 0
    assert full.summary["A_adh_max"] > 0, "the run glued nodes"
    assert set(full.timeseries["phase"]) == {"approach", "hold", "slide", "return", "pull_off"}


def test_a_checkpoint_from_before_ball_release_resumes_with_the_rule_it_ran_with(tmp_path):
    """Checkpoints written before ball.release existed glued by eq. (8)'s displacement."""
    cfg = schema().load(None, [*SMALL, "ball.release=displacement"])
    full = run_slide(cfg, out_dir=tmp_path / "a")
    run_slide(cfg, out_dir=tmp_path / "b", stop_after_steps=900)
    ck = tmp_path / "b" / "checkpoint.npz"
    with np.load(ck, allow_pickle=False) as z:
        arrs = {k: z[k] for k in z.files}
    text = str(arrs["config_toml"])
    assert 'release = "displacement"' in text
    arrs["config_toml"] = np.array(text.replace('release = "displacement"\n', ""))
    assert "release" not in str(arrs["config_toml"])
    np.savez(ck, **arrs)
    rest = run_slide(None, out_dir=tmp_path / "b", resume=tmp_path / "b")
    assert rest.config.get("ball.release") == "displacement"
    pd.testing.assert_frame_equal(full.timeseries, rest.timeseries, check_exact=True)


def test_non_finite_state_stops_naming_step_and_node(tmp_path):
    """An Inf planted in a checkpoint: the resumed run stops at its first step, names the node,
    keeps the series and leaves the last good state (the planted one) in checkpoint.npz."""
    cfg = schema().load(None, SMALL)
    run_slide(cfg, out_dir=tmp_path, stop_after_steps=300)
    ck = tmp_path / "checkpoint.npz"
    with np.load(ck) as z:
        d = {k: z[k] for k in z.files}
    NX = 48 + 2
    n = 7 * NX + 11  # node (i, j) = (10, 6) of the layer
    d["state_u"][2, n] = np.inf
    np.savez(ck, **d)
    with pytest.raises(
        RunFailure,
        match=r"non-finite state at step 301 \(t = 15.05\) at node \(i, j, k\) = "
        r"\((9|10|11), [567], 0\)",
    ):  # the planted node or a neighbour it reached
        run_slide(None, out_dir=tmp_path, resume=tmp_path)
    from adhesion.checkpoint import read_checkpoint

    _, st, rows, _, _ = read_checkpoint(ck)
    assert int(st["step"]) == 300 and len(rows) == 16


def test_float32_runs_and_is_close_to_float64():
    cfg = schema().load(None, SMALL + ["lattice.temperature=0.0", "protocol.pull_off=false", "protocol.return=false"])
    a = run_slide(cfg).timeseries
    b = run_slide(cfg.replace({"run.precision": "float32"})).timeseries
    hold = a["phase"] == "hold"
    assert np.allclose(a.loc[hold, "FN"], b.loc[hold, "FN"], rtol=1e-3, atol=1e-3)


def test_float32_central_block_indents_like_float64():
    """The central block computes its tensions in the state's precision: in float32 the force of
    a small block (32 x 32 x 8, R = 20) at d = 1 and d = 2 within 1e-4 of float64 (measured
    6e-7 and 2e-7; float32 resolves strains to about 1e-7)."""
    from adhesion.hertz import indentation_overrides

    for d in (1.0, 2.0):
        over = {**indentation_overrides(32, 8, d, hold_time=20.0), "ball.radius": 20.0}
        cfg = schema().defaults().replace(over)
        a = run_slide(cfg).timeseries
        b = run_slide(cfg.replace({"run.precision": "float32"})).timeseries
        fa, fb = a["FN"].iloc[-1], b["FN"].iloc[-1]
        assert fa > 0 and fb == pytest.approx(fa, rel=1e-4)


#: a symmetric slide (T = 0, the ball on the centre line between two rows) with gluing by force
SYMMETRIC = {
    "lattice.nx": 60,
    "lattice.ny": 40,
    "ball.radius": 20.0,
    "protocol.slide_distance": 10.0,
    "lattice.thermostat": "none",
    "run.sample_every": 20,
    "run.snapshot_every": 0,
}


@pytest.mark.parametrize("release", ["force", "displacement"])
def test_mirrored_half_gives_the_whole_lattices_slide(release):
    """lattice.symmetry = 'y' on ny/2 rows against the whole layer: the same forces, areas and ball
    path (to 1e-9; the gluing decisions do not depend on the loop order, so the whole stays
    symmetric), with Fy = 0."""
    whole = run_slide(schema().defaults().replace({**SYMMETRIC, "ball.release": release})).timeseries
    half = run_slide(
        schema().defaults().replace({**SYMMETRIC, "ball.release": release, "lattice.ny": 20, "lattice.symmetry": "y"})
    ).timeseries
    assert whole["A_adh"].max() > 20  # the gluing is on
    for col in ("Fx", "FN", "A", "A_adh", "X", "Z"):
        scale = max(float(whole[col].abs().max()), 1.0)
        np.testing.assert_allclose(half[col], whole[col], rtol=0, atol=1e-9 * scale, err_msg=col)
    assert np.all(half["Fy"] == 0) and half["Y"].eq(-0.5).all()


def test_mirrored_quarter_gives_the_whole_blocks_indentation():
    """lattice.symmetry = 'xy' on a quarter of a central block under the ball: FN, A and Z of the whole."""
    cfg = {
        "lattice.geometry": "block",
        "lattice.springs": "central",
        "lattice.k2": 1.0,
        "lattice.nz": 8,
        "lattice.thermostat": "none",
        "ball.radius": 20.0,
        "ball.adhesion_energy": 0.0,
        "ball.detach_force": 0.0,
        "ball.repulsion_length": 0.02,
        "protocol.slide_distance": 0.0,
        "protocol.hold_time": 20.0,
        "protocol.pull_off": False,
        "run.dt": 0.1,
        "run.sample_every": 20,
        "run.snapshot_every": 0,
    }
    whole = run_slide(schema().defaults().replace({**cfg, "lattice.nx": 24, "lattice.ny": 24})).timeseries
    quarter = run_slide(
        schema().defaults().replace({**cfg, "lattice.nx": 12, "lattice.ny": 12, "lattice.symmetry": "xy"})
    ).timeseries
    assert whole["FN"].iloc[-1] > 10
    for col in ("FN", "A", "Z"):
        np.testing.assert_allclose(quarter[col], whole[col], rtol=0, atol=1e-9 * float(whole[col].abs().max()))
    assert np.all(quarter[["Fx", "Fy"]].to_numpy() == 0)


def test_depth_comparison_has_one_row_per_depth_with_each_runs_summary(tmp_path):
    """adhesion.depths.compare: a row per d holding that run's summary values (A_adh_stationary
    included), each run saved in its own directory, and the larger d the larger contact."""
    from adhesion.depths import ROW_KEYS, compare

    cfg = schema().load(None, SMALL + ["run.checkpoint_every=0", "run.snapshot_every=0", "run.figures=false"])
    table, results = compare(cfg, [0.4, 1.2], tmp_path)
    assert list(table["d"]) == [0.4, 1.2]
    assert list(table.columns) == ["d", *ROW_KEYS]
    for _, row in table.iterrows():
        summary = results[row["d"]].summary
        assert row["A_adh_stationary"] == pytest.approx(summary["A_adh_stationary"], rel=1e-12)
        assert row["tau_stationary"] == pytest.approx(summary["tau_stationary"], rel=1e-12)
        assert (tmp_path / f"d{row['d']:g}" / "summary.json").is_file()
    assert table["A_stationary"].iloc[1] > table["A_stationary"].iloc[0]
    assert 0 < table["A_adh_stationary"].iloc[0] <= table["A_stationary"].iloc[0]


@pytest.mark.parametrize("fork", ["1", "0"])
def test_the_snapshot_figures_drawn_as_the_slide_ends_are_the_finished_runs(monkeypatch, tmp_path, fork):
    """`contactlab slide` draws maps.png and sequence.png as the slide ends, while the return and the
    pull-off run: byte for byte the figures the finished run draws (run_slide(...).save)."""
    import contactlab
    from adhesion import outputs
    from adhesion.simulation import SLIDE

    monkeypatch.setenv("CONTACTLAB_FORK", fork)
    cfg = schema().defaults().replace({**SYMMETRIC, "run.snapshot_every": 200})
    calls = []
    if fork == "0":  # here, in this process: the early path is seen taken
        real = outputs.draw_snapshot_figures
        monkeypatch.setattr(outputs, "draw_snapshot_figures", lambda *a: calls.append(a[-1]) or real(*a))
    contactlab.execute(SLIDE, cfg, tmp_path / "early")
    run_slide(cfg).save(tmp_path / "late")
    if fork == "0":
        assert calls == [tmp_path / "early"]
    for name in outputs.SNAPSHOT_FIGURES:
        assert (tmp_path / "early" / name).read_bytes() == (tmp_path / "late" / name).read_bytes(), name
