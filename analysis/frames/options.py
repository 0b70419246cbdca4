"""The options of a frames analysis, checked once, and the error that names the one at fault.

:class:`FrameOptions` holds what :func:`analysis.frames.analyse_frames` measures with
(calibration, timing, reference, segmentation, change maps); a bad value raises
:class:`OptionError`, an :class:`~contactlab.errors.InputError` that names the option as the
library spells it (``px_per_mm``); the command line maps it onto its flag (``--px-per-mm``).
"""

from __future__ import annotations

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


@dataclass(frozen=True, eq=False)
class FrameOptions:
    """How to measure the frames of one experiment.

    px_per_mm: calibration (None: every mm column is NaN); reference: image file or array
    without contact (None: the mean of the first ``reference_frames`` frames before the first
    contact); polarity: "auto", "dark" or "bright" contact; interval: s between frames; t0: s
    added to every time; time_from: "auto" (interval, else clock, else the video's clock, else
    the file-name numbers), "interval", "name" (the last number in the file name, in s),
    "video", "clock" (``clock``: a force log, file or table, with columns frame, t_s giving each
    frame number's time), "index"; roi: (x, y, w, h) px; base_frame: compare every frame with this
    frame (index) instead of the previous ok frame; direction: sliding direction "+x", "-x", "+y",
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
        if self.px_per_mm is not None and not self.px_per_mm > 0:
            raise OptionError("px_per_mm", self.px_per_mm, "must be > 0")
        if self.interval is not None and not self.interval > 0:
            raise OptionError("interval", self.interval, "must be > 0")
        if self.time_from == "interval" and self.interval is None:
            raise OptionError("time_from", "interval", "needs an interval (s between frames)")
        if not self.reference_frames >= 1:
            raise OptionError("reference_frames", self.reference_frames, "must be >= 1")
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
