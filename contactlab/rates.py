"""The speeds this machine has measured, kept between runs (``rates.json`` in the user's cache
folder, ``$XDG_CACHE_HOME/contactlab`` or ``~/.cache/contactlab``), so that a long run can say
before it starts how long it will take."""

from __future__ import annotations

import json
import os
from pathlib import Path

#: runs expected to take longer than this (s) say so before they start
ANNOUNCE_ABOVE_S = 30.0


def cache_file() -> Path:
    """Where the measured rates are kept."""
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "contactlab" / "rates.json"


def measured(key: str) -> float | None:
    """The last rate measured for ``key`` on this machine (work units per second), or None."""
    try:
        value = json.loads(cache_file().read_text()).get(key)
    except (OSError, ValueError, AttributeError):
        return None
    return float(value) if isinstance(value, int | float) and value > 0 else None


def remember(key: str, rate: float) -> None:
    """Keep ``rate`` for ``key``; a cache folder that cannot be written is no error (the next
    estimate falls back to the built-in rate)."""
    from contactlab.errors import RunFailure
    from contactlab.rundir import write_json  # rundir: 45 ms, only once a run has ended

    path = cache_file()
    try:
        known = json.loads(path.read_text()) if path.is_file() else {}
        if not isinstance(known, dict):
            known = {}
        known[key] = float(rate)
        write_json(path, known)
    except (OSError, ValueError, RunFailure):
        return


def duration(seconds: float) -> str:
    """A wall time as a person reads it: 40 s, 3.5 min, 2.1 h."""
    if seconds < 90:
        return f"{seconds:.0f} s"
    if seconds < 5400:
        return f"{seconds / 60:.1f} min"
    return f"{seconds / 3600:.1f} h"


def estimate_line(what: str, work: float, unit: str, rate: float, measured_here: bool) -> str | None:
    """The line a run prints before it starts when ``work / rate`` exceeds ANNOUNCE_ABOVE_S; else
    None. work: the run's size in ``unit`` (node-steps); rate: ``unit`` per second."""
    seconds = work / rate
    if seconds <= ANNOUNCE_ABOVE_S:
        return None
    source = "measured on this machine" if measured_here else "a typical rate; this machine's is kept after the run"
    return f"{what}: about {duration(seconds)} ({work:.3g} {unit} at {rate:.3g} {unit}/s, {source})"
