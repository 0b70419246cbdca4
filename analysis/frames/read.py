"""Reading experiment frames: image folders, globs, lists of paths and video files, streamed.

Frames come in natural order (frame2 before frame10) as :class:`Frame` records, grey at their own
bit depth (uint8 or uint16). Decoding is checked, not trusted: a frame that cannot be read, is
truncated or decodes with errors comes as a Frame without an image and with the reason in
``error``, so a run can go on past it and its row says why. The checks (:func:`decode_image`):

- the file's structure: a JPEG must end with its end-of-image marker after the last scan, a PNG
  with its IEND chunk after the last image data (libjpeg fills a truncated JPEG with grey and
  only warns; these are the markers that say a file is whole);
- what the decoder says: libjpeg reports damaged data ("Corrupt JPEG data", "Premature end of
  JPEG file") on the C-level stderr only, so each decoding is watched
  (:mod:`contactlab.native_stderr`); any libjpeg message, or a message of another decoder that
  says "error", makes the frame bad.

A video has as many rows as its container announces (``CAP_PROP_FRAME_COUNT``): each frame is
placed by its own time stamp, so a frame the decoder drops or fails is a bad row at its own
index, never a shift of the later frames; frames after the end of a video shorter than its
header says are bad rows too, and :class:`ReadStats` says the video is incomplete. Motion-JPEG
videos (MJPG AVI, the lab's usual format) are read packet by packet and each packet is decoded
and checked like a JPEG file.

An image folder (or glob, or list of paths) is a sequence, read as such (:func:`image_sequence`):

- hidden files (macOS ``._*`` AppleDouble metadata, other dot-files) are left out, and listed;
- the sequence's pattern is the file-name template (every number replaced by ``<n>``, the
  extension included) that a majority of the files follow; a file outside it (``preview.jpg``
  among ``t_<s>.jpg``) is left out, and listed, and never changes how the others are timed;
- a frame's number is the number that varies along the sequence and increases strictly
  (``img007_exp0.5ms.png``: 7, not the constant exposure 0.5); when no number does, the names
  give no time and :attr:`SourceInfo.time_note` says why (a constant number is never a time);
- the sequence's common (majority) size wins: a frame of another size is a bad row with the
  reason, as is a broken symbolic link (with its target).

A number missing from a numbered image sequence is a bad row too. :func:`threaded` moves the
decoding into a reader thread feeding a bounded queue.
"""

from __future__ import annotations

import glob as _glob
import os
import queue
import re
import threading
import time
from collections import Counter
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np

from contactlab import native_stderr
from contactlab.errors import InputError

__all__ = [
    "IMAGE_SUFFIXES",
    "VIDEO_SUFFIXES",
    "Frame",
    "ReadStats",
    "SourceInfo",
    "ImageSequence",
    "natural_key",
    "list_images",
    "image_sequence",
    "read_image",
    "decode_image",
    "to_grey",
    "iter_frames",
    "probe",
    "common_shape",
    "threaded",
]

IMAGE_SUFFIXES = (".png", ".tif", ".tiff", ".jpg", ".jpeg", ".bmp")
VIDEO_SUFFIXES = (".avi", ".mp4", ".mov", ".mkv", ".m4v", ".wmv", ".mpg", ".mpeg")
_NUM = re.compile(r"(\d+(?:\.\d+)?)")
#: the codecs whose packets are JPEG images (decoded and checked one by one)
_JPEG_FOURCCS = {"MJPG", "JPEG", "AVRN", "DMB1", "MJPA", "AVDJ"}
#: failed reads in a row after which a video is taken to end there (each one a seek past a frame)
_MAX_FAILED_READS = 8


def natural_key(name: str) -> tuple:
    """Sort key so that frame2 < frame10 (numbers compared as numbers)."""
    parts = re.split(r"(\d+)", name)
    return tuple(int(p) if p.isdigit() else p.lower() for p in parts)


def _hidden_why(name: str) -> str:
    """Why a file is not a frame by its name alone ("" when it may be one)."""
    if name.startswith("._"):
        return "macOS AppleDouble metadata (a ._ file), not a frame"
    if name.startswith("."):
        return "hidden file (its name starts with a dot), not a frame"
    return ""


def _listing(source: str | Path) -> tuple[list[Path], list[tuple[str, str]]]:
    """(the image files of a folder or glob in natural order, the hidden ones left out as (name, why)).

    Broken symbolic links with an image suffix are kept: they become bad rows saying so.
    """
    s = str(source)
    if any(c in s for c in "*?["):
        paths = [Path(p) for p in _glob.glob(s)]  # a glob matches no dot-file unless it asks for one
    else:
        paths = list(Path(s).iterdir())
    images = [p for p in paths if p.suffix.lower() in IMAGE_SUFFIXES and (p.is_file() or _broken_link(p))]
    images.sort(key=lambda p: natural_key(p.name))
    kept = [p for p in images if not _hidden_why(p.name)]
    hidden = [(p.name, _hidden_why(p.name)) for p in images if _hidden_why(p.name)]
    return kept, hidden


def _broken_link(p: Path) -> bool:
    return p.is_symlink() and not p.exists()


def list_images(source: str | Path) -> list[Path]:
    """The image files of a folder or a glob pattern, in natural order (hidden files left out)."""
    return _listing(source)[0]


def _template(name: str) -> str:
    """A file name with every number as ``<n>``, lower case, one spelling per extension."""
    p = Path(name)
    ext = {".jpeg": ".jpg", ".tiff": ".tif"}.get(p.suffix.lower(), p.suffix.lower())
    return _NUM.sub("<n>", p.stem).lower() + ext


def _numbers(name: str) -> tuple[float, ...]:
    return tuple(float(v) for v in _NUM.findall(Path(name).stem))


@dataclass(frozen=True)
class ImageSequence:
    """An image source read as a sequence (see the module docstring).

    paths: the frames' files, in order; numbers: each one's number (None: the names give none);
    left_out: (name, why) of the files left out (hidden, outside the pattern); pattern: the names'
    template ("" without one); time_note: why the names give no time ("" when they do).
    """

    paths: tuple[Path, ...]
    numbers: tuple[float | None, ...]
    left_out: tuple[tuple[str, str], ...] = ()
    pattern: str = ""
    time_note: str = ""

    @property
    def broken_links(self) -> tuple[Path, ...]:
        """The frames' files that are broken symbolic links."""
        return tuple(p for p in self.paths if _broken_link(p))


def _sequence(paths: Sequence[Path], hidden: Sequence[tuple[str, str]] = ()) -> ImageSequence:
    """The sequence of image files (in natural order): the pattern, the numbers, the files left out."""
    left = list(hidden)
    groups = Counter(_template(p.name) for p in paths if _NUM.search(p.stem))
    pattern = ""
    if groups:
        best, count = groups.most_common(1)[0]
        if 2 * count > len(paths):  # a majority of the files: the sequence's pattern
            pattern = best
            outside = [p for p in paths if _template(p.name) != best]
            why = f"outside the sequence's pattern {best} ({count} files)"
            left += [(p.name, why) for p in outside]
            paths = [p for p in paths if _template(p.name) == best]
    if not pattern:
        note = "no number in the file names" if not groups else "the file names follow no common pattern"
        return ImageSequence(tuple(paths), (None,) * len(paths), tuple(left), "", note)
    vals = [_numbers(p.name) for p in paths]
    order = sorted(range(len(paths)), key=lambda i: (vals[i], natural_key(paths[i].name)))  # decimals as numbers
    paths = [paths[i] for i in order]
    cols = np.asarray([vals[i] for i in order], dtype=float).reshape(len(paths), -1)
    if len(paths) == 1:
        return ImageSequence(tuple(paths), (float(cols[0, -1]),), tuple(left), pattern)
    rising = [j for j in range(cols.shape[1]) if np.all(np.diff(cols[:, j]) > 0)]
    if not rising:
        varying = [j for j in range(cols.shape[1]) if np.ptp(cols[:, j]) > 0]
        if not varying:
            note = f"every name of the pattern {pattern} holds the same number(s)"
        else:
            j = varying[-1]
            k = int(np.flatnonzero(np.diff(cols[:, j]) <= 0)[0])
            note = (
                f"no number of the pattern {pattern} increases along the sequence ({paths[k + 1].name} comes "
                f"after {paths[k].name})"
            )
        return ImageSequence(tuple(paths), (None,) * len(paths), tuple(left), pattern, note)
    j = rising[-1]
    return ImageSequence(tuple(paths), tuple(float(v) for v in cols[:, j]), tuple(left), pattern)


def image_sequence(source: str | Path | Sequence[str | Path]) -> ImageSequence | None:
    """The image sequence of a folder, glob, list of paths or single image (None for a video).

    Raises InputError when the source does not exist, is neither a video nor an image, or holds no
    image that is not left out (see the module docstring and :class:`ImageSequence`).
    """
    if isinstance(source, list | tuple):
        paths = [Path(p) for p in source]
        hidden = [(p.name, _hidden_why(p.name)) for p in paths if _hidden_why(p.name)]
        seq = _sequence([p for p in paths if not _hidden_why(p.name)], hidden)
        if not seq.paths:
            raise InputError(f"source: no images among the {len(paths)} files given ({_left_out_text(seq)})")
        return seq
    s = str(source)
    p = Path(s)
    if p.is_file():
        if p.suffix.lower() in VIDEO_SUFFIXES:
            return None
        if p.suffix.lower() in IMAGE_SUFFIXES:
            return _sequence([p])
        raise InputError(f"source {p}: not a video ({', '.join(VIDEO_SUFFIXES)}) nor an image")
    if p.is_dir() or any(c in s for c in "*?["):
        paths, hidden = _listing(s)
        if not paths:
            more = f"; left out {len(hidden)} hidden file(s): {hidden[0][0]} ..." if hidden else ""
            raise InputError(f"source {s}: no images ({', '.join(IMAGE_SUFFIXES)}) found{more}")
        return _sequence(paths, hidden)
    if _broken_link(p):
        raise InputError(f"source {s}: a broken symbolic link (its target {os.readlink(p)} does not exist)")
    raise InputError(f"source {s}: no such file, folder or glob match")


def _left_out_text(seq: ImageSequence) -> str:
    if not seq.left_out:
        return "none left out"
    more = f" and {len(seq.left_out) - 1} more" if len(seq.left_out) > 1 else ""
    return f"left out: {seq.left_out[0][0]} ({seq.left_out[0][1]}){more}"


def _structure_problem(data: bytes) -> str:
    """Why the bytes are not a whole JPEG or PNG ("" when whole, or of another format)."""
    if data[:2] == b"\xff\xd8":
        eoi, sos = data.rfind(b"\xff\xd9"), data.rfind(b"\xff\xda")
        if sos < 0:
            return "truncated or damaged JPEG: no image data (start-of-scan marker)"
        if eoi < sos:
            return "truncated JPEG: no end-of-image marker after the image data"
    elif data[:8] == b"\x89PNG\r\n\x1a\n" and data.rfind(b"IEND") < max(8, data.rfind(b"IDAT")):
        return "truncated PNG: no IEND chunk after the image data"
    return ""


def decode_image(data: bytes | np.ndarray, name: str = "image") -> np.ndarray:
    """Decode an encoded image (JPEG, PNG, TIFF, BMP) to grey at its own bit depth, checked.

    Raises OSError naming ``name`` and the reason when the data are truncated, cannot be decoded
    or the decoder reports errors (see the module docstring).
    """
    buf = np.frombuffer(data, dtype=np.uint8) if isinstance(data, bytes | bytearray | memoryview) else data
    buf = buf.reshape(-1)
    if buf.size == 0:
        raise OSError(f"{name}: empty file")
    problem = _structure_problem(data if isinstance(data, bytes) else buf.tobytes())
    if problem:
        raise OSError(f"{name}: {problem}")
    with native_stderr.native_stderr_to(None) as chatter:
        mark = chatter.mark()
        img = cv2.imdecode(buf, cv2.IMREAD_UNCHANGED)
        said = chatter.since(mark)
    jpeg = buf[:2].tobytes() == b"\xff\xd8"
    if img is None:
        raise OSError(f"{name}: unreadable or truncated image" + (f" ({said[0]})" if said else ""))
    bad = said if jpeg else [s for s in said if "error" in s.lower()]
    if bad:
        raise OSError(f"{name}: decoded with errors ({bad[0]})")
    return to_grey(img)


def read_image(path: str | Path) -> np.ndarray:
    """Read one grey-scale image at its own bit depth (uint8 or uint16); raises OSError if unreadable.

    Colour images are converted to grey; 16-bit images keep 16 bits (cv2.IMREAD_UNCHANGED).
    A missing, truncated or damaged file raises OSError with the reason (:func:`decode_image`).
    """
    if _broken_link(Path(path)):
        raise OSError(f"{path}: a broken symbolic link (its target {os.readlink(path)} does not exist)")
    try:
        data = Path(path).read_bytes()
    except OSError as exc:
        raise OSError(f"{path}: cannot read ({exc.strerror or exc})") from None
    return decode_image(data, str(path))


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


@dataclass
class ReadStats:
    """What reading a source found (filled in while its frames stream; final once they end).

    announced: the frames a video's container announces (None: images, or not announced);
    decoded: frames decoded well; missing_at_end: announced frames after the video's last
    readable one (the video is shorter than its header says); dropped: frames inside the video
    that the decoder dropped or failed (bad rows at their own index); shape: the image
    sequence's common (majority) size (rows, cols), None before it is known or for a video;
    wrong_size: names of the frames of another size (bad rows); broken_links: names of the frames
    whose files are broken symbolic links (bad rows).
    """

    announced: int | None = None
    decoded: int = 0
    missing_at_end: int = 0
    dropped: int = 0
    shape: tuple[int, int] | None = None
    wrong_size: list[str] = field(default_factory=list)
    broken_links: list[str] = field(default_factory=list)

    @property
    def incomplete(self) -> bool:
        return self.missing_at_end > 0


@dataclass(frozen=True)
class SourceInfo:
    """What :func:`probe` learns of a source cheaply: kind ("video" or "images"), frames (the
    rows a run will have; None when a video does not announce them), shape (rows, cols): the
    common (majority) size of an image sequence, a video's size (None if unknown), unnumbered:
    names without a number (images), left_out: (name, why) of the files left out of the
    sequence (hidden, outside its pattern), pattern: the names' template, time_note: why the
    names give no time ("" when they do; see :class:`ImageSequence`)."""

    kind: str
    frames: int | None
    shape: tuple[int, int] | None
    unnumbered: tuple[str, ...] = ()
    left_out: tuple[tuple[str, str], ...] = ()
    pattern: str = ""
    time_note: str = ""


def _fourcc(cap: cv2.VideoCapture) -> str:
    code = int(cap.get(cv2.CAP_PROP_FOURCC))
    return "".join(chr((code >> (8 * k)) & 0xFF) for k in range(4)).upper()


def _open_video(path: Path) -> cv2.VideoCapture:
    """The opened video; InputError naming it (and what the demuxer said) when it cannot be opened."""
    with native_stderr.native_stderr_to(None, replay=False) as chatter:
        mark = chatter.mark()
        cap = cv2.VideoCapture(str(path))
        said = chatter.since(mark)
    if not cap.isOpened():
        cap.release()
        why = said[-1].split("] ", 1)[-1] if said else "truncated or damaged, or a codec OpenCV cannot read"
        raise InputError(f"source {path}: cannot open the video ({why})")
    return cap


def _iter_video(path: Path, stats: ReadStats) -> Iterator[Frame]:
    with native_stderr.native_stderr_to(None) as chatter:
        cap = _open_video(path)
        try:
            fps = cap.get(cv2.CAP_PROP_FPS) or 0.0
            n = int(cap.get(cv2.CAP_PROP_FRAME_COUNT) or 0)
            stats.announced = n if n > 0 else None
            size = (int(cap.get(cv2.CAP_PROP_FRAME_HEIGHT)), int(cap.get(cv2.CAP_PROP_FRAME_WIDTH)))
            raw = _fourcc(cap) in _JPEG_FOURCCS and cap.set(cv2.CAP_PROP_FORMAT, -1)
            yield from _video_frames(cap, path, stats, fps, raw, size, chatter)
        finally:
            cap.release()


def _video_frames(cap, path: Path, stats: ReadStats, fps: float, raw: bool, size, chatter) -> Iterator[Frame]:
    n = stats.announced
    next_k = 0  # the first index not yet given a row
    pos = 0  # where the reader is (a failed read seeks past pos)
    fails = 0

    def bad(k: int, why: str) -> Frame:
        return Frame(k, f"{path.name}#{k}", float(k), k / fps if fps > 0 else None, None, why)

    while True:
        mark = chatter.mark()
        ok = cap.grab()
        k = -1
        if ok:
            ms = cap.get(cv2.CAP_PROP_POS_MSEC)
            k = int(round(ms * fps / 1000.0)) if fps > 0 and ms >= 0 else next_k
            ok, data = cap.retrieve()
        if not ok or k < next_k:  # no frame, or one already given a row (a seek went back)
            if n is None or next_k >= n:  # the end
                break
            fails += 1
            if fails > _MAX_FAILED_READS:
                break
            pos = max(pos, next_k) + 1
            cap.set(cv2.CAP_PROP_POS_FRAMES, pos)
            continue
        fails = 0
        pos = k + 1
        for j in range(next_k, k):  # dropped by the decoder: a bad row at its own index
            stats.dropped += 1
            yield bad(j, "not decoded: the decoder dropped or failed this frame")
        t = ms / 1000.0 if fps > 0 else None
        err = ""
        img = None
        try:
            if raw:
                img = decode_image(data, f"{path.name}#{k}")
                if img.shape != size and size[0] > 0 and k == 0:
                    raw = False  # packets that are not whole frames (e.g. interlaced fields): let ffmpeg decode
                    cap.set(cv2.CAP_PROP_FORMAT, 0)
                    cap.set(cv2.CAP_PROP_POS_FRAMES, 0)
                    stats.decoded, next_k, pos = 0, 0, 0
                    continue
            else:
                said = [s for s in chatter.since(mark) if "error" in s.lower() or "corrupt" in s.lower()]
                if said:
                    raise OSError(f"{path.name}#{k}: decoded with errors ({said[0]})")
                img = to_grey(data)
        except OSError as exc:
            img, err = None, str(exc)
        if img is not None:
            stats.decoded += 1
        yield Frame(k, f"{path.name}#{k}", float(k), t, img, err)
        next_k = k + 1
    if n is not None and next_k < n:
        stats.missing_at_end = n - next_k
        last = next_k - 1
        why = f"not read: the video yields no frame after frame {last} (its header announces {n})"
        for j in range(next_k, n):
            yield bad(j, why)


def _image_plan(seq: ImageSequence) -> list[tuple[str, float | None, Path | None]]:
    """(name, number, path or None for a number missing from the sequence) of every row."""
    nums = list(seq.numbers)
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
    plan: list[tuple[str, float | None, Path | None]] = []
    prev = None
    for p, n in zip(seq.paths, nums, strict=True):
        if step is not None and prev is not None:
            k = prev + step
            while k < n - 1e-9:  # a frame missing from the numbered sequence
                plan.append((f"(missing {int(k)})", k, None))
                k += step
        plan.append((p.name, n, p))
        prev = n
    return plan


#: (path, size, mtime) -> (rows, cols) of the image headers read (a run probes a sequence twice)
_SIZES: dict[tuple[str, int, int], tuple[int, int] | None] = {}


def _header_size(p: Path) -> tuple[int, int] | None:
    """(rows, cols) of an image from its header, without decoding it (None when it cannot say)."""
    try:
        st = p.stat()
    except OSError:
        return None
    key = (str(p), st.st_size, st.st_mtime_ns)
    if key not in _SIZES:
        size = None
        try:
            from PIL import Image

            with Image.open(p) as im:
                size = (int(im.size[1]), int(im.size[0]))
        except Exception:  # noqa: BLE001 - any file PIL cannot open: its decoding decides
            size = None
        if len(_SIZES) > 100_000:
            _SIZES.clear()
        _SIZES[key] = size
    return _SIZES[key]


def common_shape(paths: Sequence[Path]) -> tuple[tuple[int, int] | None, int]:
    """The common (majority) size (rows, cols) of image files and how many have it, from their
    headers (the first size of a tie; None when no header can be read)."""
    sizes = Counter(s for s in (_header_size(p) for p in paths) if s is not None)
    if not sizes:
        return None, 0
    top = max(sizes.values())
    first = next(s for s in (_header_size(p) for p in paths) if s is not None and sizes[s] == top)
    return first, top


def _size_error(name: str, shape: tuple[int, int], common: tuple[int, int], have: int, of: int) -> str:
    return (
        f"{name}: size {shape[1]}x{shape[0]} differs from the sequence's common {common[1]}x{common[0]} "
        f"({have} of {of} frames)"
    )


def _iter_images(seq: ImageSequence, stats: ReadStats) -> Iterator[Frame]:
    with native_stderr.native_stderr_to(None):
        common, have = common_shape(seq.paths)
        stats.shape = common
        for i, (name, n, p) in enumerate(_image_plan(seq)):
            if p is None:
                yield Frame(i, name, n, None, None, "missing frame")
                continue
            try:
                img, err = read_image(p), ""
            except OSError as exc:
                img, err = None, str(exc)
                if _broken_link(p):
                    stats.broken_links.append(name)
            if img is not None and common is None:
                common = stats.shape = img.shape  # no header could be read: the first frame decides
                have = len(seq.paths)
            if img is not None and img.shape != common:
                stats.wrong_size.append(name)
                img, err = None, _size_error(name, img.shape, common, have, len(seq.paths))
            if img is not None:
                stats.decoded += 1
            yield Frame(i, name, n, None, img, err)


def iter_frames(source: str | Path | Sequence[str | Path], stats: ReadStats | None = None) -> Iterator[Frame]:
    """Stream the frames of a video file, an image folder, a glob, or a list of image paths.

    Numbered image sequences with gaps yield ``Frame(image=None, error="missing frame")`` for the
    missing numbers; unreadable, truncated or damaged images and video frames, images of another
    size than the sequence's common one and broken symbolic links yield ``image=None`` with the
    reason in ``error`` (see the module docstring); hidden files and names outside the sequence's
    pattern are left out (:func:`image_sequence` lists them). ``stats``, if given, is filled in as
    the frames stream (:class:`ReadStats`).
    """
    stats = stats if stats is not None else ReadStats()
    seq = image_sequence(source)
    if seq is None:
        return _iter_video(Path(str(source)), stats)
    return _iter_images(seq, stats)


def probe(source: str | Path | Sequence[str | Path], need_shape: bool = True) -> SourceInfo:
    """What a run of ``source`` will meet, learnt cheaply (image headers, no frame decoded but,
    when no header can be read, the first readable one): see :class:`SourceInfo`. Raises
    InputError for a source that does not exist or holds no images, or a video that cannot be
    opened."""
    seq = image_sequence(source)
    if seq is None:
        with native_stderr.native_stderr_to(None, replay=False):
            cap = _open_video(Path(str(source)))
            try:
                n = int(cap.get(cv2.CAP_PROP_FRAME_COUNT) or 0)
                shape = (int(cap.get(cv2.CAP_PROP_FRAME_HEIGHT)), int(cap.get(cv2.CAP_PROP_FRAME_WIDTH)))
            finally:
                cap.release()
        return SourceInfo("video", n if n > 0 else None, shape if min(shape) > 0 else None)
    plan = _image_plan(seq)
    shape = None
    if need_shape:
        shape = common_shape(seq.paths)[0]
        if shape is None:
            with native_stderr.native_stderr_to(None, replay=False):
                shape = _first_shape(plan)
    unnumbered = tuple(p.name for p in seq.paths if not _NUM.search(p.stem))
    return SourceInfo("images", len(plan), shape, unnumbered, seq.left_out, seq.pattern, seq.time_note)


def _first_shape(plan: list[tuple[str, float | None, Path | None]]) -> tuple[int, int] | None:
    """The shape of the first readable image among the first 64 of a plan (None if none)."""
    for _, _, p in plan[:64]:
        if p is None:
            continue
        try:
            return read_image(p).shape  # type: ignore[return-value]
        except OSError:
            continue
    return None


def threaded(it: Iterator[Frame], maxsize: int = 8) -> Iterator[Frame]:
    """Run a frame iterator in a reader thread (decoding overlaps processing); bounded memory.

    Closing the returned generator (or an exception in the consumer, e.g. a signal) stops the
    reader: it is a daemon thread, waited for at most a second, so it never holds up an exit.
    """
    q: queue.Queue = queue.Queue(maxsize=maxsize)
    stop = threading.Event()
    sentinel = object()

    def put(item: object) -> bool:
        while not stop.is_set():
            try:
                q.put(item, timeout=0.1)
                return True
            except queue.Full:
                continue
        return False

    def work() -> None:
        try:
            for fr in it:
                if not put(fr):
                    return
        except BaseException as exc:  # re-raised in the consumer
            put(exc)
        finally:
            close = getattr(it, "close", None)
            if close is not None:  # releases a video capture at once
                try:
                    close()
                except Exception:  # noqa: BLE001 - a failing close must not hide the frames read
                    pass
            put(sentinel)

    th = threading.Thread(target=work, name="contactlab-frame-reader", daemon=True)
    th.start()
    try:
        while True:
            try:
                item = q.get(timeout=0.2)
            except queue.Empty:
                if not th.is_alive() and q.empty():
                    break
                continue
            if item is sentinel:
                break
            if isinstance(item, BaseException):
                raise item
            yield item
    finally:
        stop.set()
        deadline = time.monotonic() + 1.0
        while th.is_alive() and time.monotonic() < deadline:
            try:
                q.get_nowait()
            except queue.Empty:
                th.join(0.05)
