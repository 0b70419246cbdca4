"""The HTML report of ``contactlab demo``: one section per stage, its status, numbers and figures."""

from __future__ import annotations

import base64
import html
import json
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from contactlab.commands import ReportSection, ReportTable
from contactlab.rundir import write_text


@dataclass
class StageReport:
    """What one demo stage produced.

    status: ``ok``, ``failed`` or ``skipped``; figures: PNG paths; numbers: headline figures
    (name -> value), shown in a table where the stage has no ``section``; message: why it failed
    or was skipped; compile_s: the seconds numba compiled in the stage's process; section: the
    stage's tables (physics, then performance), figure captions and notes
    (:class:`contactlab.commands.ReportSection`).
    """

    name: str
    title: str
    status: str = "ok"
    seconds: float = 0.0
    message: str = ""
    figures: list[Path] = field(default_factory=list)
    numbers: dict[str, Any] = field(default_factory=dict)
    compile_s: float = 0.0  # numba compiling in the stage's own process (s)
    section: ReportSection | None = None  # the stage's own tables, captions and notes


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    if isinstance(v, list | tuple):
        return ", ".join(_fmt(x) for x in v)
    if isinstance(v, dict):
        return json.dumps(v, default=str)
    return str(v)


#: image types a report embeds, by file suffix
MIME = {".png": "image/png", ".jpg": "image/jpeg", ".jpeg": "image/jpeg", ".svg": "image/svg+xml"}


def embedded_image(path: Path) -> str | None:
    """The image as a ``data:`` URI, so the report is one self-contained file; None if unreadable."""
    try:
        data = path.read_bytes()
    except OSError:
        return None
    mime = MIME.get(path.suffix.lower(), "application/octet-stream")
    return f"data:{mime};base64,{base64.b64encode(data).decode('ascii')}"


def _table(t: ReportTable) -> list[str]:
    cls = "perf" if t.kind == "performance" else "phys"
    out = [f"<table class='{cls}'><caption>{html.escape(t.title)}</caption><tr>"]
    out += [f"<th>{html.escape(c)}</th>" for c in t.columns]
    out.append("</tr>")
    for row in t.rows:
        cells = [f"<th>{html.escape(str(row[0]))}</th>"] + [f"<td>{html.escape(str(c))}</td>" for c in row[1:]]
        out.append("<tr>" + "".join(cells) + "</tr>")
    out.append("</table>")
    if t.note:
        out.append(f"<p class='note'>{html.escape(t.note)}</p>")
    return out


def _performance(s: StageReport) -> ReportTable:
    """The stage's own counters: wall and compile time."""
    return ReportTable(
        "performance of the stage",
        ["counter", "value"],
        [["wall time of the stage (s)", f"{s.seconds:.1f}"], ["numba compiling in it (s)", f"{s.compile_s:.1f}"]],
        kind="performance",
    )


def write_report(out_dir: Path, stages: Sequence[StageReport], title: str = "contactlab demo") -> Path:
    """Write ``out_dir/report.html``: every stage's status, its tables (physics first, then the
    performance counters apart), notes and figures, the figures embedded (one file to mail or
    archive), each with a numbered caption saying what it shows (its path under ``out_dir`` after
    it, small). A stage without a section shows its headline numbers. The page is as wide as a
    figure (up to 1900 px), so that a figure shows at its saved size, where its text is >= 8 pt,
    on a screen wide enough."""
    parts = [
        "<!doctype html><html><head><meta charset='utf-8'>",
        f"<title>{html.escape(title)}</title>",
        "<style>body{font-family:sans-serif;max-width:1900px;margin:auto;padding:1em}"
        "img{max-width:100%;border:1px solid #ccc;margin:.5em 0}"
        "table{border-collapse:collapse;margin:.6em 0}td,th{border:1px solid #ccc;padding:.2em .6em;text-align:left}"
        "caption{text-align:left;font-weight:bold;padding:.2em 0}table.perf{color:#555;font-size:90%}"
        "figcaption{max-width:70em}.path{color:#888;font-size:85%}.note{max-width:70em}"
        ".failed{color:#b00}.skipped{color:#888}.ok{color:#070}</style></head><body>",
        f"<h1>{html.escape(title)}</h1>",
        "<table><tr><th>stage</th><th>status</th><th>wall time (s)</th><th>note</th></tr>",
    ]
    for s in stages:
        parts.append(
            f"<tr><td><a href='#{s.name}'>{html.escape(s.title)}</a></td><td class='{s.status}'>{s.status}</td>"
            f"<td>{s.seconds:.1f}</td><td>{html.escape(s.message)}</td></tr>"
        )
    parts.append("</table>")
    n_fig = 0
    for s in stages:
        parts.append(f"<h2 id='{s.name}'>{html.escape(s.title)} <small class='{s.status}'>({s.status})</small></h2>")
        if s.message:
            parts.append(f"<p>{html.escape(s.message)}</p>")
        sec = s.section
        if sec is not None:
            for t in [t for t in sec.tables if t.kind != "performance"]:
                parts += _table(t)
            parts += [f"<p class='note'>{html.escape(n)}</p>" for n in sec.notes]
        elif s.numbers:
            parts.append("<table><tr><th>quantity (unit in its name)</th><th>value</th></tr>")
            for k, v in s.numbers.items():
                parts.append(f"<tr><th>{html.escape(str(k))}</th><td>{html.escape(_fmt(v))}</td></tr>")
            parts.append("</table>")
        for fig in s.figures:
            rel = html.escape(os.path.relpath(fig, out_dir))
            uri = embedded_image(Path(fig))
            if uri is None:
                parts.append(f"<p class='failed'>figure {rel} could not be read</p>")
                continue
            n_fig += 1
            what = (sec.captions.get(Path(fig).name) if sec is not None else None) or Path(fig).stem.replace("_", " ")
            parts.append(
                f"<figure><img src='{uri}' alt='{html.escape(what)}'><figcaption><b>Fig. {n_fig}.</b> "
                f"{html.escape(what)} <span class='path'>({rel})</span></figcaption></figure>"
            )
        if s.status != "skipped":  # the counters apart, after the physics and the figures
            perf = [t for t in sec.tables if t.kind == "performance"] if sec is not None else []
            own = _performance(s)
            if perf:
                perf[-1] = ReportTable(perf[-1].title, perf[-1].columns, [*perf[-1].rows, *own.rows],
                                       kind="performance", note=perf[-1].note)  # fmt: skip
            for t in perf or [own]:
                parts += _table(t)
    parts.append("</body></html>")
    return write_text(out_dir / "report.html", "\n".join(parts))
