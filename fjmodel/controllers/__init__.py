"""Controllers of Section IV: the reference model (eq. 49), the nonadaptive
transpose-Jacobian composite law and the MSAC direct adaptive composite law (eqs. 38–44)."""

from .msac import MsacController, msac_functions
from .nonadaptive import NonadaptiveController, nonadaptive_functions
from .reference import ReferenceModel, reference_functions, reference_initial_state

__all__ = ["MsacController", "NonadaptiveController", "ReferenceModel", "msac_functions",
           "nonadaptive_functions", "reference_functions", "reference_initial_state"]
