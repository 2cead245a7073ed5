"""fjmodel: flexible-joint manipulator models from energies, adaptive control, C export.

Implements "Modeling and Direct Adaptive Control of a Flexible-Joint Manipulator"
(Ulrich, Sasiadek, Barkana). Start with ``build_model`` and ``paper_parameters``.
"""

from .energies import RotorCoupling
from .kinematics import Kinematics
from .models import Model, ModelKind, build_model
from .params import (ArmParameters, Friction, Joint, Link, ParameterLayout, Rotor, StateLayout,
                     paper_parameters)

__all__ = [
    "ArmParameters", "Friction", "Joint", "Kinematics", "Link", "Model", "ModelKind",
    "ParameterLayout", "Rotor", "RotorCoupling", "StateLayout", "build_model",
    "paper_parameters",
]
__version__ = "0.1.0"
