"""The generated MuJoCo chain against beam theory (docs/derivations/model.md, section 5)."""

import math

import mujoco
import numpy as np
import pytest
import scipy.linalg
from flapwing.mjcf.chain.calibration import block_frequencies
from flapwing.mjcf.chain.model import build_chain
from flapwing.mjcf.linear.rotating import rotating_frequencies
from flapwing.modal.beam.matrices import modal_matrices
from flapwing.modal.beam.modes import cantilever_root
from flapwing.modal.definition.errors import ParameterError
from flapwing.modal.definition.wing import baseline

UNCOUPLED = dict(cg_offset=0.0, centroid_offset=0.0)


def test_calibrated_nonrotating_frequencies_hit_the_targets():
    # hub locked, from the model's own M (mj_fullM) and K: omega_w1 = s, omega_g1 = 2.84 s (omega =
    # 1)
    chain = build_chain(baseline(), 12, 0.873)
    assert block_frequencies(chain.model, chain.bending_dofs)[0] == pytest.approx(0.873, rel=1e-9)
    assert block_frequencies(chain.model, chain.torsion_dofs)[0] == pytest.approx(
        2.84 * 0.873, rel=1e-9
    )
    assert chain.metadata["EI_0"] == chain.bending_scale and chain.metadata["segments"] == 12


def _observed_orders(values, exact):
    errors = np.abs(np.asarray(values) - exact)
    return np.log2(errors[:-1] / errors[1:])


def test_nonrotating_higher_frequencies_converge_at_second_order():
    # beam theory: omega_w2/omega_w1 = (beta2/beta1)^2 = 6.26689, omega_g2/omega_g1 = 3 (shaft)
    ratios, torsion = [], []
    for segments in (10, 20, 40):
        chain = build_chain(baseline(**UNCOUPLED), segments, 1.0)
        ratios.append(chain.metadata["bending_frequency_ratios"][1])
        torsion.append(
            chain.metadata["torsion_frequency_ratios"][1]
            / chain.metadata["torsion_frequency_ratios"][0]
        )
    assert np.all(
        np.abs(_observed_orders(ratios, (cantilever_root(2) / cantilever_root(1)) ** 2) - 2) < 0.1
    )
    assert np.all(np.abs(_observed_orders(torsion, 3.0) - 2) < 0.1)


@pytest.mark.parametrize(
    "feather_angle, relaxation", [(0.0, 0.0), (math.pi / 2, 1.0)], ids=["flap", "lag"]
)
def test_rotating_frequencies_converge_at_second_order_to_the_modal_model(
    feather_angle, relaxation, southwell_coefficient
):
    # rotating at Omega = omega_w1: omega^2 = eig(E/E11 + Omega^2 (P - relaxation C), C) with 10
    # modes
    # (converged to 1e-9); the one-mode Rayleigh value (Southwell, P11/C11 = 1.19334, by
    # quadrature of the textbook mode in conftest.py) bounds it above
    rate = 1.0
    mats = modal_matrices(baseline(bending_modes=10, torsion_modes=0, **UNCOUPLED))
    stiffness = mats.E / mats.E[0, 0] + rate**2 * (mats.P - relaxation * mats.C)
    modal = math.sqrt(scipy.linalg.eigh(stiffness, mats.C, eigvals_only=True)[0])
    southwell = math.sqrt(1.0 + rate**2 * (southwell_coefficient - relaxation))
    chain_values = [
        rotating_frequencies(build_chain(baseline(**UNCOUPLED), n, 1.0), rate, feather_angle)[0]
        for n in (10, 20, 40)
    ]
    assert modal < southwell
    assert np.all(np.abs(_observed_orders(chain_values, modal) - 2) < 0.1)
    assert abs(chain_values[-1] - modal) < 1e-3 * modal


def test_saved_xml_loads_in_stock_mujoco_with_named_elements(tmp_path):
    chain = build_chain(baseline(chord={"xi": [0, 1], "values": [0.3, 0.15]}), 6, 1.0, "twist-bend")
    path = tmp_path / "wing.xml"
    path.write_text(chain.xml)
    model = mujoco.MjModel.from_xml_path(str(path))
    for name in ("seg_01", "seg_06"):
        model.body(name)
    for name in ("bend_03", "twist_03", "flap", "feather"):
        model.joint(name)
    model.site("tip")
    assert model.nv == 2 + 2 * 6
    assert model.opt.gravity.tolist() == [0.0, 0.0, 0.0]
    # twist-bend: in each segment the twist hinge is declared first
    assert model.joint(model.body("seg_02").jntadr[0]).name == "twist_02"
    # tapered chord: the segment inertia about the EA follows c(xi)^2
    assert (
        model.body_inertia[model.body("seg_01").id][0]
        > model.body_inertia[model.body("seg_05").id][0]
    )


@pytest.mark.parametrize(
    "arguments, field",
    [
        (dict(segments=1), "segments"),
        (dict(segments=500), "segments"),
        (dict(hinge_order="sideways"), "hinge_order"),
        (dict(timestep=0.05), "timestep"),  # far above 2/omega_max for the stiffest segment mode
        (dict(timestep=1e-3), "timestep"),  # does not divide the period 2 pi
        (dict(ratio=-1.0), "ratio"),
    ],
)
def test_bad_chain_input_is_rejected_before_running(arguments, field):
    options = dict(segments=8, ratio=1.0)
    options.update(arguments)
    with pytest.raises(ParameterError) as info:
        build_chain(baseline(), options.pop("segments"), options.pop("ratio"), **options)
    assert info.value.field == field
