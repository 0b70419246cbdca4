"""The built-in problems of ``contactlab compare --out DIR``, each run both ways, one module each.

Every problem is a :class:`~contactlab.compare.problem.Problem` in :data:`PROBLEMS`: its
``run(work_dir, quiet)`` makes the run directories it needs under ``work_dir`` (ordinary
``indent`` and ``slide`` run directories, read back through :mod:`contactlab.compare.runs` like
any pair a user gives) and returns a :class:`~contactlab.compare.problem.ProblemResult`. A
problem whose lattice side does not exist yet is listed with ``available = False`` and what it
waits for; ``--problems`` refuses it naming that.

- ``sphere-block`` (:mod:`contactlab.compare.sphere_block`): the ball on the isotropic central
  block, lattice, FE and the bonded-layer Hertz.
- ``lab-sphere`` (:mod:`contactlab.compare.lab_sphere`): the lab's sphere into its rubber layer,
  FE, Hertz and the sample experiment.
- ``cylinder-block`` (:mod:`contactlab.compare.cylinder`): a cylinder on the block, periodic in y,
  against the plane-strain FE, frictionless and in full stick.
"""

from __future__ import annotations

from contactlab.compare.cylinder import cylinder_block
from contactlab.compare.lab_sphere import lab_sphere
from contactlab.compare.problem import Problem
from contactlab.compare.sphere_block import sphere_block

PROBLEMS: dict[str, Problem] = {
    p.name: p
    for p in (
        Problem(
            "sphere-block",
            "Sphere on the isotropic block: lattice, FE and the bonded-layer Hertz",
            sphere_block,
        ),
        Problem(
            "cylinder-block",
            "Cylinder on the block, periodic in y: lattice and plane-strain FE, frictionless and full stick",
            cylinder_block,
        ),
        Problem(
            "lab-sphere",
            "The lab's sphere into its rubber layer: FE (B-bar), Hertz and the sample experiment",
            lab_sphere,
        ),
    )
}


def available() -> list[str]:
    """The problems that can run now, in order."""
    return [n for n, p in PROBLEMS.items() if p.available]
