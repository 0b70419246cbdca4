"""contactlab.numba_cache: processes that compile variants of one cached closure at the same time
each load their own variant afterwards (without the lock, 5 of 6 such races of 8 processes left a
variant's name on another's code)."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import time

from contactlab import numba_cache

VARIANTS = 8

MODULE = """
import numba as nb

def make(v):
    @nb.njit(cache=True)
    def f(x):
        return x + v
    return f
"""

COMPILE = """
import sys, time
from contactlab import numba_cache
numba_cache.install()
import closures
start = float(sys.argv[2])
while time.time() < start:
    pass
closures.make(int(sys.argv[1]))(1.0)
"""

CHECK = """
import closures
print([v for v in range({n}) if closures.make(v)(1.0) != 1.0 + v])
"""


def test_install_is_idempotent():
    assert numba_cache.install() and numba_cache.install()


def test_variants_compiled_side_by_side_load_as_themselves(tmp_path):
    (tmp_path / "closures.py").write_text(MODULE)
    env = {**os.environ, "PYTHONPATH": f"{tmp_path}{os.pathsep}{os.environ.get('PYTHONPATH', '')}"}
    for trial in range(2):
        env["NUMBA_CACHE_DIR"] = str(tmp_path / f"cache{trial}")
        start = time.time() + 3.0  # every process past its imports, then all compile at once
        procs = [
            subprocess.Popen([sys.executable, "-c", COMPILE, str(v), str(start)], env=env, cwd=tmp_path)
            for v in range(VARIANTS)
        ]
        assert all(p.wait(timeout=120) == 0 for p in procs)
        check = textwrap.dedent(CHECK).format(n=VARIANTS)
        out = subprocess.run([sys.executable, "-c", check], env=env, cwd=tmp_path, capture_output=True, text=True)
        assert out.returncode == 0, out.stderr
        assert out.stdout.strip() == "[]", f"trial {trial}: variants loaded as another's code: {out.stdout}"


NAME = """
from contactlab import numba_cache
numba_cache.install()
import closures
f = closures.make(1)
f(1.0)
print(next(iter(f.overloads.values())).fndesc.mangled_name)
"""


def test_two_processes_name_the_same_closure_apart(tmp_path):
    """numba issue #10486: with its counter, two processes that import alike give a closure the same
    symbol, and a process loading both processes' variants links one body for both."""
    (tmp_path / "closures.py").write_text(MODULE)
    env = {**os.environ, "PYTHONPATH": f"{tmp_path}{os.pathsep}{os.environ.get('PYTHONPATH', '')}"}
    names = []
    for i in range(2):
        env["NUMBA_CACHE_DIR"] = str(tmp_path / f"own{i}")  # each compiles it itself
        out = subprocess.run([sys.executable, "-c", NAME], env=env, cwd=tmp_path, capture_output=True, text=True)
        assert out.returncode == 0, out.stderr
        names.append(out.stdout.strip())
    assert names[0] != names[1], names
