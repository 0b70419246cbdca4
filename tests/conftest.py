"""Shared fixtures: temporary run directories and a CLI runner."""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")


@pytest.fixture
def run_dir(tmp_path: Path) -> Path:
    """A fresh, empty directory for a run's outputs."""
    out = tmp_path / "run"
    out.mkdir()
    return out


@pytest.fixture
def cli() -> Callable[..., subprocess.CompletedProcess]:
    """Run ``python -m analysis ARGS`` (the ``contactlab`` command) in a subprocess."""

    def _run(*args: str, cwd: Path | None = None, timeout: float = 600) -> subprocess.CompletedProcess:
        return subprocess.run(
            [sys.executable, "-m", "analysis", *map(str, args)],
            capture_output=True,
            text=True,
            cwd=cwd,
            timeout=timeout,
            check=False,
        )

    return _run
