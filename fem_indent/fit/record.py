"""The indentation record a fit reads, and the depth history the FE follows.

A record is force samples (time t in s, F in N, > 0 compressive; N/mm for a cylinder) with the
depth at each (d in mm, > 0 below the undeformed surface) where the log has a depth channel, and
optionally contact radii at the frames' times (a = sqrt(A / pi), mm). Three sources:

- a force log (CSV): a time column ``t_s`` (or ``t``), the normal force ``FN_N``, ``Fz_N`` or
  ``F_N``, and a depth ``d_mm`` (or ``d``); without the depth, the approach speed and the contact
  time (or the fit finds it) give d = v (t - t_contact), held at the greatest depth;
- a ``contactlab curves`` run directory: its curves.csv (``t_s, FN_N, phase``, ``d_mm`` where the
  log had one) and the frames' area log its run used (``--area``, named in its run.json);
- a frames area log beside either (``t_s, area_mm2``, ``ok``: what ``contactlab frames`` writes).

The FE follows a ramp at one speed from the contact to the greatest depth, then a hold
(:class:`Protocol`): a depth channel is checked against that (a depth that goes backwards before
its greatest value, or that does not follow one speed, is refused).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from contactlab.errors import InputError

TIME_COLUMNS = ("t_s", "t")
FORCE_COLUMNS = ("FN_N", "Fz_N", "F_N")
DEPTH_COLUMNS = ("d_mm", "d")
#: a depth channel may fall back by this fraction of its greatest depth (noise) before it counts as going backwards
BACKWARDS_TOL = 0.01
#: the loading part of a depth channel may leave the straight ramp by this fraction of the greatest depth
RAMP_TOL = 0.03
#: the hold lasts while the depth stays within this fraction of the greatest depth
HOLD_TOL = 0.01


@dataclass(frozen=True)
class Record:
    """Force samples t_s (s), force_N (N, > 0 compressive), depth_mm (mm, None where the depth follows
    from the speed), the contact radius radius_mm (mm) at frame_t_s (s; empty without frames),
    hold_end_s (s: where a curves run saw the hold end; None if unknown) and what it was read from."""

    source: str
    t_s: np.ndarray
    force_N: np.ndarray
    depth_mm: np.ndarray | None
    frame_t_s: np.ndarray
    radius_mm: np.ndarray
    hold_end_s: float | None = None


@dataclass(frozen=True)
class Protocol:
    """The depth history the FE follows: contact at t_contact_s (s), down at speed_mm_s (mm/s) to
    depth_mm (mm), then held for hold_s (s; 0: loading only)."""

    t_contact_s: float
    speed_mm_s: float
    depth_mm: float
    hold_s: float

    @property
    def ramp_s(self) -> float:
        return self.depth_mm / self.speed_mm_s

    @property
    def end_s(self) -> float:
        """The end of the history in the record's clock (s)."""
        return self.t_contact_s + self.ramp_s + self.hold_s

    def depth_at(self, t: np.ndarray) -> np.ndarray:
        """The depth (mm) at the record's times t (s): < 0 before the contact (the approach)."""
        tau = np.asarray(t, dtype=float) - self.t_contact_s
        return np.minimum(self.speed_mm_s * tau, self.depth_mm)


def _column(names: list[str], wanted: tuple[str, ...]) -> str | None:
    return next((c for c in wanted if c in names), None)


def _numbers(frame, col: str, path: Path) -> np.ndarray:
    import pandas as pd

    v = pd.to_numeric(frame[col], errors="coerce").to_numpy(dtype=float)
    if not np.isfinite(v).any():
        raise InputError(f"{path}: column {col!r} holds no number")
    return v


def read_area(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """(t_s, radius_mm) of the frames with a contact from an area log (``t_s, area_mm2``; rows
    whose ``ok`` is false are left out), or a ``contactlab frames`` run directory (its area.csv);
    radius = sqrt(area / pi)."""
    import pandas as pd

    p = Path(path)
    if p.is_dir():
        p = p / "area.csv"
    if not p.is_file():
        raise InputError(f"--area {p}: no such file (a frames area log: t_s, area_mm2)")
    try:
        frame = pd.read_csv(p)
    except (ValueError, UnicodeDecodeError) as exc:
        raise InputError(f"--area {p}: not a CSV table ({exc})") from None
    for col in ("t_s", "area_mm2"):
        if col not in frame.columns:
            raise InputError(
                f"--area {p}: no column {col!r} (an area log has t_s, area_mm2; contactlab frames writes one)"
            )
    t = _numbers(frame, "t_s", p)
    A = _numbers(frame, "area_mm2", p)
    ok = np.isfinite(t) & np.isfinite(A) & (A > 0)
    if "ok" in frame.columns:
        ok &= frame["ok"].astype(str).str.lower().isin(("true", "1", "1.0"))
    return t[ok], np.sqrt(A[ok] / np.pi)


def read_force_log(path: str | Path) -> Record:
    """A force log (module docstring); InputError naming the file and the column when it has no
    time or no normal force."""
    import pandas as pd

    p = Path(path)
    try:
        frame = pd.read_csv(p)
    except (ValueError, UnicodeDecodeError) as exc:
        raise InputError(f"{p}: not a CSV table ({exc})") from None
    names = [str(c) for c in frame.columns]
    tc = _column(names, TIME_COLUMNS)
    fc = _column(names, FORCE_COLUMNS)
    if tc is None:
        raise InputError(f"{p}: no time column (allowed: {', '.join(TIME_COLUMNS)})")
    if fc is None:
        raise InputError(f"{p}: no normal force column (allowed: {', '.join(FORCE_COLUMNS)}; > 0 compressive)")
    t = _numbers(frame, tc, p)
    F = _numbers(frame, fc, p)
    dc = _column(names, DEPTH_COLUMNS)
    d = _numbers(frame, dc, p) if dc is not None else None
    ok = np.isfinite(t) & np.isfinite(F) & (np.isfinite(d) if d is not None else True)
    order = np.argsort(t[ok], kind="stable")
    t, F = t[ok][order], F[ok][order]
    d = d[ok][order] if d is not None else None
    if t.size < 5:
        raise InputError(f"{p}: {t.size} rows with a time and a force; a fit needs more")
    if np.any(np.diff(t) <= 0):
        raise InputError(f"{p}: column {tc!r} repeats a time; each row needs its own")
    return Record(str(p), t, F, d, np.zeros(0), np.zeros(0))


def read_curves_run(path: str | Path) -> Record:
    """A ``contactlab curves`` run directory: curves.csv's force (and depth), the hold's end (its
    first ``slide`` row), and the area log its run.json says it read (if it is still there)."""
    p = Path(path)
    curves = p / "curves.csv"
    if not curves.is_file():
        raise InputError(f"{p}: a directory without curves.csv (a contactlab curves run directory is allowed)")
    rec = read_force_log(curves)
    import pandas as pd

    phase = pd.read_csv(curves, usecols=lambda c: c in ("t_s", "phase"))
    hold_end = None
    if "phase" in phase.columns:
        after = phase["t_s"][phase["phase"].isin(("slide", "return", "pull_off"))]
        hold_end = float(after.min()) if len(after) else None
    ft, fr = np.zeros(0), np.zeros(0)
    area = _area_of_curves_run(p)
    if area is not None and area.is_file():
        ft, fr = read_area(area)
    return Record(str(p), rec.t_s, rec.force_N, rec.depth_mm, ft, fr, hold_end)


def _area_of_curves_run(p: Path) -> Path | None:
    """The ``--area`` a curves run read (its run.json's argv), relative paths from where it ran."""
    run = p / "run.json"
    try:
        argv = json.loads(run.read_text()).get("argv", [])
    except (OSError, ValueError):
        return None
    for i, a in enumerate(argv):
        if a == "--area" and i + 1 < len(argv):
            return Path(argv[i + 1])
        if a.startswith("--area="):
            return Path(a.split("=", 1)[1])
    return None


def read_record(path: str | Path, area: str | Path | None = None) -> Record:
    """The record at ``path`` (a force log or a curves run directory), with the frames of ``area``
    (replacing a curves run's own)."""
    p = Path(path)
    if not p.exists():
        raise InputError(f"RECORD {p}: no such file or directory (a force log CSV or a curves run directory)")
    rec = read_curves_run(p) if p.is_dir() else read_force_log(p)
    if area is not None:
        ft, fr = read_area(area)
        rec = Record(rec.source, rec.t_s, rec.force_N, rec.depth_mm, ft, fr, rec.hold_end_s)
    return rec


def protocol_from_depth(t: np.ndarray, d: np.ndarray, hold: bool, source: str) -> Protocol:
    """The ramp and hold a depth channel follows (InputError where it goes backwards before its
    greatest depth, never reaches contact, or leaves one speed by more than RAMP_TOL of it)."""
    t = np.asarray(t, dtype=float)
    d = np.asarray(d, dtype=float)
    i_max = int(np.argmax(d))
    d_max = float(d[i_max])
    if d_max <= 0:
        raise InputError(f"{source}: the depth d_mm never goes below the surface (greatest {d_max:g} mm)")
    running_max = np.maximum.accumulate(d[: i_max + 1])
    back = np.flatnonzero(running_max - d[: i_max + 1] > BACKWARDS_TOL * d_max)
    if back.size:
        k = int(back[0])
        raise InputError(
            f"{source}: the depth d_mm goes backwards at t = {t[k]:g} s ({running_max[k]:.4g} -> {d[k]:.4g} mm) "
            f"before its greatest depth {d_max:.4g} mm; the fit follows one loading ramp (then a hold)"
        )
    on = np.flatnonzero(d[: i_max + 1] > 0.05 * d_max)
    # where the depth first comes within HOLD_TOL of its greatest: the end of the ramp
    reach = int(np.flatnonzero(d >= (1.0 - HOLD_TOL) * d_max)[0])
    sel = on[on <= reach]
    if sel.size < 3:
        raise InputError(f"{source}: {sel.size} samples on the loading ramp of d_mm; a fit needs at least 3")
    slope, icpt = np.polyfit(t[sel], d[sel], 1)
    if slope <= 0:
        raise InputError(f"{source}: the depth d_mm does not increase on loading")
    dev = float(np.abs(d[sel] - (slope * t[sel] + icpt)).max())
    if dev > RAMP_TOL * d_max:
        raise InputError(
            f"{source}: the loading ramp of d_mm leaves one speed by {dev:.3g} mm ({100 * dev / d_max:.1f} % of its "
            f"greatest depth; allowed {100 * RAMP_TOL:g} %): the FE follows a ramp at one speed, then a hold"
        )
    t_contact = -icpt / slope
    d_top = float(np.median(d[d >= (1.0 - HOLD_TOL) * d_max])) if hold else d_max
    t_reach = t_contact + d_top / slope
    hold_s = 0.0
    if hold:
        after = np.flatnonzero((t > t_reach) & (d < (1.0 - HOLD_TOL) * d_top))
        t_leave = float(t[after[0]]) if after.size else float(t[-1])
        hold_s = max(0.0, t_leave - t_reach)
    return Protocol(float(t_contact), float(slope), d_top, hold_s)
