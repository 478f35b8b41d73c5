"""Sparse assembly of the FE stiffness with a fixed pattern (solver B, :mod:`vppdic.models.fe`).

The mesh, and so where the element matrices land in the global stiffness ``K`` and in the
reduced stiffness ``Kzz = T^T K T`` of the free coordinates (``T``: the constraints of the
rollers and the load line, :func:`vppdic.models.fe_mesh.constraints`), do not change during a
solve; only the values do. Both patterns are therefore built once: ``K``'s data is the sum of
the element entries that fall on each of its nonzeros (one ``bincount``), and ``Kzz``'s data is
a fixed linear map of ``K``'s (``Kzz_ab = sum_ij T_ia K_ij T_jb``, one sparse matrix-vector
product). This replaces, per Newton iteration, a COO-to-CSR conversion with sorting and
duplicate summation, two sparse matrix products and a CSR-to-CSC conversion.
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp


def _indptr(rows: np.ndarray, n: int) -> np.ndarray:
    return np.concatenate([[0], np.cumsum(np.bincount(rows, minlength=n))]).astype(np.int32)


def _expand(owner: np.ndarray, T: sp.csr_matrix, row_of_owner: np.ndarray):
    """For each ``owner`` item, one copy per nonzero of row ``row_of_owner`` of ``T``:
    (index of the owner item, column of T, value of T)."""
    count = np.diff(T.indptr)[row_of_owner]
    item = np.repeat(np.arange(owner.size), count)
    first = np.repeat(np.cumsum(count) - count, count)
    pos = np.repeat(T.indptr[row_of_owner], count) + (np.arange(item.size) - first)
    return item, T.indices[pos], T.data[pos]


class FixedPattern:
    """Global and reduced stiffness of one mesh and constraint set.

    ``rows, cols``: the global row and column of every element-matrix entry, in the order of
    the flattened element matrices; ``ndof``: size of ``K``; ``T``: ``(ndof, nz)`` constraint
    map, ``U = U_0 + T z``.
    """

    def __init__(self, rows: np.ndarray, cols: np.ndarray, ndof: int, T: sp.spmatrix):
        key = np.asarray(rows, np.int64) * ndof + np.asarray(cols, np.int64)
        unique, self.scatter = np.unique(key, return_inverse=True)
        self.nnz = unique.size
        r, c = np.divmod(unique, ndof)  # sorted by row, then column: CSR order
        self.shape = (ndof, ndof)
        self.k_indices = c.astype(np.int32)
        self.k_indptr = _indptr(r, ndof)
        Tc = sp.csr_matrix(T)
        Tc.sort_indices()
        nz = Tc.shape[1]
        # every K entry (r, c) feeds T[r, a] T[c, b] into Kzz[a, b]
        e1, a, ta = _expand(unique, Tc, r)
        e2, b, tb = _expand(e1, Tc, c[e1])
        src, coef = e1[e2], ta[e2] * tb
        zkey = b.astype(np.int64) * nz + a[e2]  # column-major: CSC order
        zunique, zpos = np.unique(zkey, return_inverse=True)
        self.M = sp.csr_matrix((coef, (zpos, src)), shape=(zunique.size, self.nnz))
        zb, za = np.divmod(zunique, nz)
        self.z_shape = (nz, nz)
        self.z_indices = za.astype(np.int32)
        self.z_indptr = _indptr(zb, nz)

    def global_matrix(self, entries: np.ndarray) -> sp.csr_matrix:
        """``K`` (CSR, sorted, no duplicates) from the flattened element-matrix entries."""
        data = np.bincount(self.scatter, weights=np.ravel(entries), minlength=self.nnz)
        return sp.csr_matrix((data, self.k_indices, self.k_indptr), shape=self.shape)

    def reduced(self, K: sp.csr_matrix) -> sp.csc_matrix:
        """``T^T K T`` (CSC, for SuperLU) of a ``K`` from :meth:`global_matrix`."""
        same = K.shape == self.shape and K.nnz == self.nnz and (
            np.shares_memory(K.indices, self.k_indices)
            or np.array_equal(K.indices, self.k_indices))
        if not same:
            raise ValueError("reduced(): K must come from global_matrix() of this pattern")
        return sp.csc_matrix((self.M @ K.data, self.z_indices, self.z_indptr), shape=self.z_shape)
