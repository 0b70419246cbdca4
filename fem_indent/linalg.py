"""Sparse LU with the contact dofs eliminated last, and its split solves (numba kernels).

K (free dofs, SPD) is permuted by a nested-dissection order with the contact dofs at the end and
factored by SuperLU without further permutation (K = L U, L unit lower). Then:

- the contact flexibility G = (K^{-1})_cc is the inverse of the trailing Schur complement
  S = L_cc U_cc (no extra solves);
- a step needs one forward substitution y = L^{-1} f, the trailing part of K^{-1} f from the small
  dense U_cc, the contact forces added to y through L_cc, and one backward substitution: one solve
  per step in all.
"""

from __future__ import annotations

import numba as nb
import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from contactlab import numba_cache

numba_cache.install()  # processes that compile side by side (contactlab/numba_cache.py)


@nb.njit(cache=True)
def forward_unit_csc(indptr: np.ndarray, indices: np.ndarray, data: np.ndarray, y: np.ndarray) -> None:
    """In place y <- L^{-1} y for a unit lower-triangular L in CSC (diagonal entries ignored)."""
    n = y.shape[0]
    for j in range(n):
        yj = y[j]
        if yj != 0.0:
            for p in range(indptr[j], indptr[j + 1]):
                i = indices[p]
                if i > j:
                    y[i] -= data[p] * yj


@nb.njit(cache=True)
def backward_csc(indptr: np.ndarray, indices: np.ndarray, data: np.ndarray, diag: np.ndarray, x: np.ndarray) -> None:
    """In place x <- U^{-1} x for an upper-triangular U in CSC; diag[j] is the position of U_jj."""
    n = x.shape[0]
    for j in range(n - 1, -1, -1):
        xj = x[j] / data[diag[j]]
        x[j] = xj
        if xj != 0.0:
            for p in range(indptr[j], indptr[j + 1]):
                i = indices[p]
                if i < j:
                    x[i] -= data[p] * xj


class TrailingLU:
    """LU factors of a symmetric positive definite K whose last ``n_c`` rows/columns are kept for
    condensation. ``K`` must already be in elimination order (see module docstring)."""

    def __init__(self, K: sp.spmatrix, n_c: int) -> None:
        K = sp.csc_matrix(K)
        lu = spla.splu(K, permc_spec="NATURAL", diag_pivot_thresh=0.0, options={"SymmetricMode": True})
        n = K.shape[0]
        self.n, self.n_c = n, n_c
        if not (np.array_equal(lu.perm_c, np.arange(n)) and np.array_equal(lu.perm_r, np.arange(n))):
            raise np.linalg.LinAlgError("SuperLU permuted the matrix; the trailing block is not the contact block")
        L = lu.L.tocsc()
        U = lu.U.tocsc()
        del lu
        L.sort_indices()
        U.sort_indices()
        # int32 row indices: the solves stream the factors from memory, so smaller is faster
        self.L = (L.indptr.astype(np.int64), L.indices.astype(np.int32, copy=False), L.data)
        self.U = (U.indptr.astype(np.int64), U.indices.astype(np.int32, copy=False), U.data)
        # U is upper triangular with sorted rows: the diagonal is the last entry of each column
        self.Udiag = (U.indptr[1:] - 1).astype(np.int64)
        if not np.array_equal(U.indices[self.Udiag], np.arange(n)):
            raise np.linalg.LinAlgError("U has a missing diagonal entry")
        s = slice(n - n_c, n)
        self.Lcc = L[s, s].toarray()
        self.Ucc = U[s, s].toarray()
        self.nnz = int(L.nnz + U.nnz)

    def flexibility(self) -> np.ndarray:
        """(K^{-1})_cc = (L_cc U_cc)^{-1}, symmetric (n_c, n_c)."""
        G = np.linalg.inv(self.Lcc @ self.Ucc)
        return 0.5 * (G + G.T)

    def forward(self, f: np.ndarray) -> np.ndarray:
        y = np.array(f, dtype=float, copy=True)
        forward_unit_csc(*self.L, y)
        return y

    def trailing_solution(self, y: np.ndarray) -> np.ndarray:
        """The last n_c entries of U^{-1} y (= of K^{-1} f when y = L^{-1} f)."""
        return sla.solve_triangular(self.Ucc, y[self.n - self.n_c :], lower=False, check_finite=False)

    def add_trailing_force(self, y: np.ndarray, df: np.ndarray) -> None:
        """y += L^{-1} e_c df (a force on the trailing dofs only changes the trailing part of y)."""
        y[self.n - self.n_c :] += sla.solve_triangular(self.Lcc, df, lower=True, unit_diagonal=True, check_finite=False)

    def backward(self, y: np.ndarray) -> np.ndarray:
        x = np.array(y, dtype=float, copy=True)
        backward_csc(*self.U, self.Udiag, x)
        return x

    def solve(self, f: np.ndarray) -> np.ndarray:
        """K^{-1} f (in elimination order)."""
        return self.backward(self.forward(f))
