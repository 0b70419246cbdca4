"""`contactlab slide`: absurd values and bad --resume refused in one line before any directory is
touched; SIGINT and SIGTERM keep the series, name the signal and the step, and say how to go on."""

from __future__ import annotations

import json
import shutil
import signal
import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pytest
from refusals import assert_refused, fake_run_dir, fingerprint, run

from contactlab.cli import main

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


# ------------------------------------------------------------------ hand-edited checkpoints (issue 30)
#: every field write_checkpoint writes (a test below checks that a real checkpoint has exactly these)
CHECKPOINT_FIELDS = [
    *(f"state_{k}" for k in ("u", "v", "ball", "glue", "gs", "fball", "step", "done")),
    "config_toml",
    "rows",
    "row_phase",
    "snap_meta",
    *(f"snap_{f}" for f in ("ux", "uy", "uz", "vx", "vy", "vz", "glued", "contact", "mu_local", "fx_local",
                            "fz_local", "pz", "ball_xyz")),
    "probe_vx",
    "probe_vz",
]  # fmt: skip
#: fields a checkpoint written before they existed lacks (documented: made up, or NaN probe rows)
OPTIONAL = {"snap_pz", "snap_ball_xyz"}
STOP = 1200  # the step the saved run stopped at (run.sample_every = 20, run.snapshot_every = 400)


@pytest.fixture(scope="module")
def saved_run(tmp_path_factory):
    """A run directory as an interrupted `contactlab slide` leaves it: checkpoint.npz at step
    STOP, config.toml and run.json."""
    from adhesion import run_slide
    from adhesion.config import schema

    d = tmp_path_factory.mktemp("saved") / "run"
    cfg = schema().load(None, SMALL)
    run_slide(cfg, out_dir=d, stop_after_steps=STOP)
    (d / "config.toml").write_text(cfg.to_toml())
    (d / "run.json").write_text('{"command": "slide", "status": "interrupted"}\n')
    return d


def _arrays(run_dir) -> dict:
    with np.load(run_dir / "checkpoint.npz", allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


def _edited(tmp_path, saved_run, edit) -> object:
    """A copy of the saved run whose checkpoint ``edit(arrays)`` changed (in place, or returned)."""
    d = tmp_path / "old"
    shutil.copytree(saved_run, d)
    arrs = _arrays(d)
    arrs = edit(arrs) or arrs
    with open(d / "checkpoint.npz", "wb") as fh:
        np.savez(fh, **arrs)
    return d


def _assert_resume_refused(capsys, tmp_path, d, *needles: str) -> None:
    """--resume d into a new directory and in place: refused in one line naming checkpoint.npz
    (or config.toml) and the needles, nothing written anywhere."""
    before = fingerprint(d)
    new = tmp_path / "new"
    code, err = run(capsys, "slide", "--resume", d, "--out", new, "--quiet")
    assert_refused(code, err, *needles)
    assert "internal error" not in err and str(d) in err
    assert not new.exists() and fingerprint(d) == before
    code, err = run(capsys, "slide", "--resume", d, "--out", d, "--force", "--quiet")
    assert_refused(code, err, *needles)
    assert fingerprint(d) == before, "a refused resume in place changed the run"


def test_checkpoint_fields_are_the_ones_the_tests_edit(saved_run):
    assert sorted(_arrays(saved_run)) == sorted(CHECKPOINT_FIELDS)


def test_checkpoint_unedited_resumes_to_the_end(saved_run, tmp_path, capsys):
    d = shutil.copytree(saved_run, tmp_path / "old")
    code, err = run(capsys, "slide", "--resume", d, "--out", tmp_path / "new", "--quiet")
    assert code == 0, err
    ts = pd.read_csv(tmp_path / "new" / "timeseries.csv")
    assert list(ts["step"][: STOP // 20 + 1]) == list(range(0, STOP + 1, 20)) and ts["step"].is_monotonic_increasing
    assert json.loads((tmp_path / "new" / "run.json").read_text())["status"] == "ok"


def _drop(name):
    def edit(a):
        del a[name]

    return edit


def _reshaped(name):
    def edit(a):
        v = a[name]
        a[name] = np.array([v[()], v[()]]) if v.ndim == 0 else np.concatenate([v, v[..., -1:]], axis=-1)

    return edit


def _retyped(name):
    def edit(a):
        v = a[name]
        if v.dtype.kind == "f":
            a[name] = np.nan_to_num(v).astype(np.int64)
        elif v.dtype.kind in "iu":
            a[name] = v.astype(np.float64)
        elif v.dtype.kind == "b":
            a[name] = v.astype(np.int64)
        else:  # the configuration's text
            a[name] = np.array(str(v).encode())

    return edit


@pytest.mark.parametrize("field", CHECKPOINT_FIELDS)
def test_checkpoint_a_missing_field_is_named(field, saved_run, tmp_path, capsys):
    d = _edited(tmp_path, saved_run, _drop(field))
    if field in OPTIONAL:  # a checkpoint from before the field existed: documented, made up
        from adhesion.checkpoint import read_checkpoint

        _, _, rows, snaps, _ = read_checkpoint(d / "checkpoint.npz")
        assert len(rows) == STOP // 20 + 1 and len(snaps) == STOP // 400 + 1
        return
    _assert_resume_refused(capsys, tmp_path, d, "checkpoint.npz", field, "missing")


@pytest.mark.parametrize("field", CHECKPOINT_FIELDS)
def test_checkpoint_a_field_of_the_wrong_shape_is_named(field, saved_run, tmp_path, capsys):
    d = _edited(tmp_path, saved_run, _reshaped(field))
    _assert_resume_refused(capsys, tmp_path, d, "checkpoint.npz", field, "shape")


@pytest.mark.parametrize("field", CHECKPOINT_FIELDS)
def test_checkpoint_a_field_of_the_wrong_dtype_is_named(field, saved_run, tmp_path, capsys):
    d = _edited(tmp_path, saved_run, _retyped(field))
    _assert_resume_refused(capsys, tmp_path, d, "checkpoint.npz", field, "dtype")


def _set(name, value):
    def edit(a):
        a[name] = np.asarray(value, dtype=a[name].dtype)

    return edit


def _series(keep):
    """rows, row_phase and the probe rows taken (consistently) at the indices keep(n)."""

    def edit(a):
        idx = keep(len(a["rows"]))
        for k in ("rows", "row_phase", "probe_vx", "probe_vz"):
            a[k] = a[k][idx]

    return edit


def _poke(name, index, value):
    def edit(a):
        a[name] = a[name].copy()
        a[name][index] = value

    return edit


def _config(old, new):
    def edit(a):
        text = str(a["config_toml"])
        assert old in text
        a["config_toml"] = np.array(text.replace(old, new))

    return edit


VALUES = [
    # (id, edit, what the one line names)
    ("step-negative", _set("state_step", -5), ["state_step", "-5", "out of range"]),
    ("step-huge", _set("state_step", 10**9), ["state_step", "1000000000", "out of range"]),
    ("step-1e9", lambda a: {**a, "state_step": np.array(1e9)}, ["state_step", "float64"]),
    ("step-past-the-series", _set("state_step", STOP + 20), ["state_step", "does not follow"]),
    ("step-before-the-series", _set("state_step", STOP - 20), ["state_step", "does not follow"]),
    ("step-zero", _set("state_step", 0), ["state_step", "does not follow"]),
    ("done-mid-run", _set("state_done", True), ["state_done", f"step {STOP}"]),
    ("series-truncated", _series(lambda n: np.arange(n - 5)), ["state_step", "rows"]),
    ("series-repeated", _series(lambda n: np.r_[np.arange(n), n - 3, n - 2, n - 1]), ["rows", "step"]),
    ("series-row-twice", _series(lambda n: np.r_[np.arange(30), np.arange(29, n)]), ["rows", "row 30"]),
    ("series-row-gone", _series(lambda n: np.r_[np.arange(30), np.arange(31, n)]), ["rows", "row 30"]),
    ("series-time", _poke("rows", (12, 0), 99.0), ["rows", "row 12", "run.dt"]),
    ("phase-out-of-range", _poke("row_phase", 7, 9), ["row_phase", "row 7"]),
    ("phase-wrong", _poke("row_phase", 0, 2), ["row_phase", "row 0"]),
    ("glue-two", _poke("state_glue", 100, 2), ["state_glue", "holds 2"]),
    ("glue-negative", _poke("state_glue", 5, -1), ["state_glue", "holds -1"]),
    ("u-nan", _poke("state_u", (2, 300), np.nan), ["state_u", "non-finite"]),
    ("v-inf", _poke("state_v", (0, 10), np.inf), ["state_v", "non-finite"]),
    ("ball-nan", _poke("state_ball", 2, np.nan), ["state_ball", "non-finite"]),
    ("gs-inf", _poke("state_gs", (1, 40), -np.inf), ["state_gs", "non-finite"]),
    ("fball-nan", _poke("state_fball", 0, np.nan), ["state_fball", "non-finite"]),
    ("snapshot-step", _poke("snap_meta", (2, 1), 777.0), ["snap_meta", "snapshot 2"]),
    ("snapshot-phase", _poke("snap_meta", (1, 2), 4.0), ["snap_meta", "snapshot 1"]),
    ("snapshot-missing", lambda a: {**a, "snap_meta": a["snap_meta"][:-1]}, ["snap_meta", "shape"]),
    ("config-not-toml", _config("[lattice]", "[lattice"), ["config_toml", "not TOML"]),
    ("config-bad-value", _config("nx = 48", "nx = -48"), ["config_toml", "lattice.nx"]),
    ("config-other-lattice", _config("nx = 48", "nx = 64"), ["state_u", "shape", "64 x 40"]),
    ("config-other-sampling", _config("sample_every = 20", "sample_every = 40"), ["rows", "run.sample_every"]),
]


@pytest.mark.parametrize(("edit", "needles"), [v[1:] for v in VALUES], ids=[v[0] for v in VALUES])
def test_checkpoint_a_value_out_of_range_or_inconsistent_is_named(edit, needles, saved_run, tmp_path, capsys):
    d = _edited(tmp_path, saved_run, edit)
    _assert_resume_refused(capsys, tmp_path, d, "checkpoint.npz", *needles)


@pytest.mark.parametrize(
    ("old", "new", "key"),
    [("nx = 48", "nx = 64", "lattice.nx"), ("temperature = ", "temperature = 0.5 # ", "lattice.temperature")],
    ids=["nx", "temperature"],
)
def test_checkpoint_a_config_toml_edited_beside_it_is_refused(old, new, key, saved_run, tmp_path, capsys):
    d = shutil.copytree(saved_run, tmp_path / "old")
    text = (d / "config.toml").read_text()
    assert old in text
    (d / "config.toml").write_text(text.replace(old, new, 1))
    _assert_resume_refused(capsys, tmp_path, d, "config.toml", key, "checkpoint.npz")


def test_checkpoint_older_layouts_still_resume(saved_run, tmp_path):
    """Documented: a checkpoint from before the line probe (no probe_*) or before pz and ball_xyz."""
    from adhesion.checkpoint import read_checkpoint

    d = _edited(tmp_path, saved_run, lambda a: {k: v for k, v in a.items() if not k.startswith("probe_")
                                                and k not in OPTIONAL})  # fmt: skip
    _, st, rows, snaps, probes = read_checkpoint(d / "checkpoint.npz")
    assert int(st["step"]) == STOP and len(probes) == len(rows) and np.isnan(probes[0]["vx"]).all()
    assert np.isnan(snaps[0]["ball_xyz"]).all()


@pytest.mark.parametrize("into", ["itself", "elsewhere"])
def test_resume_of_a_complete_run_leaves_it_as_it_is(tmp_path, capsys, into):
    """--resume of a finished run: says the run is complete and changes nothing (run.json and
    summary.json were rewritten with wall_s 0.19 and node_steps_per_s 0 before)."""
    done = tmp_path / "done"
    code, err = run(capsys, "slide", *SMALL_ARGS, "--set", "run.figures=false", "--out", done, "--quiet")
    assert code == 0, err
    before = fingerprint(done)
    out = done if into == "itself" else tmp_path / "other"
    capsys.readouterr()
    code = main(["slide", "--resume", str(done), "--out", str(out), "--force", "--quiet"])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    assert "complete" in captured.out and "left as they are" in captured.out
    assert fingerprint(done) == before
    assert into == "itself" or not out.exists()
