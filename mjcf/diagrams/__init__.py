"""The chain's own stability diagrams (docs/derivations/chain_diagrams.md).

ladder (diagrams over the N ladder, extrapolated in N: ``compute_chain_diagram``), sweep (their
staged sweep and its shortcuts), adaptive_mesh and adaptive (a diagram computed only near its
boundaries), air (the chain's diagrams in a fluid).
"""
