"""jbopt.newton.ReusedOrdering: an LU ordering computed once per sparsity pattern.

The reference is numpy's dense solve of the same small systems; the matrices are diagonally
dominant (condition number below 10), so both agree to a few units of round-off: 1e-12.
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sps

from jbopt.newton import COUNTERS, ReusedOrdering, _PermutedLU, factorise


def film_like(n_c=12, n_a=5, seed=0, shift=6.0):
    """A periodic 5-point stencil with random values: the film Jacobian's structure."""
    rng = np.random.default_rng(seed)
    n = n_c * n_a
    rows, cols = [], []
    for i in range(n_c):
        for j in range(n_a):
            k = i * n_a + j
            for di, dj in ((0, 0), (1, 0), (-1, 0), (0, 1), (0, -1)):
                jj = j + dj
                if 0 <= jj < n_a:
                    rows.append(k)
                    cols.append(((i + di) % n_c) * n_a + jj)
    vals = rng.uniform(-1, 1, len(rows))
    A = sps.csc_matrix((vals, (rows, cols)), shape=(n, n))
    return (A + shift * sps.identity(n)).tocsc()


def test_second_matrix_of_a_pattern_is_solved_in_the_kept_order():
    order = ReusedOrdering()
    A1, A2 = film_like(seed=1), film_like(seed=2)
    assert np.array_equal(A1.indices, A2.indices) and np.array_equal(A1.indptr, A2.indptr)
    b = np.random.default_rng(3).normal(size=(A1.shape[0], 2))  # two right-hand sides
    lu1 = order.factorise(A1)
    assert not isinstance(lu1, _PermutedLU)  # the first one orders the pattern
    lu2 = order.factorise(A2)
    assert isinstance(lu2, _PermutedLU)  # the second reuses that order
    for A, lu in ((A1, lu1), (A2, lu2)):
        x = lu.solve(b)
        ref = np.linalg.solve(A.toarray(), b)
        assert np.abs(x - ref).max() <= 1e-12 * np.abs(ref).max()
    x1 = lu2.solve(b[:, 0])  # a single right-hand side keeps its shape
    assert x1.shape == (A2.shape[0],)
    assert np.allclose(x1, np.linalg.solve(A2.toarray(), b[:, 0]), rtol=0, atol=1e-12)


def test_a_new_pattern_is_ordered_again():
    order = ReusedOrdering()
    order.factorise(film_like(12, 5, seed=1))
    other = film_like(16, 4, seed=4)
    lu = order.factorise(other)  # different shape: ordered anew, not permuted with the old perm
    assert not isinstance(lu, _PermutedLU)
    b = np.ones(other.shape[0])
    assert np.allclose(lu.solve(b), np.linalg.solve(other.toarray(), b), rtol=0, atol=1e-12)
    assert isinstance(order.factorise(film_like(16, 4, seed=5)), _PermutedLU)


def test_factorise_counts_reused_factorisations():
    COUNTERS.reset()
    order = ReusedOrdering()
    for seed in range(3):
        factorise(film_like(seed=seed), order)
    assert COUNTERS.calls["factorisation"] == 3
