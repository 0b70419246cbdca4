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


# --------------------------------------------------------------- logs as labs write them (issue 30)
def _clock(t: np.ndarray, start_s: float) -> list[str]:
    """Times t (s) as times of day hh:mm:ss.fff from start_s (s after midnight)."""
    s = (start_s + np.asarray(t, float)) % 86400
    return [f"{int(v // 3600):02d}:{int(v % 3600 // 60):02d}:{v % 60:06.3f}" for v in s]


def _lines(frame: pd.DataFrame, d: str = ",", dec: str = ".", trailing: str = "") -> list[str]:
    def cell(v):
        return (f"{v:.9g}".replace(".", dec)) if isinstance(v, float) else str(v)

    return [d.join(cell(v) for v in row) + trailing for row in frame.itertuples(index=False)]


@pytest.fixture(scope="module")
def lab(logs):
    """One file per class of lab log, from the same experiment as ``logs`` (320 s at 1 Hz)."""
    files, _, d = logs
    log, area = pd.read_csv(files["forces"]), pd.read_csv(files["area"])
    out = {}

    def put(name: str, lines: list[str]) -> None:
        out[name] = d / f"{name}.csv"
        out[name].write_text("\n".join(lines) + "\n")

    head_f, head_a = ",".join(log.columns), ",".join(area.columns)
    again, _, _ = synthetic_experiment(PROTO, tau0=0.05, noise=0.02, seed=4)  # a second acquisition
    put("forces_restart", [head_f, *_lines(log), *_lines(again)])
    put("area_restart", [head_a, *_lines(area), *_lines(area.assign(area_mm2=area["area_mm2"] * 1.01))])
    put("forces_trailing", [head_f, *_lines(log, trailing=",")])
    put("forces_neg_fz", [head_f, *_lines(log.assign(Fz_N=-log["Fz_N"]))])
    put("area_ms", [head_a, *_lines(area.assign(t_s=area["t_s"] * 1000))])
    put("forces_ms", [head_f, *_lines(log.assign(t_s=log["t_s"] * 1000))])
    tod = log.assign(t_s=_clock(log["t_s"], 23 * 3600 + 57 * 60)).rename(columns={"t_s": "time"})
    put("forces_midnight", ["time,Fx_N,Fy_N,Fz_N", *_lines(tod)])
    put("area_midnight", ["time,area_mm2", *_lines(area.assign(t_s=_clock(area["t_s"], 23 * 3600 + 57 * 60)))])
    # 5 March 2026 23:57 to 6 March 00:02: read month first it is 3 May to 3 June
    stamp = pd.Timestamp("2026-03-05 23:57:00") + pd.to_timedelta(log["t_s"], unit="s")
    put("forces_ddmm", ["timestamp;Fx_N;Fy_N;Fz_N", *_lines(log.assign(t_s=stamp.dt.strftime("%d.%m.%Y %H:%M:%S")),
                                                              d=";", dec=",")])  # fmt: skip
    a_stamp = pd.Timestamp("2026-03-05 23:57:00") + pd.to_timedelta(area["t_s"], unit="s")
    put("area_ddmm", ["timestamp;area_mm2", *_lines(area.assign(t_s=a_stamp.dt.strftime("%d.%m.%Y %H:%M:%S")),
                                                    d=";", dec=",")])  # fmt: skip
    # frames every 10 s (the merge tolerance is 15 s); every row written twice, or two frames per time stamp
    coarse = area.iloc[::10].reset_index(drop=True)
    put("area_coarse", [head_a, *_lines(coarse)])
    put("area_dup_rows", [head_a, *(ln for ln in _lines(coarse) for _ in (0, 1))])
    twice = np.repeat(coarse["area_mm2"].to_numpy(), 2) * np.tile([1.0, 1.001], len(coarse))
    frames = pd.DataFrame({"frame": np.arange(twice.size), "t_s": np.repeat(coarse["t_s"].to_numpy(), 2),
                           "area_mm2": twice})  # fmt: skip
    put("area_dup_times", ["frame,t_s,area_mm2", *_lines(frames)])
    # ISO 8601 across the spring DST switch: 01:59:59+01:00 is followed by 03:00:00+02:00
    utc = pd.Timestamp("2026-03-29 00:57:00") + pd.to_timedelta(log["t_s"], unit="s")
    off = np.where(utc < pd.Timestamp("2026-03-29 01:00:00"), 1, 2)
    iso = [
        (u + pd.Timedelta(hours=int(o))).strftime("%Y-%m-%dT%H:%M:%S") + f"+0{o}:00"
        for u, o in zip(utc, off, strict=True)
    ]
    put("forces_dst", ["timestamp,Fx_N,Fy_N,Fz_N", *_lines(log.assign(t_s=iso))])
    # naive local time at the end of summer time: 02:59:59 is followed by 02:00:00
    local = pd.Timestamp("2026-10-25 02:57:00") + pd.to_timedelta(log["t_s"], unit="s")
    local = local.where(local < pd.Timestamp("2026-10-25 03:00:00"), local - pd.Timedelta(hours=1))
    put("forces_dst_naive", ["timestamp,Fx_N,Fy_N,Fz_N", *_lines(log.assign(t_s=local.astype(str)))])
    # a table the reader cannot make sense of: a row wider than the header, the header repeated
    wide = _lines(log, d=";", dec=",")
    wide[56] += ";7,5"
    put("forces_wide_row", ["t_s;Fx_N;Fy_N;Fz_N", *wide])
    put("forces_two_headers", [head_f, *_lines(log.iloc[:100]), head_f, *_lines(log.iloc[100:])])
    put("forces_no_header", _lines(log))
    return out


LAB_REFUSED = [
    # (forces, area, extra args, needles in the one line)
    ("forces_restart", "area", [], ["forces_restart.csv", "'t_s'", "data row 321, line 322", "--forces/--area"]),
    ("forces", "area_restart", [], ["area_restart.csv", "'t_s'", "data row 321, line 322", "--forces/--area"]),
    ("forces_neg_fz", "area", [], ["forces_neg_fz.csv", "'Fz_N'", "negative", "--fz-sign -1"]),
    ("forces", "area", ["--fz-sign", "-1"], ["forces.csv", "'Fz_N'", "leave out --fz-sign -1"]),
    ("forces", "area_ms", [], ["forces.csv", "area_ms.csv", "0 to 319 s", "0 to 319000 s", "ms"]),
    ("forces_ms", "area", [], ["forces_ms.csv", "area.csv", "0 to 319000 s", "0 to 319 s", "ms"]),
    ("forces_dst_naive", "area", [], ["forces_dst_naive.csv", "'timestamp'", "data row 181, line 182", "UTC offset"]),
    ("forces_wide_row", "area", [], ["forces_wide_row.csv", "line 58", "5 fields", "names 4", "';'", "decimal ','"]),
    ("forces_two_headers", "area", [], ["forces_two_headers.csv", "line 102 repeats the header", "--forces/--area"]),
    ("forces_no_header", "area", [], ["forces_no_header.csv", "no header line", "line 1", "t_s,Fx_N,Fy_N,Fz_N"]),
]


@pytest.mark.parametrize(("forces", "area", "extra", "needles"), LAB_REFUSED, ids=lambda v: str(v)[:30])
def test_lab_logs_refused_in_one_line_and_left_intact(logs, lab, good_run, capsys, forces, area, extra, needles):
    files, _, d = logs
    before, inputs = fingerprint(good_run), fingerprint(d)
    code, err = run(capsys, "curves", "--forces", lab.get(forces, files.get(forces)), "--area",
                    lab.get(area, files.get(area)), *extra, "--out", good_run, "--force", "--quiet")  # fmt: skip
    assert_refused(code, err, *needles)
    assert fingerprint(good_run) == before, "a refused rerun changed the earlier run's directory"
    assert fingerprint(d) == inputs, "the user's files changed"


LAB_READ = [
    # (forces, area, extra args, the clean area log it must agree with, rtol on tau0)
    ("forces_trailing", "area", [], "area", 1e-6),
    ("forces_neg_fz", "area", ["--fz-sign", "-1"], "area", 1e-6),
    ("forces_midnight", "area_midnight", [], "area", 1e-6),
    ("forces_midnight", "area", [], "area", 1e-6),
    ("forces_ddmm", "area_ddmm", [], "area", 1e-6),
    ("forces", "area_dup_rows", [], "area_coarse", 1e-6),
    ("forces", "area_dup_times", [], "area_coarse", 2e-3),  # the two frames of a time stamp differ by 0.1 %
    ("forces_dst", "area", [], "area", 1e-6),
]


@pytest.mark.parametrize(("forces", "area", "extra", "ref", "rtol"), LAB_READ, ids=lambda v: str(v)[:30])
def test_lab_logs_read_right(logs, lab, tmp_path, capsys, forces, area, extra, ref, rtol):
    """Trailing delimiters, compression negative with --fz-sign -1, time of day across midnight,
    dd.mm.yyyy dates (with ';' and decimal commas), duplicate area rows and time stamps (beside
    forces sampled ten times as often), and ISO time stamps across a DST switch give the clean
    logs' curves and landmarks."""
    from analysis.curves import analyse_curves

    files, _, _ = logs
    out = tmp_path / "out"
    code, err = run(capsys, "curves", "--forces", lab.get(forces, files.get(forces)), "--area",
                    lab.get(area, files.get(area)), *extra, "--out", out, "--quiet")  # fmt: skip
    assert code == 0, err
    s, clean = _strict_json(out / "summary.json"), analyse_curves(files["forces"], lab.get(ref, files.get(ref))).summary
    assert s["phase_names"] == clean["phase_names"]
    assert s["tau0_MPa"] == pytest.approx(clean["tau0_MPa"], rel=rtol)
    assert s["stiction_peak_N"] == pytest.approx(clean["stiction_peak_N"], rel=1e-6)
    assert s["stiction_time_s"] == pytest.approx(clean["stiction_time_s"], abs=1e-6)
    assert s["reversal_times_s"] == pytest.approx(clean["reversal_times_s"], abs=1e-6)
    c = pd.read_csv(out / "curves.csv")
    assert c["t_s"].iloc[0] == 0 and c["t_s"].iloc[-1] == 319 and (np.diff(c["t_s"]) > 0).all()
    assert s["input_quality"]["forces_without_area"] == 0
    if area == "area_dup_rows":
        assert s["input_quality"]["area"]["duplicate_rows"] == 32
        assert "32 exact duplicate rows" in (out / "log.txt").read_text(), "the duplicates are warned of"


SNIFFED = [
    # (delimiter, decimal, preamble, units row): every one read like the plain CSV
    (";", ",", ["# LoadCell export", "# operator: A; 29.03.2026"], "s;N;N;N"),
    ("\t", ",", ["Instrument: X", "Rate: 1 Hz", ""], "[s]\t[N]\t[N]\t[N]"),
    (" ", ".", [], "(s) (N) (N) (N)"),
    (",", ".", ["# one line"] * 7, "s,mN,mN,mN"),
    ("|", ".", ["Exported by Y, version 2"], None),
]


@pytest.mark.parametrize(("delim", "dec", "preamble", "units"), SNIFFED, ids=["semi", "tab", "ws", "mN", "pipe"])
def test_delimiter_decimal_preamble_and_units_are_sniffed(logs, good_run, tmp_path, capsys, delim, dec, preamble,
                                                          units):  # fmt: skip
    files, _, _ = logs
    log = pd.read_csv(files["forces"])
    if units and "mN" in units:
        log[["Fx_N", "Fy_N", "Fz_N"]] *= 1000  # the units row says mN
    f = tmp_path / "forces.txt"
    sep = "   " if delim == " " else delim
    rows = [sep.join(log.columns), *([units.replace(" ", sep)] if units else []), *_lines(log, d=sep, dec=dec)]
    f.write_text("\n".join([*preamble, *rows]) + "\n")
    out = tmp_path / "out"
    code, err = run(capsys, "curves", "--forces", f, "--area", files["area"], "--out", out, "--quiet")
    assert code == 0, err
    s, clean = _strict_json(out / "summary.json"), _strict_json(good_run / "summary.json")
    assert s["tau0_MPa"] == pytest.approx(clean["tau0_MPa"], rel=1e-6)
    assert s["stiction_peak_N"] == pytest.approx(clean["stiction_peak_N"], rel=1e-6)
    fmt = s["input_quality"]["forces"].get("format", {})
    assert fmt.get("decimal", ".") == dec
    assert s["input_quality"]["forces"]["rows"] == 320
