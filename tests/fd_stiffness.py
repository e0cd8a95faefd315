"""Shared by the element-matrix tests: the stiffness of exact element forces by differences."""

import numpy as np


def central_difference_stiffness(forces, n=12, h=1e-6):
    """K = -dQ/dq of generalised forces ``forces(dq)`` (shape (n,)) by central differences.

    Second-order accurate: for a smooth force function and h = 1e-6 the error is far below
    the 1e-6 relative tolerance the tests use.
    """
    k = np.zeros((n, n))
    for j in range(n):
        dq = np.zeros(n)
        dq[j] = h
        k[:, j] = -(forces(dq) - forces(-dq)) / (2 * h)
    return k
