"""Physical parameters of a planar flexible-joint arm (paper Section VI) and packed layouts.

This module is the single place that fixes

* the parameter values of the paper (``paper_parameters``), as named defaults;
* the allowed range of every field (``ParameterLayout.FIELDS``, each with a ``Range``) and
  the relations between fields (``ParameterLayout.RELATIONS``): the dataclasses validate
  against them, and the generated C checks the same table (``fj_config.h``);
* the order of every packed vector: the parameter vector ``p`` (``ParameterLayout``) and
  the state ``x = [q, q̇, q_m, q̇_m]`` (``StateLayout``).

Units are SI throughout: m, kg, kg·m², rad, N·m.

Conventions beyond the paper (each neutral value gives the paper's model exactly):

* gravity ``g`` [m/s²] acts along −y of the base frame (0: the paper's horizontal arm);
* a joint's gear ratio N (≥ 1 reduces): the state and the torques are on the link side
  of the gearbox. The motor angle in the state is the rotor angle divided by N
  (q_m = θ_rotor / N, so that the spring's torsion stays δ = q_m − q) and τ is the torque
  the gearbox delivers to the joint (the motor's own torque is τ / N). The rotor inertia
  ``Rotor.inertia`` is the rotor's own, on the rotor side: it is felt as N² J_m at the link
  side (N = 1: the paper);
* joint damping d [N·m·s/rad] acts on the joint's torsion rate, q̇_m − q̇ (a spring-damper
  joint); motor friction (``ArmParameters.motor_friction``, the Makkar form of eq. 14,
  viscous through γ6) acts on the rotor's own rate N q̇_m, and link friction (eq. 14) on
  q̇ as in the paper;
* ``Rotor.torque_limit`` [N·m, link side] saturates the torque every law commands
  (inf: none);
* link friction (eq. 14) enters every model that the parameters build, the rigid and
  linear ones included (``friction_scope = FrictionScope.ALL``, the default). The paper
  applies it to its nonlinear model only (Spong's eq. 10 has none): its set says so with
  ``FrictionScope.NONLINEAR``, so that the paper's linear model stays eq. (10).

One assumption the paper does not state: the centre of mass of each link sits at its
middle, ``l_ci = l_i / 2``. The paper gives ``I_i = m_i l_i² / 12`` (eq. 7), the inertia
of a uniform rod about its centre, which implies it.

Examples
--------
>>> p = paper_parameters()
>>> p.links[0].length, p.joints[0].stiffness
(4.5, 500.0)
>>> ParameterLayout(2).names[:5]
['l_1', 'm_1', 'lc_1', 'I_1', 'Jm_1']
>>> Link(length=-1.0, mass=1.0, com=0.5, inertia=0.1)
Traceback (most recent call last):
...
ValueError: Link.length = -1 is out of range; allowed range (0, 1000] m
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from functools import lru_cache
from typing import ClassVar, Sequence

import numpy as np

from .choices import Choice, Range

__all__ = [
    "Field",
    "Relation",
    "Link",
    "Rotor",
    "Joint",
    "Friction",
    "FrictionScope",
    "ArmParameters",
    "ParameterLayout",
    "StateLayout",
    "paper_parameters",
    "PAPER_LINK",
    "PAPER_ROTOR",
    "PAPER_JOINT",
    "PAPER_FRICTION",
]


@dataclass(frozen=True)
class Field:
    """One entry of ``p``: short name, unit, the dataclass and attribute it comes from
    (``owner``, validated there), the ``ArmParameters`` attribute holding it (``group``),
    its allowed range and its neutral value (the value that switches its effect off)."""

    short: str
    unit: str
    owner: str
    attr: str
    range: Range
    group: str = ""
    neutral: float | None = None
    #: the ``models.Features`` flag this entry needs when it is not neutral
    feature: str = ""


@dataclass(frozen=True)
class Relation:
    """``lhs op rhs`` between two fields of the same link's block (op: <=, <)."""

    lhs: str
    op: str
    rhs: str
    why: str

    def holds(self, a: float, b: float) -> bool:
        return a <= b if self.op == "<=" else a < b


def _block(short: str) -> Field:
    return next(f for f in ParameterLayout.FIELDS if f.short == short)


@lru_cache(maxsize=None)
def _pack_runs() -> tuple:
    """``ParameterLayout.FIELDS`` as runs of one group, each (group, a getter of the run's
    attributes as a tuple): a link's block of ``p`` in 7 calls, not 25 × 2 ``getattr``."""
    from itertools import groupby
    from operator import attrgetter
    runs = []
    for group, fields in groupby(ParameterLayout.FIELDS, key=lambda f: f.group):
        attrs = [f.attr for f in fields]
        get = attrgetter(*attrs)
        runs.append((group, get if len(attrs) > 1 else (lambda item, g=get: (g(item),))))
    return tuple(runs)


@lru_cache(maxsize=None)
def _checks_of(owner: str) -> tuple[tuple, tuple]:
    """((attr, range) of each field of ``owner``, (relation, lhs attr, rhs attr) of each
    relation among them): the layout's tables read once per owner, not per object."""
    fields = {}
    for f in ParameterLayout.FIELDS + ParameterLayout.GLOBALS:    # the first group of owner
        if f.owner == owner and f.attr not in fields:
            fields[f.attr] = f
    by_short = {f.short: f for f in fields.values()}
    relations = tuple((rel, by_short[rel.lhs].attr, by_short[rel.rhs].attr)
                      for rel in ParameterLayout.RELATIONS
                      if rel.lhs in by_short and rel.rhs in by_short)
    return tuple((name, f.range) for name, f in fields.items()), relations


def _validate(obj, owner: str) -> None:
    """Check every field of ``obj`` against its range, then the relations among them."""
    fields, relations = _checks_of(owner)
    for name, allowed in fields:
        object.__setattr__(obj, name, allowed.check(owner, name, getattr(obj, name)))
    for rel, lhs, rhs in relations:
        a, b = getattr(obj, lhs), getattr(obj, rhs)
        if not rel.holds(a, b):
            raise ValueError(f"{owner}.{lhs} = {a:g} is out of range; allowed: {rel.op} "
                             f"{owner}.{rhs} = {b:g} ({rel.why})")


@dataclass(frozen=True)
class Link:
    """One rigid link (eq. 7).

    Parameters
    ----------
    length : float
        l_i [m], > 0.
    mass : float
        m_i [kg], > 0.
    com : float
        l_ci [m], the centre of mass from the link's joint, in [0, l_i].
    inertia : float
        I_i [kg·m²] about the centre of mass, ≥ 0.
    """

    length: float
    mass: float
    com: float
    inertia: float

    def __post_init__(self) -> None:
        _validate(self, "Link")

    @classmethod
    def uniform_rod(cls, length: float, mass: float) -> "Link":
        """A uniform rod: ``l_c = l/2`` (assumed), ``I = m l²/12`` (eq. 7).

        Parameters
        ----------
        length : float
            l [m].
        mass : float
            m [kg].

        Returns
        -------
        Link
        """
        length = _block("l").range.check("Link", "length", length)
        mass = _block("m").range.check("Link", "mass", mass)
        return cls(length=length, mass=mass, com=length / 2, inertia=mass * length**2 / 12)


@dataclass(frozen=True)
class Rotor:
    """The rotor (motor shaft) driving one joint.

    Parameters
    ----------
    inertia : float
        J_mi [kg·m²], the rotor's own (eq. 8, rotor side), > 0.
    gear_ratio : float, optional
        N between the rotor and the joint (default 1: the paper's direct drive).
    torque_limit : float, optional
        The largest torque the drive delivers to the joint [N·m] (link side; default
        inf: none).
    """

    inertia: float
    gear_ratio: float = 1.0
    torque_limit: float = math.inf

    def __post_init__(self) -> None:
        _validate(self, "Rotor")


@dataclass(frozen=True)
class Joint:
    """The elastic transmission of one joint, torsion ``δ = q_m − q``.

    Its stiffness at zero torsion in the nonlinear model is ``a2 − k_sw``, which must stay
    positive.

    Parameters
    ----------
    stiffness : float
        Spong's linear k [N·m/rad] (eq. 9), > 0.
    a1 : float
        The nonlinear joint's cubic coefficient [N·m/rad³] (eq. 12), ≥ 0.
    a2 : float
        Its linear coefficient [N·m/rad].
    k_sw : float
        The soft-windup's depth [N·m/rad] (eq. 13), ≥ 0.
    a_sw : float
        The soft-windup's width [1/rad²].
    damping : float, optional
        Viscous damping on the torsion rate [N·m·s/rad] (beyond the paper; default 0).
    """

    stiffness: float
    a1: float
    a2: float
    k_sw: float
    a_sw: float
    damping: float = 0.0

    def __post_init__(self) -> None:
        _validate(self, "Joint")

    @classmethod
    def linear(cls, stiffness: float, damping: float = 0.0) -> "Joint":
        """A linear spring(-damper) joint; its nonlinear fields make eq. (18) the same
        spring (a1 = k_sw = 0, a2 = k).

        Parameters
        ----------
        stiffness : float
            k [N·m/rad].
        damping : float, optional
            [N·m·s/rad] on the torsion rate (default 0).

        Returns
        -------
        Joint
        """
        return cls(stiffness, 0.0, stiffness, 0.0, 1.0, damping)


@dataclass(frozen=True)
class Friction:
    """Makkar friction on the link velocity, eq. (14):
    ``f(v) = γ1 [tanh(γ2 v) − tanh(γ3 v)] + γ4 tanh(γ5 v) + γ6 v``.

    All γ are non-negative; ``γ2 ≥ γ3`` makes the Stribeck term dissipative
    (``f(v) v ≥ 0``), without which friction could inject energy.

    Parameters
    ----------
    gamma1, gamma2, gamma3 : float
        The Stribeck term's level [N·m] and its two rate scales [s/rad].
    gamma4, gamma5 : float
        The Coulomb level [N·m] and its smoothing [s/rad].
    gamma6 : float
        Viscous friction [N·m·s/rad].
    """

    gamma1: float
    gamma2: float
    gamma3: float
    gamma4: float
    gamma5: float
    gamma6: float

    def __post_init__(self) -> None:
        _validate(self, "Friction")

    @property
    def gammas(self) -> tuple[float, ...]:
        return (self.gamma1, self.gamma2, self.gamma3, self.gamma4, self.gamma5, self.gamma6)

    @classmethod
    def off(cls) -> "Friction":
        return cls(0, 0, 0, 0, 0, 0)


class FrictionScope(Choice):
    """Which models the link friction f(q̇) of eq. (14) enters.

    * ``ALL``: every model built from the parameters (rigid, linear, nonlinear): what a
      parameter file's ``[joints.friction]`` means;
    * ``NONLINEAR``: the nonlinear model only, as in the paper (its friction belongs to the
      nonlinear joint model of Section II.C; Spong's eq. 10 and the rigid eq. 4 have none).
    """

    ALL = "all"
    NONLINEAR = "nonlinear"
    label = classmethod(lambda cls: "friction_scope")


@dataclass(frozen=True)
class ArmParameters:
    """Parameters of an n-link planar chain, one entry per link/joint in base-to-tip order,
    and the gravity acting on it (along −y of the base frame; 0: the paper's horizontal
    arm).

    Parameters
    ----------
    links, rotors, joints : sequence of Link, Rotor, Joint
        One per link, base to tip.
    friction : sequence of Friction
        On the links (eq. 14), of the models ``friction_scope`` names.
    motor_friction : sequence of Friction, optional
        On the rotors (default: none).
    gravity : float, optional
        [m/s²] along −y of the base frame (default 0: the paper's horizontal arm).
    friction_scope : FrictionScope or str, optional
        ``"all"`` (default: every model) or ``"nonlinear"`` (the paper's).

    Examples
    --------
    >>> paper_parameters().with_joints(stiffness=200.0).joints[0].stiffness
    200.0
    """

    links: tuple[Link, ...]
    rotors: tuple[Rotor, ...]
    joints: tuple[Joint, ...]
    friction: tuple[Friction, ...]
    motor_friction: tuple[Friction, ...] | None = None
    gravity: float = 0.0
    friction_scope: FrictionScope = FrictionScope.ALL

    def __post_init__(self) -> None:
        object.__setattr__(self, "friction_scope", FrictionScope.parse(self.friction_scope))
        if self.motor_friction is None:
            object.__setattr__(self, "motor_friction", (Friction.off(),) * len(self.links))
        for name in ("links", "rotors", "joints", "friction", "motor_friction"):
            try:
                object.__setattr__(self, name, tuple(getattr(self, name)))
            except TypeError:
                raise ValueError(f"ArmParameters.{name}: expected a sequence, got "
                                 f"{type(getattr(self, name)).__name__}") from None
        n = len(self.links)
        if n < 1:
            raise ValueError("ArmParameters.links: got 0 links; allowed range [1, inf) links")
        _validate(self, "ArmParameters")
        for name, kind in (("links", Link), ("rotors", Rotor), ("joints", Joint),
                           ("friction", Friction), ("motor_friction", Friction)):
            items = getattr(self, name)
            if len(items) != n:
                raise ValueError(f"ArmParameters.{name}: got {len(items)} entries for {n} links; "
                                 f"the number of entries must equal the number of links ({n})")
            for item in items:
                if not isinstance(item, kind):
                    raise ValueError(f"ArmParameters.{name}: expected {kind.__name__}, "
                                     f"got {type(item).__name__}")

    @property
    def n_links(self) -> int:
        return len(self.links)

    @property
    def has_link_friction(self) -> bool:
        """True when some joint's link friction (eq. 14) is not zero."""
        return any(f.gammas != (0,) * 6 for f in self.friction)

    @property
    def layout(self) -> "ParameterLayout":
        return ParameterLayout(self.n_links)

    def pack(self) -> np.ndarray:
        """The packed parameter vector ``p`` in ``ParameterLayout`` order."""
        return self.layout.pack(self)

    def with_joints(self, **changes: float) -> "ArmParameters":
        """Every joint with the given fields replaced, e.g. ``with_joints(stiffness=200)``.

        Parameters
        ----------
        **changes : float
            ``Joint`` fields and their new values.

        Returns
        -------
        ArmParameters
        """
        return dataclasses.replace(
            self, joints=tuple(dataclasses.replace(j, **changes) for j in self.joints))

    def with_friction(self, friction: Friction) -> "ArmParameters":
        """Every joint with the same friction model.

        Parameters
        ----------
        friction : Friction
            The link friction of every joint.

        Returns
        -------
        ArmParameters
        """
        return dataclasses.replace(self, friction=(friction,) * self.n_links)

    def with_rotors(self, **changes: float) -> "ArmParameters":
        """Every rotor with the given fields replaced, e.g. ``with_rotors(gear_ratio=50)``.

        Parameters
        ----------
        **changes : float
            ``Rotor`` fields and their new values.

        Returns
        -------
        ArmParameters
        """
        return dataclasses.replace(
            self, rotors=tuple(dataclasses.replace(r, **changes) for r in self.rotors))


@dataclass(frozen=True)
class ParameterLayout:
    """Order of the packed parameter vector ``p``: one block of ``FIELDS`` per link.

    ``p = [l_1, m_1, lc_1, I_1, Jm_1, k_1, a1_1, a2_1, ksw_1, asw_1, g1_1, …, g6_1, l_2, …]``.
    One compiled CasADi Function serves any parameter set of the same length.

    Parameters
    ----------
    n_links : int
        The arm's links, an integer ≥ 1.
    """

    n_links: int
    #: one link's block: short name, unit, source, allowed range (the upper ends bound
    #: what a planar arm of this kind can plausibly be, so that 1e150 is an error, not NaN)
    FIELDS: ClassVar[tuple[Field, ...]] = (
        Field("l", "m", "Link", "length", Range(0, 1e3, low_open=True, unit="m"), "links"),
        Field("m", "kg", "Link", "mass", Range(0, 1e6, low_open=True, unit="kg"), "links"),
        Field("lc", "m", "Link", "com", Range(0, 1e3, unit="m"), "links"),
        Field("I", "kg*m^2", "Link", "inertia", Range(0, 1e9, low_open=True, unit="kg·m²"),
              "links"),
        Field("Jm", "kg*m^2", "Rotor", "inertia", Range(0, 1e9, low_open=True, unit="kg·m²"),
              "rotors"),
        Field("k", "N*m/rad", "Joint", "stiffness", Range(0, 1e9, low_open=True,
                                                          unit="N·m/rad"), "joints"),
        Field("a1", "N*m/rad^3", "Joint", "a1", Range(0, 1e9, unit="N·m/rad³"), "joints"),
        Field("a2", "N*m/rad", "Joint", "a2", Range(0, 1e9, low_open=True, unit="N·m/rad"),
              "joints"),
        Field("ksw", "N*m/rad", "Joint", "k_sw", Range(0, 1e9, unit="N·m/rad"), "joints"),
        Field("asw", "1/rad^2", "Joint", "a_sw", Range(0, 1e9, low_open=True, unit="1/rad²"),
              "joints"),
        Field("g1", "N*m", "Friction", "gamma1", Range(0, 1e6, unit="N·m"), "friction"),
        Field("g2", "s/rad", "Friction", "gamma2", Range(0, 1e6, unit="s/rad"), "friction"),
        Field("g3", "s/rad", "Friction", "gamma3", Range(0, 1e6, unit="s/rad"), "friction"),
        Field("g4", "N*m", "Friction", "gamma4", Range(0, 1e6, unit="N·m"), "friction"),
        Field("g5", "s/rad", "Friction", "gamma5", Range(0, 1e6, unit="s/rad"), "friction"),
        Field("g6", "N*m*s/rad", "Friction", "gamma6", Range(0, 1e6, unit="N·m·s/rad"),
              "friction"),
        # beyond the paper; the neutral value switches each effect off
        Field("N", "1", "Rotor", "gear_ratio", Range(0, 1e4, low_open=True), "rotors", 1.0,
              "gears"),
        Field("taumax", "N*m", "Rotor", "torque_limit",
              Range(0, math.inf, low_open=True, unit="N·m", inf_ok=True), "rotors", math.inf,
              "torque_limits"),
        Field("d", "N*m*s/rad", "Joint", "damping", Range(0, 1e6, unit="N·m·s/rad"), "joints",
              0.0, "joint_damping"),
        *(Field(f"gm{i}", u, "Friction", f"gamma{i}", Range(0, 1e6, unit=u), "motor_friction",
                0.0, "motor_friction")
          for i, u in ((1, "N·m"), (2, "s/rad"), (3, "s/rad"), (4, "N·m"), (5, "s/rad"),
                       (6, "N·m·s/rad"))))
    #: entries after the link blocks, one each
    GLOBALS: ClassVar[tuple[Field, ...]] = (
        Field("gravity", "m/s^2", "ArmParameters", "gravity", Range(0, 100, unit="m/s²"),
              "", 0.0, "gravity"),)
    #: relations between fields of one block
    RELATIONS: ClassVar[tuple[Relation, ...]] = (
        Relation("lc", "<=", "l", "the centre of mass lies on its link"),
        Relation("ksw", "<", "a2", "the joint stays stiff at zero torsion, a2 - k_sw > 0"),
        Relation("g3", "<=", "g2", "gamma2 >= gamma3 so that friction dissipates"),
        Relation("gm3", "<=", "gm2", "gamma2 >= gamma3 so that motor friction dissipates"))

    def __post_init__(self) -> None:
        if isinstance(self.n_links, bool) or not isinstance(self.n_links, (int, np.integer)) \
                or self.n_links < 1:
            raise ValueError(f"n_links = {self.n_links!r} is out of range; allowed range "
                             "[1, inf) (an integer)")

    @property
    def size(self) -> int:
        return len(self.FIELDS) * self.n_links + len(self.GLOBALS)

    @property
    def stride(self) -> int:
        return len(self.FIELDS)

    @property
    def names(self) -> list[str]:
        return [f"{f.short}_{i + 1}" for i in range(self.n_links) for f in self.FIELDS] + \
            [f.short for f in self.GLOBALS]

    @property
    def units(self) -> list[str]:
        return [f.unit for _ in range(self.n_links) for f in self.FIELDS] + \
            [f.unit for f in self.GLOBALS]

    @property
    def fields(self) -> list[Field]:
        """The Field of every entry of ``p``, in order."""
        return [f for _ in range(self.n_links) for f in self.FIELDS] + list(self.GLOBALS)

    def index(self, field_name: str, link: int | None = None) -> int:
        """Position of ``field_name`` of link ``link`` (0-based) in ``p``, or of a global.

        Parameters
        ----------
        field_name : str
            A field's short name (``"k"``, ``"m"``, ...) or a global's (``"g"``).
        link : int, optional
            The link (0-based); not for a global.

        Returns
        -------
        int
        """
        keys = [f.short for f in self.FIELDS]
        if field_name in keys:
            return link * len(keys) + keys.index(field_name)
        return self.n_links * len(keys) + [f.short for f in self.GLOBALS].index(field_name)

    def split(self, p: Sequence) -> dict:
        """``{field: [value of link 1, ..., link n]}`` and ``{global: value}`` for a numeric
        or symbolic ``p``.

        Parameters
        ----------
        p : numpy.ndarray or casadi.SX
            A packed vector of this layout's size.

        Returns
        -------
        dict
        """
        if p.shape[0] != self.size:
            raise ValueError(f"parameter vector has {p.shape[0]} entries; expected {self.size} "
                             f"for {self.n_links} links")
        out = {f.short: [p[self.index(f.short, i)] for i in range(self.n_links)]
               for f in self.FIELDS}
        out.update({f.short: p[self.index(f.short)] for f in self.GLOBALS})
        return out

    def pack(self, params: ArmParameters) -> np.ndarray:
        """The packed vector ``p`` of ``params``.

        Parameters
        ----------
        params : ArmParameters
            As many links as the layout.

        Returns
        -------
        numpy.ndarray
        """
        if params.n_links != self.n_links:
            raise ValueError(f"parameters have {params.n_links} links; layout has {self.n_links}")
        values: list = []
        for i in range(self.n_links):
            for group, fields in _pack_runs():
                values += fields(getattr(params, group)[i])
        values += [getattr(params, f.attr) for f in self.GLOBALS]
        return np.array(values, dtype=float)

    def unpack(self, p: Sequence[float], scope: "FrictionScope" = FrictionScope.ALL
               ) -> ArmParameters:
        """The validated ``ArmParameters`` of a numeric ``p`` (inverse of ``pack``; the
        friction scope is not in ``p``: it chooses the graph, not a number).

        Parameters
        ----------
        p : array_like
            A packed vector of this layout's size.
        scope : FrictionScope, optional
            The friction scope of the result (default ``ALL``).

        Returns
        -------
        ArmParameters
        """
        p = np.asarray(p, dtype=float).ravel()
        v = self.split(p)
        n = range(self.n_links)

        def build(cls, group):
            return tuple(cls(**{f.attr: v[f.short][i] for f in self.FIELDS if f.group == group})
                         for i in n)
        return ArmParameters(build(Link, "links"), build(Rotor, "rotors"),
                             build(Joint, "joints"), build(Friction, "friction"),
                             build(Friction, "motor_friction"),
                             **{f.attr: v[f.short] for f in self.GLOBALS},
                             friction_scope=scope)


PAPER_LINK = Link.uniform_rod(length=4.5, mass=1.5075)
PAPER_ROTOR = Rotor(inertia=1.0)
PAPER_JOINT = Joint(stiffness=500.0, a1=500.0, a2=500.0, k_sw=10.0, a_sw=3000.0)
PAPER_FRICTION = Friction(0.5, 150.0, 50.0, 2.0, 100.0, 0.5)


def paper_parameters(n_links: int = 2) -> ArmParameters:
    """The Section VI parameter set, its per-link values repeated for ``n_links`` links;
    its friction is the nonlinear model's (``FrictionScope.NONLINEAR``), as in the paper.

    Parameters
    ----------
    n_links : int, optional
        Default 2 (the paper's arm).

    Returns
    -------
    ArmParameters

    Examples
    --------
    >>> paper_parameters().links[0].length
    4.5
    """
    return _paper_parameters(ParameterLayout(n_links).n_links)


@lru_cache(maxsize=16)
def _paper_parameters(n: int) -> ArmParameters:
    """One (immutable) paper set per link count: ``build_model`` compares every arm with it."""
    return ArmParameters(links=(PAPER_LINK,) * n, rotors=(PAPER_ROTOR,) * n,
                         joints=(PAPER_JOINT,) * n, friction=(PAPER_FRICTION,) * n,
                         friction_scope=FrictionScope.NONLINEAR)


@dataclass(frozen=True)
class StateLayout:
    """Order of the state vector.

    Flexible models: ``x = [q, q̇, q_m, q̇_m]`` (link angles, link rates, motor angles,
    motor rates; rad and rad/s), ``2n`` generalized coordinates ``z = [q, q_m]``.
    Rigid model: ``x = [q, q̇]``.

    Parameters
    ----------
    n_links : int
        The arm's links.
    flexible : bool
        A flexible model's state (else the rigid one's).
    """

    n_links: int
    flexible: bool

    @property
    def n_coordinates(self) -> int:
        return 2 * self.n_links if self.flexible else self.n_links

    @property
    def size(self) -> int:
        return 2 * self.n_coordinates

    def _slice(self, k: int) -> slice:
        n = self.n_links
        return slice(k * n, (k + 1) * n)

    @property
    def q(self) -> slice:
        return self._slice(0)

    @property
    def dq(self) -> slice:
        return self._slice(1)

    @property
    def qm(self) -> slice:
        self._require_flexible("qm")
        return self._slice(2)

    @property
    def dqm(self) -> slice:
        self._require_flexible("dqm")
        return self._slice(3)

    def _require_flexible(self, what: str) -> None:
        if not self.flexible:
            raise ValueError(f"the rigid model has no {what}; its state is x = [q, dq]")

    @property
    def names(self) -> list[str]:
        groups = ["q", "dq", "qm", "dqm"] if self.flexible else ["q", "dq"]
        return [f"{g}{i + 1}" for g in groups for i in range(self.n_links)]

    @property
    def units(self) -> list[str]:
        groups = ["rad", "rad/s"] * (2 if self.flexible else 1)
        return [u for u in groups for _ in range(self.n_links)]

    def compose(self, q, dq, qm=None, dqm=None) -> np.ndarray:
        """Pack numeric parts into ``x`` (``qm`` defaults to ``q``, ``dqm`` to ``dq``).

        Parameters
        ----------
        q, dq : array_like
            Link angles [rad] and rates [rad/s].
        qm, dqm : array_like, optional
            Motor angles and rates (a flexible state only).

        Returns
        -------
        numpy.ndarray
        """
        parts = [np.ravel(q), np.ravel(dq)]
        if self.flexible:
            parts += [np.ravel(q if qm is None else qm), np.ravel(dq if dqm is None else dqm)]
        x = np.concatenate(parts).astype(float)
        if x.shape[0] != self.size:
            raise ValueError(f"state has {x.shape[0]} entries; expected {self.size} ({self.names})")
        return x
