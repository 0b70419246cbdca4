"""`contactlab study` and `contactlab sweep`: bad input refused in one line leaving the directory as
it was; a signal tabulates the runs done, records itself, and the same command goes on from them."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time

import pandas as pd
import pytest
from refusals import assert_refused, fake_run_dir, fingerprint, run

SHORT = ["--set", "time.end=2", "--set", "time.dt=1", "--set", "time.output_times=[0, 2]"]

STUDY_REFUSED = [
    (["friction", "--set", "time.dt=0"], ["time.dt"]),
    (["friction", "--set", "layer.E=inf"], ["layer.E"]),
    (["friction", "--set", "contact.muu=1"], ["contact.muu", "contact.mu"]),
    (["friction", "--set", "geometry.depth=1e300"], ["geometry.depth", "ratio"]),
    (["friction", "--workers", "0"], ["--workers 0"]),
]


@pytest.mark.parametrize(("args", "needles"), STUDY_REFUSED, ids=lambda v: " ".join(v) if isinstance(v, list) else "")
def test_study_refused_in_one_line_and_an_old_run_kept(tmp_path, capsys, args, needles):
    out = tmp_path / "old"
    before = fake_run_dir(out, "study")
    code, err = run(capsys, "study", *args, "--out", out, "--force", "--quiet")
    assert_refused(code, err, *needles)
    if "--workers" not in args:  # the workers are checked by the study itself, after the directory
        assert fingerprint(out) == before


def _spec(tmp_path, text: str):
    p = tmp_path / "spec.toml"
    p.write_text(text)
    return p


SWEEP_REFUSED = [
    ('command = "indent"\n[grid]\n"contact.mu" = [0.1, inf]\n', ["contact.mu"]),
    ('command = "indent"\n[grid]\n"contact.muu" = [0.1]\n', ["contact.muu"]),
    ('command = "frobnicate"\n[grid]\n"a.b" = [1]\n', ["frobnicate"]),
    ('command = "indent"\n[grid]\n"time.dt" = [1e-12]\n', ["time.dt"]),
]


@pytest.mark.parametrize(("text", "needles"), SWEEP_REFUSED, ids=["inf", "misspelt", "command", "steps"])
def test_sweep_refused_in_one_line_and_an_old_sweep_kept(tmp_path, capsys, text, needles):
    out = tmp_path / "old"
    before = fake_run_dir(out, "sweep")
    code, err = run(capsys, "sweep", _spec(tmp_path, text), "--out", out, "--force", "--quiet")
    assert_refused(code, err, *needles)
    assert fingerprint(out) == before


def _runs_done(out) -> int:
    try:
        return len(pd.read_csv(out / "results.csv"))
    except (OSError, pd.errors.EmptyDataError):
        return 0


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_signal_during_a_study_keeps_its_runs_and_the_same_command_goes_on(tmp_path, sig):
    out = tmp_path / "study"
    argv = ["study", "friction", *SHORT, "--workers", "1", "--out", str(out), "--quiet"]
    proc = subprocess.Popen([sys.executable, "-m", "contactlab", *argv], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)  # fmt: skip
    deadline = time.monotonic() + 180
    while _runs_done(out) < 1 and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.05)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=180)
    assert proc.returncode != 0, "the study of 9 runs ended before the signal"
    name = signal.Signals(sig).name
    assert proc.returncode == 128 + sig, err
    first = err.strip().splitlines()[0]
    assert first.startswith(f"contactlab study: interrupted ({name}): ") and "of 9 runs done" in first, err
    assert "the same command with --force goes on" in first and "Traceback" not in err
    info = json.loads((out / "run.json").read_text())
    assert info["signal"] == name and info["status"] == "interrupted"
    sweep = json.loads((out / "sweep.json").read_text())
    assert sweep["status"] == "interrupted" and sweep["signal"] == name
    done = sweep["totals"]["ok"]
    assert done >= 1 and (out / "study.csv").is_file(), "the runs done are tabulated"
    if sig == signal.SIGINT:
        return  # going on is the same for either signal: once is enough
    again = subprocess.run([sys.executable, "-m", "contactlab", *argv, "--force"], capture_output=True, text=True,
                           timeout=300, check=False)  # fmt: skip
    assert again.returncode == 0, again.stderr
    totals = json.loads((out / "sweep.json").read_text())["totals"]
    assert totals["reused"] >= done and totals["ok"] == 9
    assert len(pd.read_csv(out / "study.csv")["mu"].unique()) == 9
