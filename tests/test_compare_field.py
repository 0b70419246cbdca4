"""The lattice's pressure field from a snapshot against the kernel's own node forces."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from adhesion.units import units_for
from contactlab.compare.problem import Case, lattice_run
from contactlab.compare.runs import lattice_curves, read_lattice_run
from contactlab.compare.sphere_block import block_indentation_config


@pytest.fixture(scope="module")
def small_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    case = Case("small", 20.0, 32, 8, (1.0,))
    return lattice_run(block_indentation_config(case, 1.0), tmp_path_factory.mktemp("lat") / "run", quiet=True)


def test_pressure_from_positions_is_the_kernels_node_force(small_run: Path) -> None:
    from contactlab.compare.field import surface_field

    run = read_lattice_run(small_run)
    ts = run.timeseries
    row = ts[ts["step"] == int(run.snapshot["step"])].iloc[0]
    fld = surface_field(run.config, run.snapshot, (row["X"], row["Y"], row["Z"]))
    fz = run.snapshot["fz_local"].astype(float)
    # the snapshot holds float32 positions and forces: agreement to their precision
    assert np.abs(fld.pressure - fz).max() < 1e-4 * fz.max()
    assert fld.force == pytest.approx(float(row["FN"]), rel=1e-4)


def test_lattice_curves_in_physical_units(small_run: Path) -> None:
    run = read_lattice_run(small_run)
    lat1 = lattice_curves(run, units_for(run.config, 1.0, 2.5))  # the identity mapping (E_lat = 2.5)
    lat2 = lattice_curves(run, units_for(run.config, 0.1, 1.0))
    assert lat2.depth_mm[0] == pytest.approx(0.1 * lat1.depth_mm[0])
    assert lat2.force_N[0] == pytest.approx(lat1.force_N[0] * 0.01 / 2.5)
    assert lat2.profiles[0].pressure_MPa[0] == pytest.approx(lat1.profiles[0].pressure_MPa[0] / 2.5)
    assert 0.9 < lat1.depth_mm[0] < 1.2  # the drive's depth 1, less the spring's give, plus the wall's gap
    assert lat1.radius_mm[0] > 0
