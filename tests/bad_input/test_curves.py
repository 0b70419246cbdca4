"""`contactlab curves` on bad logs and options: refused in one line before the run directory is
touched, or warned and counted in summary.json; never NaN or Infinity in summary.json."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from refusals import assert_refused, fingerprint, run

from analysis.synthetic import Protocol, synthetic_experiment

PROTO = Protocol(indentation=30, hold=10, slide=120, ret=120, pull_off=30, rest=10)


@pytest.fixture(scope="module")
def logs(tmp_path_factory):
    """A small synthetic experiment (320 s at 1 Hz), variants of its logs, and a good curves run."""
    d = tmp_path_factory.mktemp("curves")
    log, area, _ = synthetic_experiment(PROTO, tau0=0.05, noise=0.02, seed=3)
    files = {}

    def put(name: str, frame: pd.DataFrame) -> None:
        files[name] = d / f"{name}.csv"
        frame.to_csv(files[name], index=False)

    put("forces", log)
    put("area", area)
    put("area_later", area.assign(t_s=area["t_s"] + 10_000))
    put("area_half", area.loc[area["t_s"] < 150])
    put("forces_text_col", log.astype({"Fx_N": object}).assign(Fx_N="n/a"))
    put("area_text_col", area.astype({"area_mm2": object}).assign(area_mm2="big"))
    bad_t = log.astype({"t_s": object})
    bad_t.loc[7, "t_s"] = "noon"
    put("forces_text_time", bad_t)
    inf_t = log.copy()
    inf_t.loc[7, "t_s"] = np.inf
    put("forces_inf_time", inf_t)
    put("forces_header_only", log.iloc[:0])
    text = log.astype({"Fx_N": object})
    text.loc[60:62, "Fx_N"] = "x"
    put("forces_text_cells", text)
    inf = log.copy()
    inf.loc[100, "Fx_N"] = np.inf
    put("forces_inf_cell", inf)
    block = log.copy()
    block.loc[100:110, ["Fx_N", "Fz_N"]] = np.nan
    put("forces_nan_block", block)
    fy = log.copy()
    fy.loc[5:9, "Fy_N"] = np.nan
    put("forces_fy_empty", fy)
    good = d / "good"
    (d / "not_frames").mkdir()
    return files, good, d


@pytest.fixture(scope="module")
def good_run(logs):
    files, good, _ = logs
    from contactlab.cli import main

    assert main(["curves", "--forces", str(files["forces"]), "--area", str(files["area"]), "--out", str(good),
                 "--quiet"]) == 0  # fmt: skip
    return good


REFUSED = [
    # (forces, area, extra args, needles in the one line)
    ("forces", "area_later", [], ["forces.csv", "area_later.csv", "do not overlap", "0 to 319 s", "10000 to 10319 s"]),
    ("forces_text_col", "area", [], ["forces_text_col.csv", "'Fx_N'", "no finite number"]),
    ("forces", "area_text_col", [], ["area_text_col.csv", "'area_mm2'", "no finite number"]),
    ("forces_text_time", "area", [], ["forces_text_time.csv", "'t_s'", "data row 8"]),
    ("forces_inf_time", "area", [], ["forces_inf_time.csv", "'t_s'"]),
    ("forces_header_only", "area", [], ["forces_header_only.csv"]),
    ("missing", "area", [], ["missing.csv", "no such file"]),
    ("forces", "area", ["--radius", "-1"], ["--radius -1", "> 0"]),
    ("forces", "area", ["--radius", "inf"], ["--radius inf"]),
    ("forces", "area", ["--radius", "nan"], ["--radius nan"]),
    ("forces", "area", ["--modulus", "0"], ["--modulus 0", "> 0"]),
    ("forces", "area", ["--modulus", "-3"], ["--modulus -3"]),
    ("forces", "area", ["--poisson", "0.7"], ["--poisson 0.7", "[0, 0.5]"]),
    ("forces", "area", ["--poisson", "-0.2"], ["--poisson -0.2"]),
    ("forces", "area", ["--poisson", "nan"], ["--poisson nan"]),
    ("forces", "area", ["--depth", "-0.5"], ["--depth -0.5", ">= 0"]),
    ("forces", "area", ["--depth", "inf"], ["--depth inf"]),
    ("forces", "area", ["--zoom", "200,100"], ["--zoom 200,100", "before"]),
    ("forces", "area", ["--zoom", "100,100"], ["--zoom 100,100", "before"]),
    ("forces", "area", ["--zoom", "900,1000"], ["--zoom 900,1000", "0 to 319 s"]),
    ("forces", "area", ["--zoom", "nan,3"], ["--zoom nan,3", "finite"]),
    ("forces", "area", ["--changes", "NOT_FRAMES"], ["--changes", "no area.csv"]),
]


@pytest.mark.parametrize(("forces", "area", "extra", "needles"), REFUSED, ids=lambda v: str(v)[:30])
def test_refused_in_one_line_and_the_old_run_kept(logs, good_run, capsys, forces, area, extra, needles):
    files, _, d = logs
    before = fingerprint(good_run)
    extra = [str(d / "not_frames") if e == "NOT_FRAMES" else e for e in extra]
    f = files.get(forces, d / f"{forces}.csv")
    code, err = run(capsys, "curves", "--forces", f, "--area", files[area], *extra, "--out", good_run, "--force",
                    "--quiet")  # fmt: skip
    assert_refused(code, err, *needles)
    assert fingerprint(good_run) == before, "a refused rerun changed the earlier run's directory"


def _strict_json(path):
    def refuse(token):
        raise AssertionError(f"{path} holds {token}, which is not JSON")

    return json.loads(path.read_text(), parse_constant=refuse)


WARNED = [
    # (forces, area, kind, column, count, rows dropped)
    ("forces_text_cells", "area", "non_numeric", "Fx_N", 3, 3),
    ("forces_inf_cell", "area", "non_finite", "Fx_N", 1, 1),
    ("forces_nan_block", "area", "empty", "Fz_N", 11, 11),
    ("forces_fy_empty", "area", "empty", "Fy_N", 5, 0),
]


@pytest.mark.parametrize(("forces", "area", "kind", "column", "count", "dropped"), WARNED)
def test_bad_cells_are_counted_and_do_not_change_the_phases(logs, good_run, tmp_path, capsys, forces, area, kind,
                                                            column, count, dropped):  # fmt: skip
    files, _, _ = logs
    out = tmp_path / "out"
    code, err = run(capsys, "curves", "--forces", files[forces], "--area", files[area], "--out", out, "--quiet")
    assert code == 0, err
    s = _strict_json(out / "summary.json")
    q = s["input_quality"]["forces"]
    assert q[kind][column] == count and q["rows_dropped"] == dropped and q["rows"] == 320
    clean = _strict_json(good_run / "summary.json")
    assert s["phase_names"] == clean["phase_names"] == ["slide", "return"], "a bad block split a sliding phase"
    assert s["Fx_peak_N"] == pytest.approx(clean["Fx_peak_N"], rel=0.05), "a bad cell became the maximum force"
    assert s["tau0_MPa"] == pytest.approx(clean["tau0_MPa"], rel=0.05)
    assert "Traceback" not in err
    log = (out / "log.txt").read_text()
    assert f"{count} " in log and column in log, "the warning names the count and the column"


def test_partial_overlap_is_counted_and_summary_is_strict_json(logs, tmp_path, capsys):
    files, _, _ = logs
    out = tmp_path / "half"
    code, err = run(capsys, "curves", "--forces", files["forces"], "--area", files["area_half"], "--out", out,
                    "--quiet")  # fmt: skip
    assert code == 0, err
    s = _strict_json(out / "summary.json")
    assert s["input_quality"]["forces_without_area"] > 100
    assert None in s["tau0_MPa"] or s["mu_eq11"] is None, "an absent landmark is written null"
    assert "NaN" not in (out / "summary.json").read_text() and "Infinity" not in (out / "summary.json").read_text()
