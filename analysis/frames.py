"""Contact area from experiment frames: read, flat-field, segment, measure, map the changes.

Pipeline (per frame, streaming; never more than a few frames in memory):

1. Read frames in natural order from a video file (AVI, MP4, ...), a folder of images (PNG, TIFF
   8/16-bit, JPEG, BMP) or a glob, in a reader thread feeding a bounded queue. An unreadable,
   truncated or wrong-sized frame, or a number missing from a numbered image sequence, becomes a
   row with ``ok = False`` and NaN area; the run goes on.
2. Flat-field: the ratio of the frame to a reference frame without contact (given, or the mean of
   the frames before the first contact, found automatically) removes vignetting and dust.
3. Robust threshold of the ratio: the background level and noise from the median and MAD of a
   downsampled ratio image, candidate contact pixels beyond ``k_sigma`` noise and ``min_contrast``,
   the contact level from their core, and the final threshold halfway between background and
   contact level, applied at full resolution only inside the candidate's bounding box (so the
   area is an exact full-resolution pixel count, at a fraction of the cost).
4. Clean-up: an optional morphological opening (cv2), components smaller than ``min_area_px`` dropped, holes
   smaller than ``min_area_px`` filled; the contact is the union of the remaining components
   inside the optional ROI.
5. Measures: area (px, mm^2), centroid, equivalent radius sqrt(A/pi), leading and trailing edge
   along the sliding direction, and the areas that came into contact / left it since the previous
   frame (or a base frame), with overlay PNGs (red = came into contact, blue = left).

Coordinates: x to the right, y down, in pixels from the top-left pixel centre, or in mm with
``px_per_mm``. Times in seconds.
"""

from __future__ import annotations

import glob as _glob
import math
import queue
import re
import threading
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np
import pandas as pd

from contactlab.errors import InputError

__all__ = [
    "IMAGE_SUFFIXES",
    "VIDEO_SUFFIXES",
    "Frame",
    "Segmentation",
    "Segmenter",
    "FramesResult",
    "natural_key",
    "list_images",
    "iter_frames",
    "read_image",
    "segment",
    "change_overlay",
    "change_snapshots",
    "analyse_frames",
    "measure_frames",
]

IMAGE_SUFFIXES = (".png", ".tif", ".tiff", ".jpg", ".jpeg", ".bmp")
VIDEO_SUFFIXES = (".avi", ".mp4", ".mov", ".mkv", ".m4v", ".wmv", ".mpg", ".mpeg")
_NUM = re.compile(r"(\d+(?:\.\d+)?)")
_DIRECTIONS = {"+x": (0, 1), "-x": (0, -1), "+y": (1, 1), "-y": (1, -1)}


# ------------------------------------------------------------------------------------ reading
def natural_key(name: str) -> tuple:
    """Sort key so that frame2 < frame10 (numbers compared as numbers)."""
    parts = re.split(r"(\d+)", name)
    return tuple(int(p) if p.isdigit() else p.lower() for p in parts)


def _name_number(path: str | Path) -> float | None:
    nums = _NUM.findall(Path(path).stem)
    return float(nums[-1]) if nums else None


def list_images(source: str | Path) -> list[Path]:
    """The image files of a folder or a glob pattern, in natural order."""
    s = str(source)
    if any(c in s for c in "*?["):
        paths = [Path(p) for p in _glob.glob(s)]
    else:
        paths = [p for p in Path(s).iterdir()]
    paths = [p for p in paths if p.is_file() and p.suffix.lower() in IMAGE_SUFFIXES]
    return sorted(paths, key=lambda p: natural_key(p.name))


def read_image(path: str | Path) -> np.ndarray:
    """Read one grey-scale image at its own bit depth (uint8 or uint16); raises OSError if unreadable.

    Colour images are converted to grey; 16-bit images keep 16 bits (cv2.IMREAD_UNCHANGED).
    A truncated or missing file raises OSError (cv2.imread returns None for it).
    """
    img = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if img is None:
        raise OSError(f"{path}: unreadable or truncated image")
    return _to_grey(img)


def _to_grey(img: np.ndarray) -> np.ndarray:
    if img.ndim == 3:
        if img.shape[2] == 4:
            img = cv2.cvtColor(img, cv2.COLOR_BGRA2GRAY)
        elif img.shape[2] == 3:
            img = cv2.cvtColor(img, cv2.COLOR_BGR2GRAY)
        else:
            img = img[..., 0]
    if img.dtype not in (np.uint8, np.uint16):
        if np.issubdtype(img.dtype, np.floating):
            img = np.clip(img * (255.0 if img.max() <= 1.0 else 1.0), 0, 65535).astype(np.uint16)
        else:
            img = np.clip(img, 0, 65535).astype(np.uint16)
    return np.ascontiguousarray(img)


@dataclass
class Frame:
    """One frame as read: index in the sequence, file or video name, number, video time, image or error."""

    index: int
    name: str
    number: float | None
    video_t_s: float | None
    image: np.ndarray | None
    error: str = ""


def _iter_video(path: Path) -> Iterator[Frame]:
    cap = cv2.VideoCapture(str(path))
    if not cap.isOpened():
        raise InputError(f"SOURCE {path}: cannot open the video (codec not supported?)")
    fps = cap.get(cv2.CAP_PROP_FPS) or 0.0
    i = 0
    try:
        while True:
            ok, img = cap.read()
            if not ok:
                break
            ms = cap.get(cv2.CAP_PROP_POS_MSEC)
            t = ms / 1000.0 if ms and ms > 0 else (i / fps if fps > 0 else None)
            yield Frame(i, f"{path.name}#{i}", float(i), t, _to_grey(img))
            i += 1
    finally:
        cap.release()


def _iter_images(paths: Sequence[Path]) -> Iterator[Frame]:
    nums = [_name_number(p) for p in paths]
    ints = all(n is not None and float(n).is_integer() for n in nums) and len(set(nums)) == len(nums)
    step = None
    if ints and len(nums) > 2:
        diffs = np.diff(np.asarray(nums, dtype=float))
        vals, counts = np.unique(diffs, return_counts=True)
        step = float(vals[np.argmax(counts)])
        # a frame counter with gaps: every step a whole multiple of the usual one (else the numbers
        # are, e.g., times of irregular frames and nothing is missing)
        if step <= 0 or not np.allclose(np.mod(diffs, step), 0.0):
            step = None
    i = 0
    prev = None
    for p, n in zip(paths, nums, strict=True):
        if step is not None and prev is not None:
            k = prev + step
            while k < n - 1e-9:  # a frame missing from the numbered sequence
                yield Frame(i, f"(missing {int(k)})", k, None, None, "missing frame")
                i += 1
                k += step
        try:
            img = read_image(p)
            err = ""
        except OSError as exc:
            img, err = None, str(exc)
        yield Frame(i, p.name, n if n is not None else None, None, img, err)
        i += 1
        prev = n


def iter_frames(source: str | Path | Sequence[str | Path]) -> Iterator[Frame]:
    """Stream the frames of a video file, an image folder, a glob, or a list of image paths.

    Numbered image sequences with gaps yield ``Frame(image=None, error="missing frame")`` for the
    missing numbers; unreadable images yield ``image=None`` with the reason in ``error``.
    """
    if isinstance(source, (list, tuple)):
        return _iter_images([Path(p) for p in source])
    s = str(source)
    p = Path(s)
    if p.is_file():
        if p.suffix.lower() in VIDEO_SUFFIXES:
            return _iter_video(p)
        if p.suffix.lower() in IMAGE_SUFFIXES:
            return _iter_images([p])
        raise InputError(f"SOURCE {p}: not a video ({', '.join(VIDEO_SUFFIXES)}) nor an image")
    if p.is_dir() or any(c in s for c in "*?["):
        paths = list_images(s)
        if not paths:
            raise InputError(f"SOURCE {s}: no images ({', '.join(IMAGE_SUFFIXES)}) found")
        return _iter_images(paths)
    raise InputError(f"SOURCE {s}: no such file, folder or glob match")


def _threaded(it: Iterator[Frame], maxsize: int = 8) -> Iterator[Frame]:
    """Run a frame iterator in a reader thread (decoding overlaps processing); bounded memory."""
    q: queue.Queue = queue.Queue(maxsize=maxsize)
    stop = threading.Event()
    sentinel = object()

    def work() -> None:
        try:
            for fr in it:
                while not stop.is_set():
                    try:
                        q.put(fr, timeout=0.1)
                        break
                    except queue.Full:
                        continue
                if stop.is_set():
                    return
        except BaseException as exc:  # re-raised in the consumer
            q.put(exc)
        finally:
            close = getattr(it, "close", None)
            if close is not None:  # releases a video capture at once
                close()
            q.put(sentinel)

    th = threading.Thread(target=work, name="contactlab-frame-reader", daemon=True)
    th.start()
    try:
        while True:
            item = q.get()
            if item is sentinel:
                break
            if isinstance(item, BaseException):
                raise item
            yield item
    finally:
        stop.set()
        while th.is_alive():
            try:
                q.get_nowait()
            except queue.Empty:
                th.join(0.05)


# ------------------------------------------------------------------------------- segmentation
@dataclass
class Segmentation:
    """The contact found in one frame (pixels; x right, y down).

    area_px: contact pixel count; bbox: (x0, y0, x1, y1), half-open, of ``mask`` in frame
    coordinates; mask: uint8 0/1 sub-image of the contact inside bbox (None without contact);
    centroid_x_px, centroid_y_px: NaN without contact; lead_px, trail_px: the extreme contact pixel
    coordinates along the sliding direction (lead = furthest ahead); polarity: "dark" or "bright"
    (None when undecided); level: contact level of the ratio image; threshold: the ratio
    threshold used; background: background level of the ratio; noise: its robust sigma;
    blur_px: Gaussian sigma of the edge estimated from the 25 %/75 % level lines;
    area_corrected_px: area + pi blur_px^2 (components - holes), the first-order correction of the
    half-level line's shift towards the centre of curvature under blur (total curvature 2 pi per
    closed boundary), so small blurred spots do not read low.
    """

    area_px: int = 0
    bbox: tuple[int, int, int, int] = (0, 0, 0, 0)
    mask: np.ndarray | None = None
    centroid_x_px: float = math.nan
    centroid_y_px: float = math.nan
    lead_px: float = math.nan
    trail_px: float = math.nan
    polarity: str | None = None
    level: float = math.nan
    threshold: float = math.nan
    background: float = math.nan
    noise: float = math.nan
    blur_px: float = math.nan
    area_corrected_px: float = math.nan

    def full_mask(self, shape: tuple[int, int]) -> np.ndarray:
        """The contact as a boolean image of the whole frame."""
        out = np.zeros(shape, dtype=bool)
        if self.mask is not None:
            x0, y0, x1, y1 = self.bbox
            out[y0:y1, x0:x1] = self.mask.astype(bool)
        return out


@dataclass
class Segmenter:
    """Segments frames against one reference frame; the reference's derived arrays are cached.

    reference: frame without contact (uint8/uint16/float, grey); polarity: "auto", "dark", "bright";
    roi: (x, y, w, h) pixels, None = whole frame; k_sigma: candidate pixels deviate from the
    background by more than k_sigma robust noise sigmas of the downsampled ratio and by more than
    min_contrast (relative); min_area_px: smallest contact component and largest hole filled (px);
    open_px: radius (px) of a morphological opening (0 = none, the default: on blurred small
    spots an opening costs about 0.3 % of the area); downsample: factor of the candidate
    search; direction: sliding direction "+x", "-x", "+y", "-y" for the leading/trailing edges.
    """

    reference: np.ndarray
    polarity: str = "auto"
    roi: tuple[int, int, int, int] | None = None
    k_sigma: float = 6.0
    min_contrast: float = 0.04
    min_area_px: int = 30
    open_px: int = 0
    downsample: int = 4
    direction: str = "+x"
    _ref_sub: np.ndarray = field(init=False, repr=False)
    _ref_low: np.ndarray = field(init=False, repr=False)
    _inv_low: np.ndarray = field(init=False, repr=False)
    _roi: tuple[int, int, int, int] = field(init=False, repr=False)
    _kernel: np.ndarray | None = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if self.polarity not in ("auto", "dark", "bright"):
            raise InputError(f"--polarity {self.polarity}: must be auto, bright or dark")
        if self.direction not in _DIRECTIONS:
            raise InputError(f"--direction {self.direction}: must be one of {', '.join(_DIRECTIONS)}")
        ref = _to_grey(np.asarray(self.reference))
        self.reference = ref
        rows, cols = ref.shape
        if self.roi is None:
            self._roi = (0, 0, cols, rows)
        else:
            x, y, w, h = (int(v) for v in self.roi)
            if w <= 0 or h <= 0 or x < 0 or y < 0 or x + w > cols or y + h > rows:
                raise InputError(f"--roi {x},{y},{w},{h}: must lie inside the {cols}x{rows} frame (x,y,w,h)")
            self._roi = (x, y, w, h)
        x, y, w, h = self._roi
        self._ref_sub = np.ascontiguousarray(ref[y : y + h, x : x + w])
        self._ref_low = np.maximum(self._low(ref[y : y + h, x : x + w]), 0.5)
        self._inv_low = (1.0 / self._ref_low).astype(np.float32)
        r = int(self.open_px)
        self._kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * r + 1, 2 * r + 1)) if r > 0 else None

    @property
    def shape(self) -> tuple[int, int]:
        return self.reference.shape  # type: ignore[return-value]

    def _low(self, img: np.ndarray) -> np.ndarray:
        f = self.downsample
        h, w = img.shape
        if f <= 1:
            return img.astype(np.float32)
        # bilinear at 1/f: each low-res pixel averages the 2x2 block at the centre of its f x f block
        return cv2.resize(img, (max(1, w // f), max(1, h // f)), interpolation=cv2.INTER_LINEAR).astype(np.float32)

    def check(self, frame: np.ndarray) -> np.ndarray:
        """The frame as a grey image at the reference's bit depth; ValueError if its size differs."""
        img = _to_grey(np.asarray(frame))
        if img.shape != self.reference.shape:
            raise ValueError(
                f"frame size {img.shape[1]}x{img.shape[0]} differs from the reference's "
                f"{self.reference.shape[1]}x{self.reference.shape[0]}"
            )
        if img.dtype != self.reference.dtype:  # rescale 8 <-> 16 bit
            img = (img.astype(np.float32) * (257.0 if img.dtype == np.uint8 else 1.0 / 257.0)).astype(
                self.reference.dtype
            )
        return img

    def __call__(self, frame: np.ndarray, polarity: str | None = None) -> Segmentation:
        """Segment one frame (same size as the reference); see :func:`segment`."""
        img = self.check(frame)
        pol = polarity or self.polarity
        x, y, w, h = self._roi
        sub = img[y : y + h, x : x + w]
        f = max(1, self.downsample)
        ratio = self._low(sub)
        cv2.multiply(ratio, self._inv_low, dst=ratio)
        step = max(1, int(math.sqrt(ratio.size / 8000)))
        sample = ratio[::step, ::step].ravel()
        bg = float(np.median(sample))
        noise = 1.4826 * float(np.median(np.abs(sample - bg))) + 1e-6
        gap = max(self.k_sigma * noise, self.min_contrast * bg)
        seg = Segmentation(background=bg, noise=noise)
        min_low = max(1.0, self.min_area_px / (f * f) * 0.5)
        dark = cv2.compare(ratio, bg - gap, cv2.CMP_LT) if pol in ("auto", "dark") else None
        bright = cv2.compare(ratio, bg + gap, cv2.CMP_GT) if pol in ("auto", "bright") else None
        if pol == "auto":
            n_dark, n_bright = cv2.countNonZero(dark), cv2.countNonZero(bright)
            if max(n_dark, n_bright) < min_low:
                return seg
            pol = "dark" if n_dark >= n_bright else "bright"
        seg.polarity = pol
        cand = dark if pol == "dark" else bright
        contours, _ = cv2.findContours(cand, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
        boxes = [cv2.boundingRect(c) for c in contours if _pixel_area(c) >= min_low]
        if not boxes:
            return seg
        lx0 = min(b[0] for b in boxes)
        ly0 = min(b[1] for b in boxes)
        lx1 = max(b[0] + b[2] for b in boxes)
        ly1 = max(b[1] + b[3] for b in boxes)
        # contact level from the candidate's core (one low-res pixel in from its edge)
        cw = cand[ly0:ly1, lx0:lx1]
        rw = ratio[ly0:ly1, lx0:lx1]
        core = cv2.erode(cw, np.ones((3, 3), np.uint8), borderType=cv2.BORDER_CONSTANT, borderValue=0)
        vals = rw[core > 0]
        if vals.size >= 3:
            level = float(np.median(vals[:: max(1, vals.size // 4000)]))
        else:  # a spot only a few low-res pixels wide: its most extreme pixel
            vals = rw[cw > 0]
            level = float(vals.min() if pol == "dark" else vals.max())
        thr = 0.5 * (bg + level)
        seg.level, seg.threshold = level, thr
        # full-resolution window: the union of the kept candidates' boxes plus a margin; the ratio
        # test img < thr * ref is done in integers: img < ceil(thr * ref) (dark), img > floor(thr * ref) (bright)
        m = 2 * f + 4
        wx0, wy0 = max(0, lx0 * f - m), max(0, ly0 * f - m)
        wx1, wy1 = min(w, lx1 * f + m), min(h, ly1 * f + m)
        win = sub[wy0:wy1, wx0:wx1]
        refw = self._ref_sub[wy0:wy1, wx0:wx1]
        if pol == "dark":
            limit = cv2.addWeighted(refw, thr, refw, 0.0, 0.5 - 1e-4)
            mask = cv2.compare(win, limit, cv2.CMP_LT)
        else:
            limit = cv2.addWeighted(refw, thr, refw, 0.0, -0.5 + 1e-4)
            mask = cv2.compare(win, limit, cv2.CMP_GT)
        mask, perimeter, euler = self._clean(mask)
        cols = cv2.reduce(mask, 0, cv2.REDUCE_SUM, dtype=cv2.CV_32S).ravel()
        area = int(cols.sum())
        if area == 0:
            return seg
        if perimeter > 0:
            seg.blur_px = self._edge_width(win, refw, mask, bg, level, pol, perimeter)
            seg.area_corrected_px = area + math.pi * seg.blur_px**2 * euler
        rows = cv2.reduce(mask, 1, cv2.REDUCE_SUM, dtype=cv2.CV_32S).ravel()
        nzc, nzr = np.flatnonzero(cols), np.flatnonzero(rows)
        bx, bx1, by, by1 = int(nzc[0]), int(nzc[-1]) + 1, int(nzr[0]), int(nzr[-1]) + 1
        ox, oy = x + wx0, y + wy0
        seg.area_px = area
        seg.bbox = (ox + bx, oy + by, ox + bx1, oy + by1)
        seg.mask = mask[by:by1, bx:bx1]
        seg.centroid_x_px = ox + float(np.dot(cols, np.arange(cols.size))) / area
        seg.centroid_y_px = oy + float(np.dot(rows, np.arange(rows.size))) / area
        axis, sign = _DIRECTIONS[self.direction]
        x0b, y0b, x1b, y1b = seg.bbox
        lo, hi = (float(x0b), float(x1b - 1)) if axis == 0 else (float(y0b), float(y1b - 1))
        seg.lead_px, seg.trail_px = (hi, lo) if sign > 0 else (lo, hi)
        return seg

    @staticmethod
    def _edge_width(win, refw, mask, bg: float, level: float, pol: str, perimeter: float) -> float:
        """Gaussian blur sigma (px) of the contact edge from the areas at 25 % and 75 % of the contrast.

        Across a blurred straight edge the 25 % and 75 % level lines lie 2 x 0.674 sigma apart, so
        sigma = (A25 - A75) / (1.349 P) with P the perimeter; A25 is counted only within 3 px of the
        contact so that noise far from it does not count.
        """
        op = cv2.CMP_LT if pol == "dark" else cv2.CMP_GT
        off = 0.5 - 1e-4 if pol == "dark" else -0.5 + 1e-4
        a25 = cv2.compare(win, cv2.addWeighted(refw, bg + 0.25 * (level - bg), refw, 0.0, off), op)
        near = cv2.dilate(mask, np.ones((7, 7), np.uint8))
        n25 = cv2.countNonZero(cv2.bitwise_and(a25, a25, mask=near))
        n75 = cv2.countNonZero(cv2.compare(win, cv2.addWeighted(refw, bg + 0.75 * (level - bg), refw, 0.0, off), op))
        return max(0.0, (n25 - n75) / (1.349 * perimeter))

    def _clean(self, mask: np.ndarray) -> np.ndarray:
        """Optional opening, components under min_area_px dropped, holes under it filled.

        mask: uint8 0/255; returns (mask 0/1, perimeter of the kept boundaries in px, Euler number =
        kept components - kept holes).

        Components and holes come from one cv2.findContours pass (two-level hierarchy); their pixel
        counts are estimated from the contour (area + half the perimeter + 1) to decide, and the
        change is drawn with cv2.drawContours, so the common case (nothing to clean) costs little.
        """
        if self._kernel is not None:
            mask = cv2.morphologyEx(mask, cv2.MORPH_OPEN, self._kernel)
        out = cv2.threshold(mask, 0, 1, cv2.THRESH_BINARY)[1]
        contours, hier = cv2.findContours(out, cv2.RETR_CCOMP, cv2.CHAIN_APPROX_NONE)
        if not contours:
            return out, 0.0, 0
        small_fg, small_holes = [], []
        perimeter, euler = 0.0, 0
        for c, hh in zip(contours, hier[0], strict=True):
            if hh[3] < 0:  # an outer boundary
                if _pixel_area(c) < self.min_area_px:
                    small_fg.append(c)
                else:
                    perimeter += cv2.arcLength(c, True)
                    euler += 1
            elif _hole_area(c) < self.min_area_px:
                small_holes.append(c)
            else:
                perimeter += cv2.arcLength(c, True)
                euler -= 1
        if small_holes:
            cv2.drawContours(out, small_holes, -1, 1, thickness=cv2.FILLED)
        if small_fg:
            cv2.drawContours(out, small_fg, -1, 0, thickness=cv2.FILLED)
        return out, perimeter, euler


def _pixel_area(c: np.ndarray) -> float:
    """Pixels of a component from its outer contour through pixel centres: area + perimeter/2 + 1."""
    return cv2.contourArea(c) + 0.5 * cv2.arcLength(c, True) + 1.0


def _hole_area(c: np.ndarray) -> float:
    """Pixels of a hole from the contour of the foreground around it: area - perimeter/2 + 1."""
    return max(0.0, cv2.contourArea(c) - 0.5 * cv2.arcLength(c, True) + 1.0)


def segment(
    frame: np.ndarray,
    reference: np.ndarray,
    polarity: str = "auto",
    roi: tuple[int, int, int, int] | None = None,
    **params,
) -> Segmentation:
    """Segment the contact in ``frame`` against a ``reference`` frame without contact.

    frame, reference: grey images of the same size (uint8, uint16 or float); polarity: "auto",
    "dark" or "bright"; roi: (x, y, w, h) px; further parameters of :class:`Segmenter`.
    For many frames build one :class:`Segmenter` and call it (the reference is prepared once).
    """
    return Segmenter(reference, polarity=polarity, roi=roi, **params)(frame)


# ------------------------------------------------------------------------------ change maps
def change_overlay(
    frame: np.ndarray, current: np.ndarray, previous: np.ndarray, margin: int = 20, bbox=None
) -> np.ndarray:
    """An 8-bit BGR picture of the frame with the changed contact: red came into contact, blue left.

    frame: grey image; current, previous: boolean contact masks of the whole frame; the picture is
    cropped to ``bbox`` (x0, y0, x1, y1) grown by ``margin`` px, or to the union of both masks.
    """
    img = frame
    if img.dtype != np.uint8:
        img = (img.astype(np.float32) / 257.0).astype(np.uint8)
    if bbox is None:
        both = (current | previous).astype(np.uint8)
        if both.any():
            bx, by, bw, bh = cv2.boundingRect(both)
            bbox = (bx, by, bx + bw, by + bh)
        else:
            bbox = (0, 0, img.shape[1], img.shape[0])
    x0, y0, x1, y1 = bbox
    x0, y0 = max(0, x0 - margin), max(0, y0 - margin)
    x1, y1 = min(img.shape[1], x1 + margin), min(img.shape[0], y1 + margin)
    crop = cv2.cvtColor(img[y0:y1, x0:x1], cv2.COLOR_GRAY2BGR)
    cur, prev = current[y0:y1, x0:x1], previous[y0:y1, x0:x1]
    came, left = cur & ~prev, prev & ~cur
    crop[came] = (0, 0, 255)
    crop[left] = (255, 0, 0)
    cu8 = cur.view(np.uint8)
    edge = (cu8 > cv2.erode(cu8, np.ones((3, 3), np.uint8))).astype(bool)  # the contact's 1-px inner outline
    crop[edge & ~came & ~left] = (0, 190, 255)
    return crop


def change_snapshots(
    source: str | Path | Sequence[str | Path],
    frames: Sequence[int],
    reference: str | Path | np.ndarray | None = None,
    margin: int = 20,
    **params,
) -> list[np.ndarray]:
    """Fig. 3-style snapshots: frames ``frames`` (indices) against the first of them, on one crop.

    The first snapshot has no marks (it is the comparison base, as picture 1 in the seed's Fig. 3);
    each later one shows in red what came into contact since, in blue what left. reference: as in
    :func:`analyse_frames` (None: the first readable frame of the source); params: of
    :class:`Segmenter`. Reads the source once, streaming. Returns BGR images, one per readable index.
    """
    want = sorted(set(int(i) for i in frames))
    if not want:
        return []
    ref = None
    if isinstance(reference, np.ndarray):
        ref = _to_grey(reference)
    elif reference is not None:
        ref = read_image(reference)
    seg: Segmenter | None = Segmenter(ref, **params) if ref is not None else None
    picked: list[tuple[np.ndarray, np.ndarray]] = []
    for fr in iter_frames(source):
        if fr.index > want[-1]:
            break
        if fr.image is None:
            continue
        if seg is None:
            seg = Segmenter(fr.image, **params)
        if fr.index in want:
            try:
                img = seg.check(fr.image)
            except ValueError:
                continue
            picked.append((img, seg(img).full_mask(seg.shape)))
    if not picked:
        return []
    union = np.zeros(picked[0][1].shape, np.uint8)
    for _, m in picked:
        union |= m.view(np.uint8)
    if union.any():
        bx, by, bw, bh = cv2.boundingRect(union)
        box = (bx, by, bx + bw, by + bh)
    else:
        box = (0, 0, union.shape[1], union.shape[0])
    base = picked[0][1]
    return [change_overlay(img, m, base, margin=margin, bbox=box) for img, m in picked]


# ------------------------------------------------------------------------------- the whole run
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
    ok). Without ``px_per_mm`` every mm column is NaN.
    summary: counts, calibration, polarity, reference, thresholds (summary.json).
    overlays: paths of the change overlay PNGs written.
    """

    table: pd.DataFrame
    summary: dict
    overlays: list[Path] = field(default_factory=list)

    def save(self, out_dir: str | Path) -> list[Path]:
        """Write area.csv and summary.json into out_dir (atomically); returns their paths."""
        from contactlab.rundir import write_csv, write_json

        out = Path(out_dir)
        return [write_csv(out / "area.csv", self.table), write_json(out / "summary.json", self.summary)]


def _clock_times(clock: pd.DataFrame | str | Path, frame_col: str = "frame", t_col: str = "t_s") -> pd.Series:
    df = pd.read_csv(clock) if not isinstance(clock, pd.DataFrame) else clock
    missing = [c for c in (frame_col, t_col) if c not in df.columns]
    if missing:
        raise InputError(
            f"--clock: column(s) {', '.join(missing)} not found; columns found: {', '.join(map(str, df.columns))}"
        )
    d = df[[frame_col, t_col]].dropna()
    return d.groupby(frame_col)[t_col].first()


def analyse_frames(
    source: str | Path | Sequence[str | Path],
    px_per_mm: float | None = None,
    reference: str | Path | np.ndarray | None = None,
    polarity: str = "auto",
    interval: float | None = None,
    t0: float = 0.0,
    time_from: str = "auto",
    clock: pd.DataFrame | str | Path | None = None,
    roi: tuple[int, int, int, int] | None = None,
    base_frame: int | None = None,
    direction: str = "+x",
    reference_frames: int = 8,
    changes_dir: str | Path | None = None,
    changes_every: int = 10,
    min_area_px: int = 30,
    k_sigma: float = 6.0,
    min_contrast: float = 0.04,
    open_px: int = 0,
    downsample: int = 4,
    threaded: bool = True,
    progress: bool = False,
    max_frames: int | None = None,
) -> FramesResult:
    """Measure the contact in every frame of ``source``; see the module docstring.

    source: video file, image folder, glob or list of paths; px_per_mm: calibration (None: mm
    columns are NaN); reference: image file or array without contact (None: the mean of the first
    ``reference_frames`` frames before the first contact); interval: s between frames;
    time_from: "auto" (interval, else clock, else the video's clock, else the file-name numbers),
    "interval", "name" (the last number in the file name, in s), "video", "clock" (``clock``: a
    force log with columns frame, t_s giving each frame number's time), "index"; t0: s added;
    base_frame: compare every frame with this frame (index) instead of the previous ok frame;
    changes_dir: where to write overlay PNGs (every ``changes_every`` ok frames, 0 = none).
    Returns a :class:`FramesResult`.
    """
    if time_from not in ("auto", "interval", "name", "video", "clock", "index"):
        raise InputError(f"--time-from {time_from}: must be auto, interval, name, video, clock or index")
    if px_per_mm is not None and not px_per_mm > 0:
        raise InputError(f"--px-per-mm {px_per_mm}: must be > 0")
    if interval is not None and not interval > 0:
        raise InputError(f"--interval {interval}: must be > 0")
    if time_from == "interval" and interval is None:
        raise InputError("--time-from interval needs --interval SECONDS")
    if time_from == "clock" and clock is None:
        raise InputError("--time-from clock needs --clock FORCES.csv (with columns frame, t_s)")
    clock_t = _clock_times(clock) if clock is not None else None
    frames = iter_frames(source)
    if threaded:
        frames = _threaded(frames)
    ref_img: np.ndarray | None = None
    ref_desc = "auto"
    if reference is not None:
        if isinstance(reference, np.ndarray):
            ref_img, ref_desc = _to_grey(reference), "array"
        else:
            try:
                ref_img = read_image(reference)
            except OSError as exc:
                raise InputError(f"--reference {reference}: {exc}") from exc
            ref_desc = str(reference)
    scale = 1.0 / px_per_mm if px_per_mm else math.nan
    seg_kw = dict(
        polarity=polarity, roi=roi, k_sigma=k_sigma, min_contrast=min_contrast, min_area_px=min_area_px,
        open_px=open_px, downsample=downsample, direction=direction,
    )  # fmt: skip
    segmenter = Segmenter(ref_img, **seg_kw) if ref_img is not None else None
    ref_sum: np.ndarray | None = None
    ref_n = 0
    contact_seen = False
    locked_pol: str | None = None if polarity == "auto" else polarity
    prev_mask: np.ndarray | None = None
    prev_bbox: tuple[int, int, int, int] | None = None
    base_mask: np.ndarray | None = None
    overlays: list[Path] = []
    rows: list[tuple] = []
    n_ok_seen = 0
    bar = None
    if progress:
        from contactlab.progress import progress as _progress

        bar = _progress(total=None, desc="frames")
    chg = Path(changes_dir) if changes_dir is not None else None
    for fr in frames:
        if max_frames is not None and fr.index >= max_frames:
            break
        t = _frame_time(fr, time_from, interval, t0, clock_t)
        img = fr.image
        err = fr.error
        if img is not None and segmenter is None:
            segmenter = Segmenter(img, **seg_kw)
            ref_sum, ref_n = img.astype(np.float64), 1
            ref_desc = f"auto: frame {fr.index}"
        seg = None
        if img is not None:
            try:
                seg = segmenter(img, polarity=locked_pol)
            except ValueError as exc:
                if reference is not None and n_ok_seen == 0 and not any(r[4] for r in rows):
                    raise InputError(f"--reference {ref_desc}: {exc} (the first readable frame, {fr.name})") from exc
                err, seg = str(exc), None
        if seg is None:
            rows.append((fr.index, t, math.nan, math.nan, False, fr.name) + (math.nan,) * 16 + (err or "unreadable",))
            if bar is not None:
                bar.update(1)
            continue
        n_ok_seen += 1
        if seg.area_px > 0 and not contact_seen:
            contact_seen = True
        elif seg.area_px == 0 and not contact_seen and reference is None and ref_n < reference_frames and ref_n > 0:
            if fr.index > 0 and ref_sum is not None:  # refine the automatic reference with pre-contact frames
                ref_sum += img
                ref_n += 1
                segmenter = Segmenter(np.rint(ref_sum / ref_n).astype(segmenter.reference.dtype), **seg_kw)
                ref_desc = f"auto: mean of {ref_n} frames before contact"
        if locked_pol is None and seg.polarity is not None and seg.area_px >= 10 * min_area_px:
            locked_pol = seg.polarity
        shape = segmenter.shape
        if prev_mask is None:
            prev_mask = np.zeros(shape, dtype=bool)
        cur_bbox = seg.bbox if seg.area_px > 0 else None
        against = base_mask if base_mask is not None else prev_mask
        came, left = _changes(seg, against, cur_bbox, prev_bbox if base_mask is None else None)
        write_overlay = chg is not None and changes_every > 0 and (n_ok_seen - 1) % changes_every == 0
        cur_full = None
        if write_overlay or base_frame is not None:
            cur_full = seg.full_mask(shape)
        if write_overlay and cur_full is not None:
            from contactlab.rundir import atomic_path

            pic = change_overlay(img if img.shape == shape else segmenter.check(img), cur_full, against)
            target = chg / f"change_{fr.index:06d}.png"
            with atomic_path(target) as tmp:
                cv2.imwrite(str(tmp), pic)
            overlays.append(target)
        if base_frame is not None and fr.index == base_frame:
            base_mask = cur_full.copy()
        # update the previous mask in place: clear the old box, write the new one
        if base_mask is None or base_frame is None:
            if prev_bbox is not None:
                x0, y0, x1, y1 = prev_bbox
                prev_mask[y0:y1, x0:x1] = False
            if seg.mask is not None:
                x0, y0, x1, y1 = seg.bbox
                prev_mask[y0:y1, x0:x1] = seg.mask.astype(bool)
            prev_bbox = cur_bbox
        a = seg.area_px
        ac = seg.area_corrected_px if a > 0 else 0.0
        rows.append(
            (
                fr.index, t, a, a * scale**2, True, fr.name, seg.centroid_x_px * scale, seg.centroid_y_px * scale,
                math.sqrt(a / math.pi) * scale, seg.lead_px * scale, seg.trail_px * scale, came, left,
                came * scale**2, left * scale**2, seg.centroid_x_px, seg.centroid_y_px, seg.lead_px, seg.trail_px,
                seg.blur_px, ac, ac * scale**2, err,
            )
        )  # fmt: skip
        if bar is not None:
            bar.update(1)
    if bar is not None:
        bar.close()
    table = pd.DataFrame(rows, columns=AREA_COLUMNS)
    if not table.empty:
        table["ok"] = table["ok"].astype(bool)
    bad = table.loc[~table["ok"]] if not table.empty else table
    summary = {
        "source": str(source) if not isinstance(source, (list, tuple)) else f"{len(source)} files",
        "frames": int(len(table)),
        "frames_ok": int(table["ok"].sum()) if not table.empty else 0,
        "frames_bad": int(len(bad)),
        "bad_frames": [{"frame": int(r.frame), "name": r.name, "error": r.error} for r in bad.itertuples()][:1000],
        "frames_with_contact": int((table["area_px"] > 0).sum()) if not table.empty else 0,
        "px_per_mm": px_per_mm,
        "polarity": locked_pol,
        "reference": ref_desc,
        "roi": list(roi) if roi is not None else None,
        "direction": direction,
        "base_frame": base_frame,
        "time_from": time_from,
        "interval_s": interval,
        "area_max_px": float(table["area_px"].max()) if table["ok"].any() else math.nan,
        "area_max_mm2": float(table["area_mm2"].max()) if table["ok"].any() else math.nan,
        "t_first_contact_s": float(table.loc[table["area_px"] > 0, "t_s"].iloc[0])
        if (table["area_px"] > 0).any()
        else math.nan,
        "overlays": len(overlays),
    }
    return FramesResult(table, summary, overlays)


def _changes(seg: Segmentation, against: np.ndarray, cur_bbox, prev_bbox) -> tuple[int, int]:
    """Pixels that came into contact and left it, against a full-frame boolean mask."""
    boxes = [b for b in (cur_bbox, prev_bbox) if b is not None]
    if not boxes and not against.any():
        return 0, 0
    if prev_bbox is None and against.any() and cur_bbox is None:
        return 0, int(np.count_nonzero(against))
    if prev_bbox is None and against.any():  # base frame: its whole extent
        ys, xs = np.nonzero(against.any(axis=1))[0], np.nonzero(against.any(axis=0))[0]
        boxes.append((int(xs[0]), int(ys[0]), int(xs[-1]) + 1, int(ys[-1]) + 1))
    x0 = min(b[0] for b in boxes)
    y0 = min(b[1] for b in boxes)
    x1 = max(b[2] for b in boxes)
    y1 = max(b[3] for b in boxes)
    old = against[y0:y1, x0:x1]
    cur = np.zeros_like(old)
    if seg.mask is not None:
        bx0, by0, bx1, by1 = seg.bbox
        cur[by0 - y0 : by1 - y0, bx0 - x0 : bx1 - x0] = seg.mask.astype(bool)
    came = int(np.count_nonzero(cur & ~old))
    left = int(np.count_nonzero(old & ~cur))
    return came, left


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


def measure_frames(source: str | Path | Sequence[str | Path], **kwargs) -> pd.DataFrame:
    """Contact area per frame as a DataFrame (area.csv columns); keywords of :func:`analyse_frames`.

    The summary is in ``df.attrs["summary"]``.
    """
    res = analyse_frames(source, **kwargs)
    df = res.table
    df.attrs["summary"] = res.summary
    return df
