"""Wing files: config (wings from TOML) and physical (the ``[physical]`` section in SI units
and its exact conversion to the nondimensional model, docs/derivations/air.md, 1)."""
