"""The cylinder along y (``ball.shape = 'cylinder'``), full stick (``ball.release = 'never'``) and
the surface pressure pz of the snapshots, on small isotropic blocks (central springs, k2 = k1:
E* = 8/3, nu = 1/4), frictionless and non-adhesive unless said.

A cylinder on a block periodic in y is in plane strain: the force per unit length is FN / ny.
The ball's mass, drive stiffness and damping act on the whole length, so two lattices of
different ny are the same problem per unit length only with all three scaled by ny (done here);
with the same drive the longer cylinder rides higher on its spring.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from adhesion import run_slide
from adhesion import simulate as S
from adhesion.config import schema
from adhesion.lattice import lattice_reduced_modulus
from adhesion.model import build_model, initial_state, multiplicity
from adhesion.pressure import contact_half_width, pressure_profile, total_force

E_STAR = lattice_reduced_modulus("block", "central", 1.0, 1.0)


def _cylinder(ny: int, nx: int = 40, nz: int = 8, R: float = 20.0, d: float = 1.0, **over) -> dict:
    """A cylinder pressed to d into an isotropic block periodic in x and y and held until it has
    relaxed (lattice.damping 0.3 is near the lowest modes' critical damping: FN settles within
    1e-4 in a hold of 60 at nz = 16). The ball's mass, drive and damping per unit length those of
    the default ball on 8 rows."""
    s = ny / 8.0
    cfg = {
        "lattice.geometry": "block",
        "lattice.nx": nx,
        "lattice.ny": ny,
        "lattice.nz": nz,
        "lattice.springs": "central",
        "lattice.k2": 1.0,
        "lattice.sides": "periodic",
        "lattice.damping": 0.3,
        "ball.shape": "cylinder",
        "ball.radius": R,
        "ball.mass": 1000.0 * s,
        "ball.drive_stiffness": 1000.0 * s,
        "ball.damping": 2000.0 * s,
        "ball.adhesion_energy": 0.0,
        "ball.detach_force": 0.0,
        "protocol.indentation": d,
        "protocol.approach_time": R,
        "protocol.hold_time": 60.0,
        "protocol.slide_distance": 0.0,
        "protocol.pull_off": False,
        "run.snapshot_every": 100,
        "run.figures": False,
    }
    cfg.update(over)
    return cfg


def test_cylinder_force_per_length_does_not_depend_on_ny():
    """Plane strain: FN / ny of ny = 8 and 16 within 1 % (measured 1e-12: the problem is
    y-invariant and the two runs differ by summation order only)."""
    f = []
    for ny in (8, 16):
        ts = run_slide(schema().defaults().replace(_cylinder(ny))).timeseries
        f.append(float(ts["FN"].iloc[-1]) / ny)
        assert abs(float(ts["Fy"].iloc[-1])) < 1e-9 * abs(float(ts["FN"].iloc[-1])), "no force along the axis"
    assert f[0] > 1.0
    assert f[1] == pytest.approx(f[0], rel=0.01)


def _hertz_ratio(R: float, nz: int, nx: int, d: float) -> tuple[float, float]:
    """(F/L over the plane-strain Hertz pi E* a^2/(4 R), a/h) with a the half-width from the
    pressure's second moment (Hertz: <x^2>_p = a^2/4)."""
    res = run_slide(
        schema().defaults().replace(_cylinder(4, nx=nx, nz=nz, R=R, d=d, **{"lattice.damping": 0.3 * 20 / R}))
    )
    snap = res.snapshots[-1]
    pz = snap["pz"].astype(float)
    X = float(snap["ball_xyz"][0])
    x = np.abs(np.arange(pz.shape[1]) - X)
    p = pz.mean(axis=0)  # every row alike
    a = contact_half_width(x, p)
    return float(p.sum()) / (math.pi * E_STAR * a * a / (4 * R)), a / nz


def test_cylinder_force_against_the_line_contact_hertz():
    """F/L against pi E* a^2 / (4 R) (plane-strain Hertz, a the contact half-width) on blocks of the
    same a/h = 0.35 at two sizes: R = 20 (a = 6 a, h = 16) and R = 40 (a = 11 a, h = 32).

    contactlab.theory has no plane-strain bonded-layer reference, so the lattice is compared at two
    sizes: measured 0.760 and 0.813. The ratio is below 1 because the lattice's pressure has a
    tail beyond the Hertzian edge (the exponential wall, R_rep = 0.1, holds nodes within about half
    a spacing of the cylinder), which widens a from the second moment; the tail is a fixed fraction
    of a spacing, so the ratio rises towards 1 as the contact spans more nodes. The finite layer
    (a/h = 0.35, bonded to the rigid base) stiffens it, which would raise the ratio above 1: both
    are within 25 % and the larger is the closer.
    """
    small, chi_s = _hertz_ratio(20.0, 16, 64, 1.0)
    large, chi_l = _hertz_ratio(40.0, 32, 128, 2.0)
    assert chi_s == pytest.approx(chi_l, abs=0.05), "the same contact width over thickness"
    assert 0.75 < small < 1.25 and 0.75 < large < 1.25
    assert abs(large - 1.0) < abs(small - 1.0), "the larger contact is closer to the continuum"


def _glued_never_released(snaps: list[dict]) -> bool:
    for a, b in zip(snaps[:-1], snaps[1:], strict=True):
        if np.any((a["glued"] != 0) & (b["glued"] == 0)):
            return False
    return True


def test_full_stick_holds_every_glued_node_and_resists_sliding():
    """ball.release = 'never': every node that comes within contact_distance of the cylinder glues
    and none is released during the hold and the slide (snapshots every 20 steps, A_adh at every
    sample never falls); sliding 2 a, the tangential force is far above the frictionless one."""
    slide = {"protocol.slide_distance": 2.0, "protocol.hold_time": 20.0, "protocol.return": False}
    over = _cylinder(4, nx=48, d=0.5, **slide, **{"run.snapshot_every": 20})
    stick = run_slide(schema().defaults().replace({**over, "ball.release": "never"}))
    slip = run_slide(schema().defaults().replace(over))
    ts = stick.timeseries
    glued = ts["A_adh"].to_numpy()
    assert glued.max() >= 0.5 * ts["A"].max(), "most of the contact glues"
    assert np.all(np.diff(glued) >= 0), "the glued area never falls"
    assert _glued_never_released(stick.snapshots)
    on = ts["phase"] == "slide"
    fx_stick = float(np.abs(ts["Fx"][on]).max())
    fx_slip = float(np.abs(slip.timeseries["Fx"][slip.timeseries["phase"] == "slide"]).max())
    assert slip.timeseries["A_adh"].max() == 0, "frictionless: nothing glues"
    assert fx_stick > 10 * fx_slip


@pytest.mark.parametrize(
    "over",
    [
        {"ball.radius": 10.0, "lattice.nx": 24, "lattice.ny": 24},  # the sphere on the default layer
        {**_cylinder(4, nx=40, d=1.0), "protocol.hold_time": 5.0},
        {
            "ball.radius": 10.0,
            "lattice.nx": 12,
            "lattice.ny": 12,
            "lattice.symmetry": "xy",
            "protocol.slide_distance": 0.0,
        },
    ],
    ids=["sphere", "cylinder", "sphere-quarter"],
)
def test_pressure_sums_to_the_normal_force(over):
    """sum(pz) a^2 over the surface (times the mirror images) is the force the kernel puts on the
    ball from that state, to float32 round-off (pz is stored as float32; frictionless, so the
    ball's force is the nodes' sum, nothing carried)."""
    base = {"ball.adhesion_energy": 0.0, "ball.detach_force": 0.0, "protocol.slide_distance": 0.0}
    cfg = schema().defaults().replace({**base, **over})
    model = build_model(cfg)
    state = initial_state(model)
    ph = model.phases[0]
    S.advance(model, state, ph.end - ph.start - 1, ph)
    snap = S.snapshot(model, state)
    S.advance(model, state, 1, ph)
    FN = float(state.fball[2])
    assert FN > 1.0
    images = multiplicity(cfg)
    assert total_force(snap["pz"], images=images) == pytest.approx(FN, rel=1e-6)
    shape = cfg.ball.shape
    r, p, n = pressure_profile(snap["pz"], shape, tuple(snap["ball_xyz"][:2]))
    assert np.nansum(p * n) * images == pytest.approx(FN, rel=1e-6), "the bins hold every node"
