"""Bad input to ``contactlab frames``, tried as an adversarial user would (issue 23).

Every case asserts the exit code, that a refusal is one line naming the option or file, and that
nothing already written was lost or made stale. The classes, by test-name prefix:
corrupt (truncated, damaged and short images and videos), option (non-finite or impossible
values), nonsense (input that would give silent nonsense: the reference, the times), rundir
(--force reruns), signal (SIGINT, SIGTERM during a run), chatter (library messages off stderr).
Frames are small (64 x 64) so the whole file runs in well under a minute.
"""

from __future__ import annotations

import json
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import cv2
import numpy as np
import pandas as pd
import pytest
from refusals import fingerprint

from analysis.synthetic import draw_frame
from contactlab.cli import main

SHAPE = (64, 64)
N = 20
FPS = 5.0
DAMAGED = (8, 9, 10)


def _frames(n: int = N, free: int = 5) -> list[np.ndarray]:
    """n frames: ``free`` without contact, then a spot growing from radius 12 px."""
    radii = [0.0 if i < free else 12 + 0.3 * (i - free) for i in range(n)]
    return [draw_frame(SHAPE, radius=r, seed=i + 1, noise=2.0)[0] for i, r in enumerate(radii)]


def _video(path: Path, frames: list[np.ndarray], fourcc: str = "MJPG") -> Path:
    vw = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*fourcc), FPS, (SHAPE[1], SHAPE[0]), isColor=False)
    for img in frames:
        vw.write(img)
    vw.release()
    return path


def _packets(data: bytes) -> list[int]:
    """Byte offsets of the JPEG frames (start-of-image markers) in an MJPG AVI."""
    out, k = [], data.find(b"\xff\xd8\xff")
    while k >= 0:
        out.append(k)
        k = data.find(b"\xff\xd8\xff", k + 2)
    return out


def _folder(path: Path, frames: list[np.ndarray], ext: str = ".png", names: list[str] | None = None) -> Path:
    path.mkdir(parents=True, exist_ok=True)
    for i, img in enumerate(frames):
        cv2.imwrite(str(path / (names[i] if names else f"frame_{i:03d}{ext}")), img)
    return path


def _damage_entropy(jpeg: bytes) -> bytes:
    """A JPEG whose markers are whole but whose image data are damaged (libjpeg warns, decodes)."""
    b = bytearray(jpeg)
    sos = b.rfind(b"\xff\xda")
    for j in range(sos + 40, sos + 60):
        b[j] = 0xFF if j % 2 else 0x00
    return bytes(b)


@pytest.fixture(scope="module")
def data(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("frames_bad_input")
    frames = _frames()
    good = _video(d / "good.avi", frames)
    raw = good.read_bytes()
    pk = _packets(raw)
    assert len(pk) == N
    dam = bytearray(raw)
    for k in DAMAGED:  # damaged image data inside three frames
        seg = bytes(dam[pk[k] : pk[k + 1]])
        dam[pk[k] : pk[k + 1]] = _damage_entropy(seg)
    (d / "damaged.avi").write_bytes(bytes(dam))
    nosoi = bytearray(raw)
    for k in DAMAGED:  # three frames whose start is wiped out
        nosoi[pk[k] : pk[k] + 64] = bytes(64)
    (d / "wiped.avi").write_bytes(bytes(nosoi))
    (d / "half.avi").write_bytes(raw[: len(raw) // 2])
    (d / "stub.avi").write_bytes(raw[:300])
    (d / "empty.avi").write_bytes(b"")
    (d / "text.avi").write_text("not a video\n")
    mp4 = _video(d / "good.mp4", frames, "mp4v").read_bytes()
    (d / "half.mp4").write_bytes(mp4[: len(mp4) // 2])
    _folder(d / "png", frames)
    _folder(d / "jpg", frames, ".jpg")
    _folder(d / "plain", frames[:6], names=[f"shot_{c}.png" for c in "abcdef"])
    # a clean previous run: every refusal below is tried with --force into a copy of it
    assert main(["frames", str(good), "--out", str(d / "previous"), "--quiet", "--changes-every", "2"]) == 0
    return d


def _snapshot(run: Path) -> dict[str, bytes]:
    return {str(p.relative_to(run)): p.read_bytes() for p in sorted(run.rglob("*")) if p.is_file()}


def _err_lines(text: str) -> list[str]:
    return [ln for ln in text.strip().splitlines() if ln.strip()]


def _area(run: Path) -> pd.DataFrame:
    return pd.read_csv(run / "area.csv")


def _summary(run: Path) -> dict:
    return json.loads((run / "summary.json").read_text())


# ------------------------------------------------------------------ refusals: exit 2, one line, nothing touched
REFUSED = [
    # (class, source, extra args, what the one line must name)
    ("option", "good.avi", ["--px-per-mm", "inf"], "--px-per-mm inf"),
    ("option", "good.avi", ["--px-per-mm", "nan"], "--px-per-mm nan"),
    ("option", "good.avi", ["--px-per-mm", "0"], "--px-per-mm 0"),
    ("option", "good.avi", ["--k-sigma", "nan"], "--k-sigma nan"),
    ("option", "good.avi", ["--k-sigma", "inf"], "--k-sigma inf"),
    ("option", "good.avi", ["--interval", "inf"], "--interval inf"),
    ("option", "good.avi", ["--interval", "-1"], "--interval -1"),
    ("option", "good.avi", ["--t0", "nan"], "--t0 nan"),
    ("option", "good.avi", ["--min-contrast", "inf"], "--min-contrast inf"),
    ("option", "good.avi", ["--min-cnr", "nan"], "--min-cnr nan"),
    ("option", "good.avi", ["--reference-frames", "0"], "--reference-frames 0"),
    ("option", "good.avi", ["--changes-every", "-1"], "--changes-every -1"),
    ("option", "good.avi", ["--min-area", "0"], "--min-area 0"),
    ("option", "good.avi", ["--open-px", "-1"], "--open-px -1"),
    ("option", "good.avi", ["--base-frame", "50"], "--base-frame 50"),
    ("option", "good.avi", ["--base-frame", "-1"], "--base-frame -1"),
    ("option", "good.avi", ["--roi", "0,0,9999,10"], "--roi 0,0,9999,10"),
    ("option", "good.avi", ["--roi", "a,b,c,d"], "--roi a,b,c,d"),
    ("option", "good.avi", ["--roi", "0,0,0,10"], "--roi 0,0,0,10"),
    ("option", "png", ["--base-frame", "20"], "--base-frame 20"),
    ("nonsense", "plain", ["--time-from", "name"], "shot_a.png"),
    ("nonsense", "good.avi", ["--time-from", "name"], "--time-from name"),
    ("nonsense", "png", ["--time-from", "clock", "--clock", "{d}/clock_bad.csv"], "clock_bad.csv"),
    ("nonsense", "png", ["--clock", "{d}/clock_cols.csv"], "clock_cols.csv"),
    ("nonsense", "png", ["--clock", "{d}/nowhere.csv"], "nowhere.csv"),
    ("corrupt", "png", ["--reference", "{d}/ref_cut.png"], "ref_cut.png"),
    ("corrupt", "png", ["--reference", "{d}/ref_small.png"], "ref_small.png"),
    ("corrupt", "half.mp4", [], "half.mp4"),
    ("corrupt", "stub.avi", [], "stub.avi"),
    ("corrupt", "empty.avi", [], "empty.avi"),
    ("corrupt", "text.avi", [], "text.avi"),
    ("corrupt", "nowhere", [], "nowhere"),
]


@pytest.fixture(scope="module")
def extra_files(data: Path) -> Path:
    clock = pd.DataFrame({"frame": np.arange(N), "t_s": np.arange(N) * 0.5}).astype(str)
    clock.loc[7, "t_s"] = "n/a"  # one bad row
    clock.to_csv(data / "clock_bad.csv", index=False)
    pd.DataFrame({"frame": [0, 1], "time": [0.0, 1.0]}).to_csv(data / "clock_cols.csv", index=False)
    png = (data / "png" / "frame_000.png").read_bytes()
    (data / "ref_cut.png").write_bytes(png[: len(png) // 3])
    cv2.imwrite(str(data / "ref_small.png"), np.full((32, 32), 160, np.uint8))
    return data


@pytest.mark.parametrize("kind, source, extra, needle", REFUSED, ids=[f"{c[0]}-{c[3]}" for c in REFUSED])
def test_refused_in_one_line_and_nothing_touched(kind, source, extra, needle, extra_files, tmp_path, capsys):
    d = extra_files
    run = tmp_path / "run"
    shutil.copytree(d / "previous", run)
    before = _snapshot(run)
    args = [a.format(d=d) for a in extra]
    code = main(["frames", str(d / source), "--out", str(run), "--force", "--quiet", *args])
    err = _err_lines(capsys.readouterr().err)
    assert code == 2, err
    assert len(err) == 1 and needle in err[0] and "Traceback" not in err[0], err
    assert _snapshot(run) == before, "a refusal leaves the previous run as it was"


# ------------------------------------------------------------------ corrupt, truncated and short inputs
def test_corrupt_truncated_jpeg_is_a_bad_row(data, tmp_path, capsys):
    src = shutil.copytree(data / "jpg", tmp_path / "jpg")
    raw = (src / "frame_012.jpg").read_bytes()
    (src / "frame_012.jpg").write_bytes(raw[: len(raw) // 3])
    assert main(["frames", str(src), "--out", str(tmp_path / "o"), "--quiet"]) == 0
    tab = _area(tmp_path / "o")
    assert len(tab) == N and tab["ok"].sum() == N - 1
    row = tab.loc[tab["frame"] == 12].iloc[0]
    assert not row["ok"] and "truncated JPEG" in row["error"] and "frame_012.jpg" in row["error"]
    assert np.isnan(row["area_px"])


def test_corrupt_truncated_png_is_a_bad_row(data, tmp_path):
    src = shutil.copytree(data / "png", tmp_path / "png")
    raw = (src / "frame_012.png").read_bytes()
    (src / "frame_012.png").write_bytes(raw[: len(raw) // 3])
    assert main(["frames", str(src), "--out", str(tmp_path / "o"), "--quiet"]) == 0
    tab = _area(tmp_path / "o")
    assert list(tab.loc[~tab["ok"], "frame"]) == [12] and "PNG" in tab.loc[12, "error"]


def test_corrupt_jpeg_with_damaged_data_is_a_bad_row(data, tmp_path):
    src = shutil.copytree(data / "jpg", tmp_path / "jpg")
    p = src / "frame_014.jpg"
    p.write_bytes(_damage_entropy(p.read_bytes()))
    assert main(["frames", str(src), "--out", str(tmp_path / "o"), "--quiet"]) == 0
    tab = _area(tmp_path / "o")
    assert list(tab.loc[~tab["ok"], "frame"]) == [14] and "Corrupt JPEG data" in tab.loc[14, "error"]


def test_corrupt_empty_and_foreign_image_files_are_bad_rows(data, tmp_path):
    src = shutil.copytree(data / "png", tmp_path / "png")
    (src / "frame_006.png").write_bytes(b"")
    (src / "frame_007.png").write_text("not an image")
    assert main(["frames", str(src), "--out", str(tmp_path / "o"), "--quiet"]) == 0
    tab = _area(tmp_path / "o")
    assert list(tab.loc[~tab["ok"], "frame"]) == [6, 7] and "empty" in tab.loc[6, "error"]


def test_corrupt_all_images_unreadable_fails_keeping_the_rows(data, tmp_path, capsys):
    src = tmp_path / "bad"
    src.mkdir()
    for i in range(4):
        (src / f"f{i}.png").write_bytes(b"\x89PNG\r\n\x1a\n")
    assert main(["frames", str(src), "--out", str(tmp_path / "o"), "--quiet"]) == 1
    err = [ln for ln in _err_lines(capsys.readouterr().err) if "run failed" in ln]
    assert len(err) == 1 and "none of the 4 frames" in err[0]
    assert len(_area(tmp_path / "o")) == 4


@pytest.mark.parametrize("name", ["damaged.avi", "wiped.avi"])
def test_corrupt_video_frames_are_bad_rows_at_their_own_index(name, data, tmp_path):
    out = tmp_path / "o"
    assert main(["frames", str(data / name), "--out", str(out), "--quiet"]) == 0
    tab = _area(out)
    assert list(tab["frame"]) == list(range(N)), "every frame the container announces has a row"
    assert list(tab.loc[~tab["ok"], "frame"]) == list(DAMAGED)
    assert np.allclose(tab["t_s"], tab["frame"] / FPS), "no row holds a later frame: times stay"
    good = _area(data / "previous")
    keep = tab["ok"]
    assert np.allclose(tab.loc[keep, "area_px"], good.loc[keep, "area_px"], rtol=0.02, atol=3)
    s = _summary(out)
    assert s["frames_announced"] == N and s["frames_bad"] == 3 and not s["incomplete"]


def test_corrupt_video_cut_in_half_is_incomplete(data, tmp_path):
    out = tmp_path / "o"
    res = subprocess.run(
        [sys.executable, "-m", "contactlab", "frames", str(data / "half.avi"), "--out", str(out), "--quiet"],
        capture_output=True, text=True, timeout=120, check=False,
    )  # fmt: skip
    assert res.returncode == 0, res.stderr
    s = _summary(out)
    assert s["incomplete"] is True and s["frames_announced"] == N and s["frames_read"] < N // 2 + 1
    assert s["frames_missing_at_end"] > 0 and len(_area(out)) == N
    lines = [ln for ln in _err_lines(res.stderr) if "incomplete" in ln]
    assert len(lines) == 1 and "half.avi" in lines[0] and f"announces {N}" in lines[0]


# ------------------------------------------------------------------ nonsense made explicit
def test_nonsense_unreadable_first_frame_is_not_in_the_reference(data, tmp_path):
    src = shutil.copytree(data / "jpg", tmp_path / "jpg")
    raw = (src / "frame_000.jpg").read_bytes()
    (src / "frame_000.jpg").write_bytes(raw[: len(raw) // 3])
    out = tmp_path / "o"
    assert main(["frames", str(src), "--out", str(out), "--quiet"]) == 0
    tab, s = _area(out), _summary(out)
    assert not tab.loc[0, "ok"] and s["reference_frames_skipped"] == 1
    assert "frames before contact" in s["reference"] and s["reference_frames_used"] == 4
    good = _area(data / "previous")
    assert np.allclose(tab["area_px"][1:], good["area_px"][1:], rtol=0.05, atol=5), "areas as without the bad frame"
    assert any("could not be read" in w for w in s["warnings"])


def test_nonsense_no_frame_without_contact_is_said(data, tmp_path):
    frames = _frames(free=0)
    src = _folder(tmp_path / "contact", frames, ".jpg")
    raw = (src / "frame_000.jpg").read_bytes()
    (src / "frame_000.jpg").write_bytes(raw[: len(raw) // 3])
    out = tmp_path / "o"
    assert main(["frames", str(src), "--out", str(out), "--quiet"]) == 0
    s = _summary(out)
    assert s["warnings"], "the run says the reference may hold a contact"
    assert s["reference_frames_skipped"] == 1
    assert (not s["reference_found"]) or any("--reference" in w for w in s["warnings"])


def test_nonsense_clock_times_every_frame(data, tmp_path):
    pd.DataFrame({"frame": np.arange(N), "t_s": 10.0 + 0.5 * np.arange(N)}).to_csv(tmp_path / "c.csv", index=False)
    out = tmp_path / "o"
    assert main(["frames", str(data / "png"), "--clock", str(tmp_path / "c.csv"), "--out", str(out), "--quiet"]) == 0
    tab = _area(out)
    assert np.allclose(tab["t_s"], 10.0 + 0.5 * np.arange(N)) and _summary(out)["frames_without_time"] == 0


def test_nonsense_frames_missing_from_the_clock_are_counted(data, tmp_path):
    pd.DataFrame({"frame": np.arange(10), "t_s": 0.5 * np.arange(10)}).to_csv(tmp_path / "c.csv", index=False)
    out = tmp_path / "o"
    assert main(["frames", str(data / "png"), "--clock", str(tmp_path / "c.csv"), "--out", str(out), "--quiet"]) == 0
    s = _summary(out)
    assert s["frames_without_time"] == N - 10 and any("no time" in w for w in s["warnings"])


def test_nonsense_auto_times_of_unnumbered_names_are_the_index(data, tmp_path):
    out = tmp_path / "o"
    assert main(["frames", str(data / "plain"), "--out", str(out), "--quiet"]) == 0
    tab, s = _area(out), _summary(out)
    assert np.allclose(tab["t_s"], np.arange(6)) and s["time_source"] == "index"


# ------------------------------------------------------------------ run directories
def test_rundir_force_rerun_keeps_no_old_change_images(data, tmp_path):
    run = shutil.copytree(data / "previous", tmp_path / "run")
    assert list((run / "changes").glob("*.png"))
    assert main(["frames", str(data / "png"), "--out", str(run), "--force", "--quiet", "--changes-every", "0"]) == 0
    assert not list(run.rglob("change_*.png")), "the earlier run's change images are gone"
    assert json.loads((run / "run.json").read_text())["argv"][1].endswith("png")


def test_rundir_bad_roi_with_force_keeps_the_old_run(data, tmp_path, capsys):
    run = shutil.copytree(data / "previous", tmp_path / "run")
    before = _snapshot(run)
    assert main(["frames", str(data / "png"), "--roi", "10,10,100,100", "--out", str(run), "--force"]) == 2
    assert _snapshot(run) == before and "--roi" in capsys.readouterr().err


# ------------------------------------------------------------------ signals
@pytest.fixture(scope="module")
def long_video(tmp_path_factory) -> Path:
    """600 small frames: long enough to be signalled while measuring (about 3 s)."""
    d = tmp_path_factory.mktemp("long")
    base = draw_frame(SHAPE, radius=0, seed=1, noise=2.0)[0].astype(np.int16)
    spot = draw_frame(SHAPE, radius=15, seed=1, noise=2.0)[0].astype(np.int16)
    rng = np.random.default_rng(0)
    noisy = [(base if i < 5 else spot) + rng.integers(-2, 3, SHAPE) for i in range(600)]
    frames = [np.clip(f, 0, 255).astype(np.uint8) for f in noisy]
    return _video(d / "long.avi", frames)


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_signal_keeps_the_frames_measured(sig, long_video, tmp_path):
    out = tmp_path / "o"
    proc = subprocess.Popen(
        [sys.executable, "-m", "contactlab", "frames", str(long_video), "--out", str(out), "--quiet",
         "--changes-every", "1"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    deadline = time.monotonic() + 60
    while proc.poll() is None and time.monotonic() < deadline:
        if len(list((out / "changes").glob("*.png"))) >= 20:  # one overlay per frame measured
            break
        time.sleep(0.02)
    assert proc.poll() is None, "the run ended before the signal: make it longer"
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 128 + sig, err
    name = signal.Signals(sig).name
    lines = _err_lines(err)
    assert "Traceback" not in err and len(lines) == 2 and name in lines[0]
    assert "stopped at frame" in lines[0] and "rerun" in lines[0]
    tab = _area(out)
    assert 20 <= len(tab) < 600 and list(tab["frame"]) == list(range(len(tab)))
    info = json.loads((out / "run.json").read_text())
    assert info["signal"] == name and info["status"] == "interrupted" and info["stopped_at_frame"] == len(tab)
    s = _summary(out)
    assert s["interrupted"] == name and s["frames"] == len(tab)


# ------------------------------------------------------------------ library chatter
def test_chatter_of_the_decoders_goes_to_the_log(data, tmp_path):
    src = shutil.copytree(data / "jpg", tmp_path / "jpg")
    p = src / "frame_014.jpg"
    p.write_bytes(_damage_entropy(p.read_bytes()))
    out, out2 = tmp_path / "o", tmp_path / "o2"
    for source, o in ((src, out), (data / "damaged.avi", out2)):
        res = subprocess.run(
            [sys.executable, "-m", "contactlab", "frames", str(source), "--out", str(o)],
            capture_output=True, text=True, timeout=120, check=False,
        )  # fmt: skip
        assert res.returncode == 0, res.stderr
        for chatter in ("Corrupt JPEG", "Premature end", "[mjpeg", "libpng"):
            assert chatter not in res.stderr, res.stderr
        assert "20 frames (1 bad)" in res.stdout or "20 frames (3 bad)" in res.stdout, "the user's line stays"
        assert "Corrupt JPEG data" in (o / "log.txt").read_text()
        assert _summary(o)["decoder_messages"] >= 1


# ------------------------------------------------------------------ sequences of the user's own folders (issue 30)
# The classes, by test-name prefix: sequence (what belongs to a folder's sequence and how its
# frames are timed: names outside its pattern, the number that is a time, hidden files, broken
# links, frames of another size) and contrast (frames without any: black or blank).
@pytest.fixture(scope="module")
def clean(tmp_path_factory) -> pd.DataFrame:
    """area.csv of the N frames as a clean PNG folder (the answer the odd folders must give)."""
    d = tmp_path_factory.mktemp("clean")
    _folder(d / "src", _frames())
    assert main(["frames", str(d / "src"), "--out", str(d / "o"), "--quiet"]) == 0
    return _area(d / "o")


def _run_frames(capsys, source: Path, out: Path, *extra: str) -> tuple[int, list[str]]:
    """``contactlab frames SOURCE --out OUT --quiet EXTRA``, checked to leave the source's files
    byte-for-byte as they were; returns (exit code, stderr lines)."""
    before = fingerprint(source)
    capsys.readouterr()
    code = main(["frames", str(source), "--out", str(out), "--quiet", *extra])
    err = _err_lines(capsys.readouterr().err)
    assert fingerprint(source) == before, "the user's files are left as they were"
    assert not any("Traceback" in ln or "internal error" in ln for ln in err), err
    return code, err


def _times(n: int = N) -> list[float]:
    """Irregular times (s) of n frames, some with decimals that sort wrongly as text (1.25 < 1.5)."""
    return [round(10800.0 + 1.25 * i + (0.25 if i % 3 == 0 else 0.0) + (0.5 if i >= 10 else 0.0), 2) for i in range(n)]


ODD_NAMES = ["preview.jpg", "thumb.jpg", "Preview 2.jpg", "t_0_overview.jpg", "calibration_1mm.jpg", "t_.jpg"]


@pytest.mark.parametrize("odd", ODD_NAMES)
def test_sequence_a_name_outside_the_pattern_is_left_out_and_listed(odd, tmp_path, capsys, clean):
    times = [10800 + 137 * i for i in range(N)]
    src = _folder(tmp_path / "src", _frames(), names=[f"t_{t}.jpg" for t in times])
    cv2.imwrite(str(src / odd), _frames()[12])  # a frame with contact, outside the sequence
    code, err = _run_frames(capsys, src, tmp_path / "o")
    assert code == 0, err
    tab, s = _area(tmp_path / "o"), _summary(tmp_path / "o")
    assert len(tab) == N and odd not in set(tab["name"])
    assert list(tab["t_s"]) == [float(t) for t in times], "the others are timed by their names"
    assert s["time_source"] == "name" and s["files_left_out"] == 1 and s["left_out"][0]["name"] == odd
    assert "pattern t_<n>.jpg" in s["left_out"][0]["why"]
    assert any(odd in w and "left out" in w for w in s["warnings"])
    assert any(odd in ln and "left out" in ln for ln in err), "said on stderr too"
    assert np.allclose(tab["area_px"], clean["area_px"], rtol=0.05, atol=8)


@pytest.mark.parametrize(
    "names",
    [
        ["preview.jpg", "notes.jpg", "t_99999_small.jpg"],  # several, of several kinds
        ["IMG_0001.jpg", "IMG_0002.jpg"],  # a second, smaller sequence
    ],
    ids=["three-odd", "second-sequence"],
)
def test_sequence_several_names_outside_the_pattern(names, tmp_path, capsys):
    times = _times()
    src = _folder(tmp_path / "src", _frames(), names=[f"t_{t}.jpg" for t in times])
    for n in names:
        cv2.imwrite(str(src / n), _frames()[0])
    code, err = _run_frames(capsys, src, tmp_path / "o")
    assert code == 0, err
    tab, s = _area(tmp_path / "o"), _summary(tmp_path / "o")
    assert np.allclose(tab["t_s"], times) and s["time_source"] == "name"
    assert sorted(d["name"] for d in s["left_out"]) == sorted(names)


TIMED_NAMES = [
    # (name of frame i, the time or number the names give it, the interval's number)
    ("img{i:03d}_exp0.5ms.png", lambda i, t: float(i)),  # the exposure, last, is constant
    ("exp0.5ms_img{i:03d}.png", lambda i, t: float(i)),
    ("cam2_{i:04d}_gain1.5_x3.png", lambda i, t: float(i)),
    ("run7-t{t}-z2.png", lambda i, t: t),  # irregular times with decimals
    ("f{i:04d}_t{t}.png", lambda i, t: t),  # a counter and a time: the time (last)
]


@pytest.mark.parametrize(("pattern", "number"), TIMED_NAMES, ids=[p for p, _ in TIMED_NAMES])
def test_sequence_the_time_is_the_number_that_varies(pattern, number, tmp_path, capsys):
    times = _times()
    names = [pattern.format(i=i, t=t) for i, t in enumerate(times)]
    src = _folder(tmp_path / "src", _frames(), names=names)
    want = [number(i, t) for i, t in enumerate(times)]
    code, err = _run_frames(capsys, src, tmp_path / "o")
    assert code == 0, err
    tab, s = _area(tmp_path / "o"), _summary(tmp_path / "o")
    assert list(tab["name"]) == names, "the frames in the order of their numbers"
    assert np.allclose(tab["t_s"], want) and s["time_source"] == "name" and s["frames_without_time"] == 0
    code, err = _run_frames(capsys, src, tmp_path / "i", "--interval", "0.5")
    assert code == 0 and np.allclose(_area(tmp_path / "i")["t_s"], 0.5 * np.asarray(want)), "interval x number"


NO_TIME = [
    # (names, what the refusal says)
    ([f"run{r}_f{f}.png" for r in (1, 2) for f in range(10)], "increases"),  # a number that restarts
    ([f"cam_12-{10 + i // 7}-{(50 + 3 * i) % 60:02d}.png" for i in range(N)], "increases"),  # hh-mm-ss
    ([f"shot_{c}_exp5.png" for c in "abcdefghijklmnopqrst"], "no common pattern"),  # one constant number
    ([f"shot_{c}.png" for c in "abcdefghijklmnopqrst"], "no number"),
]


@pytest.mark.parametrize(("names", "says"), NO_TIME, ids=["restarts", "clock-time", "constant", "no-number"])
def test_sequence_names_without_an_increasing_time(names, says, tmp_path, capsys):
    src = _folder(tmp_path / "src", _frames(), names=names)
    out = tmp_path / "o"
    code, err = _run_frames(capsys, src, out, "--time-from", "name")
    assert code == 2 and len(err) == 1 and "--time-from name" in err[0] and says in err[0], err
    assert not out.exists(), "refused before the output directory is made"
    code, err = _run_frames(capsys, src, out)  # auto: the documented fallback, said loudly
    assert code == 0, err
    tab, s = _area(out), _summary(out)
    assert np.allclose(tab["t_s"], np.arange(N)) and s["time_source"] == "index"
    assert says in s["time_note"]
    said = [w for w in s["warnings"] if "timed by their index" in w]
    assert len(said) == 1 and "--interval" in said[0] and any("timed by their index" in ln for ln in err)
    code, _ = _run_frames(capsys, src, tmp_path / "i", "--interval", "0.25")
    assert code == 0 and np.allclose(_area(tmp_path / "i")["t_s"], 0.25 * np.arange(N))
    assert not any("timed by their index" in w for w in _summary(tmp_path / "i")["warnings"])


@pytest.mark.parametrize("odd", [[0], [7], [N - 1], [0, 1, 13]], ids=["first", "middle", "last", "three"])
@pytest.mark.parametrize("size", [(60, 80), (128, 128)], ids=["80x60", "128x128"])
def test_sequence_the_common_size_wins(odd, size, tmp_path, capsys, clean):
    frames = _frames()
    for k in odd:
        frames[k] = cv2.resize(frames[k], (size[1], size[0]))
    src = _folder(tmp_path / "src", frames)
    code, err = _run_frames(capsys, src, tmp_path / "o")
    assert code == 0, err
    tab, s = _area(tmp_path / "o"), _summary(tmp_path / "o")
    assert len(tab) == N and list(tab.loc[~tab["ok"], "frame"]) == odd
    for k in odd:
        e = tab.loc[k, "error"]
        assert f"size {size[1]}x{size[0]} differs" in e and "64x64" in e and f"frame_{k:03d}.png" in e, e
    keep = tab["ok"]
    assert np.allclose(tab.loc[keep, "area_px"], clean.loc[keep, "area_px"], rtol=0.05, atol=8)
    assert s["frame_size"] == [64, 64] and s["frames_wrong_size"] == len(odd) and s["frames_bad"] == len(odd)
    assert any("another size" in w and "64x64" in w for w in s["warnings"])


def test_sequence_hidden_files_are_left_out_and_listed(tmp_path, capsys, clean):
    src = _folder(tmp_path / "src", _frames())
    for i in range(N):  # a folder copied from a Mac: an AppleDouble twin of every frame
        (src / f"._frame_{i:03d}.png").write_bytes(b"\x00\x05\x16\x07\x00\x02\x00\x00Mac OS X        " + bytes(40))
    cv2.imwrite(str(src / ".frame_999.png"), _frames()[0])  # a readable image, but a hidden one
    (src / ".DS_Store").write_bytes(b"\x00\x00\x00\x01Bud1")
    code, err = _run_frames(capsys, src, tmp_path / "o")
    assert code == 0, err
    assert main(["frames", f"{src}/*.png", "--out", str(tmp_path / "g"), "--quiet"]) == 0  # a glob alike
    for out in (tmp_path / "o", tmp_path / "g"):
        tab, s = _area(out), _summary(out)
        assert len(tab) == N and not tab["name"].str.startswith(".").any() and tab["ok"].all()
        assert np.allclose(tab["t_s"], np.arange(N)) and s["time_source"] == "name"
        assert np.allclose(tab["area_px"], clean["area_px"], rtol=0.05, atol=8)
    s = _summary(tmp_path / "o")
    assert s["files_left_out"] == N + 1 and {d["name"] for d in s["left_out"]} >= {"._frame_000.png", ".frame_999.png"}
    assert any("AppleDouble" in d["why"] for d in s["left_out"])
    assert any("hidden" in w and "._frame_000.png" in w for w in s["warnings"])


def test_sequence_a_folder_of_hidden_files_only_is_refused(tmp_path, capsys):
    src = tmp_path / "src"
    src.mkdir()
    for i in range(3):
        (src / f"._f{i}.jpg").write_bytes(b"\x00\x05\x16\x07")
    code, err = _run_frames(capsys, src, tmp_path / "o")
    assert code == 2 and len(err) == 1 and "no images" in err[0] and "._f0.jpg" in err[0], err
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("where", [0, 6, N - 1], ids=["first", "middle", "last"])
def test_sequence_a_broken_link_is_a_bad_row_saying_so(where, tmp_path, capsys, clean):
    src = _folder(tmp_path / "src", _frames())
    link = src / f"frame_{where:03d}.png"
    link.unlink()
    link.symlink_to(tmp_path / "elsewhere" / "frame.png")  # e.g. a copy that lost the linked files
    code, err = _run_frames(capsys, src, tmp_path / "o")
    assert code == 0, err
    tab, s = _area(tmp_path / "o"), _summary(tmp_path / "o")
    assert len(tab) == N and list(tab.loc[~tab["ok"], "frame"]) == [where]
    e = tab.loc[where, "error"]
    assert "broken symbolic link" in e and "elsewhere" in e and link.name in e, e
    assert s["frames_broken_links"] == 1 and any("broken symbolic link" in w and link.name in w for w in s["warnings"])
    assert any("broken symbolic link" in ln for ln in err), "said on stderr"
    keep = tab["ok"]
    assert np.allclose(tab.loc[keep, "area_px"], clean.loc[keep, "area_px"], rtol=0.05, atol=8)


def _uniform(level: int, n: int = 10, dtype=np.uint8) -> list[np.ndarray]:
    return [np.full(SHAPE, level, dtype) for _ in range(n)]


@pytest.mark.parametrize("kind", ["black-png", "grey-png", "white-jpg", "black-16bit-tif", "black-avi", "grey-mp4"])
def test_contrast_none_in_any_frame_is_said_loudly(kind, tmp_path, capsys):
    level = {"black": 0, "grey": 128, "white": 255}[kind.split("-")[0]]
    dtype = np.uint16 if "16bit" in kind else np.uint8
    frames = _uniform(level * (257 if dtype == np.uint16 else 1), dtype=dtype)
    ext = "." + kind.split("-")[-1]
    if ext in (".avi", ".mp4"):
        src = _video(tmp_path / f"v{ext}", frames, "MJPG" if ext == ".avi" else "mp4v")
    else:
        src = _folder(tmp_path / "src", frames, ext)
    out = tmp_path / "o"
    code, err = _run_frames(capsys, src, out)
    assert code == 1, err  # nothing could be measured: the run fails, keeping its rows
    said = [ln for ln in err if "no frame has any contrast" in ln]
    assert len(said) == 1 and "10 frames" in said[0], err
    tab, s = _area(out), _summary(out)
    assert len(tab) == 10 and not tab["ok"].any() and tab["error"].str.contains("no contrast").all()
    assert s["frames_without_contrast"] == 10 and any("no frame has any contrast" in w for w in s["warnings"])


def test_contrast_blank_frames_among_good_ones_are_bad_rows(tmp_path, capsys, clean):
    frames = _frames()
    blank = [0, 9, 15]
    for k, level in zip(blank, (0, 255, 160), strict=True):
        frames[k] = np.full(SHAPE, level, np.uint8)  # the lamp off, a flash, a dropped frame
    src = _folder(tmp_path / "src", frames)
    code, err = _run_frames(capsys, src, tmp_path / "o")
    assert code == 0, err
    tab, s = _area(tmp_path / "o"), _summary(tmp_path / "o")
    assert list(tab.loc[~tab["ok"], "frame"]) == blank and s["frames_without_contrast"] == 3
    assert tab.loc[blank, "error"].str.contains("no contrast").all()
    assert any("3 of 20 frames" in w and "no contrast" in w for w in s["warnings"])
    keep = tab["ok"]
    assert np.allclose(tab.loc[keep, "area_px"], clean.loc[keep, "area_px"], rtol=0.05, atol=8)
