"""The inputs of the modal model: a wing, its motion and a flight condition, with their ranges.

quantities (every physical input and its range), errors (``ParameterError``,
``SimulationDiverged``), distributions (spanwise properties on xi = x/R), kinematics (the
shapes phi-hat, theta-hat, Eqs. 28-29), damping (``ModalDamping``, ``MatrixDamping``), wing
(``WingDefinition``, Table 2's ``baseline``), conditions (``FlightCondition``,
``SolverSettings``), medium (vacuum, air, helium, water), fliers (Table 1).
"""
