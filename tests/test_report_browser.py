"""The demo's report is one self-contained file that a real browser shows whole: every figure
embedded and loaded, no console errors. Headless Chromium (the Debian package ``chromium``);
skipped, saying why, where none is installed."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pytest
from matplotlib.figure import Figure

from contactlab.report import StageReport, write_report

BROWSERS = ("chromium", "chromium-browser", "google-chrome")

#: injected into a copy of the report: records in the DOM how many images decoded and any error
CHECK = """<script>
window.__errors = [];
window.addEventListener('error', e => window.__errors.push(String(e.message || e.type)), true);
window.addEventListener('load', () => {
  const imgs = [...document.images];
  document.body.setAttribute('data-images', imgs.length);
  document.body.setAttribute('data-loaded', imgs.filter(i => i.complete && i.naturalWidth > 0).length);
  document.body.setAttribute('data-errors', window.__errors.join('|'));
});
</script>"""


def _browser() -> str | None:
    return next((b for b in map(shutil.which, BROWSERS) if b), None)


def _figure(path: Path, label: str) -> Path:
    fig = Figure(figsize=(3, 2))
    fig.subplots().plot([0, 1, 2], [0, 1, 0], label=label)
    fig.savefig(path)
    return path


@pytest.fixture
def report(tmp_path: Path) -> Path:
    out = tmp_path / "demo"
    (out / "slide").mkdir(parents=True)
    figs = [_figure(out / "slide" / f"fig{i}.png", f"f{i}") for i in range(3)]
    stages = [
        StageReport("slide", "Lattice", figures=figs, numbers={"tau_stationary": 0.13, "stick_slip": False}),
        StageReport("indent", "FE", status="failed", message="RunFailure: contact did not settle <t = 0>"),
    ]
    return write_report(out, stages)


def test_the_report_needs_no_other_file(report: Path, tmp_path: Path):
    text = report.read_text()
    assert text.count("data:image/png;base64,") == 3
    assert not re.search(r"src='(?!data:)", text), "every image must be embedded"
    moved = tmp_path / "elsewhere.html"
    shutil.copy(report, moved)
    shutil.rmtree(report.parent)  # the figures are gone; the copy must not need them
    assert moved.read_text() == text
    assert "slide/fig0.png" in text, "each figure keeps its path as a caption"
    assert "&lt;t = 0&gt;" in text, "messages are escaped"


def test_a_real_browser_loads_every_image_without_errors(report: Path, tmp_path: Path):
    browser = _browser()
    if browser is None:
        pytest.skip("no headless browser: install the Debian package chromium to run this check")
    page = tmp_path / "checked.html"
    page.write_text(report.read_text().replace("<head>", "<head>" + CHECK, 1))
    common = [browser, "--headless", "--no-sandbox", "--disable-gpu", "--allow-file-access-from-files"]
    dom = subprocess.run(
        [*common, "--virtual-time-budget=5000", "--dump-dom", page.as_uri()],
        capture_output=True, text=True, timeout=120, check=False,
    )  # fmt: skip
    assert dom.returncode == 0, dom.stderr[-2000:]
    body = re.search(r"<body[^>]*>", dom.stdout)
    assert body, dom.stdout[:500]
    attrs = dict(re.findall(r'data-(\w+)="([^"]*)"', body.group(0)))
    assert attrs.get("images") == "3" and attrs.get("loaded") == "3", attrs
    assert attrs.get("errors") == "", attrs
    assert "Uncaught" not in dom.stderr
    shot = tmp_path / "report.png"
    subprocess.run(
        [*common, "--window-size=1200,1600", f"--screenshot={shot}", report.as_uri()],
        capture_output=True, timeout=120, check=False,
    )  # fmt: skip
    assert shot.is_file() and shot.stat().st_size > 10_000, "the screenshot shows the page"


def test_a_stage_section_names_its_numbers_and_captions_its_figures(tmp_path: Path):
    """A stage that describes itself: its physics tables come first with the units in their
    headers, each figure has a numbered caption saying what it shows (its path small after it),
    and the performance counters are apart, after the figures, with the stage's own times."""
    from contactlab.commands import ReportSection, ReportTable

    out = tmp_path / "demo"
    (out / "slide").mkdir(parents=True)
    fig = _figure(out / "slide" / "timeseries.png", "F_x")
    sec = ReportSection(
        [ReportTable("friction", ["quantity", "slide"], [["kinetic friction (N)", "0.34"]]),
         ReportTable("the run", ["counter", "value"], [["steps", "11060"]], kind="performance")],
        {"timeseries.png": "F_x against time, the phases shaded"},
        ["Why mu is large: F_N is small."],
    )  # fmt: skip
    text = write_report(out, [StageReport("slide", "Lattice", figures=[fig], section=sec, seconds=2.5)]).read_text()
    assert "<th>kinetic friction (N)</th><td>0.34</td>" in text
    assert "<b>Fig. 1.</b> F_x against time, the phases shaded <span class='path'>(slide/timeseries.png)</span>" in text
    assert "Why mu is large" in text
    i_phys, i_fig, i_perf = text.index("friction</caption>"), text.index("<figure>"), text.index("the run</caption>")
    assert i_phys < i_fig < i_perf, "physics, then the figures, then the counters"
    assert "wall time of the stage (s)</th><td>2.5" in text
    assert "class='perf'" in text
