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

>>> run = fj.simulate(model, fj.square(), fj.MsacSettings())
>>> [round(v, 3) for v in fj.evaluate(run).overshoot_m]
[0.107, 0.104, 0.082]
"""

__version__ = "0.2.0"

#: each public name and the module that defines it: imported on first use (PEP 562), so
#: ``import fjmodel`` (and ``fjm --version``) loads no wing it does not need
_LAZY = {
    **dict.fromkeys(['MSAC', 'MsacSettings'], '.control.msac'),
    **dict.fromkeys(['SLI', 'SliSettings'], '.control.sli'),
    **dict.fromkeys(['NONADAPTIVE', 'NonadaptiveSettings'], '.control.nonadaptive'),
    **dict.fromkeys(['ReferenceSettings', 'Tracks', 'set_defaults', 'reset_defaults',
                     'use_preset'], '.control.settings'),
    **dict.fromkeys(['load_settings', 'save_settings'], '.control.settings_files'),
    **dict.fromkeys(['RotorCoupling'], '.core.energies'),
    **dict.fromkeys(['linearize'], '.control.analysis'),
    **dict.fromkeys(['Drive', 'Robot'], '.core.chain'),
    **dict.fromkeys(['Elbow', 'Kinematics', 'inverse_kinematics'], '.core.kinematics'),
    **dict.fromkeys(['Model', 'ModelKind', 'build_model'], '.core.models'),
    **dict.fromkeys(['load_parameters', 'save_parameters'], '.core.param_files'),
    **dict.fromkeys(['load_robot'], '.core.urdf'),
    **dict.fromkeys(['base_regressor'], '.core.spatial_regressor'),
    **dict.fromkeys(['joint_gains', 'JointMsacSettings', 'JointNonadaptiveSettings',
                     'JointSliSettings'],
                    '.control.joint_space'),
    **dict.fromkeys(['task_gains', 'TaskMsacSettings', 'TaskNonadaptiveSettings'],
                    '.control.task_space'),
    **dict.fromkeys(['JointTrajectory', 'read_joint_trajectory'], '.sim.joint_moves'),
    **dict.fromkeys(['simulate_robot'], '.sim.robot_run'),
    **dict.fromkeys(['task_line', 'task_circle'], '.sim.task_paths'),
    **dict.fromkeys(['ArmParameters', 'Friction', 'Joint', 'Link', 'ParameterLayout', 'Rotor',
                     'StateLayout', 'paper_parameters'], '.core.params'),
    **dict.fromkeys(['evaluate'], '.sim.metrics'),
    **dict.fromkeys(['point_to_point', 'read_trajectory', 'sampled_path'], '.sim.moves'),
    **dict.fromkeys(['samples_table', 'write_samples'], '.sim.output'),
    **dict.fromkeys(['SimResult', 'SimulationDiverged', 'simulate'], '.sim.simulate'),
    **dict.fromkeys(['SweepSpec', 'load_sweep', 'sweep'], '.sim.sweep'),
    **dict.fromkeys(['Trajectory', 'circle', 'fitted_square', 'line', 'square'],
                    '.sim.trajectory'),
    **dict.fromkeys(['compare'], '.study.candidate'),
}

__all__ = [
    "ArmParameters", "Drive", "Robot", "load_robot", "base_regressor", "Elbow", "Friction", "Joint", "Kinematics",
    "Link", "MSAC", "Model", "ModelKind", "MsacSettings", "SLI", "SliSettings", "NONADAPTIVE",
    "NonadaptiveSettings", "ParameterLayout", "Trajectory",
    "ReferenceSettings", "Rotor", "RotorCoupling", "SimResult", "SimulationDiverged",
    "StateLayout", "Tracks", "build_model", "circle", "compare", "evaluate", "fitted_square",
    "inverse_kinematics", "line", "linearize", "load_parameters", "load_settings",
    "paper_parameters", "point_to_point", "read_trajectory", "samples_table", "sampled_path",
    "save_parameters", "save_settings", "simulate", "square", "sweep", "SweepSpec",
    "load_sweep", "write_samples", "joint_gains", "JointMsacSettings", "JointNonadaptiveSettings",
    "JointSliSettings",
    "JointTrajectory", "read_joint_trajectory", "simulate_robot", "task_line", "task_circle",
    "task_gains", "TaskMsacSettings", "TaskNonadaptiveSettings", "set_defaults", "reset_defaults",
    "use_preset",
]

#: former name -> (new name, why): still read, with a DeprecationWarning, until 0.3
_RENAMED = {"Path": ("Trajectory", "Path clashed with pathlib.Path"),
            **{f"{law}Gains": (f"{law}Settings", "a law has settings, not only gains")
               for law in ("Msac", "Nonadaptive", "Sli", "JointMsac", "JointNonadaptive",
                           "JointSli", "TaskMsac", "TaskNonadaptive")}}

_SUBMODULES = ("core", "control", "sim", "study", "codegen", "cli", "files", "schema",
               "testing")


def __getattr__(name: str):
    if name in _RENAMED:                         # the names before 0.3 (one release)
        import warnings
        new, why = _RENAMED[name]
        warnings.warn(f"fjmodel.{name} is now fjmodel.{new} ({why})", DeprecationWarning,
                      stacklevel=2)
        return __getattr__(new)
    if name in _LAZY:
        import importlib
        value = getattr(importlib.import_module(_LAZY[name], __name__), name)
        globals()[name] = value                  # once: later lookups are plain
        return value
    if name in _SUBMODULES:                      # fjmodel.testing after import fjmodel
        import importlib
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module 'fjmodel' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_LAZY))
