"""analysis.frames: reading sequences and videos, bad frames, times, change maps, overlays."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pandas as pd
import pytest

from analysis.frames import analyse_frames, iter_frames, list_images, measure_frames, natural_key
from analysis.synthetic import draw_frame
from contactlab.errors import InputError

SHAPE = (240, 320)
IMP = dict(vignetting=0.3, blur=1.2, noise=2.0)


def _frames(radii, centers=None, **kw):
    out = []
    for i, r in enumerate(radii):
        c = centers[i] if centers is not None else (160.0, 120.0)
        out.append(draw_frame(SHAPE, center=c, radius=r, seed=i + 1, **{**IMP, **kw}))
    return out


def _write_folder(tmp_path, radii, names=None, ext=".png"):
    d = tmp_path / "frames"
    d.mkdir()
    truths = []
    for i, (img, m) in enumerate(_frames(radii)):
        name = names[i] if names else f"frame_{i + 1}{ext}"
        cv2.imwrite(str(d / name), img)
        truths.append(int(m.sum()))
    return d, truths


def test_natural_order():
    names = ["f10.png", "f2.png", "f1.png", "F3.png"]
    assert sorted(names, key=natural_key) == ["f1.png", "f2.png", "F3.png", "f10.png"]


def test_folder_times_and_areas(tmp_path):
    radii = [0, 0, 20, 30, 40, 50, 40, 30, 0, 0, 0, 0]
    d, truths = _write_folder(tmp_path, radii)
    assert [p.name for p in list_images(d)][:3] == ["frame_1.png", "frame_2.png", "frame_3.png"]
    df = measure_frames(d, px_per_mm=10.0, interval=0.5)
    assert list(df.columns[:5]) == ["frame", "t_s", "area_px", "area_mm2", "ok"]
    assert df["ok"].all() and len(df) == len(radii)
    assert np.allclose(df["t_s"], 0.5 * np.arange(1, 13)), "t = interval x file-name number"
    for a, t in zip(df["area_px"], truths, strict=True):
        assert (a == 0) if t == 0 else abs(a / t - 1) < 0.03
    assert np.allclose(df["area_mm2"], df["area_px"] / 100.0)
    big = df.loc[df["area_px"].idxmax()]
    assert big["radius_mm"] == pytest.approx(5.0, rel=0.01)
    assert df.attrs["summary"]["frames_bad"] == 0
    assert df.attrs["summary"]["reference"].startswith("auto: mean of 2 frames")
    # times from the numbers in the names
    names = [f"img_t{10 * i:04d}.png" for i in range(len(radii))]
    d2, _ = _write_folder(tmp_path / "b" if (tmp_path / "b").mkdir() is None else tmp_path, radii, names=names)
    df2 = measure_frames(d2)
    assert np.allclose(df2["t_s"], 10.0 * np.arange(len(radii)))


def test_truncated_missing_and_wrong_size_frames(tmp_path):
    radii = [0, 0, 30, 40, 50, 60, 50, 40]
    d, truths = _write_folder(tmp_path, radii)
    raw = (d / "frame_4.png").read_bytes()
    (d / "frame_4.png").write_bytes(raw[: len(raw) // 3])  # truncated PNG
    (d / "frame_6.png").unlink()  # missing from the numbered sequence
    small = cv2.resize(cv2.imread(str(d / "frame_7.png"), cv2.IMREAD_GRAYSCALE), (160, 120))
    cv2.imwrite(str(d / "frame_7.png"), small)  # wrong size
    res = analyse_frames(d, interval=1.0, changes_dir=tmp_path / "changes", changes_every=1)
    df = res.table
    assert len(df) == 8, "the missing frame is a row too"
    bad = df.loc[~df["ok"]]
    assert list(bad["t_s"]) == [4.0, 6.0, 7.0]
    assert bad["area_px"].isna().all() and bad["area_mm2"].isna().all()
    assert "truncated" in bad.iloc[0]["error"] and "missing" in bad.iloc[1]["error"] and "size" in bad.iloc[2]["error"]
    assert res.summary["frames_bad"] == 3 and res.summary["frames_ok"] == 5
    good = df.loc[df["ok"] & (df["area_px"] > 0)]
    for idx in good.index:
        assert abs(good.loc[idx, "area_px"] / truths[idx] - 1) < 0.03, "the run goes on after bad frames"
    assert res.summary["frames_with_contact"] == 3


def test_sixteen_bit_tiff_sequence(tmp_path):
    d = tmp_path / "tif"
    d.mkdir()
    truths = []
    for i, (img, m) in enumerate(_frames([0, 0, 35, 45], bit_depth=16)):
        assert img.dtype == np.uint16
        cv2.imwrite(str(d / f"s{i:03d}.tif"), img)
        truths.append(int(m.sum()))
    df = measure_frames(d, interval=2.0)
    assert df["ok"].all()
    assert df["area_px"].iloc[:2].eq(0).all()
    for a, t in zip(df["area_px"].iloc[2:], truths[2:], strict=True):
        assert abs(a / t - 1) < 0.01


@pytest.mark.parametrize("suffix, fourcc", [(".avi", "MJPG"), (".mp4", "mp4v")])
def test_video_streams_like_the_images(tmp_path, suffix, fourcc):
    path = tmp_path / f"exp{suffix}"
    vw = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*fourcc), 5.0, (SHAPE[1], SHAPE[0]), isColor=False)
    truths = []
    radii = [0, 0, 0, 25, 35, 45, 55, 45]
    for img, m in _frames(radii):
        vw.write(img)
        truths.append(int(m.sum()))
    vw.release()
    frames = list(iter_frames(path))
    assert len(frames) == len(radii) and frames[0].image.shape == SHAPE
    threaded = measure_frames(path, px_per_mm=4.0)
    plain = measure_frames(path, px_per_mm=4.0, threaded=False)
    pd.testing.assert_frame_equal(threaded, plain)
    assert np.allclose(threaded["t_s"], np.arange(len(radii)) / 5.0, atol=1e-6), "time from the video clock"
    for a, t in zip(threaded["area_px"], truths, strict=True):
        assert (a == 0) if t == 0 else abs(a / t - 1) < 0.03


def test_change_maps_against_previous_and_base(tmp_path):
    centers = [(100.0, 120.0)] * 3 + [(110.0, 120.0), (125.0, 120.0)]
    radii = [0, 0, 50, 50, 50]
    d = tmp_path / "mv"
    d.mkdir()
    masks = []
    for i, (img, m) in enumerate(_frames(radii, centers=centers, roughness=0.0)):
        cv2.imwrite(str(d / f"m{i}.png"), img)
        masks.append(m)
    res = analyse_frames(d, interval=1.0, changes_dir=tmp_path / "ch", changes_every=1, direction="+x")
    df = res.table
    true_came = int((masks[3] & ~masks[2]).sum())
    true_left = int((masks[2] & ~masks[3]).sum())
    assert df.loc[3, "came_px"] == pytest.approx(true_came, rel=0.08, abs=15)
    assert df.loc[3, "left_px"] == pytest.approx(true_left, rel=0.08, abs=15)
    assert df.loc[2, "came_px"] == pytest.approx(masks[2].sum(), rel=0.01) and df.loc[2, "left_px"] == 0
    assert df.loc[4, "lead_px"] - df.loc[3, "lead_px"] == pytest.approx(15.0, abs=1.0)
    assert df["lead_mm"].isna().all(), "no mm without --px-per-mm"
    assert len(res.overlays) == 5 and all(p.is_file() for p in res.overlays)
    pic = cv2.imread(str(res.overlays[3]))
    red = np.all(pic == (0, 0, 255), axis=2).sum()
    blue = np.all(pic == (255, 0, 0), axis=2).sum()
    assert red == df.loc[3, "came_px"] and blue == df.loc[3, "left_px"]
    base = analyse_frames(d, interval=1.0, base_frame=2).table
    assert base.loc[4, "came_px"] == pytest.approx((masks[4] & ~masks[2]).sum(), rel=0.08, abs=15)


def test_clock_times_and_reference_file(tmp_path):
    d, truths = _write_folder(tmp_path, [0, 30, 40])
    ref_img, _ = draw_frame(SHAPE, radius=0, seed=99, **IMP)
    cv2.imwrite(str(tmp_path / "ref.png"), ref_img)
    clock = pd.DataFrame({"frame": [1, 2, 3], "t_s": [100.0, 100.5, 101.25], "Fx_N": 0.0})
    df = measure_frames(d, clock=clock, reference=tmp_path / "ref.png")
    assert list(df["t_s"]) == [100.0, 100.5, 101.25]
    assert abs(df["area_px"].iloc[2] / truths[2] - 1) < 0.03
    assert df.attrs["summary"]["reference"].endswith("ref.png")


def test_bad_inputs(tmp_path):
    with pytest.raises(InputError, match="no such file"):
        measure_frames(tmp_path / "nope")
    (tmp_path / "empty").mkdir()
    with pytest.raises(InputError, match="no images"):
        measure_frames(tmp_path / "empty")
    d, _ = _write_folder(tmp_path, [0, 10])
    with pytest.raises(InputError, match="^roi 0,0,1000,10: must lie inside"):
        measure_frames(d, roi=(0, 0, 1000, 10))
    with pytest.raises(InputError, match="^polarity grey"):
        measure_frames(d, polarity="grey")
    with pytest.raises(InputError, match="^reference .*missing.png"):
        measure_frames(d, reference=tmp_path / "missing.png")
    with pytest.raises(InputError, match="^px_per_mm -1"):
        measure_frames(d, px_per_mm=-1)
    with pytest.raises(InputError, match="^time_from interval: needs an interval"):
        measure_frames(d, time_from="interval")
    with pytest.raises(TypeError, match="unknown option"):
        measure_frames(d, px_per_m=10)
    with pytest.raises(InputError, match="^light flat: must be one of none, gain, plane"):
        measure_frames(d, light="flat")
    with pytest.raises(InputError, match="^reference_frames 0: must be a whole number from 1"):
        measure_frames(d, reference_frames=0)


def test_memory_is_flat_in_the_number_of_frames(tmp_path):
    """The run keeps no frames: peak traced memory barely grows from 10 to 40 frames."""
    import tracemalloc

    d1, d2 = tmp_path / "a", tmp_path / "b"
    peaks = []
    for d, n in ((d1, 10), (d2, 40)):
        d.mkdir()
        for i in range(n):
            img, _ = draw_frame(SHAPE, radius=0 if i < 2 else 40, seed=i, **IMP)
            cv2.imwrite(str(d / f"x{i:03d}.png"), img)
        tracemalloc.start()
        measure_frames(d, interval=1.0)
        peaks.append(tracemalloc.get_traced_memory()[1])
        tracemalloc.stop()
    assert peaks[1] < peaks[0] * 1.3 + 200_000, f"peak memory {peaks}"
    assert not math.isnan(peaks[0])


def test_cli_frames_outputs(tmp_path, capsys):
    import json

    from contactlab.cli import main

    d, truths = _write_folder(tmp_path, [0, 0, 30, 40, 0])
    (d / "frame_4.png").write_bytes(b"\x89PNG\r\n\x1a\n broken")
    out = tmp_path / "out"
    code = main(["frames", str(d), "--px-per-mm", "5", "--interval", "2", "--changes-every", "1", "--out", str(out),
                 "--quiet"])  # fmt: skip
    assert code == 0
    tab = pd.read_csv(out / "area.csv")
    assert list(tab.columns[:5]) == ["frame", "t_s", "area_px", "area_mm2", "ok"]
    assert tab["ok"].tolist() == [True, True, True, False, True]
    s = json.loads((out / "summary.json").read_text())
    assert s["frames_bad"] == 1 and s["bad_frames"][0]["name"] == "frame_4.png"
    for key in ("noise", "noise_grey", "contrast", "cnr", "threshold", "brightness_min", "brightness_max",
                "frames_low_cnr", "reference_found", "reference_message"):  # fmt: skip
        assert key in s, key
    assert s["reference_found"] and s["frames_low_cnr"] == 0
    assert list(tab.columns[-6:]) == ["brightness", "light_tilt", "noise", "contrast", "cnr", "quality"]
    assert tab.loc[tab["ok"], "quality"].eq("good").all() and tab.loc[~tab["ok"], "quality"].isna().all()
    assert (out / "area.png").is_file() and len(list((out / "changes").glob("*.png"))) == 4
    assert main(["frames", str(d), "--roi", "1,2,3", "--out", str(tmp_path / "o2")]) == 2
    assert "--roi 1,2,3: must be X,Y,W,H" in capsys.readouterr().err
    assert main(["frames", str(d), "--roi", "0,0,9999,10", "--out", str(tmp_path / "o2b")]) == 2
    assert "--roi 0,0,9999,10: must lie inside" in capsys.readouterr().err, "the command line names its flag"
    assert main(["frames", str(d), "--px-per-mm", "-2", "--out", str(tmp_path / "o2c")]) == 2
    assert "--px-per-mm -2.0: must be a finite number > 0" in capsys.readouterr().err
    assert main(["frames", str(d), "--min-cnr", "-1", "--out", str(tmp_path / "o2d")]) == 2
    assert "--min-cnr -1.0: must be a finite number from 0" in capsys.readouterr().err
    assert main(["frames", str(tmp_path / "nowhere"), "--out", str(tmp_path / "o3")]) == 2
    empty = tmp_path / "allbad"
    empty.mkdir()
    (empty / "a1.png").write_bytes(b"junk")
    assert main(["frames", str(empty), "--out", str(tmp_path / "o4")]) == 1, "no readable frame is a run failure"
    capsys.readouterr()


@pytest.mark.parametrize("video", [False, True])
def test_demo_frames_on_a_written_experiment(tmp_path, video):
    import json

    from analysis.sample import demo_frames
    from analysis.synthetic import Protocol, write_experiment

    proto = Protocol(indentation=60, hold=20, slide=300, ret=300, pull_off=60, rest=20)
    truth = write_experiment(tmp_path / "exp", shape=(160, 200), px_per_mm=5.0, frame_interval=10.0, protocol=proto,
                             tau0=0.04, jumps=0.05, video=video)  # fmt: skip
    figs = demo_frames(tmp_path / "exp", tmp_path / "out", quiet=True)
    assert [p.name for p in figs] == ["curves.png", "zoom.png", "friction.png", "area.png"]
    assert all(p.is_file() for p in figs)
    tab = pd.read_csv(tmp_path / "out" / "frames" / "area.csv")
    true_px = np.asarray(truth["frame_area_px"])
    big = true_px > 500
    assert np.all(np.abs(tab["area_px"].to_numpy()[big] / true_px[big] - 1) < 0.03)
    assert np.all(tab["area_px"].to_numpy()[true_px == 0] == 0)
    s = json.loads((tmp_path / "out" / "curves" / "summary.json").read_text())
    assert s["tau0_MPa"][0] == pytest.approx(0.04, rel=0.05)
    assert abs(s["reversal_times_s"][0] - truth["reversal_times_s"][0]) <= 5


def test_clean_up_drops_specks_and_fills_pinholes():
    from analysis.frames import segment
    from analysis.synthetic import spot_mask

    contact = spot_mask(SHAPE, (160.0, 120.0), 50.0)
    pinhole = spot_mask(SHAPE, (150.0, 115.0), 2.0)  # 13 px: filled
    big_hole = spot_mask(SHAPE, (175.0, 125.0), 8.0)  # ~200 px: kept as a hole
    specks = spot_mask(SHAPE, (40.0, 40.0), 1.5) | spot_mask(SHAPE, (290.0, 200.0), 2.0)  # dust: dropped
    far = spot_mask(SHAPE, (280.0, 40.0), 12.0)  # a second real patch: kept
    m = (contact & ~pinhole & ~big_hole) | specks | far
    ref, _ = draw_frame(SHAPE, radius=0, seed=31, **IMP)
    img, _ = draw_frame(SHAPE, mask=m, seed=32, **IMP)
    seg = segment(img, ref, min_area_px=30)
    expected = int((contact & ~big_hole).sum() + far.sum())
    assert abs(seg.area_px - expected) <= 0.01 * expected, (seg.area_px, expected)
    full = seg.full_mask(SHAPE)
    assert full[115, 150] and not full[125, 175] and not full[40, 40] and full[40, 280]


def test_bench_quick_reports_the_contract_keys():
    from analysis.bench import run_bench

    r = run_bench(quick=True)
    keys = ("segment_fps", "segment_hard_fps", "video_fps", "decode_fps", "video_peak_mb_third", "video_peak_mb_all")
    for key in keys:
        assert key in r and np.isfinite(r[key]) and r[key] > 0, key
    assert r["video_peak_mb_all"] < 1.5 * r["video_peak_mb_third"] + 1.0


def test_glob_source(tmp_path):
    d, truths = _write_folder(tmp_path, [0, 25, 35])
    (d / "notes.txt").write_text("not a frame")
    df = measure_frames(str(d / "frame_*.png"), interval=1.0)
    assert len(df) == 3 and df["ok"].all()
    assert abs(df["area_px"].iloc[2] / truths[2] - 1) < 0.03


def test_change_snapshots_against_the_first(tmp_path):
    from analysis.frames import change_snapshots

    centers = [(100.0, 120.0)] * 2 + [(110.0, 120.0), (125.0, 120.0)]
    d = tmp_path / "snap"
    d.mkdir()
    masks = []
    for i, (img, m) in enumerate(_frames([0, 45, 45, 45], centers=centers, roughness=0.0)):
        cv2.imwrite(str(d / f"s{i}.png"), img)
        masks.append(m)
    pics = change_snapshots(d, [1, 2, 3])
    assert len(pics) == 3 and pics[0].shape == pics[2].shape, "one crop for all snapshots"

    def red(p):
        return int(np.all(p == (0, 0, 255), axis=2).sum())

    assert red(pics[0]) == 0 and np.all(pics[0] != (255, 0, 0)).any()
    assert red(pics[2]) == pytest.approx(int((masks[3] & ~masks[1]).sum()), rel=0.08, abs=15)
    assert red(pics[2]) > red(pics[1]) > 0


def test_reference_of_another_size_is_bad_input(tmp_path):
    d, _ = _write_folder(tmp_path, [0, 20])
    cv2.imwrite(str(tmp_path / "small.png"), np.full((100, 100), 128, np.uint8))
    with pytest.raises(InputError, match="^reference .*differs"):
        measure_frames(d, reference=tmp_path / "small.png")


def test_irregular_numbers_are_times_not_gaps(tmp_path):
    names = [f"t_{n:05d}.png" for n in (0, 137, 274, 300, 320, 340, 477)]
    d, _ = _write_folder(tmp_path, [0] * len(names), names=names)
    df = measure_frames(d)
    assert len(df) == len(names) and df["ok"].all(), "no missing frame invented between irregular times"
    assert list(df["t_s"]) == [0.0, 137.0, 274.0, 300.0, 320.0, 340.0, 477.0]
