"""The model of a run: the fixed part (:class:`Model`: grid, node kinds, kernel parameters,
protocol) built from a configuration, and the state a run starts from (:class:`SlideState`)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from adhesion import kernels as K
from adhesion import lattice as L
from adhesion.ball import Phase, protocol
from adhesion.derived import derive, mirror_planes
from adhesion.machine import pair_rings, pairs_pay
from contactlab.config import Config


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
    """The state of a run at a step: lattice (U, V with ``cur``), ball (x, y, z, vx, vy, vz), glue
    (flags and offsets), the last force on the ball, and the diagnostic ``impulse``."""

    U: np.ndarray
    V: np.ndarray
    cur: int
    ball: np.ndarray
    glue: np.ndarray
    gs: np.ndarray
    step: int = 0
    done: bool = False
    fball: np.ndarray = field(default_factory=lambda: np.zeros(3))
    #: external impulses on ball + lattice that the kernel accumulates (a diagnostic, not in the
    #: checkpoint): [0] the drive's on the ball (spring and damping), [1] the damping and noise
    #: of the glued nodes the ball carries (:func:`adhesion.kernels.run_chunk`)
    impulse: np.ndarray = field(default_factory=lambda: np.zeros((2, 3)))

    def present(self) -> tuple[np.ndarray, np.ndarray]:
        """(u, v) of the present state, each (3, N)."""
        return self.U[self.cur], self.V[self.cur]


def build_model(cfg: Config) -> Model:
    """Validate (the schema did), allocate the node kinds and the kernel parameters."""
    lat, b, r = cfg.lattice, cfg.ball, cfg.run
    dtype = np.float32 if r.precision == "float32" else np.float64
    grid = L.Grid(lat.geometry, lat.nx, lat.ny, lat.nz if lat.geometry == "block" else 1)
    thermostat = lat.thermostat
    derived = derive(cfg)
    mirror_x, mirror_y = derived.mirror_x, derived.mirror_y
    kind = L.node_kinds(grid, lat.sides, thermostat, mirror_x, mirror_y)
    w = L.weights(kind, dtype).ravel()
    diag = L.diagonal_stiffness(kind, lat.geometry, lat.k1, lat.k2, dtype)
    central_block = lat.geometry == "block" and lat.springs == "central"
    # allocated once: fresh scratch per chunk cost page faults on every sample
    NZ, NY, NX = grid.shape
    bands = -(-(NY - 2) // K.CENTRAL_BAND_ROWS)
    tile = (K.CENTRAL_BAND_ROWS + 2) * NX
    tension = np.zeros((bands, 2, K.N_FORWARD, tile) if central_block else (1, 2, K.N_FORWARD, 1), dtype=dtype)
    ra, ua, cutoff = derived.adhesion_range, derived.adhesion_energy, derived.cutoff
    # full stick (ball.release = 'never'): eq. (8) with no threshold, every node that touches (within
    # contact_distance, the nodes A counts: the repulsion alone holds a pressed node about 0.35 a
    # off the ball, outside the default attach shell) glues (its load <= inf) and none is released
    # (load > inf never); gluing is on (f_crit > 0) and the load is the cheap k1 |u| (release 0),
    # so the kernels need no rule of their own
    full_stick = b.release == "never"
    dt = r.dt
    gamma = lat.damping
    c1 = math.exp(-gamma * dt / lat.mass)
    c2 = math.sqrt(max(1 - c1 * c1, 0.0) * lat.temperature / lat.mass)
    c1i = c1 if lat.damp_interior else 1.0
    # the drive's entries and the chunk's steps and box are set for each chunk (simulate.advance)
    p = K.float_params(
        dt=dt,
        mass=lat.mass,
        k1=lat.k1,
        k2=lat.k2,
        kf=lat.foundation if lat.geometry == "layer" else 0.0,
        c1=c1,
        c2=c2,
        c1i=c1i,
        radius=b.radius,
        ball_mass=b.mass,
        drive_stiffness=b.drive_stiffness,
        c1_ball=math.exp(-b.damping * dt / b.mass),
        repulsion_energy=b.repulsion_energy,
        repulsion_length=b.repulsion_length,
        adhesion_energy=ua,
        adhesion_range=ra,
        attach_distance=b.contact_distance if full_stick else b.attach_distance,
        detach_force=math.inf if full_stick else b.detach_force,
        cutoff=cutoff,
        drive_x0=0.0,
        drive_y0=0.0,
        drive_z0=0.0,
        drive_vx=0.0,
        drive_vz=0.0,
        attach_force=math.inf if full_stick else b.attach_fraction * b.detach_force,
    )
    pairs = lat.geometry == "block" and lat.springs == "componentwise" and pairs_pay(grid, dtype)
    ip = K.int_params(
        nx=NX,
        ny=NY,
        nz=NZ,
        nsteps=0,
        step0=0,
        phase_step0=0,
        seed=r.seed,
        periodic=int(lat.sides == "periodic"),
        central=int(lat.springs == "central"),
        block=int(lat.geometry == "block"),
        ball_on=0,
        box_i0=0,
        box_i1=0,
        box_j0=0,
        box_j1=0,
        release=int(b.release == "force"),
        mirror=int(mirror_x) + 2 * int(mirror_y),
        glue_every=glue_steps(cfg),
        pairs=int(pairs),
        shape=int(b.shape == "cylinder"),
    )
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
    return derive(cfg).images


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
