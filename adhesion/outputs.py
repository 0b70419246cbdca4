"""A slide run's files: timeseries.csv, snapshots.npz, waves.npz, summary.json, the figures and the
movie (docs/outputs.md), the data written while forked children draw the figures."""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

from adhesion.derived import derive
from contactlab.rundir import write_bytes, write_csv, write_json


def write_outputs(
    res: Any,
    out: Path,
    figures: bool | None = None,
    movie: bool | None = None,
    arrays: bool = True,
    drawn: tuple[str, ...] = (),
) -> list[Path]:
    """timeseries.csv, snapshots.npz, waves.npz (the line probe), summary.json, figures (waves.png
    among them) and (optionally) movie.mp4 into ``out``; the data files are written while forked
    children draw the figures. arrays=False: not the two .npz files (:func:`write_arrays`, which
    ``contactlab slide`` writes in its own process meanwhile); drawn: figures already there
    (:func:`draw_snapshot_figures`)."""
    cfg = res.config
    out.mkdir(parents=True, exist_ok=True)
    figures = cfg.run.figures if figures is None else figures
    movie = cfg.run.movie if movie is None else movie

    def write_data() -> None:
        write_csv(out / "timeseries.csv", res.timeseries)
        if arrays:
            write_arrays(res.snapshots, res.probe, out)
        write_json(out / "summary.json", res.summary)

    if not figures and not movie:
        write_data()
        return []
    return [out / name for name in draw_figures(res, out, figures, movie, meanwhile=write_data, drawn=drawn)]


def write_arrays(snapshots: list[dict], probe: dict | None, out: Path) -> None:
    """snapshots.npz and (with a line probe) waves.npz into ``out``: numpy only."""
    # numba kernels: 1 s to import, not wanted by `import adhesion.outputs`
    from adhesion.checkpoint import probe_npz_bytes, snapshots_npz_bytes

    write_bytes(out / "snapshots.npz", snapshots_npz_bytes(snapshots))
    if probe:
        write_bytes(out / "waves.npz", probe_npz_bytes(probe))


_DRAW_ORDER = ("movie.mp4", "maps.png", "waves.png", "timeseries.png", "sequence.png")
#: the figures of the snapshots of the hold and the slide alone: ``contactlab slide`` draws them as
#: the slide ends (:func:`draw_snapshot_figures`) while the return and the pull-off run
SNAPSHOT_FIGURES = ("maps.png", "sequence.png")


def draw_figures(
    res: Any,
    out: Path,
    figures: bool,
    movie: bool,
    meanwhile: Callable[[], object] | None = None,
    drawn: tuple[str, ...] = (),
) -> list[str]:
    """timeseries.png, waves.png, maps.png, sequence.png (``figures``) and movie.mp4 (``movie``)
    into ``out``, each drawn once, in its own forked child where possible (``meanwhile`` runs
    here beside them); returns the PNG names. drawn: those already in ``out``
    (:func:`draw_snapshot_figures`), not drawn again."""
    # multiprocessing: 15 ms to import, not wanted by `import adhesion.outputs`
    from contactlab.forked import run_all

    jobs = _figure_jobs(res.config, res.timeseries, res.probe, res.snapshots, out, figures, movie)
    names = [name for name, _ in jobs if name.endswith(".png")]
    # the longest first, so the cores finish together (40 x 40: maps 0.55 s, waves 0.37 s,
    # timeseries 0.33 s, sequence 0.19 s)
    todo = sorted((job for job in jobs if job[0] not in drawn), key=lambda job: _DRAW_ORDER.index(job[0]))
    run_all(todo, meanwhile=meanwhile)
    return names


def snapshot_figures_decided(rows: list[dict], snaps: list[dict]) -> bool:
    """True when :data:`SNAPSHOT_FIGURES` drawn from these rows and snapshots (those of a run up to
    the end of its slide) are the run's final ones: a snapshot of the slide, each at a sample."""
    sampled = {int(r["step"]) for r in rows}
    return any(s["phase"] == "slide" for s in snaps) and all(int(s["step"]) in sampled for s in snaps)


def draw_snapshot_figures(cfg: Any, rows: list[dict], snaps: list[dict], out: Path) -> None:
    """:data:`SNAPSHOT_FIGURES` into ``out``, one after the other, from the series and snapshots of a
    run up to the end of its slide (:func:`snapshot_figures_decided`)."""
    from adhesion.observe import timeseries_frame

    jobs = _figure_jobs(cfg, timeseries_frame(rows), None, snaps, out, True, False)
    for _, draw in (job for job in jobs if job[0] in SNAPSHOT_FIGURES):
        draw()


def _figure_jobs(
    cfg: Any, ts: Any, probe: dict | None, snaps: list[dict], out: Path, figures: bool, movie: bool
) -> list[tuple[str, Callable[[], object]]]:
    """(file name, draw) of each figure of a run (:func:`draw_figures`)."""
    # matplotlib: 2 s to import, not wanted by `import adhesion.outputs`
    from adhesion import render

    half = int(math.ceil(derive(cfg).footprint_radius)) + 4
    by_step = {int(s): (x, y) for s, x, y in zip(ts["step"], ts["X"], ts["Y"], strict=True)}
    pos = [by_step.get(int(s["step"]), (float(ts["X"].iloc[-1]), float(ts["Y"].iloc[-1]))) for s in snaps]
    jobs: list[tuple[str, Callable[[], object]]] = []
    if figures:
        title = (
            f"{cfg.lattice.geometry} {cfg.lattice.nx}x{cfg.lattice.ny}, {cfg.lattice.springs}, "
            f"d = {cfg.protocol.indentation}, R = {cfg.ball.radius}"
        )
        jobs.append(("timeseries.png", lambda: render.plot_timeseries(ts, out / "timeseries.png", title=title)))
        if probe and len(probe["t"]) >= 8:
            jobs.append(("waves.png", lambda: render.plot_waves(probe, cfg, out / "waves.png", timeseries=ts)))
        if snaps:
            sl = [i for i, s in enumerate(snaps) if s["phase"] == "slide"]
            k = sl[len(sl) * 3 // 4] if sl else len(snaps) - 1
            at = f"surface fields at t = {snaps[k]['t']:.1f} 1/gamma ({snaps[k]['phase']})"
            jobs.append(("maps.png", lambda: render.plot_maps(snaps[k], *pos[k], half, out / "maps.png", title=at)))
            seq = [i for i, s in enumerate(snaps) if s["phase"] in ("hold", "slide")] or list(range(len(snaps)))
            pick = sorted({seq[int(round(x))] for x in _linspace(0, len(seq) - 1, min(8, len(seq)))})
            jobs.append(
                (
                    "sequence.png",
                    lambda: render.plot_sequence(
                        [snaps[i] for i in pick], [pos[i] for i in pick], half, out / "sequence.png"
                    ),
                )
            )
    if movie and snaps:
        jobs.append(("movie.mp4", lambda: render.write_movie(snaps, pos, half, out / "movie.mp4")))
    return jobs


def _linspace(a: float, b: float, n: int) -> list[float]:
    if n <= 1:
        return [a]
    return [a + (b - a) * i / (n - 1) for i in range(n)]


def write_partial(rd: Any) -> None:
    """After a failure or interruption: timeseries.csv from the checkpoint (the series so far)."""
    # numba kernels: 1 s to import, not wanted by `import adhesion.outputs`
    from adhesion import observe
    from adhesion.checkpoint import read_checkpoint

    ck = rd.path / "checkpoint.npz"
    if ck.exists():
        _, _, rows, _, _ = read_checkpoint(ck)
        rd.write_csv("timeseries.csv", observe.timeseries_frame(rows))
