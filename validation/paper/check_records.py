"""The paper check's results as typed records (validation/paper/check.py computes them).

A :class:`ThetaCheck` holds everything measured at one Theta: each model's
:class:`ModelSummary`, the verdict agreements and disagreement regions of
validation.paper.agreement, the attribution of the paper's wrong verdicts (:class:`CauseCount`
per cause), the spot checks (validation.paper.spot_records) and the fliers
(validation.paper.fliers). A :class:`PaperCheckReport` holds the settings and every Theta.
They serialise with :func:`dataclasses.asdict` (modal.results.to_json) into report.json and
are rendered by validation/paper/check_report.py.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from flapwing.validation.paper.agreement import Regions, TongueAgreement, VerdictAgreement
from flapwing.validation.paper.fliers import FlierVerdict, HawkmothCheck
from flapwing.validation.paper.spot_records import SpotChecks


@dataclass(frozen=True)
class ModelSummary:
    """One model's diagram at one Theta.

    Attributes
    ----------
    label : str
        What the model is, for the report.
    unstable_fraction : float
        Of the mesh.
    seconds : float
        The diagram's wall time as it recorded it (0 when not recorded).
    observed_order_fraction : float or None
        The chain only: the share of points whose N extrapolation used an observed order.
    computed_fraction : float or None
        The chain only: the share of points computed (below 1 on an adaptive mesh).
    """

    label: str
    unstable_fraction: float
    seconds: float
    observed_order_fraction: float | None = None
    computed_fraction: float | None = None


@dataclass(frozen=True)
class CauseCount:
    """Points of the paper's wrong verdicts settled by one cause.

    Attributes
    ----------
    far, near : int
        Away from a boundary of the paper's or the chain's diagram, and within one cell of it.
    """

    far: int
    near: int


@dataclass(frozen=True)
class ThetaCheck:
    """Everything the paper check measured at one Theta.

    Attributes
    ----------
    theta_deg : float
    models : dict of str to ModelSummary
        By model key (check.modal_models and ``chain``).
    agreement : dict of str to VerdictAgreement
        Each compared model (check.COMPARED) against the chain.
    mode_convergence : dict of str to VerdictAgreement
        ``paper`` and ``section`` at their converged modes against their check modes.
    thin_tongues : dict of str to TongueAgreement
        check.THIN_TONGUE_MODELS against the chain, and ``printed-vs-converged`` (the paper's
        2 + 1 modes against its own model at converged modes).
    paper_wrong : Regions
        Where the paper's printed verdict differs from the chain's.
    paper_wrong_causes : dict of str to CauseCount
        Why, by cause (check.CAUSES, by its text).
    lag_kinematics : Regions
        The paper's v = 0 against the chain, like with like.
    section_residual : Regions
        The section-rigid beam against the chain.
    own_wing_corrected : VerdictAgreement
        The paper as printed against its own wing (k_A and e_A as printed) with section-rigid
        lag kinematics (``section-printed``).
    own_wing_corrected_regions : Regions
        Where those two differ.
    spot_checks : SpotChecks or None
    fliers : list of FlierVerdict
    hawkmoth : HawkmothCheck or None
        When a hawkmoth wing was given.
    """

    theta_deg: float
    models: dict[str, ModelSummary]
    agreement: dict[str, VerdictAgreement]
    mode_convergence: dict[str, VerdictAgreement]
    thin_tongues: dict[str, TongueAgreement]
    paper_wrong: Regions
    paper_wrong_causes: dict[str, CauseCount]
    lag_kinematics: Regions
    section_residual: Regions
    own_wing_corrected: VerdictAgreement
    own_wing_corrected_regions: Regions
    spot_checks: SpotChecks | None = None
    fliers: list[FlierVerdict] = field(default_factory=list)
    hawkmoth: HawkmothCheck | None = None


@dataclass(frozen=True)
class PaperCheckReport:
    """A whole paper check.

    Attributes
    ----------
    settings : dict
        What decided it (check._settings_record: mesh, ladder, modes, spot plan,
        tolerances, the models' wings), as written to report.json.
    thetas : list of ThetaCheck
    """

    settings: dict
    thetas: list[ThetaCheck]
