"""The fixed-pattern FE assembly (vppdic.models.fe_assembly) against dense sums."""
import numpy as np
import pytest
import scipy.sparse as sp

from vppdic.models.fe_assembly import FixedPattern
from vppdic.models.fe_mesh import Mesh, constraints


def _dense_sum(rows, cols, values, n):
    K = np.zeros((n, n))
    np.add.at(K, (rows, cols), values)
    return K


def test_random_pattern_equals_dense_sums():
    rng = np.random.default_rng(0)
    n, nz, m = 40, 25, 900  # many repeated (row, col) pairs, like shared element nodes
    rows, cols = rng.integers(0, n, m), rng.integers(0, n, m)
    T = sp.random(n, nz, density=0.06, random_state=2, format="csr") + sp.eye(n, nz, format="csr")
    pattern = FixedPattern(rows, cols, n, T)
    for seed in range(3):  # one pattern, new values each time (Newton iterations)
        values = np.random.default_rng(seed).normal(size=m)
        K = pattern.global_matrix(values)
        dense = _dense_sum(rows, cols, values, n)
        np.testing.assert_allclose(K.toarray(), dense, rtol=0, atol=1e-13)
        assert K.has_sorted_indices and K.nnz == np.unique(rows * n + cols).size
        Z = pattern.reduced(K)
        Td = T.toarray()
        np.testing.assert_allclose(Z.toarray(), Td.T @ dense @ Td, rtol=0, atol=1e-12)
        assert sp.isspmatrix_csc(Z) and Z.has_sorted_indices


def test_beam_mesh_with_its_constraints():
    # the real constraint map of a coarse beam mesh (rollers and load line), symmetric element
    # matrices: the reduced matrix is symmetric and equals T^T K T
    mesh = Mesh(half_length=290.0, height=40.0, x_load=120.0, x_support=240.0, h=10.0)
    T, _g, _load, _sup = constraints(mesh, 120.0, 240.0, 40.0, "node", 6.0)
    ne = mesh.elems.shape[0]
    dofs = np.stack([2 * mesh.elems, 2 * mesh.elems + 1], axis=2).reshape(ne, 8)
    rng = np.random.default_rng(1)
    a = rng.normal(size=(ne, 8, 8))
    ke = a @ a.transpose(0, 2, 1)
    rows, cols = np.repeat(dofs, 8, axis=1).ravel(), np.tile(dofs, (1, 8)).ravel()
    pattern = FixedPattern(rows, cols, mesh.ndof, T)
    K = pattern.global_matrix(ke)
    ref = sp.csr_matrix((ke.ravel(), (rows, cols)), shape=(mesh.ndof,) * 2)
    np.testing.assert_allclose(K.toarray(), ref.toarray(), rtol=0, atol=1e-12)
    Z = pattern.reduced(K).toarray()
    np.testing.assert_allclose(Z, (T.T @ ref @ T).toarray(), rtol=0, atol=1e-11)
    np.testing.assert_allclose(Z, Z.T, rtol=0, atol=1e-11)


def test_reduced_refuses_a_matrix_of_another_pattern():
    T = sp.eye(4, format="csr")
    pattern = FixedPattern(np.array([0, 1, 2]), np.array([0, 1, 3]), 4, T)
    with pytest.raises(ValueError, match="global_matrix"):
        pattern.reduced(sp.eye(4, format="csr"))
