"""Synthetic lab videos whose nuisances vary independently: dust of either sign, odd contact shapes, dim light.

:func:`analysis.synthetic.hard_frames` draws one kind of hard video (a round contact, a few small
dark specks); a segmentation tuned on it is not tested by it. :class:`LabVideo` spreads every
setting a lab video varies in over its own range, and :func:`random_video` draws them
independently from a seed, so that a held-out set of seeds is a set of videos nobody tuned on:

- dust specks: how many, how large (a few to ~15 px across), of which sign (darker or brighter
  than the glass, whatever the contact's polarity), how strong, how blurred, which of them move and
  how fast; static ones sit in every frame, the contact-free ones included;
- the contact: round or elliptic (aspect, orientation), cut by a straight edge, with holes at its
  trailing edge, with a rough edge; where it sits, how it moves, how it grows (linear, sqrt,
  saturating) from a small first size to its largest;
- the light: grey level, the contact's step in grey levels (dim: tens of levels), noise,
  vignetting, flicker from frame to frame, a light gradient whose direction drifts;
- contact-free frames at the start (none: no reference can be made of them), polarity, and the
  codec (PNG frames, or an MJPG video: see :func:`analysis.synthetic.write_frames`).

Conventions as in :mod:`analysis.synthetic`: arrays (rows, cols) = (y, x) px, centres (x, y) px.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import cv2
import numpy as np

from analysis.synthetic import illumination, light_gradient, spot_mask

__all__ = ["LabVideo", "lab_video", "random_video", "contact_mask", "GROWTH"]

#: how the contact's radius goes from its first to its largest value over the frames with contact
GROWTH = ("linear", "sqrt", "saturating")


@dataclass(frozen=True)
class LabVideo:
    """One synthetic lab video (see the module docstring; lengths in px, light in grey levels, 8 bit).

    shape: (rows, cols); frames: how many; lead_in: frames without contact at the start; radius:
    (first, largest) contact radius px (the major semi-axis); growth: one of :data:`GROWTH`;
    aspect: minor / major semi-axis (1: round); orientation: rad of the major axis from +x; cut:
    distance of a straight edge from the centre as a fraction of the radius (None: no cut) at
    ``cut_angle`` rad (the edge's normal); holes: how many holes at the trailing edge (-x side);
    hole_radius: their radius as a fraction of the contact radius; roughness: rms relative edge
    roughness; center: (x, y) of the contact in the first contact frame; velocity: (vx, vy) px per
    frame of the contact; polarity: "dark" or "bright" contact; background: grey level at the
    centre; step: the contact's grey-level step at the centre (so contrast = step / background);
    noise: sigma in grey levels; vignetting; blur: Gaussian sigma (px) of the optics; flicker: the
    lamp varies uniformly within 1 +- flicker from frame to frame; gradient: the light changes by
    this fraction across the frame, its direction turning by ``drift`` rad per frame; specks: how
    many; speck_radius: (low, high) px; dark_specks: the share of specks darker than the glass (the
    rest are brighter); speck_contrast: (low, high) relative change of the light of a speck;
    speck_blur: sigma px of a speck's edge; moving: the share of specks that move; speck_speed: px
    per frame of a moving speck; jpeg_quality: encode each frame as JPEG (None: no); seed.
    """

    shape: tuple[int, int] = (480, 640)
    frames: int = 12
    lead_in: int = 2
    radius: tuple[float, float] = (45.0, 150.0)
    growth: str = "linear"
    aspect: float = 1.0
    orientation: float = 0.0
    cut: float | None = None
    cut_angle: float = 0.0
    holes: int = 0
    hole_radius: float = 0.08
    roughness: float = 0.03
    center: tuple[float, float] = (330.0, 235.0)
    velocity: tuple[float, float] = (0.0, 0.0)
    polarity: str = "bright"
    background: float = 120.0
    step: float = 25.0
    noise: float = 4.0
    vignetting: float = 0.2
    blur: float = 1.2
    flicker: float = 0.04
    gradient: float = 0.1
    drift: float = 0.2
    specks: int = 12
    speck_radius: tuple[float, float] = (1.5, 7.5)
    dark_specks: float = 1.0
    speck_contrast: tuple[float, float] = (0.3, 0.7)
    speck_blur: float = 0.7
    moving: float = 0.3
    speck_speed: float = 4.0
    jpeg_quality: int | None = None
    seed: int = 0

    def radius_at(self, k: int) -> float:
        """The contact radius (px) in the k-th frame with contact (k = 0, 1, ...); 0 before it."""
        if k < 0:
            return 0.0
        n = max(1, self.frames - self.lead_in - 1)
        s = min(1.0, k / n)
        if self.growth == "sqrt":
            s = math.sqrt(s)
        elif self.growth == "saturating":
            s = 1.0 - math.exp(-4.0 * s)
            s /= 1.0 - math.exp(-4.0)
        r0, r1 = self.radius
        return r0 + (r1 - r0) * s

    def describe(self) -> dict:
        """The settings as a flat dict (for a table of test cases)."""
        return asdict(self)


def contact_mask(cfg: LabVideo, k: int) -> np.ndarray:
    """The true contact of the k-th frame with contact (boolean image; empty for k < 0)."""
    r = cfg.radius_at(k)
    if r <= 0:
        return np.zeros(cfg.shape, dtype=bool)
    rows, cols = cfg.shape
    cx, cy = cfg.center[0] + cfg.velocity[0] * k, cfg.center[1] + cfg.velocity[1] * k
    if cfg.aspect == 1.0 and cfg.orientation == 0.0:
        mask = spot_mask(cfg.shape, (cx, cy), r, roughness=cfg.roughness, seed=cfg.seed)
    else:
        # an ellipse turned by ``orientation``: a round spot in rotated, stretched coordinates
        big = int(2 * r + 8)
        local = spot_mask((2 * big + 1, 2 * big + 1), (big, big), (r, r * cfg.aspect), cfg.roughness, seed=cfg.seed)
        rot = cv2.getRotationMatrix2D((big, big), -math.degrees(cfg.orientation), 1.0)
        rot[:, 2] += (cx - big, cy - big)
        mask = cv2.warpAffine(local.astype(np.uint8), rot, (cols, rows), flags=cv2.INTER_NEAREST) > 0
    yy, xx = np.mgrid[0:rows, 0:cols].astype(np.float32)
    if cfg.cut is not None:
        nx, ny = math.cos(cfg.cut_angle), math.sin(cfg.cut_angle)
        mask &= (xx - cx) * nx + (yy - cy) * ny < cfg.cut * r
    if cfg.holes > 0:
        rng = np.random.default_rng([cfg.seed, 3])
        for _ in range(cfg.holes):
            a = math.pi + rng.uniform(-0.8, 0.8)  # the trailing (-x) side
            d = rng.uniform(0.6, 0.85) * r
            hr = cfg.hole_radius * r * rng.uniform(0.7, 1.3)
            hx, hy = cx + d * math.cos(a), cy + d * math.sin(a) * cfg.aspect
            mask &= (xx - hx) ** 2 + (yy - hy) ** 2 >= hr**2
    return mask


def _speck_field(cfg: LabVideo, i: int, rng_state: dict) -> np.ndarray:
    """The transmission of the specks in frame i (1 = clear glass)."""
    rows, cols = cfg.shape
    out = np.ones(cfg.shape, dtype=np.float32)
    pos = rng_state["start"] + cfg.speck_speed * i * rng_state["moves"][:, None] * rng_state["heading"]
    pos = np.mod(pos, (cols, rows))
    for (sx, sy), sr, c in zip(pos, rng_state["size"], rng_state["contrast"], strict=True):
        pad = int(sr + 3 * cfg.speck_blur + 3)
        x0, x1 = max(0, int(sx) - pad), min(cols, int(sx) + pad + 1)
        y0, y1 = max(0, int(sy) - pad), min(rows, int(sy) + pad + 1)
        if x0 >= x1 or y0 >= y1:
            continue
        yy, xx = np.mgrid[y0:y1, x0:x1].astype(np.float32)
        cover = np.clip(sr + 0.5 - np.hypot(xx - sx, yy - sy), 0.0, 1.0)
        if cfg.speck_blur > 0:
            cover = cv2.GaussianBlur(cover, (0, 0), cfg.speck_blur)
        out[y0:y1, x0:x1] *= 1.0 - c * cover
    return out


def lab_video(cfg: LabVideo) -> list[tuple[np.ndarray, np.ndarray]]:
    """The frames of a :class:`LabVideo`: a list of (uint8 image, true contact mask)."""
    if cfg.polarity not in ("dark", "bright"):
        raise ValueError(f"polarity = {cfg.polarity!r}: must be 'dark' or 'bright'")
    if cfg.growth not in GROWTH:
        raise ValueError(f"growth = {cfg.growth!r}: must be one of {', '.join(GROWTH)}")
    rng = np.random.default_rng([cfg.seed, 2])
    rows, cols = cfg.shape
    n = cfg.specks
    heading = rng.uniform(0, 2 * np.pi, size=n)
    state = {
        "start": rng.uniform(0, 1, size=(n, 2)) * (cols, rows),
        "heading": np.stack([np.cos(heading), np.sin(heading)], axis=1),
        "moves": (rng.uniform(size=n) < cfg.moving).astype(float),
        "size": rng.uniform(*cfg.speck_radius, size=n),
        # dark specks block light (c > 0), bright ones reflect it (c < 0)
        "contrast": rng.uniform(*cfg.speck_contrast, size=n) * np.where(rng.uniform(size=n) < cfg.dark_specks, 1, -1),
    }
    gains = 1.0 + rng.uniform(-cfg.flicker, cfg.flicker, size=cfg.frames)
    angles = rng.uniform(0, 2 * np.pi) + cfg.drift * np.arange(cfg.frames)
    base = cfg.background * illumination(cfg.shape, cfg.vignetting)
    sign = -1.0 if cfg.polarity == "dark" else 1.0
    contrast = cfg.step / cfg.background
    noise_rng = np.random.default_rng([cfg.seed, 4])
    out = []
    for i in range(cfg.frames):
        mask = contact_mask(cfg, i - cfg.lead_in)
        s = mask.astype(np.float32)
        if cfg.blur > 0:
            s = cv2.GaussianBlur(s, (0, 0), cfg.blur)
        img = base * (1.0 + sign * contrast * s) * float(gains[i])
        if cfg.gradient:
            img *= light_gradient(cfg.shape, cfg.gradient, float(angles[i]))
        if n:
            img *= _speck_field(cfg, i, state)
        img += noise_rng.normal(0.0, cfg.noise, size=cfg.shape).astype(np.float32)
        img = np.clip(np.rint(img), 0, 255).astype(np.uint8)
        if cfg.jpeg_quality is not None:
            _, buf = cv2.imencode(".jpg", img, [cv2.IMWRITE_JPEG_QUALITY, int(cfg.jpeg_quality)])
            img = cv2.imdecode(buf, cv2.IMREAD_GRAYSCALE)
        out.append((img, mask))
    return out


def random_video(seed: int, polarity: str | None = None) -> LabVideo:
    """A :class:`LabVideo` whose every setting is drawn independently from its range (see the module docstring).

    polarity: fix it (None: drawn too). The ranges: 10-16 frames of 480 x 640 or 600 x 800 px, 0-4
    contact-free frames first, largest radius 60-190 px (area to ~110 000 px), first radius 15-50 %
    of it; aspect 0.6-1, a straight cut in 30 % of the videos, 0-3 trailing holes in 30 %; the
    contact's step 10-60 grey levels on a background of 70-190 (dark) or 70-150 (bright), noise
    1.5-8, flicker 0-8 %, gradient 0-25 % turning 0-0.6 rad per frame; 0-40 specks of radius
    1-7.5 px, all dark, all bright or mixed, contrast 0.15-0.8, 0-100 % of them moving at 1-10 px
    per frame; JPEG in 30 %.
    """
    rng = np.random.default_rng([seed, 11])
    shape = (480, 640) if rng.uniform() < 0.6 else (600, 800)
    rows, cols = shape
    frames = int(rng.integers(10, 17))
    r1 = float(rng.uniform(60.0, min(190.0, 0.42 * rows)))
    r0 = float(rng.uniform(0.15, 0.5)) * r1
    aspect = float(rng.uniform(0.6, 1.0)) if rng.uniform() < 0.5 else 1.0
    velocity = tuple(rng.uniform(-2.0, 2.0, size=2)) if rng.uniform() < 0.4 else (0.0, 0.0)
    travel = np.abs(velocity) * frames
    margin_x, margin_y = r1 + 10 + travel[0], r1 * max(aspect, 0.6) + 10 + travel[1]
    cx = float(rng.uniform(margin_x, max(margin_x + 1, cols - margin_x)))
    cy = float(rng.uniform(margin_y, max(margin_y + 1, rows - margin_y)))
    if velocity != (0.0, 0.0):  # start so that the contact stays in the frame
        cx -= velocity[0] * frames / 2
        cy -= velocity[1] * frames / 2
    pol = polarity or ("dark" if rng.uniform() < 0.5 else "bright")
    # a bright contact on a background dim enough that it stays below white
    background = float(rng.uniform(70.0, 190.0 if pol == "dark" else 150.0))
    step = float(rng.uniform(10.0, 60.0))
    sign_mix = rng.choice(["dark", "bright", "mixed"], p=[0.5, 0.2, 0.3])
    return LabVideo(
        shape=shape,
        frames=frames,
        lead_in=int(rng.integers(0, 5)),
        radius=(r0, r1),
        growth=str(rng.choice(GROWTH)),
        aspect=aspect,
        orientation=float(rng.uniform(0, np.pi)),
        cut=float(rng.uniform(0.45, 0.9)) if rng.uniform() < 0.3 else None,
        cut_angle=float(rng.uniform(0, 2 * np.pi)),
        holes=int(rng.integers(1, 4)) if rng.uniform() < 0.3 else 0,
        hole_radius=float(rng.uniform(0.05, 0.12)),
        roughness=float(rng.uniform(0.0, 0.06)),
        center=(float(cx), float(cy)),
        velocity=(float(velocity[0]), float(velocity[1])),
        polarity=pol,
        background=background,
        step=step,
        noise=float(rng.uniform(1.5, 8.0)),
        vignetting=float(rng.uniform(0.0, 0.4)),
        blur=float(rng.uniform(0.6, 2.0)),
        flicker=float(rng.uniform(0.0, 0.08)),
        gradient=float(rng.uniform(0.0, 0.25)),
        drift=float(rng.uniform(0.0, 0.6)),
        specks=int(rng.integers(0, 41)),
        speck_radius=(1.0, float(rng.uniform(3.0, 7.5))),
        dark_specks={"dark": 1.0, "bright": 0.0, "mixed": 0.5}[str(sign_mix)],
        speck_contrast=(0.15, float(rng.uniform(0.3, 0.8))),
        speck_blur=float(rng.uniform(0.0, 1.5)),
        moving=float(rng.uniform(0.0, 1.0)),
        speck_speed=float(rng.uniform(1.0, 10.0)),
        jpeg_quality=int(rng.integers(70, 96)) if rng.uniform() < 0.3 else None,
        seed=seed,
    )
