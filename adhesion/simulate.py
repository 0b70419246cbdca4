"""The driver: config in, compiled time loop in chunks between samples, observables out.

The state (:class:`SlideState`) is explicit: the lattice displacement and velocity (ping-pong
buffers), the ball, the glued flags and offsets, the step counter. The time loop runs inside
:func:`adhesion.kernels.run_chunk` between sample, snapshot, checkpoint and phase boundaries, all
of which are fixed step numbers, so the chunking of a resumed run is that of an uninterrupted
one and both give the same series (the noise is a hash of seed, step and node).

The model and the initial state are built in :mod:`adhesion.model`, the machine heuristics
(threads, two steps a sweep) are in :mod:`adhesion.machine`, the checkpoint, the npz files and
the series' columns in :mod:`adhesion.checkpoint`; import them from there. This module holds the
run loop and what it calls: :func:`run`, :func:`advance`, :func:`interaction_box`,
:func:`observe`, :func:`snapshot`, :func:`probe` and :func:`probe_rows`.
"""

from __future__ import annotations

import math
import signal
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from adhesion import kernels as K
from adhesion import lattice as L
from adhesion.ball import Phase
from adhesion.checkpoint import probe_arrays, read_checkpoint, state_from_arrays, write_checkpoint
from adhesion.derived import mirror_planes
from adhesion.machine import kernel_threads
from adhesion.model import (
    Model,
    SlideState,
    build_model,
    glue_steps,
    initial_state,
    multiplicity,
    phase_at,
    start_position,
    total_steps,
)
from contactlab.config import Config
from contactlab.errors import Interrupted, RunFailure

__all__ = ["advance", "interaction_box", "observe", "probe", "probe_rows", "run", "snapshot"]


def interaction_box(model: Model, state: SlideState, nsteps: int) -> tuple[int, int, int, int, bool]:
    """Padded index ranges [i0, i1) x [j0, j1) of the surface nodes the ball can reach in the chunk.

    Conservative: the sphere's footprint at the highest surface node plus the interaction
    cutoff, widened by the ball's travel in the chunk, united with every glued node.
    """
    grid = model.grid
    NZ, NY, NX = grid.shape
    u, v = state.present()
    with kernel_threads(grid, model.cfg.run.threads):
        zmax = max(float(K.surface_max_uz(u[2], NX, NY, grid.ksurf)), 0.0) + model.cutoff + 1.0
    R = model.cfg.ball.radius
    X, Y, Z = state.ball[:3]
    dz = Z - zmax
    travel = (abs(state.ball[3]) + abs(state.ball[4]) + abs(state.ball[5]) + 0.2) * nsteps * model.p[K.P_DT] + 2.0
    if dz < R:
        rho = math.sqrt(max(R * R - max(dz, -R) ** 2, 0.0)) if dz > -R else R
        rho += travel
        i0, i1 = int(math.floor(X - rho)) + 1, int(math.ceil(X + rho)) + 2
        j0, j1 = int(math.floor(Y - rho)) + 1, int(math.ceil(Y + rho)) + 2
        if model.cfg.ball.shape == "cylinder":
            j0, j1 = 1, NY - 1  # a cylinder along y reaches every row
    else:
        i0, i1, j0, j1 = NX, 0, NY, 0
    g = np.flatnonzero(state.glue)
    if g.size:
        gj, gi = np.divmod(g, NX)
        i0, i1 = min(i0, int(gi.min()) - 2), max(i1, int(gi.max()) + 3)
        j0, j1 = min(j0, int(gj.min()) - 2), max(j1, int(gj.max()) + 3)
    i0, j0 = max(i0, 1), max(j0, 1)
    i1, j1 = min(i1, NX - 1), min(j1, NY - 1)
    return i0, i1, j0, j1, (i1 > i0 and j1 > j0)


def advance(model: Model, state: SlideState, nsteps: int, phase: Phase, ball: bool = True) -> tuple[int, int]:
    """Run ``nsteps`` steps inside one phase (compiled); returns (steps done, bad node or -1).

    ball=False: the lattice alone (the ball is still driven but does not touch it).
    """
    grid = model.grid
    NZ, NY, NX = grid.shape
    p = model.p.copy()
    ip = model.ip.copy()
    p[K.P_XD0] = phase.x0
    p[K.P_YD0] = start_position(model.cfg)[1]
    p[K.P_ZD0] = phase.z0
    p[K.P_VXD] = phase.vx
    p[K.P_VZD] = phase.vz
    ip[K.I_NSTEPS] = nsteps
    ip[K.I_STEP0] = state.step
    ip[K.I_PSTEP0] = phase.start
    i0, i1, j0, j1, on = interaction_box(model, state, nsteps)
    ip[K.I_BI0] = i0
    ip[K.I_BI1] = i1
    ip[K.I_BJ0] = j0
    ip[K.I_BJ1] = j1
    ip[K.I_BALL] = int(on and ball)
    fbrow = np.zeros((NY, 3))
    nzm = 1 if grid.geometry == "layer" else grid.nz
    bad = np.full(nzm * (NY - 2), -1, dtype=np.int64)
    with kernel_threads(grid, model.cfg.run.threads):
        done, badn, cur = K.run_chunk(
            state.U,
            state.V,
            state.cur,
            model.w,
            model.diag,
            model.tension,
            model.ring,
            model.therm,
            state.glue,
            state.gs,
            fbrow,
            bad,
            p,
            ip,
            state.ball,
            state.fball,
            state.impulse,
        )
    state.cur = int(cur)
    state.step += int(done)
    return int(done), int(badn)


def _ball_contact(model: Model, state: SlideState, u: np.ndarray, box: tuple, fmap: np.ndarray) -> tuple[int, int]:
    """Forces of the surface nodes on the ball into ``fmap`` (3, ny*nx), over the interaction box
    ``(i0, i1, j0, j1)``; returns (nodes in contact, glued nodes)."""
    grid = model.grid
    _, NY, NX = grid.shape
    b = model.cfg.ball
    X, Y, Z = state.ball[:3]
    i0, i1, j0, j1 = box
    nc, ng = K.ball_contact(
        u[0],
        u[1],
        u[2],
        state.glue,
        NX,
        NY,
        grid.ksurf,
        X,
        Y,
        Z,
        b.radius,
        b.repulsion_energy,
        b.repulsion_length,
        model.ua,
        model.ra,
        model.cutoff,
        b.contact_distance,
        i0,
        i1,
        j0,
        j1,
        fmap,
        b.shape == "cylinder",
    )
    return int(nc), int(ng)


def observe(model: Model, state: SlideState, phase_name: str) -> dict[str, Any]:
    """One time-series row (see adhesion.checkpoint.COLUMNS and docs/outputs.md for the sign conventions)."""
    grid = model.grid
    NZ, NY, NX = grid.shape
    u, _ = state.present()
    X, Y, Z = state.ball[:3]
    i0, i1, j0, j1, on = interaction_box(model, state, 0)
    nc = ng = 0
    if on:
        fmap = np.zeros((3, NY * NX))
        nc, ng = _ball_contact(model, state, u, (i0, i1, j0, j1), fmap)
    fb = state.fball  # the whole ball's (the kernel adds the mirror images)
    Fx, Fy, FN = -float(fb[0]), -float(fb[1]), float(fb[2])
    images = multiplicity(model.cfg)
    A, Aadh = float(nc * images), float(ng * images)
    ph = model.phases[phase_at(model, max(state.step - 1, 0))]
    tph = (state.step - ph.start) * model.p[K.P_DT]
    return {
        "t": state.step * model.p[K.P_DT],
        "phase": phase_name,
        "X": float(X),
        "Y": float(Y),
        "Z": float(Z),
        "Fx": Fx,
        "Fy": Fy,
        "FN": FN,
        "A": A,
        "A_adh": Aadh,
        "tau": Fx / A if A > 0 else math.nan,
        "mu": Fx / FN if FN != 0 else math.nan,
        "Xd": ph.x0 + ph.vx * tph,
        "Zd": ph.z0 + ph.vz * tph,
        "step": state.step,
    }


def snapshot(model: Model, state: SlideState) -> dict[str, np.ndarray]:
    """Surface fields (ny, nx) at the present step: displacement, velocity, glue, contact, local mu,
    the pressure pz, and the ball's centre ``ball_xyz`` (3,).

    Local forces are those of each surface node on the ball (x, z; for glued nodes the spring
    reaction they pass on); mu_local = -f_x/f_z... reported like Fx/FN: (-f_x)/f_z, NaN off
    contact.
    """
    grid = model.grid
    NZ, NY, NX = grid.shape
    u, v = state.present()
    b = model.cfg.ball
    X, Y, Z = state.ball[:3]
    k = grid.ksurf
    sl = (k, slice(1, NY - 1), slice(1, NX - 1))
    fmap = np.zeros((3, NY * NX))
    i0, i1, j0, j1, on = interaction_box(model, state, 0)
    contact = np.zeros(NY * NX, dtype=bool)
    if on:
        _ball_contact(model, state, u, (i0, i1, j0, j1), fmap)
        xr, yr, zr = grid.rest_positions()
        pos = [
            (xr.ravel() + u[0]).reshape(grid.shape)[k],
            (yr.ravel() + u[1]).reshape(grid.shape)[k],
            (zr.ravel() + u[2]).reshape(grid.shape)[k],
        ]
        dy2 = 0.0 if b.shape == "cylinder" else (pos[1] - Y) ** 2  # a cylinder: the distance to its axis
        dist = np.sqrt((pos[0] - X) ** 2 + dy2 + (pos[2] - Z) ** 2) - b.radius
        contact = (dist < b.contact_distance).ravel() | (state.glue != 0)
    g = state.glue != 0
    if g.any():
        f = L.flat_forces(
            grid,
            np.ascontiguousarray(u, dtype=np.float64),
            model.kind,
            model.cfg.lattice.springs,
            model.p[K.P_K1],
            model.p[K.P_K2],
            model.p[K.P_KF],
        )
        fs = f[:, k * NY * NX : (k + 1) * NY * NX]
        fmap[:, g] = fs[:, g]
    fx = -fmap[0]
    fz = fmap[2]
    with np.errstate(invalid="ignore", divide="ignore"):
        mu = np.where(contact & (fz != 0), fx / fz, np.nan)

    def surf(a: np.ndarray) -> np.ndarray:
        return a.reshape(grid.shape)[sl].astype(np.float32)

    def plane(a: np.ndarray) -> np.ndarray:
        return a.reshape(NY, NX)[1:-1, 1:-1]

    return {
        "ux": surf(u[0]),
        "uy": surf(u[1]),
        "uz": surf(u[2]),
        "vx": surf(v[0]),
        "vy": surf(v[1]),
        "vz": surf(v[2]),
        "glued": plane(state.glue).astype(np.uint8),
        "contact": plane(contact).astype(np.uint8),
        "mu_local": plane(mu).astype(np.float32),
        "fx_local": plane(fx).astype(np.float32),
        "fz_local": plane(fz).astype(np.float32),
        # the surface pressure: each node's normal force on the ball over its a^2 (k1/a; a = 1),
        # compressive > 0; sum(pz) a^2 over the modelled surface is FN / the mirror images
        # (adhesion.pressure bins it)
        "pz": plane(fz).astype(np.float32),
        "ball_xyz": np.array([X, Y, Z], dtype=np.float64),
    }


def probe_rows(grid: L.Grid, mirror_y: bool = False) -> tuple[int, int]:
    """Padded row indices (j_a, j_b) of the line probe: the surface row(s) through the ball's y.

    The ball slides along y = (ny - 1)/2: for odd ny that is the row j = (ny - 1)/2 (j_a = j_b),
    for even ny the line lies midway between rows ny/2 - 1 and ny/2, whose mean is the field
    on it (linear interpolation). Padded index = physical index + 1. With the mirror plane
    y = -1/2 the ball slides on it, where vx and vz equal those of the first row.
    """
    if mirror_y:
        return 1, 1
    j = (grid.ny - 1) // 2
    return j + 1, (j + 1 if grid.ny % 2 else j + 2)


def probe(model: Model, state: SlideState) -> dict[str, np.ndarray]:
    """Surface velocity (vx, vz) on the central line y = (ny - 1)/2 at the present step.

    Each (nx,) float32, a gamma (lattice units), node i at rest x = i; the surface plane is the
    layer or the block's top plane (k = nz). Taken at every time-series row.
    """
    grid = model.grid
    NZ, NY, NX = grid.shape
    _, v = state.present()
    ja, jb = probe_rows(grid, mirror_planes(model.cfg.lattice.symmetry)[1])
    k = grid.ksurf
    out = {}
    for name, c in (("vx", 0), ("vz", 2)):
        a = v[c].reshape(grid.shape)[k]
        out[name] = (0.5 * (a[ja, 1 : NX - 1].astype(np.float64) + a[jb, 1 : NX - 1])).astype(np.float32)
    return out


class _Stop:
    """SIGINT/SIGTERM set a flag; the loop checkpoints at the end of the current chunk."""

    def __init__(self) -> None:
        self.signal: int | None = None
        self._old: dict[int, Any] = {}

    def __enter__(self) -> _Stop:
        if threading.current_thread() is threading.main_thread():
            for s in (signal.SIGINT, signal.SIGTERM):
                self._old[s] = signal.signal(s, self._handle)
        return self

    def _handle(self, signum: int, frame: Any) -> None:
        self.signal = signum

    def __exit__(self, *exc: Any) -> None:
        for s, h in self._old.items():
            signal.signal(s, h)


def run(
    cfg: Config,
    out_dir: Path | None = None,
    resume: Path | None = None,
    quiet: bool = True,
    stop_after_steps: int | None = None,
    phase_ended: Callable[[str, list[dict], list[dict]], object] | None = None,
) -> dict[str, Any]:
    """Run a sliding simulation; returns rows, snapshots, final state and timing.

    out_dir: where checkpoints go (checkpoint.npz every run.checkpoint_every steps, on
    SIGINT/SIGTERM, on a non-finite value (the last good state) and at the end); None: none.
    resume: a run directory holding checkpoint.npz; the run continues from there (its saved
    configuration is used). stop_after_steps: stop (and checkpoint) once this many steps are
    done, as an interruption would (for tests). phase_ended(name, rows, snapshots): called as a
    phase that has another after it ends (with its last sample and snapshot), for work that phase
    decides (``contactlab slide`` draws the snapshots' figures then; not for phases a resumed run
    starts after).
    Raises RunFailure (non-finite state; series and last good state kept) or Interrupted (SIGINT or SIGTERM:
    the signal, the step reached and the command that goes on in the message).
    """
    # tqdm: 0.1 s to import, not wanted by `import adhesion.simulate`
    from contactlab.progress import progress, timed_first_call

    rows: list[dict] = []
    snaps: list[dict] = []
    probes: list[dict] = []
    if resume is not None:
        cfg, st, rows, snaps, probes = read_checkpoint(Path(resume) / "checkpoint.npz")
        model = build_model(cfg)
        state = state_from_arrays(model, st)
    else:
        model = build_model(cfg)
        state = initial_state(model)
    r = cfg.run
    total = total_steps(model)
    ckpt = Path(out_dir) / "checkpoint.npz" if out_dir is not None else None
    se, sn = r.sample_every, r.snapshot_every
    ce = int(math.ceil(r.checkpoint_every / se) * se) if r.checkpoint_every > 0 else 0
    if not rows:
        rows.append(observe(model, state, model.phases[0].name))
        probes.append(probe(model, state))
        if sn > 0:
            snaps.append({"t": 0.0, "step": 0, "phase": model.phases[0].name, **snapshot(model, state)})
    t0 = time.perf_counter()
    steps_run = 0
    compile_s = 0.0
    first = True
    bar = progress(total=total, desc="slide")
    bar.update(state.step)
    with _Stop() as stop:
        while not state.done and state.step < total:
            ip_ = phase_at(model, state.step)
            ph = model.phases[ip_]
            nxt = [ph.end, (state.step // se + 1) * se]
            if sn > 0:
                nxt.append((state.step // sn + 1) * sn)
            if ce > 0:
                nxt.append((state.step // ce + 1) * ce)
            n = min(nxt) - state.step
            if first:
                (done, badn), compile_s = timed_first_call("adhesion.run_chunk", advance, model, state, n, ph)
                first = False
            else:
                done, badn = advance(model, state, n, ph)
            steps_run += done
            bar.update(done)
            if badn != -1:
                if ckpt is not None:
                    write_checkpoint(ckpt, model, state, rows, snaps, probes)
                where = "the ball" if badn == -2 else _node_name(model.grid, badn)
                raise RunFailure(
                    f"non-finite state at step {state.step + 1} (t = {(state.step + 1) * r.dt:g}) at {where}; "
                    f"the time series up to step {rows[-1]['step']} and the last good state (step {state.step}) "
                    "are kept" + (f" in {ckpt.parent}" if ckpt else ""),
                )
            if state.step % se == 0 or state.step == total:
                rows.append(observe(model, state, ph.name))
                probes.append(probe(model, state))
                if (
                    ph.name == "pull_off"
                    and rows[-1]["A"] == 0
                    and rows[-1]["A_adh"] == 0
                    and state.ball[2] > cfg.ball.radius - cfg.protocol.indentation + 0.5
                ):
                    state.done = True
            if sn > 0 and state.step % sn == 0:
                snaps.append({"t": state.step * r.dt, "step": state.step, "phase": ph.name, **snapshot(model, state)})
            if phase_ended is not None and state.step == ph.end and ip_ < len(model.phases) - 1:
                phase_ended(ph.name, rows, snaps)
            interrupted = stop.signal is not None or (stop_after_steps is not None and state.step >= stop_after_steps)
            if ckpt is not None and ((ce > 0 and state.step % ce == 0) or interrupted):
                write_checkpoint(ckpt, model, state, rows, snaps, probes)
            if interrupted:
                bar.close()
                if stop.signal is not None:
                    raise Interrupted(stop.signal, _stopped_at(state.step, total, r.dt, ckpt))
                return _pack(model, state, rows, snaps, probes, steps_run, time.perf_counter() - t0, compile_s, False)
    bar.close()
    state.done = True
    if ckpt is not None:
        write_checkpoint(ckpt, model, state, rows, snaps, probes)
    return _pack(model, state, rows, snaps, probes, steps_run, time.perf_counter() - t0, compile_s, True)


def _stopped_at(step: int, total: int, dt: float, ckpt: Path | None) -> str:
    """Where an interrupted run stopped and how to go on (the Interrupted message)."""
    where = f"stopped at step {step} of {total} (t = {step * dt:g})"
    if ckpt is None:
        return where + "; no checkpoint (no output directory)"
    d = ckpt.parent
    return f"{where}, checkpoint in {ckpt}; go on with: contactlab slide --resume {d} --out {d} --force"


def _node_name(grid: L.Grid, n: int) -> str:
    NZ, NY, NX = grid.shape
    k, rem = divmod(n, NY * NX)
    j, i = divmod(rem, NX)
    return f"node (i, j, k) = ({i - 1}, {j - 1}, {k - (0 if grid.geometry == 'layer' else 1)}) (flat index {n})"


def _pack(model, state, rows, snaps, probes, steps_run, wall, compile_s, complete) -> dict[str, Any]:
    return {
        "model": model,
        "state": state,
        "config": model.cfg,
        "steps": state.step,
        "facts": {  # summary.json's facts of the model
            "mobile_nodes": model.grid.mobile_nodes,
            "adhesion_energy_used": model.ua,
            "adhesion_length_used": model.ra,
            "interaction_cutoff": model.cutoff,
            "glue_interval_used": glue_steps(model.cfg) * model.cfg.run.dt,
        },
        "rows": rows,
        "snapshots": snaps,
        "probe": probe_arrays(rows, probes, model.grid.nx),
        "steps_run": steps_run,
        "wall_s": wall,
        "compile_s": compile_s,
        "complete": complete,
        "node_steps_per_s": steps_run * model.grid.mobile_nodes / max(wall - compile_s, 1e-9),
    }
