"""The options of a frames analysis, checked once, and the error that names the one at fault.

:class:`FrameOptions` holds what :func:`analysis.frames.analyse_frames` measures with
(calibration, timing, reference, segmentation, change maps); a bad value raises
:class:`OptionError`, an :class:`~contactlab.errors.InputError` that names the option as the
library spells it (``px_per_mm``); the command line maps it onto its flag (``--px-per-mm``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from contactlab.errors import InputError

__all__ = ["TIME_SOURCES", "OptionError", "FrameOptions"]

#: where a frame's time comes from (see :class:`FrameOptions`)
TIME_SOURCES = ("auto", "interval", "name", "video", "clock", "index")


class OptionError(InputError):
    """A bad option value: ``option`` (the FrameOptions field), ``value`` (as given), ``why``."""

    def __init__(self, option: str, value: Any, why: str) -> None:
        self.option, self.value, self.why = option, value, why
        super().__init__(f"{option} {value}: {why}")


#: (field, "int" or "float", low, high) of every numeric option; both ends inclusive, None: open;
#: every value must also be finite (a range "> 0" means every finite positive number)
_RANGES: tuple[tuple[str, str, float | None, float | None], ...] = (
    ("px_per_mm", "float", 1e-9, None),
    ("interval", "float", 1e-12, None),
    ("t0", "float", None, None),
    ("base_frame", "int", 0, None),
    ("reference_frames", "int", 1, 10_000),
    ("changes_every", "int", 0, None),
    ("min_area_px", "int", 1, None),
    ("k_sigma", "float", 1e-9, 1e3),
    ("min_contrast", "float", 0.0, 10.0),
    ("open_px", "int", 0, 1000),
    ("downsample", "int", 1, 64),
    ("min_cnr", "float", 0.0, 1e6),
    ("speck_px", "int", 0, None),
)


def _is_int(v: Any) -> bool:
    return isinstance(v, int | np.integer) and not isinstance(v, bool)


def _allowed(kind: str, low: float | None, high: float | None) -> str:
    what = "a whole number" if kind == "int" else "a finite number"
    if low is not None and high is not None:
        return f"must be {what} from {low:g} to {high:g}"
    if low is not None:
        return f"must be {what} > 0" if kind == "float" and 0 < low < 1e-6 else f"must be {what} >= {low:g}"
    return f"must be {what} <= {high:g}" if high is not None else f"must be {what}"


def _check_number(name: str, v: Any, kind: str, low: float | None, high: float | None) -> None:
    """Raise OptionError unless ``v`` (None passes: not given) is a finite number in [low, high]."""
    if v is None:
        return
    bad = OptionError(name, v, _allowed(kind, low, high))
    if isinstance(v, bool) or not isinstance(v, int | float | np.integer | np.floating):
        raise bad
    if not math.isfinite(float(v)) or (kind == "int" and not float(v).is_integer()):
        raise bad
    if (low is not None and v < low) or (high is not None and v > high):
        raise bad


def _parse_roi(text: str) -> tuple:
    try:
        return tuple(int(v) for v in text.split(","))
    except ValueError:
        raise OptionError("roi", text, "must be X,Y,W,H: four whole numbers of pixels") from None


def _fmt_roi(roi: Any) -> str:
    return ",".join(map(str, roi)) if isinstance(roi, tuple | list) else str(roi)


@dataclass(frozen=True, eq=False)
class FrameOptions:
    """How to measure the frames of one experiment.

    px_per_mm: calibration (None: every mm column is NaN); reference: image file or array
    without contact (None: the mean of the first ``reference_frames`` frames before the first
    contact); polarity: "auto", "dark" or "bright" contact; interval: s between frames; t0: s
    added to every time; time_from: "auto" (interval, else clock, else the video's clock, else
    the file-name numbers, else the index), "interval", "name" (the number in the file names
    that increases along the sequence, in s: see :func:`analysis.frames.read.image_sequence`),
    "video", "clock" (``clock``: a force log, file or table, with columns frame, t_s giving each
    frame number's time), "index"; roi: (x, y, w, h) px; base_frame: compare every frame with this
    frame (index) instead of the previous ok frame; numbers must be finite and in range (see
    ``_RANGES``), else :class:`OptionError`; direction: sliding direction "+x", "-x", "+y",
    "-y" (leading and trailing edges); changes_every: write a change overlay every this many ok
    frames (0: none); min_area_px, k_sigma, min_contrast, open_px, downsample, light, min_cnr,
    speck_px: of :class:`~analysis.frames.Segmenter`. Without a reference the frames before the
    first contact (at most ``reference_frames``) make it (their median, see
    :mod:`analysis.frames.reference`).
    """

    px_per_mm: float | None = None
    reference: str | Path | np.ndarray | None = None
    polarity: str = "auto"
    interval: float | None = None
    t0: float = 0.0
    time_from: str = "auto"
    clock: pd.DataFrame | str | Path | None = None
    roi: tuple[int, int, int, int] | None = None
    base_frame: int | None = None
    direction: str = "+x"
    reference_frames: int = 8
    changes_every: int = 10
    min_area_px: int = 30
    k_sigma: float = 6.0
    min_contrast: float = 0.04
    open_px: int = 0
    downsample: int = 4
    light: str = "plane"
    min_cnr: float = 1.0
    speck_px: int | None = None

    def __post_init__(self) -> None:
        if self.time_from not in TIME_SOURCES:
            raise OptionError("time_from", self.time_from, f"must be {', '.join(TIME_SOURCES[:-1])} or index")
        for name, kind, low, high in _RANGES:
            _check_number(name, getattr(self, name), kind, low, high)
        if self.roi is not None:
            roi = self.roi
            if isinstance(roi, str):
                roi = _parse_roi(roi)
            if len(roi) != 4 or not all(_is_int(v) for v in roi):
                raise OptionError("roi", _fmt_roi(roi), "must be X,Y,W,H: four whole numbers of pixels")
            x, y, w, h = (int(v) for v in roi)
            if x < 0 or y < 0 or w < 1 or h < 1:
                raise OptionError("roi", _fmt_roi(roi), "must have X, Y >= 0 and W, H >= 1 (pixels)")
            object.__setattr__(self, "roi", (x, y, w, h))
        if self.time_from == "interval" and self.interval is None:
            raise OptionError("time_from", "interval", "needs an interval (s between frames)")
        if self.time_from == "clock" and self.clock is None:
            raise OptionError("time_from", "clock", "needs a clock (a force log with columns frame, t_s)")

    @classmethod
    def names(cls) -> tuple[str, ...]:
        return tuple(f.name for f in fields(cls))

    def segmenter_options(self) -> dict[str, Any]:
        """The keywords of :class:`~analysis.frames.Segmenter` (all but the reference)."""
        keys = ("polarity", "roi", "k_sigma", "min_contrast", "min_area_px", "open_px", "downsample", "direction",
                "light", "min_cnr", "speck_px")  # fmt: skip
        return {k: getattr(self, k) for k in keys}
