"""Segmentation of the contact in one frame against a reference frame without contact.

1. Flat-field: the ratio of the frame to the reference removes vignetting and dust.
2. Robust threshold of the ratio: the background level and noise from the median and MAD of a
   downsampled ratio image, candidate contact pixels beyond ``k_sigma`` noise and
   ``min_contrast``, the contact level from their core, and the final threshold halfway between
   background and contact level, applied at full resolution only inside the candidate's bounding
   box (so the area is an exact full-resolution pixel count, at a fraction of the cost).
3. Clean-up: an optional morphological opening (cv2), components smaller than ``min_area_px``
   dropped, holes smaller than ``min_area_px`` filled; the contact is the union of the remaining
   components inside the optional ROI.

Coordinates: x to the right, y down, in pixels from the top-left pixel centre.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import cv2
import numpy as np

from analysis.frames.options import OptionError
from analysis.frames.read import to_grey

__all__ = ["DIRECTIONS", "Segmentation", "Segmenter", "segment"]

#: sliding direction -> (axis: 0 = x, 1 = y; sign)
DIRECTIONS = {"+x": (0, 1), "-x": (0, -1), "+y": (1, 1), "-y": (1, -1)}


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
            raise OptionError("polarity", self.polarity, "must be auto, bright or dark")
        if self.direction not in DIRECTIONS:
            raise OptionError("direction", self.direction, f"must be one of {', '.join(DIRECTIONS)}")
        ref = to_grey(np.asarray(self.reference))
        self.reference = ref
        rows, cols = ref.shape
        if self.roi is None:
            self._roi = (0, 0, cols, rows)
        else:
            x, y, w, h = (int(v) for v in self.roi)
            if w <= 0 or h <= 0 or x < 0 or y < 0 or x + w > cols or y + h > rows:
                raise OptionError("roi", f"{x},{y},{w},{h}", f"must lie inside the {cols}x{rows} frame (x,y,w,h)")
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
        img = to_grey(np.asarray(frame))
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
        axis, sign = DIRECTIONS[self.direction]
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
