"""Contact area from lab-like frames with the defaults (issue 26): low contrast, flicker, a drifting
light gradient, moving dust, and no reference image.

The frames (:func:`analysis.synthetic.hard_frames`, 240 x 320, noise 8 grey levels) start with three
frames without contact, and the contact then grows. With the defaults the area must come back within
2 % (median) and 5 % (90th percentile) of the truth at per-pixel contrast-to-noise ratios from 2.5
up, bright and dark, from PNG images and from an MJPG video; at ratios where nothing can be decided
(0.5 and below) the frames are flagged ``low_cnr``, not measured silently.
"""

from __future__ import annotations

import numpy as np
import pytest

from analysis.frames import analyse_frames, segment
from analysis.synthetic import HardFrames, draw_frame, hard_frames, spot_mask, write_frames


def _run(tmp_path, cfg: HardFrames, video: bool = False, **options):
    drawn = hard_frames(cfg)
    name = f"{cfg.polarity}_{cfg.cnr}_{cfg.seed}_{cfg.reference_frames}"
    source = write_frames([img for img, _ in drawn], tmp_path / (f"{name}.avi" if video else name))
    res = analyse_frames(source, changes_every=0, threaded=False, **options)
    truth = np.array([m.sum() for _, m in drawn])
    return res, truth


def _errors(res, truth) -> np.ndarray:
    contact = truth > 0
    return np.abs(res.table["area_px"].to_numpy()[contact] / truth[contact] - 1)


@pytest.mark.parametrize("video", [False, True], ids=["png", "mjpg"])
@pytest.mark.parametrize("polarity", ["bright", "dark"])
@pytest.mark.parametrize("cnr", [2.5, 4.0, 8.0])
def test_area_across_contrast_to_noise_ratios(tmp_path, cnr, polarity, video):
    """Flicker +-8 %, a drifting 10 % gradient and six moving specks in every frame; no reference given."""
    errs = []
    for seed in (0, 1):
        res, truth = _run(tmp_path, HardFrames(cnr=cnr, polarity=polarity, seed=seed), video=video)
        errs.append(_errors(res, truth))
        tab = res.table
        assert (tab.loc[truth == 0, "area_px"] == 0).all(), "frames without contact give 0"
        assert (tab.loc[truth > 0, "quality"] == "good").all()
        assert res.summary["polarity"] == polarity
    errs = np.concatenate(errs)
    med, p90 = np.median(errs), np.percentile(errs, 90)
    assert med < 0.02 and p90 < 0.05, f"cnr {cnr} {polarity}: median {100 * med:.2f} %, p90 {100 * p90:.2f} %"


@pytest.mark.parametrize("cnr", [0.3, 0.5])
@pytest.mark.parametrize("polarity", ["bright", "dark"])
def test_frames_too_noisy_to_decide_are_flagged(tmp_path, cnr, polarity):
    res, truth = _run(tmp_path, HardFrames(cnr=cnr, polarity=polarity, seed=3))
    tab, s = res.table, res.summary
    flagged = tab["quality"] == "low_cnr"
    share = flagged[truth > 0].mean()
    assert share >= (1.0 if cnr >= 0.5 else 0.8), f"only {share:.0%} of the contact frames flagged at cnr {cnr}"
    assert not flagged[truth == 0].any(), "frames without contact are not flagged"
    assert s["frames_low_cnr"] == int(flagged.sum()) and s["low_cnr_frames"] == tab.loc[flagged, "frame"].tolist()
    assert (tab.loc[flagged, "cnr"] < s["min_cnr"]).all()


def test_flicker_is_the_brightness_column(tmp_path):
    cfg = HardFrames(cnr=6.0, flicker=0.08, gradient=0.0, specks=0, seed=4)
    res, truth = _run(tmp_path, cfg)
    gains, _ = cfg.lamp()
    # the reference is scaled to the first frame's light: the brightness of frame i is gain_i / gain_0
    assert np.allclose(res.table["brightness"], gains / gains[0], atol=0.004)
    assert res.summary["brightness_min"] == pytest.approx((gains / gains[0]).min(), abs=0.004)
    assert np.median(_errors(res, truth)) < 0.01


def test_a_drifting_gradient_is_light_not_contact(tmp_path):
    cfg = HardFrames(cnr=4.0, flicker=0.0, gradient=0.2, drift=0.6, specks=0, seed=5)
    res, truth = _run(tmp_path, cfg)
    tab = res.table
    assert (tab.loc[truth > 0, "light_tilt"] > 0.05).all(), "the fitted field has the gradient's tilt"
    assert np.percentile(_errors(res, truth), 90) < 0.02
    # without the light correction the same frames are read wrongly
    plain, _ = _run(tmp_path / "none", cfg, light="none")
    assert np.percentile(_errors(plain, truth), 90) > 0.05


@pytest.mark.parametrize("polarity", ["bright", "dark"])
def test_moving_dust_inside_and_outside_the_contact(polarity):
    """Specks of 40-80 px and 70 % contrast: dropped outside the contact, held by it inside."""
    shape = (240, 320)
    contact = spot_mask(shape, (170.0, 118.0), 55.0, roughness=0.05, seed=1)
    specks_in = [(150.0, 110.0, 4.5), (190.0, 135.0, 3.8)]
    specks_out = [(40.0, 40.0, 4.0), (290.0, 200.0, 5.0), (60.0, 210.0, 3.6)]
    opts = dict(polarity=polarity, background=140.0, contrast=0.2, noise=4.0, vignetting=0.2, blur=1.0)
    ref, _ = draw_frame(shape, radius=0, seed=2, **opts)
    img, _ = draw_frame(shape, mask=contact, seed=3, specks=specks_in + specks_out, speck_contrast=0.7, **opts)
    seg = segment(img, ref)
    assert seg.polarity == polarity
    assert abs(seg.area_px / contact.sum() - 1) < 0.01, (seg.area_px, int(contact.sum()))
    full = seg.full_mask(shape)
    assert all(full[int(y), int(x)] for x, y, _ in specks_in), "dust inside the contact is contact"
    assert not any(full[int(y), int(x)] for x, y, _ in specks_out), "dust outside is dropped"
    ys, xs = np.nonzero(contact)
    assert seg.bbox == pytest.approx((xs.min(), ys.min(), xs.max() + 1, ys.max() + 1), abs=2)


@pytest.mark.parametrize("polarity", ["bright", "dark"])
def test_no_frame_without_contact(tmp_path, polarity):
    """The video starts in contact: the run says so and measures against a smooth light field."""
    res, truth = _run(tmp_path, HardFrames(cnr=4.0, polarity=polarity, reference_frames=0, frames=6, seed=6))
    s = res.summary
    assert not s["reference_found"] and "no frame without contact" in s["reference_message"]
    assert s["reference"].startswith("auto: smooth light field")
    errs = _errors(res, truth)
    assert np.median(errs) < 0.02 and errs.max() < 0.05


def test_summary_reports_what_the_run_estimated(tmp_path):
    cfg = HardFrames(cnr=4.0, polarity="dark", seed=7)
    res, truth = _run(tmp_path, cfg)
    s = res.summary
    assert s["reference"] == "auto: median of 3 frames before contact" and s["reference_found"]
    assert s["reference_frames_used"] == 3 and s["reference_message"] is None
    assert s["background_grey"] == pytest.approx(cfg.background, rel=0.15)
    # per-pixel noise of the ratio: the frame's 8 grey levels and a little of the reference's
    assert cfg.noise < s["noise_grey"] < 1.6 * cfg.noise
    assert s["contrast"] == pytest.approx(cfg.contrast, rel=0.1)
    assert s["cnr"] == pytest.approx(s["contrast"] / s["noise"], rel=0.25)
    assert s["threshold"] == pytest.approx(1.0 - cfg.contrast / 2, abs=0.02)
    assert s["frames_low_cnr"] == 0
    cols = ["brightness", "light_tilt", "noise", "contrast", "cnr", "quality"]
    assert all(c in res.table.columns for c in cols)
    assert res.table.loc[truth > 0, "contrast"].between(0.8 * cfg.contrast, 1.2 * cfg.contrast).all()
