"""The Floquet solvers of Eq. (36) in vacuum (docs/derivations/floquet_method.md).

stiffness (K(tau) tabulated for the kernels), splitting (the symplectic SRKN scheme), kernels
(compiled numba kernels), lapack (dgeev for numba), adiabatic, adiabatic_setup and
adiabatic_kernels (the adiabatic method of diagrams), frame_stiffness (the chain's frame-rate
form), multipliers (``FloquetResult`` and the verdict of Eq. 43), resolution (which values are
resolved), extrapolation (Richardson limits), reference (an independent DOP853 integration).
"""
