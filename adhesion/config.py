"""The ``[slide]`` configuration: every key with unit, range and doc, and the cross-key checks.

Lattice units: a = k1 = m = 1 and 1/gamma the time unit (gamma = 1 by default).

The default parameter set (the seed gives only R = 80, k2 = k1/2, a = k1 = 1, gamma = 1 and
d of order a; the rest is chosen here):

- substrate: a 200 x 200 ``layer`` (the seed's elastic foundation, kf = 0.05), componentwise
  springs (the seed's Hooke law), open sides, T = 0, dt = 0.05 (stability limit 0.707);
- ball: R = 80, M = 1000, K = 1000 (stiff, heavy), damping 2000 relative to the drive (critical
  damping: the ball moves at the drive's "practically constant velocity" of eq. 5, as the
  experiment's indenter does); repulsion U0 = 1, R_rep = 0.1; adhesive belt |U0_adh| = 0.3,
  R_adh = 0.3 (well depth 0.067 per node at h = 0.25); gluing dR_crit = 0.3, f_crit = 0.4 with
  ``release = 'force'``: eq. (8)'s "critical force" is the force that holds the node on the ball
  (the substrate's tangential pull plus its tensile normal pull), not k1 |r - r0| with r0 the
  rest position (``release = 'displacement'``, the literal eq. 8); a free node glues only while
  that load is at most ``attach_fraction`` = 0.5 of f_crit; checked every 0.05 time units
  (``glue_interval``);
- protocol: d = 1, t0 = 20 from a 1 a clearance, hold 10, slide 40 at V = 0.05, return, pull-off.

Why the force rule: with k1 |r - r0| a node glues only while its displacement from rest is below
f_crit/k1, so the gluable part of the contact is a zone of the sphere of height about f_crit/k1,
of the same area at every d (Archimedes), and the glue sawtooth it gives at larger f_crit is the
ball's own stick-slip on its drive, setting in at large d first. With the force rule every node
in contact can glue and the sliding contact carries a shear stress set by f_crit.

Why attach below f_crit: with attach_fraction = 1 (eq. 8 as written) a node released above f_crit
glues again at the next check, still loaded near f_crit, and is released again: the nodes
flicker. Before the ball carried its glued nodes whole (their inertia included) the capture was
free and Fx followed the check interval (checked every step, tau0 = 0.069 and 0.040 at dt = 0.05
and 0.025; zero in the continuum limit); now every capture costs the ball the node's momentum and
tau0 converges in dt too (0.3585, 0.3589 at d = 1). Gluing at <= alpha f_crit and letting go above f_crit spreads the
glued nodes' loads between the two: their holding load is (1 + alpha)/2 f_crit A_adh (measured
0.70-0.73 against 0.75), converged in dt. The ball carries its glued nodes whole (their damping,
noise and inertia act on it), so Fx is about twice that holding load (1.39-1.46 f_crit A_adh; the
rest mostly the catching of released nodes as they spring back), also converged in dt. The seed's
own reading of the experiment has that hysteresis: new areas enter the contact without
tangential stress, and the trailing edge lets go only above the critical stress.

Why K = 1000: with K = 100 the whole contact glued and let go in cycles at d = 4 (the ball's
stick-slip on its drive, at large indentation, against the seed).

The seed's experimental findings that follow (200 x 200 layer, measured): tau = Fx/A in steady
sliding is 0.254-0.290 from d = 0 to d = 4 while A grows 3.8x (the experiment's tau0 independent
of d), the same with the opposite sign on the return; and the sign change of mu(t -> inf) =
<Fx>/<FN>: FN = -6.0 at d = 0.8 and +0.65 at d = 1.0, d_c = 0.98 (seed 0.79). Not found: the
stiction spike (the glued area peaks at the start of the slide, Fx does not: the reaction of the
nodes caught again grows as the steady release sets in) and stick-slip at small indentation (no
d is stick-slip). The literal eq. (8) with the same hysteresis and drive (release =
'displacement', f_crit = 1) sticks and slips at d = 0 with the ball at the drive's speed, but its
tau0 falls with d: data_samples/slide_stick_slip.toml, docs/adhesion.md.
"""

from __future__ import annotations

import math

from adhesion.derived import derive, mirror_planes
from contactlab.config import Config, Key, Schema
from contactlab.errors import InputError
from contactlab.limits import check_memory, check_steps

#: Steps of the integrator are stable below this fraction of 2/omega_max (margin for the
#: stiffening of strained central springs and the contact).
STABILITY_MARGIN = 0.9

# Bounds of the keys whose absurd but finite values overflow the run (lattice units are of order
# one: a = k1 = m = 1/gamma = 1). Measured on a 48 x 40 layer: kB T = 1e4, U0 = 1e300 or a length
# of 1e-300 (exp(-h/R) of a node pressed into the ball) make the fields non-finite within steps.
#: kB T (k1 a^2): thermal displacements of about 10 a at the most
MAX_TEMPERATURE = 100.0
#: U0_rep and |U0_adh| (k1 a^2): a thousand times a bond's energy
MAX_INTERACTION_ENERGY = 1000.0
#: R_rep, R_adh and interaction_range (a): a hundredth of the lattice spacing
MIN_INTERACTION_LENGTH = 0.01
#: w (k1/a): ten times the default well's
MAX_WORK_OF_ADHESION = 10.0
#: the gluing check interval (1/gamma): far beyond any protocol, below an overflow of its steps
MAX_GLUE_INTERVAL = 1e6
#: the drive may move at most this far in one step (a): faster, it jumps over the nodes
MAX_DRIVE_STEP = 0.5


def _keys() -> list[Key]:
    L, B, P, R = "lattice", "ball", "protocol", "run"
    return [
        Key(
            L,
            "geometry",
            "str",
            "layer",
            "'layer': a square layer on an elastic foundation; 'block': simple-cubic block on a fixed bottom layer",
            choices=("layer", "block"),
        ),
        Key(L, "nx", "int", 200, "nodes along x (sliding direction)", "a", low=4, high=8192),
        Key(L, "ny", "int", 200, "nodes along y", "a", low=4, high=8192),
        Key(
            L,
            "nz",
            "int",
            1,
            "mobile layers of the block (block only; it rests on one more, fixed, layer)",
            "a",
            low=1,
            high=4096,
        ),
        Key(L, "k1", "float", 1.0, "nearest-neighbour spring stiffness", "k1", low=0.0, low_open=True),
        Key(L, "k2", "float", 0.5, "next-nearest-neighbour spring stiffness (seed: k1/2)", "k1", low=0.0),
        Key(
            L,
            "springs",
            "str",
            "componentwise",
            "'componentwise': the seed's Hooke law on relative "
            "displacements; 'central': geometrically exact central-force springs",
            choices=("componentwise", "central"),
        ),
        Key(L, "foundation", "float", 0.05, "layer only: spring from every node to its rest position", "k1", low=0.0),
        Key(L, "mass", "float", 1.0, "node mass", "m", low=0.0, low_open=True),
        Key(L, "damping", "float", 1.0, "gamma: damping of every node (1/gamma is the time unit)", "m/t", low=0.0),
        Key(
            L,
            "temperature",
            "float",
            0.0,
            "kB T of the Langevin sources (D = 2 gamma kB T); at most MAX_TEMPERATURE, where thermal displacements "
            "are already several a (beyond, the noise overflows the fields)",
            "k1 a^2",
            low=0.0,
            high=MAX_TEMPERATURE,
        ),
        Key(
            L,
            "thermostat",
            "str",
            "boundary",
            "which nodes carry Langevin sources: 'boundary' (nodes next to the "
            "sides and, block, the fixed bottom), 'all' or 'none'",
            choices=("boundary", "all", "none"),
        ),
        Key(
            L,
            "damp_interior",
            "bool",
            True,
            "damp the nodes without sources too (the seed: gamma on every node); "
            "false: only thermostatted nodes are damped",
        ),
        Key(L, "sides", "str", "open", "lateral boundaries", choices=("open", "fixed", "periodic")),
        Key(
            L,
            "symmetry",
            "str",
            "none",
            "mirror planes through the ball's path, so that a symmetric problem runs on part of the lattice: "
            "'y' models the half y >= 0 of a lattice of 2 ny rows (mirror plane y = -1/2, the ball slides "
            "along it); 'xy' the quarter x, y >= 0 of a 2 nx x 2 ny lattice (planes x = -1/2 and y = -1/2; "
            "indentation only, slide_distance = 0). Forces and areas are those of the whole lattice; the "
            "fields, noise included, are mirror-symmetric",
            choices=("none", "y", "xy"),
        ),
        Key(B, "radius", "float", 80.0, "R of the rigid sphere (or cylinder)", "a", low=0.0, low_open=True),
        Key(
            B,
            "shape",
            "str",
            "sphere",
            "the rigid indenter: 'sphere', or 'cylinder' of radius R with its axis along y through the ball's "
            "centre (eqs. 6-7 with the distance to the axis); with lattice.sides = 'periodic' the block is then "
            "in plane strain. Forces and areas stay those of the whole lattice: the force per unit length is "
            "FN / ny (a mirror plane y = -1/2 counts twice, 2 ny)",
            choices=("sphere", "cylinder"),
        ),
        Key(B, "mass", "float", 1000.0, "M of the ball", "m", low=0.0, low_open=True),
        Key(
            B,
            "drive_stiffness",
            "float",
            1000.0,
            "K of the Prandtl-Tomlinson spring (x, y and z)",
            "k1",
            low=0.0,
            low_open=True,
        ),
        Key(
            B,
            "damping",
            "float",
            2000.0,
            "damping of the ball's velocity relative to the drive (default: critical damping on the default "
            "drive, so the ball moves at the drive's velocity, as eq. 5 intends; on the soft drive K = 100 with "
            "the literal eq. 8 and a large f_crit, below about 400 a glue sawtooth makes the ball itself stick "
            "and slip)",
            "m/t",
            low=0.0,
        ),
        Key(
            B,
            "repulsion_energy",
            "float",
            1.0,
            "U0_rep of eq. (6)",
            "k1 a^2",
            low=0.0,
            low_open=True,
            high=MAX_INTERACTION_ENERGY,
        ),
        Key(B, "repulsion_length", "float", 0.1, "R_rep of eq. (6)", "a", low=MIN_INTERACTION_LENGTH),
        Key(
            B,
            "adhesion_energy",
            "float",
            0.3,
            "|U0_adh| of eq. (7); 0 = no adhesive belt",
            "k1 a^2",
            low=0.0,
            high=MAX_INTERACTION_ENERGY,
        ),
        Key(B, "adhesion_length", "float", 0.3, "R_adh of eq. (7)", "a", low=MIN_INTERACTION_LENGTH),
        Key(
            B,
            "work_of_adhesion",
            "float",
            0.0,
            "w; > 0 replaces adhesion_energy by the well depth giving this w "
            "per unit area (-min U = w a^2, see adhesion.ball.adhesion_energy_for_w)",
            "k1/a",
            low=0.0,
            high=MAX_WORK_OF_ADHESION,
        ),
        Key(
            B,
            "interaction_range",
            "float",
            0.0,
            f"range of the adhesive belt; > 0 (then at least {MIN_INTERACTION_LENGTH}) replaces adhesion_length",
            "a",
            low=0.0,
        ),
        Key(
            B,
            "attach_distance",
            "float",
            0.3,
            "dR_crit of eq. (8): a node closer than this to the sphere is glued",
            "a",
            low=0.0,
        ),
        Key(
            B,
            "detach_force",
            "float",
            0.4,
            "f_crit of eq. (8): the critical force above which a glued node is released (see ball.release); "
            "0 = never glue",
            "k1 a",
            low=0.0,
        ),
        Key(
            B,
            "release",
            "str",
            "force",
            "what f_crit is compared with: 'displacement': eq. (8), k1 |r - r0| (glue while <= f_crit, "
            "release above); 'force': the force holding the node on the ball (the substrate's pull, "
            "tangential plus tensile normal); 'never': full stick, every node that touches (comes within "
            "contact_distance of the ball, as A counts it) glues and is never released (f_crit, "
            "attach_fraction and attach_distance unused; the frictionless, non-adhesive contact is instead "
            "adhesion_energy = 0 and detach_force = 0)",
            choices=("displacement", "force", "never"),
        ),
        Key(
            B,
            "glue_interval",
            "float",
            0.05,
            "how often eq. (8) is checked (rounded to a whole number of steps, at least one; glued nodes "
            "move with the ball every step). With the default attach_fraction the result hardly depends on "
            "it; with attach_fraction = 1 a released node glues again at the next check, still loaded near "
            "f_crit, and the gluing's friction is set by this interval",
            "1/gamma",
            low=0.0,
            low_open=True,
            high=MAX_GLUE_INTERVAL,
        ),
        Key(
            B,
            "attach_fraction",
            "float",
            0.5,
            "a free node in the attach shell glues only while its load (see ball.release) is at most this "
            "fraction of f_crit; released above f_crit. 1 = eq. (8) as written, which in continuous time "
            "has no friction: a released node is glued again at once, still loaded near f_crit",
            "",
            low=0.0,
            high=1.0,
            low_open=True,
        ),
        Key(
            B,
            "contact_distance",
            "float",
            0.5,
            "a node closer than this to the sphere (or glued) counts in A",
            "a",
            low=0.0,
            low_open=True,
        ),
        Key(P, "indentation", "float", 1.0, "d: depth of the drive below first geometric contact", "a", low=0.0),
        Key(
            P,
            "approach_time",
            "float",
            20.0,
            "t0 of the approach (Vz = -(d + start_gap)/t0)",
            "1/gamma",
            low=0.0,
            low_open=True,
        ),
        Key(
            P,
            "start_gap",
            "float",
            1.0,
            "clearance between sphere and surface at t = 0 (0: the seed's Vz = -d/t0)",
            "a",
            low=0.0,
        ),
        Key(P, "hold_time", "float", 10.0, "rest before sliding", "1/gamma", low=0.0),
        Key(P, "velocity", "float", 0.05, "Vx of the drive while sliding", "a gamma", low=0.0, low_open=True),
        Key(P, "slide_distance", "float", 40.0, "sliding distance of the drive", "a", low=0.0),
        Key(P, "return", "bool", True, "slide back to the start"),
        Key(P, "pull_off", "bool", True, "then lift until the contact is lost"),
        Key(P, "pull_off_velocity", "float", 0.05, "lifting speed of the drive", "a gamma", low=0.0, low_open=True),
        Key(
            P,
            "pull_off_height",
            "float",
            8.0,
            "the pull-off ends at the latest this far above the lowest drive position",
            "a",
            low=0.0,
            low_open=True,
        ),
        Key(
            R,
            "dt",
            "float",
            0.05,
            "time step (checked against the lattice's stability limit)",
            "1/gamma",
            low=0.0,
            low_open=True,
        ),
        Key(R, "sample_every", "int", 20, "steps between time-series rows", low=1),
        Key(R, "snapshot_every", "int", 2000, "steps between field snapshots; 0 = none", low=0),
        Key(
            R,
            "checkpoint_every",
            "int",
            20000,
            "steps between checkpoints (rounded up to a sample); 0 = only on SIGINT/SIGTERM and at the end",
            low=0,
        ),
        Key(R, "seed", "int", 1, "seed of the Langevin noise", low=0, high=2**62),
        Key(
            R,
            "threads",
            "int",
            0,
            "threads of the lattice kernels; 0 = all numba threads (lattices below 8192 nodes use one). "
            "On a machine where other work holds cores, fewer threads avoid waiting at each step's barrier",
            low=0,
        ),
        Key(
            R,
            "precision",
            "str",
            "float64",
            "floating point type of the lattice fields",
            choices=("float64", "float32"),
        ),
        Key(R, "movie", "bool", False, "write movie.mp4 of the maps (one frame per snapshot)"),
        Key(R, "figures", "bool", True, "write the figures"),
    ]


def _check_dt(cfg: Config) -> None:
    # numba kernels: 1 s to import, not wanted by `import adhesion`
    from adhesion.lattice import stability_dt

    lat = cfg.lattice
    kf = lat.foundation if lat.geometry == "layer" else 0.0
    lim = STABILITY_MARGIN * stability_dt(lat.geometry, lat.springs, lat.k1, lat.k2, kf, lat.mass)
    if cfg.run.dt > lim:
        raise InputError(
            f"run.dt = {cfg.run.dt!r}: above the stability limit of this lattice; must be <= {lim:.4g} "
            f"({STABILITY_MARGIN} x 2/omega_max for {lat.geometry}, {lat.springs}, k1 = {lat.k1}, k2 = {lat.k2})"
        )


def _check_geometry(cfg: Config) -> None:
    lat, b, pr = cfg.lattice, cfg.ball, cfg.protocol
    if lat.geometry == "block" and pr.indentation >= lat.nz:
        raise InputError(
            f"protocol.indentation = {pr.indentation!r}: deeper than the block; must be < lattice.nz = {lat.nz}"
        )
    if pr.indentation >= b.radius:
        raise InputError(f"protocol.indentation = {pr.indentation!r}: must be < ball.radius = {b.radius}")
    mx, my = mirror_planes(lat.symmetry)
    if lat.symmetry != "none" and lat.sides == "periodic":
        raise InputError(
            f"lattice.symmetry = {lat.symmetry!r}: mirror planes need open or fixed sides; must be 'none' "
            "with lattice.sides = 'periodic'"
        )
    if mx and pr.slide_distance > 0:
        raise InputError(
            f"protocol.slide_distance = {pr.slide_distance!r}: lattice.symmetry = 'xy' has a mirror plane "
            "across the slide; must be 0, or lattice.symmetry = 'y' for a slide"
        )
    # the whole lattice the model stands for: a mirrored side counts twice
    nx_all, ny_all = lat.nx * (2 if mx else 1), lat.ny * (2 if my else 1)
    rho = derive(cfg).footprint_radius
    whole = " (mirrored whole)" if lat.symmetry != "none" else ""
    span = math.ceil(2 * rho + 2)
    # the cylinder's footprint is a strip along y across the whole lattice: only its width must fit
    if b.shape == "cylinder" and 2 * rho + 2 > nx_all:
        raise InputError(
            f"ball.radius = {b.radius!r}: the cylinder's footprint (a strip {2 * rho:.1f} a wide at the "
            f"interaction height) is wider than the lattice{whole} along x ({nx_all}); must be smaller, or "
            f"lattice.nx >= {math.ceil(span / 2) if mx else span}"
        )
    if b.shape == "sphere" and 2 * rho + 2 > min(nx_all, ny_all):
        raise InputError(
            f"ball.radius = {b.radius!r}: its footprint (diameter {2 * rho:.1f} a at the interaction height) is "
            f"larger than the lattice{whole} ({nx_all} x {ny_all}); must be smaller, or lattice.nx >= "
            f"{math.ceil(span / 2) if mx else span} and lattice.ny >= {math.ceil(span / 2) if my else span}"
        )
    need = pr.slide_distance + 2 * rho + 2
    if need > nx_all:
        raise InputError(
            f"protocol.slide_distance = {pr.slide_distance!r}: the slide leaves the lattice (footprint radius "
            f"{rho:.1f} a, nx = {lat.nx}); must be <= {lat.nx - 2 * rho - 2:.1f}"
        )


def _check_interactions(cfg: Config) -> None:
    b = cfg.ball
    if b.detach_force > 0 and b.attach_distance <= 0:
        raise InputError("ball.attach_distance = 0: must be > 0 when ball.detach_force > 0 (gluing on)")
    if 0 < b.interaction_range < MIN_INTERACTION_LENGTH:
        raise InputError(
            f"ball.interaction_range = {b.interaction_range!r}: must be 0 (off) or >= {MIN_INTERACTION_LENGTH}"
        )


def _check_drive(cfg: Config) -> None:
    """The ball on its drive spring is stable at the time step, and the drive moves less than
    MAX_DRIVE_STEP per step in every phase (an absurd speed or clearance would jump it through the
    lattice in a step or two)."""
    b, pr, dt = cfg.ball, cfg.protocol, cfg.run.dt
    lim = STABILITY_MARGIN * 2.0 * math.sqrt(b.mass / b.drive_stiffness)
    if dt > lim:
        raise InputError(
            f"run.dt = {dt!r}: above the stability limit of the ball on its drive; must be <= {lim:.4g} "
            f"({STABILITY_MARGIN} x 2 sqrt(M/K) for ball.mass = {b.mass}, ball.drive_stiffness = {b.drive_stiffness})"
        )
    speeds = {
        "protocol.approach_time": (pr.indentation + pr.start_gap) / pr.approach_time,
        "protocol.velocity": pr.velocity,
        "protocol.pull_off_velocity": pr.pull_off_velocity if pr.pull_off else 0.0,
    }
    for key, v in speeds.items():
        if v * dt > MAX_DRIVE_STEP:
            what = "the approach (protocol.indentation + protocol.start_gap)/t0" if "approach" in key else key
            raise InputError(
                f"{key} = {cfg.get(key)!r}: {what} moves the drive {v * dt:.3g} a per step of run.dt = {dt}; "
                f"must be at most {MAX_DRIVE_STEP} a per step"
            )


#: planned bytes per lattice node (padded grid): u and v in two buffers (12 words), the weights and
#: the diagonal stiffness, the two-step windows and tension tiles, with room to spare
NODE_BYTES = {"float64": 160, "float32": 96}
#: planned bytes per time-series row (a dict of 13 floats while the run lasts, then a DataFrame row)
ROW_BYTES = 1200
#: planned bytes per surface node of one field snapshot (34: eight float32 fields, two uint8)
SNAPSHOT_NODE_BYTES = 40
#: copies of the snapshots at the outputs' peak: the run's own, the one pickled to the child that
#: writes the run's files (adhesion.commands) and its unpickled copy there, the .npz's stacked arrays
SNAPSHOT_COPIES = 4


def protocol_time(cfg: Config) -> float:
    """The protocol's duration (1/gamma): approach, hold, slide, return, pull-off."""
    pr = cfg.protocol
    slide = pr.slide_distance / pr.velocity
    pull = pr.pull_off_height / pr.pull_off_velocity if pr.pull_off else 0.0
    return pr.approach_time + pr.hold_time + slide * (2 if getattr(pr, "return") else 1) + pull


def _check_resources(cfg: Config) -> None:
    lat, run = cfg.lattice, cfg.run
    steps = protocol_time(cfg) / run.dt
    check_steps(steps, "the protocol", "run.dt and the protocol's times")
    planes = lat.nz + 2 if lat.geometry == "block" else 1
    nodes = (lat.nx + 2) * (lat.ny + 2) * planes
    rows = steps / run.sample_every
    snaps = steps / run.snapshot_every if run.snapshot_every else 0.0
    need = (
        nodes * NODE_BYTES[run.precision]
        + rows * (ROW_BYTES + 8 * lat.nx)
        + snaps * SNAPSHOT_COPIES * SNAPSHOT_NODE_BYTES * lat.nx * lat.ny
    )
    size = f"{lat.nx} x {lat.ny}" + (f" x {lat.nz}" if lat.geometry == "block" else "")
    check_memory(
        need,
        f"a {size} {lat.geometry} over {steps:.3g} steps ({rows:.3g} samples, {snaps:.3g} snapshots)",
        "lattice.nx, lattice.ny, lattice.nz, run.dt, run.sample_every, run.snapshot_every",
    )


def schema() -> Schema:
    """The Schema of ``contactlab slide``."""
    return Schema(
        "slide",
        _keys(),
        checks=(_check_geometry, _check_dt, _check_interactions, _check_drive, _check_resources),
        title="lattice sliding run (lattice units a = k1 = m = 1, time 1/gamma)",
    )


def defaults() -> Config:
    return schema().defaults()
