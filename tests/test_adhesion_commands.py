"""`contactlab slide`: outputs, exit codes, SIGTERM checkpoint and --resume."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time

import pandas as pd

SMALL = [
    "--set",
    "lattice.nx=48",
    "--set",
    "lattice.ny=40",
    "--set",
    "ball.radius=12",
    "--set",
    "protocol.slide_distance=4",
    "--set",
    "protocol.hold_time=2",
    "--set",
    "protocol.approach_time=5",
    "--set",
    "ball.adhesion_energy=0.3",
    "--set",
    "run.snapshot_every=400",
    "--set",
    "protocol.pull_off_height=2",
    "--set",
    "protocol.indentation=0.8",
]


def test_slide_writes_the_contract_outputs(cli, tmp_path):
    out = tmp_path / "run"
    r = cli("slide", "--out", out, "--quiet", *SMALL, "--set", "run.movie=true")
    assert r.returncode == 0, r.stderr
    for name in (
        "config.toml",
        "run.json",
        "timeseries.csv",
        "snapshots.npz",
        "waves.npz",
        "summary.json",
        "timeseries.png",
        "waves.png",
        "maps.png",
        "sequence.png",
        "movie.mp4",
        "checkpoint.npz",
    ):
        assert (out / name).exists(), name
    ts = pd.read_csv(out / "timeseries.csv")
    assert list(ts.columns[:12]) == ["t", "phase", "X", "Y", "Z", "Fx", "Fy", "FN", "A", "A_adh", "tau", "mu"]
    s = json.loads((out / "summary.json").read_text())
    for k in ("tau_stationary", "mu_stationary", "Fx_peak", "A_max", "pull_off_force", "steps", "node_steps_per_s"):
        assert k in s
    assert s["pull_off_force"] > 0 and s["Fx_peak"] > 0


def test_bad_dt_exits_2_naming_the_limit(cli, tmp_path):
    r = cli("slide", "--out", tmp_path / "x", "--set", "run.dt=0.9")
    assert r.returncode == 2
    assert "run.dt = 0.9" in r.stderr and "stability limit" in r.stderr and "<= 0.63" in r.stderr


def test_sigterm_checkpoints_and_resume_continues_the_same_series(cli, tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    longer = [*SMALL, "--set", "protocol.slide_distance=8", "--set", "run.checkpoint_every=400"]
    r = cli("slide", "--out", a, "--quiet", *longer)
    assert r.returncode == 0, r.stderr
    proc = subprocess.Popen(
        [sys.executable, "-m", "analysis", "slide", "--out", str(b), "--quiet", *longer],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    t0 = time.time()
    while time.time() - t0 < 120 and not (b / "checkpoint.npz").exists():  # the loop is running
        time.sleep(0.05)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 128 + signal.SIGTERM, err
    assert "interrupted (SIGTERM): stopped at step" in err and f"--resume {b} --out {b} --force" in err, err
    assert (b / "checkpoint.npz").exists() and (b / "timeseries.csv").exists()
    part = pd.read_csv(b / "timeseries.csv")
    r = cli("slide", "--out", b, "--force", "--resume", b, "--quiet")
    assert r.returncode == 0, r.stderr
    full = pd.read_csv(a / "timeseries.csv")
    res = pd.read_csv(b / "timeseries.csv")
    assert len(part) < len(res)
    pd.testing.assert_frame_equal(full, res, check_exact=True)
