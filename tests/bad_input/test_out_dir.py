"""Never lose the user's files: --out against the inputs, --force against files contactlab did
not write, two runs into one directory, and a full disk.

Each refusal is one line, exit 2, and every file under the experiment folder is byte for byte as
it was (fingerprint before and after).
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest
from refusals import assert_refused, fingerprint, run

from contactlab.outdir import LOCK_NAME, OutLock

SAMPLE = Path(__file__).resolve().parents[2] / "data_samples"
#: a short FE indentation (two steps)
QUICK = ("--set", "time.end=0.5", "--set", "time.output_times=[0.5]")


@pytest.fixture()
def exp(tmp_path: Path) -> Path:
    """A user's experiment folder: frames, the force log, an area log, their own notes."""
    root = tmp_path / "EXP"
    shutil.copytree(SAMPLE / "frames", root / "frames")
    shutil.copy(SAMPLE / "forces.csv", root / "forces.csv")
    (root / "notes.txt").write_text("ball 2, second try\n")
    (root / "frames" / "README").write_text("camera settings\n")
    return root


@pytest.fixture()
def exp_area(exp: Path, capsys) -> Path:
    """The experiment with an area.csv measured into its own folder EXP/area/."""
    code, err = run(capsys, "frames", exp / "frames", "--px-per-mm", 40, "--out", exp / "area", "--quiet",
                    "--changes-every", 0)  # fmt: skip
    assert code == 0, err
    return exp / "area" / "area.csv"


def _frames(exp: Path, out: Path | str, *extra: object) -> list[object]:
    return ["frames", exp / "frames", "--px-per-mm", 40, "--out", out, "--quiet", "--changes-every", 0, *extra]


@pytest.mark.parametrize(
    ("out", "source", "where"),
    [
        (".", "frames", "contains the input"),
        ("frames", "frames", "is the input"),
        ("frames/out", "frames", "lies inside the input"),
        (".", "frames/*.jpg", "contains the input"),
        ("..", "frames", "contains the input"),
    ],
)
@pytest.mark.parametrize("force", [[], ["--force"]], ids=["plain", "force"])
def test_frames_out_over_its_source_is_refused_and_nothing_touched(exp, capsys, out, source, where, force):
    before = fingerprint(exp.parent)
    target = (exp / out).resolve()
    code, err = run(capsys, "frames", exp / source, "--out", target, "--quiet", *force)
    assert_refused(code, err, where, "SOURCE", "--out")
    assert fingerprint(exp.parent) == before
    code, err = run(capsys, "frames", exp / source, "--out", target, "--quiet", *force)  # twice: still nothing
    assert_refused(code, err, where)
    assert fingerprint(exp.parent) == before


@pytest.mark.parametrize("which", ["--forces", "--area"])
def test_curves_out_holding_its_inputs_is_refused(exp, exp_area, capsys, which):
    results = exp / "area"
    shutil.copy(exp / "forces.csv", results / "forces.csv")
    before = fingerprint(exp)
    forces = results / "forces.csv" if which == "--forces" else exp / "forces.csv"
    area = exp_area if which == "--area" else _copy(exp_area, exp / "area_copy.csv")
    before = fingerprint(exp)
    code, err = run(capsys, "curves", "--forces", forces, "--area", area, "--out", results, "--force", "--quiet")
    assert_refused(code, err, "contains the input", which)
    assert fingerprint(exp) == before


def _copy(src: Path, dst: Path) -> Path:
    shutil.copy(src, dst)
    return dst


def test_reference_is_an_input_too(exp, tmp_path, capsys):
    src = tmp_path / "src"
    shutil.copytree(exp / "frames", src)
    shutil.copy(sorted(src.glob("*.jpg"))[0], exp / "ref.jpg")
    before = fingerprint(exp)
    code, err = run(capsys, "frames", src, "--reference", exp / "ref.jpg", "--out", exp, "--force", "--quiet")
    assert_refused(code, err, "--reference", "contains the input")
    assert fingerprint(exp) == before


def test_config_file_inside_out_is_refused(tmp_path, capsys):
    (tmp_path / "my.toml").write_text("[time]\nend = 0.5\noutput_times = [0.5]\n")
    before = fingerprint(tmp_path)
    code, err = run(capsys, "indent", tmp_path / "my.toml", "--out", tmp_path, "--force", "--quiet")
    assert_refused(code, err, "CONFIG", "contains the input")
    assert fingerprint(tmp_path) == before


def test_sweep_out_holding_its_spec_is_refused(tmp_path, capsys):
    spec = tmp_path / "spec.toml"
    _spec(spec, [0.1, 0.3])
    before = fingerprint(tmp_path)
    code, err = run(capsys, "sweep", spec, "--out", tmp_path, "--force", "--quiet")
    assert_refused(code, err, "SPEC", "contains the input")
    assert fingerprint(tmp_path) == before


def test_force_removes_only_what_contactlab_wrote(exp, capsys):
    out = exp.parent / "R"
    code, err = run(capsys, *_frames(exp, out, "--changes-every", 5))
    assert code == 0, err
    owned = json.loads((out / "run.json").read_text())["owned_files"]
    assert "area.csv" in owned and "changes/" in owned and any(p.startswith("changes/change_") for p in owned)
    (out / "notes.txt").write_text("my notes\n")
    (out / "changes" / "mine.png").write_bytes(b"not contactlab's")
    (out / "mine").mkdir()
    (out / "mine" / "data.csv").write_text("a\n1\n")
    mine = {k: v for k, v in fingerprint(out).items() if k in {"notes.txt", "changes/mine.png", "mine/data.csv"}}
    code, err = run(capsys, *_frames(exp, out, "--force"))  # no overlays this time
    assert code == 0, err
    after = fingerprint(out)
    assert {k: after[k] for k in mine} == mine, "a file contactlab did not write was changed or removed"
    assert not [p for p in after if p.startswith("changes/change_")], "the earlier run's overlays stayed"
    owned = json.loads((out / "run.json").read_text())["owned_files"]
    assert not set(owned) & {"notes.txt", "changes/mine.png", "mine/", "mine/data.csv"}


def test_force_into_a_folder_that_is_not_a_run_clears_nothing(exp, capsys):
    before = fingerprint(exp / "frames")
    out = exp.parent / "mixed"
    out.mkdir()
    (out / "thesis.tex").write_text("\\section{x}\n")
    (out / "area.csv").write_text("the user's own area log\n")
    kept = fingerprint(out)
    code, err = run(capsys, *_frames(exp, out, "--force"))
    assert code == 1 and "area.csv" in err and "not written by contactlab" in err, err
    assert "Traceback" not in err
    now = fingerprint(out)
    assert {k: now[k] for k in kept} == kept
    assert fingerprint(exp / "frames") == before


@pytest.mark.parametrize("name", ["config.toml", "log.txt"])
def test_a_users_file_of_a_name_every_run_writes_is_refused_up_front(tmp_path, capsys, name):
    (tmp_path / name).write_text("mine\n")
    before = fingerprint(tmp_path)
    code, err = run(capsys, "indent", *QUICK, "--out", tmp_path, "--force", "--quiet")
    assert_refused(code, err, name, "did not write")
    assert fingerprint(tmp_path) == before


def test_run_json_without_a_record_of_files_is_never_cleared(tmp_path, capsys):
    (tmp_path / "run.json").write_text('{"command": "frames", "status": "ok"}\n')
    (tmp_path / "area.csv").write_text("1\n")
    before = fingerprint(tmp_path)
    code, err = run(capsys, "indent", *QUICK, "--out", tmp_path, "--force", "--quiet")
    assert_refused(code, err, "lists no files")
    assert fingerprint(tmp_path) == before


def test_a_refused_run_leaves_no_directory_behind(tmp_path, capsys):
    code, err = run(capsys, "indent", "--set", "time.end=-1", "--out", tmp_path / "new", "--quiet")
    assert code == 2, err
    assert not (tmp_path / "new").exists()


def _spec(path: Path, mus: list[float]) -> None:
    """A SPEC of short indent runs over contact.mu."""
    path.write_text('command = "indent"\n[set]\n"time.end" = 0.5\n"time.output_times" = [0.5]\n'
                    f'[grid]\n"contact.mu" = {mus}\n')  # fmt: skip


def _contactlab(*args: object) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": str(SAMPLE.parent)}
    return subprocess.Popen([sys.executable, "-m", "contactlab", *map(str, args)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env)  # fmt: skip


def test_a_second_run_into_a_busy_directory_is_refused(tmp_path):
    out = tmp_path / "busy"
    # the first run holds the lock for as long as it runs: a process holding it, standing in for it
    holder = subprocess.Popen([sys.executable, "-c", (
        "import sys, time\nfrom contactlab.outdir import lock_out_dir\n"
        f"lock = lock_out_dir({str(out)!r})\nprint('locked', flush=True)\ntime.sleep(60)\n"
    )], stdout=subprocess.PIPE, text=True)  # fmt: skip
    try:
        assert holder.stdout.readline().strip() == "locked"
        second = _contactlab("indent", *QUICK, "--out", out, "--force", "--quiet")
        _, err = second.communicate(timeout=120)
        lines = err.strip().splitlines()
        assert second.returncode == 2 and len(lines) == 1, err
        assert "another contactlab run is writing there" in err and f"pid {holder.pid}" in err
        assert sorted(p.name for p in out.iterdir()) == [LOCK_NAME], "the refused run wrote into the busy directory"
    finally:
        holder.kill()
        holder.wait()
    # the holder was killed: its lock file is stale, and the next run takes it over
    assert (out / LOCK_NAME).exists()
    again = _contactlab("indent", *QUICK, "--out", out, "--force", "--quiet")
    _, err = again.communicate(timeout=300)
    assert again.returncode == 0, err
    assert not (out / LOCK_NAME).exists()
    assert json.loads((out / "run.json").read_text())["status"] == "ok"


def test_two_commands_started_at_once_one_runs_one_is_refused(tmp_path):
    out = tmp_path / "same"
    procs = [_contactlab("indent", *QUICK, "--out", out, "--force", "--quiet") for _ in range(2)]
    results = [(p.wait(timeout=600), p.stderr.read()) for p in procs]
    codes = sorted(c for c, _ in results)
    refused = [e for c, e in results if c == 2]
    assert codes in ([0, 0], [0, 2]), results
    # both may succeed only one after the other (the second found the first finished)
    if codes == [0, 2]:
        assert "another contactlab run is writing there" in refused[0]
    assert json.loads((out / "run.json").read_text())["status"] == "ok"


def test_lock_is_exclusive_in_one_process_too(tmp_path):
    first = OutLock(tmp_path)
    first.acquire()
    try:
        with pytest.raises(Exception, match="another contactlab run"):
            OutLock(tmp_path).acquire()
    finally:
        first.release()
    second = OutLock(tmp_path)
    second.acquire()
    second.release()


@pytest.mark.parametrize("limit_kb", [40, 2])
def test_a_full_disk_says_which_file_and_keeps_what_was_measured(exp, tmp_path, limit_kb):
    """``ulimit -f``: the file-size limit stands in for a full disk (the same EFBIG/ENOSPC path)."""
    out = tmp_path / "full"
    cmd = [sys.executable, "-m", "contactlab", *map(str, _frames(exp, out, "--changes-every", 1))]
    res = subprocess.run(["bash", "-c", f'ulimit -f {limit_kb}; exec "$@"', "_", *cmd],
                         capture_output=True, text=True, timeout=300)  # fmt: skip
    assert res.returncode == 1, res.stderr
    assert "Traceback" not in res.stderr and "internal error" not in res.stderr, res.stderr
    assert "cannot write" in res.stderr and "size limit" in res.stderr, res.stderr
    assert (out / "area.csv").is_file(), "what was measured before the failure is kept"
    assert not [p for p in out.rglob("*.part*")], "a half-written file was left under a temporary name"
    info = json.loads((out / "run.json").read_text())
    assert info["status"] == "failed" and "cannot write" in info["message"]


def test_an_out_that_cannot_be_made_is_named(exp, tmp_path, capsys):
    """--out below a file (a folder that cannot exist, for root too): refused, nothing written."""
    (tmp_path / "notes.txt").write_text("a file, not a folder\n")
    before = fingerprint(tmp_path)
    code, err = run(capsys, *_frames(exp, tmp_path / "notes.txt" / "out"))
    assert_refused(code, err, "--out", "notes.txt")
    assert fingerprint(tmp_path) == before


def test_a_sweep_with_force_removes_only_its_own_files(tmp_path, capsys):
    spec = tmp_path / "spec.toml"
    _spec(spec, [0.1, 0.3])
    out = tmp_path / "sw"
    code, err = run(capsys, "sweep", spec, "--out", out, "--workers", 1, "--quiet")
    assert code == 0, err
    (out / "my_plot.py").write_text("print(1)\n")
    _spec(spec, [0.2])
    t = time.time()
    code, err = run(capsys, "sweep", spec, "--out", out, "--workers", 1, "--quiet", "--force")
    assert code == 0, (err, time.time() - t)
    assert (out / "my_plot.py").read_text() == "print(1)\n"
    assert len(list((out / "runs").iterdir())) == 1, "the earlier sweep's runs stayed"


def test_a_sweep_with_force_never_clears_a_folder_that_is_not_a_sweep(tmp_path, capsys):
    spec = tmp_path / "spec.toml"
    _spec(spec, [0.1])
    out = tmp_path / "mine"
    out.mkdir()
    (out / "results.csv").write_text("the user's results\n")
    before = fingerprint(out)
    code, err = run(capsys, "sweep", spec, "--out", out, "--force", "--quiet")
    assert_refused(code, err, "not a sweep", "--force")
    assert fingerprint(out) == before
