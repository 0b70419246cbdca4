"""Reading experiment frames: image folders, globs, lists of paths and video files, streamed.

Frames come in natural order (frame2 before frame10) as :class:`Frame` records, grey at their own
bit depth (uint8 or uint16). An unreadable or truncated image, or a number missing from a numbered
image sequence, comes as a Frame without an image and with the reason in ``error``, so a run can
go on past it. :func:`threaded` moves the decoding into a reader thread feeding a bounded queue.
"""

from __future__ import annotations

import glob as _glob
import queue
import re
import threading
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from contactlab.errors import InputError

__all__ = [
    "IMAGE_SUFFIXES",
    "VIDEO_SUFFIXES",
    "Frame",
    "natural_key",
    "list_images",
    "read_image",
    "to_grey",
    "iter_frames",
    "threaded",
]

IMAGE_SUFFIXES = (".png", ".tif", ".tiff", ".jpg", ".jpeg", ".bmp")
VIDEO_SUFFIXES = (".avi", ".mp4", ".mov", ".mkv", ".m4v", ".wmv", ".mpg", ".mpeg")
_NUM = re.compile(r"(\d+(?:\.\d+)?)")


def natural_key(name: str) -> tuple:
    """Sort key so that frame2 < frame10 (numbers compared as numbers)."""
    parts = re.split(r"(\d+)", name)
    return tuple(int(p) if p.isdigit() else p.lower() for p in parts)


def _name_number(path: str | Path) -> float | None:
    nums = _NUM.findall(Path(path).stem)
    return float(nums[-1]) if nums else None


def list_images(source: str | Path) -> list[Path]:
    """The image files of a folder or a glob pattern, in natural order."""
    s = str(source)
    if any(c in s for c in "*?["):
        paths = [Path(p) for p in _glob.glob(s)]
    else:
        paths = [p for p in Path(s).iterdir()]
    paths = [p for p in paths if p.is_file() and p.suffix.lower() in IMAGE_SUFFIXES]
    return sorted(paths, key=lambda p: natural_key(p.name))


def read_image(path: str | Path) -> np.ndarray:
    """Read one grey-scale image at its own bit depth (uint8 or uint16); raises OSError if unreadable.

    Colour images are converted to grey; 16-bit images keep 16 bits (cv2.IMREAD_UNCHANGED).
    A truncated or missing file raises OSError (cv2.imread returns None for it).
    """
    img = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if img is None:
        raise OSError(f"{path}: unreadable or truncated image")
    return to_grey(img)


def to_grey(img: np.ndarray) -> np.ndarray:
    if img.ndim == 3:
        if img.shape[2] == 4:
            img = cv2.cvtColor(img, cv2.COLOR_BGRA2GRAY)
        elif img.shape[2] == 3:
            img = cv2.cvtColor(img, cv2.COLOR_BGR2GRAY)
        else:
            img = img[..., 0]
    if img.dtype not in (np.uint8, np.uint16):
        if np.issubdtype(img.dtype, np.floating):
            img = np.clip(img * (255.0 if img.max() <= 1.0 else 1.0), 0, 65535).astype(np.uint16)
        else:
            img = np.clip(img, 0, 65535).astype(np.uint16)
    return np.ascontiguousarray(img)


@dataclass
class Frame:
    """One frame as read: index in the sequence, file or video name, number, video time, image or error."""

    index: int
    name: str
    number: float | None
    video_t_s: float | None
    image: np.ndarray | None
    error: str = ""


def _iter_video(path: Path) -> Iterator[Frame]:
    cap = cv2.VideoCapture(str(path))
    if not cap.isOpened():
        raise InputError(f"source {path}: cannot open the video (codec not supported?)")
    fps = cap.get(cv2.CAP_PROP_FPS) or 0.0
    i = 0
    try:
        while True:
            ok, img = cap.read()
            if not ok:
                break
            ms = cap.get(cv2.CAP_PROP_POS_MSEC)
            t = ms / 1000.0 if ms and ms > 0 else (i / fps if fps > 0 else None)
            yield Frame(i, f"{path.name}#{i}", float(i), t, to_grey(img))
            i += 1
    finally:
        cap.release()


def _iter_images(paths: Sequence[Path]) -> Iterator[Frame]:
    nums = [_name_number(p) for p in paths]
    ints = all(n is not None and float(n).is_integer() for n in nums) and len(set(nums)) == len(nums)
    step = None
    if ints and len(nums) > 2:
        diffs = np.diff(np.asarray(nums, dtype=float))
        vals, counts = np.unique(diffs, return_counts=True)
        step = float(vals[np.argmax(counts)])
        # a frame counter with gaps: every step a whole multiple of the usual one (else the numbers
        # are, e.g., times of irregular frames and nothing is missing)
        if step <= 0 or not np.allclose(np.mod(diffs, step), 0.0):
            step = None
    i = 0
    prev = None
    for p, n in zip(paths, nums, strict=True):
        if step is not None and prev is not None:
            k = prev + step
            while k < n - 1e-9:  # a frame missing from the numbered sequence
                yield Frame(i, f"(missing {int(k)})", k, None, None, "missing frame")
                i += 1
                k += step
        try:
            img = read_image(p)
            err = ""
        except OSError as exc:
            img, err = None, str(exc)
        yield Frame(i, p.name, n if n is not None else None, None, img, err)
        i += 1
        prev = n


def iter_frames(source: str | Path | Sequence[str | Path]) -> Iterator[Frame]:
    """Stream the frames of a video file, an image folder, a glob, or a list of image paths.

    Numbered image sequences with gaps yield ``Frame(image=None, error="missing frame")`` for the
    missing numbers; unreadable images yield ``image=None`` with the reason in ``error``.
    """
    if isinstance(source, (list, tuple)):
        return _iter_images([Path(p) for p in source])
    s = str(source)
    p = Path(s)
    if p.is_file():
        if p.suffix.lower() in VIDEO_SUFFIXES:
            return _iter_video(p)
        if p.suffix.lower() in IMAGE_SUFFIXES:
            return _iter_images([p])
        raise InputError(f"source {p}: not a video ({', '.join(VIDEO_SUFFIXES)}) nor an image")
    if p.is_dir() or any(c in s for c in "*?["):
        paths = list_images(s)
        if not paths:
            raise InputError(f"source {s}: no images ({', '.join(IMAGE_SUFFIXES)}) found")
        return _iter_images(paths)
    raise InputError(f"source {s}: no such file, folder or glob match")


def threaded(it: Iterator[Frame], maxsize: int = 8) -> Iterator[Frame]:
    """Run a frame iterator in a reader thread (decoding overlaps processing); bounded memory."""
    q: queue.Queue = queue.Queue(maxsize=maxsize)
    stop = threading.Event()
    sentinel = object()

    def work() -> None:
        try:
            for fr in it:
                while not stop.is_set():
                    try:
                        q.put(fr, timeout=0.1)
                        break
                    except queue.Full:
                        continue
                if stop.is_set():
                    return
        except BaseException as exc:  # re-raised in the consumer
            q.put(exc)
        finally:
            close = getattr(it, "close", None)
            if close is not None:  # releases a video capture at once
                close()
            q.put(sentinel)

    th = threading.Thread(target=work, name="contactlab-frame-reader", daemon=True)
    th.start()
    try:
        while True:
            item = q.get()
            if item is sentinel:
                break
            if isinstance(item, BaseException):
                raise item
            yield item
    finally:
        stop.set()
        while th.is_alive():
            try:
                q.get_nowait()
            except queue.Empty:
                th.join(0.05)
