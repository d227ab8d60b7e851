"""Finite amplitude: the nonlinear chain after an instability starts
(docs/derivations/finite_amplitude.md).

point (one point: ``finite_amplitude``), run (the rollouts in blocks of periods and their
verdicts), floquet_start (the critical Floquet vector and the forced orbit), envelope (reading
a response: envelope, linear growth, response period), energy (the energy balance over a
limit cycle), results (the records of a run), row (the points of one row of a map).
"""
