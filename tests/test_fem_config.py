"""The indent schema: the documented keys and defaults (docs/fem_indent.md), and bad input named
with its allowed range."""

from __future__ import annotations

import pytest

from contactlab.errors import InputError
from fem_indent.config import SCHEMA, default_config, schema

CONTRACT = {
    "geometry.mode": "plane-strain",
    "geometry.half_width": 500.0,
    "geometry.depth": 500.0,
    "geometry.indenter": "flat",
    "geometry.indenter_half_width": 200.0,
    "geometry.indenter_radius": 0.0,
    "geometry.layer_thickness": 10.0,
    "geometry.right_boundary": "free",
    "mesh.refinement": 1.0,
    "layer.E": 7212.0,
    "layer.nu": 0.3,
    "substrate.C_inf": 1876.0,
    "substrate.nu": 0.33,
    "substrate.prony": ({"C": 528.0, "tau": 5.278},),
    "contact.mu": 0.3,
    "contact.eps": 0.75,
    "load.force": 10500.0,
    "load.history": "step",
    "load.control": "force",
    "load.penetration_history": "ramp",
    "load.penetration": 1.0,
    "load.penetration_rate": 0.001,
    "load.penetration_final": 0.0,
    "time.end": 60.0,
    "time.dt": 0.5,
    "time.output_times": (0.0, 60.0),
}


def test_defaults_are_the_contract_and_the_seed_case():
    cfg = default_config()
    for path, value in CONTRACT.items():
        assert cfg.get(path) == value, path
    assert schema() is SCHEMA
    # the layer is 3 x (C_inf + C1), as in the seed
    assert cfg.layer.E == pytest.approx(3 * (cfg.substrate.C_inf + cfg.substrate.prony[0]["C"]))
    # every key documented with its allowed range
    for k in SCHEMA.keys:
        assert k.doc and k.allowed()


@pytest.mark.parametrize(
    "override, key, allowed",
    [
        ("substrate.nu=0.5", "substrate.nu", "(-1, 0.5)"),
        ("layer.nu=-1", "layer.nu", "(-1, 0.5)"),
        ("layer.E=0", "layer.E", "(0, inf)"),
        ("substrate.C_inf=-5", "substrate.C_inf", "(0, inf)"),
        ("substrate.prony=[{C=528.0, tau=0.0}]", "tau", "(0, inf)"),
        ("substrate.prony=[{C=0.0, tau=5.0}]", "C", "(0, inf)"),
        ("geometry.layer_thickness=500", "geometry.layer_thickness", "[0, 500)"),
        ("geometry.indenter_half_width=500", "geometry.indenter_half_width", "(0, 500)"),
        ("time.dt=0", "time.dt", "(0, inf)"),
        ("time.output_times=[0, 61]", "time.output_times", "[0, 60]"),
        ("time.output_times=[-1]", "time.output_times", "[0, inf)"),
        ('load.control="depth"', "load.control", "'force', 'penetration'"),
        ('load.penetration_history="sine"', "load.penetration_history", "'ramp-unload'"),
        ("load.penetration=0", "load.penetration", "(0, inf)"),
        ("load.penetration_rate=-1", "load.penetration_rate", "(0, inf)"),
    ],
)
def test_bad_input_names_the_key_and_the_allowed_range(override, key, allowed):
    with pytest.raises(InputError) as exc:
        SCHEMA.load(None, [override])
    msg = str(exc.value)
    assert key in msg and allowed in msg, msg


def test_cross_checks_for_curved_indenters():
    with pytest.raises(InputError, match="indenter_radius"):
        SCHEMA.load(None, ['geometry.indenter="cylinder"'])
    with pytest.raises(InputError, match="axisymmetric"):
        SCHEMA.load(None, ['geometry.indenter="sphere"', "geometry.indenter_radius=100"])
    cfg = SCHEMA.load(
        None, ['geometry.mode="axisymmetric"', 'geometry.indenter="sphere"', "geometry.indenter_radius=1e3"]
    )
    assert cfg.geometry.indenter == "sphere"


def test_penetration_final_must_be_above_the_largest_penetration():
    with pytest.raises(InputError, match=r"load.penetration_final = 2: must be < load.penetration = 1 mm"):
        SCHEMA.load(None, ['load.control="penetration"', "load.penetration_final=2"])
    cfg = SCHEMA.load(None, ['load.control="penetration"', "load.penetration_final=-0.5"])
    assert cfg.load.penetration_final == -0.5
