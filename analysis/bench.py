"""``contactlab bench frames``: segmentation and end-to-end video throughput.

- ``segment_fps``: frames per second of :class:`~analysis.frames.Segmenter` on 1600x1200 8-bit frames
  already in memory (synthetic contacts of 80-320 px radius with rough edges, vignetting, noise),
  OpenCV limited to one thread: the median over repeats.
- ``segment_hard_fps``: the same on hard frames (:func:`analysis.synthetic.hard_frames`: per-pixel
  contrast-to-noise ratio 3 at noise 8 grey levels, lamp flicker +-8 %, a drifting 10 % light
  gradient, 40 moving dust specks; the reference is the median of 3 frames without contact).
- ``video_fps``: frames per second of :func:`~analysis.frames.analyse_frames` end to end from an
  MJPG AVI of the same frames (decoding in a reader thread, segmentation and change areas in the
  main thread: two cores), overlays off, the median over repeats.
- extra: ``decode_fps`` (reading the AVI alone), ``segment_ms_median``, sizes and repeats, and
  ``video_peak_mb_third`` / ``video_peak_mb_all``: the peak Python/NumPy memory (tracemalloc) while
  analysing a third of the video and all of it (equal when memory is flat in the number of frames).

``quick=True`` runs tiny sizes for the tests.
"""

from __future__ import annotations

import statistics
import tempfile
import time
from pathlib import Path

import cv2
import numpy as np

from analysis.frames import Segmenter, analyse_frames, iter_frames
from analysis.frames.read import Frame
from analysis.frames.reference import choose_reference
from analysis.synthetic import HardFrames, draw_frame, hard_frames


def _frames(shape: tuple[int, int], n: int) -> tuple[np.ndarray, list[np.ndarray]]:
    ref, _ = draw_frame(shape, radius=0, vignetting=0.3, noise=2.0, seed=1)
    rows, cols = shape
    rmax = 0.27 * min(rows, cols)
    out = []
    for i in range(n):
        r = rmax * (0.25 + 0.75 * i / max(1, n - 1))
        img, _ = draw_frame(
            shape, center=(cols / 2 + 3.0 * i, rows / 2), radius=r, roughness=0.05, vignetting=0.3, noise=2.0,
            seed=7, noise_seed=100 + i,
        )  # fmt: skip
        out.append(img)
    return ref, out


def _hard_frames(shape: tuple[int, int], n: int) -> tuple[np.ndarray, list[np.ndarray]]:
    rows, cols = shape
    r = 0.27 * min(rows, cols)
    cfg = HardFrames(shape=shape, frames=n + 3, reference_frames=3, radius=(0.25 * r, r), cnr=3.0, noise=8.0,
                     specks=40 if not shape[0] < 400 else 6, seed=5)  # fmt: skip
    drawn = [img for img, _ in hard_frames(cfg)]
    ref = choose_reference(iter([Frame(i, str(i), i, None, img) for i, img in enumerate(drawn[:4])]), 8, {}, 120)
    return ref.image, drawn[3:]


def _segment_fps(ref: np.ndarray, frames: list[np.ndarray], repeats: int, calls: int) -> float:
    seg = Segmenter(ref)
    for f in frames[:3]:
        seg(f)
    fps = []
    for _ in range(repeats):
        t = time.perf_counter()
        for k in range(calls):
            seg(frames[k % len(frames)])
        fps.append(calls / (time.perf_counter() - t))
    return float(statistics.median(fps))


def run_bench(quick: bool = False) -> dict[str, float]:
    """Measure the frames figures; returns segment_fps, video_fps and extras (see module docstring)."""
    shape = (240, 320) if quick else (1200, 1600)
    n_frames = 8 if quick else 24
    repeats = 2 if quick else 5
    calls = 16 if quick else 240
    threads_before = cv2.getNumThreads()
    result: dict[str, float] = {"width_px": float(shape[1]), "height_px": float(shape[0])}
    try:
        cv2.setNumThreads(1)
        ref, frames = _frames(shape, n_frames)
        result["segment_fps"] = _segment_fps(ref, frames, repeats, calls)
        result["segment_ms_median"] = 1000.0 / result["segment_fps"]
        hard_ref, hard = _hard_frames(shape, max(2, n_frames // 4))
        result["segment_hard_fps"] = _segment_fps(hard_ref, hard, repeats, calls // 2)
        with tempfile.TemporaryDirectory(prefix="contactlab-bench-") as tmp:
            path = Path(tmp) / "bench.avi"
            vw = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), 25.0, (shape[1], shape[0]), isColor=False)
            n_video = 3 * n_frames if not quick else n_frames
            for i in range(n_video):
                vw.write(ref if i < 3 else frames[i % n_frames])
            vw.release()
            dec = []
            for _ in range(repeats):
                t = time.perf_counter()
                k = sum(1 for _ in iter_frames(path))
                dec.append(k / (time.perf_counter() - t))
            result["decode_fps"] = float(statistics.median(dec))
            vfps = []
            for _ in range(repeats):
                t = time.perf_counter()
                res = analyse_frames(path, px_per_mm=10.0, changes_every=0, threaded=True)
                vfps.append(len(res.table) / (time.perf_counter() - t))
            result["video_fps"] = float(statistics.median(vfps))
            result["video_frames"] = float(n_video)
            # memory flat in the number of frames: traced peak over a third of the video and over all of it
            import tracemalloc

            for key, limit in (("video_peak_mb_third", n_video // 3), ("video_peak_mb_all", None)):
                tracemalloc.start()
                analyse_frames(path, px_per_mm=10.0, changes_every=0, threaded=True, max_frames=limit)
                result[key] = tracemalloc.get_traced_memory()[1] / 2**20
                tracemalloc.stop()
        result["repeats"] = float(repeats)
    finally:
        cv2.setNumThreads(threads_before)
    return result


if __name__ == "__main__":  # pragma: no cover
    import json

    print(json.dumps(run_bench(), indent=2))
