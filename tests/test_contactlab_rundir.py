"""Run directories: atomic writes, refusal of non-empty outputs, run.json contents."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pandas as pd
import pytest

from contactlab.errors import InputError
from contactlab.outdir import prepare_out_dir
from contactlab.rundir import RunDir, atomic_path, write_text


def test_atomic_path_leaves_nothing_on_failure(tmp_path: Path):
    target = tmp_path / "result.csv"
    with pytest.raises(RuntimeError), atomic_path(target) as tmp:
        tmp.write_text("half a fi")
        raise RuntimeError("interrupted")
    assert not target.exists()
    assert list(tmp_path.iterdir()) == []


def test_atomic_write_replaces_whole_file(tmp_path: Path):
    target = write_text(tmp_path / "a.txt", "first")
    write_text(target, "second")
    assert target.read_text() == "second"
    assert [p.name for p in tmp_path.iterdir()] == ["a.txt"]
    mask = os.umask(0)
    os.umask(mask)
    assert target.stat().st_mode & 0o777 == 0o666 & ~mask, "atomic files get the usual permissions"


def test_prepare_out_dir_refuses_non_empty(tmp_path: Path):
    (tmp_path / "x").write_text("keep me")
    with pytest.raises(InputError, match="--force"):
        prepare_out_dir(tmp_path)
    assert prepare_out_dir(tmp_path, force=True) == tmp_path
    assert (tmp_path / "x").read_text() == "keep me"
    assert prepare_out_dir(tmp_path / "new").is_dir()


def test_run_json_records_environment_stages_and_status(run_dir: Path):
    rd = RunDir(run_dir, command="toy")
    with rd.stage("solve"):
        rd.write_csv("t.csv", pd.DataFrame({"a_mm": [1.0, 2.0]}))
    info = json.loads((run_dir / "run.json").read_text())
    assert info["status"] == "running" and "solve" in info["stages"]
    rd.finish(1, "stopped at t = 3 s")
    info = json.loads((run_dir / "run.json").read_text())
    for key in ("contactlab_version", "python", "numpy_version", "numba_version", "cores_used", "start_time"):
        assert info[key] is not None, key
    assert info["exit_code"] == 1 and info["status"] == "failed" and info["message"] == "stopped at t = 3 s"
    assert info["wall_s"] >= 0 and info["end_time"]
    assert pd.read_csv(run_dir / "t.csv")["a_mm"].tolist() == [1.0, 2.0]
