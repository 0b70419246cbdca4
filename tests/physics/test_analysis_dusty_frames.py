"""The contact a person sees on a dusty, dim video, found with the default options (issue 32).

The videos come from :func:`analysis.synthetic_video.random_video`, a generator apart from the one
the frames analysis was first tuned on (:func:`analysis.synthetic.hard_frames`): every nuisance is
drawn independently from its range for each seed (dust of either sign, a few to ~15 px across,
static or moving, in every frame; elliptic contacts, contacts cut by a straight edge, with holes at
the trailing edge, moving, growing linearly, as a square root or saturating; a step of 10-60 grey
levels, noise, flicker, a drifting gradient; no, or up to four, contact-free frames; PNG or MJPG).

Two sets of seeds. ``DEV_SEEDS`` were looked at while the segmentation was changed; ``HELD_OUT``
were not: they were run once, at the end (docs/analysis.md gives both sets' figures). The targets,
on frames whose true contact exceeds 5000 px, per polarity and codec: median |area error| <= 2 %,
90th percentile <= 5 %.
"""

from __future__ import annotations

import numpy as np
import pytest

from analysis.frames import analyse_frames
from analysis.synthetic import write_frames
from analysis.synthetic_video import lab_video, random_video

#: seeds looked at while tuning
DEV_SEEDS = range(0, 24)
#: seeds never looked at while tuning (run once at the end)
HELD_OUT = range(70_000, 70_024)

#: frames whose true contact is at least this large are scored (px)
SCORED_PX = 5000


def _errors(tmp_path, seeds, codec: str) -> dict[str, list[float]]:
    """|area / truth - 1| of the scored frames, per polarity, with the default options."""
    out: dict[str, list[float]] = {"dark": [], "bright": []}
    for seed in seeds:
        cfg = random_video(seed)
        drawn = lab_video(cfg)
        name = f"v{seed}.avi" if codec == "mjpg" else f"v{seed}"
        source = write_frames([img for img, _ in drawn], tmp_path / name)
        res = analyse_frames(source, changes_every=0, threaded=False)
        truth = np.array([m.sum() for _, m in drawn])
        area = res.table["area_px"].to_numpy(dtype=float)
        scored = truth >= SCORED_PX
        out[cfg.polarity] += list(np.abs(area[scored] / truth[scored] - 1.0))
    return out


def _check(errors: dict[str, list[float]]) -> None:
    lines = []
    for polarity, errs in errors.items():
        e = np.asarray(errs)
        assert e.size >= 20, f"too few scored {polarity} frames ({e.size}) to judge"
        med, p90 = float(np.median(e)), float(np.percentile(e, 90))
        lines.append(f"{polarity}: {e.size} frames, median {100 * med:.2f} %, p90 {100 * p90:.2f} %")
        assert med <= 0.02 and p90 <= 0.05, "; ".join(lines)


@pytest.mark.parametrize("codec", ["png", "mjpg"])
def test_dusty_dim_videos_tuning_seeds(tmp_path, codec):
    _check(_errors(tmp_path, DEV_SEEDS, codec))


@pytest.mark.slow
@pytest.mark.parametrize("codec", ["png", "mjpg"])
def test_dusty_dim_videos_held_out_seeds(tmp_path, codec):
    _check(_errors(tmp_path, HELD_OUT, codec))


def test_a_speck_never_ends_the_contact_free_lead_in(tmp_path):
    """Thirty dark specks, half of them moving, on a bright contact that appears in frame 4 only: the
    reference is the median of the four frames before, and no frame before it reports a contact."""
    from analysis.synthetic_video import LabVideo

    cfg = LabVideo(lead_in=4, frames=10, polarity="bright", specks=30, dark_specks=1.0, moving=0.5, step=20,
                   radius=(60.0, 120.0), seed=5)  # fmt: skip
    drawn = lab_video(cfg)
    res = analyse_frames(write_frames([img for img, _ in drawn], tmp_path / "v"), changes_every=0, threaded=False)
    assert res.summary["reference_found"] and res.summary["reference_frames_used"] == 4
    assert res.summary["polarity"] == "bright"
    area = res.table["area_px"].to_numpy()
    assert (area[:4] == 0).all(), area[:4]
    truth = np.array([m.sum() for _, m in drawn])
    assert np.all(np.abs(area[4:] / truth[4:] - 1) < 0.03), area[4:] / truth[4:]


def test_a_video_that_starts_in_contact_with_dust(tmp_path):
    """No contact-free frame and static dust of both signs: the first frame's spot is found where the
    contact grows, its region alone is replaced by the smooth light field, the rest stays exact."""
    from analysis.synthetic_video import LabVideo

    cfg = LabVideo(lead_in=0, frames=10, polarity="dark", specks=25, dark_specks=0.5, moving=0.0, step=30,
                   radius=(30.0, 140.0), seed=8)  # fmt: skip
    drawn = lab_video(cfg)
    res = analyse_frames(write_frames([img for img, _ in drawn], tmp_path / "v"), changes_every=0, threaded=False)
    assert not res.summary["reference_found"] and "spot" in res.summary["reference_message"]
    truth = np.array([m.sum() for _, m in drawn])
    area = res.table["area_px"].to_numpy()
    assert np.all(np.abs(area / truth - 1) < 0.03), area / truth


def test_a_jump_to_another_object_is_flagged(tmp_path):
    """The contact vanishes (the ball lifts off) while a large bright speck stays: the frame that takes
    the speck is flagged uncertain, not silently measured as the contact."""
    from analysis.synthetic import draw_frame

    frames = [draw_frame((240, 320), radius=0.0, polarity="bright", noise=2.0, seed=1, noise_seed=i)[0]
              for i in range(3)]  # fmt: skip
    frames += [draw_frame((240, 320), radius=r, polarity="bright", noise=2.0, seed=1, noise_seed=10 + k)[0]
               for k, r in enumerate((40.0, 45.0, 50.0))]  # fmt: skip
    # the last frame: no contact, one bright blob of 900 px far from where the contact was
    blob, _ = draw_frame((240, 320), center=(40.0, 40.0), radius=17.0, polarity="bright", noise=2.0, seed=1,
                         noise_seed=99)  # fmt: skip
    frames.append(blob)
    res = analyse_frames(write_frames(frames, tmp_path / "v"), changes_every=0, threaded=False)
    assert list(res.table["quality"])[-1] == "uncertain"
    assert res.summary["frames_uncertain"] == 1 and res.summary["uncertain_frames"] == [6]
