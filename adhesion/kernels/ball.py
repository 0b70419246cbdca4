"""The ball: its force on a node (eqs. 6-7), the surface rows under it, gluing (eqs. 8-9) and its
own BAOAB step under the substrate force and the Prandtl-Tomlinson drive (eq. 5)."""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from adhesion.kernels.cpu import INNER
from adhesion.kernels.integrator import baoab_step, drift, kick, ornstein_uhlenbeck_about
from adhesion.kernels.noise import gauss
from adhesion.kernels.params import P_C1B, P_DT, P_KD, P_MB, P_VXD, P_VZD, P_XD0, P_YD0, P_ZD0
from adhesion.kernels.springs import lattice_node_force, node_force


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


@nb.njit(cache=True, inline="always")
def _holding_load(fx, fy, fz, rx, ry, rz):
    """The part of the substrate's force (fx, fy, fz) on a node that the glue must carry, with
    (rx, ry, rz) the sphere's outward normal at the node: the tangential part always, the normal
    part only where it pulls the node off the ball (a push into the sphere is carried by the
    repulsion). Returns sqrt(f_t^2 + max(f_n, 0)^2) (k1 a)."""
    r = math.sqrt(rx * rx + ry * ry + rz * rz)
    fn = (fx * rx + fy * ry + fz * rz) / r
    ft2 = fx * fx + fy * fy + fz * fz - fn * fn
    pull = max(0.0, fn)
    return math.sqrt(max(ft2, 0.0) + pull * pull)


@nb.njit(cache=True)
def holding_force(ux, uy, uz, w, n, rx, ry, rz, strides, k1, k2, kf, central, block):
    """The force the ball must exert to hold node ``n`` where it is (``ball.release = 'force'``):
    :func:`_holding_load` of the substrate's force on it; (rx, ry, rz) its offset from the ball's
    centre (k1 a)."""
    fx, fy, fz = node_force(ux, uy, uz, w, n, strides[0], strides[1], strides[2], k1, k2, kf, central, block)
    return _holding_load(fx, fy, fz, rx, ry, rz)


@nb.njit(inline="always", cache=True)
def _ball_row(fields, w, glue, fbrow, base, j, z0, i0, i1, strides, coef, sphere, central, block, cylinder):
    """The rows under the ball compiled for the lattice and the indenter (:func:`_ball_row_kernel`):
    central, block and cylinder are the caller's constants, so the variants of the other lattices
    and of the other shape are neither typed nor compiled."""
    if cylinder:
        if central:
            if block:
                return _ball_row_central_block_cylinder(
                    fields, w, glue, fbrow, base, j, z0, i0, i1, strides, coef, sphere
                )
            return _ball_row_central_layer_cylinder(fields, w, glue, fbrow, base, j, z0, i0, i1, strides, coef, sphere)
        if block:
            return _ball_row_componentwise_block_cylinder(
                fields, w, glue, fbrow, base, j, z0, i0, i1, strides, coef, sphere
            )
        return _ball_row_componentwise_layer_cylinder(
            fields, w, glue, fbrow, base, j, z0, i0, i1, strides, coef, sphere
        )
    if central:
        if block:
            return _ball_row_central_block(fields, w, glue, fbrow, base, j, z0, i0, i1, strides, coef, sphere)
        return _ball_row_central_layer(fields, w, glue, fbrow, base, j, z0, i0, i1, strides, coef, sphere)
    if block:
        return _ball_row_componentwise_block(fields, w, glue, fbrow, base, j, z0, i0, i1, strides, coef, sphere)
    return _ball_row_componentwise_layer(fields, w, glue, fbrow, base, j, z0, i0, i1, strides, coef, sphere)


def _ball_row_kernel(central: bool, block: bool, cylinder: bool = False):
    """The compiled :func:`_ball_row` of one spring model and geometry and one indenter shape (the
    flags are constants of the closure: numba types and compiles only that lattice's stencil, and
    the sphere's variant has no trace of the cylinder's)."""

    @nb.njit(**INNER)
    def ball_row(fields, w, glue, fbrow, base, j, z0, i0, i1, strides, coef, sphere):
        """Step the surface nodes base+i0 .. base+i1-1 of row ``j`` under the ball; returns the first
        non-finite node or -1.

        A free node feels the springs and the ball (eqs. 6-7) and takes a BAOAB step (no noise); a
        glued one keeps its state here (it is moved with the ball after the ball's update) and its
        spring force goes to the ball. fbrow[j] gets the row's force on the ball. z0: the rest z of
        the row; sphere (:class:`~adhesion.kernels.params.Sphere`): the ball's centre at the start of the
        step and the parameters of :func:`ball_node_force` (for the cylinder, ``ball.shape =
        'cylinder'``, of the distance to its axis along y through the centre). Compiled once per
        lattice, as a function of its own (:func:`_ball_row_central_block` ...; not inlined into the
        sweeps: the unrolled stencil inlined there made the first compilation minutes long).
        """
        ux, uy, uz, vx, vy, vz, tx, ty, tz, wx, wy, wz = fields
        sx, sy, sz = strides
        k1, k2, kf, dtm, c1i, h = coef.k1, coef.k2, coef.kf, coef.dtm, coef.c1i, coef.h
        xb, yb, zb, R = sphere.x, sphere.y, sphere.z, sphere.radius
        u0r, rr, ua, ra = (
            sphere.repulsion_energy,
            sphere.repulsion_length,
            sphere.adhesion_energy,
            sphere.adhesion_range,
        )
        cut = sphere.cutoff
        nx = sy  # the surface index of node (i, j) is j * nx + i
        bad = -1
        fbx = 0.0
        fby = 0.0
        fbz = 0.0
        for i in range(i0, i1):
            n = base + i
            fx, fy, fz = lattice_node_force(ux, uy, uz, w, n, sx, sy, sz, k1, k2, kf, central, block)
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
            if cylinder:
                # the cylinder's axis is the line through the centre along y: the distance to it
                # has no y part, and its force none either
                gx, gy, gz = ball_node_force((i - 1) + ux[n] - xb, 0.0, z0 + uz[n] - zb, R, u0r, rr, ua, ra, cut)
            else:
                gx, gy, gz = ball_node_force(
                    (i - 1) + ux[n] - xb, (j - 1) + uy[n] - yb, z0 + uz[n] - zb, R, u0r, rr, ua, ra, cut
                )
            fx += gx
            fy += gy
            fz += gz
            fbx -= gx
            fby -= gy
            fbz -= gz
            nux, bx = baoab_step(ux[n], vx[n], fx, dtm, c1i, h)
            nuy, by = baoab_step(uy[n], vy[n], fy, dtm, c1i, h)
            nuz, bz = baoab_step(uz[n], vz[n], fz, dtm, c1i, h)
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

    return ball_row


_ball_row_componentwise_layer = _ball_row_kernel(False, False)
_ball_row_componentwise_block = _ball_row_kernel(False, True)
_ball_row_central_layer = _ball_row_kernel(True, False)
_ball_row_central_block = _ball_row_kernel(True, True)
_ball_row_componentwise_layer_cylinder = _ball_row_kernel(False, False, True)
_ball_row_componentwise_block_cylinder = _ball_row_kernel(False, True, True)
_ball_row_central_layer_cylinder = _ball_row_kernel(True, False, True)
_ball_row_central_block_cylinder = _ball_row_kernel(True, True, True)


@nb.njit(**INNER)
def _move_glued(tx, ty, tz, wx, wy, wz, glue, gs, surf, ball):
    """Put every glued surface node at its offset gs from the ball's (updated) centre, with the
    ball's velocity. surf (:class:`~adhesion.kernels.params.Surface`): the padded sizes, the
    surface plane and its rest z, and the nodes under the ball."""
    nx, ny, ksurf, z0 = surf.nx, surf.ny, surf.ksurf, surf.z0
    bi0, bi1, bj0, bj1 = surf.i0, surf.i1, surf.j0, surf.j1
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


@nb.njit(inline="always", cache=True)
def _update_glue(tx, ty, tz, w, glue, gs, surf, ball, glue_p, strides, springs, by_force, central, block, cylinder):
    """Gluing compiled for the lattice and the indenter (:func:`_update_glue_kernel`); central,
    block, cylinder: the caller's constants, as in :func:`_ball_row`."""
    if cylinder:
        if central:
            if block:
                return _update_glue_central_block_cylinder(
                    tx, ty, tz, w, glue, gs, surf, ball, glue_p, strides, springs, by_force
                )
            return _update_glue_central_layer_cylinder(
                tx, ty, tz, w, glue, gs, surf, ball, glue_p, strides, springs, by_force
            )
        if block:
            return _update_glue_componentwise_block_cylinder(
                tx, ty, tz, w, glue, gs, surf, ball, glue_p, strides, springs, by_force
            )
        return _update_glue_componentwise_layer_cylinder(
            tx, ty, tz, w, glue, gs, surf, ball, glue_p, strides, springs, by_force
        )
    if central:
        if block:
            return _update_glue_central_block(tx, ty, tz, w, glue, gs, surf, ball, glue_p, strides, springs, by_force)
        return _update_glue_central_layer(tx, ty, tz, w, glue, gs, surf, ball, glue_p, strides, springs, by_force)
    if block:
        return _update_glue_componentwise_block(tx, ty, tz, w, glue, gs, surf, ball, glue_p, strides, springs, by_force)
    return _update_glue_componentwise_layer(tx, ty, tz, w, glue, gs, surf, ball, glue_p, strides, springs, by_force)


def _update_glue_kernel(central: bool, block: bool, cylinder: bool = False):
    """The compiled :func:`_update_glue` of one spring model, geometry and indenter shape (as
    :func:`_ball_row_kernel`)."""

    @nb.njit(**INNER)
    def update_glue(tx, ty, tz, w, glue, gs, surf, ball, glue_p, strides, springs, by_force):
        """Eqs. (8)-(9) for the surface nodes under the ball, all decided from the same positions.

        surf as in :func:`_move_glued`; springs = (k1, k2, kf); glue_p
        (:class:`~adhesion.kernels.params.GlueRule`): R, dR_crit, f_crit, f_attach: a glued node
        whose load (see I_RELEASE) exceeds f_crit is released; a free node within dR_crit of the
        sphere glues, at its present offset from the ball's centre, if its load is at most f_attach.
        For the cylinder the distance, and the normal of the holding load, are those from its axis
        (the offset's y part left out); the offset kept is the whole one.
        """
        nx, ny, ksurf, z0 = surf.nx, surf.ny, surf.ksurf, surf.z0
        bi0, bi1, bj0, bj1 = surf.i0, surf.i1, surf.j0, surf.j1
        k1, k2, kf = springs
        R, drc, fc, fa = glue_p.radius, glue_p.attach_distance, glue_p.detach_force, glue_p.attach_force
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
                    if cylinder:
                        if abs(math.sqrt(rx * rx + rz * rz) - R) >= drc:
                            continue
                    elif abs(math.sqrt(rx * rx + ry * ry + rz * rz) - R) >= drc:
                        continue
                # the load eq. (8) compares with f_crit: the holding force (ball.release = 'force') or
                # k1 |r - r0|
                if by_force:
                    fx, fy, fz = lattice_node_force(
                        tx, ty, tz, w, n, strides[0], strides[1], strides[2], k1, k2, kf, central, block
                    )
                    if cylinder:
                        load = _holding_load(fx, fy, fz, rx, 0.0, rz)
                    else:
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

    return update_glue


_update_glue_componentwise_layer = _update_glue_kernel(False, False)
_update_glue_componentwise_block = _update_glue_kernel(False, True)
_update_glue_central_layer = _update_glue_kernel(True, False)
_update_glue_central_block = _update_glue_kernel(True, True)
_update_glue_componentwise_layer_cylinder = _update_glue_kernel(False, False, True)
_update_glue_componentwise_block_cylinder = _update_glue_kernel(False, True, True)
_update_glue_central_layer_cylinder = _update_glue_kernel(True, False, True)
_update_glue_central_block_cylinder = _update_glue_kernel(True, True, True)


@nb.njit(**INNER)
def _carried(vx, vy, vz, glue, surf, therm, noise, mass, mirror_x, mirror_y):
    """What the glued nodes add to the ball's equation of motion this step (decision 6: a glued
    node is carried by the ball, so the ball takes its inertia, its damping and its noise).

    Over the glued surface nodes of the box (surf, :class:`~adhesion.kernels.params.Surface`),
    with (vx, vy, vz) the velocities at the start of the step (a node glued at the last check still
    has its own): returns ``(mc, c1m, px, py, pz, qx, qy, qz)``: their mass ``mc = m N_glued``,
    ``c1m = m sum c1_n`` (c1_n the node's O-step factor: noise.c1 where it is thermostatted, else
    noise.c1i), their momentum ``p = m sum v_n`` and the momentum of their O-step noise
    ``q = m sum c2 xi_n`` (the same xi as the node's Langevin source, :func:`_langevin_range`).
    therm: the sorted flat indices of the thermostatted nodes (empty where every node has c1i and
    no noise). With mirror planes the images count too: the mass doubles per plane, a momentum's
    component across a plane cancels and the others double (as :func:`_ball_force`).
    """
    nx, ny, ksurf = surf.nx, surf.ny, surf.ksurf
    nth = therm.size
    count = 0.0
    c1sum = 0.0
    px = 0.0
    py = 0.0
    pz = 0.0
    qx = 0.0
    qy = 0.0
    qz = 0.0
    for j in range(surf.j0, surf.j1):
        for i in range(surf.i0, surf.i1):
            ns = j * nx + i
            if glue[ns] == 0:
                continue
            n = (ksurf * ny + j) * nx + i
            count += 1.0
            px += vx[n]
            py += vy[n]
            pz += vz[n]
            c1n = noise.c1i
            if nth > 0:
                q = np.searchsorted(therm, n)
                if q < nth and therm[q] == n:
                    c1n = noise.c1
                    if noise.c2 != 0.0:
                        cnt = (noise.step * noise.ntot + n) * 3
                        qx += noise.c2 * gauss(noise.seed, cnt)
                        qy += noise.c2 * gauss(noise.seed, cnt + 1)
                        qz += noise.c2 * gauss(noise.seed, cnt + 2)
            c1sum += c1n
    images = 1.0
    if mirror_x:
        images *= 2.0
        px = 0.0
        py *= 2.0
        pz *= 2.0
        qx = 0.0
        qy *= 2.0
        qz *= 2.0
    if mirror_y:
        images *= 2.0
        py = 0.0
        px *= 2.0
        pz *= 2.0
        qy = 0.0
        qx *= 2.0
        qz *= 2.0
    m = mass * images
    return m * count, m * c1sum, mass * px, mass * py, mass * pz, mass * qx, mass * qy, mass * qz


#: :func:`_carried` with nothing glued
NOTHING_CARRIED = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


@nb.njit(inline="always", cache=True)
def _ball_axis(x, v, g, fd, vd, c1b, mb, dt, mc, c1m, pv, q):
    """One component of the ball's BAOAB step with what it carries (:func:`_carried`).

    x, v: the ball's position and velocity; g: the substrate's force from the rows (the glued nodes'
    spring forces and the free nodes' reaction to the ball); fd: the drive spring; vd: the drive's
    velocity (the ball is damped by c1b relative to it). The ball and the nodes it carries (mass
    mc, momentum pv) move as one body of mass M = mb + mc: B ``a = (mb v + pv + dt (g + fd)) / M``;
    O, each part its own: ``M b = mb (vd + c1b (a - vd)) + c1m a + q``; A ``x + dt/2 (a + b)``. So
    over the step the momentum of the ball and the nodes it carries changes by ``dt g + jd + jc``
    exactly (to round-off), with the external impulses jd and jc returned.

    Returns (new x, new v, f, jd, jc): f the force on the ball proper, the rows' g plus the carried
    nodes' damping, noise and inertia, ``g + (jc - (mc b - pv))/dt``; jd = ``dt fd + mb (b_O - a)``
    the drive's impulse (spring and damping); jc = ``(c1m - mc) a + q`` the carried nodes' damping
    and noise. With nothing carried (mc = 0) it is the bare ball's step, bit for bit as before.
    """
    h = 0.5 * dt
    if mc == 0.0:
        a = kick(v, g + fd, dt / mb)
        b = ornstein_uhlenbeck_about(a, c1b, vd)
        return drift(x, a, b, h), b, g, dt * fd + mb * (b - a), 0.0
    M = mb + mc
    a = (mb * v + pv + dt * (g + fd)) / M
    bo = ornstein_uhlenbeck_about(a, c1b, vd)
    b = (mb * bo + c1m * a + q) / M
    jc = (c1m - mc) * a + q
    return drift(x, a, b, h), b, g + (jc - (mc * b - pv)) / dt, dt * fd + mb * (bo - a), jc


@nb.njit(inline="always", cache=True)
def _ball_update(xb, yb, zb, vx, vy, vz, gx, gy, gz, nstep, p, carried):
    """One step of the ball (position xb.., velocity vx..) under the substrate force g and eq. (5)'s
    Prandtl-Tomlinson drive, ``nstep`` steps into the phase; damping relative to the drive;
    carrying the glued nodes (``carried`` from :func:`_carried`, :data:`NOTHING_CARRIED` without).

    Returns ((x, y, z, vx, vy, vz), (fx, fy, fz), (jdx, jdy, jdz), (jcx, jcy, jcz)): the new state,
    the force on the ball, the drive's and the carried nodes' impulses (:func:`_ball_axis`)."""
    dt = p[P_DT]
    mb = p[P_MB]
    kd = p[P_KD]
    c1b = p[P_C1B]
    tstep = nstep * dt
    xd = p[P_XD0] + p[P_VXD] * tstep
    yd = p[P_YD0]
    zd = p[P_ZD0] + p[P_VZD] * tstep
    mc, c1m, px, py, pz, qx, qy, qz = carried
    # the drive has no y velocity
    nx, bx, fx, dx, cx = _ball_axis(xb, vx, gx, kd * (xd - xb), p[P_VXD], c1b, mb, dt, mc, c1m, px, qx)
    ny, by, fy, dy, cy = _ball_axis(yb, vy, gy, kd * (yd - yb), 0.0, c1b, mb, dt, mc, c1m, py, qy)
    nz, bz, fz, dz, cz = _ball_axis(zb, vz, gz, kd * (zd - zb), p[P_VZD], c1b, mb, dt, mc, c1m, pz, qz)
    return (nx, ny, nz, bx, by, bz), (fx, fy, fz), (dx, dy, dz), (cx, cy, cz)
