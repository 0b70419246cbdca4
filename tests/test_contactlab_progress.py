"""Progress bars, logging and the numba compile-time report."""

from __future__ import annotations

import numba
import numpy as np

from contactlab import progress as prog


def test_bars_off_when_quiet_or_not_a_terminal():
    prog.configure(quiet=True)
    assert not prog.bars_enabled()
    assert prog.progress(range(3)).disable
    prog.configure(quiet=False)
    # pytest captures stderr, so it is not a terminal: still no bar
    assert not prog.bars_enabled()


def test_compile_time_is_measured_then_zero_from_the_cache():
    @numba.njit
    def triple(x):
        return 3.0 * x.sum()

    with prog.numba_compile_time() as first:
        assert triple(np.ones(4)) == 12.0
    assert first.functions >= 1 and first.seconds > 0
    with prog.numba_compile_time() as again:
        triple(np.ones(5))
    assert again.functions == 0 and again.seconds == 0.0


def test_open_bars_say_compiling_while_numba_compiles(monkeypatch):
    import io

    from tqdm.auto import tqdm

    monkeypatch.setattr(prog, "bars_enabled", lambda: True)
    bar = tqdm(total=10, desc="slide", file=io.StringIO())
    shown: list[str] = []
    original = bar.set_description_str

    def record(desc=None, refresh=True):
        shown.append(desc)
        original(desc, refresh)

    monkeypatch.setattr(bar, "set_description_str", record)

    @numba.njit
    def quadruple(x):
        return 4.0 * x.sum()

    with prog.numba_compile_time() as compiled:
        assert quadruple(np.ones(2)) == 8.0
    assert compiled.functions >= 1
    assert shown == [prog.COMPILE_NOTE, "slide"], "relabelled during the compile, restored after"
    with prog.numba_compile_time():
        quadruple(np.ones(3))  # no compile: the bar keeps its label
    assert shown == [prog.COMPILE_NOTE, "slide"]
    bar.close()


def test_first_compiles_of_two_processes_take_turns(tmp_path, monkeypatch):
    """compile_lock: a second process waits while the first holds it (numba's cache index is
    written by one at a time)."""
    import subprocess
    import sys
    import time

    from contactlab.progress import compile_lock

    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    code = "from contactlab.progress import compile_lock\nwith compile_lock():\n    print('in', flush=True)\n"
    with compile_lock():
        other = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
        time.sleep(1.5)
        assert other.poll() is None, "the other process went on while the lock was held"
    out, _ = other.communicate(timeout=60)
    assert out.strip() == "in"
