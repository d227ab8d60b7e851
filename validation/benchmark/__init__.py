"""flapwing.validation.benchmark: ``flapwing benchmark``.

modal (601 x 601 diagrams: the adiabatic kernel in whole processes, the splitting kernel, a
plain solve_ivp loop, verdicts against DOP853), chain (the MuJoCo chain's monodromy at
N = 10..80), chain_diagram (``--part chain``: adaptive chain diagrams up to 601 x 601 against
the 121 x 121 diagram of every point), processes (whole timed processes: wall, CPU, peak RSS,
load), records (every result as a typed record), report (the Markdown of a run).
"""
