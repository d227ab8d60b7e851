"""flapwing.mjcf: the wing as a MuJoCo chain of rigid segments, and its Floquet multipliers.

chain (MJCF generator), calibration (EI_0, GJ_0 from the model's own matrices), motion
(prescribed drive and homogenisation), growth (MuJoCo's time-stepped map and restarted
rollouts), continuous (the continuous-time linearised map), linear (rotating
frequencies), damping (joint damping and its modal equivalent). No rerun or matplotlib.
"""
