"""The forward model of a fit: the layer's non-adhesive elastic contact at unit modulus, from one FE
run (or Hertz's half space), and the force and contact radius it predicts along a depth history
for a parameter set.

Why one FE run is enough: the rubber is one linear viscoelastic solid with one Poisson's ratio
for all times (the FE's Wiechert substrate), pressed by a frictionless rigid indenter whose
contact does not shrink (a ramp down, then a hold at constant depth). Then the correspondence
principle holds as Lee and Radok state it, on any body: the contact radius is the elastic one at
the same depth, a(d), and the force is the hereditary integral of the elastic force at unit
modulus F_1(d), F(t) = int_0^t E(t - s) dF_1(d(s)), E(t) = E + sum_k C_k exp(-t / tau_k). The
FE's own viscoelastic run of the fitted parameters checks it on the way out
(:func:`fem_indent.fit.driver.check_with_fe`; ``fe_check_rel_rms`` in fit.json).

Adhesion (an elastic solid only): the JKR reading on the same curve
(:func:`fem_indent.fit.adhesion.jkr_at`). Units mm, N (N/mm for a cylinder), s, MPa, w in N/mm;
depth > 0 below the undeformed surface, F > 0 compressive.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace

import numpy as np

from fem_indent.fit.adhesion import ContactCurve, depth_grid, halfspace_curve, jkr_at, smooth_curve
from fem_indent.fit.halfspace import prony_response
from fem_indent.fit.model import FERun, Setup, fe_config, run_fe
from fem_indent.fit.record import Protocol

#: the unit run goes this far beyond the deepest depth of the record (an adhesive contact at depth
#: d is the non-adhesive one of a deeper depth d + Delta)
DEPTH_MARGIN = 1.3


@dataclass(frozen=True)
class UnitResponse:
    """A non-adhesive elastic contact at E = 1 MPa: its curve (F in N per MPa), what made it
    (``fe`` or ``half-space``), the FE run (None for the half space), its dof and wall time (s)."""

    curve: ContactCurve
    source: str
    fe: FERun | None = None
    dof: int = 0
    wall_s: float = 0.0


def _interp_curve(d: np.ndarray, F: np.ndarray, rd: np.ndarray, ra: np.ndarray, d_max: float) -> ContactCurve:
    """A curve straight through sampled F(d) and a(d) (the cylinder: no Hertz ratio to smooth by)."""
    grid = depth_grid(d_max)
    keep = d > 0
    Fg = np.interp(grid, np.concatenate(([0.0], d[keep])), np.concatenate(([0.0], F[keep])))
    ag = np.interp(grid, np.concatenate(([0.0], rd)), np.concatenate(([0.0], ra))) if rd.size else np.zeros_like(grid)
    return ContactCurve.tabulate(grid, Fg, ag)


def _unit_run(setup: Setup, d_max: float, speed_mm_s: float) -> tuple[FERun, float]:
    import time

    prot = Protocol(0.0, speed_mm_s, DEPTH_MARGIN * d_max, 0.0)
    t0 = time.perf_counter()
    run = run_fe(fe_config(setup, {"E": 1.0}, prot))
    return run, time.perf_counter() - t0


def _curve(setup: Setup, run: FERun, d_max: float) -> ContactCurve:
    if setup.indenter == "sphere":
        return smooth_curve(
            run.depth_mm, run.force_N, run.radius_depth_mm, run.radius_mm, setup.radius_mm, setup.nu,
            setup.thickness_mm, d_max,
        )  # fmt: skip
    return _interp_curve(run.depth_mm, run.force_N, run.radius_depth_mm, run.radius_mm, d_max)


def fe_response(setup: Setup, d_max: float, speed_mm_s: float = 0.001) -> UnitResponse:
    """The FE's unit response of ``setup`` to DEPTH_MARGIN x d_max (mm): one elastic run at
    E = 1 MPa under penetration control (the speed does not matter to an elastic solid); with
    ``setup.extrapolate`` a second one at half the refinement beside it (in a forked child, on
    another core), and the contact radius extrapolated from the two, 2 a_fine - a_coarse (the
    force is the fine mesh's: it converges far faster)."""
    import time

    from contactlab.errors import RunFailure
    from contactlab.forked import run_each

    t0 = time.perf_counter()
    meshes = {"fine": setup}
    if setup.extrapolate:
        meshes["coarse"] = replace(setup, refinement=setup.refinement / 2.0)
    jobs = [(name, lambda s=s: _unit_run(s, d_max, speed_mm_s)) for name, s in meshes.items()]
    runs: dict[str, FERun] = {}
    for name, result, error in run_each(jobs, workers=len(jobs), parallel_kernels=True):
        if error is not None:
            raise RunFailure(f"the FE's unit run ({name} mesh): {error.splitlines()[0]}")
        runs[name] = result[0]
    fine = _curve(setup, runs["fine"], d_max)
    if "coarse" in runs:
        coarse = _curve(meshes["coarse"], runs["coarse"], d_max)
        a = np.maximum(2.0 * fine.a - coarse.a, 0.5 * fine.a)
        fine = ContactCurve.tabulate(fine.d, fine.F, a)
    return UnitResponse(fine, "fe", runs["fine"], runs["fine"].dof, time.perf_counter() - t0)


def halfspace_response(setup: Setup, d_max: float) -> UnitResponse:
    """Hertz's half space of ``setup``'s sphere at E = 1 MPa."""
    return UnitResponse(halfspace_curve(setup.radius_mm, setup.nu, d_max), "half-space")


def at_contact(protocol: Protocol, values: Mapping[str, float]) -> Protocol:
    """``protocol`` with the fitted contact time (``t_contact`` in values, s), if there is one."""
    return replace(protocol, t_contact_s=float(values["t_contact"])) if "t_contact" in values else protocol


def arms_of(values: Mapping[str, float]) -> tuple[list[float], list[float]]:
    """The Prony arms' moduli C_k (MPa) and times tau_k (s) of a parameter set."""
    C, tau = [], []
    for k in (1, 2, 3):
        if f"C{k}" in values:
            C.append(float(values[f"C{k}"]))
            tau.append(float(values[f"tau{k}"]))
    return C, tau


def predict(
    resp: UnitResponse,
    values: Mapping[str, float],
    protocol: Protocol,
    t_s: np.ndarray,
    frame_t_s: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """The force (N) at the record's times t_s (s, increasing) and the contact radius (mm) at the
    frames' times frame_t_s (s) of the parameter set ``values``: E (MPa), optional arms C_k (MPa)
    and tau_k (s), optional w (N/mm; elastic only), optional t_contact (s)."""
    prot = at_contact(protocol, values)
    E = float(values["E"])
    c = resp.curve
    d = prot.depth_at(t_s)
    df = prot.depth_at(frame_t_s)
    if "w" in values:
        F, _ = jkr_at(c, E, float(values["w"]), d)
        _, a = jkr_at(c, E, float(values["w"]), df)
        return F, a
    x = np.where(d > 0, np.interp(d, c.d, c.F), 0.0)
    C, tau = arms_of(values)
    F = prony_response(t_s, x, E, C, tau) if C else E * x
    a = np.where(df > 0, np.interp(df, c.d, c.a), 0.0)
    return F, a
