"""The frames driver: every frame of an experiment read, segmented, measured and tabled.

Per frame, streaming (never more than a few frames in memory): read (:mod:`analysis.frames.read`,
in a reader thread), segment against the reference (:mod:`analysis.frames.segmentation`; the
reference is the given one, or the median of the frames before the first contact,
:mod:`analysis.frames.reference`), measure (area in px and mm^2, centroid, equivalent radius
sqrt(A/pi), leading and trailing edge along the sliding direction, the light, noise and contrast
the segmentation estimated) and map the changes against the previous ok frame or a base frame
(:mod:`analysis.frames.changes`, with overlay PNGs). Each frame becomes one record keyed by the
columns of area.csv (``AREA_COLUMNS``, docs/outputs.md); a frame that cannot be read or has the
wrong size is a record with ``ok = False``, NaN area and the reason in ``error``, and the run
goes on.

Coordinates: x to the right, y down, in pixels from the top-left pixel centre, or in mm with
``px_per_mm``. Times in seconds.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import signal
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import pandas as pd

from analysis.frames.changes import change_overlay, changed_pixels
from analysis.frames.options import FrameOptions, OptionError
from analysis.frames.read import Frame, ReadStats, SourceInfo, iter_frames, probe, read_image, to_grey
from analysis.frames.read import threaded as threaded_frames
from analysis.frames.reference import ReferenceChoice, choose_reference
from analysis.frames.segmentation import Segmentation, Segmenter
from contactlab.errors import Interrupted, RunFailure
from contactlab.native_stderr import native_stderr_to

__all__ = [
    "AREA_COLUMNS",
    "FramesResult",
    "FramesInterrupted",
    "FramesWriteFailed",
    "analyse_frames",
    "measure_frames",
    "check_options",
    "load_clock",
]

AREA_COLUMNS = [
    "frame",
    "t_s",
    "area_px",
    "area_mm2",
    "ok",
    "name",
    "centroid_x_mm",
    "centroid_y_mm",
    "radius_mm",
    "lead_mm",
    "trail_mm",
    "came_px",
    "left_px",
    "came_mm2",
    "left_mm2",
    "centroid_x_px",
    "centroid_y_px",
    "lead_px",
    "trail_px",
    "blur_px",
    "area_corrected_px",
    "area_corrected_mm2",
    "error",
    "brightness",
    "light_tilt",
    "noise",
    "contrast",
    "cnr",
    "quality",
]


@dataclass
class FramesResult:
    """What :func:`analyse_frames` measured.

    table: one row per frame, columns ``AREA_COLUMNS`` (area.csv): frame (index in the sequence),
    t_s, area_px, area_mm2, ok, name,
    centroid_x_mm, centroid_y_mm, radius_mm (equivalent radius sqrt(A/pi)), lead_mm, trail_mm
    (leading/trailing contact edge coordinate along the sliding direction), came_px, left_px and
    their mm^2 (contact gained and lost against the previous ok frame or the base frame),
    centroid_x_px, centroid_y_px, lead_px, trail_px (the same in pixels), blur_px (edge blur sigma),
    area_corrected_px / _mm2 (the pixel count corrected for the blur's shrinking of the half-level
    line, see :class:`Segmentation`; better for small blurred spots), error (why a frame is not
    ok), brightness (the frame's light against the reference: the brightness correction), light_tilt
    (relative change of the light field across the region), noise (per-pixel noise sigma, relative),
    contrast (relative), cnr (per-pixel contrast-to-noise ratio), quality ("good"; "low_cnr": too
    low a cnr to trust the area; "uncertain": not where the contact of the frame before was).
    Without ``px_per_mm`` every mm column is NaN.
    summary: counts, calibration, polarity, reference, thresholds (summary.json).
    overlays: paths of the change overlay PNGs written.
    """

    table: pd.DataFrame
    summary: dict
    overlays: list[Path] = field(default_factory=list)

    def save(self, out_dir: str | Path) -> list[Path]:
        """Write area.csv and summary.json into out_dir (atomically); returns their paths."""
        # contactlab.rundir (subprocess, platform, ...): 45 ms to import, not wanted by `import analysis.frames.measure`
        from contactlab.rundir import write_csv, write_json

        out = Path(out_dir)
        return [write_csv(out / "area.csv", self.table), write_json(out / "summary.json", self.summary)]


def load_clock(clock: pd.DataFrame | str | Path, frame_col: str = "frame", t_col: str = "t_s") -> pd.Series:
    """Each frame number's time (s) from a clock table (a force log with columns frame, t_s).

    Rows without a frame number are skipped (a log sampled between frames); a row whose frame or
    t_s is not a finite number, or a frame given two different times, raises :class:`OptionError`
    naming the file, the line and the column (times are never guessed). A frame on several rows
    (a log sampled faster than the camera) takes the time of its first.
    """
    name = clock if not isinstance(clock, pd.DataFrame) else "(table)"
    if isinstance(clock, pd.DataFrame):
        df = clock.astype(str).where(clock.notna(), "")
    else:
        try:
            df = pd.read_csv(clock, dtype=str, keep_default_na=False)
        except FileNotFoundError:
            raise OptionError("clock", name, "no such file") from None
        except (OSError, UnicodeDecodeError, pd.errors.ParserError, pd.errors.EmptyDataError) as exc:
            raise OptionError("clock", name, f"cannot be read as CSV ({str(exc).splitlines()[0][:120]})") from None
    missing = [c for c in (frame_col, t_col) if c not in df.columns]
    if missing:
        raise OptionError(
            "clock", name, f"column(s) {', '.join(missing)} not found; columns found: {', '.join(map(str, df.columns))}"
        )
    frames = df[frame_col].str.strip()
    times = df[t_col].str.strip()
    keep = frames != ""
    f_num = pd.to_numeric(frames[keep], errors="coerce")
    t_num = pd.to_numeric(times[keep], errors="coerce")
    for col, raw, num in ((frame_col, frames[keep], f_num), (t_col, times[keep], t_num)):
        bad = ~np.isfinite(num.to_numpy(dtype=float))
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            line = int(raw.index[i]) + 2  # the header is line 1
            raise OptionError("clock", name, f"line {line}: {col} = {raw.iloc[i]!r} is not a finite number")
    table = pd.DataFrame({"frame": f_num.to_numpy(float), "t": t_num.to_numpy(float)})
    return table.groupby("frame")["t"].first()  # a log sampled faster than the frames: the first sample


def _bad_record(fr: Frame, t: float, error: str) -> dict[str, Any]:
    """The area.csv record of a frame that could not be measured."""
    return {**dict.fromkeys(AREA_COLUMNS, math.nan), "frame": fr.index, "t_s": t, "ok": False, "name": fr.name,
            "error": error or "unreadable", "quality": ""}  # fmt: skip


def _record(fr: Frame, t: float, seg: Segmentation, came: int, left: int, scale: float, error: str) -> dict[str, Any]:
    """The area.csv record of a measured frame; scale: mm per px (NaN without a calibration)."""
    a = seg.area_px
    ac = seg.area_corrected_px if a > 0 else 0.0
    return {
        "frame": fr.index,
        "t_s": t,
        "area_px": a,
        "area_mm2": a * scale**2,
        "ok": True,
        "name": fr.name,
        "centroid_x_mm": seg.centroid_x_px * scale,
        "centroid_y_mm": seg.centroid_y_px * scale,
        "radius_mm": math.sqrt(a / math.pi) * scale,
        "lead_mm": seg.lead_px * scale,
        "trail_mm": seg.trail_px * scale,
        "came_px": came,
        "left_px": left,
        "came_mm2": came * scale**2,
        "left_mm2": left * scale**2,
        "centroid_x_px": seg.centroid_x_px,
        "centroid_y_px": seg.centroid_y_px,
        "lead_px": seg.lead_px,
        "trail_px": seg.trail_px,
        "blur_px": seg.blur_px,
        "area_corrected_px": ac,
        "area_corrected_mm2": ac * scale**2,
        "error": error,
        "brightness": seg.brightness,
        "light_tilt": seg.light_tilt,
        "noise": seg.noise_px,
        "contrast": seg.contrast,
        "cnr": seg.cnr,
        "quality": seg.quality,
    }


def _jumped(seg: Segmentation, before: Segmentation) -> bool:
    """Whether the contact found is not where the contact of the frame before was: their boxes do not
    meet, or the centroid moved by more than half the larger equivalent radius plus 10 px. The choice
    of the object is then uncertain (another one may have been taken); a contact growing or shrinking
    where it was, however fast, is not."""
    r = math.sqrt(max(before.area_px, seg.area_px) / math.pi)
    moved = math.hypot(seg.centroid_x_px - before.centroid_x_px, seg.centroid_y_px - before.centroid_y_px)
    return _apart(seg, before) or moved > 0.5 * r + 10.0


def _apart(seg: Segmentation, other: Segmentation) -> bool:
    """Whether the boxes of two contacts do not meet."""
    (ax0, ay0, ax1, ay1), (bx0, by0, bx1, by1) = seg.bbox, other.bbox
    return ax0 >= bx1 or bx0 >= ax1 or ay0 >= by1 or by0 >= ay1


def _read_reference(reference: str | Path | np.ndarray | None) -> tuple[np.ndarray | None, str]:
    """(the reference image or None, how the summary describes it)."""
    if reference is None:
        return None, "auto"
    if isinstance(reference, np.ndarray):
        return to_grey(reference), "array"
    try:
        return read_image(reference), str(reference)
    except OSError as exc:
        raise OptionError("reference", reference, str(exc)) from exc


def _median_of(col: pd.Series) -> float:
    v = pd.to_numeric(col, errors="coerce").dropna()
    return float(v.median()) if len(v) else math.nan


def _summary(
    source, opts: FrameOptions, table: pd.DataFrame, polarity: str | None, ref: ReferenceChoice, overlays: int,
    thresholds: list[float], background_grey: float,
) -> dict:  # fmt: skip
    """summary.json of a frames run (docs/outputs.md)."""
    bad = table.loc[~table["ok"]] if not table.empty else table
    contact = table["area_px"] > 0
    good = table.loc[table["ok"]] if not table.empty else table
    measured = good.loc[good["cnr"].notna()] if not good.empty else good
    low = good.loc[good["quality"] == "low_cnr"] if not good.empty else good
    uncertain = good.loc[good["quality"] == "uncertain"] if not good.empty else good
    bright = pd.to_numeric(good["brightness"], errors="coerce") if not good.empty else pd.Series(dtype=float)
    noise = _median_of(good["noise"]) if not good.empty else math.nan
    return {
        "source": str(source) if not isinstance(source, (list, tuple)) else f"{len(source)} files",
        "frames": int(len(table)),
        "frames_ok": int(table["ok"].sum()) if not table.empty else 0,
        "frames_bad": int(len(bad)),
        "bad_frames": [{"frame": int(r.frame), "name": r.name, "error": r.error} for r in bad.itertuples()][:1000],
        "frames_with_contact": int(contact.sum()) if not table.empty else 0,
        "px_per_mm": opts.px_per_mm,
        "polarity": polarity,
        "reference": ref.description,
        "reference_frames_used": ref.used,
        "reference_found": ref.found,
        "reference_message": ref.message or None,
        "light": opts.light,
        "background_grey": background_grey,
        "noise": noise,
        "noise_grey": noise * background_grey,
        "contrast": _median_of(measured["contrast"]) if not measured.empty else math.nan,
        "cnr": _median_of(measured["cnr"]) if not measured.empty else math.nan,
        "threshold": float(np.median(thresholds)) if thresholds else math.nan,
        "brightness_min": float(bright.min()) if bright.notna().any() else math.nan,
        "brightness_max": float(bright.max()) if bright.notna().any() else math.nan,
        "light_tilt_max": float(pd.to_numeric(good["light_tilt"]).max()) if not good.empty else math.nan,
        "min_cnr": opts.min_cnr,
        "frames_low_cnr": int(len(low)),
        "low_cnr_frames": [int(i) for i in low["frame"]][:1000],
        "frames_uncertain": int(len(uncertain)),
        "uncertain_frames": [int(i) for i in uncertain["frame"]][:1000],
        "roi": list(opts.roi) if opts.roi is not None else None,
        "direction": opts.direction,
        "base_frame": opts.base_frame,
        "time_from": opts.time_from,
        "interval_s": opts.interval,
        "area_max_px": float(table["area_px"].max()) if table["ok"].any() else math.nan,
        "area_max_mm2": float(table["area_mm2"].max()) if table["ok"].any() else math.nan,
        "t_first_contact_s": float(table.loc[contact, "t_s"].iloc[0]) if contact.any() else math.nan,
        "overlays": overlays,
    }


def check_options(
    source: str | Path | Sequence[str | Path], opts: FrameOptions, info: SourceInfo | None = None
) -> SourceInfo:
    """Refuse options that cannot work on this source, before any frame is measured.

    Checks --time-from name (every file name needs a number, one that increases along the
    sequence; a video has none), --base-frame
    (inside the frames), --roi (inside the frame: the reference's, else the first readable
    frame's), --reference (readable, of the frames' size) and the clock (:func:`load_clock`).
    Raises :class:`OptionError`; returns what :func:`~analysis.frames.read.probe` learnt.
    """
    info = info if info is not None else probe(source)
    if opts.time_from == "name":
        if info.kind == "video":
            raise OptionError("time_from", "name", "a video's frames have no file names; use video, interval or clock")
        if info.time_note and not info.unnumbered:
            raise OptionError("time_from", "name", f"the file names give no time: {info.time_note}")
        if info.unnumbered:
            more = f" (and {len(info.unnumbered) - 1} more)" if len(info.unnumbered) > 1 else ""
            raise OptionError(
                "time_from", "name", f"{info.unnumbered[0]}{more} has no number in its name to read a time from"
            )
    if opts.base_frame is not None and info.frames is not None and opts.base_frame >= info.frames:
        raise OptionError(
            "base_frame", opts.base_frame, f"beyond the frames: the source has {info.frames} (0 to {info.frames - 1})"
        )
    ref_img, _ = _read_reference(opts.reference)
    shape = ref_img.shape if ref_img is not None else info.shape
    if ref_img is not None and info.shape is not None and ref_img.shape != info.shape:
        raise OptionError(
            "reference",
            opts.reference,
            f"size {ref_img.shape[1]}x{ref_img.shape[0]} differs from the frames' {info.shape[1]}x{info.shape[0]}",
        )
    if opts.roi is not None and shape is not None:
        x, y, w, h = opts.roi
        if x + w > shape[1] or y + h > shape[0]:
            raise OptionError(
                "roi", ",".join(map(str, opts.roi)), f"must lie inside the {shape[1]}x{shape[0]} frame (x,y,w,h)"
            )
    if opts.clock is not None:
        load_clock(opts.clock)
    return info


def _time_source(opts: FrameOptions, info: SourceInfo, clock_t: pd.Series | None) -> str:
    """Where every frame's time comes from ("auto" resolved once for the whole source)."""
    if opts.time_from != "auto":
        return opts.time_from
    if opts.interval is not None:
        return "interval"
    if clock_t is not None:
        return "clock"
    if info.kind == "video":
        return "video"
    return "name" if not info.unnumbered and not info.time_note else "index"


class FramesWriteFailed(RunFailure):
    """A file (a change overlay) could not be written during :func:`analyse_frames` (a full disk,
    the size limit): ``result`` holds the frames measured up to it (``stopped_at_frame``)."""

    def __init__(self, message: str, result: FramesResult) -> None:
        super().__init__(message)
        self.result = result


class FramesInterrupted(Interrupted):
    """SIGINT or SIGTERM (or Ctrl-C) arrived during :func:`analyse_frames`: ``result`` holds the
    frames measured before it (its summary says ``interrupted`` and ``stopped_at_frame``)."""

    def __init__(self, signum: int, result: FramesResult, where: str) -> None:
        super().__init__(signum, where)
        self.result = result


def analyse_frames(
    source: str | Path | Sequence[str | Path],
    options: FrameOptions | None = None,
    *,
    changes_dir: str | Path | None = None,
    threaded: bool = True,
    progress: bool = False,
    max_frames: int | None = None,
    log_file: str | Path | None = None,
    **option_values: Any,
) -> FramesResult:
    """Measure the contact in every frame of ``source``; see the module docstring.

    source: video file, image folder, glob or list of paths; options: a :class:`FrameOptions`,
    or its fields as keywords (``analyse_frames(src, px_per_mm=10, interval=0.5)``), not both;
    changes_dir: where to write the overlay PNGs (every ``options.changes_every`` ok frames);
    threaded: decode in a reader thread; progress: show a progress bar; max_frames: stop after
    this many frames; log_file: where what the decoders write to the C-level stderr goes (None:
    onto stderr at the end; see :mod:`contactlab.native_stderr`). Returns a :class:`FramesResult`
    whose summary lists what is suspicious under ``warnings``; bad options raise
    :class:`~analysis.frames.OptionError` (an InputError); a signal or Ctrl-C raises
    :class:`FramesInterrupted` holding the frames measured so far.
    """
    if options is not None and option_values:
        raise TypeError("analyse_frames: give a FrameOptions or its fields as keywords, not both")
    unknown = sorted(set(option_values) - set(FrameOptions.names()))
    if unknown:
        raise TypeError(f"analyse_frames: unknown option(s) {', '.join(unknown)}")
    opts = options if options is not None else FrameOptions(**option_values)
    with native_stderr_to(log_file) as chatter:
        mark = chatter.mark()
        info = check_options(source, opts, probe(source, need_shape=opts.roi is not None or opts.reference is not None))
        clock_t = load_clock(opts.clock) if opts.clock is not None else None
        how = _time_source(opts, info, clock_t)
        stats = ReadStats()
        reader = iter_frames(source, stats)
        if threaded:
            reader = threaded_frames(reader)
        st = _State(opts, how, clock_t)
        stopped: KeyboardInterrupt | None = None
        unwritten: RunFailure | None = None
        try:
            _measure(st, reader, changes_dir, progress, max_frames)
        except KeyboardInterrupt as exc:
            stopped = exc
        except RunFailure as exc:  # an overlay could not be written: keep what was measured
            unwritten = exc
        finally:
            close = getattr(reader, "close", None)
            if close is not None:
                close()
            if st.bar is not None:
                st.bar.close()
        decoder_lines = len(chatter.since(mark))
    table = pd.DataFrame(st.records, columns=AREA_COLUMNS)
    if not table.empty:
        table["ok"] = table["ok"].astype(bool)
    summary = _summary(source, opts, table, st.locked_pol, st.ref, len(st.overlays), st.thresholds, st.background_grey)
    summary.update(_read_summary(table, stats, info, how, decoder_lines, st))
    if unwritten is not None:
        at = int(table["frame"].iloc[-1]) + 1 if len(table) else 0
        summary.update(stopped_at_frame=at, write_error=str(unwritten))
        res = FramesResult(table, summary, st.overlays)
        raise FramesWriteFailed(f"{unwritten}; stopped at frame {at}", res) from None
    if stopped is not None:
        signum = stopped.signum if isinstance(stopped, Interrupted) else signal.SIGINT
        name = signal.Signals(signum).name
        at = int(table["frame"].iloc[-1]) + 1 if len(table) else 0
        of = f" of {stats.announced}" if stats.announced else (f" of {info.frames}" if info.frames else "")
        summary.update(interrupted=name, stopped_at_frame=at)
        res = FramesResult(table, summary, st.overlays)
        raise FramesInterrupted(signum, res, f"stopped at frame {at}{of}: frames 0 to {at - 1} were measured") from None
    return FramesResult(table, summary, st.overlays)


@dataclass
class _State:
    """What the frame loop of :func:`analyse_frames` builds up (kept when a signal stops it)."""

    opts: FrameOptions
    how: str
    clock_t: pd.Series | None
    records: list[dict[str, Any]] = field(default_factory=list)
    overlays: list[Path] = field(default_factory=list)
    thresholds: list[float] = field(default_factory=list)
    locked_pol: str | None = None
    ref: ReferenceChoice = field(
        default_factory=lambda: ReferenceChoice(None, "auto: not chosen (stopped)", found=False)
    )
    background_grey: float = math.nan
    base_seen: bool = False
    bar: Any = None
    #: frames decoded, and the names of those without any contrast (bad rows, :func:`_contrasted`)
    images_seen: int = 0
    uniform: list[str] = field(default_factory=list)


#: a frame whose grey levels all lie within this many of each other has no contrast (black or blank)
UNIFORM_LEVELS = 2


def _contrasted(frames: Any, st: _State) -> Iterator[Frame]:
    """The frames, each one without any contrast (every pixel within ``UNIFORM_LEVELS`` grey
    levels of its own bit depth: a black or blank frame, nothing to measure) made a bad row
    saying so; counted in ``st``."""
    for fr in frames:
        if fr.image is not None:
            st.images_seen += 1
            lo, hi, _, _ = cv2.minMaxLoc(fr.image)
            if hi - lo <= UNIFORM_LEVELS:
                st.uniform.append(fr.name)
                level = f"grey level {lo:g}" if hi == lo else f"grey levels {lo:g} to {hi:g}"
                why = f"{fr.name}: no contrast: every pixel is at {level} (a black or blank frame)"
                fr = dataclasses.replace(fr, image=None, error=why)
        yield fr


def _names(names: Sequence[str], n: int = 3) -> str:
    """The first n names, and how many more."""
    more = f" and {len(names) - n} more" if len(names) > n else ""
    return ", ".join(names[:n]) + more


def _read_summary(table: pd.DataFrame, stats: ReadStats, info: SourceInfo, how: str, decoder_lines: int,
                  st: _State) -> dict[str, Any]:  # fmt: skip
    """The summary.json keys of what reading found, and the warnings (one line each)."""
    opts = st.opts
    no_time = int(table["t_s"].isna().sum()) if not table.empty else 0
    warnings: list[str] = []
    if stats.incomplete:
        warnings.append(
            f"{info.kind} incomplete: its header announces {stats.announced} frames, it yields none after frame "
            f"{stats.announced - stats.missing_at_end - 1} ({stats.missing_at_end} rows marked not read)"
        )
    if stats.dropped:
        warnings.append(
            f"{stats.dropped} frame(s) inside the video were dropped by the decoder (bad rows at their index)"
        )
    warnings += _sequence_warnings(table, stats, info, how, st)
    if st.uniform and len(st.uniform) == st.images_seen:
        pass  # no frame to make a reference of: said once, above
    elif st.ref.image is None and not table.empty:
        warnings.append("no reference: no frame could be read to make one")
    elif not st.ref.found and st.ref.message:
        warnings.append(st.ref.message)
    skipped = [fr.index for fr in st.ref.frames if fr.image is None]
    if st.ref.image is not None and opts.reference is None and skipped and skipped[0] == 0:
        warnings.append(
            f"the first frame(s) could not be read ({len(skipped)} skipped while choosing the reference); the "
            "reference is made of the next readable ones: if those show a contact, give --reference"
        )
    if no_time and len(table):
        warnings.append(f"{no_time} of {len(table)} frames have no time (t_s empty; times from {how})")
    if opts.base_frame is not None and not st.base_seen and len(table) > opts.base_frame:
        warnings.append(f"base frame {opts.base_frame} could not be measured: changes are against the previous frame")
    return {
        "frames_announced": stats.announced,
        "frames_read": stats.decoded,
        "frames_dropped": stats.dropped,
        "frames_missing_at_end": stats.missing_at_end,
        "incomplete": stats.incomplete,
        "time_source": how,
        "frames_without_time": no_time,
        "reference_frames_skipped": len(skipped),
        "base_frame_used": st.base_seen if opts.base_frame is not None else None,
        "decoder_messages": decoder_lines,
        "name_pattern": info.pattern or None,
        "files_left_out": len(info.left_out),
        "left_out": [{"name": n, "why": w} for n, w in info.left_out][:1000],
        "time_note": info.time_note or None,
        "frame_size": list(stats.shape) if stats.shape is not None else (list(info.shape) if info.shape else None),
        "frames_wrong_size": len(stats.wrong_size),
        "frames_broken_links": len(stats.broken_links),
        "frames_without_contrast": len(st.uniform),
        "warnings": warnings,
    }


def _sequence_warnings(table: pd.DataFrame, stats: ReadStats, info: SourceInfo, how: str, st: _State) -> list[str]:
    """The warnings (one line each) of what the reading left out or could not use: files left
    out of an image sequence, frames timed by their index for want of a time in their names,
    frames of another size, broken links, frames without contrast."""
    out: list[str] = []
    hidden = [n for n, why in info.left_out if "not a frame" in why]
    outside = [n for n, why in info.left_out if "not a frame" not in why]
    if outside:
        out.append(
            f"left out {len(outside)} file(s) outside the sequence's pattern {info.pattern}: {_names(outside)} "
            "(listed in summary.json, left_out)"
        )
    if hidden:
        out.append(f"left out {len(hidden)} hidden file(s), macOS ._ metadata or dot-files: {_names(hidden)}")
    if info.kind == "images" and how == "index" and st.opts.time_from == "auto" and len(table) > 1:
        out.append(
            f"frames timed by their index (t_s = 0, 1, 2, ... s): {info.time_note or 'no time in the file names'}; "
            "give --interval SECONDS or --clock for their real times (--time-from index keeps the index)"
        )
    if stats.wrong_size and stats.shape is not None:
        rows, cols = stats.shape
        out.append(
            f"{len(stats.wrong_size)} frame(s) of another size than the sequence's common {cols}x{rows} are bad "
            f"rows: {_names(stats.wrong_size)}"
        )
    if stats.broken_links:
        links = _names(stats.broken_links)
        out.append(f"{len(stats.broken_links)} frame file(s) are broken symbolic links (bad rows): {links}")
    if st.uniform and len(st.uniform) == st.images_seen:
        out.append(
            f"no frame has any contrast: all {st.images_seen} frames read are uniform (every pixel within "
            f"{UNIFORM_LEVELS} grey levels): a black or blank recording? nothing could be measured"
        )
    elif st.uniform:
        out.append(
            f"{len(st.uniform)} of {st.images_seen} frames read have no contrast (uniform: black or blank; bad "
            f"rows): {_names(st.uniform)}"
        )
    return out


def _measure(st: _State, frames: Any, changes_dir: str | Path | None, progress: bool, max_frames: int | None) -> None:
    """The frame loop: choose the reference, then segment, measure and map every frame (see the
    module docstring); records land in ``st`` one whole frame at a time."""
    opts = st.opts
    if max_frames is not None:
        frames = itertools.takewhile(lambda fr: fr.index < max_frames, frames)
    frames = _contrasted(frames, st)
    ref_img, ref_desc = _read_reference(opts.reference)
    scale = 1.0 / opts.px_per_mm if opts.px_per_mm else math.nan
    seg_kw = opts.segmenter_options()
    if ref_img is None:
        # the frames before the first contact make the reference; the frames read to find them come first
        ref = choose_reference(frames, opts.reference_frames, seg_kw, contact_px=4 * opts.min_area_px)
        st.ref = ref
        frames = itertools.chain(ref.frames, frames)
        ref_img = ref.image
    else:
        ref = st.ref = ReferenceChoice(ref_img, ref_desc, used=1)
    segmenter = Segmenter(ref_img, **seg_kw) if ref_img is not None else None
    x, y, w, h = segmenter._roi if segmenter is not None else (0, 0, 0, 0)
    st.background_grey = float(np.median(ref_img[y : y + h, x : x + w][::4, ::4])) if ref_img is not None else math.nan
    thresholds = st.thresholds
    contrasts: list[float] = []
    contrast_hint: float | None = None
    first_pol: str | None = None
    # a region no speck of dust reaches: it decides the polarity of the sequence
    big_px = max(10 * opts.min_area_px, 2 * segmenter.speck_limit) if segmenter is not None else 0
    if segmenter is not None and ref.contact and ref.frames[-1].image is not None:
        # the frame that ended the search for a reference shows the contact: its contrast tells the
        # frames read before it (measured first) a speck from a contact
        try:
            first = segmenter(ref.frames[-1].image)
        except ValueError:
            first = None
        if first is not None and first.area_px >= big_px and first.quality == "good":
            contrast_hint = first.contrast
            first_pol = first.polarity
    locked_pol: str | None = first_pol if opts.polarity == "auto" else opts.polarity
    st.locked_pol = locked_pol
    prev_contact: Segmentation | None = None  # the last contact measured
    prev_mask: np.ndarray | None = None
    prev_bbox: tuple[int, int, int, int] | None = None
    base_mask: np.ndarray | None = None
    overlays = st.overlays
    records = st.records
    n_ok_seen = 0
    bar = None
    if progress:
        # tqdm: 0.1 s to import, not wanted by `import analysis.frames.measure`
        from contactlab.progress import progress as _progress

        bar = st.bar = _progress(total=None, desc="frames")
    chg = Path(changes_dir) if changes_dir is not None else None
    for fr in frames:
        t = _frame_time(fr, st.how, opts.interval, opts.t0, st.clock_t)
        img = fr.image
        err = fr.error
        seg = None
        if img is not None and segmenter is not None:
            try:
                seg = segmenter(img, polarity=locked_pol, contrast_hint=contrast_hint, previous=prev_contact)
            except ValueError as exc:
                if opts.reference is not None and n_ok_seen == 0 and not any(r["ok"] for r in records):
                    raise OptionError("reference", ref_desc, f"{exc} (the first readable frame, {fr.name})") from exc
                err, seg = str(exc), None
        if seg is None:
            records.append(_bad_record(fr, t, err))
            if bar is not None:
                bar.update(1)
            continue
        n_ok_seen += 1
        if 0 < seg.area_px <= segmenter.speck_limit and (prev_contact is None or _apart(seg, prev_contact)):
            # a spot no larger than a speck, where no contact was before, is dust: a contact is told from
            # it once it grows larger, or where one was (a shrinking contact before pull-off)
            seg = seg.cleared()
        if seg.area_px > 0:
            thresholds.append(seg.threshold)
        if prev_contact is not None and seg.area_px > 0 and seg.quality == "good" and _jumped(seg, prev_contact):
            seg.quality = "uncertain"
        if seg.area_px >= big_px:
            prev_contact = seg
        if locked_pol is None and seg.polarity is not None and seg.area_px >= big_px and seg.quality == "good":
            locked_pol = st.locked_pol = seg.polarity
        if seg.area_px >= big_px and seg.quality == "good" and seg.polarity == locked_pol:
            # the contact's usual contrast: a speck of far more is dust even in a frame without contact
            contrasts.append(seg.contrast)
            contrast_hint = float(np.median(contrasts[-16:]))
        shape = segmenter.shape
        if prev_mask is None:
            prev_mask = np.zeros(shape, dtype=bool)
        cur_bbox = seg.bbox if seg.area_px > 0 else None
        against = base_mask if base_mask is not None else prev_mask
        came, left = changed_pixels(seg, against, cur_bbox, prev_bbox if base_mask is None else None)
        # the row first: a signal while its overlay is written keeps the row (no overlay lacks its row)
        records.append(_record(fr, t, seg, came, left, scale, err))
        write_overlay = chg is not None and opts.changes_every > 0 and (n_ok_seen - 1) % opts.changes_every == 0
        cur_full = None
        if write_overlay or opts.base_frame is not None:
            cur_full = seg.full_mask(shape)
        if write_overlay and cur_full is not None:
            # contactlab.rundir (subprocess, platform, ...): 45 ms, not wanted by `import analysis.frames.measure`
            from contactlab.rundir import atomic_path, check_written

            pic = change_overlay(img if img.shape == shape else segmenter.check(img), cur_full, against)
            target = chg / f"change_{fr.index:06d}.png"
            with atomic_path(target) as tmp:
                check_written(cv2.imwrite(str(tmp), pic), target)
            overlays.append(target)
        if opts.base_frame is not None and fr.index == opts.base_frame:
            base_mask = cur_full.copy()
            st.base_seen = True
        # update the previous mask in place: clear the old box, write the new one
        if base_mask is None or opts.base_frame is None:
            if prev_bbox is not None:
                x0, y0, x1, y1 = prev_bbox
                prev_mask[y0:y1, x0:x1] = False
            if seg.mask is not None:
                x0, y0, x1, y1 = seg.bbox
                prev_mask[y0:y1, x0:x1] = seg.mask.astype(bool)
            prev_bbox = cur_bbox
        if bar is not None:
            bar.update(1)


def _frame_time(fr: Frame, how: str, interval: float | None, t0: float, clock_t: pd.Series | None) -> float:
    if how == "auto":
        if interval is not None:
            how = "interval"
        elif clock_t is not None:
            how = "clock"
        elif fr.video_t_s is not None or "#" in fr.name:
            how = "video"
        else:
            how = "name" if fr.number is not None else "index"
    if how == "interval":
        n = fr.number if fr.number is not None else fr.index
        return t0 + float(interval) * float(n)
    if how == "name":
        return t0 + float(fr.number) if fr.number is not None else math.nan
    if how == "video":
        return t0 + fr.video_t_s if fr.video_t_s is not None else math.nan
    if how == "clock":
        n = fr.number if fr.number is not None else fr.index
        v = clock_t.get(n) if clock_t is not None else None
        if v is None:
            v = clock_t.get(int(n)) if clock_t is not None and float(n).is_integer() else None
        return t0 + float(v) if v is not None else math.nan
    return t0 + float(fr.index)


def measure_frames(source: str | Path | Sequence[str | Path], **kwargs: Any) -> pd.DataFrame:
    """Contact area per frame as a DataFrame (area.csv columns); keywords of :func:`analyse_frames`.

    The summary is in ``df.attrs["summary"]``.
    """
    res = analyse_frames(source, **kwargs)
    df = res.table
    df.attrs["summary"] = res.summary
    return df
