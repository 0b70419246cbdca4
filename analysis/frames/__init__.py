"""Contact area from experiment frames: read, flat-field, segment, measure, map the changes.

The modules, one job each:

- :mod:`analysis.frames.read`: frames from a video, an image folder, a glob or a list of paths,
  streamed in natural order, in a reader thread, every decoding checked (:func:`iter_frames`,
  :func:`read_image`, :func:`decode_image`; :func:`probe` learns a source's frames cheaply);
- :mod:`analysis.frames.light`: a frame's light against its reference (brightness and tilt),
  fitted outside the contact (:func:`~analysis.frames.light.fit_light`);
- :mod:`analysis.frames.segmentation`: the contact in one frame against a reference without
  contact (:class:`Segmenter`, :func:`segment`, :class:`Segmentation`);
- :mod:`analysis.frames.reference`: the reference of a run without one, the median of the frames
  before the first contact (:func:`~analysis.frames.reference.choose_reference`);
- :mod:`analysis.frames.changes`: where the contact grew and receded (:func:`change_overlay`,
  :func:`change_snapshots`);
- :mod:`analysis.frames.options`: :class:`FrameOptions`, checked once, and :class:`OptionError`;
- :mod:`analysis.frames.measure`: the driver, :func:`analyse_frames` and :func:`measure_frames`,
  one area.csv record per frame (:class:`FramesResult`; :class:`FramesInterrupted` keeps them on
  a signal), and :func:`check_options`, what is refused before a run starts.
"""

from analysis.frames.changes import change_overlay, change_snapshots, changed_pixels
from analysis.frames.measure import (
    AREA_COLUMNS,
    FramesInterrupted,
    FramesResult,
    FramesWriteFailed,
    analyse_frames,
    check_options,
    load_clock,
    measure_frames,
)
from analysis.frames.options import FrameOptions, OptionError
from analysis.frames.read import (
    IMAGE_SUFFIXES,
    VIDEO_SUFFIXES,
    Frame,
    ReadStats,
    SourceInfo,
    decode_image,
    iter_frames,
    list_images,
    natural_key,
    probe,
    read_image,
    threaded,
    to_grey,
)
from analysis.frames.segmentation import DIRECTIONS, Segmentation, Segmenter, segment

__all__ = [
    "IMAGE_SUFFIXES",
    "VIDEO_SUFFIXES",
    "AREA_COLUMNS",
    "DIRECTIONS",
    "Frame",
    "FrameOptions",
    "OptionError",
    "Segmentation",
    "Segmenter",
    "FramesResult",
    "FramesInterrupted",
    "FramesWriteFailed",
    "ReadStats",
    "SourceInfo",
    "natural_key",
    "list_images",
    "iter_frames",
    "read_image",
    "decode_image",
    "probe",
    "check_options",
    "load_clock",
    "to_grey",
    "threaded",
    "segment",
    "changed_pixels",
    "change_overlay",
    "change_snapshots",
    "analyse_frames",
    "measure_frames",
]
