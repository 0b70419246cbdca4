"""Synthetic contact frames and force logs whose truth is known (like trackpy's ``artificial.py``).

Two building blocks, used by the tests and by the sample-experiment generator in ``data_samples/``:

- :func:`draw_frame` draws one camera frame of a contact spot of known area (bright or dark,
  rough edges, vignetting, blur, noise, JPEG, and the lab's nuisances: a lamp's brightness, a light
  gradient, dust specks) and returns it with the true contact mask. :func:`hard_frames` draws a
  sequence of them as lab videos are: low contrast, flicker from frame to frame, a drifting
  gradient, dust that moves across the field, and few or no frames without contact (no reference).
- :func:`force_log` turns a time-dependent contact area, normal force and protocol phases into a
  force log sampled like the lab's (1 Hz by default) with a known tau0, stiction spike and reversal.
  :func:`protocol_phases`, :func:`contact_history` give a ready-made history for a whole experiment
  (indentation, hold, slide, return, pull-off), :func:`synthetic_experiment` ties them together.

Image conventions: arrays are (rows, columns) = (y, x) in pixels; the centre is given as (x, y).
Force conventions are the force log's: ``Fz_N > 0`` compressive, ``Fx_N > 0`` resists sliding in
+x (the first sliding phase), negative on the way back.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import pandas as pd

from contactlab import theory

__all__ = [
    "draw_frame",
    "spot_mask",
    "illumination",
    "light_gradient",
    "dust",
    "HardFrames",
    "hard_frames",
    "write_frames",
    "Protocol",
    "protocol_phases",
    "contact_history",
    "force_log",
    "synthetic_experiment",
    "write_experiment",
]


# ------------------------------------------------------------------------------------- frames
def spot_mask(
    shape: tuple[int, int],
    center: tuple[float, float],
    radius: float | tuple[float, float],
    roughness: float = 0.0,
    modes: int = 24,
    seed: int | None = 0,
) -> np.ndarray:
    """Boolean mask of a contact spot: pixel centres inside r(theta) = r0 (1 + sum_k c_k cos(k theta + phi_k)).

    shape: (rows, cols); center: (x, y) in pixels (pixel centres at integer coordinates);
    radius: r0 in pixels, or (rx, ry) for an elliptical spot; roughness: rms relative edge roughness
    spread over Fourier modes 3..modes+2 with amplitudes falling as 1/k. Its sum is the true area (px).
    """
    rows, cols = shape
    rx, ry = (radius, radius) if np.isscalar(radius) else radius
    if rx <= 0 or ry <= 0:
        return np.zeros(shape, dtype=bool)
    cx, cy = center
    pad = 2.0 + 4.0 * roughness
    x0, x1 = max(0, int(np.floor(cx - rx * (1 + pad)))), min(cols, int(np.ceil(cx + rx * (1 + pad))) + 1)
    y0, y1 = max(0, int(np.floor(cy - ry * (1 + pad)))), min(rows, int(np.ceil(cy + ry * (1 + pad))) + 1)
    mask = np.zeros(shape, dtype=bool)
    if x0 >= x1 or y0 >= y1:
        return mask
    yy, xx = np.mgrid[y0:y1, x0:x1].astype(float)
    u, v = (xx - cx) / rx, (yy - cy) / ry
    rho = np.hypot(u, v)
    if roughness <= 0:
        mask[y0:y1, x0:x1] = rho < 1.0
        return mask
    rng = np.random.default_rng(seed)
    k = np.arange(3, modes + 3)
    amp = 1.0 / k
    amp *= roughness / np.sqrt(0.5 * np.sum(amp**2))
    phi = rng.uniform(0, 2 * np.pi, size=k.size)
    # the edge lies within 1 -/+ sum|amp|: the modes are summed only on the pixels of that band
    spread = float(np.sum(np.abs(amp)))
    inside = rho < 1.0 - spread
    band = (rho < 1.0 + spread) & ~inside
    theta = np.arctan2(v[band], u[band])
    edge = np.ones_like(theta)
    for kk, aa, pp in zip(k, amp, phi, strict=True):
        edge += aa * np.cos(kk * theta + pp)
    inside[band] = rho[band] < edge
    mask[y0:y1, x0:x1] = inside
    return mask


def illumination(
    shape: tuple[int, int], vignetting: float = 0.3, center: tuple[float, float] | None = None
) -> np.ndarray:
    """Smooth illumination 1 - v (r / r_corner)^2: ``vignetting`` = v is the light lost in the corners."""
    rows, cols = shape
    cx, cy = ((cols - 1) / 2, (rows - 1) / 2) if center is None else center
    yy, xx = np.mgrid[0:rows, 0:cols].astype(np.float32)
    r2 = ((xx - cx) ** 2 + (yy - cy) ** 2) / (cx**2 + cy**2)
    return (1.0 - vignetting * r2).astype(np.float32)


def light_gradient(shape: tuple[int, int], gradient: float, angle: float = 0.0) -> np.ndarray:
    """A linear light field 1 + gradient (u cos(angle) + v sin(angle)) / 2 with u, v from -1 to 1 across the
    frame (x right, y down): ``gradient`` is the relative change of the light from one side to the other."""
    rows, cols = shape
    u = np.linspace(-1.0, 1.0, cols, dtype=np.float32)[None, :]
    v = np.linspace(-1.0, 1.0, rows, dtype=np.float32)[:, None]
    return (1.0 + 0.5 * gradient * (u * np.cos(angle) + v * np.sin(angle))).astype(np.float32)


def dust(shape: tuple[int, int], specks: Sequence[tuple[float, float, float]], contrast: float = 0.6) -> np.ndarray:
    """Transmission of dust specks: 1 - contrast inside each speck (x, y, radius px), 1 elsewhere.

    contrast > 0 darkens (dust blocking the light), < 0 brightens (a reflection); the speck edges are
    anti-aliased over one pixel.
    """
    rows, cols = shape
    out = np.ones(shape, dtype=np.float32)
    for sx, sy, sr in specks:
        x0, x1 = max(0, int(sx - sr - 2)), min(cols, int(sx + sr + 3))
        y0, y1 = max(0, int(sy - sr - 2)), min(rows, int(sy + sr + 3))
        if x0 >= x1 or y0 >= y1:
            continue
        yy, xx = np.mgrid[y0:y1, x0:x1].astype(np.float32)
        cover = np.clip(sr + 0.5 - np.hypot(xx - sx, yy - sy), 0.0, 1.0)
        out[y0:y1, x0:x1] *= 1.0 - contrast * cover
    return out


def draw_frame(
    shape: tuple[int, int] = (1200, 1600),
    center: tuple[float, float] | None = None,
    radius: float | tuple[float, float] = 0.0,
    polarity: str = "dark",
    background: float = 160.0,
    contrast: float = 0.45,
    vignetting: float = 0.3,
    roughness: float = 0.0,
    blur: float = 1.0,
    noise: float = 2.0,
    jpeg_quality: int | None = None,
    bit_depth: int = 8,
    mask: np.ndarray | None = None,
    seed: int | None = 0,
    noise_seed: int | None = None,
    gain: float = 1.0,
    gradient: float = 0.0,
    gradient_angle: float = 0.0,
    specks: Sequence[tuple[float, float, float]] = (),
    speck_contrast: float = 0.6,
) -> tuple[np.ndarray, np.ndarray]:
    """Draw one camera frame of a contact spot; returns (image, true_mask).

    shape: (rows, cols); center (x, y) px (default: frame centre); radius px (0: no contact), or
    (rx, ry); polarity "dark" (contact darker than the glass, as in transmitted light) or "bright";
    background: grey level at the image centre (8-bit scale); contrast: relative change of the
    intensity inside the contact; vignetting: relative light loss in the corners; roughness: rms
    relative edge roughness (see :func:`spot_mask`); blur: Gaussian sigma (px) of the optics;
    noise: Gaussian sigma (grey levels, 8-bit scale); jpeg_quality: encode and decode as JPEG;
    bit_depth: 8 (uint8) or 16 (uint16, values scaled by 257); mask: draw this boolean mask instead
    of a spot; seed: random seed of the edge roughness (and of the noise unless ``noise_seed``
    is given: keep ``seed`` fixed and vary ``noise_seed`` for a sequence of frames of one contact);
    gain: the lamp's brightness (1 = nominal); gradient, gradient_angle: a linear light gradient
    (see :func:`light_gradient`); specks: dust specks (x, y, radius px) of ``speck_contrast`` (see
    :func:`dust`), in front of everything. The true contact area in pixels is ``true_mask.sum()``.
    """
    if polarity not in ("dark", "bright"):
        raise ValueError(f"polarity = {polarity!r}: must be 'dark' or 'bright'")
    rows, cols = shape
    if mask is None:
        c = ((cols - 1) / 2, (rows - 1) / 2) if center is None else center
        mask = spot_mask(shape, c, radius, roughness=roughness, seed=seed)
    else:
        mask = np.asarray(mask, dtype=bool)
        if mask.shape != tuple(shape):
            raise ValueError(f"mask shape {mask.shape} differs from shape {shape}")
    s = mask.astype(np.float32)
    if blur > 0:
        s = cv2.GaussianBlur(s, (0, 0), blur)
    sign = -1.0 if polarity == "dark" else 1.0
    img = background * illumination(shape, vignetting) * (1.0 + sign * contrast * s)
    if gain != 1.0:
        img *= gain
    if gradient != 0.0:
        img *= light_gradient(shape, gradient, gradient_angle)
    if len(specks):
        img *= dust(shape, specks, speck_contrast)
    rng = np.random.default_rng(noise_seed if noise_seed is not None else (None if seed is None else seed + 7919))
    if noise > 0:
        img += rng.normal(0.0, noise, size=shape).astype(np.float32)
    img = np.clip(np.rint(img), 0, 255).astype(np.uint8)
    if jpeg_quality is not None:
        ok, buf = cv2.imencode(".jpg", img, [cv2.IMWRITE_JPEG_QUALITY, int(jpeg_quality)])
        img = cv2.imdecode(buf, cv2.IMREAD_GRAYSCALE)
    if bit_depth == 16:
        img = img.astype(np.uint16) * 257
    elif bit_depth != 8:
        raise ValueError(f"bit_depth = {bit_depth}: must be 8 or 16")
    return img, mask


@dataclass(frozen=True)
class HardFrames:
    """A contact video as lab videos are (see :func:`hard_frames`).

    shape: (rows, cols); frames: how many; reference_frames: frames without contact at the start
    (0: none, there is no reference); radius: (first, last) contact radius px, growing linearly over
    the frames with contact; roughness: edge roughness; polarity: "dark" or "bright"; background:
    grey level at the centre; cnr: per-pixel contrast-to-noise ratio, the contact's grey-level step
    at the centre over the noise sigma (so contrast = cnr x noise / background); noise: grey levels;
    vignetting; blur: px; flicker: the lamp's brightness varies uniformly within 1 +- flicker from
    frame to frame; gradient: the light changes by this fraction across the frame, along a direction
    turning by ``drift`` rad per frame; specks: dust specks of radius ``speck_radius`` px (a range)
    and ``speck_contrast``, moving ``speck_speed`` px per frame in random directions (from random
    places: some cross the contact); jpeg_quality: encode each frame; seed.
    """

    shape: tuple[int, int] = (240, 320)
    frames: int = 8
    reference_frames: int = 3
    radius: tuple[float, float] = (40.0, 60.0)
    roughness: float = 0.05
    polarity: str = "dark"
    background: float = 140.0
    cnr: float = 4.0
    noise: float = 8.0
    vignetting: float = 0.2
    blur: float = 1.2
    flicker: float = 0.08
    gradient: float = 0.1
    drift: float = 0.4
    specks: int = 6
    speck_radius: tuple[float, float] = (1.0, 2.2)
    speck_contrast: float = 0.6
    speck_speed: float = 6.0
    jpeg_quality: int | None = None
    seed: int = 0

    @property
    def contrast(self) -> float:
        return self.cnr * self.noise / self.background

    def lamp(self) -> tuple[np.ndarray, np.ndarray]:
        """The lamp's brightness and the gradient's direction (rad) in every frame."""
        rng = np.random.default_rng([self.seed, 1])
        gains = 1.0 + rng.uniform(-self.flicker, self.flicker, size=self.frames)
        angles = rng.uniform(0, 2 * np.pi) + self.drift * np.arange(self.frames)
        return gains, angles


def hard_frames(cfg: HardFrames | None = None, **fields) -> list[tuple[np.ndarray, np.ndarray]]:
    """The frames of a :class:`HardFrames` video (or its fields as keywords): a list of (image, true_mask).

    The first ``reference_frames`` frames have no contact; the contact then grows from radius[0] to
    radius[1] about the frame centre (a little off it).
    """
    cfg = cfg if cfg is not None else HardFrames(**fields)
    rng = np.random.default_rng(cfg.seed)
    rows, cols = cfg.shape
    start = rng.uniform(0, 1, size=(cfg.specks, 2)) * (cols, rows)
    heading = rng.uniform(0, 2 * np.pi, size=cfg.specks)
    size = rng.uniform(*cfg.speck_radius, size=cfg.specks)
    gains, angles = cfg.lamp()
    center = ((cols - 1) / 2 + 0.07 * cols, (rows - 1) / 2 - 0.05 * rows)
    n_contact = max(1, cfg.frames - cfg.reference_frames)
    out = []
    for i in range(cfg.frames):
        k = i - cfg.reference_frames
        r = 0.0 if k < 0 else cfg.radius[0] + (cfg.radius[1] - cfg.radius[0]) * k / max(1, n_contact - 1)
        pos = start + cfg.speck_speed * i * np.stack([np.cos(heading), np.sin(heading)], axis=1)
        pos = np.mod(pos, (cols, rows))  # specks leaving the field come back on the other side
        specks = [(float(px), float(py), float(sr)) for (px, py), sr in zip(pos, size, strict=True)]
        img, m = draw_frame(
            cfg.shape, center=center, radius=r, polarity=cfg.polarity, background=cfg.background,
            contrast=cfg.contrast, vignetting=cfg.vignetting, roughness=cfg.roughness, blur=cfg.blur,
            noise=cfg.noise, jpeg_quality=cfg.jpeg_quality, seed=cfg.seed, noise_seed=cfg.seed * 7919 + i,
            gain=float(gains[i]), gradient=cfg.gradient, gradient_angle=float(angles[i]), specks=specks,
            speck_contrast=cfg.speck_contrast,
        )  # fmt: skip
        out.append((img, m))
    return out


def write_frames(frames: Sequence[np.ndarray], path: str | Path, fps: float = 5.0) -> Path:
    """Write grey frames as numbered PNGs into the folder ``path``, or as one MJPG video if it ends in .avi."""
    path = Path(path)
    if path.suffix.lower() == ".avi":
        path.parent.mkdir(parents=True, exist_ok=True)
        rows, cols = frames[0].shape
        vw = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), fps, (cols, rows), isColor=False)
        for img in frames:
            vw.write(img)
        vw.release()
        return path
    path.mkdir(parents=True, exist_ok=True)
    for i, img in enumerate(frames):
        cv2.imwrite(str(path / f"frame_{i:05d}.png"), img)
    return path


# --------------------------------------------------------------------------------- force logs
@dataclass(frozen=True)
class Protocol:
    """Durations (s) of the phases of one experiment, in order, and the sliding speed (mm/s).

    indentation: constant-speed approach to depth d0; hold: rest; slide: +x; return: -x back;
    pull_off: lift until the contact is lost; rest: after it.
    """

    indentation: float = 120.0
    hold: float = 60.0
    slide: float = 1500.0
    ret: float = 1500.0
    pull_off: float = 120.0
    rest: float = 30.0
    velocity: float = 0.01

    def boundaries(self) -> dict[str, tuple[float, float]]:
        """Phase name -> (start, end) in s."""
        out: dict[str, tuple[float, float]] = {}
        t = 0.0
        for name, dur in (
            ("indentation", self.indentation),
            ("hold", self.hold),
            ("slide", self.slide),
            ("return", self.ret),
            ("pull_off", self.pull_off),
            ("rest", self.rest),
        ):
            out[name] = (t, t + dur)
            t += dur
        return out

    @property
    def total(self) -> float:
        return self.indentation + self.hold + self.slide + self.ret + self.pull_off + self.rest


def protocol_phases(t: np.ndarray, protocol: Protocol) -> np.ndarray:
    """Phase label of every time t (s): indentation, hold, slide, return, pull_off, rest."""
    t = np.asarray(t, dtype=float)
    labels = np.full(t.shape, "rest", dtype=object)
    for name, (a, b) in reversed(list(protocol.boundaries().items())):
        labels[(t >= a) & (t < b)] = name
    return labels


def contact_history(
    t: np.ndarray,
    protocol: Protocol,
    R: float = 100.0,
    d0: float = 0.5,
    E: float = 1.0,
    nu: float = 0.5,
    w: float = 0.0,
    shrink: float = 0.15,
    shrink_time: float = 200.0,
    growth: float = 0.1,
    jumps: float = 0.0,
    jump_period: float = 60.0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A plausible history of depth d (mm), contact area A (mm^2) and normal force F_N (N).

    Indentation: d rises linearly to d0, A = pi R d (Hertz), F_N from Hertz (E in MPa, R in mm).
    Sliding: A falls by ``shrink`` with time constant ``shrink_time``; after the reversal it grows by
    ``growth`` over ``shrink_time`` and relaxes back (the seed's A_max after reversal); ``jumps`` > 0
    adds a stick-slip sawtooth of that relative amplitude and period ``jump_period`` (s) to A.
    Pull-off: d falls linearly to -d0/2, A = min(A at its start, pi R max(d, 0)); with w > 0, F_N falls linearly to
    the JKR pull-off force -3/2 pi w R (reached at 60 % of the pull-off phase, just before the contact
    is lost at 2/3) and is 0 once the contact is lost.
    """
    t = np.asarray(t, dtype=float)
    b = protocol.boundaries()
    Es = theory.reduced_modulus(E, nu)
    d = np.zeros_like(t)
    a_ind, e_ind = b["indentation"]
    d = np.where(t < e_ind, d0 * np.clip((t - a_ind) / max(e_ind - a_ind, 1e-12), 0, 1), d0)
    a_pull, e_pull = b["pull_off"]
    in_pull = t >= a_pull
    d = np.where(in_pull, d0 - 1.5 * d0 * np.clip((t - a_pull) / max(e_pull - a_pull, 1e-12), 0, 1), d)
    A = theory.hertz_area(d, R).astype(float)
    FN = theory.hertz_force(d, R, Es).astype(float)
    s0, s1 = b["slide"]
    r0, r1 = b["return"]
    A_slide_start = np.pi * R * d0
    A_stat = A_slide_start * (1.0 - shrink)
    in_s = (t >= s0) & (t < s1)
    A = np.where(in_s, A_stat + (A_slide_start - A_stat) * np.exp(-(t - s0) / shrink_time), A)
    A_rev = A_stat + (A_slide_start - A_stat) * np.exp(-(s1 - s0) / shrink_time)
    in_r = (t >= r0) & (t < r1)
    tr = t - r0
    bump = (A_slide_start * (1 + growth) - A_rev) * (tr / shrink_time) * np.exp(1.0 - tr / shrink_time)
    A = np.where(in_r, A_stat + (A_rev - A_stat) * np.exp(-tr / shrink_time) + bump, A)
    if np.any(in_pull):  # peeling: the area shrinks from what sliding left, never jumps back up to pi R d
        k0 = int(np.searchsorted(t, a_pull))
        A_start = A[k0 - 1] if k0 > 0 else A_slide_start
        A = np.where(in_pull, np.minimum(A_start, theory.hertz_area(d, R)), A)
    if jumps > 0:
        phase = np.mod(t - s0, jump_period) / jump_period
        saw = jumps * A_stat * (0.5 - phase)  # drops slowly, jumps up at each period
        A = np.where(in_s | in_r, A + saw, A)
    if w > 0:
        pull_start_F = FN[np.searchsorted(t, a_pull)] if np.any(in_pull) else FN[-1]
        f_po = theory.jkr_pull_off_force(R, w)
        lost = in_pull & (d <= 0)
        frac = np.clip((t - a_pull) / max(e_pull - a_pull, 1e-12), 0, 1)
        FN = np.where(in_pull, pull_start_F + (f_po - pull_start_F) * np.clip(frac / 0.6, 0, 1), FN)
        FN = np.where(lost, 0.0, FN)
    A = np.where(d <= 0, 0.0, A)
    return d, A, FN


def force_log(
    t: np.ndarray,
    area: np.ndarray,
    FN: np.ndarray,
    phases: Sequence[str],
    tau0: float,
    stiction: float = 0.3,
    stiction_decay: float = 30.0,
    shear_rate: float | None = None,
    noise: float = 0.0,
    seed: int | None = 0,
) -> tuple[pd.DataFrame, dict]:
    """A force log with a known tau0, stiction spike and reversal; returns (log, truth).

    t: sample times (s, e.g. 1 Hz); area: contact area (mm^2) at t; FN: normal force (N, > 0
    compressive); phases: labels per sample, "slide" drives +x, "return" drives -x, anything else
    no tangential drive. tau0 (MPa): the sliding shear strength, so F_x = tau0 A in steady sliding.
    The tangential force is an elastic-plastic element: it rises at ``shear_rate`` (N/s; default
    reaches tau0 A in 20 samples) until it reaches the cap tau A, where tau = tau0 (1 + stiction)
    before the first slip and relaxes to tau0 with time constant ``stiction_decay`` (s) after it;
    at a reversal it falls back at the same rate. noise: Gaussian sigma (N) on Fx, Fy, Fz.
    truth: tau0_MPa, stiction_peak_N and stiction_time_s (the noise-free maximum), reversal_times_s,
    slide_start_s.
    """
    t = np.asarray(t, dtype=float)
    area = np.asarray(area, dtype=float)
    ph = np.asarray(phases, dtype=object)
    n = t.size
    drive = np.where(ph == "slide", 1.0, np.where(ph == "return", -1.0, 0.0))
    dt = np.diff(t, prepend=t[0])
    i_slide = np.flatnonzero(drive != 0)
    if shear_rate is None:
        A_ref = float(np.nanmax(area)) if n else 0.0
        span = 20.0 * (np.median(dt[1:]) if n > 1 else 1.0)
        shear_rate = tau0 * A_ref / span if A_ref > 0 else 1.0
    Fx = np.zeros(n)
    f = 0.0
    broken_at: float | None = None
    for i in range(n):
        if drive[i] == 0:  # no tangential drive: the tangential load is released
            f = 0.0
            continue
        f += drive[i] * shear_rate * dt[i]
        if broken_at is None:
            tau = tau0 * (1.0 + stiction)
        else:
            tau = tau0 * (1.0 + stiction * np.exp(-(t[i] - broken_at) / stiction_decay))
        cap = tau * area[i]
        if abs(f) >= cap:
            f = np.sign(f) * cap
            if broken_at is None:
                broken_at = t[i]
        Fx[i] = f
    truth: dict = {"tau0_MPa": tau0}
    if i_slide.size:
        truth["slide_start_s"] = float(t[i_slide[0]])
        first = drive == drive[i_slide[0]]
        k = int(np.argmax(np.where(first & (np.arange(n) >= i_slide[0]), np.abs(Fx), -np.inf)))
        truth["stiction_peak_N"] = float(Fx[k])
        truth["stiction_time_s"] = float(t[k])
    rev = np.flatnonzero(drive[1:] * drive[:-1] < 0)
    truth["reversal_times_s"] = [float(t[i + 1]) for i in rev]
    rng = np.random.default_rng(seed)
    eps = rng.normal(0.0, noise, size=(3, n)) if noise > 0 else np.zeros((3, n))
    log = pd.DataFrame({"t_s": t, "Fx_N": Fx + eps[0], "Fy_N": eps[1], "Fz_N": np.asarray(FN, float) + eps[2]})
    return log, truth


def synthetic_experiment(
    protocol: Protocol | None = None,
    dt: float = 1.0,
    R: float = 100.0,
    d0: float = 0.5,
    E: float = 1.0,
    nu: float = 0.5,
    w: float = 0.0,
    tau0: float = 0.05,
    stiction: float = 0.3,
    jumps: float = 0.0,
    noise: float = 0.0,
    seed: int | None = 0,
) -> tuple[pd.DataFrame, pd.DataFrame, dict]:
    """A whole synthetic experiment sampled every dt (s): (force log, area log, truth).

    The area log has the ``frames`` output columns ``t_s, area_mm2``; truth is that of
    :func:`force_log` plus d0_mm, R_mm, E_MPa, nu, phase boundaries and the true depth array.
    """
    protocol = protocol or Protocol()
    t = np.arange(0.0, protocol.total, dt)
    ph = protocol_phases(t, protocol)
    d, A, FN = contact_history(t, protocol, R=R, d0=d0, E=E, nu=nu, w=w, jumps=jumps)
    log, truth = force_log(t, A, FN, ph, tau0, stiction=stiction, noise=noise, seed=seed)
    area = pd.DataFrame({"t_s": t, "area_mm2": A})
    truth.update(d0_mm=d0, R_mm=R, E_MPa=E, nu=nu, phases=protocol.boundaries(), depth_mm=d, phase=ph)
    return log, area, truth


def write_experiment(
    out_dir: str | Path,
    shape: tuple[int, int] = (360, 480),
    px_per_mm: float = 12.0,
    frame_interval: float = 20.0,
    protocol: Protocol | None = None,
    R: float = 100.0,
    d0: float = 0.5,
    E: float = 1.0,
    nu: float = 0.5,
    w: float = 0.002,
    tau0: float = 0.05,
    stiction: float = 0.3,
    jumps: float = 0.0,
    polarity: str = "dark",
    roughness: float = 0.04,
    vignetting: float = 0.3,
    noise: float = 2.0,
    force_noise: float = 0.02,
    ext: str = ".png",
    video: bool = False,
    seed: int = 0,
) -> dict:
    """Write a complete synthetic experiment folder and return its truth.

    Layout (what :func:`analysis.sample.demo_frames` reads): ``frames/frame_NNNNN<ext>`` (frame number N
    is taken every ``frame_interval`` s, so t = N x interval), ``forces.csv`` (1 Hz: t_s, Fx_N,
    Fy_N, Fz_N), ``calibration.json`` (px_per_mm, interval_s, radius_mm, modulus_MPa, poisson,
    depth_mm, polarity, direction) and ``truth.json`` (tau0, stiction, reversal times and the true
    contact area of every frame in px). ``video=True`` writes the frames as one MJPG
    ``experiment.avi`` (about 20 times smaller than PNGs) instead of ``frames/``. The contact is
    drawn from the area history, slightly elongated along x while sliding, with its trailing edge
    fixed so that it grows and recedes at the leading edge (+x while sliding, -x on the way back).
    """
    import json

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    writer = None
    if video:
        fourcc = cv2.VideoWriter_fourcc(*"MJPG")
        writer = cv2.VideoWriter(str(out / "experiment.avi"), fourcc, 1.0 / frame_interval, shape[::-1], isColor=False)
    else:
        (out / "frames").mkdir(exist_ok=True)
    protocol = protocol or Protocol()
    log, area, truth = synthetic_experiment(
        protocol, dt=1.0, R=R, d0=d0, E=E, nu=nu, w=w, tau0=tau0, stiction=stiction, jumps=jumps,
        noise=force_noise, seed=seed,
    )  # fmt: skip
    log.to_csv(out / "forces.csv", index=False, float_format="%.6g")
    t_frames = np.arange(0.0, protocol.total, frame_interval)
    A_f = np.interp(t_frames, area["t_s"], area["area_mm2"])
    ph_f = protocol_phases(t_frames, protocol)
    true_px = []
    rows, cols = shape
    slid = (ph_f == "slide") | (ph_f == "return")
    r_ref = np.sqrt(np.median(A_f[slid]) / np.pi) * px_per_mm if slid.any() else 0.0
    for n, (a, ph) in enumerate(zip(A_f, ph_f, strict=True)):
        r = np.sqrt(max(a, 0.0) / np.pi) * px_per_mm
        e = 1.06 if ph in ("slide", "return") else 1.0
        # while sliding the trailing edge stays put and the contact grows or recedes at the leading edge
        lead = {"slide": 1.0, "return": -1.0}.get(ph, 0.0)
        shift = lead * (e * (r - r_ref) - 0.08 * r_ref)
        img, m = draw_frame(
            shape, center=((cols - 1) / 2 + shift, (rows - 1) / 2), radius=(r * e, r / e) if r > 0 else 0.0,
            polarity=polarity, roughness=roughness, vignetting=vignetting, noise=noise, seed=seed,
            noise_seed=seed * 100003 + n,
            jpeg_quality=90 if ext.lower() in (".jpg", ".jpeg") else None,
        )  # fmt: skip
        if writer is not None:
            writer.write(img)
        else:
            cv2.imwrite(str(out / "frames" / f"frame_{n:05d}{ext}"), img)
        true_px.append(int(m.sum()))
    if writer is not None:
        writer.release()
    calib = {
        "px_per_mm": px_per_mm, "interval_s": frame_interval, "radius_mm": R, "modulus_MPa": E, "poisson": nu,
        "depth_mm": d0, "polarity": polarity, "direction": "+x",
    }  # fmt: skip
    (out / "calibration.json").write_text(json.dumps(calib, indent=2) + "\n")
    t_json = {k: v for k, v in truth.items() if k not in ("depth_mm", "phase")}
    t_json["frame_t_s"] = t_frames.tolist()
    t_json["frame_area_px"] = true_px
    (out / "truth.json").write_text(json.dumps(t_json, indent=2) + "\n")
    return t_json
