"""`contactlab indent`: absurd values refused in one line before the run directory is touched, a
--force rerun that fails leaves nothing of the earlier run, and SIGINT/SIGTERM keep what was written."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time

import pytest
from refusals import assert_refused, fake_run_dir, fingerprint, run

SHORT = ["--set", "time.end=2", "--set", "time.dt=1", "--set", "time.output_times=[0, 2]"]

REFUSED = [
    ("geometry.half_width=1e300", ["geometry.half_width", "ratio", "100000"]),
    ("geometry.depth=1e300", ["geometry.depth", "ratio"]),
    ("geometry.indenter_half_width=1e-300", ["geometry.indenter_half_width", "ratio"]),
    ("geometry.layer_thickness=1e-300", ["geometry.layer_thickness", "ratio"]),
    ("geometry.half_width=inf", ["geometry.half_width", "(0, inf)"]),
    ("layer.E=nan", ["layer.E"]),
    ("load.force=inf", ["load.force"]),
    ("time.end=inf", ["time.end"]),
    ("time.dt=1e-12", ["time.end / time.dt", "steps"]),
    ("substrate.nu=0.7", ["substrate.nu", "0.5"]),
    ("mesh.refinement=100000", ["mesh.refinement", "[0.25, 16]"]),
    ("contact.muu=0.3", ["contact.muu", "contact.mu"]),
]


@pytest.mark.parametrize(("item", "needles"), REFUSED, ids=[r[0] for r in REFUSED])
def test_refused_in_one_line_and_an_old_run_kept(tmp_path, capsys, item, needles):
    out = tmp_path / "old"
    before = fake_run_dir(out, "indent")
    code, err = run(capsys, "indent", *SHORT, "--set", item, "--out", out, "--force", "--quiet")
    assert_refused(code, err, *needles)
    assert fingerprint(out) == before


def test_a_force_rerun_that_fails_leaves_nothing_of_the_good_run(tmp_path, capsys):
    out = tmp_path / "run"
    code, err = run(capsys, "indent", *SHORT, "--set", "time.output_times=[0, 1, 2]", "--out", out, "--quiet")
    assert code == 0, err
    assert (out / "surface.csv").is_file() and (out / "fields_1.vtu").is_file()
    unsettled = ['geometry.indenter="cylinder"', "geometry.indenter_radius=2000", "geometry.layer_thickness=0",
                 'load.history="ramp"', "load.ramp_time=1", "solver.max_events=1"]  # fmt: skip
    args = [a for item in unsettled for a in ("--set", item)]
    code, err = run(capsys, "indent", *SHORT, *args, "--out", out, "--force", "--quiet")
    assert code == 1 and "did not settle" in err, err
    names = {p.name for p in out.iterdir()}
    assert "fields_1.vtu" not in names and "fields_2.vtu" not in names and "surface.png" not in names, names
    assert 'indenter = "cylinder"' in (out / "config.toml").read_text()
    info = json.loads((out / "run.json").read_text())
    assert info["status"] == "failed" and info["exit_code"] == 1
    import pandas as pd

    assert list(pd.read_csv(out / "summary.csv")["time_s"]) == [0.0], "only the new run's output time"


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_signal_keeps_the_output_times_and_says_where_it_stopped(tmp_path, sig):
    out = tmp_path / "run"
    proc = subprocess.Popen(
        [sys.executable, "-m", "contactlab", "indent", "--set", "mesh.refinement=2", "--out", str(out), "--quiet"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    deadline = time.monotonic() + 120
    while not (out / "fields_0.vtu").exists() and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.05)  # the first output time is written: the run is under way
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 128 + sig, err
    first = err.strip().splitlines()[0]
    name = signal.Signals(sig).name
    assert first.startswith(f"contactlab indent: interrupted ({name}): stopped after step "), err
    assert "output times written: 0;" in first and "--force" in first and "Traceback" not in err
    info = json.loads((out / "run.json").read_text())
    assert info["signal"] == name and info["status"] == "interrupted" and info["exit_code"] == 128 + sig
    assert (out / "fields_0.vtu").is_file() and (out / "summary.csv").is_file() and (out / "history.csv").is_file()
