"""The assumed-modes equations of the wing (docs/derivations/model.md).

modes (assumed modes, Eqs. 17-18), quadrature (Gauss-Legendre on the span, tail integrals of
Eqs. 14-15), matrices (Eq. 20 repaired and Eq. 36), section_lag (section-rigid lag
kinematics), frame_form (Eq. 36 in the feather frame's rates, and a Magnus integrator),
drive_terms (the drive's separable terms), buckling (lateral-torsional buckling), mathieu
(single-mode Mathieu reduction, Eqs. 37-40), mathieu_duffing (its finite-amplitude form).
"""
