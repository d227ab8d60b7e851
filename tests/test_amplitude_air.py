"""Finite amplitude in a fluid (docs/derivations/finite_amplitude.md, section 10): the step that
gives the fluid the velocity at the time of the positions (mjcf.air.stepping, "centred"), and
the nonlinear chain in air started on the critical vector of its map in air."""

import json
import math

import mujoco
import numpy as np
import pytest
from flapwing.mjcf.air.continuous import air_monodromy
from flapwing.mjcf.air.stepping import AirStepper, air_linearized_monodromy
from flapwing.mjcf.amplitude.point import (
    AmplitudeSettings,
    base_chain,
    finite_amplitude,
    stepped_chain,
    structural_system,
)
from flapwing.mjcf.chain.fluid import ChainFluid
from flapwing.mjcf.chain.model import build_chain, with_timestep
from flapwing.mjcf.chain.motion import PrescribedMotion
from flapwing.modal.definition.conditions import FlightCondition
from flapwing.modal.definition.errors import ParameterError
from flapwing.modal.definition.medium import AIR
from flapwing.modal.wingfile.config import load_wing, load_wing_file
from flapwing.modal.wingfile.examples import example_wing_file
from flapwing.validation.cli import main

TABLE2 = example_wing_file("table2_physical.toml")
WING = load_wing(TABLE2)
FLUID = ChainFluid(load_wing_file(TABLE2).physical.density_ratio(AIR))  # rho-hat = 3.92
# Phi = Theta = 120 deg near the lower edge of the large low-s region, which survives air:
# max|mu| = 2.13 at N = 4 (s = 0.54; 0.92 at s = 0.56)
EDGE = FlightCondition(120.0, 0.54, 120.0)
STABLE = FlightCondition(120.0, 1.0, 120.0)  # max|mu| = 0.937 in air at N = 4


def _amplitude_chain(condition, segments=4):
    base = base_chain(
        WING, condition.cantilever_frequency_ratio, segments, AmplitudeSettings(), FLUID
    )
    return stepped_chain(base, structural_system(base), condition, WING)


def _stepped(chain, condition, fraction, fluid_velocity):
    motion = PrescribedMotion(
        with_timestep(chain, chain.timestep * fraction), condition, WING.kinematics
    )
    return air_linearized_monodromy(motion, fluid_velocity=fluid_velocity).max_multiplier


def test_the_centred_fluid_velocity_converges_at_second_order():
    # at the amplitude run's own step (h omega_max = 1.5, 256 steps a period at N = 4) the
    # lagged velocity (MuJoCo's: h/2 behind the positions) puts max|mu| 27 % below the
    # continuous map's; the centred one 3.9 %, and 1.0 % at h/2: errors in the ratio 3.8
    # (second order; the lagged ones halve, 27 % and 13 %). Measured 2.0469, 2.1081 against
    # 2.1297. The bounds: the ratio above 3 (order above 1.6) and the first error below 5 %.
    chain = _amplitude_chain(EDGE)
    target = air_monodromy(chain, EDGE, WING.kinematics).max_multiplier
    centred = [abs(_stepped(chain, EDGE, f, "centred") / target - 1.0) for f in (1.0, 0.5)]
    lagged = abs(_stepped(chain, EDGE, 1.0, "lagged") / target - 1.0)
    assert centred[0] < 0.05 < lagged
    assert centred[0] / centred[1] > 3.0


def test_without_a_fluid_both_velocities_are_mujocos_step():
    # the centred choice moves the fluid's loads only: in vacuum the step is MuJoCo's
    # semi-implicit Euler step either way, bit for bit
    chain = with_timestep(build_chain(WING, 4, 1.0), 2.0 * math.pi / 400)
    states = []
    for choice in ("lagged", "centred"):
        stepper, data = AirStepper(chain.model, fluid_velocity=choice), mujoco.MjData(chain.model)
        data.qpos[chain.elastic_dofs] = 0.01
        data.qvel[chain.drive_dofs[0]] = 1.0
        for _ in range(50):
            stepper.step(data, np.zeros(chain.model.nv))
        states.append(np.concatenate([data.qpos, data.qvel]))
    assert np.array_equal(*states)


def test_a_stable_point_in_air_decays_at_the_rate_of_its_map():
    # both starts shrink, at the rate of the centred step's own map (0.9489 at this step,
    # 1.2 % above the continuous 0.9374, whose ln is -0.0647): the fitted rate is that of
    # the discrete system the run steps, measured -0.0521 against ln 0.9489 = -0.0524
    result = finite_amplitude(WING, STABLE, 4, AmplitudeSettings(periods=40), fluid=FLUID)
    assert result.outcome == "decays"
    assert result.critical.stable
    stepped = math.log(_stepped(_amplitude_chain(STABLE), STABLE, 1.0, "centred"))
    for start in result.starts:
        assert start.linear_growth_per_period == pytest.approx(stepped, rel=0.05)
        assert start.tip_deflection_amplitude < 2e-4  # the start's 1e-4 R, no larger
    assert result.to_dict()["inputs"]["medium"]["density_ratio"] == FLUID.density_ratio


def test_theta_zero_in_a_fluid_is_refused():
    # broadside for the whole stroke: the fits' kink (docs/derivations/air.md, section 2.7)
    with pytest.raises(ParameterError, match="feather_stroke_deg"):
        finite_amplitude(WING, FlightCondition(96.0, 0.2, 0.0), 4, fluid=FLUID)


def test_the_command_runs_one_point_in_air(capsys):
    # --medium air with the wing's physical size: the record carries the medium
    point = ["--phi", "120", "--ratio", "1.0", "--theta", "120", "--segments", "4"]
    status = main(
        ["amplitude", *point, "--wing", str(TABLE2), "--medium", "air", "--periods", "30", "--json"]
    )
    assert status == 0
    record = json.loads(capsys.readouterr().out)
    assert record["outcome"] == "decays"
    assert record["medium"]["name"] == "air"
    assert record["inputs"]["medium"]["density_ratio"] == pytest.approx(FLUID.density_ratio)


@pytest.mark.slow
def test_the_linear_phase_in_air_grows_at_the_floquet_rate():
    # Table 2 at its physical size in sea-level air, Phi = Theta = 120 deg, s = 0.65, N = 20
    # (2784 steps a period; 90 s): max|mu| = 1.2178 of the map in air; the two starts grow at
    # 0.2003 and 0.1978 per period against ln max|mu| = 0.1971 (+1.6 %, +0.4 %: the centred
    # step's error at this step and the fit's window), then saturate at 2.5 % of the span,
    # tip twist 15.5 deg, one flap period (a positive real multiplier). Tolerance 2 %.
    condition = FlightCondition(120.0, 0.65, 120.0)
    result = finite_amplitude(WING, condition, 20, AmplitudeSettings(), fluid=FLUID)
    assert result.outcome == "saturates"
    for start in result.starts:
        assert start.linear_growth_per_period == pytest.approx(
            result.critical.growth_per_period, rel=0.02
        )
        assert start.response.period_flaps == 1.0
