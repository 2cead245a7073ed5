"""Physical parameters of a planar flexible-joint arm (paper Section VI) and packed layouts.

This module is the single place that fixes

* the parameter values of the paper (``paper_parameters``), as named defaults;
* the allowed range of every field (``ParameterLayout.FIELDS``, each with a ``Range``) and
  the relations between fields (``ParameterLayout.RELATIONS``): the dataclasses validate
  against them, and the generated C checks the same table (``fj_config.h``);
* the order of every packed vector: the parameter vector ``p`` (``ParameterLayout``) and
  the state ``x = [q, q̇, q_m, q̇_m]`` (``StateLayout``).

Units are SI throughout: m, kg, kg·m², rad, N·m.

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
from dataclasses import dataclass
from typing import ClassVar, Sequence

import numpy as np

from .choices import Range

__all__ = [
    "Field",
    "Relation",
    "Link",
    "Rotor",
    "Joint",
    "Friction",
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
    """One entry of a link's block of ``p``: short name, unit, the dataclass and attribute
    it comes from, and its allowed range."""

    short: str
    unit: str
    owner: str
    attr: str
    range: Range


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


def _validate(obj, owner: str) -> None:
    """Check every field of ``obj`` against its range, then the relations among them."""
    fields = {f.attr: f for f in ParameterLayout.FIELDS if f.owner == owner}
    for name, f in fields.items():
        object.__setattr__(obj, name, f.range.check(owner, name, getattr(obj, name)))
    by_short = {f.short: f for f in fields.values()}
    for rel in ParameterLayout.RELATIONS:
        if rel.lhs in by_short and rel.rhs in by_short:
            a = getattr(obj, by_short[rel.lhs].attr)
            b = getattr(obj, by_short[rel.rhs].attr)
            if not rel.holds(a, b):
                raise ValueError(f"{owner}.{by_short[rel.lhs].attr} = {a:g} is out of range; "
                                 f"allowed: {rel.op} {owner}.{by_short[rel.rhs].attr} = {b:g} "
                                 f"({rel.why})")


@dataclass(frozen=True)
class Link:
    """One rigid link: length ``l_i``, mass ``m_i``, centre of mass ``l_ci`` from its
    joint, inertia ``I_i`` about the centre of mass (eq. 7)."""

    length: float
    mass: float
    com: float
    inertia: float

    def __post_init__(self) -> None:
        _validate(self, "Link")

    @classmethod
    def uniform_rod(cls, length: float, mass: float) -> "Link":
        """A uniform rod: ``l_c = l/2`` (assumed), ``I = m l²/12`` (eq. 7)."""
        length = _block("l").range.check("Link", "length", length)
        mass = _block("m").range.check("Link", "mass", mass)
        return cls(length=length, mass=mass, com=length / 2, inertia=mass * length**2 / 12)


@dataclass(frozen=True)
class Rotor:
    """The rotor (motor shaft) driving one joint: inertia ``J_mi`` (eq. 8)."""

    inertia: float

    def __post_init__(self) -> None:
        _validate(self, "Rotor")


@dataclass(frozen=True)
class Joint:
    """The elastic transmission of one joint, torsion ``δ = q_m − q``.

    ``stiffness`` is Spong's linear ``k`` (eq. 9). The nonlinear joint (eqs. 12, 13, 18)
    uses ``a1`` (cubic), ``a2`` (linear) and the soft-windup ``k_sw``, ``a_sw``; its
    stiffness at zero torsion is ``a2 − k_sw``, which must stay positive.
    """

    stiffness: float
    a1: float
    a2: float
    k_sw: float
    a_sw: float

    def __post_init__(self) -> None:
        _validate(self, "Joint")


@dataclass(frozen=True)
class Friction:
    """Makkar friction on the link velocity, eq. (14):
    ``f(v) = γ1 [tanh(γ2 v) − tanh(γ3 v)] + γ4 tanh(γ5 v) + γ6 v``.

    All γ are non-negative; ``γ2 ≥ γ3`` makes the Stribeck term dissipative
    (``f(v) v ≥ 0``), without which friction could inject energy.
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
        return tuple(getattr(self, f"gamma{i}") for i in range(1, 7))

    @classmethod
    def off(cls) -> "Friction":
        return cls(0, 0, 0, 0, 0, 0)


@dataclass(frozen=True)
class ArmParameters:
    """Parameters of an n-link planar chain, one entry per link/joint in base-to-tip order."""

    links: tuple[Link, ...]
    rotors: tuple[Rotor, ...]
    joints: tuple[Joint, ...]
    friction: tuple[Friction, ...]

    def __post_init__(self) -> None:
        for name in ("links", "rotors", "joints", "friction"):
            object.__setattr__(self, name, tuple(getattr(self, name)))
        n = len(self.links)
        if n < 1:
            raise ValueError("ArmParameters.links: got 0 links; allowed range [1, inf) links")
        for name, kind in (("links", Link), ("rotors", Rotor), ("joints", Joint),
                           ("friction", Friction)):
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
    def layout(self) -> "ParameterLayout":
        return ParameterLayout(self.n_links)

    def pack(self) -> np.ndarray:
        """The packed parameter vector ``p`` in ``ParameterLayout`` order."""
        return self.layout.pack(self)

    def with_joints(self, **changes: float) -> "ArmParameters":
        """Every joint with the given fields replaced, e.g. ``with_joints(stiffness=200)``."""
        return dataclasses.replace(
            self, joints=tuple(dataclasses.replace(j, **changes) for j in self.joints))

    def with_friction(self, friction: Friction) -> "ArmParameters":
        """Every joint with the same friction model."""
        return dataclasses.replace(self, friction=(friction,) * self.n_links)


@dataclass(frozen=True)
class ParameterLayout:
    """Order of the packed parameter vector ``p``: one block of ``FIELDS`` per link.

    ``p = [l_1, m_1, lc_1, I_1, Jm_1, k_1, a1_1, a2_1, ksw_1, asw_1, g1_1, …, g6_1, l_2, …]``.
    One compiled CasADi Function serves any parameter set of the same length.
    """

    n_links: int
    #: one link's block: short name, unit, source, allowed range (the upper ends bound
    #: what a planar arm of this kind can plausibly be, so that 1e150 is an error, not NaN)
    FIELDS: ClassVar[tuple[Field, ...]] = (
        Field("l", "m", "Link", "length", Range(0, 1e3, low_open=True, unit="m")),
        Field("m", "kg", "Link", "mass", Range(0, 1e6, low_open=True, unit="kg")),
        Field("lc", "m", "Link", "com", Range(0, 1e3, unit="m")),
        Field("I", "kg*m^2", "Link", "inertia", Range(0, 1e9, low_open=True, unit="kg·m²")),
        Field("Jm", "kg*m^2", "Rotor", "inertia", Range(0, 1e9, low_open=True, unit="kg·m²")),
        Field("k", "N*m/rad", "Joint", "stiffness", Range(0, 1e9, low_open=True,
                                                          unit="N·m/rad")),
        Field("a1", "N*m/rad^3", "Joint", "a1", Range(0, 1e9, unit="N·m/rad³")),
        Field("a2", "N*m/rad", "Joint", "a2", Range(0, 1e9, low_open=True, unit="N·m/rad")),
        Field("ksw", "N*m/rad", "Joint", "k_sw", Range(0, 1e9, unit="N·m/rad")),
        Field("asw", "1/rad^2", "Joint", "a_sw", Range(0, 1e9, low_open=True, unit="1/rad²")),
        Field("g1", "N*m", "Friction", "gamma1", Range(0, 1e6, unit="N·m")),
        Field("g2", "s/rad", "Friction", "gamma2", Range(0, 1e6, unit="s/rad")),
        Field("g3", "s/rad", "Friction", "gamma3", Range(0, 1e6, unit="s/rad")),
        Field("g4", "N*m", "Friction", "gamma4", Range(0, 1e6, unit="N·m")),
        Field("g5", "s/rad", "Friction", "gamma5", Range(0, 1e6, unit="s/rad")),
        Field("g6", "N*m*s/rad", "Friction", "gamma6", Range(0, 1e6, unit="N·m·s/rad")))
    #: relations between fields of one block
    RELATIONS: ClassVar[tuple[Relation, ...]] = (
        Relation("lc", "<=", "l", "the centre of mass lies on its link"),
        Relation("ksw", "<", "a2", "the joint stays stiff at zero torsion, a2 - k_sw > 0"),
        Relation("g3", "<=", "g2", "gamma2 >= gamma3 so that friction dissipates"))

    def __post_init__(self) -> None:
        if isinstance(self.n_links, bool) or not isinstance(self.n_links, (int, np.integer)) \
                or self.n_links < 1:
            raise ValueError(f"n_links = {self.n_links!r} is out of range; allowed range "
                             "[1, inf) (an integer)")

    @property
    def size(self) -> int:
        return len(self.FIELDS) * self.n_links

    @property
    def stride(self) -> int:
        return len(self.FIELDS)

    @property
    def names(self) -> list[str]:
        return [f"{f.short}_{i + 1}" for i in range(self.n_links) for f in self.FIELDS]

    @property
    def units(self) -> list[str]:
        return [f.unit for _ in range(self.n_links) for f in self.FIELDS]

    def index(self, field_name: str, link: int) -> int:
        """Position of ``field_name`` of link ``link`` (0-based) in ``p``."""
        keys = [f.short for f in self.FIELDS]
        return link * len(keys) + keys.index(field_name)

    def split(self, p: Sequence) -> dict[str, list]:
        """``{field: [value of link 1, ..., link n]}`` for a numeric or symbolic ``p``."""
        if p.shape[0] != self.size:
            raise ValueError(f"parameter vector has {p.shape[0]} entries; expected {self.size} "
                             f"for {self.n_links} links")
        return {f.short: [p[self.index(f.short, i)] for i in range(self.n_links)]
                for f in self.FIELDS}

    def pack(self, params: ArmParameters) -> np.ndarray:
        if params.n_links != self.n_links:
            raise ValueError(f"parameters have {params.n_links} links; layout has {self.n_links}")
        owners = {"Link": params.links, "Rotor": params.rotors, "Joint": params.joints,
                  "Friction": params.friction}
        return np.asarray([getattr(owners[f.owner][i], f.attr) for i in range(self.n_links)
                           for f in self.FIELDS], dtype=float)

    def unpack(self, p: Sequence[float]) -> ArmParameters:
        """The validated ``ArmParameters`` of a numeric ``p`` (inverse of ``pack``)."""
        p = np.asarray(p, dtype=float).ravel()
        v = self.split(p)
        n = range(self.n_links)

        def build(cls, owner):
            return tuple(cls(**{f.attr: v[f.short][i] for f in self.FIELDS if f.owner == owner})
                         for i in n)
        return ArmParameters(build(Link, "Link"), build(Rotor, "Rotor"), build(Joint, "Joint"),
                             build(Friction, "Friction"))


PAPER_LINK = Link.uniform_rod(length=4.5, mass=1.5075)
PAPER_ROTOR = Rotor(inertia=1.0)
PAPER_JOINT = Joint(stiffness=500.0, a1=500.0, a2=500.0, k_sw=10.0, a_sw=3000.0)
PAPER_FRICTION = Friction(0.5, 150.0, 50.0, 2.0, 100.0, 0.5)


def paper_parameters(n_links: int = 2) -> ArmParameters:
    """The Section VI parameter set, its per-link values repeated for ``n_links`` links."""
    n = ParameterLayout(n_links).n_links
    return ArmParameters(links=(PAPER_LINK,) * n, rotors=(PAPER_ROTOR,) * n,
                         joints=(PAPER_JOINT,) * n, friction=(PAPER_FRICTION,) * n)


@dataclass(frozen=True)
class StateLayout:
    """Order of the state vector.

    Flexible models: ``x = [q, q̇, q_m, q̇_m]`` (link angles, link rates, motor angles,
    motor rates; rad and rad/s), ``2n`` generalized coordinates ``z = [q, q_m]``.
    Rigid model: ``x = [q, q̇]``.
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
        """Pack numeric parts into ``x`` (``qm`` defaults to ``q``, ``dqm`` to ``dq``)."""
        parts = [np.ravel(q), np.ravel(dq)]
        if self.flexible:
            parts += [np.ravel(q if qm is None else qm), np.ravel(dq if dqm is None else dqm)]
        x = np.concatenate(parts).astype(float)
        if x.shape[0] != self.size:
            raise ValueError(f"state has {x.shape[0]} entries; expected {self.size} ({self.names})")
        return x
