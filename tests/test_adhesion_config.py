"""The [slide] schema: defaults valid, every key documented, bad input named with what is allowed."""

from __future__ import annotations

import pytest

from adhesion.config import schema
from contactlab.errors import InputError


def load(*over):
    return schema().load(None, list(over))


def test_defaults_valid_and_documented():
    s = schema()
    cfg = s.defaults()
    assert cfg.lattice.k2 == 0.5 * cfg.lattice.k1
    for k in s.keys:
        assert k.doc, k.path
    for name in (
        "geometry",
        "nx",
        "ny",
        "nz",
        "k1",
        "k2",
        "springs",
        "foundation",
        "mass",
        "damping",
        "temperature",
        "sides",
    ):
        s.key(f"lattice.{name}", "test")
    for name in (
        "radius",
        "mass",
        "drive_stiffness",
        "repulsion_energy",
        "repulsion_length",
        "adhesion_energy",
        "adhesion_length",
        "attach_distance",
        "detach_force",
        "work_of_adhesion",
        "interaction_range",
    ):
        s.key(f"ball.{name}", "test")
    for name in ("indentation", "approach_time", "hold_time", "velocity", "slide_distance", "return", "pull_off"):
        s.key(f"protocol.{name}", "test")
    for name in ("dt", "sample_every", "snapshot_every", "seed", "precision", "checkpoint_every", "movie"):
        s.key(f"run.{name}", "test")
    text = s.to_toml()
    assert "[lattice]" in text and "[run]" in text


def test_dt_above_stability_limit_says_the_limit():
    with pytest.raises(InputError, match=r"run.dt = 0.8.*stability limit.*<= 0.63"):
        load("run.dt=0.8")
    load("run.dt=0.6")


@pytest.mark.parametrize(
    "key",
    [
        "lattice.k1",
        "lattice.k2",
        "lattice.mass",
        "lattice.damping",
        "ball.mass",
        "ball.drive_stiffness",
        "lattice.foundation",
    ],
)
def test_negative_stiffness_mass_damping(key):
    with pytest.raises(InputError, match=key.replace(".", r"\.") + r" = -1.0 is not allowed; expected a number in"):
        load(f"{key}=-1.0")


def test_ball_larger_than_lattice():
    with pytest.raises(InputError, match=r"ball.radius = 80.0: its footprint .* larger than the lattice"):
        load("lattice.nx=40", "lattice.ny=40")


def test_indentation_deeper_than_block():
    with pytest.raises(
        InputError, match=r"protocol.indentation = 5.0: deeper than the block; must be < lattice.nz = 4"
    ):
        load("lattice.geometry='block'", "lattice.nz=4", "protocol.indentation=5.0", "lattice.nx=200")


def test_slide_leaving_the_lattice():
    with pytest.raises(InputError, match=r"protocol.slide_distance = 190.0: the slide leaves the lattice.*must be <="):
        load("protocol.slide_distance=190.0")


def test_mirror_planes_need_open_or_fixed_sides_and_no_slide_across_them():
    with pytest.raises(InputError, match=r"lattice.symmetry = 'y': mirror planes need open or fixed sides"):
        load("lattice.symmetry='y'", "lattice.sides='periodic'", "lattice.ny=100")
    with pytest.raises(InputError, match=r"protocol.slide_distance = 40.0: lattice.symmetry = 'xy' has a mirror"):
        load("lattice.symmetry='xy'", "lattice.nx=100", "lattice.ny=100")
    # the half stands for a lattice twice as wide: 200 x 100 holds the default ball, 200 x 40 does not
    load("lattice.symmetry='y'", "lattice.ny=100")
    with pytest.raises(InputError, match=r"larger than the lattice \(mirrored whole\) \(200 x 40\).*lattice.ny >= "):
        load("lattice.symmetry='y'", "lattice.ny=20")


def test_unknown_key_and_bad_choice():
    with pytest.raises(InputError, match="did you mean 'lattice.springs'"):
        load("lattice.spring='central'")
    with pytest.raises(InputError, match="lattice.springs"):
        load("lattice.springs='hooke'")


def test_work_of_adhesion_conversion_gives_the_well_depth():
    from adhesion.ball import adhesion_energy_for_w, well_depth

    ua = adhesion_energy_for_w(0.05, 1.0, 0.1, 0.3)
    assert abs(well_depth(1.0, 0.1, ua, 0.3)[0] - 0.05) < 1e-10
    cfg = load("ball.work_of_adhesion=0.05")
    from adhesion.model import build_model

    assert abs(build_model(cfg).ua - ua) < 1e-12
