"""Numba kernels of the adhesive lattice: one fused force-and-integrate sweep per time step.

Layout (see :mod:`adhesion.lattice`): every field is a flat array over a padded grid of
``NZ x NY x NX`` nodes (C order, index ``n = (k*NY + j)*NX + i``) with a one-node halo on every
side that carries the boundary condition, so the stencil needs no bounds checks:

- ``kind`` (uint8): 0 absent (open side, open top), 1 fixed (fixed side, the block's fixed
  bottom layer), 2 mobile, 3 mobile and thermostatted (Langevin source), 4 periodic or mirror
  image (filled after every step by :func:`_periodic_halo` or :func:`_mirror_halo`).
- ``w`` (float): 1 where a node exists (kind > 0), else 0; a spring to a halo node is multiplied
  by it, so an open side has no spring, a fixed side a spring to a node that never moves.
- ``U``, ``V``: displacement from the rest position and velocity, shape ``(2, 3, N)``: two
  buffers (ping-pong) of the three components; ``cur`` says which holds the present state, so a
  failed step leaves the last good state untouched. The other buffer holds an earlier state: the
  step before after a single sweep, two steps back after a two-step one. The block kernels read
  ``U[cur]`` (and the componentwise one also ``V[cur]`` and writes ``U[nxt]``, ``V[nxt]``) as one
  flat (3 N) array, the components N apart: a stencil then needs one pointer per row of
  neighbours instead of three, and the loops keep their pointers in registers.
- ``diag`` (float): per mobile node ``k1 sum_nn w + k2 sum_nnn w`` (0 on the halo): the block's
  componentwise force is ``k1 sum_nn u + k2 sum_nnn u - diag u`` (absent nodes keep u = 0), and
  in a block sweep ``diag = 0`` marks the halo nodes between rows, which keep their state.
- ``tension`` (bands, 2, 9, (CENTRAL_BAND_ROWS + 2) NX): the central block's spring tensions,
  computed once per spring per step (:func:`_spring_row`) into two cache-sized tiles per band of
  rows, just before the force-and-update sweep of a plane needs them (:func:`central_block_force`).

Block sweeps run in parallel tasks of 32 rows (one loop over a contiguous range each; the central
block in bands of CENTRAL_BAND_ROWS rows, each taken up through the planes); the layer and the
surface rows under the ball run row by row. The componentwise block without the ball in contact
steps two at a time where its state is over twice the last-level cache (temporal blocking,
:func:`_pair_band`; ``ip[I_PAIRS]``): bands of rows take both steps up through the planes, with
the middle step in a cache-sized window of their own, so a node-step moves half the bytes of a
single sweep; the numbers are bit for bit those of single steps.

The ``layer`` geometry has ``NZ = 1`` and in-plane neighbours (4 + 4) plus a foundation spring
to the rest position; the ``block`` has 6 + 12 neighbours and ``NZ = nz + 2`` (plane 0 is the
fixed bottom layer, plane ``nz + 1`` the open halo above the surface plane ``nz``).

Units: lattice units (a = k1 = m = 1 unless given). Rest positions: x = i - 1, y = j - 1,
z = k - nz (block) or 0 (layer), so the undeformed surface is z = 0. Forces are forces on the
node; ``fball`` is the force of the substrate on the ball.

Integrator: BAOAB (Leimkuhler & Matthews 2013) in its one-force-evaluation form. The stored
velocity is the one after the O step; one step is ``v += dt f(u)/m`` (the two half kicks),
``u += dt/2 v``, ``v = c1 v + c2 xi`` (O: exact Ornstein-Uhlenbeck for damping gamma and noise
D = 2 gamma kB T on thermostatted nodes; ``c1 = exp(-gamma dt/m)``, ``c2 = sqrt((1-c1^2) kB T/m)``;
damping only, ``c1i``, on the other nodes), ``u += dt/2 v``. Without damping it is velocity
Verlet. The noise is a counter-based hash of (seed, step, node, component), so a run is the
same for any thread count and on resume.

No kernel compiles with fastmath ``reassoc``: with it, LLVM may associate a sum differently in
two compilations of the same code (a fresh one and the one numba loads from its cache), and a
run resumed in a new process could then leave the series of the run it continues. The row
loops count non-finite values as integers, a reduction that vectorizes without reassoc.
"""

from __future__ import annotations

import math
import platform

import llvmlite.binding as _llvm
import numba as nb
import numpy as np
from llvmlite import ir
from numba.core import cgutils, types
from numba.extending import intrinsic, overload

# numba gives no noalias on array arguments, so LLVM vectorizes a row loop only behind runtime
# overlap checks between every written and every read pointer: the fused block row (13 arrays,
# 19 stencil offsets) needs hundreds, far above LLVM's defaults (8, and 128 under a pragma), and
# stayed scalar. The checks run once per row call; set before any kernel compiles (a cached kernel
# keeps the code it was compiled with).
_llvm.set_option("", "-runtime-memory-check-threshold=4096")
_llvm.set_option("", "-vectorize-memory-check-threshold=4096")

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

SQRT2 = math.sqrt(2.0)
#: rows per task of the central block: a task takes its band up through the planes with the
#: tensions of two planes' rows in its tiles (2 x 9 x 18 rows x 130 x 8 B = 337 KB at nx = 128:
#: they stay in cache), so that the tensions never go to memory
CENTRAL_BAND_ROWS = 16
#: planes in each band's window of the two-step sweep's middle step (:func:`_pair_band`): when it
#: is full its last two planes move to its start, so a larger window copies less (2 planes in
#: PAIR_SLOTS - 2) but takes more cache
PAIR_SLOTS = 10
_M1 = np.uint64(0xBF58476D1CE4E5B9)
_M2 = np.uint64(0x94D049BB133111EB)
_G = np.uint64(0x9E3779B97F4A7C15)
_S30, _S27, _S31, _S11 = np.uint64(30), np.uint64(27), np.uint64(31), np.uint64(11)
_TWO53 = 1.0 / 9007199254740992.0


_X86 = platform.machine().lower() in ("x86_64", "amd64", "i386", "i686")
_FTZ_DAZ = 0x8040  # MXCSR flush-to-zero (bit 15) and denormals-are-zero (bit 6)


def _ldmxcsr(builder, slot):
    fnty = ir.FunctionType(ir.VoidType(), [slot.type])
    builder.call(cgutils.get_or_insert_function(builder.module, fnty, "llvm.x86.sse.ldmxcsr"), [slot])


@intrinsic
def _flush_subnormals(typingctx):
    """Set FTZ and DAZ in this thread's MXCSR; returns the previous MXCSR (0 off x86, a no-op).

    A wave spreading into a lattice at rest leaves tails of subnormal displacements (< 2.2e-308)
    whose arithmetic costs ~100 cycles each (microcode assists): the 512 x 512 layer ran 3-4x
    slower for its first ~1000 slide steps. Flushing them to zero changes values by < 1e-307.
    """

    def codegen(context, builder, signature, args):
        i32 = ir.IntType(32)
        if not _X86:
            return ir.Constant(i32, 0)
        slot = cgutils.alloca_once(builder, i32)
        fnty = ir.FunctionType(ir.VoidType(), [slot.type])
        builder.call(cgutils.get_or_insert_function(builder.module, fnty, "llvm.x86.sse.stmxcsr"), [slot])
        old = builder.load(slot)
        builder.store(builder.or_(old, ir.Constant(i32, _FTZ_DAZ)), slot)
        _ldmxcsr(builder, slot)
        return old

    return types.uint32(), codegen


@intrinsic
def _restore_mxcsr(typingctx, old):
    """Restore the MXCSR returned by _flush_subnormals (a no-op off x86)."""

    def codegen(context, builder, signature, args):
        if _X86:
            slot = cgutils.alloca_once(builder, ir.IntType(32))
            builder.store(args[0], slot)
            _ldmxcsr(builder, slot)
        return context.get_dummy_value()

    return types.none(old), codegen


def _like(x, arr):
    """``x`` in the precision of ``arr``'s elements (float32 or float64), chosen at compile time;
    a float64 state gets ``x`` itself, so its code is the same as without the conversion."""
    return arr.dtype.type(x)


@overload(_like, inline="always")
def _like_overload(x, arr):
    if arr.dtype == types.float32:
        return lambda x, arr: np.float32(x)
    return lambda x, arr: x


@nb.njit(inline="always", cache=True)
def _step_component(u, v, f, dtm, c1i, h):
    """One BAOAB step of one displacement component without the noise: (new u, new v).

    B: v + dt/m f; A: half a drift; O: v scaled by c1i (the thermostat's noise, where there is one,
    is added later by _langevin); A: the other half drift with the scaled velocity.
    """
    a = v + dtm * f
    b = c1i * a
    return u + h * (a + b), b


@nb.njit(inline="always", cache=True)
def _mix(z: np.uint64) -> np.uint64:
    """splitmix64 finaliser: a bijective hash of a 64-bit word."""
    z = (z ^ (z >> _S30)) * _M1
    z = (z ^ (z >> _S27)) * _M2
    return z ^ (z >> _S31)


@nb.njit(inline="always", cache=True)
def gauss(seed: int, counter: int) -> float:
    """A standard normal number, a pure function of (seed, counter) (Box-Muller on two hashes)."""
    base = _mix(np.uint64(seed) * _G + np.uint64(counter) * np.uint64(2))
    h1 = _mix(base ^ np.uint64(0x632BE59BD9B4E019))
    h2 = _mix(base + _G)
    u1 = (float(h1 >> _S11) + 1.0) * _TWO53
    u2 = float(h2 >> _S11) * _TWO53
    return math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2)


@nb.njit(inline="always", cache=True)
def spring_force(dx: float, dy: float, dz: float, l0: float, k: float, central: bool) -> tuple:
    """Force on a node from one spring to a neighbour at separation ``d = r_nb - r`` (rest ``e``).

    central: ``k (|d| - l0) d/|d|`` (geometrically exact central force); componentwise
    (the seed's Hooke law on relative displacements): ``k (d - e)``. For componentwise the
    caller passes ``d - e`` (the relative displacement) and ``l0`` is unused.
    """
    if central:
        r = math.sqrt(dx * dx + dy * dy + dz * dz)
        s = k * (r - l0) / r
        return s * dx, s * dy, s * dz
    return k * dx, k * dy, k * dz


@nb.njit(cache=True, error_model="numpy")
def _bond(ux, uy, uz, w, n, m, ex, ey, ez, l0, k, central):
    """Force on node ``n`` from its spring to node ``m`` (rest vector ``e``, length ``l0``, weight
    ``w[m]``). A function of its own, not inlined by numba: typing 26 inlined copies per
    :func:`node_force` doubled the first compilation; LLVM inlines the calls (no call is left in
    the machine code of the kernels). error_model="numpy": a zero-length central spring gives
    inf/nan, caught by the non-finite checks, with no exception branch."""
    kk = k * w[m]
    if central:
        return spring_force(ex + (ux[m] - ux[n]), ey + (uy[m] - uy[n]), ez + (uz[m] - uz[n]), l0, kk, True)
    return spring_force(ux[m] - ux[n], uy[m] - uy[n], uz[m] - uz[n], l0, kk, False)


@nb.njit(inline="always", cache=True)
def node_force(ux, uy, uz, w, n, sx, sy, sz, k1, k2, kf, central, block):
    """Total spring (and foundation) force on node ``n``; the stencil unrolled.

    numba retypes inlined IR at every inlined call, untaken branches included, so this is inlined
    only once into each small kernel that evaluates it node by node (:func:`_ball_row`,
    :func:`_update_glue`, :func:`holding_force`, :func:`forces`); the row loops call
    :func:`_node_force_call`. Inlined into :func:`run_chunk` and every row kernel, with its 26
    springs inlined too, it made the first compilation take over three minutes.
    """
    q = SQRT2
    if block:
        a0, a1, a2 = _bond(ux, uy, uz, w, n, n + sx, 1.0, 0.0, 0.0, 1.0, k1, central)
        b0, b1, b2 = _bond(ux, uy, uz, w, n, n - sx, -1.0, 0.0, 0.0, 1.0, k1, central)
        c0, c1, c2 = _bond(ux, uy, uz, w, n, n + sy, 0.0, 1.0, 0.0, 1.0, k1, central)
        d0, d1, d2 = _bond(ux, uy, uz, w, n, n - sy, 0.0, -1.0, 0.0, 1.0, k1, central)
        e0, e1, e2 = _bond(ux, uy, uz, w, n, n + sz, 0.0, 0.0, 1.0, 1.0, k1, central)
        f0, f1, f2 = _bond(ux, uy, uz, w, n, n - sz, 0.0, 0.0, -1.0, 1.0, k1, central)
        fx = a0 + b0 + c0 + d0 + e0 + f0
        fy = a1 + b1 + c1 + d1 + e1 + f1
        fz = a2 + b2 + c2 + d2 + e2 + f2
        # 12 face diagonals
        a0, a1, a2 = _bond(ux, uy, uz, w, n, n + sx + sy, 1.0, 1.0, 0.0, q, k2, central)
        b0, b1, b2 = _bond(ux, uy, uz, w, n, n - sx - sy, -1.0, -1.0, 0.0, q, k2, central)
        c0, c1, c2 = _bond(ux, uy, uz, w, n, n + sx - sy, 1.0, -1.0, 0.0, q, k2, central)
        d0, d1, d2 = _bond(ux, uy, uz, w, n, n - sx + sy, -1.0, 1.0, 0.0, q, k2, central)
        fx += a0 + b0 + c0 + d0
        fy += a1 + b1 + c1 + d1
        fz += a2 + b2 + c2 + d2
        a0, a1, a2 = _bond(ux, uy, uz, w, n, n + sx + sz, 1.0, 0.0, 1.0, q, k2, central)
        b0, b1, b2 = _bond(ux, uy, uz, w, n, n - sx - sz, -1.0, 0.0, -1.0, q, k2, central)
        c0, c1, c2 = _bond(ux, uy, uz, w, n, n + sx - sz, 1.0, 0.0, -1.0, q, k2, central)
        d0, d1, d2 = _bond(ux, uy, uz, w, n, n - sx + sz, -1.0, 0.0, 1.0, q, k2, central)
        fx += a0 + b0 + c0 + d0
        fy += a1 + b1 + c1 + d1
        fz += a2 + b2 + c2 + d2
        a0, a1, a2 = _bond(ux, uy, uz, w, n, n + sy + sz, 0.0, 1.0, 1.0, q, k2, central)
        b0, b1, b2 = _bond(ux, uy, uz, w, n, n - sy - sz, 0.0, -1.0, -1.0, q, k2, central)
        c0, c1, c2 = _bond(ux, uy, uz, w, n, n + sy - sz, 0.0, 1.0, -1.0, q, k2, central)
        d0, d1, d2 = _bond(ux, uy, uz, w, n, n - sy + sz, 0.0, -1.0, 1.0, q, k2, central)
        fx += a0 + b0 + c0 + d0
        fy += a1 + b1 + c1 + d1
        fz += a2 + b2 + c2 + d2
        return fx, fy, fz
    a0, a1, a2 = _bond(ux, uy, uz, w, n, n + sx, 1.0, 0.0, 0.0, 1.0, k1, central)
    b0, b1, b2 = _bond(ux, uy, uz, w, n, n - sx, -1.0, 0.0, 0.0, 1.0, k1, central)
    c0, c1, c2 = _bond(ux, uy, uz, w, n, n + sy, 0.0, 1.0, 0.0, 1.0, k1, central)
    d0, d1, d2 = _bond(ux, uy, uz, w, n, n - sy, 0.0, -1.0, 0.0, 1.0, k1, central)
    fx = a0 + b0 + c0 + d0 - kf * ux[n]
    fy = a1 + b1 + c1 + d1 - kf * uy[n]
    fz = a2 + b2 + c2 + d2 - kf * uz[n]
    a0, a1, a2 = _bond(ux, uy, uz, w, n, n + sx + sy, 1.0, 1.0, 0.0, q, k2, central)
    b0, b1, b2 = _bond(ux, uy, uz, w, n, n - sx - sy, -1.0, -1.0, 0.0, q, k2, central)
    c0, c1, c2 = _bond(ux, uy, uz, w, n, n + sx - sy, 1.0, -1.0, 0.0, q, k2, central)
    d0, d1, d2 = _bond(ux, uy, uz, w, n, n - sx + sy, -1.0, 1.0, 0.0, q, k2, central)
    fx += a0 + b0 + c0 + d0
    fy += a1 + b1 + c1 + d1
    fz += a2 + b2 + c2 + d2
    return fx, fy, fz


@nb.njit(cache=True, error_model="numpy", fastmath={"contract", "nsz"})
def _node_force_call(ux, uy, uz, w, n, sx, sy, sz, k1, k2, kf, central, block):
    """:func:`node_force` as a function of its own, for the central layer's row loop (LLVM inlines
    it there, with the row kernels' flags); error_model="numpy": a zero-length central spring gives
    inf/nan (caught by the row's non-finite check), with no exception branch."""
    return node_force(ux, uy, uz, w, n, sx, sy, sz, k1, k2, kf, central, block)


@nb.njit(inline="always", cache=True)
def _cross(u, n, sy, sz):
    """Sum of ``u`` over the four neighbours of node ``n`` in its y-z plane (block)."""
    return (u[n + sy] + u[n - sy]) + (u[n + sz] + u[n - sz])


@nb.njit(inline="always", cache=True)
def _diagonals(u, n, sy, sz):
    """Sum of ``u`` over the four face-diagonal neighbours of node ``n`` in its y-z plane (block)."""
    return (u[n + sy + sz] + u[n - sy - sz]) + (u[n + sy - sz] + u[n - sy + sz])


# the nine forward springs of a block node (flat offset > 0): rest vector, rest length, nearest?
# The force on node n is the sum over its forward springs and over the forward springs of the
# nodes n - offset that end at n, so each spring's length (a square root and a division) is
# computed once per step, in _spring_row, instead of once from each end.
N_FORWARD = 9


@nb.njit(inline="always", cache=True)
def _length(u, n, m, cs, ex, ey, ez):
    """Length ``|e + u_m - u_n|`` of the spring n -> m with rest vector e (u flat, the components
    ``cs`` apart)."""
    dx = _like(ex, u) + (u[m] - u[n])
    dy = _like(ey, u) + (u[m + cs] - u[n + cs])
    dz = _like(ez, u) + (u[m + cs + cs] - u[n + cs + cs])
    return math.sqrt(dx * dx + dy * dy + dz * dz)


@nb.njit(inline="always", cache=True)
def _recip3(a, b, c, scale):
    """``1/a, 1/b, 1/c`` given ``scale = 1/(a b c)``, by multiplications."""
    return scale * (b * c), scale * (a * c), scale * (a * b)


@nb.njit(cache=True, error_model="numpy", fastmath={"contract", "nsz"})
def _spring_row(u, cs, w, S, n0, n1, off, sx, sy, sz, k1, k2):
    """Tensions ``S[b, n - off] = k w_n w_m (1 - l0/r)`` of the nine forward central springs of
    nodes n0 .. n1-1 (block; r the spring's length, l0 its rest length; S a tile of rows: the band
    loop of :func:`run_chunk`).

    Forward directions b: +x, +y, +z, +x+y, -x+y, +x+z, -x+z, +y+z, -y+z (all positive flat
    offsets, so any node but those of the top plane can be swept without bounds checks). The
    nine reciprocal lengths come from one division (batch inversion: the divider also serves
    the square roots and bounds this loop); a zero length gives inf/nan, which the row's
    non-finite check catches.
    """
    # every constant in u's precision: a float32 block then computes its tensions in float32
    q = _like(SQRT2, u)
    one = _like(1.0, u)
    k1 = _like(k1, u)
    k2 = _like(k2, u)
    usx = np.uint64(sx)
    usy = np.uint64(sy)
    usz = np.uint64(sz)
    uoff = np.uint64(off)
    ucs = np.uint64(cs)
    s0, s1, s2, s3, s4, s5, s6, s7, s8 = S[0], S[1], S[2], S[3], S[4], S[5], S[6], S[7], S[8]
    for i in range(n0, n1):
        n = np.uint64(i)
        t = n - uoff
        r0 = _length(u, n, n + usx, ucs, 1.0, 0.0, 0.0)
        r1 = _length(u, n, n + usy, ucs, 0.0, 1.0, 0.0)
        r2 = _length(u, n, n + usz, ucs, 0.0, 0.0, 1.0)
        r3 = _length(u, n, n + usy + usx, ucs, 1.0, 1.0, 0.0)
        r4 = _length(u, n, n + usy - usx, ucs, -1.0, 1.0, 0.0)
        r5 = _length(u, n, n + usz + usx, ucs, 1.0, 0.0, 1.0)
        r6 = _length(u, n, n + usz - usx, ucs, -1.0, 0.0, 1.0)
        r7 = _length(u, n, n + usz + usy, ucs, 0.0, 1.0, 1.0)
        r8 = _length(u, n, n + usz - usy, ucs, 0.0, -1.0, 1.0)
        pa = r0 * r1 * r2
        pb = r3 * r4 * r5
        pc = r6 * r7 * r8
        inv = one / (pa * pb * pc)
        i0, i1, i2 = _recip3(r0, r1, r2, inv * (pb * pc))
        i3, i4, i5 = _recip3(r3, r4, r5, inv * (pa * pc))
        i6, i7, i8 = _recip3(r6, r7, r8, inv * (pa * pb))
        wn = w[n]
        s0[t] = (k1 * (wn * w[n + usx])) * (one - i0)
        s1[t] = (k1 * (wn * w[n + usy])) * (one - i1)
        s2[t] = (k1 * (wn * w[n + usz])) * (one - i2)
        s3[t] = (k2 * (wn * w[n + usy + usx])) * (one - q * i3)
        s4[t] = (k2 * (wn * w[n + usy - usx])) * (one - q * i4)
        s5[t] = (k2 * (wn * w[n + usz + usx])) * (one - q * i5)
        s6[t] = (k2 * (wn * w[n + usz - usx])) * (one - q * i6)
        s7[t] = (k2 * (wn * w[n + usz + usy])) * (one - q * i7)
        s8[t] = (k2 * (wn * w[n + usz - usy])) * (one - q * i8)


@nb.njit(inline="always", cache=True)
def _ends(u, sf, sb, n, off):
    """``s_f u_(n+off) + s_b u_(n-off)``, ``s_f + s_b`` and ``s_f - s_b`` of one spring direction at
    node n (s_f the forward spring's tension, s_b the backward one's, from n - off)."""
    return sf * u[n + off] + sb * u[n - off], sf + sb, sf - sb


@nb.njit(inline="always", cache=True)
def central_block_force(u, cs, Sc, Sp, n, t, sx, sy, sz):
    """Central-force block force on node ``n`` from the spring tensions of :func:`_spring_row`.

    Sc holds the tensions of node n's plane and Sp those of the plane below, both tiles with the
    row length of the lattice; ``t`` is node n's index in them. ``f = sum_b s_b (e_b + u_m - u_n)
    = sum_b s_b u_m - u_n sum_b s_b + sum_b s_b e_b``: the same forces as :func:`node_force`
    (central, block) to rounding, in three multiply-adds a spring. A forward spring has rest
    vector e, the backward one (from n - off) -e, so the e-terms take the difference ``sf - sb``
    of each direction. u is flat, the components ``cs`` apart (as in :func:`_row_w_block_at`).
    """
    ny_ = n + cs
    nz_ = ny_ + cs
    # unrolled by hand: written as a loop over the nine directions the row stayed scalar (measured)
    x0, s0, d0 = _ends(u, Sc[0, t], Sc[0, t - sx], n, sx)  # +x
    y0 = _ends(u, Sc[0, t], Sc[0, t - sx], ny_, sx)[0]
    z0 = _ends(u, Sc[0, t], Sc[0, t - sx], nz_, sx)[0]
    x1, s1, d1 = _ends(u, Sc[1, t], Sc[1, t - sy], n, sy)  # +y
    y1 = _ends(u, Sc[1, t], Sc[1, t - sy], ny_, sy)[0]
    z1 = _ends(u, Sc[1, t], Sc[1, t - sy], nz_, sy)[0]
    x2, s2, d2 = _ends(u, Sc[2, t], Sp[2, t], n, sz)  # +z
    y2 = _ends(u, Sc[2, t], Sp[2, t], ny_, sz)[0]
    z2 = _ends(u, Sc[2, t], Sp[2, t], nz_, sz)[0]
    x3, s3, d3 = _ends(u, Sc[3, t], Sc[3, t - sy - sx], n, sy + sx)  # +x+y
    y3 = _ends(u, Sc[3, t], Sc[3, t - sy - sx], ny_, sy + sx)[0]
    z3 = _ends(u, Sc[3, t], Sc[3, t - sy - sx], nz_, sy + sx)[0]
    x4, s4, d4 = _ends(u, Sc[4, t], Sc[4, t - sy + sx], n, sy - sx)  # -x+y
    y4 = _ends(u, Sc[4, t], Sc[4, t - sy + sx], ny_, sy - sx)[0]
    z4 = _ends(u, Sc[4, t], Sc[4, t - sy + sx], nz_, sy - sx)[0]
    x5, s5, d5 = _ends(u, Sc[5, t], Sp[5, t - sx], n, sz + sx)  # +x+z
    y5 = _ends(u, Sc[5, t], Sp[5, t - sx], ny_, sz + sx)[0]
    z5 = _ends(u, Sc[5, t], Sp[5, t - sx], nz_, sz + sx)[0]
    x6, s6, d6 = _ends(u, Sc[6, t], Sp[6, t + sx], n, sz - sx)  # -x+z
    y6 = _ends(u, Sc[6, t], Sp[6, t + sx], ny_, sz - sx)[0]
    z6 = _ends(u, Sc[6, t], Sp[6, t + sx], nz_, sz - sx)[0]
    x7, s7, d7 = _ends(u, Sc[7, t], Sp[7, t - sy], n, sz + sy)  # +y+z
    y7 = _ends(u, Sc[7, t], Sp[7, t - sy], ny_, sz + sy)[0]
    z7 = _ends(u, Sc[7, t], Sp[7, t - sy], nz_, sz + sy)[0]
    x8, s8, d8 = _ends(u, Sc[8, t], Sp[8, t + sy], n, sz - sy)  # -y+z
    y8 = _ends(u, Sc[8, t], Sp[8, t + sy], ny_, sz - sy)[0]
    z8 = _ends(u, Sc[8, t], Sp[8, t + sy], nz_, sz - sy)[0]
    ssum = ((s0 + s1) + (s2 + s3)) + ((s4 + s5) + (s6 + s7)) + s8
    fx = ((x0 + x1) + (x2 + x3)) + ((x4 + x5) + (x6 + x7)) + x8 + (((d0 + d3) + (d5 - d4)) - d6)
    fy = ((y0 + y1) + (y2 + y3)) + ((y4 + y5) + (y6 + y7)) + y8 + (((d1 + d3) + (d4 + d7)) - d8)
    fz = ((z0 + z1) + (z2 + z3)) + ((z4 + z5) + (z6 + z7)) + z8 + (((d2 + d5) + (d6 + d7)) + d8)
    return fx - ssum * u[n], fy - ssum * u[ny_], fz - ssum * u[nz_]


@nb.njit(inline="always", cache=True)
def ball_node_force(
    rx: float, ry: float, rz: float, R: float, u0r: float, rr: float, ua: float, ra: float, cut: float
) -> tuple:
    """Force of the ball on a node at ``r`` (relative to the ball's centre), eqs. (6)-(7).

    U(r) = u0r exp(-(r - R)/rr) - ua exp(-((r - R)/ra)^2) (ua = |U0_adh| >= 0); the force is
    -dU/dr along the outward normal; zero beyond ``r - R > cut``.
    """
    r = math.sqrt(rx * rx + ry * ry + rz * rz)
    h = r - R
    if h > cut:
        return 0.0, 0.0, 0.0
    fr = (u0r / rr) * math.exp(-h / rr)
    if ua > 0.0:
        x = h / ra
        fr -= 2.0 * ua * x / ra * math.exp(-x * x)
    s = fr / r
    return s * rx, s * ry, s * rz


@nb.njit(inline="always", cache=True)
def _not_finite(x):
    """Whether ``x`` is inf or nan (``inf - inf`` and ``nan - nan`` are nan), for the row loops'
    non-finite checks: they add these up as an integer count, a reduction that vectorizes
    without fastmath reassoc (a float sum of the values would need it)."""
    return x - x != 0.0


@nb.njit(cache=True)
def _first_nonfinite(tx, ty, tz, wx, wy, wz, base, i0, i1):
    """Flat index of the first node in base+i0..base+i1-1 with a non-finite new state, or -1."""
    nonfinite = 0
    ub = np.uint64(base)
    for i in range(i0, i1):
        n = ub + np.uint64(i)
        nonfinite += _not_finite((tx[n] + ty[n] + tz[n]) + (wx[n] + wy[n] + wz[n]))
    if nonfinite == 0:
        return -1
    for i in range(i0, i1):
        n = base + i
        if not math.isfinite(tx[n] + ty[n] + tz[n] + wx[n] + wy[n] + wz[n]):
            return n
    return -1


@nb.njit(inline="always", cache=True)
def _row(fields, w, diag, tension, base, i0, i1, strides, coef, flat, block):
    """Central-force row: force and BAOAB update (damping c1i, no noise) of nodes base+i0 .. base+i1-1
    of the block or the layer; a branch-free loop.

    Returns the flat index of the first node whose new state is not finite, or -1. The callers
    compile with error_model="numpy": a zero-length central spring gives inf/nan (caught by the
    non-finite check) instead of an exception branch that would keep the loop scalar.
    fields = (ux, uy, uz, vx, vy, vz, tx, ty, tz, wx, wy, wz): the present displacement and
    velocity and the buffers of the new ones; strides = (sx, sy, sz); coef = (k1, k2, kf, dtm, c1i, h);
    tension = (Sc, Sp, t0): the central block's tension tiles of this plane and the one below, and
    the flat node index at tile index 0 (the other kernels ignore it: run_chunk passes them its
    (1, 2, 9, 1) scratch).
    """
    ux, uy, uz, vx, vy, vz, tx, ty, tz, wx, wy, wz = fields
    sx, sy, sz = strides
    k1, k2, kf, dtm, c1i, h = coef
    sc, sp, t0 = tension
    ut0 = np.uint64(t0)
    ucs = np.uint64(flat[0].size // 3)
    # unsigned indices: numba then emits no negative-index wraparound, so the loads stay
    # contiguous (packed) instead of becoming gathers
    ub = np.uint64(base)
    usx = np.uint64(sx)
    usy = np.uint64(sy)
    usz = np.uint64(sz)
    nonfinite = 0
    for i in range(i0, i1):
        n = ub + np.uint64(i)
        if block:
            fx, fy, fz = central_block_force(flat[0], ucs, sc, sp, n, n - ut0, usx, usy, usz)
        else:
            # the central layer (the componentwise ones have _row_w_layer, _row_w_block_at); the
            # constant flags give every row kernel the same, single, specialization of the call
            fx, fy, fz = _node_force_call(ux, uy, uz, w, n, usx, usy, usz, k1, k2, kf, True, False)
        nux, bx = _step_component(ux[n], vx[n], fx, dtm, c1i, h)
        nuy, by = _step_component(uy[n], vy[n], fy, dtm, c1i, h)
        nuz, bz = _step_component(uz[n], vz[n], fz, dtm, c1i, h)
        if block:
            # a block range may span whole rows, side halo nodes included: those (diag = 0) keep
            # their state (a select, so the loop stays branch-free)
            mobile = diag[n] != 0.0
            nux = nux if mobile else ux[n]
            nuy = nuy if mobile else uy[n]
            nuz = nuz if mobile else uz[n]
            bx = bx if mobile else vx[n]
            by = by if mobile else vy[n]
            bz = bz if mobile else vz[n]
        tx[n] = nux
        ty[n] = nuy
        tz[n] = nuz
        wx[n] = bx
        wy[n] = by
        wz[n] = bz
        nonfinite += _not_finite((nux + nuy + nuz) + (bx + by + bz))
    if nonfinite == 0:
        return -1
    return _first_nonfinite(tx, ty, tz, wx, wy, wz, base, i0, i1)


@nb.njit(cache=True, error_model="numpy", fastmath={"contract", "nsz"})
def _row_c_block(fields, w, diag, tension, base, i0, i1, strides, coef, flat):
    """Central block row (see _row): the forces from the spring tensions of _spring_row."""
    return _row(fields, w, diag, tension, base, i0, i1, strides, coef, flat, True)


@nb.njit(cache=True, error_model="numpy", fastmath={"contract", "nsz"})
def _row_c_layer(fields, w, diag, tension, base, i0, i1, strides, coef, flat):
    """Central layer row (see _row)."""
    return _row(fields, w, diag, tension, base, i0, i1, strides, coef, flat, False)


@nb.njit(cache=True, error_model="numpy", fastmath={"contract", "nsz"})
def _row_w_block(fields, w, diag, tension, base, i0, i1, strides, coef, flat):
    """Componentwise block row: :func:`_row_w_block_at` over the lattice's own buffers
    (vectorized, weight-free, one pass a component). flat = (u, v, u', v'): the present and the
    new state as flat (3 N) arrays, which it uses."""
    u, v, tu, tv = flat
    n3 = u.size // 3
    return _row_w_block_at(u, v, tu, tv, diag, base, base, base, i0, i1, n3, n3, strides, coef)


@nb.njit(cache=True, error_model="numpy", fastmath={"contract", "nsz"})
def _row_w_block_at(u, v, tu, tv, diag, rb, db, wb, i0, i1, cr, cw, rstrides, coef):
    """Componentwise block step of nodes i0 .. i1-1 with the state read, the diagonal read and
    the new state written at three different places: node i is read at ``rb + i`` of u and v
    (component c at ``c cr`` further), its neighbours at the strides ``rstrides`` of that layout,
    its diagonal stiffness at ``db + i`` (the lattice's flat index) and its new state written at
    ``wb + i`` of tu, tv (component c at ``c cw`` further). :func:`_row_w_block` is the case
    rb = db = wb over the lattice's own buffers; the two-step sweep (:func:`_pair_band`) reads or
    writes a band's cache-resident window instead.

    One flat array per field, not one per component, and one pass over the row per component.
    x is the unit stride of every layout (rstrides[0] must be 1), so the loads at x +- 1 share the
    address register of their row, and a component's loads come from 9 row pointers, which stay
    in registers (one loop over all three components reloaded 37-66 spilled pointers from the
    stack every vector iteration, counted in its assembly). The force is
    ``k1 sum_nn u + k2 sum_nnn u - diag u_n``, equal to the sum of ``k w_m (u_m - u_n)`` over the
    18 springs because an absent node keeps ``u = 0`` (the halo is never written) and
    ``diag = k1 sum_nn w + k2 sum_nnn w``
    (:func:`adhesion.lattice.diagonal_stiffness`), with no weights. The four nearest neighbours
    in node i's y-z plane, summed (:func:`_cross`), are also the face-diagonal neighbours of
    nodes i - 1 and i + 1, so each sum is made once and carried for two nodes: 11 loads a
    component-node instead of 19. ``contactlab bench lattice`` (128 x 128 x 32, 2 threads, four
    runs alternated with the single loop over the components): one step a sweep 375 M
    node-steps/s against 273 M, two steps 346 M against 270 M. No reassoc: with it, LLVM
    reassociated the carried sums differently in a fresh and in a cached compilation, and pairs
    then differed from single steps at 6e-17; the non-finite check is an integer count instead.
    Nodes with diag = 0 (the side halo inside a range of whole rows) keep their state. Returns
    the first written index whose new state is not finite, or -1.
    """
    _, sy, sz = rstrides
    k1, k2, kf, dtm, c1i, h = coef
    urb = np.uint64(rb)
    udb = np.uint64(db)
    uwb = np.uint64(wb)
    usx = np.uint64(1)  # a constant, not rstrides[0]: then x +- 1 need no registers of their own
    usy = np.uint64(sy)
    usz = np.uint64(sz)
    nonfinite = 0
    for c in range(3):
        ur = urb + np.uint64(c * cr)
        uw = uwb + np.uint64(c * cw)
        # the y-z cross sums at x = i - 1 and i, carried from node to node
        c0 = ur + np.uint64(i0)
        pm = _cross(u, c0 - usx, usy, usz)
        p0 = _cross(u, c0, usy, usz)
        for i in range(i0, i1):
            ui = np.uint64(i)
            n = ur + ui
            d = diag[udb + ui]
            pp = _cross(u, n + usx, usy, usz)
            f = k1 * ((u[n + usx] + u[n - usx]) + p0) + k2 * ((pm + pp) + _diagonals(u, n, usy, usz)) - d * u[n]
            pm, p0 = p0, pp
            nu, b = _step_component(u[n], v[n], f, dtm, c1i, h)
            mobile = d != 0.0
            nu = nu if mobile else u[n]
            b = b if mobile else v[n]
            tu[uw + ui] = nu
            tv[uw + ui] = b
            nonfinite += _not_finite(nu + b)
    if nonfinite == 0:
        return -1
    return _first_nonfinite(tu, tu[cw:], tu[2 * cw :], tv, tv[cw:], tv[2 * cw :], wb, i0, i1)


@nb.njit(inline="always", cache=True)
def _lap_layer(uc, w, out, base, i0, i1, sx, sy, k1, k2, kf):
    """Componentwise spring and foundation force on one component (layer stencil) into out."""
    ub = np.uint64(base)
    sx = np.uint64(sx)
    sy = np.uint64(sy)
    for i in range(i0, i1):
        n = ub + np.uint64(i)
        u = uc[n]
        f1 = (
            w[n + sx] * (uc[n + sx] - u)
            + w[n - sx] * (uc[n - sx] - u)
            + w[n + sy] * (uc[n + sy] - u)
            + w[n - sy] * (uc[n - sy] - u)
        )
        f2 = (
            w[n + sx + sy] * (uc[n + sx + sy] - u)
            + w[n - sx - sy] * (uc[n - sx - sy] - u)
            + w[n + sx - sy] * (uc[n + sx - sy] - u)
            + w[n - sx + sy] * (uc[n - sx + sy] - u)
        )
        out[n] = k1 * f1 + k2 * f2 - kf * u


@nb.njit(inline="always", cache=True)
def _kick_drift(uc, vc, tc, wc, base, i0, i1, dtm, c1i, h):
    """BAOAB update of one component with the force stored in wc (the new velocity buffer)."""
    ub = np.uint64(base)
    for i in range(i0, i1):
        n = ub + np.uint64(i)
        a = vc[n] + dtm * wc[n]
        b = c1i * a
        tc[n] = uc[n] + h * (a + b)
        wc[n] = b


@nb.njit(cache=True)
def _row_w_layer(fields, w, diag, tension, base, i0, i1, strides, coef, flat):
    """Componentwise layer row: the components decouple, so each is a stencil loop (force into the
    new-velocity buffer) and a pointwise update: short loops over few arrays that LLVM vectorizes
    (kept from when the fused 13-array loop was scalar: numba gives no noalias on arguments)."""
    ux, uy, uz, vx, vy, vz, tx, ty, tz, wx, wy, wz = fields
    sx, sy, sz = strides
    k1, k2, kf, dtm, c1i, h = coef
    _lap_layer(ux, w, wx, base, i0, i1, sx, sy, k1, k2, kf)
    _kick_drift(ux, vx, tx, wx, base, i0, i1, dtm, c1i, h)
    _lap_layer(uy, w, wy, base, i0, i1, sx, sy, k1, k2, kf)
    _kick_drift(uy, vy, ty, wy, base, i0, i1, dtm, c1i, h)
    _lap_layer(uz, w, wz, base, i0, i1, sx, sy, k1, k2, kf)
    _kick_drift(uz, vz, tz, wz, base, i0, i1, dtm, c1i, h)
    return _first_nonfinite(tx, ty, tz, wx, wy, wz, base, i0, i1)


@nb.njit(inline="always", cache=True)
def _plain_row(fields, w, diag, tension, base, i0, i1, strides, coef, flat, central, block):
    """The branch-free row kernel for the spring model and geometry, over nodes base+i0 .. base+i1-1."""
    if central:
        if block:
            return _row_c_block(fields, w, diag, tension, base, i0, i1, strides, coef, flat)
        return _row_c_layer(fields, w, diag, tension, base, i0, i1, strides, coef, flat)
    if block:
        return _row_w_block(fields, w, diag, tension, base, i0, i1, strides, coef, flat)
    return _row_w_layer(fields, w, diag, tension, base, i0, i1, strides, coef, flat)


@nb.njit(inline="always", cache=True)
def _plane_rows(fields, w, diag, tension, glue, fbrow, k, j0, j1, strides, coef, flat, sphere, box, central, block):
    """Step rows j0 .. j1-1 of plane k; returns the first non-finite node or -1.

    box = (ball on, ksurf, bi0, bi1, bj0, bj1): the surface nodes that interact with the ball
    (:func:`_ball_row`); tension as in :func:`_row`. A block's rows away from the ball run as one
    range (fewer loop set-ups; the side halo between them is masked), the others row by row
    around the ball's nodes. (The prange bodies of :func:`run_chunk` pass these one by one: a
    tuple holding the fields tuple did not pass into numba's parallel loop.)
    """
    ball_on, ksurf, bi0, bi1, bj0, bj1 = box
    z0 = k - ksurf  # the rest z of plane k
    nx = strides[1]
    ny = strides[2] // nx
    # the first mobile column, typed int64: a literal 1 would compile every row kernel a second
    # time, for the argument type Literal[int](1)
    i_first = np.int64(1)
    badi = -1
    if block and not (ball_on and k == ksurf and j0 < bj1 and j1 > bj0):
        base = (k * ny + j0) * nx
        return _plain_row(
            fields, w, diag, tension, base, i_first, (j1 - j0 - 1) * nx + nx - 1, strides, coef, flat, central, block
        )
    for j in range(j0, j1):
        with_ball = ball_on and k == ksurf and j >= bj0 and j < bj1
        base = (k * ny + j) * nx
        lo = bi0 if with_ball else nx - 1
        hi = bi1 if with_ball else nx - 1
        # the plain nodes: one branch-free loop per spring model and geometry
        b1 = _plain_row(fields, w, diag, tension, base, i_first, lo, strides, coef, flat, central, block)
        b2 = _plain_row(fields, w, diag, tension, base, hi, nx - 1, strides, coef, flat, central, block)
        if b1 < 0:
            b1 = b2
        if with_ball:
            # the nodes under the ball: ball forces, glued nodes
            bb = _ball_row(fields, w, glue, fbrow, base, j, z0, lo, hi, strides, coef, sphere, central, block)
            if b1 < 0:
                b1 = bb
        if badi < 0:
            badi = b1
    return badi


@nb.njit(cache=True)
def _langevin(therm, tx, ty, tz, wx, wy, wz, step, ntot, seed, c1, c2, c1i, h):
    """O step of the thermostatted nodes after the sweep: their c1i a becomes c1 a + c2 xi (u follows)."""
    _langevin_range(therm, 0, therm.size, tx, ty, tz, wx, wy, wz, 0, step, ntot, seed, c1, c2, c1i, h)


@nb.njit(inline="always", cache=True)
def _langevin_range(therm, q0, q1, tx, ty, tz, wx, wy, wz, shift, step, ntot, seed, c1, c2, c1i, h):
    """:func:`_langevin` for the thermostatted nodes therm[q0:q1], whose new state lies at
    ``n - shift`` of (tx, ..., wz) (a band's ring in the two-step sweep); the noise is that of node n."""
    for q in range(q0, q1):
        n = therm[q]
        m = n - shift
        cnt = (step * ntot + n) * 3
        ax = wx[m] / c1i
        ay = wy[m] / c1i
        az = wz[m] / c1i
        bx = c1 * ax + c2 * gauss(seed, cnt)
        by = c1 * ay + c2 * gauss(seed, cnt + 1)
        bz = c1 * az + c2 * gauss(seed, cnt + 2)
        tx[m] += h * (bx - wx[m])
        ty[m] += h * (by - wy[m])
        tz[m] += h * (bz - wz[m])
        wx[m] = bx
        wy[m] = by
        wz[m] = bz


@nb.njit(inline="always", cache=True)
def _row_range_langevin(src, dst, dst6, diag, therm, rb, db, wb, i0, i1, rstrides, coef, noise):
    """:func:`_row_w_block_at` from src = (u, v, component stride) into dst = (u', v', component
    stride), then the Langevin O step of the thermostatted nodes among ``db + i0 .. db + i1 - 1``
    on dst6, the six component arrays of dst; noise = (step, ntot, seed, c1, c2, c1i, h). Returns
    the first non-finite written index or -1."""
    u, v, cr = src
    tu, tv, cw = dst
    bad = _row_w_block_at(u, v, tu, tv, diag, rb, db, wb, i0, i1, cr, cw, rstrides, coef)
    step, ntot, seed, c1, c2, c1i, h = noise
    if therm.size > 0:
        q0 = np.searchsorted(therm, db + i0)
        q1 = np.searchsorted(therm, db + i1)
        tx, ty, tz, wx, wy, wz = dst6
        _langevin_range(therm, q0, q1, tx, ty, tz, wx, wy, wz, db - wb, step, ntot, seed, c1, c2, c1i, h)
    return bad


@nb.njit(inline="always", cache=True)
def _copy_nodes(src, dst, s0, d0, count):
    """dst[d0 + i] = src[f][s0 + i] for the six state fields, i < count (src, dst: 6-tuples)."""
    for f in range(6):
        a = src[f]
        b = dst[f]
        for i in range(count):
            b[d0 + i] = a[s0 + i]


@nb.njit(inline="always", cache=True)
def _ring_row_halo(ring, rn, nx, periodic, mirror_x):
    """The x halo of the ring row starting at ``rn``: the periodic image or the mirror image of
    its own row, as :func:`_periodic_halo` then :func:`_mirror_halo` fill it (u only)."""
    for f in range(3):
        r = ring[f]
        if periodic:
            r[rn] = r[rn + nx - 2]
            r[rn + nx - 1] = r[rn + 1]
        if mirror_x:
            r[rn] = -r[rn + 1] if f == 0 else r[rn + 1]


@nb.njit(cache=True)
def _pair_band(state, window, diag, therm, j0, j1, dims, sides, coef, noise):
    """Two time steps of the componentwise block's rows j0 .. j1-1 (all mobile planes), no ball.

    state = (U[cur], V[cur], U[nxt], V[nxt]), each (3, N): A, the state at step s (read only: a
    failed pair redoes its steps one by one from it), and B, the buffers that get step s + 2;
    window (6, M * (rows + 2) * nx): this band's window (the ring) of step s + 1, planes side by
    side, each holding rows j0 - 1 .. j1 (one more row on either side, computed here too: no
    other band's step s + 1 is needed). Plane k of step s + 1 is made
    (with its Langevin sources and its x halo), then plane k - 1 of step s + 2 from the three
    ring planes k - 2 .. k, so that each band reads A and writes B once for two steps while
    step s + 1 stays in cache. The window keeps M planes: when it is full the last two planes
    move to its start. Halo rows of step s + 1 (j = 0, ny - 1) are the periodic image (that row
    computed again), the mirror image of row 1, or the constant halo of A.

    The row kernel takes each field flat (:func:`_row_w_block_at`), the copies and the Langevin
    sources its six component arrays. dims = (nx, ny, nz, M); sides = (periodic, mirror_x,
    mirror_y); coef as in :func:`_row`;
    noise = (step s, ntot, seed, c1, c2, c1i, h). Returns -1, or the index (in the ring or in B)
    of a new value that is not finite: the caller then redoes the pair one step at a time, which
    stops at the exact step and names the node.
    """
    nx, ny, nz, nslots = dims
    periodic, mirror_x, mirror_y = sides
    step, ntot, seed, c1, c2, c1i, h = noise
    noise2 = (step + 1, ntot, seed, c1, c2, c1i, h)
    rows = window.shape[1] // (nslots * nx)  # ring rows per plane (band rows + 2)
    sp = rows * nx  # ring plane stride
    # the first mobile column, typed int64 like the other callers' (a literal 1 would compile
    # _row_w_block_at a second time)
    one = np.int64(1)
    gstr = (1, nx, nx * ny)
    rstr = (1, nx, sp)
    g0 = j0 - 1  # the global row of ring row 0
    ksurf = nz - 2
    Uc, Vc, Un, Vn = state
    A = (Uc[0], Uc[1], Uc[2], Vc[0], Vc[1], Vc[2])
    B = (Un[0], Un[1], Un[2], Vn[0], Vn[1], Vn[2])
    ring = (window[0], window[1], window[2], window[3], window[4], window[5])
    n3 = Uc.size
    rs = window.shape[1]
    fromA = (Uc.reshape(n3), Vc.reshape(n3), Uc.shape[1])
    toB = (Un.reshape(n3), Vn.reshape(n3), Un.shape[1])
    inring = (window[:3].reshape(3 * rs), window[3:].reshape(3 * rs), rs)
    nr = j1 - g0 + 1  # this band's ring rows (the last band may have fewer than the ring holds)
    bad = -1
    # plane 0 (the fixed bottom) of step s + 1 is that of step s
    _copy_nodes(A, ring, g0 * nx, 0, nr * nx)
    kb = 0  # the plane in ring slot 0
    for k in range(1, ksurf + 2):
        if k - kb == nslots:
            # the window is full: its last two planes go to its start
            _copy_nodes(ring, ring, (nslots - 2) * sp, 0, 2 * sp)
            kb += nslots - 2
        r0 = (k - kb) * sp  # ring index of (plane k, row g0, i = 0)
        gk = k * ny * nx
        if k > ksurf:
            # the open halo above the surface
            _copy_nodes(A, ring, gk + g0 * nx, r0, nr * nx)
        else:
            # step s + 1 of plane k: the mobile rows as one range, then the halo rows
            ja = max(g0, 1)
            jb = min(j1, ny - 2)
            rb = gk + ja * nx
            wb = r0 + (ja - g0) * nx
            # the range's first and last nodes are halo nodes it does not write
            _copy_nodes(A, ring, rb, wb, 1)
            _copy_nodes(A, ring, rb + (jb - ja + 1) * nx - 1, wb + (jb - ja + 1) * nx - 1, 1)
            b = _row_range_langevin(
                fromA, inring, ring, diag, therm, rb, rb, wb, one, (jb - ja) * nx + nx - 1, gstr, coef, noise
            )
            if bad < 0:
                bad = b
            for jg in (g0, j1):
                if jg != 0 and jg != ny - 1:
                    continue
                wg = r0 + (jg - g0) * nx
                _copy_nodes(A, ring, gk + jg * nx, wg, nx)
                if periodic:
                    js = ny - 2 if jg == 0 else 1
                    image = gk + js * nx  # the row whose periodic image this halo row is
                    b = _row_range_langevin(
                        fromA, inring, ring, diag, therm, image, image, wg, one, nx - 1, gstr, coef, noise
                    )
                    if bad < 0:
                        bad = b
            if periodic or mirror_x:
                for j in range(g0, j1 + 1):
                    # a halo row that is no periodic image is A's constant row, its x halo included
                    if periodic or (j != 0 and j != ny - 1):
                        _ring_row_halo(ring, r0 + (j - g0) * nx, nx, periodic, mirror_x)
            if mirror_y and g0 == 0:
                for i in range(nx):
                    ring[0][r0 + i] = ring[0][r0 + nx + i]
                    ring[1][r0 + i] = -ring[1][r0 + nx + i]
                    ring[2][r0 + i] = ring[2][r0 + nx + i]
        if k >= 2:
            # step s + 2 of plane k - 1 from ring planes k - 2 .. k
            kk = k - 1
            rb = (kk - kb) * sp + nx
            db = (kk * ny + j0) * nx
            b = _row_range_langevin(
                inring, toB, B, diag, therm, rb, db, db, one, (j1 - 1 - j0) * nx + nx - 1, rstr, coef, noise2
            )
            if bad < 0:
                bad = b
    return bad


@nb.njit(cache=True, inline="always")
def _holding_load(fx, fy, fz, rx, ry, rz):
    """The part of the substrate's force (fx, fy, fz) on a node that the glue must carry, with
    (rx, ry, rz) the sphere's outward normal at the node: the tangential part always, the normal
    part only where it pulls the node off the ball (a push into the sphere is carried by the
    repulsion). Returns sqrt(f_t^2 + max(f_n, 0)^2) (k1 a)."""
    r = math.sqrt(rx * rx + ry * ry + rz * rz)
    fn = (fx * rx + fy * ry + fz * rz) / r
    ft2 = fx * fx + fy * fy + fz * fz - fn * fn
    pull = fn if fn > 0.0 else 0.0
    return math.sqrt(max(ft2, 0.0) + pull * pull)


@nb.njit(cache=True)
def holding_force(ux, uy, uz, w, n, rx, ry, rz, strides, k1, k2, kf, central, block):
    """The force the ball must exert to hold node ``n`` where it is (``ball.release = 'force'``):
    :func:`_holding_load` of the substrate's force on it; (rx, ry, rz) its offset from the ball's
    centre (k1 a)."""
    fx, fy, fz = node_force(ux, uy, uz, w, n, strides[0], strides[1], strides[2], k1, k2, kf, central, block)
    return _holding_load(fx, fy, fz, rx, ry, rz)


@nb.njit(cache=True)
def _ball_row(fields, w, glue, fbrow, base, j, z0, i0, i1, strides, coef, sphere, central, block):
    """Step the surface nodes base+i0 .. base+i1-1 of row ``j`` under the ball; returns the first
    non-finite node or -1.

    A free node feels the springs and the ball (eqs. 6-7) and takes a BAOAB step (no noise); a
    glued one keeps its state here (it is moved with the ball after the ball's update) and its
    spring force goes to the ball. fbrow[j] gets the row's force on the ball. z0: the rest z of
    the row; sphere = (xb, yb, zb, R, u0r, rr, ua, ra, cut): the ball's centre at the start of the
    step and the parameters of :func:`ball_node_force`. A function of its own (not inlined into
    :func:`run_chunk`): the unrolled stencil inlined there made the first compilation minutes long.
    """
    ux, uy, uz, vx, vy, vz, tx, ty, tz, wx, wy, wz = fields
    sx, sy, sz = strides
    k1, k2, kf, dtm, c1i, h = coef
    xb, yb, zb, R, u0r, rr, ua, ra, cut = sphere
    nx = sy  # the surface index of node (i, j) is j * nx + i
    bad = -1
    fbx = 0.0
    fby = 0.0
    fbz = 0.0
    for i in range(i0, i1):
        n = base + i
        fx, fy, fz = node_force(ux, uy, uz, w, n, sx, sy, sz, k1, k2, kf, central, block)
        ns = j * nx + i
        if glue[ns] != 0:
            fbx += fx
            fby += fy
            fbz += fz
            tx[n] = ux[n]
            ty[n] = uy[n]
            tz[n] = uz[n]
            wx[n] = vx[n]
            wy[n] = vy[n]
            wz[n] = vz[n]
            continue
        gx, gy, gz = ball_node_force(
            (i - 1) + ux[n] - xb, (j - 1) + uy[n] - yb, z0 + uz[n] - zb, R, u0r, rr, ua, ra, cut
        )
        fx += gx
        fy += gy
        fz += gz
        fbx -= gx
        fby -= gy
        fbz -= gz
        nux, bx = _step_component(ux[n], vx[n], fx, dtm, c1i, h)
        nuy, by = _step_component(uy[n], vy[n], fy, dtm, c1i, h)
        nuz, bz = _step_component(uz[n], vz[n], fz, dtm, c1i, h)
        chk = nux + nuy + nuz + bx + by + bz
        if chk - chk != 0.0 and bad < 0:
            bad = n
        tx[n] = nux
        ty[n] = nuy
        tz[n] = nuz
        wx[n] = bx
        wy[n] = by
        wz[n] = bz
    fbrow[j, 0] = fbx
    fbrow[j, 1] = fby
    fbrow[j, 2] = fbz
    return bad


@nb.njit(cache=True)
def _move_glued(tx, ty, tz, wx, wy, wz, glue, gs, surf, ball):
    """Put every glued surface node at its offset gs from the ball's (updated) centre, with the
    ball's velocity. surf = (nx, ny, ksurf, z0, bi0, bi1, bj0, bj1): the padded sizes, the
    surface plane and its rest z, and the nodes under the ball."""
    nx, ny, ksurf, z0, bi0, bi1, bj0, bj1 = surf
    for j in range(bj0, bj1):
        for i in range(bi0, bi1):
            ns = j * nx + i
            if glue[ns] != 0:
                n = (ksurf * ny + j) * nx + i
                tx[n] = ball[0] + gs[0, ns] - float(i - 1)
                ty[n] = ball[1] + gs[1, ns] - float(j - 1)
                tz[n] = ball[2] + gs[2, ns] - float(z0)
                wx[n] = ball[3]
                wy[n] = ball[4]
                wz[n] = ball[5]


@nb.njit(cache=True)
def _update_glue(tx, ty, tz, w, glue, gs, surf, ball, glue_p, strides, springs, by_force, central, block):
    """Eqs. (8)-(9) for the surface nodes under the ball, all decided from the same positions.

    surf as in :func:`_move_glued`; springs = (k1, k2, kf); glue_p = (R, dR_crit, f_crit,
    f_attach): a glued node whose load (see I_RELEASE) exceeds f_crit is released; a free
    node within dR_crit of the sphere glues, at its present offset from the ball's centre, if its
    load is at most f_attach.
    """
    nx, ny, ksurf, z0, bi0, bi1, bj0, bj1 = surf
    k1, k2, kf = springs
    R, drc, fc, fa = glue_p
    xb = ball[0]
    yb = ball[1]
    zb = ball[2]
    for j in range(bj0, bj1):
        for i in range(bi0, bi1):
            ns = j * nx + i
            n = (ksurf * ny + j) * nx + i
            glued = glue[ns] != 0
            if glued:
                rx = gs[0, ns]
                ry = gs[1, ns]
                rz = gs[2, ns]
            else:
                rx = float(i - 1) + tx[n] - xb
                ry = float(j - 1) + ty[n] - yb
                rz = float(z0) + tz[n] - zb
                if abs(math.sqrt(rx * rx + ry * ry + rz * rz) - R) >= drc:
                    continue
            # the load eq. (8) compares with f_crit: the holding force (ball.release = 'force') or
            # k1 |r - r0|; one inlined node_force for both cases (each inlined copy is retyped)
            if by_force:
                fx, fy, fz = node_force(
                    tx, ty, tz, w, n, strides[0], strides[1], strides[2], k1, k2, kf, central, block
                )
                load = _holding_load(fx, fy, fz, rx, ry, rz)
            else:
                load = k1 * math.sqrt(tx[n] ** 2 + ty[n] ** 2 + tz[n] ** 2)
            if glued:
                if load > fc:
                    glue[ns] = 0
            elif load <= fa:
                glue[ns] = 1
                gs[0, ns] = rx
                gs[1, ns] = ry
                gs[2, ns] = rz


@nb.njit(parallel=True, cache=True)
def run_chunk(U, V, cur, w, diag, tension, ring, therm, glue, gs, fbrow, bad, p, ip, ball, fball):
    """Advance the lattice and the ball ``ip[I_NSTEPS]`` steps; the time loop is compiled.

    U, V: (2, 3, N) ping-pong buffers, ``cur`` the present one; w: (N,) see the module doc; diag
    (N,): the componentwise block's diagonal stiffness (:func:`adhesion.lattice.diagonal_stiffness`);
    tension (bands, 2, 9, (CENTRAL_BAND_ROWS + 2) nx): scratch tiles of the central block's spring
    tensions (:func:`_spring_row`), two for each band of rows; (1, 2, 9, 1) otherwise;
    therm: flat indices of the thermostatted nodes (their O step gets the Langevin source after
    the sweep; a glued one is then overwritten by the ball's motion); ring (bands, 6, slots *
    (band rows + 2) * nx): the componentwise block's windows of the middle step of a two-step
    sweep (:func:`_pair_band`), (1, 6, 1) where there is none; glue (int8, NY*NX) glued
    flags of the surface nodes and gs (3, NY*NX) their offsets from the ball centre; fbrow (NY, 3)
    and bad (rows,) scratch; p, ip parameters (P_*, I_* indices); ball (6,) position and velocity
    of the ball (updated); fball (3,) last substrate force on the ball. Only surface nodes with
    i in [BI0, BI1) and j in [BJ0, BJ1) interact with the ball; the other nodes run through one
    branch-free loop per spring model and geometry (_row_*). With mirror planes (``ip[I_MIRROR]``)
    the ball feels the whole lattice: the force across a plane cancels, the others double.

    The componentwise block without the ball steps two at a time (:func:`_pair_band`: A is read
    and B written once for two steps, half the memory traffic of two sweeps); a pair that meets a
    non-finite value is redone one step at a time from its untouched start, ``ip[I_PAIRS] = 0``
    turns the pairs off. Both give the same numbers, bit for bit.

    Returns (steps done, flat index of the first node whose new state was not finite or -1,
    the buffer now holding the state). On a non-finite value the step is not taken.
    """
    nx = ip[I_NX]
    ny = ip[I_NY]
    nz = ip[I_NZ]
    nsteps = ip[I_NSTEPS]
    step0 = ip[I_STEP0]
    pstep0 = ip[I_PSTEP0]
    seed = ip[I_SEED]
    periodic = ip[I_PERIODIC] != 0
    central = ip[I_CENTRAL] != 0
    block = ip[I_BLOCK] != 0
    ball_on = ip[I_BALL] != 0
    bi0 = ip[I_BI0]
    bi1 = ip[I_BI1]
    bj0 = ip[I_BJ0]
    bj1 = ip[I_BJ1]
    by_force = ip[I_RELEASE] != 0
    mirror_x = (ip[I_MIRROR] & 1) != 0
    mirror_y = (ip[I_MIRROR] & 2) != 0
    glue_every = max(ip[I_GLUE_EVERY], 1)
    fa = p[P_FA]
    dt = p[P_DT]
    m = p[P_MASS]
    k1 = p[P_K1]
    k2 = p[P_K2]
    kf = p[P_KF]
    c1 = p[P_C1]
    c2 = p[P_C2]
    c1i = p[P_C1I]
    R = p[P_R]
    u0r = p[P_U0R]
    rr = p[P_RR]
    ua = p[P_UA]
    ra = p[P_RA]
    drc = p[P_DRC]
    fc = p[P_FC]
    cut = p[P_CUT]
    dtm = dt / m
    h = 0.5 * dt
    sx = 1
    sy = nx
    sz = nx * ny
    strides = (sx, sy, sz)
    # the lattice kernels' coefficients in the state's precision: float64 ones would promote every
    # float32 load of the stencil to double
    coef = (_like(k1, U), _like(k2, U), _like(kf, U), _like(dtm, U), _like(c1i, U), _like(h, U))
    if block:
        kmin = 1
        nzm = nz - 2
        ksurf = nz - 2
    else:
        kmin = 0
        nzm = 1
        ksurf = 0
    nrows = nzm * (ny - 2)
    # parallel tasks: block planes in groups of rows (one loop each), layer rows one by one
    rows_per_task = 32 if block else 1
    nblk = (ny - 2 + rows_per_task - 1) // rows_per_task
    ntask = nzm * nblk
    ntot = nz * ny * nx
    nth = therm.size
    glue_p = (R, drc, fc, fa)
    # rest z = k - ksurf, so the surface plane's is 0
    surf = (nx, ny, ksurf, np.int64(0), bi0, bi1, bj0, bj1)
    springs = (k1, k2, kf)
    box = (ball_on, ksurf, bi0, bi1, bj0, bj1)
    # the central block's tasks: row bands of rows_c rows, each with its two tension tiles
    ntask_c = tension.shape[0]
    rows_c = tension.shape[3] // nx - 2
    no_tiles = (tension[0, 0], tension[0, 0], np.int64(0))
    # the two-step sweep's bands of rows, each with its window (ring) of the middle step
    nbands = ring.shape[0]
    band_rows = ring.shape[2] // (PAIR_SLOTS * nx) - 2
    pairs = block and not central and not ball_on and ring.shape[2] > 1 and ip[I_PAIRS] != 0
    dims = (nx, ny, nz, PAIR_SLOTS)
    sides = (periodic, mirror_x, mirror_y)
    single = 0  # steps to take one at a time (the redo of a pair that failed)
    s = 0
    while s < nsteps:
        step = step0 + s
        nxt = 1 - cur
        # the same buffers flat, the three components one after another (_row_w_block_at)
        flat = (U[cur].reshape(3 * ntot), V[cur].reshape(3 * ntot), U[nxt].reshape(3 * ntot), V[nxt].reshape(3 * ntot))
        if pairs and single == 0 and s + 2 <= nsteps:
            # the ball is driven alone (no substrate force): its two steps first
            b1 = _ball_update(ball[0], ball[1], ball[2], ball[3], ball[4], ball[5], 0.0, 0.0, 0.0, step - pstep0, p)
            b2 = _ball_update(b1[0], b1[1], b1[2], b1[3], b1[4], b1[5], 0.0, 0.0, 0.0, step + 1 - pstep0, p)
            noise = (step, ntot, seed, c1, c2, c1i, h)
            for r in nb.prange(nbands):
                mxcsr = _flush_subnormals()
                j0 = 1 + r * band_rows
                j1 = min(j0 + band_rows, ny - 1)
                bad[r] = _pair_band(
                    (U[cur], V[cur], U[nxt], V[nxt]), ring[r], diag, therm, j0, j1, dims, sides, coef, noise
                )
                _restore_mxcsr(mxcsr)
            ok = math.isfinite(b1[0] + b1[1] + b1[2]) and math.isfinite(b2[0] + b2[1] + b2[2])
            for r in range(nbands):
                ok = ok and bad[r] < 0
            if ok:
                for q in range(6):
                    ball[q] = b2[q]
                fball[0] = 0.0
                fball[1] = 0.0
                fball[2] = 0.0
                if periodic:
                    _periodic_halo(U[nxt, 0], U[nxt, 1], U[nxt, 2], nx, ny, nz)
                if mirror_x or mirror_y:
                    _mirror_halo(U[nxt, 0], U[nxt, 1], U[nxt, 2], nx, ny, nz, mirror_x, mirror_y)
                cur = nxt
                s += 2
                continue
            single = 2
            for r in range(nbands):
                bad[r] = -1
        ux = U[cur, 0]
        uy = U[cur, 1]
        uz = U[cur, 2]
        vx = V[cur, 0]
        vy = V[cur, 1]
        vz = V[cur, 2]
        tx = U[nxt, 0]
        ty = U[nxt, 1]
        tz = U[nxt, 2]
        wx = V[nxt, 0]
        wy = V[nxt, 1]
        wz = V[nxt, 2]
        fields = (ux, uy, uz, vx, vy, vz, tx, ty, tz, wx, wy, wz)
        xb = ball[0]
        yb = ball[1]
        zb = ball[2]
        sphere = (xb, yb, zb, R, u0r, rr, ua, ra, cut)
        if central and block:
            # cache-blocked: each task takes its rows up through the planes and computes the
            # tensions of a plane's rows (and of the row on either side, where backward springs
            # start) into a tile just before their forces need them; the tile of the plane below
            # is the previous plane's. Two threads that both compute a border row write it in
            # their own tiles.
            for r in nb.prange(ntask_c):
                mxcsr = _flush_subnormals()
                j0 = r * rows_c + 1
                j1 = min(j0 + rows_c, ny - 1)
                ta = tension[r, 0]
                tb = tension[r, 1]
                t0 = (j0 - 1) * nx  # plane 0, the fixed bottom: its springs into plane 1
                _spring_row(flat[0], ntot, w, ta, t0, (j1 + 1) * nx, t0, sx, sy, sz, k1, k2)
                badi = -1
                for k in range(kmin, ksurf + 1):
                    odd = (k - kmin) % 2 == 1
                    sc = ta if odd else tb
                    sp = tb if odd else ta
                    t0 = (k * ny + j0 - 1) * nx
                    # rows j0-1 .. j1; the top plane's row j1 has no plane above that needs it
                    last = j1 + 1 if k < ksurf else j1
                    _spring_row(flat[0], ntot, w, sc, t0, (k * ny + last) * nx, t0, sx, sy, sz, k1, k2)
                    b = _plane_rows(
                        fields,
                        w,
                        diag,
                        (sc, sp, t0),
                        glue,
                        fbrow,
                        k,
                        j0,
                        j1,
                        strides,
                        coef,
                        flat,
                        sphere,
                        box,
                        central,
                        block,
                    )
                    if badi < 0:
                        badi = b
                bad[r] = badi
                _restore_mxcsr(mxcsr)
        else:
            for r in nb.prange(ntask):
                # every task with subnormals flushed (the same on every thread: deterministic)
                mxcsr = _flush_subnormals()
                k = r // nblk + kmin
                j0 = (r % nblk) * rows_per_task + 1
                j1 = min(j0 + rows_per_task, ny - 1)
                bad[r] = _plane_rows(
                    fields, w, diag, no_tiles, glue, fbrow, k, j0, j1, strides, coef, flat, sphere, box, central, block
                )
                _restore_mxcsr(mxcsr)
        # Langevin sources (O step of the thermostatted nodes): replace c1i a by c1 a + c2 xi
        if nth > 0:
            _langevin(therm, tx, ty, tz, wx, wy, wz, step, ntot, seed, c1, c2, c1i, h)
        for r in range(nrows):
            if bad[r] >= 0:
                return s, bad[r], cur
        # the ball: substrate force + Prandtl-Tomlinson drive, damping relative to the drive
        gx = 0.0
        gy = 0.0
        gz = 0.0
        if ball_on:
            for j in range(bj0, bj1):
                gx += fbrow[j, 0]
                gy += fbrow[j, 1]
                gz += fbrow[j, 2]
        # a mirror plane adds the image half: the force across it cancels, the others double
        if mirror_x:
            gx = 0.0
            gy *= 2.0
            gz *= 2.0
        if mirror_y:
            gy = 0.0
            gx *= 2.0
            gz *= 2.0
        fball[0] = gx
        fball[1] = gy
        fball[2] = gz
        xb, yb, zb, bx, by, bz = _ball_update(xb, yb, zb, ball[3], ball[4], ball[5], gx, gy, gz, step - pstep0, p)
        if not (math.isfinite(xb) and math.isfinite(yb) and math.isfinite(zb)):
            return s, -2, cur
        ball[0] = xb
        ball[1] = yb
        ball[2] = zb
        ball[3] = bx
        ball[4] = by
        ball[5] = bz
        # gluing, eqs. (8)-(9), over the nodes under the ball. First the glued nodes move with the
        # ball and the halo is filled; then (every glue_every steps) every release and attachment is
        # decided from those same positions, so the outcome does not depend on the loop order (a
        # mirror-symmetric contact stays symmetric). A node is released above f_crit but glues only
        # at or below fa: with fa = f_crit a released node glues again at the next check, still
        # loaded near f_crit, and the friction becomes a per-check flicker set by the check interval
        gluing = ball_on and fc > 0.0
        if gluing:
            _move_glued(tx, ty, tz, wx, wy, wz, glue, gs, surf, ball)
        if periodic:
            _periodic_halo(tx, ty, tz, nx, ny, nz)
        if mirror_x or mirror_y:
            _mirror_halo(tx, ty, tz, nx, ny, nz, mirror_x, mirror_y)
        if gluing and step % glue_every == 0:
            _update_glue(tx, ty, tz, w, glue, gs, surf, ball, glue_p, strides, springs, by_force, central, block)
        cur = nxt
        s += 1
        single = max(single - 1, 0)
    return nsteps, -1, cur


@nb.njit(inline="always", cache=True)
def _ball_update(xb, yb, zb, vx, vy, vz, gx, gy, gz, nstep, p):
    """One step of the ball (position xb.., velocity vx..) under the substrate force g and eq. (5)'s
    Prandtl-Tomlinson drive, ``nstep`` steps into the phase; damping relative to the drive.
    Returns the new (x, y, z, vx, vy, vz)."""
    dt = p[P_DT]
    h = 0.5 * dt
    mb = p[P_MB]
    kd = p[P_KD]
    c1b = p[P_C1B]
    tstep = nstep * dt
    xd = p[P_XD0] + p[P_VXD] * tstep
    yd = p[P_YD0]
    zd = p[P_ZD0] + p[P_VZD] * tstep
    vdx = p[P_VXD]
    vdz = p[P_VZD]
    ax = vx + dt / mb * (gx + kd * (xd - xb))
    ay = vy + dt / mb * (gy + kd * (yd - yb))
    az = vz + dt / mb * (gz + kd * (zd - zb))
    bx = vdx + c1b * (ax - vdx)
    by = c1b * ay
    bz = vdz + c1b * (az - vdz)
    return xb + h * (ax + bx), yb + h * (ay + by), zb + h * (az + bz), bx, by, bz


@nb.njit(cache=True)
def _periodic_halo(tx, ty, tz, nx, ny, nz):
    """Copy the opposite edges into the side halo (x first, then y rows including corners)."""
    for k in range(nz):
        for j in range(ny):
            b = (k * ny + j) * nx
            tx[b] = tx[b + nx - 2]
            ty[b] = ty[b + nx - 2]
            tz[b] = tz[b + nx - 2]
            tx[b + nx - 1] = tx[b + 1]
            ty[b + nx - 1] = ty[b + 1]
            tz[b + nx - 1] = tz[b + 1]
        for i in range(nx):
            lo = (k * ny) * nx + i
            hi = (k * ny + ny - 1) * nx + i
            tx[lo] = tx[lo + (ny - 2) * nx]
            ty[lo] = ty[lo + (ny - 2) * nx]
            tz[lo] = tz[lo + (ny - 2) * nx]
            tx[hi] = tx[lo + nx]
            ty[hi] = ty[lo + nx]
            tz[hi] = tz[lo + nx]


@nb.njit(cache=True)
def _mirror_halo(tx, ty, tz, nx, ny, nz, mirror_x, mirror_y):
    """Fill the low-x / low-y halo with the mirror image of the first column / row.

    The plane x = -1/2 (y = -1/2) lies midway between the halo and the first mobile column (row),
    so the image of node i = 1 is the halo node i = 0 with u_x negated (u_y for y). x first, then
    whole rows, so the corner halo is the image in both planes.
    """
    if mirror_x:
        for k in range(nz):
            for j in range(ny):
                b = (k * ny + j) * nx
                tx[b] = -tx[b + 1]
                ty[b] = ty[b + 1]
                tz[b] = tz[b + 1]
    if mirror_y:
        for k in range(nz):
            lo = (k * ny) * nx
            for i in range(nx):
                tx[lo + i] = tx[lo + nx + i]
                ty[lo + i] = -ty[lo + nx + i]
                tz[lo + i] = tz[lo + nx + i]


@nb.njit(parallel=True, cache=True)
def forces(ux, uy, uz, w, nx, ny, nz, k1, k2, kf, central, block, out):
    """Spring and foundation forces on every mobile node (no ball), into ``out`` (3, N)."""
    sx = 1
    sy = nx
    sz = nx * ny
    kmin = 1 if block else 0
    nzm = nz - 2 if block else 1
    nrows = nzm * (ny - 2)
    for r in nb.prange(nrows):
        k = r // (ny - 2) + kmin
        j = r % (ny - 2) + 1
        base = (k * ny + j) * nx
        for i in range(1, nx - 1):
            n = base + i
            fx, fy, fz = node_force(ux, uy, uz, w, n, sx, sy, sz, k1, k2, kf, central, block)
            out[0, n] = fx
            out[1, n] = fy
            out[2, n] = fz


@nb.njit(cache=True)
def potential_energy(ux, uy, uz, kind, nx, ny, nz, k1, k2, kf, central, block):
    """Elastic energy of the springs and foundation (each spring once), lattice units.

    Springs between mobile nodes are counted half from each end; springs to fixed nodes fully.
    """
    kmin = 1 if block else 0
    nzm = nz - 2 if block else 1
    if block:
        offs = (
            (1, 0, 0, 1.0),
            (-1, 0, 0, 1.0),
            (0, 1, 0, 1.0),
            (0, -1, 0, 1.0),
            (0, 0, 1, 1.0),
            (0, 0, -1, 1.0),
            (1, 1, 0, 0.0),
            (-1, -1, 0, 0.0),
            (1, -1, 0, 0.0),
            (-1, 1, 0, 0.0),
            (1, 0, 1, 0.0),
            (-1, 0, -1, 0.0),
            (1, 0, -1, 0.0),
            (-1, 0, 1, 0.0),
            (0, 1, 1, 0.0),
            (0, -1, -1, 0.0),
            (0, 1, -1, 0.0),
            (0, -1, 1, 0.0),
        )
    else:
        offs = (
            (1, 0, 0, 1.0),
            (-1, 0, 0, 1.0),
            (0, 1, 0, 1.0),
            (0, -1, 0, 1.0),
            (1, 1, 0, 0.0),
            (-1, -1, 0, 0.0),
            (1, -1, 0, 0.0),
            (-1, 1, 0, 0.0),
            (0, 0, 0, 0.0),
            (0, 0, 0, 0.0),
            (0, 0, 0, 0.0),
            (0, 0, 0, 0.0),
            (0, 0, 0, 0.0),
            (0, 0, 0, 0.0),
            (0, 0, 0, 0.0),
            (0, 0, 0, 0.0),
            (0, 0, 0, 0.0),
            (0, 0, 0, 0.0),
        )
    nb_count = 18 if block else 8
    e = 0.0
    for k in range(kmin, kmin + nzm):
        for j in range(1, ny - 1):
            for i in range(1, nx - 1):
                n = (k * ny + j) * nx + i
                if kf != 0.0:
                    e += 0.5 * kf * (ux[n] ** 2 + uy[n] ** 2 + uz[n] ** 2)
                for b in range(nb_count):
                    di, dj, dk, nn = offs[b]
                    m = n + di + dj * nx + dk * nx * ny
                    if kind[m] == 0:
                        continue
                    weight = 1.0 if kind[m] == 1 else 0.5
                    kk = k1 if nn == 1.0 else k2
                    ddx = ux[m] - ux[n]
                    ddy = uy[m] - uy[n]
                    ddz = uz[m] - uz[n]
                    if central:
                        l0 = math.sqrt(di * di + dj * dj + dk * dk)
                        rr_ = math.sqrt((di + ddx) ** 2 + (dj + ddy) ** 2 + (dk + ddz) ** 2)
                        e += weight * 0.5 * kk * (rr_ - l0) ** 2
                    else:
                        e += weight * 0.5 * kk * (ddx * ddx + ddy * ddy + ddz * ddz)
    return e


@nb.njit(parallel=True, cache=True)
def surface_max_uz(uz, nx, ny, ksurf):
    """Largest upward displacement of the surface plane (for the ball's interaction box)."""
    best = np.zeros(ny)
    for j in nb.prange(1, ny - 1):
        b = (ksurf * ny + j) * nx
        mx = -1e300
        for i in range(1, nx - 1):
            if uz[b + i] > mx:
                mx = uz[b + i]
        best[j] = mx
    return best[1 : ny - 1].max()


@nb.njit(cache=True)
def ball_contact(ux, uy, uz, glue, nx, ny, ksurf, xb, yb, zb, R, u0r, rr, ua, ra, cut, dcontact, i0, i1, j0, j1, fmap):
    """Contact observables over the box: (contact count, glued count); per-node ball forces.

    fmap (3, NY*NX) receives the force of each surface node on the ball (for glued nodes, not
    known here: left 0; the caller adds their spring reactions). A node is in contact when its
    distance to the sphere is below ``dcontact`` or it is glued.
    """
    nc = 0
    ng = 0
    for j in range(j0, j1):
        for i in range(i0, i1):
            ns = j * nx + i
            n = (ksurf * ny + j) * nx + i
            rx = (i - 1) + ux[n] - xb
            ry = (j - 1) + uy[n] - yb
            rz = uz[n] - zb
            if glue[ns] != 0:
                ng += 1
                nc += 1
                continue
            gx, gy, gz = ball_node_force(rx, ry, rz, R, u0r, rr, ua, ra, cut)
            fmap[0, ns] = -gx
            fmap[1, ns] = -gy
            fmap[2, ns] = -gz
            if math.sqrt(rx * rx + ry * ry + rz * rz) - R < dcontact:
                nc += 1
    return nc, ng
