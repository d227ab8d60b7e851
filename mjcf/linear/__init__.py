"""The chain's linearised maps in vacuum, and what is read from them.

continuous (the continuous-time linearised map, identified from MuJoCo), stepped (MuJoCo's
time-stepped map), subspace (restarted rollouts), results (the estimators' common result,
``MujocoFloquet``), reduced (the chain on its lowest modes), resolved (which values a chain
diagram reports), rotating (frequencies of the rotating chain), buckling (lateral buckling of
the chain).
"""
