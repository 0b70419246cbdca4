"""The `contactlab` command surface: subcommands, config round trip, exit codes for bad input."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

import pytest

import contactlab
from contactlab.cli import available_commands, build_parser, main

CONTRACT_COMMANDS = {"demo", "slide", "indent", "study", "frames", "curves", "bench", "config"}


def _schema(name: str):
    return next(c.schema() for c in available_commands() if c.name == name)


def test_help_lists_the_subcommands(cli):
    res = cli("--help")
    assert res.returncode == 0
    listed = {line.split()[0] for line in res.stdout.splitlines() if line.startswith("    ")}
    assert CONTRACT_COMMANDS <= listed, f"missing: {CONTRACT_COMMANDS - listed}"


def test_version(cli):
    res = cli("--version")
    assert res.returncode == 0 and contactlab.__version__ in res.stdout


@pytest.mark.parametrize("name", sorted(CONTRACT_COMMANDS - {"config"}))
def test_every_subcommand_has_help_and_quiet(name: str, capsys):
    with pytest.raises(SystemExit) as ex:
        main([name, "--help"])
    assert ex.value.code == 0
    out = capsys.readouterr().out
    assert "--quiet" in out and "-v" in out


def test_writing_subcommands_take_out_and_force():
    parser = build_parser(available_commands())
    sub = next(a for a in parser._actions if a.dest == "command").choices
    for name in ("demo", "slide", "indent", "study", "frames", "curves"):
        opts = {o for a in sub[name]._actions for o in a.option_strings}
        assert {"--out", "--force"} <= opts, name


@pytest.mark.parametrize("which", ["indent", "slide"])
def test_config_round_trips_through_file_and_set(which: str, cli, tmp_path: Path):
    res = cli("config", which)
    assert res.returncode == 0, res.stderr
    path = tmp_path / "my.toml"
    path.write_text(res.stdout)
    schema = _schema(which)
    assert schema.load(path) == schema.defaults()
    assert tomllib.loads(res.stdout) == schema.defaults().to_dict()
    # every key is documented in the commented TOML
    for key in schema.keys:
        assert f"{key.name} = " in res.stdout, key.path
    # change one numeric key via --set, save, reload: identical
    key = next(k for k in schema.keys if k.kind == "float" and k.high is None)
    changed = schema.load(path, [f"{key.path}={key.default * 2 + 1}"])
    saved = tmp_path / "changed.toml"
    saved.write_text(changed.to_toml())
    assert schema.load(saved) == changed
    assert changed.get(key.path) == key.default * 2 + 1


def test_misspelt_key_exits_2_naming_file_key_and_closest(cli, tmp_path: Path):
    cfg = tmp_path / "bad.toml"
    cfg.write_text("[contact]\nmuu = 0.3\n")
    out = tmp_path / "out"
    res = cli("indent", cfg, "--out", out, "--quiet")
    assert res.returncode == 2, res.stderr
    assert str(cfg) in res.stderr and "contact.muu" in res.stderr and "contact.mu" in res.stderr
    assert not out.exists(), "bad input must not leave a run directory behind"


def test_out_of_range_value_exits_2_naming_key_and_range(cli, tmp_path: Path):
    res = cli("indent", "--set", "substrate.nu=0.7", "--out", tmp_path / "o", "--quiet")
    assert res.returncode == 2
    assert "substrate.nu" in res.stderr and "0.7" in res.stderr and "0.5" in res.stderr


def test_wrong_type_exits_2(cli, tmp_path: Path):
    res = cli("slide", "--set", "lattice.nx=ten", "--out", tmp_path / "o", "--quiet")
    assert res.returncode == 2 and "lattice.nx" in res.stderr


def test_non_empty_out_is_refused_without_force(cli, tmp_path: Path):
    out = tmp_path / "busy"
    out.mkdir()
    (out / "keep.txt").write_text("x")
    res = cli("indent", "--out", out, "--quiet")
    assert res.returncode == 2 and "--force" in res.stderr
    assert [p.name for p in out.iterdir()] == ["keep.txt"]


def test_bench_without_target_is_a_usage_error(cli):
    res = cli("bench")
    assert res.returncode == 2


def test_a_wrong_argument_is_refused_in_one_line_naming_it(cli, tmp_path: Path):
    for args, needle in [
        (("sweep", "--builtin", "mu-vs-depth", "--out", tmp_path / "s", "--workers", "abc"), "--workers"),
        (("slide", "--quiet"), "--out"),
        (("slide", "--out", tmp_path / "o", "--bogus"), "--bogus"),
        (("nosuch",), "nosuch"),
    ]:
        res = cli(*args)
        assert res.returncode == 2, res.stderr
        assert needle in res.stderr and len(res.stderr.strip().splitlines()) == 1, res.stderr
    assert not (tmp_path / "o").exists() and not (tmp_path / "s").exists()


def test_a_run_repeats_from_its_saved_config_alone(cli, tmp_path: Path):
    first = tmp_path / "first"
    res = cli("indent", "--set", "time.end=5", "--set", "time.output_times=[0, 5]", "--set", "contact.mu=0.5",
              "--out", first, "--quiet")  # fmt: skip
    assert res.returncode == 0, res.stderr
    again = tmp_path / "again"
    res = cli("indent", first / "config.toml", "--out", again, "--quiet")
    assert res.returncode == 0, res.stderr
    assert (first / "config.toml").read_text() == (again / "config.toml").read_text()
    assert (first / "summary.csv").read_text() == (again / "summary.csv").read_text()
    info = json.loads((again / "run.json").read_text())
    assert info["status"] == "ok" and info["exit_code"] == 0 and "solve" in info["stages"]


def test_force_rerun_leaves_nothing_of_the_previous_run(cli, tmp_path: Path):
    out = tmp_path / "run"
    first = cli("indent", "--set", "time.end=2", "--set", "time.output_times=[0, 1, 2]", "--out", out, "--quiet")
    assert first.returncode == 0, first.stderr
    assert (out / "fields_1.vtu").is_file()
    again = cli(
        "indent", "--set", "time.end=2", "--set", "time.output_times=[0, 2]", "--out", out, "--force", "--quiet"
    )
    assert again.returncode == 0, again.stderr
    assert not (out / "fields_1.vtu").exists(), "a file of the earlier run stayed beside the new one"


def test_force_into_a_folder_that_is_not_a_run_deletes_nothing(cli, tmp_path: Path):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "notes.txt").write_text("keep me")
    res = cli("indent", "--set", "time.end=1", "--set", "time.output_times=[0, 1]", "--out", out, "--force", "--quiet")
    assert res.returncode == 0, res.stderr
    assert (out / "notes.txt").read_text() == "keep me"


def test_bad_paths_and_files_exit_2_in_one_line(cli, tmp_path: Path):
    afile = tmp_path / "afile"
    afile.write_text("x")
    binary = tmp_path / "latin1.toml"
    binary.write_bytes("[contact]\nmu = 0.3 # r\xe9sum\xe9\n".encode("latin-1"))
    for args, needle in [
        (("indent", "--out", afile / "below", "--quiet"), str(afile)),
        (("indent", binary, "--out", tmp_path / "o", "--quiet"), "UTF-8"),
    ]:
        res = cli(*args)
        assert res.returncode == 2, res.stderr
        assert needle in res.stderr and len(res.stderr.strip().splitlines()) == 1, res.stderr
        assert "Traceback" not in res.stderr


def test_sigterm_keeps_the_results_and_records_the_signal(tmp_path: Path):
    import signal
    import subprocess
    import sys
    import time

    out = tmp_path / "study"
    proc = subprocess.Popen(
        [sys.executable, "-m", "contactlab", "study", "all", "--out", str(out), "--quiet"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    deadline = time.monotonic() + 300

    def runs_done() -> int:
        try:
            return max(0, len((out / "results.csv").read_text().splitlines()) - 1)
        except OSError:
            return 0

    while runs_done() < 2 and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.1)  # two runs are done: the study is under way
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode != 0, "the signal came after the study ended: it runs 25 FE runs, two were done"
    assert proc.returncode == 128 + signal.SIGTERM, err
    assert "SIGTERM" in err and "Traceback" not in err
    info = json.loads((out / "run.json").read_text())
    assert info["signal"] == "SIGTERM" and info["status"] == "interrupted"
    assert list(out.glob("study_*.csv")), "the runs done before the signal are tabulated"
    assert (out / "results.csv").is_file()


def test_library_warnings_go_to_the_run_log_and_are_counted(tmp_path: Path, monkeypatch, capsys):
    import numpy as np

    from contactlab import registry
    from contactlab.commands import Command, Registration

    def noisy(ctx) -> int:
        np.log(np.zeros(2))  # RuntimeWarning: divide by zero
        return 0

    real = registry.registrations()
    extra = Registration("noisy", commands=(Command("noisy", "warns", noisy),))
    monkeypatch.setattr(registry, "registrations", lambda: (*real, extra))
    out = tmp_path / "run"
    assert main(["noisy", "--out", str(out), "--quiet"]) == 0
    assert "divide by zero" in (out / "log.txt").read_text()
    assert json.loads((out / "run.json").read_text())["warnings"] == 1
    assert "divide by zero" not in capsys.readouterr().err
