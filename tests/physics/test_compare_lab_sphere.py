"""The built-in lab-sphere on the default FE mesh (2 s): the finite layer is stiffer than Hertz,
the bonded-layer Hertz holds, and the sample experiment's contact exceeds the FE's."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from contactlab.compare.lab_sphere import lab_sphere


@pytest.fixture(scope="module")
def result(tmp_path_factory: pytest.TempPathFactory):
    return lab_sphere(Path(tmp_path_factory.mktemp("lab")), quiet=True, coarse=True)


def test_fe_exceeds_hertz_at_every_depth(result) -> None:
    assert result.summary["fe_exceeds_hertz"]
    assert 1.2 < result.summary["fe_over_hertz_at_1mm"] < 1.3  # measured 1.255


def test_fe_is_the_bonded_layer_hertz(result) -> None:
    assert result.summary["fe_over_bonded_layer_hertz_max"] < 0.02  # measured 1.4 % (0.78 % at refinement 2)


def test_the_experiments_contact_exceeds_the_fes(result) -> None:
    e = result.summary["experiment"]
    assert len(e["points"]) >= 2
    assert all(x > 0 for x in e["area_excess_over_fe"])


def test_half_space_jkr_recovers_the_samples_work_of_adhesion(result) -> None:
    e = result.summary["experiment"]
    w = np.array(e["w_jkr_half_space_N_per_mm"])
    assert np.all(np.abs(w / e["w_sample_truth_N_per_mm"] - 1) < 0.05)  # measured +1.3 %, +2.5 %
    # against the finite layer the same contact needs far less adhesion
    assert all(x < 0.5 * e["w_sample_truth_N_per_mm"] for x in e["w_jkr_fe_N_per_mm"])
