"""The reference of a run without a reference image: chosen from the frames without contact at the start.

:func:`choose_reference` reads frames until the first that shows a contact (against the mean of
those before it) or until it has ``max_frames`` without contact, and returns the median of these
(each scaled to the first one's brightness, so a flickering lamp does not blur it and a speck of
dust in one of them is gone), with the frames it read so that the driver measures them too.

A speck of dust, of either sign, static or moving, never ends the search: only a component larger
than the segmenter's ``speck_px`` does (or a faint spot seen at the coarse scale).

Without a frame free of contact (the video starts in contact) the reference would hold the
contact itself. When the search ended on a contact, :func:`early_contact` looks for its first,
smaller spot in the reference where that contact lies (a spot of a few hundred px is told from
dust by where the contact grows); when it did not, :func:`reference_spot` looks for a compact spot
larger than any speck (dust taken off by a median first) against a smooth (quadratic) light field
fitted to the reference. Either way only the spot's region is replaced by that smooth field
(:func:`patch_spot`): outside it the flat-fielding stays exact, static dust included; the choice
says so in ``message``.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

import cv2
import numpy as np

from analysis.frames.light import plane_design, robust_fit
from analysis.frames.read import Frame
from analysis.frames.segmentation import Segmentation, Segmenter

__all__ = ["ReferenceChoice", "choose_reference", "reference_spot", "patch_spot", "early_contact", "smooth_background"]

#: rows of the coarse grid on which the reference is searched for a spot
_GRID_ROWS = 60


@dataclass
class ReferenceChoice:
    """What :func:`choose_reference` chose.

    image: the reference (None when no frame could be read); description: for summary.json;
    frames: the frames read while choosing, in order (to be measured); used: frames in the median;
    found: a frame without contact was found (False: the reference is a smooth light field);
    message: why none was found ("" when found); spot: (x, y, area px) of the spot seen in the
    median of the frames read, when none was found; contact: the last frame read showed a contact
    (it ended the search).
    """

    image: np.ndarray | None
    description: str
    frames: list[Frame] = field(default_factory=list)
    used: int = 0
    found: bool = True
    message: str = ""
    spot: tuple[float, float, float] | None = None
    contact: bool = False


def _robust_median(pool: list[np.ndarray], options: dict[str, Any]) -> np.ndarray:
    """The median of frames, each scaled to the first one's brightness, at their bit depth.

    Three frames (the common case) take a min/max network (cv2, no stack of frames in memory).
    """
    if len(pool) == 1:
        return pool[0]
    first = Segmenter(pool[0], **{**options, "light": "gain", "roi": None})
    depth = cv2.CV_8U if pool[0].dtype == np.uint8 else cv2.CV_16U
    scaled = [pool[0]] + [cv2.multiply(img, 1.0 / first.ratio(img)[1].gain, dtype=depth) for img in pool[1:]]
    if len(scaled) == 2:
        return cv2.addWeighted(scaled[0], 0.5, scaled[1], 0.5, 0.0)
    if len(scaled) == 3:
        a, b, c = scaled
        return cv2.max(cv2.min(a, b), cv2.min(cv2.max(a, b), c))
    med = np.median(np.stack(scaled), axis=0)
    return np.rint(med).astype(pool[0].dtype)


def choose_reference(
    frames: Iterator[Frame], max_frames: int, options: dict[str, Any], contact_px: int
) -> ReferenceChoice:
    """Read frames until one shows a contact of ``contact_px`` or more (one component: specks of dust do
    not add up), or ``max_frames`` had none.

    options: the :class:`Segmenter` keywords (polarity, roi, ...); the frames without contact
    (readable, of the first one's size) make the reference. See the module docstring.
    """
    read: list[Frame] = []
    pool: list[np.ndarray] = []
    total: np.ndarray | None = None
    seg: Segmenter | None = None
    contact = False
    last: Segmentation | None = None  # the contact that ended the search
    for fr in frames:
        read.append(fr)
        img = fr.image
        if img is None or (pool and img.shape != pool[0].shape):
            continue
        if seg is not None:
            s = last = seg(img)
            # a speck of dust, of either sign, moving or not, never makes a frame one with contact
            big = _largest_px(s.mask) >= max(contact_px, seg.speck_limit + 1)
            if big or (s.quality == "low_cnr" and s.area_px == 0):
                contact = True
                break
        pool.append(img)
        total = img.astype(np.float32) if total is None else cv2.add(total, img, dtype=cv2.CV_32F)
        if len(pool) >= max(1, max_frames):
            break
        mean = total if len(pool) == 1 else cv2.multiply(total, 1.0 / len(pool))
        seg = Segmenter(np.rint(mean).astype(img.dtype), **options)
    if not pool:
        return ReferenceChoice(None, "auto: no readable frame", read, 0, False, "no readable frame")
    ref = _robust_median(pool, options)
    how = "median" if len(pool) > 2 else "mean"
    first = next(fr.index for fr in read if fr.image is not None)
    desc = f"auto: {how} of {len(pool)} frames before contact" if len(pool) > 1 else f"auto: frame {first}"
    speck = Segmenter(ref, **options).speck_limit
    # where the contact later grows tells its first spot from dust and from the light's shape
    found = early_contact(ref, last, options) if contact and last is not None else None
    if found is None and not contact:
        found = reference_spot(ref, options.get("min_area_px", 30), speck)
    if found is None:
        return ReferenceChoice(ref, desc, read, len(pool), True, "", contact=contact)
    spot, region = found
    x, y, a = spot
    msg = (
        f"no frame without contact found: the first {len(pool)} frame(s) show a spot of about {a:.0f} px at "
        f"({x:.0f}, {y:.0f}) px; measured against them with the spot's region replaced by a smooth light field "
        "fitted around it (give a reference image without contact for exact flat-fielding)"
    )
    return ReferenceChoice(patch_spot(ref, region), "auto: smooth light field over the spot (no frame without "
                           "contact)", read, len(pool), False, msg, spot, contact)  # fmt: skip


def _largest_px(mask: np.ndarray | None) -> int:
    """Pixels of the largest component of a contact mask (dust makes many small ones)."""
    if mask is None:
        return 0
    n, _, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    return int(stats[1:, cv2.CC_STAT_AREA].max()) if n > 1 else 0


def _coarse(ref: np.ndarray) -> tuple[np.ndarray, int]:
    rows, cols = ref.shape
    c = max(1, rows // _GRID_ROWS)
    hc, wc = rows // c, cols // c
    return cv2.resize(ref[: hc * c, : wc * c].astype(np.float32), (wc, hc), interpolation=cv2.INTER_AREA), c


def _quadratic(values: np.ndarray, c: int, shape: tuple[int, int]) -> tuple[np.ndarray | None, np.ndarray]:
    """A robust quadratic fit to a coarse image of block size c px; returns (coef, design)."""
    rows, cols = shape
    hc, wc = values.shape
    xs = np.arange(wc) * c + (c - 1) / 2.0
    ys = np.arange(hc) * c + (c - 1) / 2.0
    design = plane_design(xs, ys, cols, rows, order=2)
    r = values.ravel()
    med = float(np.median(r))
    mad = 1.4826 * float(np.median(np.abs(r - med))) + 1e-6
    coef, _ = robust_fit(values, design, np.abs(r - med) <= 3.0 * mad)
    return coef, design


def reference_spot(
    ref: np.ndarray, min_area_px: int = 30, speck_px: int = 0
) -> tuple[tuple[float, float, float], np.ndarray] | None:
    """A compact spot in a would-be reference, or None: ((x, y, area in px), its region: a boolean
    image of the whole frame, the spot grown by its blurred rim).

    The reference is compared with a robust quadratic fit to itself (vignetting and a gradient are
    smooth); a spot is a connected region deviating by more than 6 robust sigmas and 3 % from it,
    one sign at a time, of at least 10 x min_area_px and more than twice ``speck_px``, and at most
    half the frame. Dust (specks up to ``speck_px``, of either sign) is first taken off by a
    median over blocks wider than a speck, so that specks neither make a spot nor join into one.
    """
    ref = np.asarray(ref)
    values, c = _coarse(ref)
    coef, design = _quadratic(values, c, ref.shape)
    if coef is None:
        return None
    fit = (design @ coef).reshape(values.shape)
    rel = (values / np.maximum(fit, 1e-6) - 1.0).astype(np.float32)
    k_med = _speck_kernel(speck_px, c)
    if k_med > 1:
        rel = _median_blur(rel, k_med)
    rel = cv2.GaussianBlur(rel, (0, 0), 1.0)
    sig = 1.4826 * float(np.median(np.abs(rel - np.median(rel)))) + 1e-6
    lim = max(6.0 * sig, 0.03)
    best = None
    for side in (cv2.compare(rel, -lim, cv2.CMP_LT), cv2.compare(rel, lim, cv2.CMP_GT)):
        n, labels, stats, cents = cv2.connectedComponentsWithStats(side, connectivity=8)
        if n > 1:
            k = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
            if best is None or stats[k, cv2.CC_STAT_AREA] > best[0]:
                best = (int(stats[k, cv2.CC_STAT_AREA]), labels == k, cents[k])
    if best is None:
        return None
    blocks, region, (cx, cy) = best
    area = float(blocks) * c * c
    if area < max(10 * min_area_px, 2 * speck_px) or area > 0.5 * ref.size:
        return None
    # the region at full resolution, grown by two blocks (the blurred rim below the threshold)
    grown = cv2.dilate(region.astype(np.uint8), np.ones((5, 5), np.uint8))
    rows, cols = ref.shape
    full = np.zeros((rows, cols), np.uint8)
    hc, wc = grown.shape
    full[: hc * c, : wc * c] = cv2.resize(grown, (wc * c, hc * c), interpolation=cv2.INTER_NEAREST)
    return (float(cx * c + (c - 1) / 2.0), float(cy * c + (c - 1) / 2.0), area), full > 0


def early_contact(
    ref: np.ndarray, later: Segmentation, options: dict[str, Any]
) -> tuple[tuple[float, float, float], np.ndarray] | None:
    """The contact's first, small spot in a would-be reference, found where a ``later`` contact lies, or None.

    A spot of a few hundred px is told from dust only by where the contact later grows: the
    reference is segmented against its smooth light field, with the later contact's polarity,
    inside the later contact's box grown by a quarter; a spot of ``min_area_px`` or more there is
    the contact's start: ((x, y, area px), the later contact's region grown by its rim) as
    :func:`reference_spot` gives.
    """
    x0, y0, x1, y1 = later.bbox
    rows, cols = ref.shape
    mx, my = (x1 - x0) // 4 + 4, (y1 - y0) // 4 + 4
    bx0, by0, bx1, by1 = max(0, x0 - mx), max(0, y0 - my), min(cols, x1 + mx), min(rows, y1 + my)
    if bx1 - bx0 < 8 or by1 - by0 < 8:
        return None
    kw = {**options, "roi": (bx0, by0, bx1 - bx0, by1 - by0), "polarity": later.polarity or "auto", "light": "gain"}
    spot = Segmenter(smooth_background(ref), **kw)(ref)
    # a faint spot counts too: replacing the region where the contact grows costs little if it was free
    if spot.area_px < options.get("min_area_px", 30):
        return None
    region = np.zeros((rows, cols), np.uint8)
    region[y0:y1, x0:x1] = later.mask
    region |= spot.full_mask((rows, cols)).astype(np.uint8)
    # measured against a reference that held the spot, the later contact is a ring around it: fill it
    outer, _ = cv2.findContours(region, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    cv2.drawContours(region, outer, -1, 1, thickness=cv2.FILLED)
    grow = 2 * int(np.ceil(later.blur_px if later.blur_px == later.blur_px else 1.0)) + 3
    region = cv2.dilate(region, cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * grow + 1, 2 * grow + 1)))
    return (spot.centroid_x_px, spot.centroid_y_px, float(spot.area_px)), region > 0


def _speck_kernel(speck_px: int, c: int) -> int:
    """The odd width in blocks of c px of a median that takes off a speck of ``speck_px`` (0: none)."""
    if speck_px <= 0:
        return 1
    width = 2.0 * np.sqrt(speck_px / np.pi)  # the speck's diameter, px
    # a disc survives a k x k median where it fills half the window: D > 0.8 k
    k = int(np.ceil(1.3 * width / c)) | 1
    return max(3, min(k, 15))


def _median_blur(img: np.ndarray, k: int) -> np.ndarray:
    """A k x k median of a float32 image (cv2 takes k > 5 only for 8 bits: the image is quantised
    to 1/250 of its 1..99 % range, fine for a spot search)."""
    if k <= 5:
        return cv2.medianBlur(img, k)
    lo, hi = (float(v) for v in np.percentile(img, (1, 99)))
    span = max(hi - lo, 1e-6)
    q = np.clip(np.rint((img - lo) / span * 250.0 + 2.0), 0, 255).astype(np.uint8)
    return (cv2.medianBlur(q, k).astype(np.float32) - 2.0) / 250.0 * span + lo


def patch_spot(ref: np.ndarray, region: np.ndarray) -> np.ndarray:
    """The would-be reference with the spot's ``region`` (boolean image) replaced by the smooth light field
    fitted to the rest: flat-fielding stays exact (dust, vignetting) wherever the first frames are free."""
    out = np.array(ref, copy=True)
    out[region] = smooth_background(ref)[region]
    return out


def smooth_background(ref: np.ndarray) -> np.ndarray:
    """The robust quadratic light field of an image (leaving out a spot), at full resolution and bit depth."""
    ref = np.asarray(ref)
    values, c = _coarse(ref)
    coef, _ = _quadratic(values, c, ref.shape)
    rows, cols = ref.shape
    if coef is None:
        coef = np.array([float(np.median(values)), 0, 0, 0, 0, 0])
    xc, yc = (cols - 1) / 2.0, (rows - 1) / 2.0
    d = max(1.0, float(np.hypot(xc, yc)))
    u = (np.arange(cols, dtype=np.float32) - xc)[None, :]
    v = (np.arange(rows, dtype=np.float32) - yc)[:, None]
    c0, cu, cv, cuu, cuv, cvv = (float(k) for k in coef)
    full = c0 + cu * u + cv * v + (cuu * u * u + cvv * v * v + cuv * u * v) / d
    top = 255 if ref.dtype == np.uint8 else 65535
    return np.clip(np.rint(full), 1, top).astype(ref.dtype if ref.dtype in (np.uint8, np.uint16) else np.uint16)
