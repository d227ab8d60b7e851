"""The MuJoCo chain itself: building it and running it.

model (the MjSpec builder, ``build_chain``, ``ChainModel``, the hinge orders), calibration
(EI_0, GJ_0 from the model's own matrices), fluid (MuJoCo's ellipsoid model on one plate per
segment, its coefficients, the strip-theory added mass), timestep (MuJoCo's step per flight
condition), motion (the prescribed drive and homogenisation), rollouts (batched rollouts with
divergence detection), deflection (tip deflection and twist of a chain state), damping (joint
damping and its modal equivalent), messages (MuJoCo's warnings routed into Python logging).
"""
