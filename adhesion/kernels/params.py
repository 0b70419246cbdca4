"""The kernels' parameters: index tables of the float and integer parameter arrays, the layout
constants of their scratch, and the conversion of a parameter to the state's precision.

:func:`adhesion.kernels.run_chunk` takes its parameters as two flat arrays, ``p`` (float64) and
``ip`` (int64): their entries are the fields of :class:`FloatParams` and :class:`IntParams`, in
that order (:func:`float_params`, :func:`int_params` build them by name), and the ``P_*`` and
``I_*`` constants are the fields' indices, found by name. They stay arrays, not named tuples, at
the boundary between driver and kernels: the driver sets a chunk's entries (its steps, the drive)
in a copy and the tests switch single entries. Within the kernels, the groups of values they pass
one another are named tuples (:class:`Coefficients`, :class:`Noise`, :class:`Sphere`, ...), read
by name.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba.core import types
from numba.extending import overload


class FloatParams(NamedTuple):
    """The float parameters, ``p[i]`` the i-th field (lattice units; the ball's drive is eq. (5)'s)."""

    dt: float  # time step
    mass: float  # node mass m
    k1: float  # nearest-neighbour spring constant
    k2: float  # next-nearest-neighbour spring constant
    kf: float  # foundation spring to the rest position (layer; 0 for the block)
    c1: float  # O step of a thermostatted node: exp(-gamma dt/m)
    c2: float  # its noise amplitude sqrt((1 - c1^2) kB T/m)
    c1i: float  # O step of the other nodes (c1, or 1 without interior damping)
    radius: float  # the ball's radius R
    ball_mass: float
    drive_stiffness: float  # kd of the spring to the drive
    c1_ball: float  # the ball's O step, exp(-gamma_b dt/m_b), relative to the drive
    repulsion_energy: float  # U0 of the repulsion, eq. (6)
    repulsion_length: float
    adhesion_energy: float  # |U0_adh| of the adhesion well, eq. (7)
    adhesion_range: float
    attach_distance: float  # dR_crit of eq. (9)
    detach_force: float  # f_crit of eq. (8)
    cutoff: float  # the ball's force is 0 beyond r - R > cutoff
    drive_x0: float  # the drive's position at the phase's start (x, y, z) and velocity (x, z)
    drive_y0: float
    drive_z0: float
    drive_vx: float
    drive_vz: float
    attach_force: float  # a free node in the attach shell glues only while its load is at most this


class IntParams(NamedTuple):
    """The integer parameters, ``ip[i]`` the i-th field."""

    nx: int  # the padded grid NX, NY, NZ
    ny: int
    nz: int
    nsteps: int  # steps of this chunk
    step0: int  # the step the chunk starts at
    phase_step0: int  # the step its phase started at
    seed: int
    periodic: int  # 1: periodic sides
    central: int  # 1: central springs, 0: componentwise
    block: int  # 1: block, 0: layer
    ball_on: int  # 1: the ball can touch the lattice in this chunk
    box_i0: int  # the surface nodes [box_i0, box_i1) x [box_j0, box_j1) that can touch the ball
    box_i1: int
    box_j0: int
    box_j1: int
    release: int  # 0: eq. (8), k1 |u| against f_crit; 1: the force that holds the node (holding_force)
    mirror: int  # bit 0: mirror plane x = -1/2, bit 1: y = -1/2 (:func:`_mirror_halo`)
    glue_every: int  # eq. (8) is checked on the steps that are multiples of this
    pairs: int  # 1: the componentwise block without the ball steps two at a time (adhesion.machine.pairs_pay)
    shape: int  # 0: the ball is a sphere; 1: a cylinder along y (distance to its axis), ball.shape


def float_params(**values: float) -> np.ndarray:
    """The float parameter array ``p`` from its entries by name (the fields of :class:`FloatParams`)."""
    return np.array(FloatParams(**values), dtype=np.float64)


def int_params(**values: int) -> np.ndarray:
    """The integer parameter array ``ip`` from its entries by name (the fields of :class:`IntParams`)."""
    return np.array(IntParams(**values), dtype=np.int64)


# indices into p and ip, by name
P_DT = FloatParams._fields.index("dt")
P_MASS = FloatParams._fields.index("mass")
P_K1 = FloatParams._fields.index("k1")
P_K2 = FloatParams._fields.index("k2")
P_KF = FloatParams._fields.index("kf")
P_C1 = FloatParams._fields.index("c1")
P_C2 = FloatParams._fields.index("c2")
P_C1I = FloatParams._fields.index("c1i")
P_R = FloatParams._fields.index("radius")
P_MB = FloatParams._fields.index("ball_mass")
P_KD = FloatParams._fields.index("drive_stiffness")
P_C1B = FloatParams._fields.index("c1_ball")
P_U0R = FloatParams._fields.index("repulsion_energy")
P_RR = FloatParams._fields.index("repulsion_length")
P_UA = FloatParams._fields.index("adhesion_energy")
P_RA = FloatParams._fields.index("adhesion_range")
P_DRC = FloatParams._fields.index("attach_distance")
P_FC = FloatParams._fields.index("detach_force")
P_CUT = FloatParams._fields.index("cutoff")
P_XD0 = FloatParams._fields.index("drive_x0")
P_YD0 = FloatParams._fields.index("drive_y0")
P_ZD0 = FloatParams._fields.index("drive_z0")
P_VXD = FloatParams._fields.index("drive_vx")
P_VZD = FloatParams._fields.index("drive_vz")
P_FA = FloatParams._fields.index("attach_force")
N_P = len(FloatParams._fields)
I_NX = IntParams._fields.index("nx")
I_NY = IntParams._fields.index("ny")
I_NZ = IntParams._fields.index("nz")
I_NSTEPS = IntParams._fields.index("nsteps")
I_STEP0 = IntParams._fields.index("step0")
I_PSTEP0 = IntParams._fields.index("phase_step0")
I_SEED = IntParams._fields.index("seed")
I_PERIODIC = IntParams._fields.index("periodic")
I_CENTRAL = IntParams._fields.index("central")
I_BLOCK = IntParams._fields.index("block")
I_BALL = IntParams._fields.index("ball_on")
I_BI0 = IntParams._fields.index("box_i0")
I_BI1 = IntParams._fields.index("box_i1")
I_BJ0 = IntParams._fields.index("box_j0")
I_BJ1 = IntParams._fields.index("box_j1")
I_RELEASE = IntParams._fields.index("release")
I_MIRROR = IntParams._fields.index("mirror")
I_GLUE_EVERY = IntParams._fields.index("glue_every")
I_PAIRS = IntParams._fields.index("pairs")
I_SHAPE = IntParams._fields.index("shape")
N_IP = len(IntParams._fields)


# the small groups of values the kernels pass one another (built in run_chunk, read by name)
class Coefficients(NamedTuple):
    """The lattice kernels' coefficients, in the state's precision."""

    k1: float
    k2: float
    kf: float
    dtm: float  # dt/m
    c1i: float  # the O step's damping factor (no noise)
    h: float  # dt/2


class Noise(NamedTuple):
    """What the Langevin sources of one step need (:func:`adhesion.kernels.integrator._langevin_range`)."""

    step: int
    ntot: int  # nodes of the padded grid (the noise counter of node n is (step ntot + n) 3 + c)
    seed: int
    c1: float
    c2: float
    c1i: float
    h: float


class Sphere(NamedTuple):
    """The ball at the start of a step (centre x, y, z) and its force law, eqs. (6)-(7)."""

    x: float
    y: float
    z: float
    radius: float
    repulsion_energy: float
    repulsion_length: float
    adhesion_energy: float
    adhesion_range: float
    cutoff: float


class Box(NamedTuple):
    """Whether the ball touches the lattice, the surface plane, and the surface nodes
    [i0, i1) x [j0, j1) that can touch it."""

    ball_on: bool
    ksurf: int
    i0: int
    i1: int
    j0: int
    j1: int


class Surface(NamedTuple):
    """The padded grid's NX, NY, its surface plane and that plane's rest z, and the nodes under the
    ball [i0, i1) x [j0, j1) (gluing)."""

    nx: int
    ny: int
    ksurf: int
    z0: int
    i0: int
    i1: int
    j0: int
    j1: int


class GlueRule(NamedTuple):
    """Eqs. (8)-(9): the ball's radius, dR_crit, f_crit and the load at most which a node glues."""

    radius: float
    attach_distance: float
    detach_force: float
    attach_force: float


#: rows per task of the central block: a task takes its band up through the planes with the
#: tensions of two planes' rows in its tiles (2 x 9 x 18 rows x 130 x 8 B = 337 KB at nx = 128:
#: they stay in cache), so that the tensions never go to memory
CENTRAL_BAND_ROWS = 16
#: planes in each band's window of the two-step sweep's middle step (:func:`_pair_band`): when it
#: is full its last two planes move to its start, so a larger window copies less (2 planes in
#: PAIR_SLOTS - 2) but takes more cache
PAIR_SLOTS = 10


def _like(x, arr):
    """``x`` in the precision of ``arr``'s elements (float32 or float64), chosen at compile time;
    a float64 state gets ``x`` itself, so its code is the same as without the conversion."""
    return arr.dtype.type(x)


@overload(_like, inline="always")
def _like_overload(x, arr):
    if arr.dtype == types.float32:
        return lambda x, arr: np.float32(x)
    return lambda x, arr: x
