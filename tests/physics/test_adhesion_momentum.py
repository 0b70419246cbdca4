"""Momentum of ball + lattice over a slide with gluing: it changes only by the external impulses.

A glued node is carried by the ball (issue 22, decision 6), so the ball takes the whole reaction
of what it carries: the node's spring forces, its damping, its noise and its inertia (the nodes'
momentum at the step's start, those glued at the last check with their own velocity). Then the
springs between nodes and the ball's force on the free nodes are internal, and over every step

    P(t + dt) - P(t) = dt sum_n f_n(u(t))            (foundation and fixed nodes: the internal
                                                      springs cancel in the sum over all nodes)
                     + sum_free m (b_n - a_n)         (the free nodes' O step: damping and noise)
                     + impulse[0] + impulse[1]        (the drive on the ball, spring and damping;
                                                      the carried nodes' damping and noise)

with P = M_ball V_ball + m sum_n v_n over the mobile nodes (and their mirror images), f_n the
spring and foundation force on node n (:func:`adhesion.kernels.forces`, recomputed here from the
saved state), b_n the node's new velocity and a_n = (b_n - c2 xi_n)/c1_n its velocity before the
O step (xi_n from the thermostat's hash). The kernel accumulates ``impulse`` (a diagnostic,
``SlideState.impulse``). The test steps one step at a time and requires the balance to 1e-11 of
the integrated absolute impulse (measured: 5e-16); before decision 6 it failed by 15 % of it (the
newly glued nodes' jump to the ball's velocity was lost).
"""

from __future__ import annotations

import numba as nb
import numpy as np
import pytest

from adhesion import kernels as K
from adhesion import lattice as L
from adhesion import schema
from adhesion.kernels.noise import gauss
from adhesion.kernels.params import P_C1, P_C1I, P_C2
from adhesion.model import build_model, initial_state, multiplicity
from adhesion.simulate import advance

#: a short slide on a small layer with a small ball: about a hundred nodes glue
SMALL = {
    "lattice.nx": 40,
    "lattice.ny": 30,
    "ball.radius": 20.0,
    "protocol.slide_distance": 4.0,
    "protocol.hold_time": 2.0,
    "protocol.return": False,
    "protocol.pull_off": False,
    "run.snapshot_every": 0,
}
TOLERANCE = 1e-11


@nb.njit(cache=True)
def _noise(seed, step, ntot, nodes, out):
    """The thermostat's xi of ``nodes`` at ``step`` into out (3, N), as the kernel draws them."""
    for n in nodes:
        cnt = (step * ntot + n) * 3
        for c in range(3):
            out[c, n] = gauss(seed, cnt + c)


def _balance(over: dict) -> dict:
    """Step the slide one step at a time; the momentum change, the external impulse and its scale."""
    cfg = schema().defaults().replace({**SMALL, **over})
    model = build_model(cfg)
    st = initial_state(model)
    lat = cfg.lattice
    kind = model.kind.ravel()
    mobile = (kind == L.KIND_MOBILE) | (kind == L.KIND_THERMO)
    therm = kind == L.KIND_THERMO
    NZ, NY, NX = model.grid.shape
    ntot = model.grid.size
    dt, c1, c2, c1i = (model.p[i] for i in (K.P_DT, P_C1, P_C2, P_C1I))
    c1n = np.where(therm, c1, c1i)
    m, mb = lat.mass, cfg.ball.mass
    # the whole lattice from the modelled part: a mirror plane y = -1/2 cancels the y components
    images = multiplicity(cfg)
    whole = np.array([images, 0.0 if lat.symmetry == "y" else images, images])

    def momentum() -> np.ndarray:
        return mb * st.ball[3:6] + whole * m * st.present()[1][:, mobile].sum(axis=1)

    f = np.zeros((3, ntot))
    xi = np.zeros((3, ntot))
    dp = np.zeros(3)
    ext = np.zeros(3)
    scale = np.zeros(3)
    inertia = 0.0
    most_glued = 0
    for ph in model.phases:
        while st.step < ph.end:
            u, v = st.present()
            p0 = momentum()
            K.forces(u[0], u[1], u[2], model.w, NX, NY, NZ, lat.k1, lat.k2, model.p[K.P_KF], lat.springs == "central",
                     lat.geometry == "block", f)  # fmt: skip
            springs = whole * dt * f[:, mobile].sum(axis=1)
            glued = np.flatnonzero(st.glue)
            gj, gi = np.divmod(glued, NX)
            carried = (model.grid.ksurf * NY + gj) * NX + gi
            free = mobile.copy()
            free[carried] = False
            v_carried = v[:, carried].copy()
            step, imp0 = st.step, st.impulse.copy()
            if c2 != 0.0:
                _noise(cfg.run.seed, step, ntot, np.flatnonzero(free & therm), xi)
            assert advance(model, st, 1, ph) == (1, -1)
            b = st.present()[1]
            before_o = (b[:, free] - c2 * xi[:, free] * therm[free]) / c1n[free]
            o_step = whole * m * (b[:, free] - before_o).sum(axis=1)
            kernel = (st.impulse - imp0).sum(axis=0)
            dp += momentum() - p0
            ext += springs + o_step + kernel
            scale += np.abs(springs) + np.abs(o_step) + np.abs(st.impulse - imp0).sum(axis=0)
            inertia += float(np.abs(m * (b[:, carried] - v_carried)).sum())
            most_glued = max(most_glued, glued.size)
    return {"dp": dp, "ext": ext, "scale": scale, "inertia": inertia, "glued": most_glued, "impulse": st.impulse}


@pytest.mark.parametrize(
    "over",
    [
        {},
        {
            "lattice.thermostat": "all",
            "lattice.temperature": 0.01,
            "ball.release": "displacement",
            "ball.detach_force": 1.0,
        },
        {"lattice.symmetry": "y", "lattice.ny": 15, "lattice.temperature": 0.01, "lattice.damp_interior": False},
    ],
    ids=["defaults", "noise-on-every-node-eq8", "mirror-boundary-thermostat"],
)
def test_momentum_changes_only_by_the_external_impulses(over):
    r = _balance(over)
    assert r["glued"] > 30
    # the carried nodes' inertia is far above the tolerance: without it the balance fails
    assert r["inertia"] > 1e6 * TOLERANCE * r["scale"].max()
    # their damping acts on the ball (and their noise, where they are thermostatted); undamped
    # interior nodes carry none
    if over.get("lattice.damp_interior", True):
        assert abs(r["impulse"][1, 0]) > 1.0
    else:
        assert r["impulse"][1, 0] == 0.0
    np.testing.assert_allclose(r["dp"], r["ext"], rtol=0, atol=TOLERANCE * r["scale"].max())
