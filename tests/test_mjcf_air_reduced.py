"""Diagram columns of the chain in a fluid (mjcf.air.reduced) against the unreduced map."""

import numpy as np
import pytest
from flapwing.mjcf.air.continuous import (
    CirculatoryProbe,
    air_monodromy,
    air_period_map,
    identify_air,
)
from flapwing.mjcf.air.reduced import air_chain_basis, air_column
from flapwing.mjcf.chain.fluid import ChainFluid
from flapwing.mjcf.chain.model import build_chain
from flapwing.mjcf.linear.continuous import DEFAULT_MAGNUS_STEPS as STEPS
from flapwing.modal.definition.conditions import FlightCondition
from flapwing.modal.definition.wing import baseline

AIR = ChainFluid(3.918)  # Table 2 at its physical size in air
KINEMATICS = baseline().kinematics


@pytest.fixture(scope="module")
def whole_chain_basis():
    # at N = 6 the basis is the whole chain (mjcf.linear.reduced.WHOLE_CHAIN_FRACTION)
    basis = air_chain_basis(baseline(), 6, AIR)
    assert basis.basis.shape[1] == 12
    return basis


@pytest.mark.parametrize("feather_stroke_deg", [0.0, 120.0])
def test_one_column_serves_every_ratio(whole_chain_basis, feather_stroke_deg):
    # the drag and lift tabulated once at s = 1 and the springs scaled as s^2 give, at every
    # s, the map of the chain built and calibrated at that s: to round-off (measured 1e-12;
    # 1e-9 at the strongly unstable points, max|mu| up to 1e16, where the eigenvalues are
    # computed from a matrix of that norm)
    probe = CirculatoryProbe(whole_chain_basis.chain)
    column = air_column(whole_chain_basis, probe, 150.0, feather_stroke_deg, KINEMATICS)
    for ratio in (0.5, 0.85, 1.3):
        condition = FlightCondition(150.0, ratio, feather_stroke_deg)
        # at the column's own Magnus steps (air_monodromy refines its steps past them)
        chain = build_chain(baseline(), 6, ratio, fluid=AIR)
        period = air_period_map(
            chain, CirculatoryProbe(chain), identify_air(chain), condition, KINEMATICS, STEPS
        )
        full = float(np.abs(np.linalg.eigvals(period)).max())
        assert column.max_multiplier(ratio) == pytest.approx(full, rel=1e-9)


@pytest.mark.slow
def test_reduced_basis_keeps_the_unstable_growth_and_the_verdicts():
    # at N = 40 (41 of 80 coordinates) the unstable feathering point keeps its growth to the
    # Magnus error (9.83545, measured 1e-6 relative; 1e-5 allowed); at Theta = 0 the stable
    # verdict holds but max|mu| is the basis's own least-damped mode (0.735) while the whole
    # chain's is a bending mode of the segments' scale (36 sign changes over 40 hinges,
    # 0.928), which the plates barely damp and the basis leaves out: stable points' values
    # are not resolved
    basis = air_chain_basis(baseline(), 40, AIR)
    probe = CirculatoryProbe(basis.chain)
    chain = build_chain(baseline(), 40, 0.85, fluid=AIR)
    for theta, tolerance in ((120.0, 1e-5), (0.0, None)):
        reduced = air_column(basis, probe, 150.0, theta, KINEMATICS).max_multiplier(0.85)
        full = air_monodromy(chain, FlightCondition(150.0, 0.85, theta), KINEMATICS).max_multiplier
        assert (reduced > 1.0) == (full > 1.0)
        if tolerance is not None:
            assert reduced == pytest.approx(full, rel=tolerance)
        else:
            assert reduced < full < 1.0
    assert np.isfinite(basis.reduced.mass).all()
