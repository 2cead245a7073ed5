"""fjmodel: flexible-joint manipulator models from energies, adaptive control, C export.

Implements "Modeling and Direct Adaptive Control of a Flexible-Joint Manipulator"
(Ulrich, Sasiadek, Barkana). The wings, lowest first (a lower one never imports a higher):

* ``fjmodel.core``: parameters and packed orders, kinematics, energies, Euler–Lagrange,
  the models, their printed equations;
* ``fjmodel.control``: the law protocol, the paper's set-up (``presets``), the reference
  model, the nonadaptive and MSAC laws, the closed loop, the stability analysis;
* ``fjmodel.sim``: paths, ``simulate``, metrics, plots;
* ``fjmodel.study`` (the paper's Section VI) and ``fjmodel.codegen`` (the C export), side
  by side on top of the library; ``fjmodel.cli`` (``fjm``) on top of all.

Start with ``build_model`` and ``paper_parameters``:

>>> import fjmodel as fj
>>> model = fj.build_model("linear")
>>> model.mass_matrix([0.0, 0.0]).round(3).tolist()
[[81.405, 25.439], [25.439, 10.176]]

and the paper's closed loop, whose defaults are the paper's set-up:

>>> run = fj.simulate(model, fj.square(), fj.MsacGains())
>>> [round(v, 3) for v in fj.evaluate(run).overshoot_m]
[0.107, 0.104, 0.082]
"""

__version__ = "0.2.0"

from .control.msac import MSAC, MsacGains
from .control.sli import SLI, SliGains
from .control.nonadaptive import NONADAPTIVE, NonadaptiveGains
from .control.settings import ReferenceSettings, Tracks
from .control.settings_files import load_settings, save_settings
from .core.energies import RotorCoupling
from .control.analysis import linearize
from .core.chain import Drive, Robot
from .core.kinematics import Elbow, Kinematics, inverse_kinematics
from .core.models import Model, ModelKind, build_model
from .core.param_files import load_parameters, save_parameters
from .core.urdf import load_robot
from .core.params import (ArmParameters, Friction, Joint, Link, ParameterLayout, Rotor,
                          StateLayout, paper_parameters)
from .sim.metrics import evaluate
from .sim.moves import point_to_point, read_trajectory, sampled_path
from .sim.output import samples_table, write_samples
from .sim.simulate import SimResult, SimulationDiverged, simulate
from .sim.sweep import SweepSpec, load_sweep, sweep
from .sim.trajectory import Path, circle, fitted_square, line, square
from .study.candidate import compare

__all__ = [
    "ArmParameters", "Drive", "Robot", "load_robot", "Elbow", "Friction", "Joint", "Kinematics", "Link", "MSAC", "Model",
    "ModelKind", "MsacGains", "SLI", "SliGains", "NONADAPTIVE", "NonadaptiveGains", "ParameterLayout", "Path",
    "ReferenceSettings", "Rotor", "RotorCoupling", "SimResult", "SimulationDiverged",
    "StateLayout", "Tracks", "build_model", "circle", "compare", "evaluate", "fitted_square",
    "inverse_kinematics", "line", "linearize", "load_parameters", "load_settings",
    "paper_parameters", "point_to_point", "read_trajectory", "samples_table", "sampled_path",
    "save_parameters", "save_settings", "simulate", "square", "sweep", "SweepSpec",
    "load_sweep", "write_samples",
]
