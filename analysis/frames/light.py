"""The light of a frame against its reference: overall brightness and a tilt, fitted outside the contact.

A lamp flickers and a light gradient drifts; both multiply the image. On the ratio of the frame
to its reference they are a smooth field, here a plane ``g(x, y) = gain + gx (x - xc) + gy (y - yc)``
(x right, y down, px from the centre (xc, yc) of the region). The plane is fitted by least squares
to a coarse ratio image, robustly: pixels beyond three robust sigmas of the residual (the contact,
dust) and their neighbours are left out, and the fit is repeated. :func:`fit_light` is a pure
function of arrays; the segmenter divides the ratio by the field before it thresholds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

__all__ = ["LIGHT_MODELS", "LightField", "fit_light", "plane_design", "robust_fit"]

#: light models: "none" (the ratio as it is), "gain" (one brightness per frame), "plane" (brightness and tilt)
LIGHT_MODELS = ("none", "gain", "plane")

#: smallest residual sigma of the fit (relative): perfectly clean frames do not exclude every pixel
_SIGMA_FLOOR = 1e-3


@dataclass(frozen=True)
class LightField:
    """The fitted light field relative to the reference (1 = as in the reference).

    gain: the field at the region's centre (the frame's brightness against the reference);
    gx, gy: its slopes per px along x (right) and y (down); xc, yc: the centre (px, region
    coordinates); width, height: the region (px).
    """

    gain: float = 1.0
    gx: float = 0.0
    gy: float = 0.0
    xc: float = 0.0
    yc: float = 0.0
    width: int = 0
    height: int = 0

    @property
    def tilt(self) -> float:
        """Relative change of the field across the region: (max - min) / gain."""
        return (abs(self.gx) * self.width + abs(self.gy) * self.height) / self.gain if self.gain > 0 else math.nan

    @property
    def flat(self) -> bool:
        return self.gx == 0.0 and self.gy == 0.0

    def on_grid(self, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
        """The field at pixel coordinates xs (columns) and ys (rows) of the region, float32 (rows, cols)."""
        col = (self.gx * (np.asarray(xs, np.float32) - self.xc)).astype(np.float32)
        row = (self.gain + self.gy * (np.asarray(ys, np.float32) - self.yc)).astype(np.float32)
        return np.add.outer(row, col)


def _median(a: np.ndarray) -> float:
    k = a.size // 2
    return float(np.partition(a, k)[k])


def plane_design(xs: np.ndarray, ys: np.ndarray, width: int, height: int, order: int = 1) -> np.ndarray:
    """The design matrix of a polynomial light field over a grid of px coordinates (pixels x terms).

    order 1: 1, u, v (a plane, u = x - xc, v = y - yc in px); order 2 adds u^2, u v, v^2 and order 3
    u^3, u^2 v, u v^2, v^3 (scaled by powers of the region's half-diagonal so the terms are of one size).
    """
    xc, yc = (width - 1) / 2.0, (height - 1) / 2.0
    u = np.broadcast_to((np.asarray(xs, np.float64) - xc)[None, :], (len(ys), len(xs))).ravel()
    v = np.broadcast_to((np.asarray(ys, np.float64) - yc)[:, None], (len(ys), len(xs))).ravel()
    terms = [np.ones_like(u), u, v]
    if order >= 2:
        d = max(1.0, float(np.hypot(xc, yc)))
        terms += [u * u / d, u * v / d, v * v / d]
    if order >= 3:
        terms += [u**3 / d**2, u * u * v / d**2, u * v * v / d**2, v**3 / d**2]
    return np.stack(terms, axis=1)


def robust_fit(
    values: np.ndarray, design: np.ndarray, keep: np.ndarray, rounds: int = 3
) -> tuple[np.ndarray | None, float]:
    """Least-squares fit of ``design @ coef`` to a grid of values, leaving out outliers and their neighbours.

    values: (rows, cols); design: (rows x cols, terms); keep: the pixels to start from (bool, flat).
    Up to ``rounds`` rounds: fit, residual sigma from the MAD of the kept pixels, keep the pixels
    within 3 sigma whose 8 neighbours are also within it (the last round's fit uses them).
    Returns (coef or None when too few pixels are kept, sigma).
    """
    r = values.ravel()
    rows, cols = values.shape
    coef, sig = None, math.nan
    for k in range(rounds):
        if keep.sum() < 2 * design.shape[1]:
            break
        a = design[keep]
        try:
            coef = np.linalg.solve(a.T @ a, a.T @ r[keep])
        except np.linalg.LinAlgError:  # the kept pixels do not span the terms
            break
        res = r - design @ coef
        sig = max(1.4826 * _median(np.abs(res[keep])), _SIGMA_FLOOR)
        if k == rounds - 1:
            break
        good = (np.abs(res) <= 3.0 * sig).reshape(rows, cols).astype(np.uint8)
        # the neighbours of an outlier (the contact's blurred rim, a speck's halo) are left out too
        new = cv2.erode(good, np.ones((3, 3), np.uint8), borderType=cv2.BORDER_REPLICATE).ravel() > 0
        if np.array_equal(new, keep):
            break
        keep = new
    return coef, sig


def fit_light(
    ratio: np.ndarray, xs: np.ndarray, ys: np.ndarray, width: int, height: int, model: str = "plane",
    design: np.ndarray | None = None, exclude: np.ndarray | None = None,
) -> LightField:  # fmt: skip
    """Fit the light field to a coarse ratio image (frame / reference), leaving out the contact.

    ratio: float32 (rows, cols); xs, ys: the full-resolution px coordinates of its columns and rows
    (region coordinates); width, height: the region in px; model: one of ``LIGHT_MODELS``; design:
    :func:`plane_design` of the grid, if already built; exclude: boolean grid of what is left out
    from the start (where the contact was in the frame before: a large contact covers much of the
    frame, and its contrast may be within three sigmas of a steep gradient). A tilt smaller than
    twice the residual sigma of the coarse ratio is noise: the field is then flat (gain only).
    """
    xc, yc = (width - 1) / 2.0, (height - 1) / 2.0
    if model == "none":
        return LightField(1.0, 0.0, 0.0, xc, yc, width, height)
    r = ratio.ravel()
    free = None if exclude is None else ~exclude.ravel()
    if free is not None and free.sum() < 12:
        free = None  # too little left to fit to: the contact is met by the robust fit alone
    elif free is not None and free.sum() < r.size // 4 and model == "plane":
        model = "gain"  # a tilt fitted to a strip beside the contact would be extrapolated over it
    med = _median(r if free is None else r[free])
    dev = np.abs(r - med)
    keep = dev <= 3.0 * max(1.4826 * _median(dev if free is None else dev[free]), _SIGMA_FLOOR)
    if free is not None:
        keep &= free
    if model == "gain" or r.size < 12:
        return LightField(_median(r[keep]) if keep.sum() >= 3 else med, 0.0, 0.0, xc, yc, width, height)
    if design is None:
        design = plane_design(xs, ys, width, height)
    # two rounds: the first fit leaves out what lies far from the median, the second what lies far from it
    coef, sig = robust_fit(ratio, design, keep, rounds=2)
    if coef is None:
        return LightField(_median(r[keep]) if keep.sum() >= 3 else med, 0.0, 0.0, xc, yc, width, height)
    field = LightField(float(coef[0]), float(coef[1]), float(coef[2]), xc, yc, width, height)
    if field.tilt < 2.0 * sig:
        return LightField(float(coef[0]), 0.0, 0.0, xc, yc, width, height)
    return field
