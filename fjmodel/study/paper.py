"""The simulation study of Section VI: its scenarios and the numbers the paper publishes.

Each ``Scenario`` names the plant (model, joint stiffness, rotor coupling), the law, the
number of repetitions of the square, which direction changes the paper quotes, and the
paper's figures. Errata found while reproducing them are recorded beside the numbers.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..control.law import Law
from ..control.msac import MSAC
from ..control.nonadaptive import NONADAPTIVE
from ..core.energies import RotorCoupling
from ..core.models import ModelKind

__all__ = ["Scenario", "SCENARIOS", "scenario", "FIT_SCENARIOS", "ERRATA"]

_LIN, _NL = ModelKind.LINEAR, ModelKind.NONLINEAR
_NONE, _PRINTED = RotorCoupling.NONE, RotorCoupling.AS_PRINTED


@dataclass(frozen=True)
class Scenario:
    name: str
    title: str
    figures: str
    model: ModelKind            #: linear or nonlinear
    stiffness: float            #: k [N·m/rad] (linear model)
    rotor_coupling: RotorCoupling
    law: Law
    repetitions: int
    #: indices (into the path's direction changes) of the corners the paper quotes
    corners: tuple[int, ...]
    paper_overshoot_m: tuple[float, ...]
    paper_peak_torque_Nm: tuple[float, float] | None = None
    paper_peak_torque_after_Nm: tuple[float, float] | None = None
    note: str = ""


_3 = (0, 1, 2)
_THIRD_OF_5 = tuple(4 * r + 2 for r in range(5))

SCENARIOS = (
    Scenario("linear_nonadaptive", "Nonadaptive, linear joints k = 500", "Figs. 6, 8, 9",
             _LIN, 500.0, _NONE, NONADAPTIVE, 1, _3, (0.553, 0.553, 0.553),
             (52.9, 30.24), (18.0, 10.5)),
    Scenario("linear_adaptive", "Adaptive (MSAC), linear joints k = 500", "Figs. 7, 8, 9",
             _LIN, 500.0, _NONE, MSAC, 1, _3, (0.107, 0.104, 0.082),
             (93.4, 53.3), (43.6, 31.8),
             note="peak torques: the paper prints 53.3 / 93.4 N·m for joints 1 / 2; the "
                  "initial peak is J(q0)ᵀ F with F along y for both laws, so joint 1 carries "
                  "1.75× joint 2 (as in the nonadaptive 52.9 / 30.24): the labels are "
                  "swapped, and the corrected order is used here."),
    Scenario("linear_nonadaptive_5x", "Nonadaptive, five repetitions (third corners)",
             "Fig. 10", _LIN, 500.0, _NONE, NONADAPTIVE, 5, _THIRD_OF_5, (0.553,) * 5),
    Scenario("linear_adaptive_5x", "Adaptive, five repetitions (third corners)", "Fig. 11",
             _LIN, 500.0, _NONE, MSAC, 5, _THIRD_OF_5,
             (0.082, 0.066, 0.060, 0.057, 0.054)),
    Scenario("uncertain_nonadaptive", "Nonadaptive, uncertain joints k = 200", "Fig. 12",
             _LIN, 200.0, _NONE, NONADAPTIVE, 1, _3, (0.637, 0.637, 0.637)),
    Scenario("uncertain_adaptive", "Adaptive, uncertain joints k = 200", "Fig. 13",
             _LIN, 200.0, _NONE, MSAC, 1, _3, (0.095, 0.112, 0.094)),
    Scenario("nonlinear_nonadaptive", "Nonadaptive, nonlinear joints", "Fig. 14",
             _NL, 500.0, _PRINTED, NONADAPTIVE, 1, _3, (0.207, 0.207, 0.207)),
    Scenario("nonlinear_adaptive", "Adaptive, nonlinear joints", "Fig. 15",
             _NL, 500.0, _PRINTED, MSAC, 1, _3, (0.111, 0.092, 0.081)),
)

#: the scenarios whose numbers the calibration fits; every other one is out of sample
FIT_SCENARIOS = ("linear_nonadaptive", "linear_adaptive")

ERRATA = (
    "Eq. (15) as printed, T_e2 = ½J_m2(q̇1² + q̇_m2²), yields no coupling S; the S of "
    "eq. (16) comes from ½J_m2(q̇1 + q̇_m2)², which also adds J_m2 to M_11, omitted in "
    "eq. (16). (fjm compare)",
    "With eq. (16)'s S but no J_m2 in M_11 the kinetic energy is indefinite for a heavy "
    "outer rotor on light links (positive definite for the paper's values). (fjm compare)",
    "Eq. (49)'s A and B are garbled: as printed the position states integrate ẋ_d and the "
    "velocity states decay to zero, and the adaptive law diverges under it in every setting "
    "searched. What the paper's numbers say it meant (fjm calibrate, the readings table): "
    "the position part of y_m is a second-order filter of (x_d, y_d), ẍ_m = ω_n²(x_d − x_m) "
    "− 2ξω_n ẋ_m, with ω_n and ξ not printed (fitted: fjmodel.control.presets), and the velocity "
    "part is the command's own velocity (ẋ_d, ẏ_d), which is what the printed B routes into "
    "the velocity rows. Evidence: the initial peak torques are J(q0)ᵀ[0; Γ_dp·0.84³], zero "
    "position error and the full commanded 0.84 m/s as velocity error at t = 0; the later "
    "peaks at the third corner need the 0.84 m/s step of ẋ_d there, which the model's "
    "velocity smooths away (that reading's best later torques fall short by half or more); "
    "and under this reading every adaptive overshoot of Section VI lands within 3 mm, "
    "eleven of the fourteen out of sample.",
    "Adaptive peak torques: joints 1 and 2 are swapped in the text (53.3 / 93.4 N·m should "
    "read 93.4 / 53.3 N·m; see the linear_adaptive scenario).",
)


def scenario(name: str) -> Scenario:
    for s in SCENARIOS:
        if s.name == name:
            return s
    allowed = ", ".join(s.name for s in SCENARIOS)
    raise ValueError(f"unknown scenario {name!r}; allowed: {allowed}")
