"""The rigid ball: its pair interaction with a surface node, and the protocol of its drive.

Pair potential of a node at distance r from the centre (h = r - R), eqs. (6)-(7) with
U0_adh = -ua:

    U(h) = u0r exp(-h/rr) - ua exp(-(h/ra)^2)

Work of adhesion. A flat lattice surface against a flat rigid wall of this potential, one node
per a^2, costs -min_h U(h) per node to separate, so w = -min U / a^2. Given (w, range ra)
:func:`adhesion_energy_for_w` solves for ua. The gluing rule (eqs. 8-9) adds a second,
lattice-dependent part: a glued node holds until its displacement reaches f_crit/k1, so the
energy a released node gives back depends on the surface stiffness of the lattice per node and
therefore on the lattice spacing; with f_crit = 0 only the potential acts and w is exactly the
converted value (the JKR test in tests/physics/test_adhesion_jkr.py uses that case).

Drive (eq. 5): the Prandtl-Tomlinson spring K pulls the ball towards the drive point
(X_d, Y_d, Z_d); phases ``approach`` (Z_d from Z0 + start_gap down to Z0 - d in t0), ``hold``,
``slide`` (X_d += V t), ``return`` (back to the start), ``pull_off`` (Z_d rises at the pull-off
velocity). Z0 = R: the sphere touches the undeformed surface z = 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

PHASES = ("approach", "hold", "slide", "return", "pull_off")


def pair_potential(h: np.ndarray | float, u0r: float, rr: float, ua: float, ra: float) -> np.ndarray:
    """U(h) of a node at distance h = r - R from the sphere surface (k1 a^2)."""
    h = np.asarray(h, dtype=float)
    return u0r * np.exp(-h / rr) - ua * np.exp(-((h / ra) ** 2))


def pair_force(h: np.ndarray | float, u0r: float, rr: float, ua: float, ra: float) -> np.ndarray:
    """-dU/dh: outward (repulsive > 0) force on the node (k1 a)."""
    h = np.asarray(h, dtype=float)
    return u0r / rr * np.exp(-h / rr) - 2.0 * ua * h / ra**2 * np.exp(-((h / ra) ** 2))


def well_depth(u0r: float, rr: float, ua: float, ra: float) -> tuple[float, float]:
    """(-min U, h at the minimum) of the pair potential for h in [0, 5 ra]."""
    if ua <= 0:
        return 0.0, math.inf
    from scipy.optimize import minimize_scalar  # here: scipy.optimize takes a second to import

    res = minimize_scalar(
        lambda x: float(pair_potential(x, u0r, rr, ua, ra)),
        bounds=(0.0, 5 * ra),
        method="bounded",
        options={"xatol": 1e-12},
    )
    return max(-float(res.fun), 0.0), float(res.x)


def adhesion_energy_for_w(w: float, u0r: float, rr: float, ra: float, a: float = 1.0) -> float:
    """The |U0_adh| whose well depth per node equals w a^2 (w in k1/a, energy per area)."""
    target = w * a * a

    def f(ua: float) -> float:
        return well_depth(u0r, rr, ua, ra)[0] - target

    from scipy.optimize import brentq

    hi = max(target, 1e-6)
    while f(hi) < 0:
        hi *= 2.0
    return float(brentq(f, 0.0, hi, xtol=1e-14))


def interaction_cutoff(u0r: float, rr: float, ua: float, ra: float, tol: float = 1e-10) -> float:
    """Distance h beyond which both parts of the pair force are below ``tol`` (k1 a)."""
    h_rep = rr * math.log(max(u0r / (rr * tol), 1.0))
    h_adh = ra * math.sqrt(max(math.log(max(2 * ua / (ra * tol), 1.0)), 0.0)) + ra if ua > 0 else 0.0
    return max(h_rep, h_adh)


@dataclass(frozen=True)
class Phase:
    """One protocol phase: steps [start, end) (end = -1: until the contact is lost), drive velocity."""

    name: str
    start: int
    end: int
    x0: float
    z0: float
    vx: float
    vz: float


def protocol(cfg, x_start: float, y_start: float, dt: float) -> list[Phase]:
    """The drive's phases as step ranges; each phase starts where the previous left the drive."""
    pr, R = cfg.protocol, cfg.ball.radius
    z_top = R + pr.start_gap
    z_low = R - pr.indentation
    phases: list[Phase] = []
    step = 0
    n = max(int(round(pr.approach_time / dt)), 1)
    phases.append(Phase("approach", step, step + n, x_start, z_top, 0.0, (z_low - z_top) / (n * dt)))
    step += n
    n = int(round(pr.hold_time / dt))
    if n > 0:
        phases.append(Phase("hold", step, step + n, x_start, z_low, 0.0, 0.0))
        step += n
    n = int(round(pr.slide_distance / pr.velocity / dt))
    if n > 0:
        phases.append(Phase("slide", step, step + n, x_start, z_low, pr.velocity, 0.0))
        step += n
        if getattr(pr, "return"):
            x_end = x_start + pr.velocity * n * dt
            phases.append(Phase("return", step, step + n, x_end, z_low, -pr.velocity, 0.0))
            step += n
    if pr.pull_off:
        n = int(round(pr.pull_off_height / pr.pull_off_velocity / dt))
        x_now = phases[-1].x0 + phases[-1].vx * (phases[-1].end - phases[-1].start) * dt
        phases.append(Phase("pull_off", step, step + n, x_now, z_low, 0.0, pr.pull_off_velocity))
    return phases
