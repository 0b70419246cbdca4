"""Contact area from synthetic frames of known area (issue 5 tolerances).

Frames carry rough edges, 30 % vignetting, optical blur, sensor noise and JPEG compression;
the area must come back within 1 % for spots over 5,000 px and 3 % for spots over 500 px,
and a frame without contact must give exactly 0.
"""

from __future__ import annotations

import numpy as np
import pytest

from analysis.frames import Segmenter, segment
from analysis.synthetic import draw_frame

SHAPE = (600, 800)  # non-square on purpose
IMPAIR = dict(vignetting=0.3, blur=1.5, noise=2.5, jpeg_quality=80)


def _pair(radius, polarity, roughness, seed, center=(431.3, 287.6), **kw):
    opts = {**IMPAIR, **kw}
    ref, _ = draw_frame(SHAPE, radius=0, polarity=polarity, seed=seed + 100, **opts)
    img, truth = draw_frame(
        SHAPE, center=center, radius=radius, polarity=polarity, roughness=roughness, seed=seed, **opts
    )
    return ref, img, int(truth.sum())


@pytest.mark.parametrize("polarity", ["dark", "bright"])
@pytest.mark.parametrize("radius", [45.0, 90.0, 200.0])
@pytest.mark.parametrize("seed", [1, 2])
def test_area_large_spots_within_1_percent(polarity, radius, seed):
    ref, img, true_area = _pair(radius, polarity, roughness=0.08, seed=seed)
    assert true_area > 5000
    seg = segment(img, ref)
    err = seg.area_px / true_area - 1
    assert abs(err) < 0.01, f"{polarity} r={radius}: area {seg.area_px} vs true {true_area} ({100 * err:+.2f} %)"
    assert seg.polarity == polarity


@pytest.mark.parametrize("polarity", ["dark", "bright"])
@pytest.mark.parametrize("radius", [13.0, 20.0, 30.0])
def test_area_small_spots_within_3_percent(polarity, radius):
    ref, img, true_area = _pair(radius, polarity, roughness=0.08, seed=3, center=(120.4, 480.2))
    assert 500 < true_area
    seg = segment(img, ref)
    err = seg.area_px / true_area - 1
    assert abs(err) < 0.03, f"{polarity} r={radius}: area {seg.area_px} vs true {true_area} ({100 * err:+.2f} %)"
    err_c = seg.area_corrected_px / true_area - 1
    assert abs(err_c) < 0.03, f"{polarity} r={radius}: blur-corrected area off by {100 * err_c:+.2f} %"


def test_spot_in_a_vignetted_corner():
    """The flat-field removes vignetting: a spot where the light is 30 % lower measures the same."""
    ref, img, true_area = _pair(60.0, "dark", roughness=0.05, seed=4, center=(90.0, 80.0))
    seg = segment(img, ref)
    assert abs(seg.area_px / true_area - 1) < 0.01


def test_elliptical_contact_and_edges():
    ref, _ = draw_frame(SHAPE, radius=0, seed=11, **IMPAIR)
    img, truth = draw_frame(SHAPE, center=(400.0, 300.0), radius=(150.0, 90.0), seed=12, **IMPAIR)
    seg = Segmenter(ref, direction="+x")(img)
    assert abs(seg.area_px / truth.sum() - 1) < 0.01
    assert seg.lead_px == pytest.approx(549.0, abs=1.5) and seg.trail_px == pytest.approx(251.0, abs=1.5)
    assert seg.centroid_x_px == pytest.approx(400.0, abs=0.5) and seg.centroid_y_px == pytest.approx(300.0, abs=0.5)
    back = Segmenter(ref, direction="-x")(img)
    assert back.lead_px == seg.trail_px and back.trail_px == seg.lead_px


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("polarity", ["auto", "dark", "bright"])
def test_no_contact_gives_zero(seed, polarity):
    ref, _ = draw_frame(SHAPE, radius=0, seed=200 + seed, **IMPAIR)
    img, _ = draw_frame(SHAPE, radius=0, seed=300 + seed, **IMPAIR)
    seg = segment(img, ref, polarity=polarity)
    assert seg.area_px == 0 and seg.mask is None


def test_roi_excludes_a_second_spot():
    ref, _ = draw_frame(SHAPE, radius=0, seed=21, **IMPAIR)
    m1 = draw_frame(SHAPE, center=(200.0, 300.0), radius=60.0, seed=22, **IMPAIR)[1]
    m2 = draw_frame(SHAPE, center=(620.0, 300.0), radius=40.0, seed=22, **IMPAIR)[1]
    img, _ = draw_frame(SHAPE, mask=m1 | m2, seed=23, **IMPAIR)
    seg = segment(img, ref, roi=(0, 0, 400, 600))
    assert abs(seg.area_px / m1.sum() - 1) < 0.01
    both = segment(img, ref)
    assert abs(both.area_px / (m1.sum() + m2.sum()) - 1) < 0.01


def test_sixteen_bit_frames_measure_the_same():
    ref, img, true_area = _pair(80.0, "dark", roughness=0.05, seed=5)
    a8 = segment(img, ref).area_px
    a16 = segment(img.astype(np.uint16) * 257, ref.astype(np.uint16) * 257).area_px
    mixed = segment(img.astype(np.uint16) * 257, ref).area_px
    # the downsampled background/level estimate rounds differently at 8 and 16 bits: a few pixels
    assert abs(a16 - a8) <= 1e-3 * a8 and abs(mixed - a8) <= 1e-3 * a8
    assert abs(a16 / true_area - 1) < 0.01


@pytest.mark.parametrize("gain", [0.85, 1.12])
def test_lamp_flicker_between_reference_and_frame(gain):
    """A global brightness change (lamp drift) is neither contact nor a change of the contact's area."""
    ref, img, true_area = _pair(70.0, "dark", roughness=0.05, seed=6)
    drift = np.clip(np.rint(img.astype(np.float32) * gain), 0, 255).astype(np.uint8)
    seg = segment(drift, ref)
    assert abs(seg.area_px / true_area - 1) < 0.01
    empty, _ = draw_frame(SHAPE, radius=0, seed=77, **IMPAIR)
    dim = np.clip(np.rint(empty.astype(np.float32) * gain), 0, 255).astype(np.uint8)
    assert segment(dim, ref).area_px == 0


HARSH = dict(vignetting=0.3, blur=2.5, noise=5.0, jpeg_quality=50)


@pytest.mark.parametrize("polarity", ["dark", "bright"])
@pytest.mark.parametrize("radius, tol", [(13.0, 0.03), (20.0, 0.03), (45.0, 0.01)])
def test_blur_corrected_area_under_harsh_imaging(polarity, radius, tol):
    """Blur sigma 2.5 px, noise 5, JPEG 50: the half-level pixel count of a 530 px spot reads up to ~5 % low
    (the level line moves in by sigma^2/(2 r)); the corrected area A + pi sigma^2 stays within tolerance."""
    errs, sig = [], []
    for seed in range(4):
        ref, img, true_area = _pair(radius, polarity, roughness=0.08, seed=seed, center=(150.4 + 87 * seed, 300.2),
                                    **HARSH)  # fmt: skip
        seg = segment(img, ref)
        errs.append(seg.area_corrected_px / true_area - 1)
        sig.append(seg.blur_px)
    worst = max(errs, key=abs)
    assert abs(worst) < tol, f"corrected area off by {100 * worst:+.2f} %"
    assert np.mean(sig) == pytest.approx(2.5, rel=0.15), "edge blur estimate"


def test_blur_estimate_sharp_and_blurred():
    for blur, lo, hi in ((0.0, 0.0, 0.4), (1.5, 1.3, 1.7)):
        ref, img, true_area = _pair(60.0, "dark", roughness=0.0, seed=8, blur=blur)
        seg = segment(img, ref)
        assert lo <= seg.blur_px <= hi, (blur, seg.blur_px)
        assert abs(seg.area_corrected_px / true_area - 1) < 0.003
