"""The modal model in air (docs/derivations/air.md).

aero_coefficients (published coefficient fits), blade_element (quasi-steady strip loads),
aero_matrices (their linearisation about the rigid motion), stiffness and floquet (Floquet
analysis with periodic mass and damping), reference (an independent DOP853 integration in
air), still_air and still_air_damping (modes at rest and their damping), forced_response.
"""
