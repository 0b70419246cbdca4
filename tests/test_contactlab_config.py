"""The configuration machinery: one key definition gives loading, validation, TOML and help."""

from __future__ import annotations

import tomllib
from pathlib import Path

import pytest

from contactlab.config import Key, Schema, parse_override, toml_value
from contactlab.errors import InputError


def _check_depth(cfg):
    if cfg.geometry.thickness >= cfg.geometry.depth:
        raise InputError(f"geometry.thickness = {cfg.geometry.thickness}: must be below geometry.depth")


SCHEMA = Schema(
    "toy",
    [
        Key("geometry", "depth", "float", 500.0, "depth of the strip", "mm", low=0.0, low_open=True),
        Key("geometry", "thickness", "float", 10.0, "layer thickness", "mm", low=0.0),
        Key("geometry", "shape", "str", "flat", "indenter shape", choices=("flat", "sphere")),
        Key("mesh", "cells", "int", 8, "cells per direction", low=1, high=1000),
        Key("mesh", "graded", "bool", True, "grade towards the edge"),
        Key("time", "outputs", "floats", (0.0, 60.0), "output times", "s", low=0.0),
        Key(
            "material",
            "prony",
            "records",
            ({"C": 528.0, "tau": 5.278},),
            "Maxwell arms",
            fields=(
                Key("", "C", "float", 0.0, "modulus", "MPa", low=0.0, low_open=True),
                Key("", "tau", "float", 0.0, "relaxation time", "s", low=0.0, low_open=True),
            ),
        ),
    ],
    checks=[_check_depth],
)


def test_defaults_are_typed():
    cfg = SCHEMA.defaults()
    assert cfg.geometry.depth == 500.0 and isinstance(cfg.mesh.cells, int)
    assert cfg.time.outputs == (0.0, 60.0)
    assert cfg.material.prony == ({"C": 528.0, "tau": 5.278},)


def test_commented_toml_round_trips(tmp_path: Path):
    text = SCHEMA.to_toml()
    assert "# depth of the strip [mm]" in text
    path = tmp_path / "toy.toml"
    path.write_text(text)
    assert SCHEMA.load(path) == SCHEMA.defaults()
    assert tomllib.loads(text) == SCHEMA.defaults().to_dict()


def test_set_overrides_are_typed_and_round_trip(tmp_path: Path):
    cfg = SCHEMA.load(None, ["mesh.cells=16", "geometry.shape=sphere", "time.outputs=[0, 5, 60]"])
    assert cfg.mesh.cells == 16 and cfg.geometry.shape == "sphere" and cfg.time.outputs == (0.0, 5.0, 60.0)
    path = tmp_path / "saved.toml"
    path.write_text(cfg.to_toml())
    assert SCHEMA.load(path) == cfg
    again = SCHEMA.load(path, ["mesh.graded=false"])
    assert again.mesh.graded is False and again.mesh.cells == 16


def test_unknown_key_names_file_key_and_closest(tmp_path: Path):
    path = tmp_path / "bad.toml"
    path.write_text("[geometry]\ndepht = 3.0\n")
    with pytest.raises(InputError) as err:
        SCHEMA.load(path)
    msg = str(err.value)
    assert str(path) in msg and "geometry.depht" in msg and "geometry.depth" in msg


def test_unknown_section_suggests_a_key():
    with pytest.raises(InputError, match="did you mean"):
        SCHEMA.load(None, ["mesg.cells=3"])


@pytest.mark.parametrize(
    ("item", "fragment"),
    [
        ("geometry.depth=0", "(0, inf)"),
        ("mesh.cells=0", "[1, 1000]"),
        ("mesh.cells=2.5", "an integer"),
        ("geometry.shape=cone", "'flat', 'sphere'"),
        ("mesh.graded=3", "true or false"),
        ("time.outputs=[-1]", "list of numbers"),
        ("geometry.depth=nan", "a number"),
    ],
)
def test_bad_values_name_key_value_and_allowed(item: str, fragment: str):
    with pytest.raises(InputError) as err:
        SCHEMA.load(None, [item])
    key = item.split("=")[0]
    assert key in str(err.value) and fragment in str(err.value)


def test_records_fields_are_validated():
    with pytest.raises(InputError, match=r"prony\[0\].*tau"):
        SCHEMA.load(None, ["material.prony=[{C = 1.0, tau = -2.0}]"])
    with pytest.raises(InputError, match="unknown field 'T'"):
        SCHEMA.load(None, ["material.prony=[{C = 1.0, T = 2.0}]"])
    with pytest.raises(InputError, match="lacks field 'tau'"):
        SCHEMA.load(None, ["material.prony=[{C = 1.0}]"])


def test_cross_key_check_names_the_source():
    with pytest.raises(InputError, match=r"--set: geometry.thickness = 600.0"):
        SCHEMA.load(None, ["geometry.thickness=600"])


def test_bad_toml_and_missing_file(tmp_path: Path):
    bad = tmp_path / "x.toml"
    bad.write_text("[geometry\n")
    with pytest.raises(InputError, match="not valid TOML"):
        SCHEMA.load(bad)
    with pytest.raises(InputError, match="cannot read"):
        SCHEMA.load(tmp_path / "missing.toml")


def test_replace_validates():
    cfg = SCHEMA.defaults().replace({"mesh.cells": 4})
    assert cfg.mesh.cells == 4
    with pytest.raises(InputError):
        SCHEMA.defaults().replace({"mesh.cells": -4})
    with pytest.raises(AttributeError):
        cfg.mesh.cells = 3


def test_override_parsing_and_toml_values():
    assert parse_override("a.b=1e3") == ("a.b", 1000.0)
    assert parse_override("a.b = hello") == ("a.b", "hello")
    with pytest.raises(InputError):
        parse_override("a.b")
    assert toml_value({"C": 1.0, "s": 'x"y'}) == '{ C = 1.0, s = "x\\"y" }'


def test_help_text_lists_every_key():
    text = SCHEMA.help_text()
    for k in SCHEMA.keys:
        assert k.path in text


@pytest.mark.parametrize("value", ["inf", "-inf", "nan", "[0.0, inf]"])
def test_finite_means_finite(value):
    """A range written (0, inf) holds every finite number: inf and nan are refused with the key."""
    schema = Schema(
        "t",
        [
            Key("a", "x", "float", 1.0, "a length", low=0.0, low_open=True),
            Key("a", "xs", "floats", (0.0,), "times", low=0.0),
        ],
    )
    key = "a.xs" if value.startswith("[") else "a.x"
    with pytest.raises(InputError, match=key.replace(".", r"\.")):
        schema.load(None, [f"{key}={value}"])


def test_a_config_pickles_with_its_sections():
    """The slide command hands its configuration to a forked child (contactlab.forked.Standby)."""
    import pickle

    from adhesion import default_config

    cfg = default_config().replace({"lattice.nx": 300})
    back = pickle.loads(pickle.dumps(cfg))
    assert back.to_dict() == cfg.to_dict() and back.lattice.nx == 300
    with pytest.raises(AttributeError, match="no key"):
        _ = back.lattice.no_such_key
