"""`contactlab slide`: absurd values and bad --resume refused in one line before any directory is
touched; SIGINT and SIGTERM keep the series, name the signal and the step, and say how to go on."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time

import pytest
from refusals import assert_refused, fake_run_dir, fingerprint, run

SMALL = ["lattice.nx=48", "lattice.ny=40", "ball.radius=12", "protocol.slide_distance=8", "protocol.hold_time=2",
         "protocol.approach_time=5", "run.snapshot_every=400", "protocol.pull_off_height=2",
         "protocol.indentation=0.8", "run.checkpoint_every=400"]  # fmt: skip
SMALL_ARGS = [a for item in SMALL for a in ("--set", item)]

REFUSED = [
    ("lattice.temperature=1e300", ["lattice.temperature", "[0, 100]"]),
    ("ball.repulsion_energy=1e300", ["ball.repulsion_energy", "1000"]),
    ("ball.adhesion_energy=1e300", ["ball.adhesion_energy", "1000"]),
    ("ball.repulsion_length=1e-300", ["ball.repulsion_length", "0.01"]),
    ("ball.adhesion_length=1e-300", ["ball.adhesion_length", "0.01"]),
    ("ball.work_of_adhesion=1e300", ["ball.work_of_adhesion", "10"]),
    ("ball.interaction_range=1e-300", ["ball.interaction_range", "0.01"]),
    ("ball.glue_interval=1e300", ["ball.glue_interval", "1000000"]),
    ("ball.mass=1e-300", ["ball.mass", "stability limit of the ball"]),
    ("ball.drive_stiffness=1e300", ["ball.drive_stiffness", "stability limit of the ball"]),
    ("protocol.velocity=1e300", ["protocol.velocity", "per step"]),
    ("protocol.velocity=inf", ["protocol.velocity", "(0, inf)"]),
    ("protocol.start_gap=1e300", ["protocol.approach_time", "start_gap", "per step"]),
    ("protocol.approach_time=1e-300", ["protocol.approach_time", "per step"]),
    ("protocol.pull_off_velocity=1e300", ["protocol.pull_off_velocity", "per step"]),
    ("run.dt=1e-300", ["run.dt", "steps"]),
    ("lattice.k1=nan", ["lattice.k1"]),
    ("lattice.nx=ten", ["lattice.nx"]),
]


@pytest.mark.parametrize(("item", "needles"), REFUSED, ids=[r[0] for r in REFUSED])
def test_refused_in_one_line_and_an_old_run_kept(tmp_path, capsys, item, needles):
    out = tmp_path / "old"
    before = fake_run_dir(out, "slide")
    code, err = run(capsys, "slide", *SMALL_ARGS, "--set", item, "--out", out, "--force", "--quiet")
    assert_refused(code, err, *needles)
    assert fingerprint(out) == before


def test_an_enormous_lattice_is_refused_with_its_memory(tmp_path, capsys):
    args = ['lattice.geometry="block"', "lattice.nx=8192", "lattice.ny=8192", "lattice.nz=4096"]
    code, err = run(capsys, "slide", *[a for i in args for a in ("--set", i)], "--out", tmp_path / "o", "--quiet")
    assert_refused(code, err, "lattice.nx", "GiB")
    assert not (tmp_path / "o").exists()


def _resume_dir(tmp_path, content: bytes | None):
    d = tmp_path / "old"
    d.mkdir()
    if content is not None:
        (d / "checkpoint.npz").write_bytes(content)
    (d / "run.json").write_text("{}\n")
    return d


RESUME = [
    (b"", [], ["checkpoint.npz", "cannot be read"]),
    (b"PK\x03\x04 truncated", [], ["checkpoint.npz", "cannot be read"]),
    (bytes(range(256)) * 4, [], ["checkpoint.npz", "cannot be read"]),
    (None, [], ["no checkpoint.npz"]),
    (b"", ["--set", "lattice.nx=64"], ["--resume", "--set", "cannot change it"]),
    (b"", ["CONFIG"], ["--resume", "CONFIG", "cannot change it"]),
]


@pytest.mark.parametrize(("content", "extra", "needles"), RESUME, ids=["empty", "truncated", "garbage", "none",
                                                                       "with-set", "with-config"])  # fmt: skip
def test_a_bad_resume_is_refused_before_any_directory_is_touched(tmp_path, capsys, content, extra, needles):
    d = _resume_dir(tmp_path, content)
    before = fingerprint(d)
    if extra == ["CONFIG"]:
        (tmp_path / "c.toml").write_text("[lattice]\nnx = 64\n")
        extra = [str(tmp_path / "c.toml")]
    new = tmp_path / "new"
    code, err = run(capsys, "slide", *extra, "--resume", d, "--out", new, "--quiet")
    assert_refused(code, err, *needles)
    assert not new.exists() and fingerprint(d) == before
    code, err = run(capsys, "slide", *extra, "--resume", d, "--out", d, "--force", "--quiet")
    assert_refused(code, err, *needles)
    assert fingerprint(d) == before, "a refused resume in place changed the run"


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_signal_keeps_the_series_and_says_how_to_go_on(tmp_path, sig):
    out = tmp_path / "run"
    proc = subprocess.Popen([sys.executable, "-m", "contactlab", "slide", *SMALL_ARGS, "--out", str(out), "--quiet"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)  # fmt: skip
    deadline = time.monotonic() + 180
    while not (out / "checkpoint.npz").exists() and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.05)  # the first checkpoint is written: the time loop is running
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=180)
    name = signal.Signals(sig).name
    assert proc.returncode == 128 + sig, err
    first = err.strip().splitlines()[0]
    assert first.startswith(f"contactlab slide: interrupted ({name}): stopped at step "), err
    assert f"go on with: contactlab slide --resume {out} --out {out} --force" in first and "Traceback" not in err
    info = json.loads((out / "run.json").read_text())
    assert info["signal"] == name and info["status"] == "interrupted" and info["exit_code"] == 128 + sig
    assert (out / "timeseries.csv").is_file() and (out / "checkpoint.npz").is_file()
    assert "nx = 48" in (out / "config.toml").read_text()
