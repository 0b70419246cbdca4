"""Graded layered Q4 meshes and the nested-dissection ordering."""

from __future__ import annotations

import numpy as np

from fem_indent.mesh import geometric_sizes, layered_strip, nested_dissection


def test_seed_sized_mesh_with_layer_and_edge_node():
    m = layered_strip(500.0, 500.0, 10.0, 200.0, 1.0)
    assert m.n_elements == 1800, m.n_elements  # the seed: 1800 elements, 1879 nodes
    assert abs(m.n_nodes - 1879) < 20
    xt = m.nodes[m.top, 0]
    assert np.all(np.diff(xt) > 0) and np.any(xt == 200.0), "a top node at the indenter edge"
    assert np.isclose(m.nodes[:, 1].min(), -500.0) and np.isclose(m.nodes[:, 0].max(), 500.0)
    # layer elements are exactly those above y = -10
    yc = m.nodes[m.elements, 1].mean(axis=1)
    assert np.array_equal(m.material == 0, yc > -10.0)
    assert np.any(np.isclose(m.nodes[:, 1], -10.0)), "interface is a node row"
    # counter-clockwise elements (positive area)
    x, y = m.nodes[m.elements, 0], m.nodes[m.elements, 1]
    area = 0.5 * np.sum(x * np.roll(y, -1, axis=1) - np.roll(x, -1, axis=1) * y, axis=1)
    assert np.all(area > 0)
    assert np.isclose(area.sum(), 500.0 * 500.0)


def test_refinement_scales_elements_and_grading_is_finer_at_the_edge():
    m2 = layered_strip(500.0, 500.0, 10.0, 200.0, 2.0)
    assert m2.n_elements == 4 * 1800
    m = layered_strip(500.0, 500.0, 0.0, 200.0, 1.0, edge_ratio=0.35)
    xt = m.nodes[m.top, 0]
    h = np.diff(xt)
    k = int(np.flatnonzero(xt == 200.0)[0])
    assert h[k - 1] < h[0] and h[k] < h[-1]
    s = geometric_sizes(100.0, 10, 2.0)
    assert np.isclose(s.sum(), 100.0) and np.isclose(s[0], 2.0) and np.all(np.diff(s) > 0)


def test_nested_dissection_is_a_permutation_with_chosen_nodes_last():
    last = np.array([0, 1, 2, 3])
    order = nested_dissection(37, 21, last=last)
    assert np.array_equal(np.sort(order), np.arange(37 * 21))
    assert np.array_equal(order[-4:], last)
