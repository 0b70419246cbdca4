"""Change maps: where the contact grew and where it receded between two frames.

:func:`changed_pixels` counts them for the area table; :func:`change_overlay` draws them on the
frame (red: came into contact, blue: left it) and :func:`change_snapshots` makes the Fig. 3-style
series of several frames against the first of them.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import cv2
import numpy as np

from analysis.frames.read import iter_frames, read_image, to_grey
from analysis.frames.segmentation import Segmentation, Segmenter

__all__ = ["changed_pixels", "change_overlay", "change_snapshots"]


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
        ref = to_grey(reference)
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


def changed_pixels(seg: Segmentation, against: np.ndarray, cur_bbox, prev_bbox) -> tuple[int, int]:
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
