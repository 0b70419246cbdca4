"""Reading a table as lab software writes it: its format sniffed, not assumed.

:func:`read_table` takes a log in steps: the text (UTF-8, a BOM, UTF-16, cp1252; a binary file
refused), the delimiter (, ; tab | or whitespace) and the decimal mark (. or ,) that read the most
numbers, the first rows of data, the header above them (a preamble above it read past) and a
units row between, footer lines after the data, then the rows (a delimiter at their end cut;
blank and ``#`` lines among them skipped). What the columns mean (time, force, area, their units
onto s, N and mm^2) is :mod:`analysis.logs`' job.
"""

from __future__ import annotations

import csv
import io
import re
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from contactlab.errors import InputError

__all__ = ["MISSING", "read_table", "unit_token"]

_DELIMITERS = {"\t": "tab", ";": "';'", ",": "','", "|": "'|'", " ": "whitespace"}
_NUMBER = {
    ".": re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?"),
    ",": re.compile(r"[+-]?(?:\d+,?\d*|,\d+)(?:[eE][+-]?\d+)?"),
}
MISSING = frozenset({"", "-", "nan", "na", "n/a", "null", "none", "-nan", "#n/a", "inf", "-inf", "+inf", "infinity"})
_CLOCK = r"\d{1,2}:\d{2}(?::\d{2}(?:[.,]\d*)?)?(?:\s*[AaPp][Mm])?(?:Z|[+-]\d{2}:?\d{2})?"
_TIMEISH = re.compile(rf"\d{{1,4}}[-./]\d{{1,2}}[-./]\d{{1,4}}(?:[ T]{_CLOCK})?|{_CLOCK}")  # a date, a time or both
_SAMPLE = 400  # lines looked at to find the delimiter and the decimal mark (the head and spread over the file)


# ------------------------------------------------------------------------------------ fields
def _split(line: str, d: str) -> list[str]:
    """The fields of one line (stripped); d = " " splits at runs of whitespace."""
    if d == " ":
        return line.split()
    if '"' in line:
        return [f.strip() for f in next(csv.reader([line], delimiter=d))]
    return [f.strip() for f in line.split(d)]


def _join(fields: list[str], d: str) -> str:
    buf = io.StringIO()
    csv.writer(buf, delimiter=d, lineterminator="").writerow(fields)
    return buf.getvalue()


def _trim(fields: list[str]) -> list[str]:
    """Without one empty last field (a delimiter at the end of the line)."""
    return fields[:-1] if len(fields) > 1 and fields[-1] == "" else fields


def _kinds(fields: list[str], dec: str) -> tuple[int, int]:
    """(numbers or times, text) among the fields; missing-value markers count as neither."""
    ok = text = 0
    num = _NUMBER[dec]
    for f in fields:
        if f.lower() in MISSING:
            continue
        if num.fullmatch(f) or _TIMEISH.fullmatch(f):
            ok += 1
        else:
            text += 1
    return ok, text


_UNIT_ATOM = r"(?:[kmcuµμnMG]?(?:N|Pa|m|g|s|V|A|Hz|px|bar|W|J)|min|h|hr|deg|°C?|rad|%|K)(?:\^?-?[0-9]|[²³])?"
_UNIT = re.compile(rf"{_UNIT_ATOM}(?:\s*[/*·.]\s*{_UNIT_ATOM})*")
_UNIT_WORDS = frozenset({"sec", "secs", "second", "seconds", "sek", "newton", "newtons", "1", "-", "%", "a.u.", "au",
                         "counts", "bool", "date", "time", "#", "px"})  # fmt: skip
_CLOCK_FORMAT = re.compile(r"[dmyhsfDMYHSF]+(?:[-./: T,][dmyhsfDMYHSF]+)*(?:\s*[aApP][mM])?(?:\s*[zZ]|\s*[+-]?hh:?mm)?")


def unit_token(token: str) -> str:
    """A units cell without its brackets: ``[ms]`` -> ``ms``."""
    return token.strip().strip("[](){}").strip()


def _unit_like(token: str) -> bool:
    u = unit_token(token)
    return not u or u.lower() in _UNIT_WORDS or bool(_UNIT.fullmatch(u)) or bool(_CLOCK_FORMAT.fullmatch(u))


def _units_row(fields: list[str]) -> bool:
    """A row of units under the header: every cell a unit (s, ms, N, mm^2, [mm²], (kN), hh:mm:ss, -)."""
    return any(f.strip() for f in fields) and all(_unit_like(f) for f in fields)


def _data_like(fields: list[str], dec: str) -> bool:
    ok, text = _kinds(fields, dec)
    return len(fields) >= 2 and ok >= 1 and ok >= text and not (text and _units_row(fields))


# ------------------------------------------------------------------------- delimiter, decimal
def _everywhere(lines: list[str], d: str) -> bool:
    """d is in 80 % of the lines, as often in each: a tab, ';' or '|' that does is the delimiter
    (a decimal comma or the space inside a date and time does not make it a ',' or whitespace)."""
    counts = [ln.count(d) for ln in lines]
    if not counts:
        return False
    top = max(set(counts), key=counts.count)
    return top > 0 and counts.count(top) >= 0.8 * len(counts)


def _sample(lines: list[str]) -> list[str]:
    """The lines to sniff: all of a short file, else the head (preamble, header) and lines spread
    over the rest; without blank and ``#`` lines."""
    if len(lines) > 2 * _SAMPLE:
        half = _SAMPLE // 2
        step = (len(lines) - half) / half
        lines = lines[:half] + [lines[int(half + k * step)] for k in range(half)]
    return [ln for ln in lines if ln.strip() and not ln.lstrip().startswith("#")]


def _score(body: list[str], d: str, dec: str) -> tuple[tuple[int, int], int] | None:
    """((numbers minus text cells, rows), fields per row) of the rows that look like data read
    with d and dec and have the commonest field count; None if no row looks like data."""
    counts: dict[int, int] = {}
    gains: dict[int, int] = {}
    for ln in body:
        f = _trim(_split(ln, d))
        if not _data_like(f, dec):
            continue
        ok, text = _kinds(f, dec)
        counts[len(f)] = counts.get(len(f), 0) + 1
        gains[len(f)] = gains.get(len(f), 0) + ok - text
    if not counts:
        return None
    m = max(counts, key=lambda k: (counts[k], k))
    return (gains[m], counts[m]), m


def _sniff(lines: list[str]) -> tuple[str, str, int]:
    """(delimiter, decimal mark, fields per data row) that read the most numbers: every candidate
    pair scores the numbers minus the text cells of the rows that look like data and have the
    commonest field count (a delimiter at the end of a row not counted). ("", ".", 0) if none."""
    body = _sample(lines)
    best: tuple = ((-1, 0), "", ".", 0)
    strong = [d for d in ("\t", ";", "|") if _everywhere(body, d)]
    quoted = any('"' in ln for ln in body)
    for d in strong[:1] or _DELIMITERS:
        for dec in (".", ","):
            if d == dec and not quoted:  # "0,5","1,2": a decimal comma needs quotes in a comma-separated file
                continue
            scored = _score(body, d, dec)
            if scored is not None and scored[0] > best[0]:
                best = (scored[0], d, dec, scored[1])
    return best[1], best[2], best[3]


# ----------------------------------------------------------------------------------- the file
def _decode(p: Path, what: str) -> str:
    raw = p.read_bytes()
    if raw[:2] in (b"\xff\xfe", b"\xfe\xff"):  # "Unicode text" of Windows programs
        try:
            return raw.decode("utf-16")
        except UnicodeDecodeError:
            pass
    if b"\x00" in raw[:4096]:
        raise InputError(f"{what} {p}: a binary file, not a text log (a spreadsheet? export it as CSV)")
    for enc in ("utf-8-sig", "cp1252"):
        try:
            return raw.decode(enc)
        except UnicodeDecodeError:
            continue
    return raw.decode("latin-1")


def _text_lines(p: Path, what: str) -> list[str]:
    """The file's lines, decoded; a missing or empty file refused."""
    if not p.is_file():
        raise InputError(f"{what} {p}: no such file")
    lines = _decode(p, what).splitlines()
    if not any(ln.strip() for ln in lines):
        raise InputError(f"{what} {p}: an empty file")
    return lines


@dataclass(slots=True)
class _Grid:
    """A file's lines and the format sniffed from them: delimiter d, decimal mark dec and m, the
    fields of a data row (a delimiter at its end not counted)."""

    lines: list[str]
    d: str
    dec: str
    m: int

    @property
    def found(self) -> str:
        """The format as messages name it."""
        return f"delimiter {_DELIMITERS[self.d]}, decimal {self.dec!r}"

    def skip(self, i: int) -> bool:
        """Line i is blank or a comment."""
        ln = self.lines[i].lstrip()
        return not ln or ln[0] == "#"

    def fields(self, i: int) -> list[str]:
        return _split(self.lines[i], self.d)

    def is_data(self, i: int) -> bool:
        f = _trim(self.fields(i))
        return len(f) in (self.m, self.m - 1) and _data_like(f, self.dec)

    def names(self, i: int) -> list[str]:
        """Line i read as a header: its fields without empty ones at the end."""
        text = self.lines[i].strip()
        f = _split(text, self.d)
        while len(f) > 1 and f[-1] == "":
            f.pop()
        if self.d == " " and len(f) > self.m:  # names with single spaces in a whitespace-aligned table
            wide = [x.strip() for x in re.split(r"\s{2,}|\t", text)]
            f = wide if len(wide) in (self.m, self.m + 1) else f
        return f


def _sniffed(lines: list[str], where: str) -> _Grid:
    """The lines with their delimiter, decimal mark and row width; refused if no rows of numbers."""
    d, dec, m = _sniff(lines)
    if not d:
        first = next(ln for ln in lines if ln.strip())
        raise InputError(
            f"{where}: no rows of numbers found (delimiters tried: {', '.join(_DELIMITERS.values())}; "
            f"decimal marks . and ,; first line {first.strip()[:60]!r})"
        )
    return _Grid(lines, d, dec, m)


# ---------------------------------------------------------------- where the data and header are
def _first_data(g: _Grid) -> int:
    """The index of the line where the data starts: the first of four lines of data in a row
    (blank and comment lines between them aside)."""
    first = None
    run: list[int] = []
    for i in range(len(g.lines)):
        if g.skip(i):
            continue
        if not g.is_data(i):
            run = []
            continue
        first = i if first is None else first
        run.append(i)
        if len(run) == 4:
            break
    return run[0] if run else first  # fewer than four in a row: the last such run, or the first line of data


def _header_candidates(g: _Grid, i0: int) -> list[int]:
    """The lines that may be the header or a units row: up to three just above the data (i0),
    about as wide as its rows; else a ``#`` line just above it (``# t_s, Fx_N, ...``: the ``#``
    is taken off it in g.lines). [] if none."""
    m = g.m
    cands: list[int] = []
    for i in range(i0 - 1, -1, -1):
        if g.skip(i):
            continue
        if len(g.names(i)) not in (m - 1, m, m + 1):
            break
        cands.append(i)
        if len(cands) == 3:
            break
    if not cands:  # a commented header: "# t_s, Fx_N, ..."
        above = next((i for i in range(i0 - 1, -1, -1) if g.lines[i].strip()), None)
        if above is not None and g.skip(above):
            g.lines[above] = g.lines[above].lstrip().lstrip("#").strip()
            if len(g.names(above)) in (m, m + 1) and not g.is_data(above):
                cands = [above]
    return cands


def _pick_header(g: _Grid, cands: list[int], wanted: set[str] | None) -> tuple[int, int | None]:
    """(header line, units line or None) among the candidates: the one that names the most
    columns in ``wanted``, else the nearest one that is not a row of units."""
    low = {w.lower() for w in wanted or ()}
    score = {i: sum(f.lower() in low for f in g.names(i)) for i in cands}
    header = cands[1] if len(cands) > 1 and _units_row(g.fields(cands[0])) else cands[0]
    if max(score.values()) > score[header]:
        header = max(cands, key=lambda i: (score[i], -i))
    units_line = next((i for i in cands if i > header and _units_row(g.fields(i))), None)
    return header, units_line


def _footer(g: _Grid, i0: int, h: int) -> tuple[int, int]:
    """(end of the data, footer lines): the footer is the lines after the data that are not data
    and have another width than the rows and the header (h fields), e.g. "End of data"."""
    end, footer = len(g.lines), 0
    widths = (g.m, g.m - 1, h)
    while end > i0 and (g.skip(end - 1) or (not g.is_data(end - 1) and len(_trim(g.fields(end - 1))) not in widths)):
        footer += not g.skip(end - 1)
        end -= 1
    return end, footer


# ----------------------------------------------------------------------------------- the rows
def _fast_rows(rows: list[str], d: str, h: int, head: str) -> tuple[str, int] | None:
    """The rows as one text when every one is plain (no blank or comment line, not the header
    again, at most h fields or h + 1 with a delimiter at its end, which goes): (text, rows cut);
    None when one is not, for the line by line reading to say which."""
    block = "\n".join(rows)
    if "\n\n" in block or "#" in block or f"\n{head}" in block or re.search(r"\n[ \t]+\n", block):
        return None
    b = np.frombuffer(block.encode("utf-8", "surrogatepass"), np.uint8)
    line_of = np.searchsorted(np.flatnonzero(b == 10), np.flatnonzero(b == ord(d)))
    counts = np.bincount(line_of, minlength=len(rows)) + 1
    wide = int((counts > h).sum())
    if not wide:
        return block, 0
    if counts.max() > h + 1:
        return None
    ends = re.compile(rf"{re.escape(d)}[ \t]*$", re.M)
    if len(ends.findall(block)) < wide:  # a row wider than the header with something in its last field
        return None
    return ends.sub("", block), wide


def _rows_one_by_one(
    g: _Grid, i0: int, end: int, header: int, h: int, quoted: bool, where: str
) -> tuple[list[str], list[int], int, int]:
    """Lines i0 to end as rows of at most h fields -> (rows, their line indices, rows cut, comment
    lines skipped); the header repeated or a row wider than it with something in the extra fields
    refused, naming the line."""
    d, head = g.d, g.lines[header].strip()
    rows: list[str] = []
    body: list[int] = []
    cut = comments = 0
    for i in range(i0, end):
        ln = g.lines[i].strip()
        if not ln or ln[0] == "#":
            comments += bool(ln)
            continue
        body.append(i)
        if ln == head:
            raise InputError(
                f"{where}: line {i + 1} repeats the header (line {header + 1}): two logs appended? "
                "split the file there and give each part as its own --forces/--area pair"
            )
        n = len(ln.split()) if d == " " else (ln.count(d) + 1 if not quoted else len(_split(ln, d)))
        if n > h:
            f = _split(ln, d)
            if any(f[h:]):
                raise InputError(
                    f"{where}: line {i + 1} has {len(f)} fields where the header (line {header + 1}) "
                    f"names {h} ({g.found})"
                )
            ln = _join(f[:h], d) if quoted else d.join(ln.split(d)[:h])
            cut += 1
        rows.append(ln)
    return rows, body, cut, comments


def _data_rows(g: _Grid, i0: int, end: int, header: int, h: int, where: str) -> tuple[list[str], list[int], int, int]:
    """(rows as text, their line indices, rows cut to h fields, comment lines): in one block when
    every row is plain (:func:`_fast_rows`), else line by line (:func:`_rows_one_by_one`)."""
    quoted = any('"' in ln for ln in g.lines[i0 : i0 + 50])
    fast = None if quoted or g.d == " " else _fast_rows(g.lines[i0:end], g.d, h, g.lines[header].strip())
    if fast is None:
        return _rows_one_by_one(g, i0, end, header, h, quoted, where)
    text, cut = fast
    return [text], list(range(i0, end)), cut, 0


def _column_names(names: list[str]) -> list[str]:
    """The header's names as pandas' columns: an empty one ``Unnamed: k``, a repeated one ``x.1``."""
    seen: dict[str, int] = {}
    cols = []
    for k, nm in enumerate(names):
        nm = nm or f"Unnamed: {k}"
        seen[nm] = seen.get(nm, -1) + 1
        cols.append(f"{nm}.{seen[nm]}" if seen[nm] else nm)
    return cols


def _frame(rows: list[str], body: list[int], cols: list[str], g: _Grid, where: str) -> pd.DataFrame:
    """The rows read by pandas, an empty unnamed column dropped; pandas' refusal names the file's
    line (body: the line index of each row); a table without rows refused."""
    text, sep = io.StringIO("\n".join(rows)), r"\s+" if g.d == " " else g.d
    options = {"header": None, "index_col": False, "skipinitialspace": True, "skip_blank_lines": False}
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            df = pd.read_csv(text, sep=sep, decimal=g.dec, names=cols, **options)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, ValueError) as exc:
        msg = " ".join(str(exc).split())
        hit = re.search(r"line (\d+)", msg)
        if hit and 0 < int(hit.group(1)) <= len(body):
            msg = msg.replace(hit.group(0), f"line {body[int(hit.group(1)) - 1] + 1}")
        raise InputError(f"{where}: not a readable table ({g.found}): {msg}") from exc
    df.columns = [str(c).strip() for c in df.columns]
    for c in list(df.columns):
        if c.startswith("Unnamed: ") and df[c].isna().all():
            df = df.drop(columns=c)
    if df.empty:
        raise InputError(f"{where}: a header ({', '.join(map(str, df.columns))}) but no rows")
    return df


def _format_facts(
    g: _Grid, header: int, units_line: int | None, cut: int, n_rows: int, footer: int, comments: int
) -> dict:
    """What differs from a plain CSV (lines 1-based): delimiter, decimal, header_line, units_line,
    trailing_delimiter (on most rows), footer_lines, comment_lines."""
    fmt: dict = {}
    if g.d != ",":
        fmt["delimiter"] = _DELIMITERS[g.d]
    if g.dec != ".":
        fmt["decimal"] = g.dec
    if header > 0:
        fmt["header_line"] = header + 1
    if units_line is not None:
        fmt["units_line"] = units_line + 1
    if cut > n_rows // 2:
        fmt["trailing_delimiter"] = True
    if footer:
        fmt["footer_lines"] = footer
    if comments:
        fmt["comment_lines"] = comments
    return fmt


def read_table(
    path: str | Path, what: str, wanted: set[str] | None = None, example: str = "t_s,Fx_N,Fy_N,Fz_N"
) -> tuple[pd.DataFrame, np.ndarray, dict]:
    """A log as lab software writes it -> (table, the file's line number of each row, its format).

    Sniffed, not assumed: the delimiter (, ; tab | or whitespace) and the decimal mark (. or ,)
    that read the most numbers; any preamble (``#`` lines or free text) above the header; the
    header (of the lines just above the first rows of data, the one that names the most columns
    in ``wanted``, else the nearest one that is not a row of units, or a ``#`` line); a units row
    under it; a delimiter at the end of the data rows or of the header only; footer lines after
    the data; blank and ``#`` lines among the rows (``example``: a header the refusal of a file
    without one suggests). The format: ``format`` (what differs from a
    plain CSV: delimiter, decimal, header_line, units_line, trailing_delimiter, footer_lines,
    comment_lines), ``units`` (column -> the units row's cell), ``decimal``. Refused (InputError,
    one line naming the file, the line and the delimiter and decimal found): no rows of numbers,
    no header, a header and rows of different widths, a row with more fields than the header, the
    header repeated below it (two logs appended).
    """
    p = Path(path)
    where = f"{what} {p}"
    g = _sniffed(_text_lines(p, what), where)
    i0 = _first_data(g)
    cands = _header_candidates(g, i0)
    if not cands:
        raise InputError(
            f"{where}: no header line (the column names) above the first row of data (line {i0 + 1}; {g.found})"
            f"; add one, e.g. {example}"
        )
    header, units_line = _pick_header(g, cands, wanted)
    names = g.names(header)
    h = len(names)
    end, footer = _footer(g, i0, h)
    if g.m > h:
        raise InputError(
            f"{where}: the header (line {header + 1}) names {h} columns but the rows have {g.m} fields ({g.found})"
            "; name every column in the header"
        )
    rows, body, cut, comments = _data_rows(g, i0, end, header, h, where)
    cols = _column_names(names)
    df = _frame(rows, body, cols, g, where)
    units = {}
    if units_line is not None:
        units = {c: t for c, t in zip(cols, g.fields(units_line), strict=False) if unit_token(t)}
    fmt = _format_facts(g, header, units_line, cut, len(rows), footer, comments)
    return df, np.asarray(body, dtype=np.int64) + 1, {"format": fmt, "units": units, "decimal": g.dec}
