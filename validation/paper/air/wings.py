"""The wings of the air study and the models compared on them.

Table 2 at its physical size (examples/table2_physical.toml) and the Manduca forewing
(examples/manduca_sexta.toml). Every modal panel is the beam the MuJoCo chain converges to
(docs/derivations/model.md section 5): section-rigid lag kinematics, like with like (k_A = 0,
the tension line through the CG, e_A = e), at the study's mode counts, so that the panels
differ by the medium only and the chain checks the same model. The chain's wing is the wing
file's, as ``flapwing diagram --model chain --wing FILE`` builds it.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

from flapwing.mjcf.chain.fluid import ChainFluid
from flapwing.modal.air.stiffness import AirCondition
from flapwing.modal.definition.damping import ModalDamping
from flapwing.modal.definition.medium import AIR, HELIUM, Medium
from flapwing.modal.definition.wing import WingDefinition
from flapwing.modal.wingfile.config import load_wing, load_wing_file
from flapwing.modal.wingfile.examples import example_wing_file
from flapwing.modal.wingfile.physical import PhysicalWing

PAPER_ZETA = 0.10  # the paper's Fig. 16
MODAL_MODEL = "section-rigid lag kinematics, like with like (k_A = 0, e_A = e)"


@dataclass(frozen=True)
class StudyWing:
    """One wing of the study.

    Attributes
    ----------
    key : str
        Its folder and report name.
    label : str
    path : Path
        The wing file, with a [physical] table.
    """

    key: str
    label: str
    path: Path

    @property
    def physical(self) -> PhysicalWing:
        """The wing in SI (its [physical] table)."""
        return load_wing_file(self.path).physical

    def chain_wing(self) -> WingDefinition:
        """The chain's wing: the file's nondimensional wing (the chain has its own modes)."""
        return load_wing(self.path)

    def modal_wing(self, modes: tuple[int, int], zeta: float = 0.0) -> WingDefinition:
        """The like-with-like section-rigid beam at ``modes``, with modal damping ``zeta``.

        Parameters
        ----------
        modes : (int, int)
            N_w, N_gamma.
        zeta : float, optional
            The paper's modal damping (Fig. 16 uses 0.10); default none.

        Returns
        -------
        WingDefinition
        """
        wing = replace(
            load_wing(self.path),
            bending_modes=modes[0],
            torsion_modes=modes[1],
            lag_kinematics="section",
            area_gyration2=0.0,
        )
        return replace(wing, damping=ModalDamping(zeta)) if zeta else wing

    def air(self, medium: Medium) -> AirCondition:
        """The modal model's air condition in ``medium`` at the wing's physical size.

        Parameters
        ----------
        medium : Medium

        Returns
        -------
        AirCondition
        """
        return AirCondition(self.physical.density_ratio(medium), medium=medium.describe())

    def fluid(self, medium: Medium = AIR) -> ChainFluid:
        """The chain's medium at the wing's physical size (the plate law, all loads on).

        Parameters
        ----------
        medium : Medium, optional
            Default air.

        Returns
        -------
        ChainFluid
        """
        return ChainFluid(self.physical.density_ratio(medium))


WINGS = {
    "table2": StudyWing(
        "table2", "Table 2 at its physical size", example_wing_file("table2_physical.toml")
    ),
    "manduca": StudyWing("manduca", "Manduca sexta", example_wing_file("manduca_sexta.toml")),
}
MEDIA = {"air": AIR, "helium": HELIUM}
