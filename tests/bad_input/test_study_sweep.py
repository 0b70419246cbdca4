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


# ---------------------------------------------------------------- the SPEC's own classes (issue 30)
#: a tiny indent run: the seed's case over half a second, one output time
TINY = '[set]\n"time.end" = 0.5\n"time.output_times" = [0.5]\n'


def _fake_sweep(out) -> dict[str, str]:
    """A finished-looking sweep of other points (sweep.json with its record of files, results.csv,
    one run), so that a refused sweep with --force can be checked to leave it as it was."""
    run_dir = out / "runs" / "0123456789ab"
    run_dir.mkdir(parents=True)
    (run_dir / "run.json").write_text(
        '{"command": "indent", "status": "ok", "exit_code": 0, "owned_files": ["run.json"]}'
    )
    (out / "results.csv").write_text("id,contact.mu,status,wall_s,error\n0123456789ab,0.9,ok,1.0,\n")
    owned = ["results.csv", "runs/", "runs/0123456789ab/", "runs/0123456789ab/run.json"]
    (out / "sweep.json").write_text(json.dumps({"command": "indent", "points": [{"id": "0123456789ab"}],
                                                "owned_files": owned}))  # fmt: skip
    (out / "notes.txt").write_text("the user's own\n")
    return fingerprint(out)


SPEC_CLASSES = [
    # a misspelt [collect] key: refused with the close match (it gave an empty column after the sweep)
    (f'command = "indent"\n{TINY}[grid]\n"contact.mu" = [0.1]\n[collect]\nkeys = ["sigma_n_maxx_MPa"]\n',
     ["[collect]", "'sigma_n_maxx_MPa'", "'sigma_n_max_MPa'", "it holds: time_s"]),
    ('command = "slide"\n[grid]\n"protocol.indentation" = [0.4]\n[collect]\nkeys = ["tau_stationary", "mu_stat"]\n',
     ["'mu_stat'", "'mu_stationary'", "slide"]),
    (f'command = "indent"\n{TINY}[grid]\n"contact.mu" = [0.1]\n[collect]\nkeys = ["zzz"]\n',
     ["'zzz'", "it holds: time_s, depth_mm", "contact_width_mm"]),
    (f'command = "indent"\n{TINY}[grid]\n"contact.mu" = [0.1]\n[collect]\nkey = ["load"]\n',
     ["[collect] 'key'", "allowed: keys"]),
    # an empty [grid] is not one run of the base
    (f'command = "indent"\n{TINY}[grid]\n', ["[grid] is empty"]),
    (f'command = "indent"\n{TINY}[grid.contact]\n', ["[grid] is empty"]),
    # a key both fixed and varied: the grid's value would silently win
    ('command = "indent"\n[set]\n"contact.mu" = 0.2\n[grid]\n"contact.mu" = [0.1, 0.3]\n',
     ["contact.mu", "[set] (0.2)", "[grid] ([0.1, 0.3])"]),
    ('command = "indent"\n[set.contact]\nmu = 0.2\n[grid]\n"contact.mu" = [0.1]\n', ["contact.mu", "[set]", "[grid]"]),
    ('command = "indent"\n[set]\n"contact.mu" = 0.2\n[[runs]]\n"contact.mu" = 0.1\n',
     ["contact.mu", "[set]", "[[runs]] #1"]),
    # one key twice in a table (quoted and as a sub-table): which one wins is not for the user to guess
    ('command = "indent"\n[set]\n"contact.mu" = 0.2\n[set.contact]\nmu = 0.3\n[grid]\n"time.end" = [1.0]\n',
     ["[set]", "contact.mu is given twice"]),
]  # fmt: skip
SPEC_IDS = ["collect-indent", "collect-slide", "collect-none-close", "collect-table", "grid-empty",
            "grid-empty-table", "set-and-grid", "set-table-and-grid", "set-and-runs", "set-twice"]  # fmt: skip


@pytest.mark.parametrize(("text", "needles"), SPEC_CLASSES, ids=SPEC_IDS)
def test_spec_classes_refused_before_anything_is_written(tmp_path, capsys, text, needles):
    spec = _spec(tmp_path, text)
    before_spec = spec.read_bytes()
    fresh = tmp_path / "fresh"
    code, err = run(capsys, "sweep", spec, "--out", fresh, "--quiet")
    assert_refused(code, err, str(spec), *needles)
    assert not fresh.exists(), "a refused sweep creates no directory"
    old = tmp_path / "old"
    before = _fake_sweep(old)
    code, err = run(capsys, "sweep", spec, "--out", old, "--force", "--quiet")
    assert_refused(code, err, str(spec), *needles)
    assert fingerprint(old) == before, "--force clears nothing when the SPEC is refused"
    assert spec.read_bytes() == before_spec


def test_the_collect_keys_declared_are_what_the_runs_write(tmp_path, capsys):
    """Command.summary_keys is the list the SPEC is checked against: it must be the runs' own."""
    from contactlab.cli import available_commands
    from contactlab.sweep.spec import sweepable

    keys = {name: set(s.summary_keys) for name, s in sweepable(available_commands()).items()}
    code, err = run(capsys, "indent", "--set", "time.end=0.5", "--set", "time.output_times=[0.5]",
                    "--out", tmp_path / "i", "--quiet")  # fmt: skip
    assert code == 0, err
    assert set(pd.read_csv(tmp_path / "i" / "summary.csv").columns) == keys["indent"]
    small = ["lattice.nx=48", "lattice.ny=40", "ball.radius=12", "protocol.slide_distance=4", "protocol.hold_time=2",
             "protocol.approach_time=5", "protocol.pull_off_height=2", "run.figures=false"]  # fmt: skip
    code, err = run(capsys, "slide", *[a for s in small for a in ("--set", s)], "--out", tmp_path / "s", "--quiet")
    assert code == 0, err
    assert set(json.loads((tmp_path / "s" / "summary.json").read_text())) == keys["slide"]


def test_an_unreachable_scheduler_leaves_nothing_written(tmp_path, capsys, monkeypatch):
    from contactlab.sweep import engine

    monkeypatch.setattr(engine, "CONNECT_TIMEOUT_S", 1)
    spec = _spec(tmp_path, f'command = "indent"\n{TINY}[grid]\n"contact.mu" = [0.1, 0.3]\n')
    fresh = tmp_path / "fresh"
    code, err = run(capsys, "sweep", spec, "--out", fresh, "--scheduler", "tcp://127.0.0.1:9", "--quiet")
    assert_refused(code, err, "--scheduler tcp://127.0.0.1:9", "no dask scheduler")
    assert not fresh.exists(), "no directory, no results.csv, runs/ or sweep.json before the cluster answers"
    old = tmp_path / "old"  # a different sweep that --force would replace: kept until the cluster answers
    before = _fake_sweep(old)
    code, err = run(capsys, "sweep", spec, "--out", old, "--force", "--scheduler", "tcp://127.0.0.1:9", "--quiet")
    assert_refused(code, err, "tcp://127.0.0.1:9")
    assert fingerprint(old) == before
    study = tmp_path / "study"  # the engine itself connects before it writes (study, Python callers)
    from contactlab.cli import available_commands
    from contactlab.sweep.spec import load_spec, sweepable

    with pytest.raises(Exception, match="no dask scheduler"):
        engine.run_sweep(load_spec(spec, sweepable(available_commands())), study, scheduler="tcp://127.0.0.1:9")
    assert not study.exists()


def test_a_long_sweep_asks_for_yes_and_keeps_the_users_files(tmp_path, capsys, monkeypatch):
    """1000 runs of 10 s each (the per-run estimate, monkeypatched) on one worker: 2.8 h."""
    from contactlab.sweep import engine

    monkeypatch.setattr(engine, "_run_seconds", lambda run_dir, wall_s: 10.0)
    mus = ", ".join(f"{0.001 * i:.3f}" for i in range(1, 1001))
    spec = _spec(tmp_path, f'command = "indent"\n{TINY}[grid]\n"contact.mu" = [{mus}]\n')
    before_spec = spec.read_bytes()
    fresh = tmp_path / "fresh"
    code, err = run(capsys, "sweep", spec, "--out", fresh, "--workers", "1")
    assert_refused(code, err, str(spec), "1000 runs on 1 worker", "10 s a run", "2.8 h", "--yes")
    assert not fresh.exists(), "refused: the timed run is not kept, the directory not created"
    kept = tmp_path / "kept"  # the user's folder: as it was, nothing of the timed run left in it
    kept.mkdir()
    (kept / "notes.txt").write_text("mine\n")
    code, err = run(capsys, "sweep", spec, "--out", kept, "--workers", "1", "--quiet")
    assert code == 2 and "--force" in err  # a folder of the user's is refused before any timing
    old = tmp_path / "old"
    before = _fake_sweep(old)
    code, err = run(capsys, "sweep", spec, "--out", old, "--workers", "1", "--force", "--quiet")
    assert_refused(code, err, "2.8 h", "--yes")
    assert fingerprint(old) == before, "the sweep --force would replace is kept when the new one is refused"
    assert spec.read_bytes() == before_spec


def test_yes_starts_it_and_the_timed_run_is_kept(tmp_path, capsys, monkeypatch):
    from contactlab.sweep import engine

    monkeypatch.setattr(engine, "CONFIRM_ABOVE_S", 0.5)  # three tiny runs on one worker: above it
    spec = _spec(tmp_path, f'command = "indent"\n{TINY}[grid]\n"contact.mu" = [0.1, 0.2, 0.3]\n')
    out = tmp_path / "sw"
    code, err = run(capsys, "sweep", spec, "--out", out, "--workers", "1", "--quiet")
    assert_refused(code, err, "3 runs on 1 worker", "--yes")
    assert not out.exists()
    code, err = run(capsys, "sweep", spec, "--out", out, "--workers", "1", "--yes")
    assert code == 0, err
    estimate = [line for line in err.splitlines() if "in all" in line]
    assert estimate and estimate[0].startswith("sweep: 3 runs on 1 worker") and "about" in estimate[0], err
    info = json.loads((out / "sweep.json").read_text())
    assert info["totals"] == {**info["totals"], "runs": 3, "ok": 3, "reused": 0}, "the timed run is not 'reused'"
    assert sorted(p.name for p in (out / "runs").iterdir()) == sorted(p["id"] for p in info["points"])
    assert not (out / engine.STAGING).exists()
    assert {f"runs/{p['id']}/run.json" for p in info["points"]} <= set(info["owned_files"]), "the timed run is owned"
    code, err = run(capsys, "sweep", spec, "--out", out, "--workers", "1", "--quiet")
    assert code == 0, err  # nothing left to do: no timing, no question
    assert json.loads((out / "sweep.json").read_text())["totals"]["reused"] == 3


def test_a_signal_while_timing_leaves_nothing(tmp_path):
    spec = _spec(tmp_path, 'command = "indent"\n[set]\n"time.end" = 2.0\n"time.output_times" = [2.0]\n'
                           '"mesh.refinement" = 3.0\n[grid]\n"contact.mu" = [0.1, 0.2, 0.3]\n')  # fmt: skip
    out = tmp_path / "sw"
    argv = [sys.executable, "-m", "contactlab", "sweep", str(spec), "--out", str(out), "--workers", "1", "--quiet"]
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while not list((out / ".contactlab-timing").glob("*/run.json")) and time.monotonic() < deadline:
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.02)
    assert not (out / "runs").exists(), "signal earlier: the timed run had finished"
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 128 + signal.SIGTERM, err
    assert err.strip().splitlines() == [err.strip()] and "while timing one run" in err and "Traceback" not in err
    assert not out.exists(), "nothing written: the timed run removed, the new directory too"
