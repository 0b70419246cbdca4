"""Indentation records of known truth, made by the FE's own viscoelastic run (the Prony arms in the
FE, not the fit's hereditary integral), for the fit's identifiability checks (docs/fit.md).

The generator's settings are not the fit's defaults: another mesh (refinement 2.5 against the
fit's 3 and 1.5), a wider model (5 thicknesses of radius against 4), its own time grid (the FE's
step ends are the record's samples, every ``dt_s``). Units mm, N, s, MPa; F > 0 compressive,
d > 0 below the undeformed surface.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from fem_indent.fit.model import Setup, fe_config, run_fe
from fem_indent.fit.record import Protocol, Record


@dataclass(frozen=True)
class Generator:
    """The synthetic experiment: a sphere of radius_mm into a bonded layer of thickness_mm and
    Poisson's ratio nu, contact at t_contact_s, down at speed_mm_s to depth_mm, held to end_s, a
    sample every dt_s (s), the FE at ``refinement`` over half_width_mm."""

    radius_mm: float = 22.0
    thickness_mm: float = 25.0
    nu: float = 0.48
    t_contact_s: float = 10.0
    speed_mm_s: float = 0.02
    depth_mm: float = 0.3
    end_s: float = 400.0
    dt_s: float = 1.0
    refinement: float = 2.5
    half_width_mm: float = 125.0

    def setup(self) -> Setup:
        prot = self.protocol()
        steps = int(round(prot.ramp_s / self.dt_s))
        total = int(round((prot.ramp_s + prot.hold_s) / self.dt_s))
        return Setup(
            "sphere", self.radius_mm, self.thickness_mm, self.nu, self.half_width_mm,
            refinement=self.refinement, ramp_steps=steps, max_steps=total,
        )  # fmt: skip

    def protocol(self) -> Protocol:
        ramp = self.depth_mm / self.speed_mm_s
        return Protocol(self.t_contact_s, self.speed_mm_s, self.depth_mm, self.end_s - self.t_contact_s - ramp)


def clean_record(
    values: Mapping[str, float], gen: Generator | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The noise-free record (t_s, d_mm, F_N) of the material ``values`` (E, C_k, tau_k in MPa, s):
    zero force every dt_s before the contact, then the FE's step ends."""
    gen = gen or Generator()
    prot = gen.protocol()
    run = run_fe(fe_config(gen.setup(), values, Protocol(0.0, prot.speed_mm_s, prot.depth_mm, prot.hold_s)))
    before = np.arange(0.0, gen.t_contact_s, gen.dt_s)
    t = np.concatenate((before, gen.t_contact_s + run.t_s[run.t_s > 0]))
    d = np.concatenate((np.zeros(before.size), run.depth_mm[run.t_s > 0]))
    F = np.concatenate((np.zeros(before.size), run.force_N[run.t_s > 0]))
    return t, d, F


def noisy(t: np.ndarray, d: np.ndarray, F: np.ndarray, noise: float, seed: int) -> Record:
    """A :class:`Record` of the clean record with Gaussian force noise of ``noise`` times its
    largest force (seeded), the depth exact."""
    rng = np.random.default_rng(seed)
    Fn = F + noise * float(np.max(np.abs(F))) * rng.standard_normal(F.size)
    return Record(f"synthetic seed {seed}", t, Fn, d, np.zeros(0), np.zeros(0))
