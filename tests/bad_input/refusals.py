"""Helpers of the bad-input suite: run the command in-process, check a refusal, fingerprint a directory."""

from __future__ import annotations

import hashlib
from pathlib import Path

from contactlab.cli import main


def run(capsys, *args: object) -> tuple[int, str]:
    """``contactlab ARGS`` in this process; returns (exit code, stderr)."""
    capsys.readouterr()
    code = main([str(a) for a in args])
    return code, capsys.readouterr().err


def assert_refused(code: int, err: str, *needles: str) -> None:
    """Exit 2, one line on stderr naming every needle, no traceback."""
    lines = err.strip().splitlines()
    assert code == 2, err
    assert len(lines) == 1, err
    assert "Traceback" not in err
    for n in needles:
        assert n in err, (n, err)


def fingerprint(path: Path) -> dict[str, str]:
    """Every file under path (relative name -> sha1 of its bytes); {} when path does not exist."""
    if not path.exists():
        return {}
    return {
        str(p.relative_to(path)): hashlib.sha1(p.read_bytes()).hexdigest()
        for p in sorted(path.rglob("*"))
        if p.is_file()
    }


def fake_run_dir(path: Path, command: str) -> dict[str, str]:
    """A finished-looking run directory (run.json and one result), so that a refused rerun with
    --force can be checked to leave it as it was; returns its fingerprint."""
    path.mkdir(parents=True, exist_ok=True)
    (path / "run.json").write_text(
        f'{{"command": "{command}", "status": "ok", "exit_code": 0, "owned_files": ["result.csv", "run.json"]}}\n'
    )
    (path / "result.csv").write_text("a,b\n1,2\n")
    return fingerprint(path)
