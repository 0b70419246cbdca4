"""`contactlab sweep`: grids of ordinary runs on dask, resumable, failures recorded, workers and
drivers that die mid-sweep."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from contactlab.cli import main
from contactlab.commands import Command, Registration
from contactlab.config import Key, Schema
from contactlab.errors import RunFailure
from contactlab.sweep.builtins import mu_regimes, sign_change
from contactlab.sweep.spec import parse_spec

#: a short FE run: the seed's case over 2 s
SHORT = {"time.end": 2.0, "time.output_times": [0.0, 2.0]}


def _spec(path: Path, grid: dict, fixed: dict | None = None, extra: str = "") -> Path:
    lines = ['command = "indent"', "[set]"]
    lines += [f'"{k}" = {json.dumps(v)}' for k, v in {**SHORT, **(fixed or {})}.items()]
    lines += ["[grid]"] + [f'"{k}" = {json.dumps(v)}' for k, v in grid.items()]
    path.write_text("\n".join(lines) + "\n" + extra)
    return path


def _sweep(*args: str, timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "contactlab", "sweep", *map(str, args), "--quiet"],
        capture_output=True, text=True, timeout=timeout, check=False,
    )  # fmt: skip


def _mtimes(out: Path) -> dict[str, int]:
    return {p.parent.name: p.stat().st_mtime_ns for p in (out / "runs").glob("*/run.json")}


def test_four_runs_on_two_workers_then_a_rerun_recomputes_none(tmp_path):
    spec = _spec(tmp_path / "s.toml", {"contact.mu": [0.1, 0.5], "geometry.layer_thickness": [0.0, 20.0]})
    out = tmp_path / "sw"
    res = _sweep(spec, "--out", out, "--workers", 2)
    assert res.returncode == 0, res.stderr
    table = pd.read_csv(out / "results.csv")
    assert len(table) == 4 and (table["status"] == "ok").all()
    assert {"id", "contact.mu", "geometry.layer_thickness", "wall_s", "error", "sigma_n_max_MPa"} <= set(table)
    # the collected figures are the runs' own: the last row of each summary.csv
    for row in table.itertuples():
        last = pd.read_csv(out / "runs" / row.id / "summary.csv").iloc[-1]
        assert row.sigma_n_max_MPa == pytest.approx(last["sigma_n_max_MPa"], rel=1e-12)
        cfg = (out / "runs" / row.id / "config.toml").read_text()
        assert f"mu = {row._2}" in cfg
    # friction raises the shear traction (the FE seed's Fig. 22), whatever the layer
    for h, g in table.groupby("geometry.layer_thickness"):
        g = g.sort_values("contact.mu")
        assert g["sigma_t_max_MPa"].iloc[1] > g["sigma_t_max_MPa"].iloc[0], h
    info = json.loads((out / "sweep.json").read_text())
    assert info["cluster"]["kind"] == "local" and info["cluster"]["workers"] == 2
    assert info["cluster"]["threads_per_worker"] * 2 <= max(2, os.cpu_count() or 1)
    assert info["totals"] == {**info["totals"], "runs": 4, "ok": 4, "failed": 0}
    before = _mtimes(out)
    again = _sweep(spec, "--out", out)
    assert again.returncode == 0, again.stderr
    assert _mtimes(out) == before, "a complete run must not be recomputed"
    assert json.loads((out / "sweep.json").read_text())["totals"]["reused"] == 4


@pytest.mark.parametrize(
    ("grid", "extra", "needle"),
    [
        ({"contact.mu": [0.1, -1.0]}, "", "-1"),  # a value the config refuses
        ({"contact.muu": [0.1]}, "", "contact.muu"),  # an unknown key, with the closest
        ({"contact.mu": 0.1}, "", "must be a list"),
        ({"contact.mu": []}, "", "empty"),
        ({"contact.mu": [0.1]}, "[collect]\nkeys = 3\n", "collect"),
    ],
)
def test_bad_specs_exit_2_before_anything_runs(tmp_path, grid, extra, needle):
    spec = _spec(tmp_path / "bad.toml", grid, extra=extra)
    out = tmp_path / "sw"
    res = _sweep(spec, "--out", out)
    assert res.returncode == 2, res.stderr
    assert str(spec) in res.stderr and needle in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1, res.stderr
    assert not (out / "runs").exists(), "nothing may run before the whole grid is valid"


def test_more_bad_input(tmp_path):
    notoml = tmp_path / "x.toml"
    notoml.write_text("command = \n")
    assert "not valid TOML" in _sweep(notoml, "--out", tmp_path / "a").stderr
    wrong = tmp_path / "w.toml"
    wrong.write_text('command = "frames"\n[grid]\n"a.b" = [1]\n')
    res = _sweep(wrong, "--out", tmp_path / "b")
    assert res.returncode == 2 and "command" in res.stderr and "'indent'" in res.stderr
    spec = _spec(tmp_path / "s.toml", {"contact.mu": [0.2]})
    t = time.perf_counter()
    res = _sweep(spec, "--out", tmp_path / "c", "--scheduler", "tcp://127.0.0.1:9")
    assert res.returncode == 2 and "tcp://127.0.0.1:9" in res.stderr
    assert time.perf_counter() - t < 30  # 15 s to answer, plus starting Python
    busy = tmp_path / "busy"
    busy.mkdir()
    (busy / "keep.txt").write_text("x")
    res = _sweep(spec, "--out", busy)
    assert res.returncode == 2 and "--force" in res.stderr and (busy / "keep.txt").exists()


def _flaky_schema() -> Schema:
    return Schema("flaky", [Key("x", "fail", "bool", False, "fail at run time")])


def _flaky_run(ctx) -> int:
    if ctx.config.x.fail:
        raise RunFailure("flaky: asked to fail")
    ctx.run_dir.write_json("summary.json", {"value": 1.5})
    return 0


def test_a_run_failing_at_run_time_is_recorded_and_the_others_complete(tmp_path, monkeypatch):
    """In-process workers (threads) see a test command registered beside the real ones."""
    from distributed import LocalCluster

    from contactlab import registry

    flaky = Registration("flaky", commands=(Command("flaky", "", _flaky_run, schema=_flaky_schema, sweepable=True),))
    real = registry.registrations()
    monkeypatch.setattr(registry, "registrations", lambda: (*real, flaky))
    spec = tmp_path / "s.toml"
    spec.write_text('command = "flaky"\n[[runs]]\n"x.fail" = false\n[[runs]]\n"x.fail" = true\n')
    out = tmp_path / "sw"
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None) as cluster:
        code = main(["sweep", str(spec), "--out", str(out), "--scheduler", cluster.scheduler_address, "--quiet"])
    assert code == 1
    table = pd.read_csv(out / "results.csv")
    assert list(table["status"]) == ["ok", "failed"]
    assert table["value"].iloc[0] == 1.5 and "asked to fail" in table["error"].iloc[1]
    assert json.loads((out / "sweep.json").read_text())["totals"]["failed"] == 1


def _children(pid: int) -> list:
    import psutil

    return psutil.Process(pid).children(recursive=True)


def _wait(predicate, timeout: float, what: str) -> None:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return
        time.sleep(0.05)
    raise AssertionError(f"timed out waiting for {what}")


def _ok_ids(out: Path) -> set[str]:
    try:
        table = pd.read_csv(out / "results.csv")
    except (OSError, ValueError, pd.errors.EmptyDataError):
        return set()
    return set(table.loc[table["status"] == "ok", "id"])


def test_a_killed_driver_resumes_without_recomputing(tmp_path):
    spec = _spec(tmp_path / "s.toml", {"contact.mu": [0.0, 0.1, 0.2, 0.3, 0.4, 0.5]}, {"mesh.refinement": 2.0})
    out = tmp_path / "sw"
    cmd = [sys.executable, "-m", "contactlab", "sweep", str(spec), "--out", str(out), "--workers", "1", "--quiet"]
    proc = subprocess.Popen(cmd, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        _wait(lambda: len(_ok_ids(out)) >= 2, 240, "two finished runs")
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # the driver and its workers, at once
        proc.wait()
    done = _ok_ids(out)
    assert 2 <= len(done) < 6, "kill earlier: the sweep had finished"
    kept = {k: v for k, v in _mtimes(out).items() if k in done}
    res = _sweep(spec, "--out", out, "--workers", 1)
    assert res.returncode == 0, res.stderr
    table = pd.read_csv(out / "results.csv")
    assert len(table) == 6 and (table["status"] == "ok").all()
    assert {k: v for k, v in _mtimes(out).items() if k in done} == kept


def test_a_worker_killed_mid_run_loses_nothing(tmp_path):
    spec = _spec(tmp_path / "s.toml", {"contact.mu": [0.1, 0.3, 0.5]}, {"mesh.refinement": 4.0, "time.end": 20.0})
    out = tmp_path / "sw"
    cmd = [sys.executable, "-m", "contactlab", "sweep", str(spec), "--out", str(out), "--workers", "2", "--quiet"]
    proc = subprocess.Popen(cmd, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:

        def running() -> bool:
            for info in (out / "runs").glob("*/run.json"):
                try:
                    if json.loads(info.read_text()).get("status") == "running":
                        return True
                except ValueError:
                    pass
            return False

        _wait(running, 240, "a run in progress")
        workers = [p for p in _children(proc.pid) if "spawn_main" in " ".join(p.cmdline())]
        assert workers, "no worker process found"
        workers[0].kill()
        _, err = proc.communicate(timeout=300)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == 0, err
    table = pd.read_csv(out / "results.csv")
    assert len(table) == 3 and (table["status"] == "ok").all()


def test_d_c_is_the_sign_change_of_fn_and_the_regimes_bracket_it():
    d = np.array([0.0, 0.4, 0.8, 1.0, 1.2, 1.6, 2.4, 3.2])
    fn = np.array([-20.0, -12.0, -3.0, 2.0, 8.0, 20.0, 50.0, 90.0])
    fx = 0.3 * np.abs(fn) + 6.0  # a friction force that stays finite where FN passes 0
    mu = fx / fn
    assert sign_change(d, fn) == pytest.approx(0.8 + 0.2 * 3 / 5)
    reg = mu_regimes(d, mu, fn)
    assert reg["d_c"] == pytest.approx(0.92)
    assert reg["weak_below"] <= 0.8 < reg["d_c"] < 1.0 <= reg["strong_above"]
    assert reg["mu_strong"] == pytest.approx(np.median(mu[-2:]), rel=1e-12)
    assert np.isnan(sign_change(d, np.abs(fn)))


def test_fe_studies_share_the_base_case_once():
    from contactlab.cli import available_commands
    from contactlab.sweep.builtins import builtin_spec
    from contactlab.sweep.spec import sweepable

    spec = builtin_spec("fe-studies", sweepable(available_commands()))
    # 5 + 7 + 7 + 9 values; the seed's case appears in all four studies (h/H 0.02, Cl/Cs 3, eps 0.75, mu 0.3)
    assert len(spec.points) == 5 + 7 + 7 + 9 - 3
    with pytest.raises(Exception, match="same configuration"):
        parse_spec(
            {"command": "indent", "runs": [{"contact.mu": 0.3}, {"contact.mu": 0.3}]},
            "x",
            sweepable(available_commands()),
        )


def test_bench_measures_dask_cost_per_task():
    from contactlab.sweep.bench import task_figures

    figures = task_figures(workers=1, roundtrips=3, batch=10)
    assert 0 < figures["task_overhead_ms"] < 1e3 and 0 < figures["task_roundtrip_ms"] < 1e3
    assert figures["cluster_start_s"] > 0


def test_slide_runs_draw_their_figures_in_the_workers(tmp_path):
    """A dask worker's process is daemonic and may not fork: the figures are drawn in it."""
    spec = tmp_path / "slide.toml"
    spec.write_text(
        'command = "slide"\n[set]\n"lattice.nx" = 30\n"lattice.ny" = 30\n"ball.radius" = 6\n'
        '"protocol.slide_distance" = 3\n"protocol.pull_off" = false\n[grid]\n"protocol.indentation" = [0.5, 1.0]\n'
    )
    out = tmp_path / "sw"
    res = _sweep(spec, "--out", out, "--workers", 2)
    assert res.returncode == 0, res.stderr
    table = pd.read_csv(out / "results.csv")
    assert (table["status"] == "ok").all(), table["error"].tolist()
    for run_id in table["id"]:
        assert {"timeseries.png", "maps.png", "summary.json"} <= {p.name for p in (out / "runs" / run_id).iterdir()}
