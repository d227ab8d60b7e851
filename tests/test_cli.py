"""The flapwing command line: JSON output, files, exit codes and error messages."""

import json
import shutil
import subprocess
import sys
import sysconfig

import numpy as np
import pytest
from flapwing.modal.diagram import StabilityDiagram


def run(*arguments, check=True):
    result = subprocess.run(
        [sys.executable, "-m", "flapwing.validation.cli", *arguments],
        capture_output=True,
        text=True,
    )
    if check and result.returncode != 0:
        raise AssertionError(result.stderr)
    return result


def test_console_script_is_installed():
    # beside this interpreter, whether or not its environment is activated (PATH)
    script = shutil.which("flapwing", path=sysconfig.get_path("scripts"))
    assert script is not None
    assert subprocess.run([script, "--help"], capture_output=True).returncode == 0


def test_floquet_json_has_the_promised_fields():
    record = json.loads(
        run("floquet", "--phi", "150", "--ratio", "0.85", "--theta", "120", "--json").stdout
    )
    for key in ("max_multiplier", "multipliers", "growth_per_period", "stable", "inputs"):
        assert key in record
    assert (
        record["inputs"]["flap_stroke_deg"] == 150.0
        and record["inputs"]["feather_stroke_deg"] == 120.0
    )
    mu = np.array([complex(re, im) for re, im in record["multipliers"]])
    assert record["max_multiplier"] == pytest.approx(np.abs(mu).max())
    assert record["growth_per_period"] == pytest.approx(np.log(record["max_multiplier"]))
    assert (
        record["stable"] is False
    )  # max|mu| = 8.14 here (test_floquet cross-checks it with DOP853)


def test_floquet_with_modes_zeta_and_wing_file(tmp_path):
    wing = tmp_path / "wing.toml"
    wing.write_text("[wing]\ncg_offset = 0.0\ncentroid_offset = 0.0\n")
    record = json.loads(
        run(
            "floquet",
            "--phi",
            "150",
            "--ratio",
            "0.5",
            "--modes",
            "1,1",
            "--zeta",
            "0.01",
            "--wing",
            str(wing),
            "--json",
        ).stdout
    )
    assert (
        record["inputs"]["wing"]["bending_modes"] == 1
        and record["inputs"]["wing"]["cg_offset"] == 0.0
    )
    assert record["inputs"]["wing"]["damping"] == {"model": "modal", "zeta": 0.01}


@pytest.mark.parametrize(
    "arguments, message",
    [
        (("floquet", "--phi", "-10", "--ratio", "1"), "argument --phi: Phi"),
        (("floquet", "--phi", "90", "--ratio", "-1"), "omega_w1/omega"),
        (("floquet", "--phi", "90", "--ratio", "nan"), "must lie in [0, 1000]"),
        (("floquet", "--phi", "90", "--ratio", "1", "--zeta", "-0.2"), "argument --zeta: zeta"),
        (("diagram", "--grid", "1", "--out", "unused"), "argument --grid"),
    ],
)
def test_bad_input_exits_2_with_a_message(arguments, message):
    result = run(*arguments, check=False)
    assert result.returncode == 2
    assert message in result.stderr
    assert "Traceback" not in result.stderr


def test_bad_wing_file_is_reported(tmp_path):
    wing = tmp_path / "wing.toml"
    wing.write_text("[wing]\nchord = 0.25\nspan = 4\n")
    result = run("floquet", "--phi", "90", "--ratio", "1", "--wing", str(wing), check=False)
    assert (
        result.returncode == 2 and "wing.span" in result.stderr and "unknown key" in result.stderr
    )


def test_diagram_and_response_write_their_files(tmp_path):
    run(
        "diagram",
        "--grid",
        "15",
        "--theta",
        "60",
        "--fliers",
        "--out",
        str(tmp_path / "d"),
        "--quiet",
    )
    diagram = StabilityDiagram.load(tmp_path / "d" / "diagram.npz")
    assert diagram.max_multiplier.shape == (15, 15) and np.all(diagram.max_multiplier >= 1 - 1e-9)
    assert (tmp_path / "d" / "diagram.png").stat().st_size > 1000
    assert not (tmp_path / "d" / "diagram.partial.npz").exists()
    run(
        "response",
        "--phi",
        "150",
        "--ratio",
        "0.85",
        "--periods",
        "2",
        "--out",
        str(tmp_path / "r"),
    )
    with np.load(tmp_path / "r" / "response.npz") as data:
        assert data["tip_bending"][0] == pytest.approx(0.01)


def test_record_a_validation_case(tmp_path):
    from flapwing.validation.recording import entity_paths

    run(
        "record",
        "--case",
        "damped",
        "--segments",
        "6",
        "--periods",
        "2",
        "--out",
        str(tmp_path / "damped.rrd"),
    )
    # the damped case's modal variant, with the exported joint damping, beside the chain
    assert "/tip/w_over_R/bending_6_damped" in entity_paths(tmp_path / "damped.rrd")
    result = run("record", "--case", "nope", "--out", str(tmp_path / "x.rrd"), check=False)
    assert result.returncode == 2 and "unknown case" in result.stderr


@pytest.mark.concurrency
def test_a_recording_says_when_the_chains_growth_is_not_resolved(tmp_path):
    # bending-lag at Phi = 120, s = 2.3 is stable: the restarted rollouts' Ritz values stall
    # on the neutral spectrum (mjcf.linear.subspace), and the summary line and the notes say so
    from flapwing.validation.recording import read_text

    out = tmp_path / "stable.rrd"
    argv = ["--case", "bending-lag", "--phi", "120", "--ratio", "2.3", "--segments", "6"]
    result = run("record", *argv, "--periods", "1", "--out", str(out))
    assert "(restarted rollouts); NOT RESOLVED: rollout_not_converged" in result.stdout
    assert "**not resolved** (rollout_not_converged" in read_text(out, "/notes")


def test_validate_records_each_case_at_its_first_point(tmp_path):
    from flapwing.validation.recording import entity_paths, read_text

    result = run(
        "validate",
        "--quick",
        "--case",
        "bending-lag",
        "--record",
        "--quiet",
        "--out",
        str(tmp_path),
    )
    assert "1 recordings in" in result.stdout
    recording = tmp_path / "recordings" / "bending-lag.rrd"
    assert "/world/wing/beside/bending_6/surface" in entity_paths(recording)
    text = read_text(recording, "/notes")
    # the validation's own verdict on the recorded point is quoted, with the chain's ladder
    assert "**Validation** of this point" in text and "(N = 40)" in text and "agrees" in text


def test_mujoco_continuous_and_attribute_and_chain_study(tmp_path):
    record = json.loads(
        run(
            "mujoco",
            "--phi",
            "150",
            "--ratio",
            "0.85",
            "--theta",
            "120",
            "--segments",
            "6",
            "--method",
            "continuous",
            "--json",
        ).stdout
    )
    assert (
        record["method"] == "continuous" and record["segments"] == 6 and record["stable"] is False
    )
    assert record["magnus_relative_error"] < 1e-5  # its own Richardson error estimate
    assert record["resolved"] is True and record["unresolved_reasons"] == []
    assert record["growth_per_period"] == pytest.approx(np.log(record["max_multiplier"]))
    # the section-rigid modal model through the same CLI option everywhere
    paper = json.loads(
        run("floquet", "--phi", "150", "--ratio", "0.85", "--theta", "120", "--json").stdout
    )
    section = json.loads(
        run(
            "floquet",
            "--phi",
            "150",
            "--ratio",
            "0.85",
            "--theta",
            "120",
            "--lag-kinematics",
            "section",
            "--json",
        ).stdout
    )
    assert section["inputs"]["wing"]["lag_kinematics"] == "section"
    # 2+1 modes as printed: 8.138 (paper) against 6.472 (section); the section terms are O(1),
    # so they move even this unconverged value by > 10 %
    assert abs(section["max_multiplier"] / paper["max_multiplier"] - 1.0) > 0.1
    result = run(
        "attribute",
        "--case",
        "coupled",
        "--segments",
        "4,8",
        "--projection-segments",
        "8",
        "--quiet",
        "--out",
        str(tmp_path / "a.md"),
        check=False,
    )
    assert (
        result.returncode == 2 and "--segments" in result.stderr
    )  # a Richardson ladder needs three N
    study = run("chain-study", "--segments", "10,20", "--out", str(tmp_path / "c.md")).stdout
    assert "bend-twist" in study and "twist-bend" in study and (tmp_path / "c.md").exists()


@pytest.mark.slow
def test_attribute_command_writes_its_report(tmp_path):
    # slow: the command takes ladders from N = 10 only (options.LADDER_MINIMUM_SEGMENTS), and
    # the N = 40 rung costs about 90 s of CPU; the attribution itself is tested on N = 4, 8, 16
    # through the Python API (tests/test_section_lag.py)
    run(
        "attribute",
        "--case",
        "coupled",
        "--segments",
        "10,20,40",
        "--projection-segments",
        "8",
        "--quiet",
        "--out",
        str(tmp_path / "a.md"),
    )
    report = json.loads((tmp_path / "a.json").read_text())["cases"][0]
    assert [row["switched_off"] for row in report["rows"]] == ["none", "Q_yy"]
    assert "Ritz projection" in (tmp_path / "a.md").read_text()


@pytest.mark.parametrize("method", ["linearized", "rollout"])
def test_mujoco_json_has_the_promised_fields(method, tmp_path):
    # the promised record: max_multiplier, growth_per_period, stable, segments, timestep, method
    record = json.loads(
        run(
            "mujoco",
            "--phi",
            "180",
            "--ratio",
            "0.873",
            "--segments",
            "6",
            "--method",
            method,
            "--json",
        ).stdout
    )
    for key in (
        "max_multiplier",
        "growth_per_period",
        "stable",
        "segments",
        "timestep",
        "method",
        "inputs",
    ):
        assert key in record, key
    assert record["method"] == method and record["segments"] == 6 and record["timestep"] > 0
    assert (
        record["inputs"]["flap_stroke_deg"] == 180.0 and record["stable"] is False
    )  # bending-lag tongue
    mjcf = tmp_path / "wing.xml"
    run("mjcf", "--segments", "6", "--ratio", "0.873", "--out", str(mjcf))
    import mujoco

    model = mujoco.MjModel.from_xml_path(str(mjcf))  # stock MuJoCo loads the written model
    assert model.nv == 2 + 2 * 6 and model.site("tip") is not None


def test_every_option_of_every_command_has_help_and_every_command_a_line():
    import argparse

    from flapwing.validation.cli.commands import COMMANDS
    from flapwing.validation.cli.main import build_parser

    parser = build_parser()
    subparsers = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    assert set(subparsers.choices) == {command.NAME for command in COMMANDS}
    listed = {choice.dest for choice in subparsers._choices_actions}
    assert listed == set(subparsers.choices)  # the top-level help lists all of them
    for name, sub in subparsers.choices.items():
        assert sub.description and "\n" not in sub.description, name
        assert "examples:" in (sub.epilog or ""), name
        for action in sub._actions:
            if action.option_strings and action.dest != "help":
                assert action.help and len(action.help) > 10, (name, action.dest)
    assert "``" not in parser.format_help()  # no RST markup


def test_result_files_have_ordinary_modes_and_strict_json(tmp_path):
    import os

    from flapwing.modal.results import to_json, write_json_atomic

    path = write_json_atomic(tmp_path / "x.json", {"a": 1.0})
    umask = os.umask(0)
    os.umask(umask)
    assert path.stat().st_mode & 0o777 == 0o666 & ~umask
    with pytest.raises(ValueError):
        to_json({"a": float("nan")})
    with pytest.raises(ValueError):
        write_json_atomic(tmp_path / "y.json", {"a": float("inf")})
    assert not (tmp_path / "y.json").exists() and len(list(tmp_path.iterdir())) == 1


def test_mjcf_joint_damping_reaches_the_written_model(tmp_path):
    # the option changes the result as documented: every elastic joint damped by
    # beta x stiffness with beta = 2 zeta_w1 / s, the drives undamped
    import mujoco

    run(
        "mjcf",
        "--segments",
        "6",
        "--ratio",
        "0.5",
        "--joint-damping",
        "0.05",
        "--out",
        str(tmp_path / "damped.xml"),
    )
    run("mjcf", "--segments", "6", "--ratio", "0.5", "--out", str(tmp_path / "plain.xml"))
    damped = mujoco.MjModel.from_xml_path(str(tmp_path / "damped.xml"))
    plain = mujoco.MjModel.from_xml_path(str(tmp_path / "plain.xml"))
    elastic = damped.jnt_stiffness > 0
    assert np.allclose(
        damped.dof_damping[elastic], 2 * 0.05 / 0.5 * damped.jnt_stiffness[elastic], rtol=1e-15
    )
    assert np.all(plain.dof_damping == 0) and np.all(damped.dof_damping[~elastic] == 0)
    assert json.loads((tmp_path / "damped.json").read_text())["joint_damping_zeta_w1"] == 0.05


def test_a_diverged_simulation_exits_3_with_one_line_and_no_file(tmp_path):
    # the forced (physical) run at the feathering point grows 5.8 times per period: the wing
    # folds over (a hinge beyond pi) in the second period, which is a divergence, not a result
    result = run(
        "record",
        "--case",
        "feathering",
        "--forced",
        "--periods",
        "30",
        "--segments",
        "10",
        "--out",
        str(tmp_path / "forced.rrd"),
        check=False,
    )
    assert result.returncode == 3, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("flapwing: diverged: ")
    assert "N = 10" in lines[0] and "h = " in lines[0] and "t = " in lines[0]
    assert list(tmp_path.iterdir()) == []


def test_summary_lines_print_large_multipliers_in_exponent_form():
    # fixed decimals near 1, where a verdict is read off; a growth of 1e30 as 1.2e+30, not as
    # a 31-digit number
    from flapwing.validation.cli.options import multiplier_text

    assert multiplier_text(1.0000012, 6) == "1.000001"
    assert multiplier_text(1.25e30, 3) == "1.250e+30"


def test_an_unwritable_result_file_is_one_line_naming_it(tmp_path):
    # diagram.npz taken by a folder: the atomic rename fails; exit 2, the file named, no trace
    (tmp_path / "d" / "diagram.npz").mkdir(parents=True)
    result = run("diagram", "--grid", "2", "--quiet", "--out", str(tmp_path / "d"), check=False)
    assert result.returncode == 2
    assert result.stderr.strip().splitlines() == [
        f"flapwing: error: {tmp_path / 'd' / 'diagram.npz'}: Is a directory (cannot read or "
        "write it)"
    ]
