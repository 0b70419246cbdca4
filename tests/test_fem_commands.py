"""`contactlab indent` / `contactlab study`, the public API, demo and bench (the names of docs/outputs.md)."""

from __future__ import annotations

import pandas as pd

from contactlab.cli import main
from fem_indent import default_config, demo, run_indent
from fem_indent.results import SUMMARY_COLUMNS, SURFACE_COLUMNS
from fem_indent.solver import HISTORY_COLUMNS

SHORT = ["--set", "time.end=2", "--set", "time.dt=1", "--set", "time.output_times=[0, 2]"]


def test_indent_command_writes_the_contract_files(cli, tmp_path):
    out = tmp_path / "run"
    res = cli("indent", "--out", out, "--quiet")
    assert res.returncode == 0, res.stderr
    for name in (
        "config.toml",
        "run.json",
        "surface.csv",
        "summary.csv",
        "history.csv",
        "fields_0.vtu",
        "fields_60.vtu",
        "surface.png",
    ):
        assert (out / name).is_file(), name
    surf = pd.read_csv(out / "surface.csv")
    assert list(surf.columns) == SURFACE_COLUMNS
    assert set(surf["state"]) <= {"open", "stick", "slip"}
    summ = pd.read_csv(out / "summary.csv")
    assert list(summ.columns[: len(SUMMARY_COLUMNS)]) == SUMMARY_COLUMNS
    assert list(summ["time_s"]) == [0.0, 60.0]
    assert (summ["depth_mm"] > 0).all() and (summ["load"] == 10500.0).all()
    hist = pd.read_csv(out / "history.csv")
    assert list(hist.columns) == HISTORY_COLUMNS == ["time_s", "depth_mm", "load", "contact_width_mm"]
    assert len(hist) == 121 and hist["time_s"].iloc[0] == 0.0 and hist["time_s"].iloc[-1] == 60.0
    assert (hist["load"] == 10500.0).all() and (hist["contact_width_mm"] == 400.0).all()
    assert list(hist["depth_mm"].iloc[[0, -1]]) == list(summ["depth_mm"])
    import meshio

    m = meshio.read(out / "fields_60.vtu")
    assert m.point_data["displacement"].shape == (m.points.shape[0], 3)
    assert "stress_yy" in m.cell_data


def test_bad_input_exits_2_naming_the_key(tmp_path, capsys):
    code = main(["indent", "--set", "substrate.nu=0.6", "--out", str(tmp_path / "o"), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2 and "substrate.nu" in err and "(-1, 0.5)" in err


def test_unsettled_contact_exits_1_after_writing_completed_output_times(tmp_path, capsys):
    out = tmp_path / "o"
    args = [
        "indent",
        "--out",
        str(out),
        "--quiet",
        "--set",
        'geometry.indenter="cylinder"',
        "--set",
        "geometry.indenter_radius=2000",
        "--set",
        "geometry.layer_thickness=0",
        "--set",
        'load.history="ramp"',
        "--set",
        "load.ramp_time=1",
        "--set",
        "solver.max_events=1",
        *SHORT,
    ]
    code = main(args)
    err = capsys.readouterr().err
    assert code == 1, err
    assert "t = 0 s" in err and "increment" in err
    summ = pd.read_csv(out / "summary.csv")
    assert list(summ["time_s"]) == [0.0]
    assert (out / "fields_0.vtu").is_file()
    assert list(pd.read_csv(out / "history.csv")["time_s"]) == [0.0]  # the step ends reached


def test_study_command_with_a_base_case(tmp_path, capsys):
    base = tmp_path / "base.toml"
    base.write_text(
        default_config().replace({"time.end": 2.0, "time.dt": 1.0, "time.output_times": [0.0, 2.0]}).to_toml()
    )
    out = tmp_path / "s"
    code = main(["study", str(base), "micro-slip", "--out", str(out), "--quiet", "--set", "contact.mu=0.4"])
    assert code == 0, capsys.readouterr().err
    df = pd.read_csv(out / "study.csv")
    assert list(df.columns[:2]) == ["eps_mm", "time_s"]
    assert set(SUMMARY_COLUMNS) <= set(df.columns)
    assert sorted(df["eps_mm"].unique()) == [0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0]
    assert sorted(df["time_s"].unique()) == [0.0, 2.0]
    assert (out / "study_micro-slip.png").is_file() and (out / "config.toml").is_file()
    assert "mu = 0.4" in (out / "config.toml").read_text()
    bad = tmp_path / "bad"
    code = main(["study", "friction", "--out", str(bad), "--quiet", "--set", "time.dt=0"])
    assert code == 2 and "time.dt" in capsys.readouterr().err and not bad.exists()


def test_api_result_save_and_demo(tmp_path):
    res = run_indent(default_config().replace({"time.end": 1.0, "time.output_times": [0.0, 1.0]}))
    files = res.save(tmp_path / "api")
    assert {f.name for f in files} >= {"surface.csv", "summary.csv", "fields_0.vtu", "fields_1.vtu", "surface.png"}
    figs = demo(tmp_path / "demo", quiet=True)
    assert figs and all(f.suffix == ".png" and f.is_file() for f in figs)
    assert (tmp_path / "demo" / "summary.csv").is_file() and (tmp_path / "demo" / "study.csv").is_file()


def test_bench_quick_returns_the_contract_keys():
    from fem_indent.bench import run_bench

    b = run_bench(quick=True)
    assert {"paper_case_s", "refined_case_s", "dof", "lab_sphere_s"} <= set(b)
    assert b["paper_case_s"] > 0 and b["dof"] > 10000
    assert b["lab_sphere_s"] > 0 and b["lab_sphere_steps"] == 200
