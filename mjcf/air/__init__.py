"""The chain in a fluid (docs/derivations/air_chain.md).

plate_kinematics (the plates' Jacobians and their rates), added_mass (the acceleration
reaction MuJoCo's fluid model leaves out), plate_forces (drag and lift linearised plate by
plate), plate_law (the flat-plate law of the plates), rigid_forces (the rigid wing's loads),
stepping (time steps with the added mass solved implicitly), continuous (the
continuous-time map in air), reduced (diagram columns in air), still_modes (still-air modes
and the equivalent damping of the drag).
"""
