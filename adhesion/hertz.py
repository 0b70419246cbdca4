"""Hertz reference problem: a frictionless, non-adhesive rigid ball on the isotropic block.

The block (central springs, k2 = k1) is isotropic with E* = E/(1 - nu^2) = 8/3 (lattice units,
:func:`block_reduced_modulus`). The ball (R = 80 by default) is pressed to the drive
depth d below first contact and held until the lattice has relaxed; the force is compared with
Hertz's F = 4/3 E* sqrt(R) d^1.5. A block of thickness h on its fixed base is stiffer than the
half-space by the factor :func:`contactlab.theory.bonded_layer_hertz_factor` of chi = a/h (a = sqrt(R d) the contact
radius), so the agreement improves as the block grows: :func:`sequence` runs several block sizes.
Each runs as the quarter under the ball between the mirror planes x = y = -1/2
(``lattice.symmetry = 'xy'``), which gives the whole block's force to round-off in a quarter of
the time.

d is the ball's penetration below the undeformed surface, corrected for the exponential wall
(repulsion length R_rep): the gap at the mean node force f is R_rep ln(U0/(R_rep f)).

``python -m adhesion.hertz --sizes 64x32,96x48 --depths 1,2,4`` prints the table as JSON.
"""

from __future__ import annotations

import argparse
import json
import math
from collections.abc import Iterator
from typing import Any

from adhesion import default_config, run_slide
from adhesion import lattice as L
from contactlab import theory

R_BALL = 80.0
REPULSION_LENGTH = 0.02
#: time step of the relaxation: the wall adds f/R_rep to a contact node's stiffness (about 20 at
#: the centre for d = 4, where the node force is 0.4), so omega_max ~ sqrt(12 + 20); 0.25 blew up
#: in the approach to d = 4 on 192 x 192 x 96. F agrees with dt = 0.1 to 1e-4 (128 x 128 x 64, d = 1, 4)
RELAX_DT = 0.2
#: length of the default hold in decay times of the slowest thickness mode
HOLD_DECAY_TIMES = 3.75


def block_reduced_modulus() -> float:
    """E* of the isotropic central block (k2 = k1 = 1) under a rigid ball, lattice units."""
    return L.lattice_reduced_modulus("block", "central", 1.0, 1.0)


def block_poisson_ratio() -> float:
    """nu of the isotropic central block (k2 = k1): a Cauchy solid, C12 = C44, so nu = 1/4."""
    return L.isotropic_moduli("block", "central", 1.0, 1.0)[1]


def relaxation_damping(nz: int) -> float:
    """Node damping that relaxes the block's slowest thickness mode fastest.

    The mode omega = pi c_t / (2 h) (c_t = 1 here) is critically damped at gamma = 2 omega;
    its decay time is then 1/omega = 2 h / pi.
    """
    return max(math.pi / nz, 0.02)


def indentation_overrides(
    nx: int, nz: int, d: float, hold_time: float | None = None, quarter: bool = True
) -> dict[str, Any]:
    """The configuration of one quasi-static indentation of an ``nx x nx x nz`` block to depth d.

    quarter: run the quarter under the ball between the mirror planes x = y = -1/2
    (``lattice.symmetry = 'xy'``, nx even), which gives the whole block's force exactly in a
    quarter of the time; False runs the whole block.

    The default hold, HOLD_DECAY_TIMES decay times 2 nz/pi of the slowest thickness mode
    (:func:`relaxation_damping`) plus 40, leaves F within 5e-4 of its value after a hold 1.6
    times as long (256 x 256 x 128: F/F_Hertz 1.0565 against 1.0560 at d = 1, 1.0960 against
    1.0958 at d = 4); late in the hold F still rings by a few 1e-4.
    """
    hold = hold_time if hold_time is not None else HOLD_DECAY_TIMES * 2.0 * nz / math.pi + 40.0
    if quarter and nx % 2:
        raise ValueError(f"nx = {nx}: a quarter model needs an even block width")
    side = nx // 2 if quarter else nx
    return {
        "lattice.nx": side,
        "lattice.ny": side,
        "lattice.symmetry": "xy" if quarter else "none",
        "lattice.nz": nz,
        "lattice.geometry": "block",
        "lattice.springs": "central",
        "lattice.k2": 1.0,
        "lattice.damping": relaxation_damping(nz),
        "lattice.thermostat": "none",
        "ball.radius": R_BALL,
        "ball.adhesion_energy": 0.0,
        "ball.detach_force": 0.0,
        "ball.repulsion_length": REPULSION_LENGTH,
        "ball.drive_stiffness": 10000.0,
        "ball.damping": 6000.0,
        "protocol.indentation": d,
        "protocol.approach_time": 40.0,
        "protocol.start_gap": 0.5,
        "protocol.hold_time": hold,
        "protocol.slide_distance": 0.0,
        "protocol.pull_off": False,
        "run.dt": RELAX_DT,
        "run.snapshot_every": 0,
        "run.sample_every": 20,
        "run.figures": False,
    }


def indent(
    nx: int, nz: int, d: float, hold_time: float | None = None, quarter: bool = True, precision: str = "float64"
) -> dict[str, float]:
    """Relaxed indentation of an ``nx x nx x nz`` block to drive depth d (``quarter``: see
    :func:`indentation_overrides`; precision: ``run.precision``, float32 in 0.55 of the time, F
    within 1e-6 of float64 on 128 x 128 x 64 at d = 4).

    Returns F (normal force at the end of the hold), d (the penetration, wall gap corrected),
    a = sqrt(R d) (the Hertz contact radius), ratio = F / Hertz(d), layer_ratio = F over Hertz
    for a layer of thickness nz bonded to its base (:func:`contactlab.theory.bonded_layer_hertz_factor`
    at chi = a/nz) and
    settled (relative change of F over the last five samples).
    """
    over = {**indentation_overrides(nx, nz, d, hold_time, quarter), "run.precision": precision}
    res = run_slide(default_config().replace(over))
    ts = res.timeseries
    F, A, Z = float(ts["FN"].iloc[-1]), float(ts["A"].iloc[-1]), float(ts["Z"].iloc[-1])
    F_before = float(ts["FN"].iloc[-6])
    gap = REPULSION_LENGTH * math.log(1.0 / (REPULSION_LENGTH * F / A))
    deff = R_BALL - Z + gap
    a = math.sqrt(R_BALL * deff)
    ratio = F / float(theory.hertz_force(deff, R_BALL, block_reduced_modulus()))
    return {
        "nx": nx,
        "nz": nz,
        "F": F,
        "d": deff,
        "a": a,
        "ratio": ratio,
        "layer_ratio": ratio / float(theory.bonded_layer_hertz_factor(a / nz, block_poisson_ratio())),
        "settled": abs(F / F_before - 1),
    }


def sequence(sizes: list[tuple[int, int]], depths: list[float]) -> Iterator[dict[str, float]]:
    """F/F_Hertz for every block size (nx, nz) and drive depth, one :func:`indent` at a time."""
    for nx, nz in sizes:
        for d in depths:
            yield indent(nx, nz, d)


def main(argv: list[str] | None = None) -> None:  # pragma: no cover - a measurement, run by hand
    ap = argparse.ArgumentParser(prog="python -m adhesion.hertz", description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="64x32", help="comma-separated NXxNZ blocks (ny = nx)")
    ap.add_argument("--depths", default="1", help="comma-separated drive depths d [a]")
    a = ap.parse_args(argv)
    sizes = [tuple(int(v) for v in s.split("x")) for s in a.sizes.split(",")]
    depths = [float(v) for v in a.depths.split(",")]
    for row in sequence(sizes, depths):  # type: ignore[arg-type]  # printed as each block finishes
        print(json.dumps({k: round(v, 4) for k, v in row.items()}), flush=True)


if __name__ == "__main__":  # pragma: no cover
    main()
