"""LAPACK dgeev and BLAS dgemm callable from numba (real arithmetic).

numba's own ``np.linalg.eigvals`` refuses real input with complex eigenvalues, and the
complex route (zgeev) costs twice as much; the monodromy eigenvalues are the inner
loop of every diagram, so scipy's LAPACK is bound directly.
"""

from __future__ import annotations

import llvmlite.binding
import numpy as np
from numba import njit, types
from numba.extending import get_cython_function_address

# Bound by symbol name rather than as a ctypes pointer, so that numba can cache the
# compiled kernels on disk: the symbol is re-registered at every import.
llvmlite.binding.add_symbol(
    "flapwing_dgeev", get_cython_function_address("scipy.linalg.cython_lapack", "dgeev")
)
_dgeev = types.ExternalFunction("flapwing_dgeev", types.void(*([types.voidptr] * 14)))


@njit(cache=True)
def workspace(n):
    """(matrix, wr, wi, work, unused vectors, ints, job) buffers for ``eigenvalues_into``.

    Parameters
    ----------
    n : int
        The matrix size.

    Returns
    -------
    tuple of ndarray
        Reusable buffers for one n (one set per thread: they are overwritten).
    """
    ints = np.empty(4, dtype=np.int32)  # n, leading dimension of the unused vectors, lwork, info
    ints[0] = n
    ints[1] = 1
    ints[2] = 8 * n
    ints[3] = 0
    job = np.full(1, 78, dtype=np.uint8)  # 'N': no eigenvectors
    return np.empty((n, n)), np.empty(n), np.empty(n), np.empty(8 * n), np.empty(1), ints, job


@njit(cache=True)
def eigenvalues_into(matrix, buffers):
    """Eigenvalues (wr, wi) of a real square matrix; returns LAPACK's info (0 = success).

    Parameters
    ----------
    matrix : ndarray, shape (n, n)
        Real, C-ordered; not modified (it is copied into the buffers).
    buffers : tuple
        From ``workspace(n)``; on return ``buffers[1]`` and ``buffers[2]`` hold the real
        and imaginary parts of the eigenvalues.

    Returns
    -------
    int
        dgeev's info: 0 on success.
    """
    column_major, wr, wi, work, vectors, ints, job = buffers
    n = matrix.shape[0]
    for i in range(n):
        for j in range(n):
            column_major[j, i] = matrix[i, j]  # C order of the transpose = Fortran order
    _dgeev(
        job.ctypes,
        job.ctypes,
        ints[0:1].ctypes,
        column_major.ctypes,
        ints[0:1].ctypes,
        wr.ctypes,
        wi.ctypes,
        vectors.ctypes,
        ints[1:2].ctypes,
        vectors.ctypes,
        ints[1:2].ctypes,
        work.ctypes,
        ints[2:3].ctypes,
        ints[3:4].ctypes,
    )
    return ints[3]


# dgemm, bound the same way: numba's own np.dot compiles slowly (its generic dispatch), and
# the adiabatic kernels need it per kick at large retained sizes.
llvmlite.binding.add_symbol(
    "flapwing_dgemm", get_cython_function_address("scipy.linalg.cython_blas", "dgemm")
)
_dgemm = types.ExternalFunction("flapwing_dgemm", types.void(*([types.voidptr] * 13)))


@njit(cache=True)
def multiply_add(alpha, a, b, beta, c):
    """c = alpha a b + beta c for C-ordered 2-d arrays (BLAS dgemm on the transposes).

    Parameters
    ----------
    alpha, beta : float
    a : ndarray, shape (m, k)
    b : ndarray, shape (k, n)
    c : ndarray, shape (m, n)
        Updated in place.
    """
    m, k = a.shape
    n = b.shape[1]
    ints = np.empty(3, dtype=np.int32)
    ints[0], ints[1], ints[2] = n, m, k
    scalars = np.empty(2)
    scalars[0], scalars[1] = alpha, beta
    no = np.full(1, 78, dtype=np.uint8)  # 'N'
    # C^T = B^T A^T in column-major terms is exactly C = A B in row-major memory
    _dgemm(
        no.ctypes,
        no.ctypes,
        ints[0:1].ctypes,
        ints[1:2].ctypes,
        ints[2:3].ctypes,
        scalars[0:1].ctypes,
        b.ctypes,
        ints[0:1].ctypes,
        a.ctypes,
        ints[2:3].ctypes,
        scalars[1:2].ctypes,
        c.ctypes,
        ints[0:1].ctypes,
    )
