"""flapwing floquet: the modal model's multipliers at one point."""

from __future__ import annotations

from flapwing.validation.cli import options

NAME = "floquet"
HELP = "Floquet multipliers of the modal model at one point (Eqs. 41-43)"
EXAMPLES = """examples:
  flapwing floquet --phi 150 --ratio 0.85 --theta 120
  flapwing floquet --phi 150 --ratio 0.85 --theta 120 --modes 12,10 --lag-kinematics section --json
  flapwing floquet --phi 120 --ratio 1.24 --theta 110 --wing examples/manduca_sexta.toml --medium
  air

At max|mu| >= 100 the steps are doubled until two values agree to 1e-5 (JSON
"step_refinement"). Above max|mu| = 100 the value is marked "resolved": false
(growth_above_limit): it grows with the mode count, only the verdict holds. JSON
"determinant" is null where det Q is not a double; "log10_abs_determinant" always is.
s = 0 is a wing without elastic stiffness (Eq. 36 without K_omega), the lower edge of the
paper's diagrams; the MuJoCo chain needs s > 0 (flapwing mujoco --help).
"""


def add_arguments(parser) -> None:
    options.add_point(parser)
    options.add_wing(parser)
    options.add_medium(parser)
    options.add_json(parser)


def run(args) -> int:
    from flapwing.modal.definition.conditions import FlightCondition
    from flapwing.modal.floquet import floquet

    result = floquet(
        options.wing_from_args(args),
        FlightCondition(args.phi, args.ratio, args.theta),
        air=options.air_from_args(args),
    )
    record = result.to_dict()
    verdict = "stable" if result.stable else "UNSTABLE"
    air = record.get("air")
    medium = (
        "" if air is None else f", {air['medium']['name']}: rho-hat = {air['density_ratio']:.4g}"
    )
    return options.emit(
        record,
        args.json,
        f"max|mu| = {options.multiplier_text(result.max_multiplier, 8)}  growth/period = "
        f"{result.growth_per_period:.6g}  {verdict}  (Phi = {args.phi:g} deg, "
        f"s = {args.ratio:g}, Theta = {args.theta:g} deg{medium}){result.resolution.note()}",
    )
