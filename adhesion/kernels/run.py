"""The compiled time loop: :func:`run_chunk` advances the lattice and the ball a chunk of steps.

A step has four phases, each a function of its own: the step of the nodes (:func:`_node_sweep`,
or two steps at a time, :func:`_pair_sweep`, for the componentwise block without the ball), the
ball's force (:func:`_ball_force`), the ball's update (:func:`_ball_step`) and gluing with the
side halo (:func:`_glue_and_halo`). The parallel loops are in the sweeps (``parallel=True``
there); run_chunk itself is the serial loop over the steps.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from adhesion.kernels.ball import NOTHING_CARRIED, _ball_update, _carried, _move_glued, _update_glue
from adhesion.kernels.cpu import INNER, _flush_subnormals, _restore_mxcsr
from adhesion.kernels.halo import _mirror_halo, _periodic_halo
from adhesion.kernels.integrator import _langevin
from adhesion.kernels.pairs import _pair_band
from adhesion.kernels.params import (
    I_BALL,
    I_BI0,
    I_BI1,
    I_BJ0,
    I_BJ1,
    I_BLOCK,
    I_CENTRAL,
    I_GLUE_EVERY,
    I_MIRROR,
    I_NSTEPS,
    I_NX,
    I_NY,
    I_NZ,
    I_PAIRS,
    I_PERIODIC,
    I_PSTEP0,
    I_RELEASE,
    I_SEED,
    I_SHAPE,
    I_STEP0,
    P_C1,
    P_C1I,
    P_C2,
    P_CUT,
    P_DRC,
    P_DT,
    P_FA,
    P_FC,
    P_K1,
    P_K2,
    P_KF,
    P_MASS,
    P_R,
    P_RA,
    P_RR,
    P_U0R,
    P_UA,
    PAIR_SLOTS,
    Box,
    Coefficients,
    GlueRule,
    Noise,
    Sphere,
    Surface,
    _like,
)
from adhesion.kernels.springs import _spring_row
from adhesion.kernels.sweeps import _plane_rows


@nb.njit(**INNER, parallel=True)
def _pair_sweep(U, V, cur, ring, diag, therm, bad, dims, sides, coef, noise):
    """Two steps of the componentwise block without the ball, in bands of rows, in parallel
    (:func:`_pair_band`): U[cur], V[cur] to U[1 - cur], V[1 - cur]; bad[r] gets band r's first
    non-finite value or -1. dims = (nx, ny, nz, PAIR_SLOTS)."""
    ny = dims[1]
    nxt = 1 - cur
    nbands = ring.shape[0]
    band_rows = ring.shape[2] // (PAIR_SLOTS * dims[0]) - 2
    for r in nb.prange(nbands):
        mxcsr = _flush_subnormals()
        j0 = 1 + r * band_rows
        j1 = min(j0 + band_rows, ny - 1)
        bad[r] = _pair_band((U[cur], V[cur], U[nxt], V[nxt]), ring[r], diag, therm, j0, j1, dims, sides, coef, noise)
        _restore_mxcsr(mxcsr)


@nb.njit(inline="always", cache=True)
def _node_sweep(
    fields, flat, w, diag, tension, glue, fbrow, bad, layout, strides, coef, sphere, box, central, block, cylinder
):
    """The step of the nodes: force and BAOAB update (damping only) of every mobile node, in
    parallel tasks; the surface nodes under the ball also get its force, and fbrow[j] their force
    on it (:func:`_plane_rows`). bad[r] gets task r's first non-finite node or -1.

    layout = (kmin, ksurf, nzm, ny): the first mobile plane, the surface plane, the mobile planes
    and the padded rows. The central block runs in bands of rows (:func:`_central_block_sweep`);
    the other lattices in tasks of 32 rows of a plane (a block) or of one row (a layer)
    (:func:`_row_sweep`). central, block and cylinder (the indenter shape) are the caller's
    constants: only the sweep of the lattice and the shape is typed and compiled.
    """
    if cylinder:
        if central:
            if block:
                _central_block_sweep_cylinder(
                    fields, flat, w, diag, tension, glue, fbrow, bad, layout, strides, coef, sphere, box
                )
            else:
                _central_layer_sweep_cylinder(
                    fields, flat, w, diag, tension, glue, fbrow, bad, layout, strides, coef, sphere, box
                )
        elif block:
            _componentwise_block_sweep_cylinder(
                fields, flat, w, diag, tension, glue, fbrow, bad, layout, strides, coef, sphere, box
            )
        else:
            _componentwise_layer_sweep_cylinder(
                fields, flat, w, diag, tension, glue, fbrow, bad, layout, strides, coef, sphere, box
            )
    elif central:
        if block:
            _central_block_sweep(fields, flat, w, diag, tension, glue, fbrow, bad, layout, strides, coef, sphere, box)
        else:
            _central_layer_sweep(fields, flat, w, diag, tension, glue, fbrow, bad, layout, strides, coef, sphere, box)
    elif block:
        _componentwise_block_sweep(fields, flat, w, diag, tension, glue, fbrow, bad, layout, strides, coef, sphere, box)
    else:
        _componentwise_layer_sweep(fields, flat, w, diag, tension, glue, fbrow, bad, layout, strides, coef, sphere, box)


def _central_block_sweep_kernel(cylinder: bool):
    """The compiled :func:`_node_sweep` of the central block for one indenter shape (a constant
    of the closure, see :func:`_time_loop`)."""

    @nb.njit(**INNER, parallel=True)
    def central_block_sweep(fields, flat, w, diag, tension, glue, fbrow, bad, layout, strides, coef, sphere, box):
        """:func:`_node_sweep` of the central block, in bands of rows (one task each, its tension
        tiles tension[r])."""
        kmin, ksurf, nzm, ny = layout
        nx = strides[1]
        sx, sy, sz = strides
        k1, k2 = coef.k1, coef.k2
        ntot = flat[0].size // 3
        # cache-blocked: each task takes its rows up through the planes and computes the
        # tensions of a plane's rows (and of the row on either side, where backward springs
        # start) into a tile just before their forces need them; the tile of the plane below
        # is the previous plane's. Two threads that both compute a border row write it in
        # their own tiles.
        ntask_c = tension.shape[0]
        rows_c = tension.shape[3] // nx - 2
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
                    True,
                    True,
                    cylinder,
                )
                if badi < 0:
                    badi = b
            bad[r] = badi
            _restore_mxcsr(mxcsr)

    return central_block_sweep


_central_block_sweep = _central_block_sweep_kernel(False)
_central_block_sweep_cylinder = _central_block_sweep_kernel(True)


def _row_sweep(central: bool, block: bool, cylinder: bool = False):
    """The compiled :func:`_node_sweep` of a layer or of the componentwise block: parallel tasks
    of 32 rows of a plane (block) or of one row (layer); central, block and the indenter shape
    (cylinder) are constants of the closure (see :func:`_time_loop`)."""

    @nb.njit(**INNER, parallel=True)
    def row_sweep(fields, flat, w, diag, tension, glue, fbrow, bad, layout, strides, coef, sphere, box):
        kmin, ksurf, nzm, ny = layout
        # parallel tasks: block planes in groups of rows (one loop each), layer rows one by one
        rows_per_task = 32 if block else 1
        nblk = (ny - 2 + rows_per_task - 1) // rows_per_task
        ntask = nzm * nblk
        no_tiles = (tension[0, 0], tension[0, 0], np.int64(0))
        for r in nb.prange(ntask):
            # every task with subnormals flushed (the same on every thread: deterministic)
            mxcsr = _flush_subnormals()
            k = r // nblk + kmin
            j0 = (r % nblk) * rows_per_task + 1
            j1 = min(j0 + rows_per_task, ny - 1)
            bad[r] = _plane_rows(
                fields,
                w,
                diag,
                no_tiles,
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
                cylinder,
            )
            _restore_mxcsr(mxcsr)

    return row_sweep


_componentwise_layer_sweep = _row_sweep(False, False)
_componentwise_block_sweep = _row_sweep(False, True)
_central_layer_sweep = _row_sweep(True, False)
_componentwise_layer_sweep_cylinder = _row_sweep(False, False, True)
_componentwise_block_sweep_cylinder = _row_sweep(False, True, True)
_central_layer_sweep_cylinder = _row_sweep(True, False, True)


@nb.njit(inline="always", cache=True)
def _ball_force(fbrow, bj0, bj1, ball_on, mirror_x, mirror_y):
    """The substrate's force on the ball: the sum of the rows' forces fbrow[bj0:bj1] (0 without
    contact). A mirror plane adds the image half: the force across it cancels, the others double."""
    gx = 0.0
    gy = 0.0
    gz = 0.0
    if ball_on:
        for j in range(bj0, bj1):
            gx += fbrow[j, 0]
            gy += fbrow[j, 1]
            gz += fbrow[j, 2]
    if mirror_x:
        gx = 0.0
        gy *= 2.0
        gz *= 2.0
    if mirror_y:
        gy = 0.0
        gx *= 2.0
        gz *= 2.0
    return gx, gy, gz


@nb.njit(inline="always", cache=True)
def _ball_step(ball, gx, gy, gz, nstep, p, carried, fball, impulse):
    """The ball's update: one step under the substrate force g and the drive, carrying the glued
    nodes (:func:`_ball_update`, ``carried`` from :func:`_carried`), written into ball (x, y, z, vx,
    vy, vz) if its new position is finite; returns whether it was. fball gets the force on the
    ball (the rows' plus the carried nodes' damping, noise and inertia); impulse[0] and impulse[1]
    accumulate the drive's and the carried nodes' external impulses (the diagnostic of
    :func:`run_chunk`)."""
    new, f, jd, jc = _ball_update(ball[0], ball[1], ball[2], ball[3], ball[4], ball[5], gx, gy, gz, nstep, p, carried)
    if not (math.isfinite(new[0]) and math.isfinite(new[1]) and math.isfinite(new[2])):
        return False
    for q in range(6):
        ball[q] = new[q]
    for c in range(3):
        fball[c] = f[c]
        impulse[0, c] += jd[c]
        impulse[1, c] += jc[c]
    return True


@nb.njit(inline="always", cache=True)
def _glue_and_halo(
    new, w, glue, gs, surf, nz, ball, glue_p, strides, springs, gluing, check, sides, by_force, central, block, cylinder
):
    """Gluing, eqs. (8)-(9), over the nodes under the ball, and the side halo of the new state.

    new = (tx, ty, tz, wx, wy, wz): the new state; nz: the padded grid's planes. First the glued
    nodes move with the (updated) ball (:func:`_move_glued`) and the halo is filled; then, where
    ``check`` (every glue_every steps), every release and attachment is decided from those same
    positions (:func:`_update_glue`), so the outcome does not depend on the loop order (a
    mirror-symmetric contact stays symmetric). A node is released above f_crit but glues only at
    or below fa: with fa = f_crit a released node glues again at the next check, still loaded
    near f_crit, and the friction becomes a per-check flicker set by the check interval.
    sides = (periodic, mirror_x, mirror_y); by_force: the release rule (I_RELEASE); central, block,
    cylinder: the spring model, geometry and indenter shape, the caller's constants (see
    :func:`_time_loop`).
    """
    tx, ty, tz, wx, wy, wz = new
    nx, ny = surf.nx, surf.ny
    periodic, mirror_x, mirror_y = sides
    if gluing:
        _move_glued(tx, ty, tz, wx, wy, wz, glue, gs, surf, ball)
    if periodic:
        _periodic_halo(tx, ty, tz, nx, ny, nz)
    if mirror_x or mirror_y:
        _mirror_halo(tx, ty, tz, nx, ny, nz, mirror_x, mirror_y)
    if gluing and check:
        _update_glue(tx, ty, tz, w, glue, gs, surf, ball, glue_p, strides, springs, by_force, central, block, cylinder)


def _time_loop(central: bool, block: bool, pairs: bool = False, cylinder: bool = False):
    """The compiled time loop of :func:`run_chunk` for one spring model and geometry, and for the
    componentwise block with or without the two-step sweep (``pairs``, from ``ip[I_PAIRS]``: only
    a block well over the last-level cache has it, and the sweep compiled for twice as long as the
    rest of the block's kernels together), and for the indenter shape (``cylinder``, from
    ``ip[I_SHAPE]``: a rigid cylinder along y instead of the sphere).

    central, block, pairs and cylinder are constants of the closure: numba prunes the branches of the other
    lattices before it types them (a branch on a constant; one on an argument, even a literal one,
    is typed whole), so their sweeps, row kernels and stencils are neither typed nor compiled. The
    kernels it calls get the constants on through functions inlined in turn (:func:`_node_sweep`,
    :func:`_glue_and_halo`), which pick the variant compiled for the lattice. numba caches each
    closure under its constants.
    """

    # nogil: the time loop touches no Python object, so a caller's other threads go on beside it
    @nb.njit(cache=True, nogil=True)
    def run_chunk_of(U, V, cur, w, diag, tension, ring, therm, glue, gs, fbrow, bad, p, ip, ball, fball, impulse):
        nx = ip[I_NX]
        ny = ip[I_NY]
        nz = ip[I_NZ]
        nsteps = ip[I_NSTEPS]
        step0 = ip[I_STEP0]
        pstep0 = ip[I_PSTEP0]
        seed = ip[I_SEED]
        periodic = ip[I_PERIODIC] != 0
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
        coef = Coefficients(_like(k1, U), _like(k2, U), _like(kf, U), _like(dtm, U), _like(c1i, U), _like(h, U))
        if block:
            kmin = 1
            nzm = nz - 2
            ksurf = nz - 2
        else:
            kmin = 0
            nzm = 1
            ksurf = 0
        nrows = nzm * (ny - 2)
        layout = (kmin, ksurf, nzm, ny)
        ntot = nz * ny * nx
        nth = therm.size
        glue_p = GlueRule(R, drc, fc, fa)
        # rest z = k - ksurf, so the surface plane's is 0
        surf = Surface(nx, ny, ksurf, np.int64(0), bi0, bi1, bj0, bj1)
        springs = (k1, k2, kf)
        box = Box(ball_on, ksurf, bi0, bi1, bj0, bj1)
        # the two-step sweep's bands of rows, each with its window (ring) of the middle step
        nbands = ring.shape[0]
        two_steps = False
        if block and not central and pairs:
            two_steps = not ball_on and ring.shape[2] > 1
        dims = (nx, ny, nz, PAIR_SLOTS)
        sides = (periodic, mirror_x, mirror_y)
        gluing = ball_on and fc > 0.0
        single = 0  # steps to take one at a time (the redo of a pair that failed)
        s = 0
        while s < nsteps:
            step = step0 + s
            nxt = 1 - cur
            # block and central are constants: the other lattices compile without this branch
            if block and not central and pairs and two_steps and single == 0 and s + 2 <= nsteps:
                # the ball is driven alone (no substrate force): its two steps first
                b1, _, jd1, _ = _ball_update(
                    ball[0],
                    ball[1],
                    ball[2],
                    ball[3],
                    ball[4],
                    ball[5],
                    0.0,
                    0.0,
                    0.0,
                    step - pstep0,
                    p,
                    NOTHING_CARRIED,
                )
                b2, _, jd2, _ = _ball_update(
                    b1[0], b1[1], b1[2], b1[3], b1[4], b1[5], 0.0, 0.0, 0.0, step + 1 - pstep0, p, NOTHING_CARRIED
                )
                noise = Noise(step, ntot, seed, c1, c2, c1i, h)
                _pair_sweep(U, V, cur, ring, diag, therm, bad, dims, sides, coef, noise)
                ok = math.isfinite(b1[0] + b1[1] + b1[2]) and math.isfinite(b2[0] + b2[1] + b2[2])
                for r in range(nbands):
                    ok = ok and bad[r] < 0
                if ok:
                    for q in range(6):
                        ball[q] = b2[q]
                    for c in range(3):
                        fball[c] = 0.0
                        impulse[0, c] += jd1[c] + jd2[c]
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
            # the same buffers flat, the three components one after another (_row_w_block_at)
            flat = (
                U[cur].reshape(3 * ntot),
                V[cur].reshape(3 * ntot),
                U[nxt].reshape(3 * ntot),
                V[nxt].reshape(3 * ntot),
            )
            fields = (
                U[cur, 0],
                U[cur, 1],
                U[cur, 2],
                V[cur, 0],
                V[cur, 1],
                V[cur, 2],
                U[nxt, 0],
                U[nxt, 1],
                U[nxt, 2],
                V[nxt, 0],
                V[nxt, 1],
                V[nxt, 2],
            )
            new = fields[6:]
            sphere = Sphere(ball[0], ball[1], ball[2], R, u0r, rr, ua, ra, cut)
            _node_sweep(
                fields,
                flat,
                w,
                diag,
                tension,
                glue,
                fbrow,
                bad,
                layout,
                strides,
                coef,
                sphere,
                box,
                central,
                block,
                cylinder,
            )
            # Langevin sources (O step of the thermostatted nodes): replace c1i a by c1 a + c2 xi
            if nth > 0:
                _langevin(therm, new[0], new[1], new[2], new[3], new[4], new[5], step, ntot, seed, c1, c2, c1i, h)
            for r in range(nrows):
                if bad[r] >= 0:
                    return s, bad[r], cur
            # the ball: substrate force + Prandtl-Tomlinson drive, damping relative to the drive
            gx, gy, gz = _ball_force(fbrow, bj0, bj1, ball_on, mirror_x, mirror_y)
            # the glued nodes it carries: their mass, momentum, damping and noise
            carried = NOTHING_CARRIED
            if gluing:
                carried = _carried(
                    fields[3],
                    fields[4],
                    fields[5],
                    glue,
                    surf,
                    therm,
                    Noise(step, ntot, seed, c1, c2, c1i, h),
                    m,
                    mirror_x,
                    mirror_y,
                )
            if not _ball_step(ball, gx, gy, gz, step - pstep0, p, carried, fball, impulse):
                return s, -2, cur
            _glue_and_halo(
                new,
                w,
                glue,
                gs,
                surf,
                nz,
                ball,
                glue_p,
                strides,
                springs,
                gluing,
                step % glue_every == 0,
                sides,
                by_force,
                central,
                block,
                cylinder,
            )
            cur = nxt
            s += 1
            single = max(single - 1, 0)
        return nsteps, -1, cur

    return run_chunk_of


#: the compiled time loops by (central, block, pairs, cylinder), each compiled at its first call
_ENTRIES = {
    **{
        (central, block, False, cyl): _time_loop(central, block, False, cyl)
        for central in (False, True)
        for block in (False, True)
        for cyl in (False, True)
    },
    **{(False, True, True, cyl): _time_loop(False, True, True, cyl) for cyl in (False, True)},
}


def run_chunk(U, V, cur, w, diag, tension, ring, therm, glue, gs, fbrow, bad, p, ip, ball, fball, impulse):
    """Advance the lattice and the ball ``ip[I_NSTEPS]`` steps; the time loop is compiled.

    The entry compiled for the lattice's spring model and geometry (``ip[I_CENTRAL]``,
    ``ip[I_BLOCK]``) and the indenter shape (``ip[I_SHAPE]``: 1 the cylinder along y; see
    :func:`_time_loop`) runs the steps, so a first run compiles only its own lattice's kernels.

    U, V: (2, 3, N) ping-pong buffers, ``cur`` the present one; w: (N,) see the module doc; diag
    (N,): the componentwise block's diagonal stiffness (:func:`adhesion.lattice.diagonal_stiffness`);
    tension (bands, 2, 9, (CENTRAL_BAND_ROWS + 2) nx): scratch tiles of the central block's spring
    tensions (:func:`_spring_row`), two for each band of rows; (1, 2, 9, 1) otherwise;
    therm: flat indices of the thermostatted nodes (their O step gets the Langevin source after
    the sweep; a glued one is then overwritten by the ball's motion); ring (bands, 6, slots *
    (band rows + 2) * nx): the componentwise block's windows of the middle step of a two-step
    sweep (:func:`_pair_band`), (1, 6, 1) where there is none; glue (int8, NY*NX) glued
    flags of the surface nodes and gs (3, NY*NX) their offsets from the ball centre; fbrow (NY, 3)
    and bad (rows,) scratch; p, ip the parameters (:class:`~adhesion.kernels.params.FloatParams`,
    :class:`~adhesion.kernels.params.IntParams`, indexed by P_*, I_*); ball (6,) position and velocity
    of the ball (updated); fball (3,) last substrate force on the ball (with the glued nodes'
    damping, noise and inertia: the ball carries them, :func:`adhesion.kernels.ball._carried`);
    impulse (2, 3) float64, accumulated: [0] the drive's impulse on the ball (spring and damping),
    [1] the damping and noise of the nodes it carries, the external impulses on ball + lattice
    besides the lattice's own (foundation, fixed nodes, the free nodes' damping and noise). Only surface nodes with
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
    central = bool(ip[I_CENTRAL] != 0)
    block = bool(ip[I_BLOCK] != 0)
    cylinder = bool(ip[I_SHAPE] != 0)
    entry = _ENTRIES[(central, block, block and not central and bool(ip[I_PAIRS] != 0), cylinder)]
    return entry(U, V, cur, w, diag, tension, ring, therm, glue, gs, fbrow, bad, p, ip, ball, fball, impulse)
