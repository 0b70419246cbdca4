"""The documentation's examples, run as a reader pastes them (issue 34).

Every ```bash (or ```sh) and ```python block of README.md and docs/*.md runs, in the order of its
page, in a scratch directory of its own page: a fresh cwd under tmp_path that first gets the
bundled sample from ``contactlab samples --out data_samples`` (what the README tells a wheel user
to do; a clone has the same files there), with this environment's ``contactlab`` first on PATH.

- A shell block runs in ``bash -e -o pipefail``: the first command that fails fails the test.
- A Python block runs as one script in a fresh interpreter (``python -c BLOCK`` in that
  directory), as it runs pasted into ``python``. So every Python block is complete, with its own
  imports; it sees the files that the blocks above it on the page wrote, not their variables.
- Blocks of one page share the directory: each example writes its own ``--out``, since a second
  run into a non-empty one is refused.

A block that is not run says so on its first line, a comment that the page shows and that does
nothing when pasted:

    # not run by the docs test: REASON

REASON says why: the install or the test suite itself, a cluster it needs, or how long it takes
here and what measures that ("about 3 min here, `contactlab bench compare`"). A block that needs
the files of a block that is not run carries the same line. Everything fenced otherwise is not a
command: a configuration file (```toml), an output or a file tree (```text). Every fence names its
language, so that no command hides from this test in a bare ```.

On the 2-core development machine the whole module takes about two minutes with numba's cache
warm (docs/architecture.md, "The documentation's examples").
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
SHELL = {"bash", "sh"}
RUN = SHELL | {"python"}
NOT_RUN = "# not run by the docs test:"
#: a block's limit: far above the longest run block (the README's demo)
BLOCK_TIMEOUT_S = 300
README_MAX_LINES = 250
FENCE = re.compile(r"^(\s*)```(.*)$")


@dataclass
class Block:
    page: Path
    line: int  # of the opening fence, 1-based
    lang: str
    text: str

    @property
    def where(self) -> str:
        return f"{self.page.relative_to(ROOT)}:{self.line}"

    @property
    def not_run_reason(self) -> str | None:
        first = self.text.lstrip("\n").split("\n", 1)[0].strip()
        return first[len(NOT_RUN) :].strip() if first.startswith(NOT_RUN) else None


def blocks(page: Path) -> list[Block]:
    """The fenced blocks of a page, in order (a fence's language: the first word after ```)."""
    out: list[Block] = []
    lines = page.read_text(encoding="utf-8").splitlines()
    i = 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if not m:
            i += 1
            continue
        indent, info = m.group(1), m.group(2).strip()
        start, body = i, []
        i += 1
        while i < len(lines) and not lines[i].strip().startswith("```"):
            body.append(lines[i][len(indent) :] if lines[i].startswith(indent) else lines[i])
            i += 1
        out.append(Block(page, start + 1, info.split()[0].lower() if info else "", "\n".join(body) + "\n"))
        i += 1
    return out


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["PATH"] = os.pathsep.join([str(Path(sys.executable).parent), env.get("PATH", "")])
    env["MPLBACKEND"] = "Agg"
    env.pop("PYTHONPATH", None)  # the installed packages, as a reader has them
    return env


def _run(block: Block, cwd: Path, env: dict[str, str]) -> tuple[subprocess.CompletedProcess, float]:
    if block.lang in SHELL:
        argv = ["bash", "-e", "-o", "pipefail", "-c", block.text]
    else:
        argv = [sys.executable, "-c", block.text]
    t = time.perf_counter()
    try:
        done = subprocess.run(
            argv, cwd=cwd, env=env, capture_output=True, text=True, timeout=BLOCK_TIMEOUT_S, check=False
        )
    except subprocess.TimeoutExpired:
        pytest.fail(
            f"{block.where}: the {block.lang} block ran past {BLOCK_TIMEOUT_S} s; shorten it or mark it "
            f"'{NOT_RUN} about N min here'\n{block.text}"
        )
    return done, time.perf_counter() - t


def _tail(s: str, n: int = 4000) -> str:
    return s if len(s) <= n else "...\n" + s[-n:]


ALL = [b for p in PAGES for b in blocks(p)]
RUNNABLE_PAGES = [p for p in PAGES if any(b.lang in RUN and b.not_run_reason is None for b in blocks(p))]


def test_every_fence_names_its_language() -> None:
    bare = [b.where for b in ALL if not b.lang]
    assert not bare, f"fences without a language (```bash, ```python, ```toml, ```text): {bare}"


def test_a_block_not_run_says_why() -> None:
    for b in ALL:
        if b.not_run_reason is not None:
            assert b.lang in RUN, f"{b.where}: '{NOT_RUN}' on a {b.lang} block, which is never run"
            assert len(b.not_run_reason) > 3, f"{b.where}: say why the block is not run after '{NOT_RUN}'"


def test_the_readme_stays_short() -> None:
    n = len((ROOT / "README.md").read_text(encoding="utf-8").splitlines())
    assert n <= README_MAX_LINES, f"README.md has {n} lines (at most {README_MAX_LINES}): move detail to docs/"


@pytest.mark.parametrize("page", RUNNABLE_PAGES, ids=[str(p.relative_to(ROOT)) for p in RUNNABLE_PAGES])
def test_the_pages_examples_run_as_pasted(page: Path, tmp_path: Path) -> None:
    env = _env()
    cwd = tmp_path / "scratch"
    cwd.mkdir()
    setup = subprocess.run(
        ["contactlab", "samples", "--out", "data_samples", "--quiet"],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert setup.returncode == 0, f"contactlab samples --out data_samples failed:\n{setup.stderr}"
    times = []
    for b in blocks(page):
        if b.lang not in RUN or b.not_run_reason is not None:
            continue
        done, wall = _run(b, cwd, env)
        times.append(f"{b.where} {b.lang} {wall:.1f} s")
        assert done.returncode == 0, (
            f"{b.where}: the {b.lang} block exited {done.returncode}\n--- block\n{b.text}--- stdout\n"
            f"{_tail(done.stdout)}\n--- stderr\n{_tail(done.stderr)}"
        )
    print("\n".join(times))
