"""Segmentation of the contact in one frame against a reference frame without contact.

1. Flat-field: the ratio of the frame to the reference removes vignetting and fixed dust. The ratio
   is formed on block means of ``downsample`` x ``downsample`` pixels (the denoising scale: a block
   mean has 1/downsample of a pixel's noise), and divided by the frame's light field against the
   reference (:mod:`analysis.frames.light`: brightness and tilt, fitted outside the contact), so a
   flickering lamp or a drifting gradient is neither contact nor a change of it.
2. Two-class threshold of the normalised ratio: the background level and its noise from the median
   and MAD of the block means, candidate contact blocks beyond ``k_sigma`` noise sigmas and
   ``min_contrast``, the contact level from their core, and the threshold halfway between
   background and contact level. The threshold thus adapts to the video's own contrast and noise,
   and specks of high contrast (a few blocks) barely move the medians it comes from.
3. The edge at full resolution: the halfway test is applied to every pixel of a window around the
   candidates (an exact full-resolution pixel count). Where the per-pixel contrast-to-noise ratio
   (CNR = contrast / the noise of one pixel) is below ``BAND_CNR``, single pixels are too noisy to
   decide away from the edge: the contact is then the thresholded block image, and only a band of
   blocks along its edge is decided pixel by pixel (on 3 x 3 means), so the edge stays where it is
   whatever the denoising scale (the halfway test errs as often inwards as outwards; the 3 x 3 mean
   moves a boundary in by 1/(3 r), pi 2/3 px^2 of area per boundary).
4. Clean-up: an optional morphological opening, components smaller than ``min_area_px`` dropped and
   holes smaller than it filled; specks (up to ``speck_px``, default :data:`SPECK_PX`) beside a
   larger main contact are dust and dropped whatever their contrast (beside a speck-sized main one,
   those of more than twice its contrast), and holes up to ``speck_px`` of the opposite contrast
   (dust inside the contact) are filled. The contact is the union of the remaining components
   inside the optional ROI. The polarity ("auto") is that of the largest candidate region, so
   dust of one sign never outweighs a contact of the other.
5. Quality: a spot whose per-pixel CNR is below ``min_cnr``, whose level lies within two noise gaps
   of the background, or whose level comes from a core of few scattered blocks at a noisy edge, is
   measured but flagged ``low_cnr`` (the noise picked its candidates: level and area are biased);
   one visible only at 4 x ``downsample`` (too faint to find at the denoising scale) is flagged
   with area 0.

Coordinates: x to the right, y down, in pixels from the top-left pixel centre.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import cv2
import numpy as np

from analysis.frames.light import LIGHT_MODELS, LightField, _median, fit_light, plane_design
from analysis.frames.options import OptionError
from analysis.frames.read import to_grey

__all__ = ["DIRECTIONS", "QUALITIES", "BAND_CNR", "SPECK_PX", "Segmentation", "Segmenter", "segment"]

#: sliding direction -> (axis: 0 = x, 1 = y; sign)
DIRECTIONS = {"+x": (0, 1), "-x": (0, -1), "+y": (1, 1), "-y": (1, -1)}

#: values of Segmentation.quality: "good", "low_cnr" (the spot's contrast-to-noise ratio is too low to
#: trust), or "uncertain" (set by the frames driver: not where, or not the size, the contact was before)
QUALITIES = ("good", "low_cnr", "uncertain")

#: the default largest speck of dust (px): a disc of 22 px across (dust on the glass is a few to ~15 px
#: across, more where blurred); a component up to this size beside a larger one is dust, never contact
SPECK_PX = 400

#: below this per-pixel CNR only a band along the edge is decided pixel by pixel (a pixel errs with
#: probability Phi(-CNR / 2): 0.13 % at 6)
BAND_CNR = 6.0


@dataclass
class Segmentation:
    """The contact found in one frame (pixels; x right, y down).

    area_px: contact pixel count; bbox: (x0, y0, x1, y1), half-open, of ``mask`` in frame
    coordinates; mask: uint8 0/1 sub-image of the contact inside bbox (None without contact);
    centroid_x_px, centroid_y_px: NaN without contact; lead_px, trail_px: the extreme contact pixel
    coordinates along the sliding direction (lead = furthest ahead); polarity: "dark" or "bright"
    (None when undecided); level: contact level of the normalised ratio image; threshold: the ratio
    threshold used; background: background level of the normalised ratio (about 1); noise: its
    robust sigma at the denoising scale; noise_px: the same for one pixel (noise x downsample);
    contrast: |level - background| (relative); cnr: contrast / noise_px, the per-pixel
    contrast-to-noise ratio (NaN without contact); quality: "good" or "low_cnr" (cnr below the
    segmenter's min_cnr, or a spot too faint to find at the denoising scale); brightness: the
    frame's light against the reference at the region's centre (1 = the same); light_tilt: the
    relative change of the fitted light field across the region; blur_px: Gaussian sigma of the edge
    estimated from the 25 %/75 % level lines; area_corrected_px: area + pi blur_px^2 (components -
    holes), the first-order correction of the half-level line's shift towards the centre of
    curvature under blur (total curvature 2 pi per closed boundary), so small blurred spots do not
    read low.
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
    noise_px: float = math.nan
    contrast: float = math.nan
    cnr: float = math.nan
    quality: str = "good"
    brightness: float = math.nan
    light_tilt: float = math.nan
    blur_px: float = math.nan
    area_corrected_px: float = math.nan

    def cleared(self) -> Segmentation:
        """The same frame without contact: the background's figures kept, the contact's emptied."""
        keep = ("background", "noise", "noise_px", "brightness", "light_tilt")
        return Segmentation(**{k: getattr(self, k) for k in keep})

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
    roi: (x, y, w, h) pixels, None = whole frame; k_sigma: candidate blocks deviate from the
    background by more than k_sigma robust noise sigmas of the block-mean ratio and by more than
    min_contrast (relative); min_area_px: smallest contact component and largest hole filled (px);
    open_px: radius (px) of a morphological opening (0 = none, the default: on blurred small
    spots an opening costs about 0.3 % of the area); downsample: block size (px) of the denoising
    scale; direction: sliding direction "+x", "-x", "+y", "-y" for the leading/trailing edges;
    light: light model of each frame against the reference, "plane" (brightness and tilt),
    "gain" (brightness) or "none"; min_cnr: per-pixel contrast-to-noise ratio below which a frame
    is flagged ``low_cnr``; speck_px: largest speck of dust (px), dropped beside a larger contact and
    filled inside one (None: the larger of :data:`SPECK_PX` and 4 x min_area_px).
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
    light: str = "plane"
    min_cnr: float = 1.0
    speck_px: int | None = None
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
        if self.light not in LIGHT_MODELS:
            raise OptionError("light", self.light, f"must be one of {', '.join(LIGHT_MODELS)}")
        if not int(self.downsample) >= 1:
            raise OptionError("downsample", self.downsample, "must be >= 1")
        if not self.min_cnr >= 0:
            raise OptionError("min_cnr", self.min_cnr, "must be >= 0")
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
        self._f = f = max(1, min(int(self.downsample), w, h))
        self._ref_sub = np.ascontiguousarray(ref[y : y + h, x : x + w])
        self._ref_low = np.maximum(self._low(self._ref_sub), 0.5)
        self._inv_low = (1.0 / self._ref_low).astype(np.float32)
        # the block means are whole grey levels: their rounding (sigma 1/sqrt(12), frame and reference)
        # is the least noise a ratio can have, also where compression leaves most blocks unchanged
        self._noise_floor = 0.29 * math.sqrt(2.0) / max(1.0, float(np.median(self._ref_low)))
        h4, w4 = self._ref_low.shape
        # px coordinates (region) of the block centres, and of the coarse light-fit grid (about 30 rows)
        self._xs_low = np.arange(w4, dtype=np.float32) * f + (f - 1) / 2.0
        self._ys_low = np.arange(h4, dtype=np.float32) * f + (f - 1) / 2.0
        self._coarse = max(1, min(h4, w4) // 30)
        c = self._coarse
        self._xs_c = np.arange(w4 // c, dtype=np.float32) * (f * c) + (f * c - 1) / 2.0
        self._ys_c = np.arange(h4 // c, dtype=np.float32) * (f * c) + (f * c - 1) / 2.0
        self._design = plane_design(self._xs_c, self._ys_c, w, h)
        self._speck = int(self.speck_px) if self.speck_px is not None else max(SPECK_PX, 4 * int(self.min_area_px))
        r = int(self.open_px)
        self._kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * r + 1, 2 * r + 1)) if r > 0 else None

    @property
    def speck_limit(self) -> int:
        """The largest speck of dust (px): ``speck_px``, or its default, the larger of :data:`SPECK_PX` and
        4 x min_area_px."""
        return self._speck

    @property
    def shape(self) -> tuple[int, int]:
        return self.reference.shape  # type: ignore[return-value]

    def _low(self, img: np.ndarray) -> np.ndarray:
        """Block means of f x f pixels (float32); a partial block at the right or bottom is left out."""
        f = self._f
        h, w = img.shape
        h4, w4 = max(1, h // f), max(1, w // f)
        if f <= 1:
            return img.astype(np.float32)
        img = img[: h4 * f, : w4 * f]
        if f & (f - 1) == 0:  # halving with INTER_LINEAR is an exact 2 x 2 mean and much faster than INTER_AREA
            while img.shape[0] > h4:
                img = cv2.resize(img, (img.shape[1] // 2, img.shape[0] // 2), interpolation=cv2.INTER_LINEAR)
            return img.astype(np.float32)
        return cv2.resize(img, (w4, h4), interpolation=cv2.INTER_AREA).astype(np.float32)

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

    def ratio(self, frame: np.ndarray) -> tuple[np.ndarray, LightField]:
        """The block-mean ratio frame / reference of the region, divided by the fitted light field."""
        x, y, w, h = self._roi
        sub = self.check(frame)[y : y + h, x : x + w]
        ratio = self._low(sub)
        cv2.multiply(ratio, self._inv_low, dst=ratio)
        light = self._fit_light(ratio)
        self._normalise(ratio, light)
        return ratio, light

    def _fit_light(self, ratio: np.ndarray, near: tuple[int, int, int, int] | None = None) -> LightField:
        x, y, w, h = self._roi
        c = self._coarse
        if c > 1:
            hc, wc = ratio.shape[0] // c, ratio.shape[1] // c
            coarse = cv2.resize(ratio[: hc * c, : wc * c], (wc, hc), interpolation=cv2.INTER_AREA)
        else:
            coarse = ratio
        exclude = None
        if near is not None:
            hc, wc = coarse.shape
            exclude = cv2.resize(near[: hc * c, : wc * c], (wc, hc), interpolation=cv2.INTER_AREA) > 0
        return fit_light(coarse, self._xs_c, self._ys_c, w, h, self.light, self._design, exclude)

    def _near_blocks(self, previous: Segmentation | None) -> np.ndarray | None:
        """Where the contact of the frame before was, grown by 3 blocks and 5 % of its size each side (where
        this frame's contact may reach): a uint8 0/1 image of blocks, or None."""
        if previous is None or previous.mask is None or previous.area_px == 0:
            return None
        x, y, w, h = self._roi
        f = self._f
        h4, w4 = max(1, h // f), max(1, w // f)
        x0, y0, x1, y1 = previous.bbox
        bx0, by0 = (x0 - x) // f, (y0 - y) // f
        bw, bh = max(1, -(-(x1 - x0) // f)), max(1, -(-(y1 - y0) // f))
        small = cv2.resize(previous.mask, (bw, bh), interpolation=cv2.INTER_AREA)
        grow = 3 + int(0.05 * max(bw, bh))
        out = np.zeros((h4 + 2 * grow + bh, w4 + 2 * grow + bw), np.uint8)
        oy, ox = by0 + grow, bx0 + grow
        if oy < 0 or ox < 0 or oy >= h4 + grow or ox >= w4 + grow:
            return None
        out[oy : oy + bh, ox : ox + bw] = small > 0
        out = cv2.dilate(out, cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * grow + 1, 2 * grow + 1)))
        return np.ascontiguousarray(out[grow : grow + h4, grow : grow + w4])

    def _normalise(self, ratio: np.ndarray, light: LightField) -> None:
        if light.flat:
            cv2.multiply(ratio, 1.0 / light.gain, dst=ratio)
        else:
            cv2.divide(ratio, light.on_grid(self._xs_low, self._ys_low), dst=ratio)

    def __call__(
        self,
        frame: np.ndarray,
        polarity: str | None = None,
        contrast_hint: float | None = None,
        previous: Segmentation | None = None,
    ) -> Segmentation:
        """Segment one frame (same size as the reference); see :func:`segment`.

        polarity: overrides the segmenter's; contrast_hint: the contact's usual contrast (relative,
        from earlier frames): a speck of more than twice it is dropped even where it is the largest
        component (a frame without contact but with dust); previous: the contact of the frame
        before, left out of the light fit and of the background's statistics (with a margin where
        it may have grown).
        """
        img = self.check(frame)
        pol = polarity or self.polarity
        x, y, w, h = self._roi
        sub = img[y : y + h, x : x + w]
        f = self._f
        ratio = self._low(sub)
        cv2.multiply(ratio, self._inv_low, dst=ratio)
        near = self._near_blocks(previous)
        light = self._fit_light(ratio, near)
        self._normalise(ratio, light)
        step = max(1, int(math.sqrt(ratio.size / 4000)))
        free = None if near is None else near[::step, ::step] == 0
        if free is not None and free.sum() >= 0.25 * free.size:
            sample = ratio[::step, ::step][free]
        else:
            sample = ratio[::step, ::step].ravel()
        bg = _median(sample)
        noise = max(1.4826 * _median(np.abs(sample - bg)), self._noise_floor)
        base = Segmentation(background=bg, noise=noise, noise_px=noise * f, brightness=light.gain,
                            light_tilt=light.tilt)  # fmt: skip
        seg = Segmentation(**vars(base))
        gap = max(self.k_sigma * noise, self.min_contrast * bg)
        noise_det = noise  # the noise of the image the candidates come from
        found = self._candidates(ratio, ratio, bg, gap, pol, (3,))
        # marginal: a level within two gaps, a speck, or a large candidate of scattered blocks (noise)
        marginal = (
            found is None
            or abs(found[2] - bg) < 2.0 * gap
            or found[3] <= self._speck
            or (found[3] >= 16 * f * f and found[4] < 0.3)
        )
        if marginal and min(ratio.shape) >= 8:
            # none, marginal or speck-sized at the block scale: candidates on the block ratio smoothed by one block
            # (its noise measured there), where a contact of low contrast stands out and a speck is diluted
            smooth = cv2.GaussianBlur(ratio, (5, 5), 1.0)
            noise_s = max(1.4826 * _median(np.abs(smooth[::step, ::step].ravel() - bg)), self._noise_floor / 4)
            gap_s = max(self.k_sigma * noise_s, self.min_contrast * bg)
            found_s = self._candidates(smooth, ratio, bg, gap_s, pol, (5, 3))
            if found_s is not None:
                found, gap, noise_det = found_s, gap_s, noise_s
        if found is None:
            return self._faint(base, ratio, pol, gap)
        pol, (lx0, ly0, lx1, ly1), level = found[:3]
        seg.polarity = pol
        thr = 0.5 * (bg + level)
        seg.level, seg.threshold = level, thr
        seg.contrast = abs(level - bg)
        seg.cnr = seg.contrast / seg.noise_px
        # a level within two noise gaps of the background comes from candidates the noise picked out of
        # a fainter spot: biased, and so is the area
        # so is one from a core of few blocks (below 30 % of the candidate's) where pixels are noisy
        scattered = found[4] < 0.3 and seg.cnr < BAND_CNR
        # ... unless the candidate is a large, solid region: thousands of blocks fix its level
        solid = found[3] >= 10 * self._speck and found[4] >= 0.5
        near_bg = seg.contrast < 2.0 * self.k_sigma * noise_det and not solid
        if seg.cnr < self.min_cnr or near_bg or scattered:
            seg.quality = "low_cnr"
        band = seg.cnr < BAND_CNR and f > 1
        # full-resolution window: the kept candidates' blocks plus a margin of 3 blocks, aligned to blocks
        h4, w4 = ratio.shape
        bx0, by0 = max(0, lx0 - 3), max(0, ly0 - 3)
        bx1, by1 = min(w4, lx1 + 3), min(h4, ly1 + 3)
        wx0, wy0 = bx0 * f, by0 * f
        wx1 = w if bx1 == w4 else bx1 * f
        wy1 = h if by1 == h4 else by1 * f
        win = sub[wy0:wy1, wx0:wx1]
        refw = self._ref_sub[wy0:wy1, wx0:wx1]
        scale = self._window_light(light, wx0, wy0, wx1, wy1, seg.contrast)
        if band:
            # pixels decided on their 3 x 3 mean: a third of the noise, and the edge moves in by only
            # sigma^2 / (2 r) with sigma^2 = 2/3 px^2 (pi 2/3 px^2 of area per boundary)
            win, refw = cv2.blur(win, (3, 3)), cv2.blur(refw, (3, 3))
        window = _Window(win, refw, scale)
        mask = window.beyond(thr, pol)
        if band:
            mask = self._band(mask, ratio[by0:by1, bx0:bx1], thr, pol, win.shape)
        gap_px = max(0.5 * seg.contrast, gap)
        speck_level = level if contrast_hint is None else bg + math.copysign(contrast_hint, level - bg)
        mask, perimeter, euler = self._clean(mask, window, bg, level, gap_px, speck_level, contrast_hint is not None)
        cols = cv2.reduce(mask, 0, cv2.REDUCE_SUM, dtype=cv2.CV_32S).ravel()
        area = int(cols.sum())
        if area == 0:  # only specks: no contact, unless a faint one shows at a coarser scale
            return self._faint(base, ratio, polarity or self.polarity, gap)
        if area <= self._speck and contrast_hint is None:  # a speck or a small contact, or dust beside a faint one
            faint = self._faint(base, ratio, polarity or self.polarity, gap)
            if faint.quality == "low_cnr":
                return faint
        if perimeter > 0:
            seg.blur_px = self._edge_width(window, mask, bg, level, pol, perimeter)
            if band:  # the 3 x 3 mean adds its variance, 2/3 px^2, to the edge's
                seg.blur_px = math.sqrt(max(0.0, seg.blur_px**2 - 2.0 / 3.0))
            seg.area_corrected_px = area + math.pi * seg.blur_px**2 * euler
        rows = cv2.reduce(mask, 1, cv2.REDUCE_SUM, dtype=cv2.CV_32S).ravel()
        nzc, nzr = np.flatnonzero(cols), np.flatnonzero(rows)
        bx, bx1_, by, by1_ = int(nzc[0]), int(nzc[-1]) + 1, int(nzr[0]), int(nzr[-1]) + 1
        ox, oy = x + wx0, y + wy0
        seg.area_px = area
        seg.bbox = (ox + bx, oy + by, ox + bx1_, oy + by1_)
        seg.mask = mask[by:by1_, bx:bx1_]
        seg.centroid_x_px = ox + float(np.dot(cols, np.arange(cols.size))) / area
        seg.centroid_y_px = oy + float(np.dot(rows, np.arange(rows.size))) / area
        axis, sign = DIRECTIONS[self.direction]
        x0b, y0b, x1b, y1b = seg.bbox
        lo, hi = (float(x0b), float(x1b - 1)) if axis == 0 else (float(y0b), float(y1b - 1))
        seg.lead_px, seg.trail_px = (hi, lo) if sign > 0 else (lo, hi)
        return seg

    def _candidates(
        self, detect: np.ndarray, ratio: np.ndarray, bg: float, gap: float, pol: str, erosions: tuple[int, ...]
    ) -> tuple[str, tuple[int, int, int, int], float, float, float] | None:
        """Candidate contact blocks of ``detect`` beyond bg +- gap: (polarity, their bounding box in
        blocks (x0, y0, x1, y1), the contact level, the largest candidate's area in px, the share of
        its blocks in its core) or None.

        The level is the median ratio of the core of the largest candidate (the candidate eroded by the
        first of ``erosions`` (block kernels) that leaves 3 blocks): specks elsewhere do not move it and
        those inside it are too few to; a spot only a few blocks wide gives its most extreme block.
        """
        f = self._f
        min_low = max(1.0, self.min_area_px / (f * f) * 0.5)
        dark = cv2.compare(detect, bg - gap, cv2.CMP_LT) if pol in ("auto", "dark") else None
        bright = cv2.compare(detect, bg + gap, cv2.CMP_GT) if pol in ("auto", "bright") else None
        if pol == "auto":
            n_dark, n_bright = cv2.countNonZero(dark), cv2.countNonZero(bright)
            if max(n_dark, n_bright) < min_low:
                return None
            # the polarity of the largest region, not of the most blocks: many specks of one sign do
            # not outweigh one contact of the other
            sides = [(self._largest(m, min_low), p) for m, p in ((dark, "dark"), (bright, "bright"))]
            pol = max(sides)[1] if max(sides)[0] > 0 else ("dark" if n_dark >= n_bright else "bright")
        cand = dark if pol == "dark" else bright
        contours, _ = cv2.findContours(cand, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
        areas = [_pixel_area(c) for c in contours]
        kept = [i for i, a in enumerate(areas) if a >= min_low]
        if not kept:
            return None
        boxes = [cv2.boundingRect(contours[i]) for i in kept]
        main = max(range(len(kept)), key=lambda j: areas[kept[j]])
        mx, my, mw, mh = boxes[main]
        main_px = areas[kept[main]] * f * f
        cw = cand[my : my + mh, mx : mx + mw]
        rw = ratio[my : my + mh, mx : mx + mw]
        level, solid = math.nan, 0.0
        for k in erosions:
            core = cv2.erode(cw, np.ones((k, k), np.uint8), borderType=cv2.BORDER_CONSTANT, borderValue=0)
            vals = rw[core > 0]
            if vals.size >= 3:
                solid = vals.size / max(1.0, main_px / (f * f))
                level = _median(vals[:: max(1, vals.size // 4000)])
                break
        if math.isnan(level):
            vals = rw[cw > 0]
            level = float(vals.min() if pol == "dark" else vals.max())
        # the window leaves out specks: speck-sized candidates with a block more than twice the contrast
        # (their pixels would be dropped as specks; a window over the whole frame would cost a lot)
        # and every speck-sized candidate beside a main one larger than a speck (it is dust, whatever its contrast)
        far = 2.0 * abs(level - bg)
        inside = []
        for j, (bx, by, bw, bh) in enumerate(boxes):
            if j != main and areas[kept[j]] * f * f <= self._speck:
                if main_px > self._speck:
                    continue
                part = ratio[by : by + bh, bx : bx + bw]
                extreme = float(part.min() if pol == "dark" else part.max())
                if abs(extreme - bg) > far:
                    continue
            inside.append((bx, by, bw, bh))
        box = (min(b[0] for b in inside), min(b[1] for b in inside), max(b[0] + b[2] for b in inside),
               max(b[1] + b[3] for b in inside))  # fmt: skip
        return pol, box, level, main_px, solid

    @staticmethod
    def _largest(cand: np.ndarray, min_low: float) -> float:
        """Blocks of the largest component of a candidate image (0 when none has ``min_low``)."""
        contours, _ = cv2.findContours(cand, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
        best = max((_pixel_area(c) for c in contours), default=0.0)
        return best if best >= min_low else 0.0

    def _faint(self, seg: Segmentation, ratio: np.ndarray, pol: str, clip: float) -> Segmentation:
        """No contact at the denoising scale: look at 4 x that scale for a spot too faint to measure.

        The block ratio is first clipped to background +- ``clip`` so that specks do not add up.
        Found: the frame is flagged ``low_cnr`` with its estimated contrast (area 0); else it has no contact.
        """
        h4, w4 = ratio.shape
        if min(h4, w4) < 16:
            return seg
        hc, wc = h4 // 4, w4 // 4
        bg0 = seg.background
        clipped = np.clip(ratio[: hc * 4, : wc * 4], bg0 - clip, bg0 + clip)
        coarse = cv2.resize(clipped, (wc, hc), interpolation=cv2.INTER_AREA)
        coarse = cv2.GaussianBlur(coarse, (0, 0), 1.0)
        bg = float(np.median(coarse))
        noise = 1.4826 * float(np.median(np.abs(coarse - bg))) + 1e-6
        gap = max(min(self.k_sigma, 5.0) * noise, 0.25 * self.min_contrast * bg)
        # a spot: at least a few coarse blocks (each 4 f x 4 f px) beyond the gap
        need = max(3.0, 10.0 * self.min_area_px / (16.0 * self._f * self._f))
        found = []
        for p, cmp, lim in (("dark", cv2.CMP_LT, bg - gap), ("bright", cv2.CMP_GT, bg + gap)):
            if pol in ("auto", p):
                m = cv2.compare(coarse, lim, cmp)
                n = cv2.countNonZero(m)
                if n >= need:
                    found.append((n, p, float(np.median(coarse[m > 0]))))
        if not found:
            return seg
        _n, p, level = max(found)
        seg.polarity = p
        seg.contrast = abs(level - bg)
        # the smoothed coarse level underestimates the contrast of a small spot: a lower bound of the cnr
        seg.cnr = seg.contrast / seg.noise_px
        seg.quality = "low_cnr"
        return seg

    @staticmethod
    def _window_light(light: LightField, wx0: int, wy0: int, wx1: int, wy1: int, contrast: float):
        """The light field over the window: a number where it varies by under 2 % of the contrast, else an array."""
        if light.flat or (abs(light.gx) * (wx1 - wx0) + abs(light.gy) * (wy1 - wy0)) < 0.02 * contrast:
            xm, ym = 0.5 * (wx0 + wx1 - 1), 0.5 * (wy0 + wy1 - 1)
            return light.gain + light.gx * (xm - light.xc) + light.gy * (ym - light.yc)
        return light.on_grid(np.arange(wx0, wx1, dtype=np.float32), np.arange(wy0, wy1, dtype=np.float32))

    def _band(self, full: np.ndarray, ratio_w: np.ndarray, thr: float, pol: str, shape: tuple[int, int]) -> np.ndarray:
        """The thresholded blocks, with the pixels of a band of blocks along their edge decided one by one."""
        f = self._f
        blocks = cv2.compare(ratio_w, thr, cv2.CMP_LT if pol == "dark" else cv2.CMP_GT)
        edge = cv2.morphologyEx(blocks, cv2.MORPH_GRADIENT, np.ones((3, 3), np.uint8))
        rows, cols = shape
        up = [cv2.resize(a, (a.shape[1] * f, a.shape[0] * f), interpolation=cv2.INTER_NEAREST) for a in (blocks, edge)]
        if up[0].shape != shape:  # a partial block at the right or bottom of the region
            dr, dc = rows - up[0].shape[0], cols - up[0].shape[1]
            up = [cv2.copyMakeBorder(a, 0, dr, 0, dc, cv2.BORDER_REPLICATE) for a in up]
        inner, near = up
        out = cv2.bitwise_and(full, near)
        cv2.bitwise_or(out, cv2.bitwise_and(inner, cv2.bitwise_not(near)), dst=out)
        return out

    @staticmethod
    def _edge_width(window: _Window, mask, bg: float, level: float, pol: str, perimeter: float) -> float:
        """Gaussian blur sigma (px) of the contact edge from the areas at 25 % and 75 % of the contrast.

        Across a blurred straight edge the 25 % and 75 % level lines lie 2 x 0.674 sigma apart, so
        sigma = (A25 - A75) / (1.349 P) with P the perimeter; A25 is counted only within 3 px of the
        contact so that noise far from it does not count.
        """
        a25 = window.beyond(bg + 0.25 * (level - bg), pol)
        near = cv2.dilate(mask, np.ones((7, 7), np.uint8))
        n25 = cv2.countNonZero(cv2.bitwise_and(a25, a25, mask=near))
        n75 = cv2.countNonZero(window.beyond(bg + 0.75 * (level - bg), pol))
        return max(0.0, (n25 - n75) / (1.349 * perimeter))

    def _clean(
        self, mask: np.ndarray, probe: _Window, bg: float, level: float, gap: float, speck_level: float,
        hinted: bool = False,
    ):  # fmt: skip
        """Optional opening, small components dropped, small holes filled, specks judged by their contrast.

        mask: uint8 0/255; returns (mask 0/1, perimeter of the kept boundaries in px, Euler number =
        kept components - kept holes). Components under min_area_px are dropped and holes under it
        filled. Up to speck_px: a component other than the largest (any, when ``hinted``) whose
        peak contrast is more than twice that of ``speck_level`` is a speck (dropped), and a hole whose
        ratio lies beyond the background by more than ``gap`` on the side opposite the contact is
        dust inside it (filled).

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
        outer = [i for i, hh in enumerate(hier[0]) if hh[3] < 0]
        areas = {i: _pixel_area(contours[i]) for i in outer}
        largest = max(outer, key=areas.__getitem__) if outer else -1
        contrast = level - bg
        speck_contrast = abs(speck_level - bg)
        small_fg, small_holes = [], []
        perimeter, euler = 0.0, 0
        for i, (c, hh) in enumerate(zip(contours, hier[0], strict=True)):
            if hh[3] < 0:  # an outer boundary
                a = areas[i]
                drop = a < self.min_area_px
                if not drop and a <= self._speck and i != largest and areas[largest] > self._speck:
                    drop = True  # dust beside the contact, whatever its contrast
                elif not drop and a <= self._speck and (i != largest or hinted):
                    drop = abs(probe.peak(c, level < bg) - bg) > 2.0 * speck_contrast
                if drop:
                    small_fg.append(c)
                else:
                    perimeter += cv2.arcLength(c, True)
                    euler += 1
                continue
            a = _hole_area(c)
            fill = a < self.min_area_px
            if not fill and a <= self._speck:
                fill = (probe.mean(c, hole=True) - bg) * np.sign(contrast) < -gap
            if fill:
                small_holes.append(c)
            else:
                perimeter += cv2.arcLength(c, True)
                euler -= 1
        if small_holes:
            cv2.drawContours(out, small_holes, -1, 1, thickness=cv2.FILLED)
        if small_fg:
            cv2.drawContours(out, small_fg, -1, 0, thickness=cv2.FILLED)
        return out, perimeter, euler


class _Window:
    """A full-resolution window of the frame and the reference, with the light over it (a number or an
    array): the threshold tests and the normalised ratio win / (light x ref) of its pixels."""

    def __init__(self, win: np.ndarray, refw: np.ndarray, scale) -> None:
        self.win, self.refw, self.scale = win, refw, scale
        self._ratio: np.ndarray | None = None

    def ratio(self) -> np.ndarray:
        """The normalised ratio of every pixel of the window (float32), computed once."""
        if self._ratio is None:
            light = np.maximum(self.refw.astype(np.float32), 0.5)
            light *= self.scale
            self._ratio = cv2.divide(self.win.astype(np.float32), light)
        return self._ratio

    def beyond(self, thr: float, pol: str) -> np.ndarray:
        """Pixels whose ratio is below ``thr`` (dark) or above it (bright); uint8 0/255.

        With a constant light the test is done in integers, win < ceil(thr x light x ref) (dark) or
        win > floor(thr x light x ref) (bright); with a varying one on the float ratio.
        """
        if np.isscalar(self.scale):
            t, refw = float(thr * self.scale), self.refw
            if pol == "dark":
                return cv2.compare(self.win, cv2.addWeighted(refw, t, refw, 0.0, 0.5 - 1e-4), cv2.CMP_LT)
            return cv2.compare(self.win, cv2.addWeighted(refw, t, refw, 0.0, -0.5 + 1e-4), cv2.CMP_GT)
        return cv2.compare(self.ratio(), float(thr), cv2.CMP_LT if pol == "dark" else cv2.CMP_GT)

    def peak(self, contour: np.ndarray, dark: bool) -> float:
        """The lowest (dark) or highest ratio of the pixels a contour encloses: a speck's own contrast,
        however little of it fills the component."""
        part, inside = self._inside(contour, False)
        if part is None:
            return math.nan
        lo, hi, _, _ = cv2.minMaxLoc(part, mask=inside)
        return float(lo if dark else hi)

    def mean(self, contour: np.ndarray, hole: bool = False) -> float:
        """Mean ratio of the pixels a contour encloses (a hole's contour runs through the foreground
        around it: its boundary pixels are left out)."""
        part, inside = self._inside(contour, hole)
        return math.nan if part is None else float(cv2.mean(part, mask=inside)[0])

    def _inside(self, contour: np.ndarray, hole: bool) -> tuple[np.ndarray | None, np.ndarray]:
        bx, by, bw, bh = cv2.boundingRect(contour)
        inside = np.zeros((bh, bw), np.uint8)
        cv2.drawContours(inside, [contour], -1, 1, thickness=cv2.FILLED, offset=(-bx, -by))
        if hole:
            cv2.drawContours(inside, [contour], -1, 0, thickness=1, offset=(-bx, -by))
        if not inside.any():
            return None, inside
        if self._ratio is not None or not np.isscalar(self.scale):
            part = self.ratio()[by : by + bh, bx : bx + bw]
        else:
            ref = np.maximum(self.refw[by : by + bh, bx : bx + bw].astype(np.float32), 0.5)
            part = self.win[by : by + bh, bx : bx + bw].astype(np.float32) / (ref * self.scale)
        return np.ascontiguousarray(part), inside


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
