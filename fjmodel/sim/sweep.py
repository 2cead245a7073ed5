"""Monte-Carlo sweeps of the closed loop on Dask (``fjm sweep``, ``fjmodel.sweep``).

A sweep is a ``SweepSpec``: the arm, the law and its settings, the reference model, the path,
and the distributions of what varies::

    runs = 1000
    seed = 1
    model = "nonlinear"                      # linear | nonlinear
    controller = "msac"                      # any registered law
    params = "examples/arms/paper_2link.toml"   # optional; default the paper's arm
    settings = "examples/settings/my_msac.toml"   # optional: the law's settings and reference
                                             # model (fjmodel.control.settings_files);
                                             # default: the law's defaults
    trajectory = "examples/trajectories/pick_and_place.toml"   # optional; default the
                                             # square every command runs (the paper's, or
                                             # the one fitted to a params arm)
    laps = 1                                 # laps of that square (optional)
    t_end = 60.0                             # optional; default the path's duration
    [vary]
    "joints.stiffness" = {uniform = [200.0, 800.0]}     # every joint, one value per run
    "joints[1].a2" = {normal = [500.0, 50.0]}           # one joint
    "links.mass" = {lognormal = [0.4, 0.1]}             # ln-mean, ln-sd
    "rotors.inertia" = {choice = [0.5, 1.0, 2.0]}
    "settings.gamma_pp" = {uniform = [100.0, 200.0]}    # the law's settings (MsacSettings)
    "reference.wn" = {uniform = [5.0, 15.0]}            # the reference model

A robot from its URDF (the drawn robot is the plant; the law, its gains by the stated rule
of ``joint_gains`` / ``task_gains``, keeps the nominal robot's numbers)::

    urdf = "example-robot-data:panda"        # or a path to ROBOT.urdf
    drives = "panda_drives.toml"
    lock = ["panda_finger_joint1", "panda_finger_joint2"]
    model = "linear"                         # rigid | linear | nonlinear
    controller = "msac"                      # nonadaptive | msac | sli (joint space)
    space = "joint"                          # or "task" (nonadaptive | msac)
    trajectory = "panda_pick_place.toml"     # joint waypoints, required
    [vary]
    "drives.stiffness" = {uniform = [3500.0, 10500.0]}   # every drive (k, Jm, N, d, ...)
    "drives[6].damping" = {uniform = [1.0, 3.0]}        # one drive (0-based)
    "bodies[6].mass" = {normal = [1.5, 0.15]}           # a body, its inertia scaled with it

Every run of an arm's sweep is a model of one structure: the nonlinear model's rotor
coupling is the one ``build_model`` gives the base arm (the paper's ``as_printed`` on the
paper's arm, ``energy`` on any other), and its effects are the base arm's and those its
[vary] keys can switch on (a joint damping drawn from the paper's undamped arm: every run
has the damping term, a draw of 0 too). So a sweep of the paper's nonlinear arm is the
paper's model at other numbers (its base draw reproduces ``fjm simulate``), and every
draw shares one compiled loop.

Run k draws its values from ``numpy.random.default_rng([seed, k])``: the same run gets the
same values whatever the cluster, the order or a resumption. Runs go to **Dask
distributed** in batches (a ``LocalCluster`` of processes by default, or the scheduler at
``scheduler``); each finished batch is written at once, atomically, as a Parquet part
(pyarrow) of the output folder, one row per run (its index, seed, drawn values, status,
divergence time and cause, metrics): results stream to disk, a killed worker's batch is
recomputed by Dask and written once, and a re-run of an interrupted sweep skips the parts
already written. A run that diverges is a row (``status = "diverged"``), not a failure of
the sweep; a sweep none of whose runs is valid is (``SweepResult.all_invalid``, the reason
named). At most a few batches per worker are in flight at once, so a sweep of 1e7 runs
starts at once and its client's memory stays flat. A resumed sweep checks the contents of
its input files (a hash of each, in ``sweep.json``), never only their names. At the end:
``summary.json`` and ``histogram.png``.
"""

from __future__ import annotations

import dataclasses
import json
import math
import sys
import time
from functools import lru_cache
from dataclasses import InitVar, dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..core.choices import Range
from ..deprecation import former_key
from ..files import input_path, read_toml, replacing, write_text

if TYPE_CHECKING:                         # an annotation only: pyarrow is imported where read
    import pyarrow

__all__ = ["Distribution", "SweepSpec", "load_sweep", "run_one", "run_batch", "sweep",
           "SweepResult", "read_results", "BATCH_SIZE", "batch_size_for"]

#: runs per Dask task (large enough to amortize scheduling, small enough to balance)
BATCH_SIZE = 25


def batch_size_for(runs: int) -> int:
    """Runs per task by default: ``runs`` / 16 within [BATCH_SIZE, 100] (a task costs the
    client a Parquet part and the cluster a round trip, ~20 ms on two cores: few large
    batches for a long sweep, enough of them to keep every worker busy for a short one);
    a function of ``runs`` alone, so a resumed sweep cuts its batches the same way."""
    return min(100, max(BATCH_SIZE, runs // 16))
_KINDS = {"uniform": 2, "normal": 2, "lognormal": 2, "choice": None, "fixed": 1}
_TARGETS = ("joints", "links", "rotors", "friction", "motor_friction", "settings", "reference",
            "gravity")
#: ``urdf = "example-robot-data:panda"`` names a URDF of example-robot-data
EXAMPLE_PREFIX = "example-robot-data:"
#: a URDF robot's sweep varies its drives and its bodies' masses (in the plant only: the
#: law keeps the nominal robot's numbers, as a controller designed on it would)
_ROBOT_TARGETS = ("drives", "bodies")
#: the drive fields a robot's sweep may draw (``Drive``'s numbers)
_DRIVE_FIELDS = ("stiffness", "rotor_inertia", "gear_ratio", "damping", "torque_limit", "a1",
                 "k_sw", "a_sw")


@dataclass(frozen=True)
class Distribution:
    """What one varied quantity draws from: uniform [a, b], normal (mean, sd), lognormal
    (mean, sd of its logarithm), choice (values), fixed (value)."""

    kind: str
    args: tuple[float, ...]

    def __post_init__(self) -> None:
        if self.kind not in _KINDS:
            raise ValueError(f"distribution {self.kind!r}: allowed {', '.join(_KINDS)}")
        n = _KINDS[self.kind]
        if (n is not None and len(self.args) != n) or (n is None and not self.args):
            raise ValueError(f"{self.kind} needs {n or 'one or more'} numbers; got "
                             f"{list(self.args)}")
        if not all(isinstance(a, (int, float)) and not isinstance(a, bool) and
                   math.isfinite(a) for a in self.args):
            raise ValueError(f"{self.kind}: expected finite numbers; got {list(self.args)}")
        if self.kind == "uniform" and not self.args[0] <= self.args[1]:
            raise ValueError(f"uniform [{self.args[0]}, {self.args[1]}]: the low end must not "
                             "exceed the high end")
        if self.kind in ("normal", "lognormal") and self.args[1] < 0:
            raise ValueError(f"{self.kind}: the standard deviation must be >= 0")

    def draw(self, rng: np.random.Generator) -> float:
        a = self.args
        if self.kind == "uniform":
            return float(rng.uniform(a[0], a[1]))
        if self.kind == "normal":
            return float(rng.normal(a[0], a[1]))
        if self.kind == "lognormal":
            return float(rng.lognormal(a[0], a[1]))
        if self.kind == "choice":
            return float(a[int(rng.integers(len(a)))])
        return float(a[0])


@dataclass(frozen=True)
class SweepSpec:
    """A Monte-Carlo sweep (the module docstring's schema; ``load_sweep`` reads its file).

    Parameters
    ----------
    runs : int
        In [1, 1e7].
    seed : int, optional
        Run k draws from ``default_rng([seed, k])``.
    model, controller : str, optional
        The model and the law.
    params, settings, trajectory : str, optional
        Files: the arm, the law's settings, the path.
    laps : int, optional
        Laps of the default square.
    t_end : float, optional
        Stop earlier [s].
    rtol, atol : float, optional
        The integrator's tolerances (default the defaults table's ``sweep.rtol``,
        ``sweep.atol``: ``Tolerances``).
    vary : dict of Distribution, optional
        What each run draws.
    urdf, drives : str, optional
        A robot's URDF and drives file (a robot's sweep).
    lock : tuple of str, optional
        Its joints held.
    space : str, optional
        ``"joint"`` or ``"task"``, the robot's law.
    defaults : dict, optional
        Changes to the defaults table its settings are built with (``set_defaults``' keys;
        a sweep file's ``[defaults]``); the table in force when the spec is made by
        default, carried to the workers.
    gains : str, optional
        ``settings``' name before 0.3 (read with a notice).
    """

    runs: int
    seed: int = 0
    model: str = "nonlinear"
    controller: str = "msac"
    params: str | None = None
    settings: str | None = None
    trajectory: str | None = None
    laps: int = 1
    t_end: float | None = None
    rtol: float | None = None
    atol: float | None = None
    vary: dict = field(default_factory=dict)
    urdf: str | None = None
    drives: str | None = None
    lock: tuple = ()
    space: str = "joint"
    #: the defaults table its settings are built with (``set_defaults``): the one in force
    #: when the spec is made, carried to the workers
    defaults: dict = field(default_factory=lambda: dict(_presets().defaults))
    #: ``settings``' name before 0.3 (read with a notice)
    gains: InitVar[str | None] = None

    def __post_init__(self, gains) -> None:
        if gains is not None:
            if self.settings is not None:
                raise ValueError("give the settings file once (settings =; gains is its "
                                 "name before 0.3)")
            former_key("sweep", "gains", "settings")
            object.__setattr__(self, "settings", gains)
        if any(name.startswith("gains.") for name in self.vary):
            former_key("sweep", "vary.gains.*", "vary.settings.*")
            object.__setattr__(self, "vary", {("settings." + k[6:] if k.startswith("gains.")
                                               else k): v for k, v in self.vary.items()})
        from ..control.settings import checked_defaults, tolerances
        object.__setattr__(self, "defaults", {**_presets().defaults, **checked_defaults(
            self.defaults, "defaults")})
        rtol, atol = tolerances("sweep", self.rtol, self.atol, kind="sweep", table=self.defaults)
        object.__setattr__(self, "rtol", rtol)
        object.__setattr__(self, "atol", atol)
        if isinstance(self.runs, bool) or not isinstance(self.runs, int) or \
                not 1 <= self.runs <= 10_000_000:
            raise ValueError(f"runs = {self.runs!r}: allowed range [1, 1e7] (an integer)")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ValueError(f"seed = {self.seed!r}: allowed a non-negative integer")
        if isinstance(self.laps, bool) or not isinstance(self.laps, int) or \
                not 1 <= self.laps <= 1000:
            raise ValueError(f"laps = {self.laps!r}: allowed range [1, 1000] (an integer)")
        if self.urdf is not None:
            self._check_robot()
        elif self.model not in ("linear", "nonlinear"):
            raise ValueError(f"model = {self.model!r}: allowed linear, nonlinear")
        else:
            if self.drives is not None or self.lock or self.space != "joint":
                raise ValueError("drives, lock and space go with urdf (a robot's sweep)")
            from ..control.law import law_named
            law_named(self.controller)
        if self.t_end is not None:
            Range(0, 1e6, low_open=True, unit="s").check("sweep", "t_end", self.t_end)
        for key in ("params", "settings", "trajectory", "urdf", "drives"):
            if getattr(self, key) is not None and not isinstance(getattr(self, key), str):
                raise ValueError(f"{key} = {getattr(self, key)!r}: expected a file path")
        if self.trajectory is not None and self.laps != 1:
            raise ValueError("laps shape the default square; a trajectory file is the path "
                             "itself (repeat it in its file)")
        for name in self.vary:
            _parse_target(name, robot=self.urdf is not None)
        if self.urdf is not None:
            _check_robot_targets(self)      # the robot built and its draws checked now
            return
        _base(self)                 # the files read and checked now, not in the cluster
        _check_targets(self)

    def _check_robot(self) -> None:
        from ..control.joint_space import JOINT_LAWS
        from ..control.task_space import TASK_LAWS
        if isinstance(self.urdf, str) and self.urdf.startswith(EXAMPLE_PREFIX):
            from ..core.urdf import example_urdf
            object.__setattr__(self, "urdf", str(example_urdf(self.urdf[len(EXAMPLE_PREFIX):])))
        if self.model not in ("rigid", "linear", "nonlinear"):
            raise ValueError(f"model = {self.model!r}: allowed rigid, linear, nonlinear")
        if self.space not in ("joint", "task"):
            raise ValueError(f"space = {self.space!r}: allowed joint, task")
        laws = TASK_LAWS if self.space == "task" else JOINT_LAWS
        if self.controller not in laws:
            raise ValueError(f"controller = {self.controller!r}: the {self.space}-space laws "
                             f"are {', '.join(laws)}")
        for key in ("params", "settings"):
            if getattr(self, key) is not None:
                raise ValueError(f"{key}: a robot's sweep (urdf) takes its gains by the rule "
                                 "and its robot from urdf and drives")
        if self.trajectory is None:
            raise ValueError("urdf: give trajectory = MOVES.toml (joint waypoints)")
        if not isinstance(self.lock, (list, tuple)) or not all(isinstance(j, str)
                                                              for j in self.lock):
            raise ValueError(f"lock = {self.lock!r}: expected a list of joint names")
        object.__setattr__(self, "lock", tuple(self.lock))

    def inputs(self) -> dict:
        """{key: sha256 of the file's contents} of every input file the sweep reads."""
        import hashlib
        out = {}
        for key in ("params", "settings", "trajectory", "urdf", "drives"):
            name = getattr(self, key)
            if name is not None:
                out[key] = hashlib.sha256(Path(name).read_bytes()).hexdigest()
        return out

    def to_json(self) -> dict:
        d = dataclasses.asdict(self)
        d["vary"] = {k: {v.kind: list(v.args)} for k, v in self.vary.items()}
        d["lock"] = list(self.lock)           # as JSON reads it back
        return d


def _parse_target(name: str, robot: bool = False) -> tuple[str, int | None, str]:
    """'joints[1].a2' -> ('joints', 1, 'a2'); 'gravity' -> ('gravity', None, ''); a
    robot's: 'drives[2].stiffness', 'bodies.mass'."""
    head, _, attr = name.partition(".")
    index = None
    if "[" in head:
        head, _, rest = head.partition("[")
        if not rest.endswith("]") or not rest[:-1].isdigit():
            raise ValueError(f"vary: {name!r}: write group[index].field, e.g. joints[0].stiffness")
        index = int(rest[:-1])
    groups = _ROBOT_TARGETS if robot else _TARGETS
    if head not in groups:
        raise ValueError(f"vary: {name!r}: allowed groups {', '.join(groups)}"
                         + (" (a robot's sweep)" if robot else ""))
    if (head == "gravity") != (attr == ""):
        raise ValueError(f"vary: {name!r}: write group.field (gravity alone for gravity)")
    return head, index, attr


def _check_targets(spec: "SweepSpec") -> None:
    """Every [vary] key names a field the run has (of the arm's links, joints, ...; of the
    law's settings; of the reference model) and an index the arm has: refused when the
    file is read, not after the cluster started."""
    from ..control.law import law_named
    from ..control.settings import ReferenceSettings
    from ..core.params import Friction, Joint, Link, Rotor
    kinds = {"links": Link, "rotors": Rotor, "joints": Joint, "friction": Friction,
             "motor_friction": Friction, "settings": law_named(spec.controller).settings_type,
             "reference": ReferenceSettings}
    n_links = None
    for name in spec.vary:
        head, index, attr = _parse_target(name)
        if head == "gravity":
            continue
        fields = [f.name for f in dataclasses.fields(kinds[head]) if not f.name.startswith("_")]
        if attr not in fields:
            raise ValueError(f"vary: {name!r}: {kinds[head].__name__} has no field {attr!r}; "
                             f"allowed: {', '.join(fields)}")
        if index is not None:
            if n_links is None:
                n_links = _base(spec)[0].n_links      # (cached: read once)
            if index >= n_links:
                raise ValueError(f"vary: {name!r}: the arm has {n_links} {head} (indices 0 to "
                                 f"{n_links - 1})")
    _check_read(spec)


def _check_read(spec: "SweepSpec") -> None:
    """Refuse a [vary] key whose numbers the runs' model never reads (Spong's k in the
    nonlinear model, whose joint is a1, a2, k_sw, a_sw; link friction in a model the arm's
    friction_scope leaves it out of): its draws would change no run, silently. Read off the
    base arm's model (its Functions' dependence on p; the links' lengths are read by the
    kinematics). A field with a neutral value (gears, damping, torque limits, motor
    friction, gravity) and the link friction of a friction_scope = "all" arm are switched
    on by a draw (a model with that effect): never refused."""
    import numpy as np

    from ..core.params import FrictionScope, ParameterLayout
    params = _base(spec)[0]
    model = _model(spec, params)
    read = np.zeros(model.p.size, dtype=bool)
    for f in model.functions.values():
        if "p" in f.name_in():
            for out in f.name_out():
                read |= np.array(f.which_depends("p", [out], 1, False), dtype=bool)
    layout = ParameterLayout(params.n_links)
    for name in spec.vary:
        head, index, attr = _parse_target(name)
        field = _field(head, attr)
        if field is None or field.neutral is not None or field.short == "l" or \
                (head == "friction" and params.friction_scope is FrictionScope.ALL):
            continue
        links = range(params.n_links) if index is None else [index]
        if not any(read[layout.index(field.short, i)] for i in links):
            raise ValueError(f"vary: {name!r}: the {spec.model} model does not read "
                             f"{field.owner}.{attr} on this arm"
                             + (f" (friction_scope = {params.friction_scope.value!r})"
                                if head == "friction" else "")
                             + ": its draws would change no run")


def _field(head: str, attr: str):
    """The entry of p (``ParameterLayout.FIELDS``) a [vary] target names, or None (the
    gravity, a law's or the reference model's setting)."""
    from ..core.params import ParameterLayout
    return next((f for f in ParameterLayout.FIELDS if f.group == head and f.attr == attr),
                None)


def _presets():
    from ..control import presets
    return presets


def _defaults_key(spec: "SweepSpec") -> tuple:
    return tuple(sorted(spec.defaults.items()))


def _base(spec: "SweepSpec"):
    """(params, settings, reference, path) of the sweep before any draw (read once per
    worker: the files' contents are checked against the manifest's hashes)."""
    return _load_base(spec.params, spec.settings, spec.trajectory, spec.controller, spec.laps,
                      tuple(sorted(spec.inputs().items())), _defaults_key(spec))


@lru_cache(maxsize=8)
def _load_base(params_file, settings_file, trajectory_file, controller, laps, contents,
               defaults=()):
    """(keyed by the files' contents too: an edited file is read again, never served
    from the cache; and by the spec's defaults table, in force while it is read, in this
    worker too)"""
    from contextlib import nullcontext

    from ..control.settings import defaults_as
    with defaults_as(dict(defaults)) if defaults else nullcontext():
        return _read_base(params_file, settings_file, trajectory_file, controller, laps)


def _read_base(params_file, settings_file, trajectory_file, controller, laps):
    from ..control.law import law_named
    from ..control.settings import ReferenceSettings
    from ..control.settings_files import load_settings
    from ..core.param_files import load_parameters
    from ..core.params import paper_parameters
    from .trajectory import default_square
    params = load_parameters(params_file) if params_file else paper_parameters()
    if settings_file:
        settings, reference = load_settings(settings_file)
        if settings.law.name != controller:
            raise ValueError(f"settings = {settings_file!r} is for the {settings.law.name} law; the "
                             f"sweep's controller is {controller}")
        reference = reference or ReferenceSettings()
    else:
        settings, reference = law_named(controller).settings_type(), ReferenceSettings()
    if trajectory_file:
        from .moves import read_trajectory
        path = read_trajectory(trajectory_file)
    else:
        path = default_square(params if params_file else None, None, laps)
    return params, settings, reference, path


def load_sweep(path) -> SweepSpec:
    """A ``SweepSpec`` from a TOML file (the schema above); one line per error.

    Parameters
    ----------
    path : str or pathlib.Path
        The sweep file.

    Returns
    -------
    SweepSpec
    """
    from ..schema import Reader
    path = input_path(path, "load_sweep")
    data = read_toml(path)
    r = Reader(str(path))
    r.keys("", data, [f.name for f in dataclasses.fields(SweepSpec)] + ["gains"])
    vary = {}
    for name, d in r.table("vary", data.get("vary") or {}).items():
        if not isinstance(d, dict) or len(d) != 1:
            raise r.fail(f"vary.{name}", "expected one distribution, e.g. "
                         "{uniform = [200.0, 800.0]}")
        (kind, args), = d.items()
        args = args if isinstance(args, list) else [args]
        vary[name] = r.build(f"vary.{name}", Distribution, kind=kind, args=tuple(args))
    base = path.parent          # file paths inside a sweep file are relative to it
    for key in ("params", "settings", "trajectory", "urdf", "drives"):
        if isinstance(data.get(key), str) and not Path(data[key]).is_absolute() and \
                not Path(data[key]).exists() and (base / data[key]).exists():
            data[key] = str(base / data[key])
    try:
        return SweepSpec(**{**data, "vary": vary})
    except (ValueError, TypeError, OSError) as err:
        raise ValueError(f"{path}: {err}") from None


def _draw(spec: SweepSpec, index: int) -> dict:
    rng = np.random.default_rng([spec.seed, index])
    return {name: d.draw(rng) for name, d in sorted(spec.vary.items())}


def _draws(spec: SweepSpec, indices) -> list[dict]:
    """``_draw`` of each run of ``indices``, value for value (the batch's seeding computed
    at once: ``run_seeds``)."""
    from .run_seeds import run_generators
    vary = sorted(spec.vary.items())
    return [{name: d.draw(rng) for name, d in vary}
            for rng in run_generators(spec.seed, indices)]


def _apply(spec: SweepSpec, values: dict, base=None):
    """(params, settings, reference) with the drawn values (on ``base``, ``_base(spec)``:
    a batch reads it once)."""
    params, base_settings, base_reference, _ = _base(spec) if base is None else base
    drawn, ref = {}, {}
    groups = {g: list(getattr(params, g)) for g in ("links", "rotors", "joints", "friction",
                                                     "motor_friction")}
    gravity = params.gravity
    for name, value in values.items():
        head, index, attr = _parse_target(name)
        if head == "settings":
            drawn[attr] = value
        elif head == "reference":
            ref[attr] = value
        elif head == "gravity":
            gravity = value
        else:
            items = groups[head]
            picks = range(len(items)) if index is None else [index]
            for i in picks:
                if i >= len(items):
                    raise ValueError(f"vary: {name!r}: the arm has {len(items)} {head}")
                if not hasattr(items[i], attr):
                    raise ValueError(f"vary: {name!r}: {type(items[i]).__name__} has no "
                                     f"field {attr!r}")
                items[i] = dataclasses.replace(items[i], **{attr: value})
    params = dataclasses.replace(params, **groups, gravity=gravity)
    settings = dataclasses.replace(base_settings, **drawn) if drawn else base_settings
    reference = dataclasses.replace(base_reference, **ref) if ref else base_reference
    return params, settings, reference


def _structure(spec: SweepSpec, base=None) -> tuple:
    """(rotor coupling, features) of every run's model: the base arm's (``build_model``'s
    rule: the paper's coupling on the paper's arm), and every effect a [vary] key can
    switch on (a damping, gear ratio, torque limit, motor friction or gravity drawn from a
    neutral base; link friction where the arm's friction_scope carries it). So each run,
    whatever its draw, is a model of one structure: a draw at the neutral value runs the
    same model as its neighbours, and the sweep batches in one compiled loop."""
    from ..core.models import Features, ModelKind
    from ..core.params import FrictionScope, paper_parameters
    kind = ModelKind.parse(spec.model)
    params = (_base(spec) if base is None else base)[0]
    coupling = kind.default_coupling_for(params == paper_parameters())   # build_model's
    switched = {}
    for name in spec.vary:
        head, _, attr = _parse_target(name)
        if head == "gravity":
            switched["gravity"] = True
        elif head == "friction" and params.friction_scope is FrictionScope.ALL:
            switched["link_friction"] = True
        field = _field(head, attr)
        if field is not None and field.feature:
            switched[field.feature] = True
    return coupling, dataclasses.replace(Features.of(params), **switched)


def _model(spec: SweepSpec, params):
    """The drawn arm's model, of the sweep's structure (``_structure``)."""
    from ..core.models import build_model
    coupling, features = _structure(spec)
    return build_model(spec.model, params, rotor_coupling=coupling, features=features)


def run_one(spec: SweepSpec, index: int) -> dict:
    """One run of the sweep: its row (never raises for a run that diverges or whose draw
    is out of range: the row says so)."""
    from .metrics import evaluate
    from .simulate import SimulationDiverged, simulate
    values = _draw(spec, index)
    row = {"run": index, "seed": spec.seed, **{f"vary:{k}": v for k, v in values.items()},
           "status": "ok", "diverged_at_s": math.nan, "cause": ""}
    if spec.urdf is not None:
        return _run_robot(spec, values, row)
    try:
        params, settings, reference = _apply(spec, values)
        model = _model(spec, params)
        result = simulate(model, _base(spec)[3], settings, reference,
                          t_end=spec.t_end,
                          rtol=spec.rtol, atol=spec.atol)
    except SimulationDiverged as err:
        return {**row, "status": "diverged", "diverged_at_s": err.t, "cause": err.reason,
                **_metrics(None)}
    except ValueError as err:
        return {**row, "status": "invalid", "cause": str(err), **_metrics(None)}
    return {**row, **_metrics(evaluate(result))}


_METRIC_COLUMNS = ("overshoot_max_m", "rms_error_desired_m", "max_error_desired_m",
                   "peak_torque_Nm", "peak_torque_after_transient_Nm", "final_gain_max")


def _metrics(m) -> dict:
    if m is None:
        return {k: math.nan for k in _METRIC_COLUMNS}
    return {"overshoot_max_m": max(m.overshoot_m, default=0.0),
            "rms_error_desired_m": m.rms_error_desired_m,
            "max_error_desired_m": m.max_error_desired_m,
            "peak_torque_Nm": max(m.peak_torque_Nm),
            "peak_torque_after_transient_Nm": max(m.peak_torque_after_transient_Nm),
            "final_gain_max": max(m.final_gains, default=math.nan)}


def _robot_base(spec: SweepSpec):
    """(model, gains, trajectory) of a robot's sweep (built once per worker, keyed by the
    files' contents)."""
    return _load_robot(spec.urdf, spec.drives, spec.lock, spec.model, spec.controller,
                       spec.space, spec.trajectory, tuple(sorted(spec.inputs().items())))


@lru_cache(maxsize=4)
def _load_robot(urdf, drives, lock, kind, controller, space, trajectory, contents):
    from ..control.joint_space import joint_gains
    from ..control.task_space import task_gains
    from ..core.spatial import build_spatial_model
    from ..core.urdf import load_robot
    from .joint_moves import read_joint_trajectory
    robot = load_robot(urdf, drives=drives, locked=lock)
    model = build_spatial_model(kind, robot)
    moves = read_joint_trajectory(trajectory, robot.n_joints)
    rule = task_gains if space == "task" else joint_gains
    return model, rule(model, controller, moves.start), moves


def _check_robot_targets(spec: SweepSpec) -> None:
    """Every [vary] key of a robot's sweep names a drive field or a body's mass of the
    robot, an index it has: refused when the file is read."""
    model, _, _ = _robot_base(spec)
    n = model.n_links
    bodies = model.robot.bodies
    for name in spec.vary:
        head, index, attr = _parse_target(name, robot=True)
        if head == "drives":
            if not model.flexible and attr != "torque_limit":
                raise ValueError(f"vary: {name!r}: a rigid model has no drive {attr}")
            if attr not in _DRIVE_FIELDS:
                raise ValueError(f"vary: {name!r}: a drive has no field {attr!r}; allowed: "
                                 f"{', '.join(_DRIVE_FIELDS)}")
            if index is not None and index >= n:
                raise ValueError(f"vary: {name!r}: the robot has {n} drives (indices 0 to "
                                 f"{n - 1})")
        else:
            if attr != "mass":
                raise ValueError(f"vary: {name!r}: a body's field is mass (its inertia "
                                 "scaled with it)")
            if index is not None and index >= len(bodies):
                raise ValueError(f"vary: {name!r}: the robot has {len(bodies)} bodies "
                                 f"(indices 0 to {len(bodies) - 1})")


def _robot_plant(spec: SweepSpec, values: dict) -> np.ndarray:
    """The drawn robot's parameter vector: its drives with the drawn fields, a body with
    the drawn mass and its inertia scaled by the same factor (the same shape, heavier),
    each checked by ``Drive`` and ``Body`` as a file's would be (a one-line error)."""
    import dataclasses

    from ..core.spatial import pack_parameters
    model, _, _ = _robot_base(spec)
    robot = model.robot
    drives, bodies = list(robot.drives), list(robot.bodies)
    for name, value in values.items():
        head, index, attr = _parse_target(name, robot=True)
        items = drives if head == "drives" else bodies
        for i in range(len(items)) if index is None else [index]:
            if head == "drives":
                items[i] = dataclasses.replace(items[i], **{attr: value})
            else:
                b = items[i]
                items[i] = dataclasses.replace(b, mass=value,
                                               inertia=np.asarray(b.inertia) * value / b.mass)
    return pack_parameters(dataclasses.replace(robot, drives=tuple(drives),
                                               bodies=tuple(bodies)))


def _run_robot(spec: SweepSpec, values: dict, row: dict) -> dict:
    from .diverged import SimulationDiverged
    from .robot_run import simulate_robot
    try:
        model, gains, moves = _robot_base(spec)
        run = simulate_robot(model, moves, gains, t_end=spec.t_end, rtol=spec.rtol,
                             atol=spec.atol, plant=_robot_plant(spec, values))
    except SimulationDiverged as err:
        return {**row, "status": "diverged", "diverged_at_s": err.t, "cause": err.reason,
                **_robot_metrics(None)}
    except ValueError as err:
        return {**row, "status": "invalid", "cause": str(err), **_robot_metrics(None)}
    return {**row, **_robot_metrics(run.metrics())}


_ROBOT_METRIC_COLUMNS = ("max_tip_error_m", "final_tip_error_m", "max_error_rad",
                         "final_error_rad", "peak_torque_Nm", "reached")


def _robot_metrics(m) -> dict:
    if m is None:
        return {k: math.nan for k in _ROBOT_METRIC_COLUMNS}
    return {**{k: m[k] for k in _ROBOT_METRIC_COLUMNS[:4]},
            "peak_torque_Nm": max(m["peak_torque_Nm"]), "reached": float(m["reached"])}


def run_batch(spec: SweepSpec, batch: int, size: int = BATCH_SIZE) -> list[dict]:
    """The rows of batch ``batch`` (runs batch·size … min(runs, (batch+1)·size) − 1): an
    arm's runs through one ``batch.RunBatch`` (the loop compiled and the path prepared once,
    each run's bounds and figures taken in C; a run alone gives the same row bit for bit),
    a run it hands back (diverged, refused) and a robot's through ``run_one``."""
    first = batch * size
    indices = range(first, min(spec.runs, first + size))
    if spec.urdf is None:
        runner = _runner(spec)
        if runner is not None:
            return _batched(spec, runner, indices)
    return [run_one(spec, k) for k in indices]


def _runner(spec: SweepSpec):
    """The worker's ``RunBatch`` of the sweep's loop (None without a C compiler)."""
    return _load_runner(spec.params, spec.settings, spec.trajectory, spec.controller, spec.laps,
                        tuple(sorted(spec.inputs().items())), _defaults_key(spec), spec.model,
                        spec.t_end, spec.rtol, spec.atol, _structure(spec))


@lru_cache(maxsize=8)
def _load_runner(params_file, settings_file, trajectory_file, controller, laps, contents,
                 defaults, model, t_end, rtol, atol, structure):
    from ..core.models import build_model
    from .batch import RunBatch
    params, settings, reference, path = _load_base(params_file, settings_file, trajectory_file,
                                                   controller, laps, contents, defaults)
    coupling, features = structure                  # _structure: every run's model's
    base = build_model(model, params, rotor_coupling=coupling, features=features)
    try:
        return RunBatch(base, path, settings, reference, t_end=t_end, rtol=rtol, atol=atol)
    except ValueError:               # no C compiler: each run through simulate's fallback
        return None


def _batched(spec: SweepSpec, runner, indices) -> list[dict]:
    from ..core.models import Model
    from .batch import Draw
    rows, draws, slots = [], [], []
    base = _base(spec)           # once per batch (it hashes the input files, as a key)
    for k, values in zip(indices, _draws(spec, indices)):
        row = {"run": k, "seed": spec.seed, **{f"vary:{n}": v for n, v in values.items()},
               "status": "ok", "diverged_at_s": math.nan, "cause": ""}
        try:
            params, settings, reference = _apply(spec, values, base)
            # the drawn arm on the runner's derivation (_model's: the sweep's structure)
            draws.append(Draw(Model(runner.symbolic, params), settings, reference))
        except ValueError as err:
            rows.append({**row, "status": "invalid", "cause": str(err), **_metrics(None)})
            continue
        slots.append(len(rows))
        rows.append(row)
    for slot, figures in zip(slots, runner.run(draws)):
        rows[slot] = {**rows[slot], **figures} if figures is not None else \
            run_one(spec, rows[slot]["run"])          # simulate names why
    return rows


def _part(out: Path, batch: int) -> Path:
    return out / f"part-{batch:06d}.parquet"


def _write_part(out: Path, batch: int, rows: list[dict]) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq
    table = pa.Table.from_pylist(rows)
    with replacing(_part(out, batch)) as tmp:
        pq.write_table(table, tmp)


def read_results(out) -> pyarrow.Table:
    """Every row written so far (all parts of the folder), by run."""
    import pyarrow as pa
    import pyarrow.parquet as pq
    parts = sorted(Path(out).glob("part-*.parquet"))
    if not parts:
        return pa.table({"run": pa.array([], pa.int64())})
    table = pa.concat_tables([pq.read_table(p) for p in parts], promote_options="default")
    return table.sort_by("run")


@dataclass(frozen=True)
class SweepResult:
    out: Path
    runs: int
    written: int
    diverged: int
    invalid: int
    seconds: float
    skipped_batches: int
    #: the most common reason of the invalid runs ("" when none is)
    invalid_reason: str = ""

    @property
    def all_invalid(self) -> bool:
        """No run of the sweep could start: its set-up or every draw is refused."""
        return self.written > 0 and self.invalid == self.written

    def as_dict(self) -> dict:
        d = dataclasses.asdict(self)
        d["out"] = str(self.out)
        d["all_invalid"] = self.all_invalid
        return d


def _progress(done: int, total: int, diverged: int, t0: float, stream) -> None:
    if stream is None:
        return
    width = 30
    filled = int(width * done / max(total, 1))
    rate = done / max(time.time() - t0, 1e-9)
    stream.write(f"\rsweep: [{'#' * filled}{'-' * (width - filled)}] {done}/{total} runs, "
                 f"{diverged} diverged, {rate:.0f} runs/s")
    stream.flush()


def sweep(spec: SweepSpec, out, *, scheduler: str | None = None, client=None,
          n_workers: int = 2, batch_size: int | None = None, progress=True,
          figure: bool = True) -> SweepResult:
    """Run the sweep on Dask into the folder ``out`` (resuming what is there), then write
    ``summary.json`` (and ``histogram.png``).

    Parameters
    ----------
    spec : SweepSpec
        The sweep.
    out : str or pathlib.Path
        The results folder.
    scheduler : str, optional
        A Dask scheduler's address.
    client : distributed.Client, optional
        A client to use (else ``scheduler`` or a ``LocalCluster``).
    n_workers : int, optional
        The local cluster's processes (default 2).
    batch_size : int, optional
        Runs per task (default ``batch_size_for(spec.runs)``: 25 to 100).
    progress : bool or stream, optional
        Show progress (on stderr, or the stream given).
    figure : bool, optional
        Write histogram.png (default True).

    Returns
    -------
    SweepResult
    """
    try:
        from distributed import Client, LocalCluster, as_completed
    except ImportError:
        raise ImportError("sweeps run on Dask: pip install 'fjmodel[sweep]'") from None
    if not isinstance(spec, SweepSpec):
        raise ValueError(f"spec must be a SweepSpec (load_sweep(file)); got "
                         f"{type(spec).__name__}")
    if batch_size is None:
        batch_size = batch_size_for(spec.runs)
    if isinstance(batch_size, bool) or not isinstance(batch_size, int) or batch_size < 1:
        raise ValueError(f"batch_size = {batch_size!r}: allowed an integer >= 1")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    manifest = out / "sweep.json"
    inputs = spec.inputs()
    if manifest.exists():
        have = json.loads(manifest.read_text())
        if have.get("spec") != spec.to_json() or have.get("batch_size") != batch_size:
            raise ValueError(f"{out} holds another sweep (its sweep.json differs); give a new "
                             "folder or the same spec and batch size")
        changed = [k for k, v in inputs.items() if have.get("inputs", {}).get(k) != v]
        if changed:
            raise ValueError(f"{out} holds a sweep of other inputs: the contents of "
                             f"{', '.join(f'{k} = {getattr(spec, k)}' for k in changed)} "
                             "changed since it started; give a new folder")
    else:
        write_text(manifest, json.dumps({"spec": spec.to_json(), "batch_size": batch_size,
                                         "inputs": inputs}, indent=1) + "\n")
    n_batches = -(-spec.runs // batch_size)
    # the parts already written, listed once (1e7 runs must not stat 1e7 files), and the
    # batches still to run, generated lazily
    written = {int(p.stem.split("-")[1]) for p in out.glob("part-*.parquet")}
    written = {b for b in written if b < n_batches}
    todo = (b for b in range(n_batches) if b not in written)
    stream = sys.stderr if progress is True else (progress or None)
    t0 = time.time()
    own = None
    if client is None:
        if scheduler:
            client = own = Client(scheduler)
        else:
            cluster = LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True,
                                   dashboard_address=":0")
            client = own = Client(cluster)
    try:
        done = len(written) * batch_size
        diverged = 0
        # a bounded window of batches in flight: the client's memory stays flat and the
        # first results stream at once, however many runs the sweep has
        window = max(4, 4 * len(client.scheduler_info().get("workers", {})) or 8)
        pending = todo
        index = {}

        def submit(b):
            f = client.submit(run_batch, spec, b, batch_size, key=f"fjm-sweep-{b}-"
                              f"{spec.seed}", pure=False)
            index[f.key] = b
            return f

        queue = as_completed([submit(b) for _, b in zip(range(window), pending)])
        for future in queue:
            rows = future.result()
            _write_part(out, index.pop(future.key), rows)
            done += len(rows)
            diverged += sum(r["status"] == "diverged" for r in rows)
            _progress(min(done, spec.runs), spec.runs, diverged, t0, stream)
            future.release()
            nxt = next(pending, None)
            if nxt is not None:
                queue.add(submit(nxt))
        if stream is not None:
            stream.write("\n")
    finally:
        if own is not None:
            cluster = getattr(own, "cluster", None)
            own.close()
            if cluster is not None:
                cluster.close()
    table = read_results(out)
    statuses = table.column("status").to_pylist() if table.num_rows else []
    causes = [c for s, c in zip(statuses, table.column("cause").to_pylist())
              if s == "invalid"] if statuses else []
    reason = max(set(causes), key=causes.count) if causes else ""
    result = SweepResult(out, spec.runs, table.num_rows, statuses.count("diverged"),
                         statuses.count("invalid"), time.time() - t0,
                         len(written), reason)
    _summary(out, table, result, figure, robot=spec.urdf is not None)
    return result


def _summary(out: Path, table, result: SweepResult, figure: bool, robot: bool = False
             ) -> None:
    cols = {}
    for name in _ROBOT_METRIC_COLUMNS if robot else _METRIC_COLUMNS:
        if table.num_rows and name in table.column_names:
            v = np.asarray(table.column(name).to_pylist(), dtype=float)
            v = v[np.isfinite(v)]
            if v.size:
                cols[name] = {"min": float(v.min()), "p05": float(np.percentile(v, 5)),
                              "median": float(np.median(v)),
                              "p95": float(np.percentile(v, 95)), "max": float(v.max())}
    write_text(out / "summary.json", json.dumps({**result.as_dict(), "metrics": cols},
                                                indent=1) + "\n")
    if figure and table.num_rows:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from .plots import save_figure
        fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
        # the later peak torque: the initial one is set by the start's geometry and the
        # command's step, the same in every run of a parameter sweep
        labels = {"overshoot_max_m": "largest overshoot [m]",
                  "rms_error_desired_m": "RMS error from the command [m]",
                  "peak_torque_after_transient_Nm": "peak torque after the start [N·m]"}
        if robot:
            labels = {"max_tip_error_m": "tip's largest error [m]",
                      "final_error_rad": "final joint error [rad]",
                      "peak_torque_Nm": "peak torque [N·m]"}
        for ax, (name, label) in zip(axes, labels.items()):
            v = np.asarray(table.column(name).to_pylist(), dtype=float)
            ax.hist(v[np.isfinite(v)], bins=40, color="tab:blue")
            ax.set_xlabel(label)
            ax.ticklabel_format(axis="x", style="sci", scilimits=(-3, 4))
            ax.tick_params(axis="x", labelrotation=30, labelsize=8)
        axes[0].set_ylabel("runs")
        fig.suptitle(f"{result.written} runs, {result.diverged} diverged")
        fig.tight_layout()
        save_figure(fig, out / "histogram.png")
        plt.close(fig)
