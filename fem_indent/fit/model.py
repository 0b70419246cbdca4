"""The FE forward model of a fit: the indent configuration of a parameter set, its run under
penetration control along the record's ramp and hold, and the force it predicts at the record's
times.

The rubber is the FE's whole solid (``geometry.depth`` = its thickness, bonded to the rigid base,
``geometry.layer_thickness`` = 0), a Wiechert solid: ``substrate.C_inf`` is its long-time Young's
modulus E (MPa), ``substrate.prony`` its arms (C in MPa, tau in s). With a top layer of its own
(``top_layer_mm`` > 0) that layer is ``layer`` (elastic, modulus E_layer) over the rubber.
Frictionless contact, B-bar elements (rubber is nearly incompressible). Units mm, N (N/mm for a
cylinder: per mm of its length), s, MPa; depth > 0 below the undeformed surface.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace

import numpy as np

from contactlab.config import Config
from fem_indent.config import default_config
from fem_indent.fit.record import Protocol
from fem_indent.profile import edge_radius

#: the arms' parameter names (one to three arms)
ARM_NAMES = (("C1", "tau1"), ("C2", "tau2"), ("C3", "tau3"))
#: profiles on the ramp the FE's contact radius is read from (a finer radius than the nodes')
RADIUS_PROFILES = 24


@dataclass(frozen=True)
class Setup:
    """What a fit holds fixed: the indenter (``sphere`` or ``cylinder``, radius_mm), the rubber's
    thickness_mm (bonded to a rigid base) and Poisson's ratio nu, the model's half_width_mm, a top
    layer (top_layer_mm, 0 = none; top_nu), the mesh refinement, ``extrapolate`` (the contact
    radius from this mesh and one of half the refinement, a = 2 a_fine - a_coarse: the edge's
    error is of the order of the element size), and the time grid: ramp_steps steps on the
    ramp, at most max_steps in all (the hold takes the ramp's step)."""

    indenter: str
    radius_mm: float
    thickness_mm: float
    nu: float
    half_width_mm: float
    top_layer_mm: float = 0.0
    top_nu: float = 0.48
    refinement: float = 3.0
    extrapolate: bool = True
    ramp_steps: int = 60
    max_steps: int = 400


def arms(values: Mapping[str, float]) -> list[dict[str, float]]:
    """The Prony arms of a parameter set ({"C": MPa, "tau": s} for each C_k, tau_k given)."""
    return [{"C": float(values[c]), "tau": float(values[t])} for c, t in ARM_NAMES if c in values]


def time_step(protocol: Protocol, setup: Setup) -> float:
    """The uniform time step (s): the ramp in ``ramp_steps``, coarser if the whole history would
    take more than ``max_steps``."""
    total = protocol.ramp_s + protocol.hold_s
    return max(protocol.ramp_s / setup.ramp_steps, total / setup.max_steps)


def fe_config(setup: Setup, values: Mapping[str, float], protocol: Protocol) -> Config:
    """The ``indent`` configuration (``contactlab indent`` runs it) of the parameter set ``values``
    (E, and C1, tau1, ... and E_layer where fitted) along ``protocol`` (its clock starts at the
    contact)."""
    sphere = setup.indenter == "sphere"
    ramp = protocol.ramp_s
    dt = time_step(protocol, setup)
    end = ramp + protocol.hold_s
    outs = sorted({0.0, *(float(x) for x in np.linspace(ramp / RADIUS_PROFILES, ramp, RADIUS_PROFILES)), end})
    changes = {
        "geometry.mode": "axisymmetric" if sphere else "plane-strain",
        "geometry.indenter": setup.indenter,
        "geometry.indenter_radius": setup.radius_mm,
        "geometry.depth": setup.thickness_mm,
        "geometry.layer_thickness": setup.top_layer_mm,
        "geometry.half_width": setup.half_width_mm,
        "geometry.right_boundary": "free",
        "mesh.refinement": setup.refinement,
        "mesh.integration": "bbar",
        "layer.E": float(values.get("E_layer", values["E"])),
        "layer.nu": setup.top_nu if setup.top_layer_mm > 0 else setup.nu,
        "substrate.C_inf": float(values["E"]),
        "substrate.nu": setup.nu,
        "substrate.prony": arms(values),
        "contact.mu": 0.0,
        "contact.eps": 0.0,
        "load.control": "penetration",
        "load.penetration_history": "ramp",
        "load.penetration": protocol.depth_mm,
        "load.penetration_rate": protocol.speed_mm_s,
        "time.end": end,
        "time.dt": dt,
        "time.output_times": outs,
    }
    return default_config().replace(changes)


@dataclass(frozen=True)
class FERun:
    """One FE run's outcome in the contact's clock: t_s (s), depth_mm, force_N at every step end,
    and the contact radius radius_mm (mm) at the depths radius_depth_mm of the ramp's profiles; the
    mesh's dof."""

    t_s: np.ndarray
    depth_mm: np.ndarray
    force_N: np.ndarray
    radius_depth_mm: np.ndarray
    radius_mm: np.ndarray
    dof: int = 0


def run_fe(cfg: Config) -> FERun:
    """Run ``cfg`` in memory (:func:`fem_indent.run_indent`) and keep what a fit reads."""
    from fem_indent.simulation import run_indent
    from fem_indent.solver import surface_table

    res = run_indent(cfg)
    rows = res.history_rows
    t = np.array([r["time_s"] for r in rows])
    d = np.array([r["depth_mm"] for r in rows])
    F = np.array([r["load"] for r in rows])
    rd, ra = [], []
    for snap in res.snapshots:
        if snap.depth > 0 and snap.time <= cfg.load.penetration / cfg.load.penetration_rate * (1 + 1e-9):
            s = surface_table(snap, res.model)
            rd.append(float(snap.depth))
            ra.append(edge_radius(s["x_mm"], s["sigma_n_MPa"]))
    return FERun(t, d, F, np.array(rd), np.array(ra), int(res.dof))


def with_hold(protocol: Protocol, hold_s: float) -> Protocol:
    """The protocol with another hold (s)."""
    return replace(protocol, hold_s=max(0.0, hold_s))
