"""Adhesion without gluing (f_crit = 0): loading-unloading hysteresis and the pull-off force vs JKR.

The potential's well depth is set from the work of adhesion w (ball.work_of_adhesion, exact
for a flat wall: w = -min U per a^2). The sphere (R = 80) on the isotropic block (E* = 8/3) at
w = 0.02 has a Tabor parameter near 1, between the JKR (1.5 pi w R) and DMT (2 pi w R) limits;
the Maugis-Dugdale value with the Dugdale stress of the potential (its largest attraction
per a^2) is the reference: the measured pull-off must lie within 15 % of it, and within
[JKR - 10 %, DMT + 10 %].
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from adhesion import lattice as L
from adhesion import run_slide
from adhesion.ball import pair_force
from adhesion.config import schema

ES = L.lattice_reduced_modulus("block", "central", 1.0, 1.0)
R, W, RA = 80.0, 0.02, 0.3


def run_cycle(w):
    over = [
        "lattice.nx=48",
        "lattice.ny=48",
        "lattice.nz=24",
        "lattice.geometry='block'",
        "lattice.springs='central'",
        "lattice.k2=1.0",
        f"ball.radius={R}",
        "protocol.indentation=0.3",
        "protocol.approach_time=120",
        "protocol.start_gap=0.7",
        "protocol.hold_time=40",
        "protocol.slide_distance=0",
        "protocol.pull_off=true",
        "protocol.pull_off_velocity=0.005",
        "protocol.pull_off_height=2.0",
        f"ball.work_of_adhesion={w}",
        f"ball.adhesion_energy={0.0 if w == 0 else 0.1}",
        f"ball.interaction_range={RA}",
        "ball.detach_force=0",
        "ball.drive_stiffness=100",
        "ball.damping=600",
        "lattice.damping=0.3",
        "run.dt=0.1",
        "run.snapshot_every=0",
        "run.sample_every=10",
        "lattice.thermostat='none'",
        "ball.contact_distance=0.35",
    ]
    return run_slide(schema().load(None, over))


@pytest.fixture(scope="module")
def cycle():
    return run_cycle(W)


@pytest.fixture(scope="module")
def cycle_no_adhesion():
    return run_cycle(0.0)


def md_pull_off(ua):
    from contactlab.theory import maugis_dugdale

    res = minimize_scalar(lambda h: float(pair_force(h, 1.0, 0.1, ua, RA)), bounds=(0, 2), method="bounded")
    sigma0 = -res.fun  # largest attraction per node (a^2)
    a = np.linspace(0.5, 30, 600)
    F, _, _ = maugis_dugdale(a, R, ES, W, sigma0)
    return -float(np.nanmin(F)), sigma0


def test_pull_off_force_vs_jkr_and_maugis_dugdale(cycle):
    s = cycle.summary
    ua = s["adhesion_energy_used"]
    f_po = s["pull_off_force"]
    jkr = 1.5 * math.pi * W * R
    dmt = 2.0 * math.pi * W * R
    md, sigma0 = md_pull_off(ua)
    print(
        f"pull-off {f_po:.3f}; JKR {jkr:.3f} (ratio {f_po / jkr:.3f}); DMT {dmt:.3f}; Maugis-Dugdale {md:.3f} "
        f"(ratio {f_po / md:.3f}, sigma0 = {sigma0:.3f})"
    )
    assert abs(f_po / md - 1) < 0.15
    assert 0.9 * jkr < f_po < 1.1 * dmt


def _loop(res):
    ts = res.timeseries
    load = ts[ts["phase"] == "approach"]
    unload = ts[ts["phase"] == "pull_off"]
    lo = load[load["Z"] < R + 0.3]
    zs = np.linspace(max(unload["Z"].min(), lo["Z"].min()) + 0.02, R + 0.3, 40)
    fl = np.interp(zs, lo["Z"][::-1], lo["FN"][::-1])
    fu = np.interp(zs, unload["Z"], unload["FN"])
    return zs, fl, fu


def test_loading_unloading_hysteresis(cycle, cycle_no_adhesion):
    """The adhesive loop (snap-in on loading, neck and pull-off on unloading) against the same
    cycle without adhesion, whose loop is only the viscous drag of the damped lattice."""
    zs, fl, fu = _loop(cycle)
    z0, fl0, fu0 = _loop(cycle_no_adhesion)
    loop = np.trapezoid(fl - fu, zs)
    loop0 = np.trapezoid(fl0 - fu0, z0)
    print(f"loop area with adhesion {loop:.3f}, without {loop0:.3f} (k1 a^2)")
    assert (fu <= fl + 1e-6).all()
    assert loop > 1.3 * abs(loop0), (loop, loop0)  # the adhesive excess over the viscous loop
    assert float(cycle.timeseries["FN"].min()) < 0, "a tensile (adhesive) force before pull-off"
    assert cycle_no_adhesion.summary["pull_off_force"] < 0.02 * cycle.summary["pull_off_force"]
