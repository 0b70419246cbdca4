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
- :mod:`analysis.sample`: the bundled sample experiment (:func:`~analysis.sample.sample_dir`,
  its generator and model, :func:`~analysis.sample.demo_frames` for the demo).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

__all__ = [
    "measure_frames",
    "analyse_frames",
    "segment",
    "compute_curves",
    "analyse_curves",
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
