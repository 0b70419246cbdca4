"""Shared fixtures: temporary run directories and a CLI runner."""

from __future__ import annotations

import os
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")
# Where the environment turns Python's bytecode cache off (some CI images do), every `contactlab`
# process a test starts would compile the sources again (about 2 s each): the suite caches them.
os.environ.pop("PYTHONDONTWRITEBYTECODE", None)
sys.dont_write_bytecode = False
if os.environ.get("PYTEST_XDIST_WORKER"):
    # tests side by side (pytest -n): a kernel thread per worker, or the workers' thread pools
    # fight over the cores (the lattice's tests ran 2 to 3 times slower)
    os.environ.setdefault("NUMBA_NUM_THREADS", "1")


def pytest_xdist_auto_num_workers(config: pytest.Config) -> int:
    """``-n auto``: one worker more than the cores (at most 9). Several tests wait on processes of
    their own (a signal's delivery, dask's workers, a `contactlab` command starting), which would
    leave a core idle: on two cores, 3 workers ran the suite in 10.2 min against 10.7 with 2."""
    from contactlab.forked import cores

    return min(cores(), 8) + 1


#: test files whose items run long on their own (a page's examples run its commands): started first
LONG_FIRST = ("test_docs_examples.py",)


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """For ``pytest -n`` (``--dist loadgroup``): the tests that share a fixture of their module
    (a physics sequence computed once for all of them) go to one worker together, which computes
    it once (on two workers the slip-wave runs were computed twice); the pages' examples first,
    so the short tests fill the workers at the end."""
    for item in items:
        module = item.nodeid.split("::")[0]
        info = getattr(item, "_fixtureinfo", None)
        defs = info.name2fixturedefs.values() if info is not None else ()
        if any(d.scope == "module" and d.baseid == module for seq in defs for d in seq):
            item.add_marker(pytest.mark.xdist_group(module))
    items.sort(key=lambda item: item.path.name not in LONG_FIRST)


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


#: the ball held away from the lattice (no indentation, no slide): the lattice alone
BALL_AWAY = {"ball.radius": 2.0, "protocol.indentation": 0.0, "protocol.slide_distance": 0.0}
#: no damping, no foundation, no thermostat: the lattice's own elastic dynamics
UNDAMPED = {"lattice.damping": 0.0, "lattice.foundation": 0.0, "lattice.thermostat": "none"}


def adhesion_model(*presets: dict, **overrides):
    """An :class:`adhesion.model.Model` of the default configuration with the ball away
    (BALL_AWAY), then ``presets`` and ``overrides`` (dotted keys) applied in that order.

    A plain function, not a fixture: module-level helpers of the tests (and a subprocess that
    imports them) build models with it too.
    """
    from adhesion.config import schema
    from adhesion.model import build_model

    values = dict(BALL_AWAY)
    for p in presets:
        values.update(p)
    values.update(overrides)
    return build_model(schema().defaults().replace(values))
