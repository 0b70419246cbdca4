"""The wheel is complete: installed on its own, ``contactlab demo --only experiment`` runs from it.

The wheel is built from a copy of the source tree (so the checkout gets no ``build/`` folder) and
installed without dependencies into a fresh virtual environment. The dependencies come from the
environment running the tests through a ``.pth`` file that lists its site-packages: lines of a
``.pth`` file only extend ``sys.path``, the ``.pth`` files found there are not processed, so the
editable install of the checkout (an ``__editable__*.pth`` finder) stays invisible and every
project module must come from the wheel.
"""

from __future__ import annotations

import importlib.util
import json
import os
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
# what a wheel build reads besides the packages (pyproject.toml's readme and metadata)
BUILD_FILES = ("pyproject.toml", "README.md", "LICENSE", "LICENSE.md", "LICENSE.txt")
PROJECT_MODULES = ("contactlab", "analysis", "adhesion", "fem_indent", "data_samples")
SKIP_DIRS = shutil.ignore_patterns("__pycache__", "*.pyc", "*.nbi", "*.nbc", "*.egg-info")


def _copy_source(dest: Path) -> Path:
    """The files a wheel build reads: the top-level files above and every top-level package."""
    dest.mkdir()
    for name in BUILD_FILES:
        if (REPO / name).is_file():
            shutil.copy2(REPO / name, dest / name)
    for pkg in REPO.iterdir():
        if pkg.is_dir() and (pkg / "__init__.py").is_file():
            shutil.copytree(pkg, dest / pkg.name, ignore=SKIP_DIRS)
    return dest


def _run(cmd: list[str], cwd: Path, env: dict[str, str] | None = None) -> subprocess.CompletedProcess:
    res = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, check=False)
    assert res.returncode == 0, f"{' '.join(map(str, cmd))} exited {res.returncode}\n{res.stdout}\n{res.stderr}"
    return res


@pytest.fixture(scope="module")
def wheel_venv(tmp_path_factory) -> Path:
    """A fresh virtual environment with the project installed from its wheel only."""
    if importlib.util.find_spec("build") is None:
        pytest.fail("the wheel test needs `build`, in the test extra: pip install -e '.[test]'")
    tmp = tmp_path_factory.mktemp("wheel")
    src = _copy_source(tmp / "src")
    dist = tmp / "dist"
    _run([sys.executable, "-m", "build", "--wheel", "--outdir", str(dist), str(src)], cwd=tmp)
    (wheel,) = dist.glob("contactlab-*.whl")

    venv = tmp / "venv"
    _run([sys.executable, "-m", "venv", "--without-pip", str(venv)], cwd=tmp)
    python = venv / "bin" / "python"
    venv_site = Path(
        _run([str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"], cwd=tmp).stdout.strip()
    )
    parent_site = dict.fromkeys(sysconfig.get_paths()[key] for key in ("purelib", "platlib"))
    (venv_site / "_test_environment.pth").write_text("".join(f"{p}\n" for p in parent_site))
    _run([sys.executable, "-m", "pip", "--python", str(python), "install", "--quiet", "--no-deps", str(wheel)], cwd=tmp)
    return venv


def _clean_env() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME", "PYTHONSTARTUP")}
    env["MPLBACKEND"] = "Agg"
    return env


def test_project_modules_come_from_the_wheel(wheel_venv: Path, tmp_path: Path):
    code = (
        "import importlib, json; "
        f"print(json.dumps({{m: importlib.import_module(m).__file__ for m in {PROJECT_MODULES!r}}}))"
    )
    res = _run([str(wheel_venv / "bin" / "python"), "-c", code], cwd=tmp_path, env=_clean_env())
    for module, path in json.loads(res.stdout).items():
        assert Path(path).resolve().is_relative_to(wheel_venv.resolve()), f"{module} imported from {path}"


def test_demo_experiment_runs_from_the_wheel(wheel_venv: Path, tmp_path: Path):
    out = tmp_path / "demo"
    cwd = tmp_path / "elsewhere"
    cwd.mkdir()
    cmd = [str(wheel_venv / "bin" / "contactlab"), "demo", "--only", "experiment", "--out", str(out)]
    _run(cmd, cwd=cwd, env=_clean_env())
    assert (out / "report.html").is_file()
    summary = json.loads((out / "experiment" / "curves" / "summary.json").read_text())
    assert summary, "the curves summary is empty"
