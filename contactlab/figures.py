"""Every figure a command writes goes through :func:`save`: the formats asked for, atomically, and
the rules a figure for a paper or a talk keeps, stated once (:func:`problems`) and checked on
every figure the code builds (tests/test_figure_rules.py).

Formats: ``--figure-format png,svg,pdf`` (the shared option of every command that writes figures)
sets :func:`set_formats`; the choice also travels in the environment variable
``CONTACTLAB_FIGURE_FORMAT``, so that forked children and a sweep's worker processes write the
same formats. A figure named ``x.png`` is then written as ``x.png``, ``x.svg`` and ``x.pdf``
beside each other; the default is PNG alone.

The rules (:func:`problems` returns each one a figure breaks, one sentence each):

- every axis that shows numbers has a label with its quantity and unit, the unit in brackets or
  parentheses (``(-)`` for a dimensionless one);
- an Axes with more than one line, band or marker set has a legend, and every one of them has a
  label in it (a guide such as a zero line is marked ``gid="guide"`` and needs none);
- every map (an image of a scalar field, a line coloured by a value) has a colour bar, or a
  legend of its states (a field of a few states: ``gid="states"``);
- no rainbow colour map (jet, hsv, rainbow, nipy_spectral, ...): perceptually uniform ones;
- every text is at least 8 pt at the saved size.

matplotlib is imported only when a figure is checked or saved.
"""

from __future__ import annotations

import contextlib
import os
import re
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any

from contactlab.errors import InputError

__all__ = [
    "FORMATS",
    "ENV",
    "parse_formats",
    "set_formats",
    "formats",
    "save",
    "observe",
    "problems",
    "MIN_FONT_PT",
    "RAINBOW",
]

#: what ``--figure-format`` accepts
FORMATS = ("png", "svg", "pdf")
#: the environment variable that carries the choice to child processes
ENV = "CONTACTLAB_FIGURE_FORMAT"
#: the smallest text at the saved size, points
MIN_FONT_PT = 8.0
#: colour maps that are not perceptually uniform (their lightness jumps: false edges in a map)
RAINBOW = frozenset({"jet", "hsv", "rainbow", "gist_rainbow", "nipy_spectral", "gist_ncar", "turbo", "spectral"})

_observers: list[Callable[[Any, Path], None]] = []


def parse_formats(text: str) -> tuple[str, ...]:
    """``"png,svg"`` -> ("png", "svg"); InputError naming the allowed formats otherwise."""
    items = [s.strip().lower().lstrip(".") for s in str(text).split(",") if s.strip()]
    bad = [s for s in items if s not in FORMATS]
    if not items or bad:
        raise InputError(
            f"--figure-format {text!r}: {', '.join(bad) or 'no format'} is not one of {', '.join(FORMATS)} "
            "(a comma-separated list, e.g. png,svg,pdf)"
        )
    return tuple(dict.fromkeys(items))


def set_formats(fmts: Sequence[str] | str) -> tuple[str, ...]:
    """Write every later figure in these formats (here and in child processes started later)."""
    chosen = parse_formats(fmts if isinstance(fmts, str) else ",".join(fmts))
    os.environ[ENV] = ",".join(chosen)
    return chosen


def formats() -> tuple[str, ...]:
    """The formats figures are written in now (``CONTACTLAB_FIGURE_FORMAT``; png by default)."""
    text = os.environ.get(ENV, "")
    try:
        return parse_formats(text) if text.strip() else ("png",)
    except InputError:
        return ("png",)


@contextlib.contextmanager
def observe(callback: Callable[[Any, Path], None]) -> Iterator[None]:
    """Call ``callback(figure, path)`` for every figure saved in this process meanwhile (the
    figure-rules test walks the Figure objects the code builds)."""
    _observers.append(callback)
    try:
        yield
    finally:
        _observers.remove(callback)


def save(fig: Any, target: str | Path, dpi: int = 110, **kwargs: Any) -> Path:
    """Write ``fig`` as ``target`` in every chosen format (``target`` with each one's suffix),
    each atomically; returns the path of the PNG, or of the first format written without one."""
    # contactlab.rundir: subprocess and platform, not wanted by `import contactlab.figures`
    from contactlab.rundir import atomic_path

    target = Path(target)
    for cb in list(_observers):
        cb(fig, target)
    chosen = formats()
    if chosen == ("png",):  # the default: exactly the name given, whatever its suffix
        with atomic_path(target) as tmp:
            fig.savefig(tmp, format="png", dpi=dpi, **kwargs)
        return target
    written = []
    for fmt in chosen:
        path = target.with_suffix("." + fmt)
        with atomic_path(path) as tmp:
            fig.savefig(tmp, format=fmt, dpi=dpi, **kwargs)
        written.append(path)
    png = target.with_suffix(".png")
    return png if png in written else written[0]


# ------------------------------------------------------------------------------------- the rules
_UNIT = re.compile(r"[\[(][^\[\]()]*[\])]")


def has_unit(label: str) -> bool:
    """The label names a unit in brackets or parentheses (``F_x (N)``, ``t [1/gamma]``, ``mu (-)``)."""
    return bool(_UNIT.search(label or ""))


def _shows_numbers(axis: Any, labels: Sequence[Any]) -> bool:
    return axis.get_visible() and any(t.get_visible() and t.get_text().strip() for t in labels)


def _legend_texts(ax: Any) -> set[str]:
    texts: set[str] = set()
    legends = [ax.get_legend(), *ax.figure.legends]
    for leg in legends:
        if leg is not None:
            texts |= {t.get_text() for t in leg.get_texts()}
    return texts


def _data_artists(ax: Any) -> list[Any]:
    """The lines, bands and marker sets of an Axes (not its guides nor its colour-mapped maps)."""
    from matplotlib.collections import Collection
    from matplotlib.contour import ContourSet
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    out = []
    for a in [*ax.lines, *ax.collections, *ax.patches]:
        if not a.get_visible() or a.get_gid() in ("guide", "states"):
            continue
        if isinstance(a, Collection) and a.get_array() is not None and not isinstance(a, ContourSet):
            continue  # a map (a line coloured by a value): a colour bar explains it
        if isinstance(a, Line2D | Collection | Patch):
            out.append(a)
    return out


def _scale(m: Any) -> tuple:
    return (m.get_cmap().name, *(round(float(v), 12) for v in m.get_clim()))


def _colorbars(fig: Any) -> set:
    """ids of the mappables that have a colour bar in ``fig``, and the (map, limits) of each such
    bar: maps drawn on one scale share one bar."""
    found: set = set()
    for ax in fig.axes:
        cb = getattr(ax, "_colorbar", None)
        if cb is not None:
            found.add(id(cb.mappable))
            found.add(_scale(cb.mappable))
    return found


def problems(fig: Any, name: str = "") -> list[str]:
    """Every rule of the module docstring that ``fig`` breaks, one sentence each (empty: none)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.cm import ScalarMappable
    from matplotlib.contour import ContourSet
    from matplotlib.text import Text

    if fig.canvas is None or not hasattr(fig.canvas, "get_renderer"):
        FigureCanvasAgg(fig)
    fig.canvas.draw()  # tick labels exist, and shared axes have hidden theirs
    where = f"{name}: " if name else ""
    out: list[str] = []
    mapped = _colorbars(fig)
    for k, ax in enumerate(fig.axes):
        tag = f"{where}axes {k} ({ax.get_title() or ax.get_label() or 'untitled'})"
        cb = getattr(ax, "_colorbar", None)
        if cb is not None:
            label = cb.ax.get_ylabel() if cb.orientation == "vertical" else cb.ax.get_xlabel()
            if cb.mappable.get_gid() != "states" and not has_unit(label):
                out.append(f"{tag}: colour bar without a quantity and unit ({label!r})")
            continue
        if not ax.axison:  # a picture (a photograph, a change map): no axes to label
            pass
        else:
            if _shows_numbers(ax.xaxis, ax.get_xticklabels()) and not has_unit(ax.get_xlabel()):
                out.append(f"{tag}: x axis without a quantity and unit ({ax.get_xlabel()!r})")
            if _shows_numbers(ax.yaxis, ax.get_yticklabels()) and not has_unit(ax.get_ylabel()):
                out.append(f"{tag}: y axis without a quantity and unit ({ax.get_ylabel()!r})")
        arts = _data_artists(ax)
        if len(arts) > 1:
            texts = _legend_texts(ax)
            if not texts:
                out.append(f"{tag}: {len(arts)} lines, bands or markers and no legend")
            else:
                missing = [a for a in arts if a.get_label().startswith("_") or a.get_label() not in texts]
                if missing:
                    out.append(f"{tag}: {len(missing)} of {len(arts)} lines, bands or markers not in the legend")
        for m in [*ax.images, *ax.collections]:
            if not isinstance(m, ScalarMappable) or m.get_array() is None or isinstance(m, ContourSet):
                continue  # a contour line is a line: in the legend
            arr = m.get_array()
            if getattr(arr, "ndim", 2) == 3:  # an RGB picture: its colours are its own
                continue
            cmap = m.get_cmap().name
            if cmap.removesuffix("_r") in RAINBOW:
                out.append(f"{tag}: colour map {cmap} is not perceptually uniform")
            if id(m) not in mapped and _scale(m) not in mapped and m.get_gid() != "states":
                out.append(f"{tag}: a map without a colour bar")
            if m.get_gid() == "states" and not (_legend_texts(ax) or id(m) in mapped):
                out.append(f"{tag}: a field of states without a legend of its states")
    hidden = {id(t) for ax in fig.axes if not ax.axison for t in [*ax.get_xticklabels(), *ax.get_yticklabels()]}
    small = [
        t
        for t in fig.findobj(Text)
        if t.get_visible() and t.get_text().strip() and t.get_fontsize() < MIN_FONT_PT - 1e-9
        and id(t) not in hidden and (t.axes is None or t.axes.get_visible())
    ]  # fmt: skip
    if small:
        sizes = sorted({round(t.get_fontsize(), 2) for t in small})
        out.append(
            f"{where}{len(small)} texts below {MIN_FONT_PT:g} pt ({', '.join(f'{s:g}' for s in sizes)} pt), "
            f"e.g. {small[0].get_text()[:40]!r}"
        )
    return out
