"""The kernels' parameters: index tables of the float and integer parameter arrays, the layout
constants of their scratch, and the conversion of a parameter to the state's precision.

:func:`adhesion.kernels.run_chunk` takes its parameters as two flat arrays, ``p`` (float64) and
``ip`` (int64), indexed by the ``P_*`` and ``I_*`` constants below.
"""

from __future__ import annotations

import numpy as np
from numba.core import types
from numba.extending import overload

# float parameters, p[...]
P_DT, P_MASS, P_K1, P_K2, P_KF = 0, 1, 2, 3, 4
P_C1, P_C2, P_C1I = 5, 6, 7
P_R, P_MB, P_KD, P_C1B = 8, 9, 10, 11
P_U0R, P_RR, P_UA, P_RA, P_DRC, P_FC, P_CUT = 12, 13, 14, 15, 16, 17, 18
P_XD0, P_YD0, P_ZD0, P_VXD, P_VZD = 19, 20, 21, 22, 23
P_FA = 24  # a free node in the attach shell glues only while its load is at most this (attach_fraction f_crit)
N_P = 25
# integer parameters, ip[...]
I_NX, I_NY, I_NZ, I_NSTEPS, I_STEP0, I_PSTEP0, I_SEED = 0, 1, 2, 3, 4, 5, 6
I_PERIODIC, I_CENTRAL, I_BLOCK, I_BALL = 7, 8, 9, 10
I_BI0, I_BI1, I_BJ0, I_BJ1 = 11, 12, 13, 14
I_RELEASE = 15  # 0: eq. (8), k1 |u| against f_crit; 1: the force that holds the node (holding_force)
I_MIRROR = 16  # bit 0: mirror plane x = -1/2, bit 1: y = -1/2 (:func:`_mirror_halo`)
I_GLUE_EVERY = 17  # eq. (8) is checked on the steps that are multiples of this
I_PAIRS = 18  # 1: the componentwise block without the ball steps two at a time (run_chunk; simulate.pairs_pay)
N_IP = 19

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
