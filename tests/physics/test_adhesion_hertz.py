"""Hertz: a frictionless, non-adhesive rigid ball (R = 80) on the isotropic block (central, k2 = k1).

The block's E* = E/(1 - nu^2) = 2.5/(15/16) = 8/3 (lattice units). A block of thickness h on a
fixed base is stiffer than the half-space: measured F/F_Hertz grows about linearly with a/h
(a = sqrt(R d) the contact radius). The test runs the blocks 64 x 64 x 16 up to 256 x 256 x 128
at d = 1 and d = 4, each as the quarter under the ball between two mirror planes
(``lattice.symmetry = 'xy'``, which gives the whole block's force exactly: see
``tests/test_adhesion_simulate.py``). It checks that F/F_Hertz falls towards 1 as the block grows,
that the largest block meets Hertz within the issue's 10 % at both ends of 1 <= d <= 4, and
compares each block with Hertz for an elastic layer of its thickness bonded to a rigid base
(Dimitriadis et al. 2002, :func:`contactlab.theory.bonded_layer_hertz_factor`, nu = 1/4), so that the
departure from Hertz on the smaller blocks is shown to be their finite thickness.

The runs are :func:`adhesion.hertz.indent` (its docstring defines d), in float32 (``run.precision``:
the same force in 0.55 of the time; :func:`test_the_blocks_force_does_not_depend_on_the_precision`
runs one block in both).
"""

from __future__ import annotations

import pytest

from adhesion.hertz import indent
from contactlab.theory import bonded_layer_hertz_factor

pytestmark = pytest.mark.slow  # about 2.5 min of one core, most of it the 256 x 256 x 128 block

SIZES = ((64, 16), (64, 32), (96, 48), (128, 64), (256, 128))
DEPTHS = (1.0, 4.0)


@pytest.fixture(scope="module")
def runs():
    return {(nz, d): indent(nx, nz, d, precision="float32") for nx, nz in SIZES for d in DEPTHS}


def test_the_blocks_force_does_not_depend_on_the_precision(runs):
    """96 x 96 x 48 at d = 4 (the largest strains of the sequence) in float64: F within 1e-5 of the
    float32 run the sequence uses."""
    f64 = indent(96, 48, 4.0, precision="float64")
    f32 = runs[(48, 4.0)]
    print(f"96 x 96 x 48, d = 4: F = {f64['F']:.6f} (float64), {f32['F']:.6f} (float32)")
    assert f32["F"] == pytest.approx(f64["F"], rel=1e-5)
    assert f32["ratio"] == pytest.approx(f64["ratio"], rel=1e-5)


@pytest.mark.parametrize("d", DEPTHS)
def test_hertz_approached_as_the_block_grows(runs, d):
    """F/F_Hertz falls with every larger block (measured at d = 1: 1.29, 1.18, 1.13, 1.057 for
    h = 32, 48, 64, 128), and the line in a/h through the two largest blocks extrapolates to
    Hertz within 10 % at a/h -> 0 (the base's stiffening is linear in a/h)."""
    seq = [runs[(nz, d)] for _, nz in SIZES]
    r = [s["ratio"] for s in seq]
    print(f"F/F_Hertz at d = {d:g} for h =", [s["nz"] for s in seq], [f"{x:.3f}" for x in r])
    for s in seq:
        assert s["settled"] < 5e-3, f"h = {s['nz']} not relaxed"
        assert abs(s["d"] - d) < 0.2  # the penetration is the drive depth up to the compliance of the drive and wall
    assert all(a > b for a, b in zip(r, r[1:], strict=False)) and r[-1] > 1.0, r
    x1, x2 = seq[-2]["a"] / seq[-2]["nz"], seq[-1]["a"] / seq[-1]["nz"]
    r_inf = r[-1] - (r[-2] - r[-1]) / (x1 - x2) * x2
    print(f"extrapolated to a/h -> 0: F/F_Hertz = {r_inf:.3f}")
    assert abs(r_inf - 1.0) < 0.10, f"extrapolated F/F_Hertz = {r_inf:.3f}"


@pytest.mark.parametrize("d", DEPTHS)
def test_hertz_within_10_percent_on_the_largest_block(runs, d):
    """The issue's 10 % for 1 <= d <= 4, at both ends, on 256 x 256 x 128 (F/F_Hertz grows with d:
    measured 1.057 at d = 1, 1.075 at d = 2, 1.096 at d = 4)."""
    r = runs[(128, d)]["ratio"]
    print(f"256 x 256 x 128, d = {d:g}: F/F_Hertz = {r:.4f}")
    assert abs(r - 1.0) < 0.10


def test_bonded_layer_factor_is_the_published_incompressible_series():
    """Dimitriadis et al. (2002) eq. (13), nu = 1/2: 1 + 1.133 chi + 1.283 chi^2 + 0.769 chi^3 + 0.0975 chi^4."""
    for chi in (0.0, 0.1, 0.3, 0.6, 1.0):
        published = 1 + 1.133 * chi + 1.283 * chi**2 + 0.769 * chi**3 + 0.0975 * chi**4
        assert bonded_layer_hertz_factor(chi, 0.5) == pytest.approx(published, rel=5e-4)


@pytest.mark.parametrize(
    ("nz", "d", "tol"),
    [(32, 1.0, 0.03), (48, 1.0, 0.03), (64, 1.0, 0.03), (128, 1.0, 0.03), (48, 4.0, 0.10), (128, 4.0, 0.10)],
)
def test_hertz_for_a_bonded_layer_of_the_block_thickness(runs, nz, d, tol):
    """F against Hertz times the bonded-layer factor at chi = a/h. Measured: 0.976, 0.984, 0.986,
    0.990 at d = 1 (h = 32, 48, 64, 128); 0.934 and 0.965 at d = 4 (h = 48, 128; chi = 0.38,
    0.14; the open sides at nx/2 = h also soften the block). Tolerances: 3 % at d = 1, the
    issue's 10 % at d = 4."""
    r = runs[(nz, d)]
    print(
        f"h = {nz}, d = {d:g}: chi = {r['a'] / nz:.3f}, F/F_Hertz = {r['ratio']:.3f}, "
        f"F/(F_Hertz x layer factor) = {r['layer_ratio']:.3f}"
    )
    assert abs(r["layer_ratio"] - 1.0) < tol
