"""The driver: config in, compiled time loop in chunks between samples, observables out.

The state (:class:`SlideState`) is explicit: the lattice displacement and velocity (ping-pong
buffers), the ball, the glued flags and offsets, the step counter. The time loop runs inside
:func:`adhesion.kernels.run_chunk` between sample, snapshot, checkpoint and phase boundaries, all
of which are fixed step numbers, so the chunking of a resumed run is that of an uninterrupted
one and both give the same series (the noise is a hash of seed, step and node).
"""

from __future__ import annotations

import io
import math
import signal
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numba as nb
import numpy as np

from adhesion import kernels as K
from adhesion import lattice as L
from adhesion.ball import PHASES, Phase, adhesion_energy_for_w, interaction_cutoff, protocol
from adhesion.config import mirror_planes
from contactlab.config import Config
from contactlab.errors import InputError, RunFailure

COLUMNS = ("t", "phase", "X", "Y", "Z", "Fx", "Fy", "FN", "A", "A_adh", "tau", "mu", "Xd", "Zd", "step")
SNAP_FIELDS = ("ux", "uy", "uz", "vx", "vy", "vz", "glued", "contact", "mu_local", "fx_local", "fz_local")
PROBE_FIELDS = ("vx", "vz")


@dataclass
class Model:
    """Everything fixed during a run: grid, node kinds, kernel parameters, protocol."""

    cfg: Config
    grid: L.Grid
    kind: np.ndarray
    w: np.ndarray
    diag: np.ndarray
    tension: np.ndarray  # the central block's tension tiles (bands, 2, 9, tile), else (1, 2, 9, 1)
    ring: np.ndarray  # the two-step windows (bands, 6, slots * rows) where pairs pay, else (1, 6, 1)
    therm: np.ndarray
    p: np.ndarray
    ip: np.ndarray
    phases: list[Phase]
    dtype: Any
    ua: float
    ra: float
    cutoff: float


@dataclass
class SlideState:
    """The state of a run at a step: lattice (U, V with ``cur``), ball (x, y, z, vx, vy, vz), glue."""

    U: np.ndarray
    V: np.ndarray
    cur: int
    ball: np.ndarray
    glue: np.ndarray
    gs: np.ndarray
    step: int = 0
    done: bool = False
    fball: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def present(self) -> tuple[np.ndarray, np.ndarray]:
        """(u, v) of the present state, each (3, N)."""
        return self.U[self.cur], self.V[self.cur]


#: below this many mobile nodes the compiled kernels run on one thread. Each step ends in a
#: barrier; when another process holds a core, that barrier waits for the scheduler at every step.
#: Measured on the 2-core machine (layer with the ball, M node-steps/s, 1 thread / 2 threads):
#: 4096 nodes 54 / 68 idle but 55 / 1.7 with the other core busy; 16384 nodes 108 / 163 idle,
#: 107 / 3.3 busy. Small lattices (tests, quick looks) give up a little idle speed for never
#: collapsing; bigger ones keep both threads (set NUMBA_NUM_THREADS=1 on a loaded machine).
SERIAL_BELOW = 8192


def run_threads(grid: L.Grid, threads: int = 0) -> int:
    """The kernels' thread count for ``grid``: one below SERIAL_BELOW nodes, else ``threads``
    (``run.threads``; 0 = all numba threads, more than those = all of them)."""
    if grid.mobile_nodes < SERIAL_BELOW:
        return 1
    return min(threads or nb.get_num_threads(), nb.config.NUMBA_NUM_THREADS)


#: the most bytes of one band's window in the two-step sweep: wider lattices get narrower bands.
#: Measured (2 threads, M node-steps/s, medians of three rounds, with the kernels of 2026-12-17
#: before the flat layout): 128 x 128 x 32 in 2 bands of 64 rows (4.1 MB each) 223-232 against
#: 206-212 in bands of 32; 256 x 256 x 64 in bands of 128 rows (16 MB: the two windows overflow
#: the 32 MB last-level cache) 105, of 64 rows 137, of 32 rows 147 (4.1 MB), of 16 rows 143 (the
#: extra rows of each band cost more). Bands of unequal shares cost more: 192 x 192 x 48 in five
#: bands of 45 rows and one of 12 ran at 133-151 against 184-217 in six of 32.
PAIR_WINDOW_BYTES = 4_400_000


def last_level_cache_bytes() -> int | None:
    """Size of the CPU's largest cache (Linux sysfs), or None where it cannot be read."""
    sizes = []
    for f in Path("/sys/devices/system/cpu/cpu0/cache").glob("index*/size"):
        try:
            text = f.read_text().strip().upper()
        except OSError:
            continue
        scale = {"K": 1 << 10, "M": 1 << 20, "G": 1 << 30}.get(text[-1:], 1)
        digits = text.rstrip("KMG")
        if digits.isdigit():
            sizes.append(int(digits) * scale)
    return max(sizes) if sizes else None


#: two steps a sweep once the block's state is this many times the last-level cache (below, one
#: step a sweep, flat fields, keeps up with them or wins; see :func:`pairs_pay`)
PAIRS_ABOVE_CACHE = 2.0


def pairs_pay(grid: L.Grid, dtype: Any) -> bool:
    """Whether the componentwise block should step two at a time: when its state (u, v twice and
    the diagonal, 13 words a node) is over PAIRS_ABOVE_CACHE times the last-level cache, or that
    is not known. Measured on a 32 MB cache (2 threads, M node-steps/s, one step / two, medians
    of three rounds; the host swings by 20 % within minutes), with the row kernel of one pass a
    component: 64 x 64 x 16 (7.8 MiB) 347 / 156; 96 x 96 x 24 (24 MiB) 375 / 336; 128 x 128 x 32
    (57 MiB, 1.8 times the cache) 354 / 314, and in `contactlab bench lattice` 375 / 346 (medians
    of four); 192 x 192 x 48 (187 MiB) 318 / 319; 256 x 256 x 64 (436 MiB) 311 / 332. (With the
    single loop over the components, before: 323 / 292, 223 / 221, 188 / 214, 167 / 194.)"""
    llc = last_level_cache_bytes()
    return llc is None or 13 * grid.size * np.dtype(dtype).itemsize > PAIRS_ABOVE_CACHE * llc


def pair_rings(grid: L.Grid, threads: int, dtype: Any) -> np.ndarray:
    """Scratch of the componentwise block's two-step sweep (:func:`adhesion.kernels.run_chunk`):
    bands of rows, one per thread or more (a multiple of the threads) so that each band's window
    (``PAIR_SLOTS`` planes of its rows and one more row on either side, six state fields) stays
    within PAIR_WINDOW_BYTES. A model without the sweep gets (1, 6, 1) instead (build_model)."""
    _, NY, NX = grid.shape
    fit = max(PAIR_WINDOW_BYTES // (K.PAIR_SLOTS * NX * 6 * np.dtype(dtype).itemsize) - 2, 8)
    # a multiple of the thread count, of equal heights: the threads take the bands in equal shares
    nth = max(1, run_threads(grid, threads))
    needed = math.ceil((NY - 2) / fit)
    bands = min(nth * math.ceil(needed / nth), NY - 2)
    rows = math.ceil((NY - 2) / bands)
    bands = math.ceil((NY - 2) / rows)  # no empty band where the rows do not divide
    return np.zeros((bands, 6, K.PAIR_SLOTS * (rows + 2) * NX), dtype=dtype)


@contextmanager
def kernel_threads(grid: L.Grid, threads: int = 0) -> Iterator[None]:
    """Run the enclosed kernel calls on one thread for small lattices, else on ``threads``.

    threads: ``run.threads``; 0 = all numba threads, more than those = all of them. The results
    do not depend on it (the kernels are deterministic for any thread count).
    """
    n = nb.get_num_threads()
    want = run_threads(grid, threads)
    if want != n:
        nb.set_num_threads(want)
    try:
        yield
    finally:
        if want != n:
            nb.set_num_threads(n)


def build_model(cfg: Config) -> Model:
    """Validate (the schema did), allocate the node kinds and the kernel parameters."""
    lat, b, r = cfg.lattice, cfg.ball, cfg.run
    dtype = np.float32 if r.precision == "float32" else np.float64
    grid = L.Grid(lat.geometry, lat.nx, lat.ny, lat.nz if lat.geometry == "block" else 1)
    thermostat = lat.thermostat
    mirror_x, mirror_y = mirror_planes(lat.symmetry)
    kind = L.node_kinds(grid, lat.sides, thermostat, mirror_x, mirror_y)
    w = L.weights(kind, dtype).ravel()
    diag = L.diagonal_stiffness(kind, lat.geometry, lat.k1, lat.k2, dtype)
    central_block = lat.geometry == "block" and lat.springs == "central"
    # allocated once: fresh scratch per chunk cost page faults on every sample
    NZ, NY, NX = grid.shape
    bands = -(-(NY - 2) // K.CENTRAL_BAND_ROWS)
    tile = (K.CENTRAL_BAND_ROWS + 2) * NX
    tension = np.zeros((bands, 2, K.N_FORWARD, tile) if central_block else (1, 2, K.N_FORWARD, 1), dtype=dtype)
    ra = b.interaction_range if b.interaction_range > 0 else b.adhesion_length
    ua = (
        adhesion_energy_for_w(b.work_of_adhesion, b.repulsion_energy, b.repulsion_length, ra)
        if b.work_of_adhesion > 0
        else b.adhesion_energy
    )
    cutoff = interaction_cutoff(b.repulsion_energy, b.repulsion_length, ua, ra)
    dt = r.dt
    gamma = lat.damping
    c1 = math.exp(-gamma * dt / lat.mass)
    c2 = math.sqrt(max(1 - c1 * c1, 0.0) * lat.temperature / lat.mass)
    c1i = c1 if lat.damp_interior else 1.0
    p = np.zeros(K.N_P)
    p[K.P_DT], p[K.P_MASS], p[K.P_K1], p[K.P_K2] = dt, lat.mass, lat.k1, lat.k2
    p[K.P_KF] = lat.foundation if lat.geometry == "layer" else 0.0
    p[K.P_C1], p[K.P_C2], p[K.P_C1I] = c1, c2, c1i
    p[K.P_R], p[K.P_MB], p[K.P_KD] = b.radius, b.mass, b.drive_stiffness
    p[K.P_C1B] = math.exp(-b.damping * dt / b.mass)
    p[K.P_U0R], p[K.P_RR], p[K.P_UA], p[K.P_RA] = b.repulsion_energy, b.repulsion_length, ua, ra
    p[K.P_DRC], p[K.P_FC], p[K.P_CUT] = b.attach_distance, b.detach_force, cutoff
    p[K.P_FA] = b.attach_fraction * b.detach_force
    ip = np.zeros(K.N_IP, dtype=np.int64)
    ip[K.I_NX], ip[K.I_NY], ip[K.I_NZ] = NX, NY, NZ
    ip[K.I_SEED] = r.seed
    ip[K.I_RELEASE] = int(b.release == "force")
    ip[K.I_PERIODIC] = int(lat.sides == "periodic")
    ip[K.I_MIRROR] = int(mirror_x) + 2 * int(mirror_y)
    ip[K.I_GLUE_EVERY] = glue_steps(cfg)
    ip[K.I_CENTRAL] = int(lat.springs == "central")
    ip[K.I_BLOCK] = int(lat.geometry == "block")
    pairs = lat.geometry == "block" and lat.springs == "componentwise" and pairs_pay(grid, dtype)
    ip[K.I_PAIRS] = int(pairs)
    x_start, y_start = start_position(cfg)
    phases = protocol(cfg, x_start, y_start, dt)
    therm = np.flatnonzero(kind.ravel() == L.KIND_THERMO).astype(np.int64)
    if c2 == 0 and c1i == c1:
        therm = therm[:0]  # no sources and the same damping everywhere: nothing to correct
    return Model(
        cfg,
        grid,
        kind,
        w,
        diag,
        tension,
        pair_rings(grid, r.threads, dtype) if pairs else np.zeros((1, 6, 1), dtype=dtype),
        therm,
        p,
        ip,
        phases,
        dtype,
        ua,
        ra,
        cutoff,
    )


def start_position(cfg: Config) -> tuple[float, float]:
    """Ball's start (x, y): the slide centred on the lattice, or on its mirror planes (x, y = -1/2)."""
    lat = cfg.lattice
    mirror_x, mirror_y = mirror_planes(lat.symmetry)
    x0 = -0.5 if mirror_x else (lat.nx - 1) / 2.0 - cfg.protocol.slide_distance / 2.0
    return x0, -0.5 if mirror_y else (lat.ny - 1) / 2.0


def glue_steps(cfg: Config) -> int:
    """Steps between two checks of eq. (8): ball.glue_interval / run.dt, rounded, at least 1."""
    return max(1, round(cfg.ball.glue_interval / cfg.run.dt))


def multiplicity(cfg: Config) -> int:
    """How many mirror images of the modelled lattice make the whole (1, 2 or 4)."""
    mirror_x, mirror_y = mirror_planes(cfg.lattice.symmetry)
    return (2 if mirror_x else 1) * (2 if mirror_y else 1)


def initial_state(model: Model) -> SlideState:
    grid = model.grid
    N = grid.size
    U = np.zeros((2, 3, N), dtype=model.dtype)
    V = np.zeros((2, 3, N), dtype=model.dtype)
    x0, y0 = start_position(model.cfg)
    ball = np.array([x0, y0, model.cfg.ball.radius + model.cfg.protocol.start_gap, 0.0, 0.0, 0.0])
    NZ, NY, NX = grid.shape
    glue = np.zeros(NY * NX, dtype=np.int8)
    gs = np.zeros((3, NY * NX))
    return SlideState(U, V, 0, ball, glue, gs)


def phase_at(model: Model, step: int) -> int:
    """Index of the phase containing ``step`` (the last one if past the end)."""
    for i, ph in enumerate(model.phases):
        if ph.start <= step < ph.end:
            return i
    return len(model.phases) - 1


def total_steps(model: Model) -> int:
    return model.phases[-1].end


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
    p[K.P_XD0], p[K.P_YD0], p[K.P_ZD0] = phase.x0, start_position(model.cfg)[1], phase.z0
    p[K.P_VXD], p[K.P_VZD] = phase.vx, phase.vz
    ip[K.I_NSTEPS], ip[K.I_STEP0], ip[K.I_PSTEP0] = nsteps, state.step, phase.start
    i0, i1, j0, j1, on = interaction_box(model, state, nsteps)
    ip[K.I_BI0], ip[K.I_BI1], ip[K.I_BJ0], ip[K.I_BJ1], ip[K.I_BALL] = i0, i1, j0, j1, int(on and ball)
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
    )
    return int(nc), int(ng)


def observe(model: Model, state: SlideState, phase_name: str) -> dict[str, Any]:
    """One time-series row (see COLUMNS and CONTRACT.md for the sign conventions)."""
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
    """Surface fields (ny, nx) at the present step: displacement, velocity, glue, contact, local mu.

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
        dist = np.sqrt((pos[0] - X) ** 2 + (pos[1] - Y) ** 2 + (pos[2] - Z) ** 2) - b.radius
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


def probe_arrays(rows: list[dict], probes: list[dict], nx: int) -> dict[str, np.ndarray]:
    """The line probe as arrays: t (n,), phase (n,) str, step (n,), x (nx,), vx, vz (n, nx) float32.

    One probe row per time-series row (sign: vx > 0 along +x, the sliding direction; vz > 0 up).
    """
    n = len(rows)
    d: dict[str, np.ndarray] = {
        "t": np.array([r["t"] for r in rows], dtype=float),
        "phase": np.array([r["phase"] for r in rows], dtype=str),
        "step": np.array([r["step"] for r in rows], dtype=np.int64),
        "x": np.arange(nx, dtype=float),
    }
    for f in PROBE_FIELDS:
        d[f] = np.stack([p[f] for p in probes]).astype(np.float32) if probes else np.zeros((0, nx), np.float32)
        if d[f].shape != (n, nx):
            raise ValueError(f"line probe {f}: {d[f].shape} rows for {n} time-series rows of {nx} nodes")
    return d


def probe_npz_bytes(probe_d: dict[str, np.ndarray]) -> bytes:
    """waves.npz: the line probe (see :func:`probe_arrays`), compressed."""
    buf = io.BytesIO()
    np.savez_compressed(buf, **probe_d)
    return buf.getvalue()


# --------------------------------------------------------------------------- checkpoints
def state_arrays(state: SlideState) -> dict[str, np.ndarray]:
    u, v = state.present()
    return {
        "u": u,
        "v": v,
        "ball": state.ball,
        "glue": state.glue,
        "gs": state.gs,
        "fball": state.fball,
        "step": np.array(state.step),
        "done": np.array(state.done),
    }


def state_from_arrays(model: Model, d: dict[str, np.ndarray]) -> SlideState:
    st = initial_state(model)
    st.U[0] = d["u"]
    st.V[0] = d["v"]
    st.cur = 0
    st.ball[:] = d["ball"]
    st.glue[:] = d["glue"]
    st.gs[:] = d["gs"]
    st.fball[:] = d["fball"]
    st.step = int(d["step"])
    st.done = bool(d["done"])
    return st


def write_checkpoint(
    path: Path, model: Model, state: SlideState, rows: list[dict], snaps: list[dict], probes: list[dict] | None = None
) -> None:
    """checkpoint.npz: the state, the series so far, the snapshots so far, the line probe and the config."""
    from contactlab.rundir import atomic_path

    arrs = {f"state_{k}": v for k, v in state_arrays(state).items()}
    arrs["config_toml"] = np.array(model.cfg.to_toml(commented=False))
    arrs["rows"] = np.array([[r[c] for c in COLUMNS if c != "phase"] for r in rows], dtype=float).reshape(
        len(rows), len(COLUMNS) - 1
    )
    arrs["row_phase"] = np.array([PHASES.index(r["phase"]) for r in rows], dtype=np.int8)
    arrs["snap_meta"] = np.array([[s["t"], s["step"], PHASES.index(s["phase"])] for s in snaps], dtype=float).reshape(
        len(snaps), 3
    )
    for f in SNAP_FIELDS:
        if snaps:
            arrs[f"snap_{f}"] = np.stack([s[f] for s in snaps])
    if probes:
        for f in PROBE_FIELDS:
            arrs[f"probe_{f}"] = np.stack([p[f] for p in probes]).reshape(len(probes), model.grid.nx)
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as fh:
            np.savez(fh, **arrs)


def read_checkpoint(path: Path) -> tuple[Config, dict, list[dict], list[dict], list[dict]]:
    """checkpoint.npz back: (config, state arrays, series rows, snapshots, line-probe rows).

    The probe has one row per series row; NaN rows where the checkpoint has none (one written
    before the probe existed), so it stays aligned with the series. A checkpoint without
    ``ball.release`` predates the key and resumes with ``"displacement"``, the rule it ran with;
    one without ``ball.glue_interval`` checked eq. (8) every step and goes on doing so; one without
    ``ball.attach_fraction`` glued up to f_crit (1.0) and goes on doing so.
    """
    from adhesion.config import schema

    if not path.exists():
        raise InputError(f"--resume {path.parent}: no checkpoint.npz there (the run wrote none)")
    with np.load(path, allow_pickle=False) as z:
        import tomllib

        data = tomllib.loads(str(z["config_toml"]))
        # written before ball.release existed, when eq. (8) glued by displacement: continue so
        data.setdefault("ball", {}).setdefault("release", "displacement")
        data["ball"].setdefault("glue_interval", data.get("run", {}).get("dt", schema().defaults().run.dt))
        data["ball"].setdefault("attach_fraction", 1.0)
        cfg = schema().from_dict(data, where=str(path))
        st = {k[6:]: z[k] for k in z.files if k.startswith("state_")}
        names = [c for c in COLUMNS if c != "phase"]
        rows = []
        for vals, ph in zip(z["rows"], z["row_phase"], strict=True):
            r = dict(zip(names, (float(x) for x in vals), strict=True))
            r["step"] = int(r["step"])
            r["phase"] = PHASES[int(ph)]
            rows.append({c: r[c] for c in COLUMNS})
        snaps = []
        for i, meta in enumerate(z["snap_meta"]):
            s = {"t": float(meta[0]), "step": int(meta[1]), "phase": PHASES[int(meta[2])]}
            for f in SNAP_FIELDS:
                s[f] = z[f"snap_{f}"][i]
            snaps.append(s)
        nrows, nx = len(rows), cfg.lattice.nx
        arr = {f: z[f"probe_{f}"] for f in PROBE_FIELDS if f"probe_{f}" in z.files}
        if len(arr) == len(PROBE_FIELDS) and all(a.shape == (nrows, nx) for a in arr.values()):
            probes = [{f: arr[f][i] for f in PROBE_FIELDS} for i in range(nrows)]
        else:
            nan = np.full(nx, np.nan, dtype=np.float32)
            probes = [{f: nan for f in PROBE_FIELDS} for _ in range(nrows)]
    return cfg, st, rows, snaps, probes


# --------------------------------------------------------------------------- the run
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
) -> dict[str, Any]:
    """Run a sliding simulation; returns rows, snapshots, final state and timing.

    out_dir: where checkpoints go (checkpoint.npz every run.checkpoint_every steps, on
    SIGINT/SIGTERM, on a non-finite value (the last good state) and at the end); None: none.
    resume: a run directory holding checkpoint.npz; the run continues from there (its saved
    configuration is used). stop_after_steps: stop (and checkpoint) once this many steps are
    done, as an interruption would (for tests).
    Raises RunFailure (non-finite state; series and last good state kept) or KeyboardInterrupt.
    """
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
            interrupted = stop.signal is not None or (stop_after_steps is not None and state.step >= stop_after_steps)
            if ckpt is not None and ((ce > 0 and state.step % ce == 0) or interrupted):
                write_checkpoint(ckpt, model, state, rows, snaps, probes)
            if interrupted:
                bar.close()
                if stop.signal is not None:
                    raise KeyboardInterrupt(f"signal {stop.signal} at step {state.step}; checkpoint in {ckpt}")
                return _pack(model, state, rows, snaps, probes, steps_run, time.perf_counter() - t0, compile_s, False)
    bar.close()
    state.done = True
    if ckpt is not None:
        write_checkpoint(ckpt, model, state, rows, snaps, probes)
    return _pack(model, state, rows, snaps, probes, steps_run, time.perf_counter() - t0, compile_s, True)


def _node_name(grid: L.Grid, n: int) -> str:
    NZ, NY, NX = grid.shape
    k, rem = divmod(n, NY * NX)
    j, i = divmod(rem, NX)
    return f"node (i, j, k) = ({i - 1}, {j - 1}, {k - (0 if grid.geometry == 'layer' else 1)}) (flat index {n})"


def _pack(model, state, rows, snaps, probes, steps_run, wall, compile_s, complete) -> dict[str, Any]:
    return {
        "model": model,
        "state": state,
        "rows": rows,
        "snapshots": snaps,
        "probe": probe_arrays(rows, probes, model.grid.nx),
        "steps_run": steps_run,
        "wall_s": wall,
        "compile_s": compile_s,
        "complete": complete,
        "node_steps_per_s": steps_run * model.grid.mobile_nodes / max(wall - compile_s, 1e-9),
    }


def snapshots_npz_bytes(snaps: list[dict]) -> bytes:
    buf = io.BytesIO()
    d = {
        "t": np.array([s["t"] for s in snaps]),
        "step": np.array([s["step"] for s in snaps]),
        "phase": np.array([s["phase"] for s in snaps]),
    }
    for f in SNAP_FIELDS:
        if snaps:
            d[f] = np.stack([s[f] for s in snaps])
    np.savez_compressed(buf, **d)
    return buf.getvalue()
