"""adhesion.pressure: the binned profiles recover synthetic fields of known shape."""

from __future__ import annotations

import numpy as np
import pytest

from adhesion.pressure import (
    axis_distance,
    binned_profile,
    contact_half_width,
    pressure_from_force,
    pressure_profile,
    total_force,
)


def _hertz(r: np.ndarray, a: float, p0: float) -> np.ndarray:
    return p0 * np.sqrt(np.clip(1.0 - (r / a) ** 2, 0.0, None))


def test_radial_profile_recovers_a_hertzian_field_about_an_off_grid_centre():
    """p(r) = p0 sqrt(1 - r^2/a^2) sampled on a 96 x 80 grid about (40.3, 37.7): in every bin
    of 1 a inside 0.8 a the mean pressure equals the field at the bin's mean radius within 0.5 %
    of p0 (the field's curvature over a bin), and the counts are the annuli's node counts."""
    a, p0, centre = 25.0, 0.3, (40.3, 37.7)
    r = axis_distance("sphere", 96, 80, centre)
    pz = _hertz(r, a, p0)
    rb, pb, n = pressure_profile(pz, "sphere", centre, width=1.0, r_max=30.0)
    inside = rb < 0.8 * a
    assert inside.sum() >= 19
    assert np.max(np.abs(pb[inside] - _hertz(rb[inside], a, p0))) < 0.005 * p0
    assert np.all(pb[(rb > a + 1) & np.isfinite(pb)] == 0.0)
    assert n.sum() == np.count_nonzero(r < 30.0)
    ring = n[10] / (np.pi * (11**2 - 10**2))
    assert ring == pytest.approx(1.0, abs=0.1), "one node per a^2"


def test_line_profile_along_x_recovers_a_line_contact_and_its_half_width():
    """The cylinder's p(x): rows alike, the profile folded about X; contact_half_width gives a
    from the second moment (Hertz <x^2>_p = a^2/4) within 1 % on a 1-a grid at a = 20."""
    a, p0, X = 20.0, 0.2, 31.5
    x = axis_distance("cylinder", 64, 6, (X, 123.0))
    assert np.all(x == x[0]), "no dependence on y"
    pz = _hertz(x, a, p0)
    xb, pb, n = pressure_profile(pz, "cylinder", (X, 0.0), width=1.0)
    assert np.all(n[:20] == 2 * 6), "two nodes a row in each bin, both sides"
    assert np.allclose(pb[:16], _hertz(xb[:16], a, p0), atol=0.005 * p0)
    assert contact_half_width(x[0], pz[0]) == pytest.approx(a, rel=0.01)
    F = total_force(pz)
    assert F / 6 == pytest.approx(np.pi * a * p0 / 2, rel=0.01), "the Hertzian load per length"


def test_deformed_positions_total_force_images_and_bad_input():
    """Positions other than the rest ones are used as given; a mirror image multiplies the total;
    edges and shapes that are not allowed are refused."""
    pz = np.ones((3, 4))
    ux = np.full((3, 4), 0.5)
    y, x = np.mgrid[0:3, 0:4].astype(float)
    d = axis_distance("cylinder", 4, 3, (0.0, 0.0), positions=(x + ux, y))
    assert np.all(d[:, 0] == 0.5)
    assert total_force(pz, images=4) == 48.0
    assert pressure_from_force(np.array([2.0]), a=2.0)[0] == 0.5
    r, p, n = binned_profile([1.0, 3.0, np.nan], [0.2, 0.7, 0.1], [0.0, 1.0])
    assert n[0] == 2 and p[0] == 2.0 and r[0] == pytest.approx(0.45)
    with pytest.raises(ValueError):
        binned_profile(pz, pz, [1.0, 0.0])
    with pytest.raises(ValueError):
        axis_distance("cone", 4, 3, (0.0, 0.0))
    with pytest.raises(ValueError):
        pressure_profile(np.ones(4), "sphere", (0.0, 0.0))
    assert np.isnan(contact_half_width([0.0], [0.0]))
