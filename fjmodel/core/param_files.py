"""Your arm's parameters in a TOML file: ``load_parameters(path)`` and ``save_parameters``.

The schema (version 1). Units SI; every number is a TOML float or integer; ``inf`` is
allowed where a field says so. Links and joints are listed base to tip, one
``[[links]]`` and one ``[[joints]]`` table per link::

    schema = 1                 # optional; the only version so far
    name = "my arm"            # optional
    gravity = 9.81             # m/s², along −y of the base frame (0: a horizontal arm)
    friction_scope = "all"     # the models link friction enters: "all" (default) or
                               # "nonlinear" (the paper: Spong's eq. 10 has none)

    [[links]]
    length = 0.6               # m                                      required
    mass = 3.0                 # kg                                     required
    com = 0.3                  # m from the joint       default: length / 2
    inertia = 0.09             # kg·m² about the com    default: mass·length² / 12

    [[joints]]
    stiffness = 2000.0         # N·m/rad, Spong's k (eq. 9)             required
    rotor_inertia = 2e-4       # kg·m², the rotor's own (rotor side)    required
    gear_ratio = 50.0          # N ≥ 1 reduces; state on the link side  default 1
    damping = 0.0              # N·m·s/rad on q̇_m − q̇                   default 0
    torque_limit = inf         # N·m at the joint (link side)            default inf
    a1 = 0.0                   # N·m/rad³, the nonlinear joint (eq. 18)  default 0
    a2 = 2000.0                # N·m/rad                                default stiffness
    k_sw = 0.0                 # N·m/rad, soft windup (eq. 13)           default 0
    a_sw = 1.0                 # 1/rad²                                  default 1

    [joints.friction]          # on the link rate (eq. 14); optional, default none
    gamma1 = 0.5               # N·m      (gamma2, gamma3, gamma5: s/rad; gamma4: N·m;
    ...                        #           gamma6: N·m·s/rad; every gamma defaults to 0)

    [joints.motor_friction]    # the same form on the rotor's rate; optional

The linear model uses ``stiffness``; the nonlinear model ``a1, a2, k_sw, a_sw`` (the
defaults make it the same linear spring). The conventions (gear ratio, damping, motor
friction) are ``core.params``'. A file that breaks the schema (an unknown key, a missing
or mistyped field, a value out of range, a number of joints other than of links) is
refused with one line naming the file, the key and the allowed range.

Examples
--------
>>> import tempfile, pathlib
>>> from fjmodel import paper_parameters
>>> f = pathlib.Path(tempfile.mkdtemp()) / "paper.toml"
>>> _ = save_parameters(paper_parameters(), f, name="the paper's arm")
>>> load_parameters(f) == paper_parameters()
True
"""

from __future__ import annotations

import math
from pathlib import Path

from ..files import input_path, read_toml, write_text
from ..schema import Reader, toml_line
from .params import ArmParameters, Friction, FrictionScope, Joint, Link, ParameterLayout, Rotor

__all__ = ["load_parameters", "save_parameters", "parameters_from_dict", "SCHEMA_VERSION"]

SCHEMA_VERSION = 1


def _field(owner: str, attr: str, group: str | None = None):
    return next(f for f in ParameterLayout.FIELDS + ParameterLayout.GLOBALS
                if f.owner == owner and f.attr == attr and (group is None or f.group == group))


#: TOML key -> the Field that gives its range (core.params), per table
_LINK_KEYS = {"length": _field("Link", "length"), "mass": _field("Link", "mass"),
              "com": _field("Link", "com"), "inertia": _field("Link", "inertia")}
_JOINT_KEYS = {"stiffness": _field("Joint", "stiffness"),
               "rotor_inertia": _field("Rotor", "inertia"),
               "gear_ratio": _field("Rotor", "gear_ratio"),
               "damping": _field("Joint", "damping"),
               "torque_limit": _field("Rotor", "torque_limit"),
               "a1": _field("Joint", "a1"), "a2": _field("Joint", "a2"),
               "k_sw": _field("Joint", "k_sw"), "a_sw": _field("Joint", "a_sw")}
_FRICTION_KEYS = {f"gamma{i}": _field("Friction", f"gamma{i}", "friction") for i in range(1, 7)}
_TABLES = {"friction", "motor_friction"}
_TOP_KEYS = {"schema", "name", "gravity", "friction_scope", "links", "joints"}
_REQUIRED = {"links": ("length", "mass"), "joints": ("stiffness", "rotor_inertia")}


class _Reader(Reader):
    """The schema layer's reader with the arm file's own tables."""

    def values(self, where: str, table: dict, keys: dict) -> dict:
        return {k: self.number(where, k, v, keys[k].range) for k, v in table.items()
                if k in keys}

    def links_or_joints(self, data: dict, name: str) -> list:
        return self.array(data, name, "one table per link, base to tip")

    def required_of(self, where: str, table: dict, group: str) -> None:
        self.required(where, table, _REQUIRED[group], lambda key: _describe(group, key))

    def friction(self, where: str, table) -> Friction:
        if not isinstance(table, dict):
            raise self.fail(where, "expected a table of gamma1 ... gamma6")
        self.keys(where, table, _FRICTION_KEYS)
        v = self.values(where, table, _FRICTION_KEYS)
        return self.build(where, Friction, **{f"gamma{i}": v.get(f"gamma{i}", 0.0)
                                              for i in range(1, 7)})


def _describe(group: str, key: str) -> str:
    keys = _LINK_KEYS if group == "links" else _JOINT_KEYS
    return f"allowed range {keys[key].range.describe()}"


def parameters_from_dict(data: dict, source: str = "parameters") -> ArmParameters:
    """``ArmParameters`` from a parsed schema-1 mapping (what ``load_parameters`` reads);
    ``source`` names it in errors."""
    r = _Reader(source)
    r.table("", data)
    r.keys("", data, _TOP_KEYS)
    if "schema" in data and (isinstance(data["schema"], bool) or
                             data["schema"] != SCHEMA_VERSION):
        raise r.fail("", f"schema = {data['schema']!r}; this version of fjmodel reads schema "
                     f"{SCHEMA_VERSION}")
    if "name" in data and not isinstance(data["name"], str):
        raise r.fail("", f"name = {data['name']!r} must be a string")
    gravity = r.number("", "gravity", data.get("gravity", 0.0),
                       _field("ArmParameters", "gravity").range)
    scope = r.choice("", "friction_scope", data.get("friction_scope", FrictionScope.ALL.value),
                     FrictionScope)
    link_tables, joint_tables = r.links_or_joints(data, "links"), r.links_or_joints(data,
                                                                                     "joints")
    if len(link_tables) != len(joint_tables):
        raise r.fail("", f"{len(link_tables)} [[links]] but {len(joint_tables)} [[joints]]; "
                     "give one joint per link")
    links = []
    for i, t in enumerate(link_tables):
        where = f"links[{i}]"
        r.keys(where, t, _LINK_KEYS)
        r.required_of(where, t, "links")
        v = r.values(where, t, _LINK_KEYS)
        com = v.get("com", v["length"] / 2)
        inertia = v.get("inertia", v["mass"] * v["length"] ** 2 / 12)
        links.append(r.build(where, Link, length=v["length"], mass=v["mass"], com=com,
                             inertia=inertia))
    rotors, joints, friction, motor = [], [], [], []
    for i, t in enumerate(joint_tables):
        where = f"joints[{i}]"
        r.keys(where, t, set(_JOINT_KEYS) | _TABLES)
        r.required_of(where, t, "joints")
        v = r.values(where, t, _JOINT_KEYS)
        rotors.append(r.build(where, Rotor, inertia=v["rotor_inertia"],
                              gear_ratio=v.get("gear_ratio", 1.0),
                              torque_limit=v.get("torque_limit", math.inf)))
        joints.append(r.build(where, Joint, stiffness=v["stiffness"], a1=v.get("a1", 0.0),
                              a2=v.get("a2", v["stiffness"]), k_sw=v.get("k_sw", 0.0),
                              a_sw=v.get("a_sw", 1.0), damping=v.get("damping", 0.0)))
        friction.append(r.friction(f"{where}.friction", t.get("friction", {})))
        motor.append(r.friction(f"{where}.motor_friction", t.get("motor_friction", {})))
    try:
        return ArmParameters(tuple(links), tuple(rotors), tuple(joints), tuple(friction),
                             tuple(motor), gravity=gravity,
                             friction_scope=scope)
    except ValueError as err:
        raise r.fail("", str(err)) from None


def load_parameters(path) -> ArmParameters:
    """The ``ArmParameters`` of a TOML file in the schema above.

    Parameters
    ----------
    path : str or pathlib.Path
        The TOML file.

    Returns
    -------
    ArmParameters

    Raises
    ------
    ValueError
        One line (the file, the key, the allowed range) for a file that breaks the
        schema.
    OSError
        For one that cannot be read.
    """
    path = input_path(path, "load_parameters")
    data = read_toml(path)
    return parameters_from_dict(data, str(path))


def _friction_table(header: str, f: Friction) -> list[str]:
    if f.gammas == (0.0,) * 6:
        return []
    return ["", f"[{header}]"] + [toml_line(f"gamma{i}", g) for i, g in
                                  enumerate(f.gammas, start=1)]


def parameters_to_toml(params: ArmParameters, name: str | None = None) -> str:
    """The schema-1 TOML text of ``params`` (every field written, numbers exact)."""
    out = [f"# fjmodel arm parameters (schema {SCHEMA_VERSION}); SI units; links and joints "
           "base to tip", f"schema = {SCHEMA_VERSION}"]
    if name:
        out.append(toml_line("name", name))
    out.append(toml_line("gravity", params.gravity, "m/s², along -y of the base frame"))
    if params.friction_scope is not FrictionScope.ALL:
        out.append(toml_line("friction_scope", params.friction_scope,
                             "link friction enters the nonlinear model only"))
    for link in params.links:
        out += ["", "[[links]]", toml_line("length", link.length),
                toml_line("mass", link.mass), toml_line("com", link.com),
                toml_line("inertia", link.inertia)]
    for rotor, joint, fr, mf in zip(params.rotors, params.joints, params.friction,
                                    params.motor_friction):
        out += ["", "[[joints]]", toml_line("stiffness", joint.stiffness),
                toml_line("rotor_inertia", rotor.inertia),
                toml_line("gear_ratio", rotor.gear_ratio),
                toml_line("damping", joint.damping),
                toml_line("torque_limit", rotor.torque_limit),
                toml_line("a1", joint.a1), toml_line("a2", joint.a2),
                toml_line("k_sw", joint.k_sw), toml_line("a_sw", joint.a_sw)]
        out += _friction_table("joints.friction", fr) + \
            _friction_table("joints.motor_friction", mf)
    return "\n".join(out) + "\n"


def save_parameters(params: ArmParameters, path, name: str | None = None) -> Path:
    """Write ``params`` as a schema-1 TOML file (atomically); ``load_parameters`` reads it
    back equal.

    Parameters
    ----------
    params : ArmParameters
        The arm.
    path : str or pathlib.Path
        The file to write.
    name : str, optional
        The arm's name in the file.

    Returns
    -------
    pathlib.Path
    """
    if not isinstance(params, ArmParameters):
        raise ValueError(f"params must be ArmParameters; got {type(params).__name__}")
    return write_text(Path(path), parameters_to_toml(params, name))
