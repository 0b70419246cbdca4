"""Force and area logs as labs write them, from a known truth: read right, or refused in one line.

A small generator (:func:`write_case`) writes a synthetic experiment of known tau0 (steady
sliding, F_x = tau0 A; analysis.synthetic without a stiction spike) as a lab would, each
property varied independently of the others: the delimiter (, ; tab whitespace), the decimal
mark (. ,), a preamble (``#`` lines or free text, any length, a blank line or not), a units row
under the header (``s,N,N,N`` or ``[s],[N],...``), a trailing delimiter on the data rows, the
sign of compression, the time (s; ms named by the units row or the column; time of day, maybe
across midnight; ISO 8601 with its UTC offset, maybe across a DST switch; dd.mm.yyyy and
dd/mm/yyyy dates), the column names (the defaults, or a lab's given with --columns), exact
duplicate rows and repeated time stamps in the area log, gaps, the sampling of both logs, and
whether the area log is a ``frames`` area.csv or written in the lab's style.

A case is read right when the tau0 of both sliding phases is within TAU_RTOL of the truth, the
curves span the experiment's time in s (within two force samples) and the duplicates are
counted; a case with a fault (two acquisitions appended, an area log in ms beside forces in s or
the reverse, compression logged negative without --fz-sign -1, or --fz-sign -1 on a log that
already has it positive) is refused with exit 2 in one stderr line naming the file, the row or
the times, and the option, the files left as they were.

The grid (``GRID``) covers every delimiter x decimal x time format and every fault x delimiter,
the other properties drawn from a seed of the combination; ``HELD_OUT`` are random cases of
seeds not looked at while the reader was written (30 of any kind, a quarter of them with a
fault, and 12 with a fault each; run once at the end, then kept as tests).
"""

from __future__ import annotations

import hashlib
import itertools
import zlib
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pytest

from analysis.curves import curves_of, parse_columns, read_inputs
from analysis.synthetic import Protocol, synthetic_experiment

TAU_RTOL = 0.02  # tau0 of each sliding phase against the truth (the clean log gives about 0.1 %)
PROTO = Protocol(indentation=30, hold=10, slide=120, ret=120, pull_off=30, rest=10)

DELIMITERS = (",", ";", "\t", " ")
DECIMALS = (".", ",")
TIMES = ("s", "ms", "sod_midnight", "tod", "tod_midnight", "iso", "iso_dst_spring", "iso_dst_fall", "dmy",
         "dmy_midnight", "dmy13")  # fmt: skip
FAULTS = ("restart_forces", "restart_area", "area_ms", "forces_ms", "sign", "wrong_option")


@dataclass(frozen=True)
class Case:
    """One lab-style pair of logs: how they are written, and the fault they carry (or "none")."""

    delimiter: str = ","
    decimal: str = "."
    preamble: str = "none"  # none, hash, text
    preamble_lines: int = 0
    blank_after_preamble: bool = False
    units: str = "none"  # none, plain, bracket
    trailing: bool = False
    time: str = "s"
    names: str = "default"  # default, lab
    sign: int = 1  # the sign compression is written with
    dups: str = "none"  # none, all, some, same_time (area log)
    gap: bool = False
    dt_f: float = 1.0  # force sampling (s)
    area_every: int = 1  # the area log has every n-th instant of the force log
    area_style: str = "lab"  # lab, frames
    fault: str = "none"
    tau0: float = 0.05
    seed: int = 0

    def valid(self) -> Case:
        """The case made consistent: a decimal comma needs another delimiter, whitespace needs
        fields without spaces (no date-and-time column) and no trailing delimiter, ms needs a
        unit named, seconds of the day an area log on the same clock, restarts time in s or ms
        (a clock of the day that starts again looks like the next day), the unit faults numeric
        seconds. A ``frames`` area.csv counts s from the force log's first row, whatever its format."""
        c = self
        if c.delimiter == "," and c.decimal == ",":
            c = replace(c, decimal=".")
        if c.delimiter == " " and c.time.startswith("dmy"):
            c = replace(c, delimiter=";")
        if c.delimiter == " ":
            c = replace(c, trailing=False)
        if c.time == "sod_midnight":  # a clock of the day: the area log must share it (frames counts from 0)
            c = replace(c, area_style="lab")
        if c.time == "ms" and c.units == "none" and c.names == "lab":  # "Time" in ms and no units row
            c = replace(c, units="plain")
        if c.fault in ("restart_forces", "restart_area") and c.time not in ("s", "ms"):
            c = replace(c, time="s")
        if c.fault in ("area_ms", "forces_ms"):
            c = replace(c, time="s", area_style="lab" if c.fault == "forces_ms" else c.area_style)
        if c.fault == "wrong_option":
            c = replace(c, sign=1)
        if c.fault == "sign":
            c = replace(c, sign=-1)
        if c.fault == "restart_area":
            c = replace(c, area_style="lab", dups="none")
        return c


def draw(rng: np.random.Generator, **fixed) -> Case:
    """A case with every property not in ``fixed`` drawn at random, independently."""
    pick = lambda seq: seq[int(rng.integers(len(seq)))]  # noqa: E731
    fields = dict(
        delimiter=pick(DELIMITERS),
        decimal=pick(DECIMALS),
        preamble=pick(("none", "hash", "text")),
        preamble_lines=int(rng.integers(1, 7)),
        blank_after_preamble=bool(rng.integers(2)),
        units=pick(("none", "plain", "bracket")),
        trailing=bool(rng.integers(2)),
        time=pick(TIMES),
        names=pick(("default", "lab")),
        sign=pick((1, -1)),
        dups=pick(("none", "all", "some", "same_time")),
        gap=bool(rng.integers(2)),
        dt_f=pick((0.5, 1.0)),
        area_every=pick((1, 2, 5)),
        area_style=pick(("lab", "frames")),
        fault="none",
        tau0=float(rng.uniform(0.02, 0.1)),
        seed=int(rng.integers(1 << 30)),
    )
    fields.update(fixed)
    return Case(**fields).valid()


# ------------------------------------------------------------------------------- the writer
PREAMBLE = [
    "Instrument: LoadCell 3000 (S/N 12345)",
    "Operator: A. Smith",
    "Sample rate: 2 Hz",
    "Comment: run 3, soft sample; lubricated",
    "Channels: 4",
    "Exported: 2026-03-29",
]


def _num(x: float, dec: str, fmt: str = "{:.6g}") -> str:
    s = fmt.format(x)
    return s.replace(".", ",") if dec == "," else s


@dataclass
class Written:
    """What write_case wrote: the files, the --columns and --fz-sign to give, the truth, and
    what a refusal must name."""

    forces: Path
    area: Path
    columns: str
    fz_sign: float
    truth: dict
    needles: list[str]
    duplicates: int  # exact duplicate rows in the area log
    span_s: float  # the experiment's duration in s (first to last force sample)


def _time_strings(case: Case, t: np.ndarray, rng: np.random.Generator) -> tuple[list[str], str]:
    """Times t (s from the start) in the case's format, and its units-row token."""
    dec = case.decimal
    if case.time == "s":
        return [_num(v, dec, "{:.3f}") for v in t], "s"
    if case.time == "ms":
        return [_num(v * 1000, dec, "{:.0f}") for v in t], "ms"
    if case.time == "sod_midnight":  # seconds of the day, from 23:57:30
        return [_num((86250.0 + v) % 86400, dec, "{:.3f}") for v in t], "s"
    frac = lambda s: f"{s:06.3f}".replace(".", dec)  # noqa: E731
    if case.time.startswith("tod"):
        start = 23 * 3600 + 57 * 60 + 30 if case.time == "tod_midnight" else float(rng.integers(6, 20) * 3600 + 123)
        out = []
        for v in t:
            s = (start + v) % 86400
            out.append(f"{int(s // 3600):02d}:{int(s % 3600 // 60):02d}:{frac(s % 60)}")
        return out, "hh:mm:ss"
    if case.time.startswith("iso"):
        import datetime as dt

        utc0 = {
            "iso": dt.datetime(2026, 5, 4, 8, 0, 0),
            "iso_dst_spring": dt.datetime(2026, 3, 29, 0, 58, 0),  # 01:00 UTC: +01:00 -> +02:00
            "iso_dst_fall": dt.datetime(2026, 10, 25, 0, 58, 0),  # 01:00 UTC: +02:00 -> +01:00
        }[case.time]
        switch = {
            "iso_dst_spring": (dt.datetime(2026, 3, 29, 1), 1, 2),
            "iso_dst_fall": (dt.datetime(2026, 10, 25, 1), 2, 1),
        }
        out = []
        for v in t:
            u = utc0 + dt.timedelta(seconds=float(v))
            if case.time in switch:
                at, before, after = switch[case.time]
                off = before if u < at else after
            else:
                off = 2
            loc = u + dt.timedelta(hours=off)
            out.append(loc.strftime("%Y-%m-%dT%H:%M:%S.") + f"{loc.microsecond // 1000:03d}+{off:02d}:00")
        return out, "-"
    # dates, day first
    import datetime as dt

    if case.time == "dmy13":
        day, month, sep = int(rng.integers(13, 28)), int(rng.integers(1, 13)), "/"
    else:
        day, month, sep = int(rng.integers(1, 11)), int(rng.integers(1, 13)), "."
    hms = (23, 57, 30) if case.time in ("dmy_midnight", "dmy13") else (int(rng.integers(6, 20)), 0, 0)
    t0 = dt.datetime(2026, month, day, *hms)
    out = []
    for v in t:
        x = t0 + dt.timedelta(seconds=float(v))
        out.append(x.strftime(f"%d{sep}%m{sep}%Y %H:%M:") + frac(x.second + x.microsecond / 1e6))
    return out, "dd.mm.yyyy hh:mm:ss"


def _write(path: Path, case: Case, header: list[str], units: list[str], rows: list[list[str]], lab: bool,
           rng: np.random.Generator) -> list[int]:  # fmt: skip
    """Write one log; returns the physical line number (1-based) of every data row."""
    d = case.delimiter if lab else ","
    lines: list[str] = []
    if lab and case.preamble != "none":
        for k in range(case.preamble_lines):
            text = PREAMBLE[k % len(PREAMBLE)]
            lines.append(("# " + text) if case.preamble == "hash" else text)
        if case.blank_after_preamble:
            lines.append("")

    def join(fields: list[str], trailing: bool) -> str:
        if d == " ":
            return " ".join(f.rjust(24) for f in fields)
        return d.join(fields) + (d if trailing else "")

    lines.append(join(header, False))
    if lab and case.units != "none":
        tokens = [f"[{u}]" if case.units == "bracket" and u not in ("", "-") else u for u in units]
        lines.append(join([u if u or d != " " else "-" for u in tokens], False))
    first = len(lines) + 1
    lines += [join(r, lab and case.trailing) for r in rows]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return list(range(first, first + len(rows)))


def write_case(case: Case, d: Path) -> Written:
    """Write the force and area logs of ``case`` under d (from its own seed) and what to expect."""
    rng = np.random.default_rng(case.seed)
    log, area, truth = synthetic_experiment(PROTO, dt=case.dt_f, tau0=case.tau0, stiction=0.0, noise=0.02,
                                            seed=case.seed)  # fmt: skip
    t = log["t_s"].to_numpy()
    span = float(t[-1] - t[0])
    keep = np.ones(t.size, bool)
    if case.gap:  # a block of force rows missing (a pause of the logger) in the hold phase or the rest
        a = int(rng.choice([int(35 / case.dt_f), int(312 / case.dt_f)]))
        keep[a : a + int(4 / case.dt_f)] = False
    lab = case.names == "lab"
    if lab:
        tname = "Time"
        fnames = ["ForceX", "ForceY", "Load"] if case.delimiter == " " else ["Force X", "Force Y", "Load"]
    else:
        tname = {"s": "t_s", "sod_midnight": "t_s", "ms": "t_ms"}.get(case.time, "timestamp")
        fnames = ["Fx_N", "Fy_N", "Fz_N"]
    aname = ("Area" if case.delimiter == " " else "Contact area") if lab else "area_mm2"
    cols = {}
    if lab:
        cols.update(t=tname, Fx=fnames[0], Fy=fnames[1], Fz=fnames[2])
        if case.area_style == "lab":
            cols["A"] = aname
    elif case.time == "ms":
        cols.update(t="t_ms")
    if case.area_style == "lab" and (lab or case.time == "ms"):
        cols["t_area"] = tname

    # ---- forces
    fz = case.sign * log["Fz_N"].to_numpy()
    tf = t[keep]
    t_str, t_unit = _time_strings(case, tf, np.random.default_rng(case.seed + 1))
    if case.fault == "forces_ms":
        t_str = [_num(v * 1000, case.decimal, "{:.0f}") for v in tf]
    rows = [[ts, _num(fx, case.decimal), _num(fy, case.decimal), _num(z, case.decimal)]
            for ts, fx, fy, z in zip(t_str, log["Fx_N"].to_numpy()[keep], log["Fy_N"].to_numpy()[keep], fz[keep],
                                     strict=True)]  # fmt: skip
    restart_row = None
    if case.fault == "restart_forces":  # a second acquisition appended (its own noise): time starts again at 0
        again = [[r[0], *(_num(float(x.replace(",", ".")) + 0.01, case.decimal) for x in r[1:])] for r in rows]
        restart_row = len(rows)
        rows = rows + again
    f_path = d / "forces_lab.csv"
    f_lines = _write(f_path, case, [tname, *fnames], [t_unit, "N", "N", "N"], rows, True, rng)

    # ---- area
    ia = np.arange(0, t.size, case.area_every)
    ta, aa = t[ia], area["area_mm2"].to_numpy()[ia]
    a_path = d / ("area_frames.csv" if case.area_style == "frames" else "area_lab.csv")
    n_dup = 0
    if case.area_style == "frames":  # `contactlab frames`' area.csv: plain CSV, t_s in s
        frame = np.arange(ta.size)
        ta_str = [f"{v:.3f}" for v in ta] if case.fault != "area_ms" else [f"{v * 1000:.0f}" for v in ta]
        rows_a = [[str(k), s, f"{v:.6g}", "True"] for k, s, v in zip(frame, ta_str, aa, strict=True)]
        header_a, units_a = ["frame", "t_s", "area_mm2", "ok"], ["", "s", "mm2", ""]
        # the frames reader always writes t_s: a lab clock in another format keeps the relative time
    else:
        ta_str, _ = _time_strings(case, ta, np.random.default_rng(case.seed + 1))
        if case.fault == "area_ms":
            ta_str = [_num(v * 1000, case.decimal, "{:.0f}") for v in ta]
        rows_a = [[s, _num(v, case.decimal)] for s, v in zip(ta_str, aa, strict=True)]
        header_a, units_a = [tname, aname], [t_unit, "mm²" if case.units == "plain" else "mm^2"]
    if case.dups in ("all", "some"):  # exact duplicate rows (a writer flushing a row twice)
        twice = np.ones(len(rows_a), bool) if case.dups == "all" else rng.random(len(rows_a)) < 0.3
        out = []
        for r, two in zip(rows_a, twice, strict=True):
            out.append(r)
            if two:
                out.append(list(r))
        n_dup = int(twice.sum())
        rows_a = out
    elif case.dups == "same_time" and case.area_style == "frames":  # two frames per time stamp
        out = []
        for r in rows_a:
            out.append(r)
            out.append([r[0] + "b", r[1], _num(float(r[2]) * 1.0005, "."), r[3]])
        rows_a = [[str(k), *r[1:]] for k, r in enumerate(out)]
    restart_area_row = None
    if case.fault == "restart_area":  # a second video's areas appended: time starts again at 0
        restart_area_row = len(rows_a)
        rows_a = rows_a + [[r[0], _num(float(r[1].replace(",", ".")) * 1.01, case.decimal)] for r in rows_a]
    a_lines = _write(a_path, case, header_a, units_a, rows_a, case.area_style == "lab", rng)

    needles: list[str] = []
    if case.fault == "restart_forces":
        needles = [f_path.name, f"data row {restart_row + 1}", f"line {f_lines[restart_row]}", "--forces"]
    elif case.fault == "restart_area":
        needles = [a_path.name, f"data row {restart_area_row + 1}", f"line {a_lines[restart_area_row]}", "--area"]
    elif case.fault in ("area_ms", "forces_ms"):
        f_hi = tf[-1] * (1000 if case.fault == "forces_ms" else 1)
        a_hi = ta[-1] * (1000 if case.fault == "area_ms" else 1)
        needles = [f_path.name, a_path.name, f"0 to {f_hi:g} s", f"0 to {a_hi:g} s"]
    elif case.fault == "sign":
        needles = [f_path.name, "--fz-sign -1"]
    elif case.fault == "wrong_option":
        needles = [f_path.name, "--fz-sign"]
    fz_sign = -1.0 if (case.sign == -1 and case.fault != "sign") or case.fault == "wrong_option" else 1.0
    spec = ",".join(f"{k}={v}" for k, v in cols.items())
    return Written(f_path, a_path, spec, fz_sign, truth, needles, n_dup, span)


# ------------------------------------------------------------------------------- the cases
def _grid() -> list[Case]:
    cases = []
    for dlm, dec, tm in itertools.product(DELIMITERS, DECIMALS, TIMES):
        key = f"{dlm!r}{dec}{tm}"
        c = draw(np.random.default_rng(zlib.crc32(key.encode())), delimiter=dlm, decimal=dec, time=tm)
        if c.delimiter == dlm and c.decimal == dec and c.time == tm:  # the combination is possible
            cases.append(c)
    for fault, dlm in itertools.product(FAULTS, DELIMITERS):
        cases.append(draw(np.random.default_rng(zlib.crc32(f"{fault}{dlm!r}".encode())), delimiter=dlm,
                          fault=fault))  # fmt: skip
    return cases


def _held_out(n: int = 30) -> list[Case]:
    out = []
    for s in range(9001, 9001 + n):
        rng = np.random.default_rng(s)
        fault = FAULTS[int(rng.integers(len(FAULTS)))] if rng.random() < 0.25 else "none"
        out.append(draw(rng, fault=fault))
    return out


def _held_out_faults(n: int = 12) -> list[Case]:
    """Random cases that each carry a fault, of seeds not looked at while the reader was written."""
    out = []
    for s in range(9501, 9501 + n):
        rng = np.random.default_rng(s)
        out.append(draw(rng, fault=FAULTS[int(rng.integers(len(FAULTS)))]))
    return out


def _id(c: Case) -> str:
    dl = {",": "comma", ";": "semi", "\t": "tab", " ": "ws"}[c.delimiter]
    return f"{dl}-{'dot' if c.decimal == '.' else 'dcomma'}-{c.time}-{c.fault}-{c.seed % 1000}"


GRID = _grid()
HELD_OUT = _held_out() + _held_out_faults()


def _fingerprint(d: Path) -> dict[str, str]:
    return {p.name: hashlib.sha1(p.read_bytes()).hexdigest() for p in sorted(d.iterdir()) if p.is_file()}


def assert_refused(capsys, w: Written, d: Path) -> None:
    """`contactlab curves` on the written logs: exit 2, one stderr line naming every needle, no
    traceback, the logs byte for byte as they were and no output directory."""
    from contactlab.cli import main

    before = _fingerprint(d)
    args = ["curves", "--forces", w.forces, "--area", w.area, "--out", d / "out", "--quiet"]
    if w.columns:
        args += ["--columns", w.columns]
    if w.fz_sign != 1.0:
        args += ["--fz-sign", "-1"]
    capsys.readouterr()
    code = main([str(a) for a in args])
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert code == 2, err
    assert len(lines) == 1 and "Traceback" not in err, err
    for n in w.needles:
        assert n in err, (n, err)
    assert _fingerprint(d) == before and not (d / "out").exists()


def check_case(case: Case, d: Path, capsys) -> None:
    """Write the case, run it, and check the answer against the truth (or the refusal)."""
    w = write_case(case, d)
    if case.fault != "none":
        assert_refused(capsys, w, d)
        return
    inp = read_inputs(w.forces, w.area, columns=parse_columns(w.columns), fz_sign=w.fz_sign)
    res = curves_of(inp)
    s = res.summary
    assert s["phase_names"] == ["slide", "return"], s["phase_names"]
    tau = s["tau0_MPa"]
    assert tau[0] == pytest.approx(case.tau0, rel=TAU_RTOL), (tau, case)
    assert tau[1] == pytest.approx(-case.tau0, rel=TAU_RTOL), (tau, case)
    t = res.curves["t_s"].to_numpy()
    assert t[-1] - t[0] == pytest.approx(w.span_s, abs=2 * case.dt_f), "the time is not in s from one clock"
    assert np.all(np.diff(t) > 0), "time goes back"
    q = s["input_quality"]
    assert q["area"].get("duplicate_rows", 0) == w.duplicates, q["area"]
    assert q["forces_without_area"] <= 0.05 * len(t), q


@pytest.mark.parametrize("case", GRID, ids=[_id(c) for c in GRID])
def test_grid(case, tmp_path, capsys):
    check_case(case, tmp_path, capsys)


@pytest.mark.parametrize("case", HELD_OUT, ids=[_id(c) for c in HELD_OUT])
def test_held_out(case, tmp_path, capsys):
    check_case(case, tmp_path, capsys)
