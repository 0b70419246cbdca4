"""analysis: contact area from experiment frames, friction curves and their landmarks, reports.

Public API (heavy modules are imported on first use, so ``contactlab --help`` stays fast):

- :func:`measure_frames` (source, ...) -> DataFrame of area.csv; :func:`analyse_frames` -> a
  :class:`~analysis.frames.FramesResult` with ``.table``, ``.summary``, ``.save(dir)``;
  :func:`segment` (frame, reference, ...) -> :class:`~analysis.frames.Segmentation`.
- :func:`compute_curves` (forces, area, ...) -> (curves DataFrame, summary dict);
  :func:`analyse_curves` (files or a lattice ``--run`` directory) -> ``CurvesResult`` with ``.save``.
  Its steps: :mod:`analysis.logs` (reading, merging), :mod:`analysis.phases` (phases, reversals),
  :mod:`analysis.landmarks` (one function per landmark).
- :mod:`analysis.synthetic`: frames and force logs of known truth.
- :func:`demo_frames` (sample_dir, out_dir, quiet) -> the PNG figures of a sample experiment.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

__all__ = [
    "measure_frames",
    "analyse_frames",
    "segment",
    "compute_curves",
    "analyse_curves",
    "demo_frames",
    "read_calibration",
]

_LAZY = {
    "measure_frames": "analysis.frames",
    "analyse_frames": "analysis.frames",
    "segment": "analysis.frames",
    "Segmenter": "analysis.frames",
    "FramesResult": "analysis.frames",
    "compute_curves": "analysis.curves",
    "analyse_curves": "analysis.curves",
    "CurvesResult": "analysis.curves",
}

if TYPE_CHECKING:  # pragma: no cover
    from analysis.curves import CurvesResult, analyse_curves, compute_curves  # noqa: F401
    from analysis.frames import FramesResult, Segmenter, analyse_frames, measure_frames, segment  # noqa: F401


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'analysis' has no attribute {name!r}")


def read_calibration(sample_dir: str | Path) -> dict:
    """The calibration of an experiment folder: ``calibration.json`` or ``calibration.toml``.

    Keys (all optional): px_per_mm, interval_s, radius_mm, modulus_MPa, poisson, depth_mm,
    polarity, direction, reference (an image file name in the folder).
    """
    import json
    import tomllib

    from contactlab.errors import InputError

    d = Path(sample_dir)
    for name in ("calibration.json", "calibration.toml"):
        p = d / name
        if p.is_file():
            try:
                return json.loads(p.read_text()) if p.suffix == ".json" else tomllib.loads(p.read_text())
            except (json.JSONDecodeError, tomllib.TOMLDecodeError) as exc:
                raise InputError(f"{p}: not readable ({exc})") from exc
    return {}


def demo_frames(sample_dir: Path, out_dir: Path, quiet: bool = True) -> list[Path]:
    """Analyse a sample experiment folder into out_dir; returns the PNG figures written.

    sample_dir holds ``frames/`` (images) or one video file, ``forces.csv`` and a calibration
    (:func:`read_calibration`); :func:`analysis.synthetic.write_experiment` writes such a folder.
    Writes ``out_dir/frames/`` (area.csv, summary.json, changes/, area.png) and ``out_dir/curves/``
    (curves.csv, summary.json, curves.png, zoom.png).
    """
    import numpy as np

    from analysis.commands import snapshots_from_changes
    from analysis.curves import analyse_curves
    from analysis.figures import area_figure, default_zoom, figure2, figure3
    from analysis.frames import VIDEO_SUFFIXES, analyse_frames, change_snapshots
    from contactlab.errors import InputError

    sample_dir, out_dir = Path(sample_dir), Path(out_dir)
    cal = read_calibration(sample_dir)
    source: Path | None = sample_dir / "frames" if (sample_dir / "frames").is_dir() else None
    if source is None:
        vids = sorted(p for p in sample_dir.iterdir() if p.suffix.lower() in VIDEO_SUFFIXES)
        source = vids[0] if vids else None
    if source is None:
        raise InputError(f"{sample_dir}: no frames/ folder and no video file")
    ref = cal.get("reference")
    fdir, cdir = out_dir / "frames", out_dir / "curves"
    res = analyse_frames(
        source, px_per_mm=cal.get("px_per_mm"), interval=cal.get("interval_s"),
        reference=sample_dir / ref if ref else None, polarity=cal.get("polarity", "auto"),
        direction=cal.get("direction", "+x"), changes_dir=fdir / "changes", changes_every=1, progress=not quiet,
    )  # fmt: skip
    res.save(fdir)
    figs = [area_figure(res.table, fdir / "area.png")]
    forces = sample_dir / "forces.csv"
    if forces.is_file():
        cur = analyse_curves(
            forces, fdir / "area.csv", radius=cal.get("radius_mm"), modulus=cal.get("modulus_MPa"),
            poisson=cal.get("poisson", 0.5), depth=cal.get("depth_mm"),
        )  # fmt: skip
        cur.save(cdir)
        figs.insert(0, figure2([(cur.label, cur.curves, cur.summary)], cdir / "curves.png"))
        window = default_zoom(cur.curves, cur.summary)
        tab = res.table
        inwin = tab.loc[tab["ok"] & (tab["t_s"] >= window[0]) & (tab["t_s"] <= window[1])]
        if len(inwin) >= 2:  # six frames of the window against the first of them, as in the seed's Fig. 3
            pick = inwin.iloc[np.linspace(0, len(inwin) - 1, min(6, len(inwin))).round().astype(int)]
            pics = change_snapshots(source, pick["frame"].tolist(), reference=sample_dir / ref if ref else None,
                                    polarity=res.summary["polarity"] or "auto")  # fmt: skip
            snaps = list(zip(pick["t_s"].tolist(), pics, strict=False))
        else:
            snaps = snapshots_from_changes(fdir, window)
        figs.insert(1, figure3(cur.curves, cdir / "zoom.png", window=window, snapshots=snaps, summary=cur.summary))
    return figs
