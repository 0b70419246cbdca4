"""Split triangular solves and the trailing Schur complement against scipy on a small FE matrix."""

from __future__ import annotations

import numpy as np
import scipy.sparse.linalg as spla

from fem_indent import default_config
from fem_indent.linalg import TrailingLU
from fem_indent.solver import IndentModel


def test_trailing_lu_solves_and_flexibility():
    m = IndentModel(default_config().replace({"mesh.refinement": 0.5}))
    K = (m.K_layer + 2000.0 * m.K_sub).tocsr()[m.perm][:, m.perm].tocsc()
    n_c = m.trail.size
    lu = TrailingLU(K, n_c)
    f = np.random.default_rng(0).normal(size=K.shape[0])
    ref = spla.spsolve(K, f)
    assert np.allclose(lu.solve(f), ref, rtol=1e-10, atol=1e-12 * np.abs(ref).max())
    y = lu.forward(f)
    assert np.allclose(lu.trailing_solution(y), ref[-n_c:], rtol=1e-10, atol=1e-12 * np.abs(ref).max())
    # a force on the trailing dofs enters through L_cc only
    df = np.random.default_rng(1).normal(size=n_c)
    lu.add_trailing_force(y, df)
    g = f.copy()
    g[-n_c:] += df
    assert np.allclose(lu.backward(y), spla.spsolve(K, g), rtol=1e-9, atol=1e-12 * np.abs(ref).max())
    E = np.zeros((K.shape[0], n_c))
    E[np.arange(K.shape[0] - n_c, K.shape[0]), np.arange(n_c)] = 1.0
    G_ref = spla.spsolve(K, E)[-n_c:]
    assert np.allclose(lu.flexibility(), G_ref, rtol=1e-9, atol=1e-12 * np.abs(G_ref).max())
