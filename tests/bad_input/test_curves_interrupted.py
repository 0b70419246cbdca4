"""`contactlab curves` stopped by SIGINT or SIGTERM: the one line says in which stage (reading,
merging, landmarks, writing, figures) and that the same command with --force redoes it."""

from __future__ import annotations

import json
import signal

import pytest
from refusals import fingerprint, run

from analysis.synthetic import Protocol, synthetic_experiment

PROTO = Protocol(indentation=30, hold=10, slide=120, ret=120, pull_off=30, rest=10)


@pytest.fixture(scope="module")
def logs(tmp_path_factory):
    d = tmp_path_factory.mktemp("curves_signal")
    log, area, _ = synthetic_experiment(PROTO, tau0=0.05, noise=0.02, seed=3)
    log.to_csv(d / "forces.csv", index=False)
    area.to_csv(d / "area.csv", index=False)
    return d / "forces.csv", d / "area.csv"


def _interrupt(signum: int = signal.SIGINT):
    from contactlab.errors import Interrupted

    def stop(*args, **kwargs):
        raise KeyboardInterrupt if signum == signal.SIGINT else Interrupted(signum)

    return stop


STAGES = [
    # (module, attribute, where the interruption lands, what the message names)
    ("analysis.curves", "merge_forces_area", "merging forces and area", signal.SIGINT),
    ("analysis.landmarks", "phase_runs", "finding the phases and landmarks", signal.SIGINT),
    ("analysis.figures", "figure2", "drawing the figures", signal.SIGTERM),
]


@pytest.mark.parametrize(("module", "name", "stage", "signum"), STAGES, ids=["merging", "landmarks", "figures"])
def test_an_interrupted_run_says_its_stage_and_how_to_redo_it(logs, tmp_path, capsys, monkeypatch, module, name,
                                                              stage, signum):  # fmt: skip
    import importlib

    forces, area = logs
    inputs = fingerprint(forces.parent)
    monkeypatch.setattr(importlib.import_module(module), name, _interrupt(signum))
    out = tmp_path / "c"
    code, err = run(capsys, "curves", "--forces", forces, "--area", area, "--out", out, "--quiet")
    sig = signal.Signals(signum).name
    assert code == 128 + signum, err
    first = err.strip().splitlines()[0]
    assert first.startswith(f"contactlab curves: interrupted ({sig}): while {stage}"), err
    assert f"--out {out} --force" in first and "Traceback" not in err
    info = json.loads((out / "run.json").read_text())
    assert info["signal"] == sig and stage in info["message"]
    assert (out / "curves.csv").is_file() == (stage == "drawing the figures"), "the stage's files, no more"
    assert fingerprint(forces.parent) == inputs, "the logs are read, never written"


def test_interrupted_while_reading_the_logs_writes_nothing(logs, tmp_path, capsys, monkeypatch):
    import analysis.curves

    forces, area = logs
    monkeypatch.setattr(analysis.curves, "read_inputs", _interrupt(signal.SIGINT))
    out = tmp_path / "c"
    code, err = run(capsys, "curves", "--forces", forces, "--area", area, "--out", out, "--quiet")
    assert code == 130, err
    assert err.strip().splitlines() == [
        f"contactlab curves: interrupted (SIGINT): while reading --forces {forces} and --area {area}; nothing was "
        f"written in --out {out}: the same command again (with --force if it holds an earlier run) redoes it"
    ]
    assert not out.exists()
