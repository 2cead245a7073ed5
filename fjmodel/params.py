"""Physical parameters of a planar flexible-joint arm (paper Section VI) and packed layouts.

This module (with ``gains.py`` for the controllers) is the single place that fixes

* the parameter values of the paper (``paper_parameters``), as named defaults;
* the validation of every field (a ``ValueError`` naming the field, the value and the
  allowed range);
* the order of every packed vector: the parameter vector ``p`` (``ParameterLayout``) and
  the state ``x = [q, q̇, q_m, q̇_m]`` (``StateLayout``).

Units are SI throughout: m, kg, kg·m², rad, N·m.

One assumption the paper does not state: the centre of mass of each link sits at its
middle, ``l_ci = l_i / 2``. The paper gives ``I_i = m_i l_i² / 12`` (eq. 7), the inertia
of a uniform rod about its centre, which implies it.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from enum import Enum
from typing import ClassVar, Sequence

import numpy as np

__all__ = [
    "Choice",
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


class Choice(Enum):
    """An option given by name: ``Kind.parse("name")`` accepts a member or its value and
    otherwise raises a ``ValueError`` listing the allowed values."""

    @classmethod
    def label(cls) -> str:
        return cls.__name__

    @classmethod
    def parse(cls, value):
        if isinstance(value, cls):
            return value
        try:
            return cls(value)
        except ValueError:
            allowed = ", ".join(str(k.value) for k in cls)
            raise ValueError(f"unknown {cls.label()} {value!r}; allowed: {allowed}") from None


def check_range(owner: str, name: str, value: float, *, low: float = -math.inf,
           low_open: bool = False, high: float = math.inf, unit: str = "") -> float:
    """Return ``value`` as float, or raise ``ValueError`` naming field, value and range."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{owner}.{name} = {value!r} is not a number") from None
    bracket = "(" if low_open else "["
    allowed = f"{bracket}{low:g}, {high:g}]" if math.isfinite(high) else f"{bracket}{low:g}, inf)"
    suffix = f" {unit}" if unit else ""
    if not math.isfinite(v):
        raise ValueError(f"{owner}.{name} = {v} is not finite; allowed range {allowed}{suffix}")
    if v < low or (low_open and v == low) or v > high:
        raise ValueError(f"{owner}.{name} = {v:g} is out of range; allowed range {allowed}{suffix}")
    return v


@dataclass(frozen=True)
class Link:
    """One rigid link: length ``l_i``, mass ``m_i``, centre of mass ``l_ci`` from its
    joint, inertia ``I_i`` about the centre of mass (eq. 7)."""

    length: float
    mass: float
    com: float
    inertia: float

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "length", check_range("Link", "length", self.length, low=0, low_open=True, unit="m"))
        set_(self, "mass", check_range("Link", "mass", self.mass, low=0, low_open=True, unit="kg"))
        set_(self, "com", check_range("Link", "com", self.com, low=0, high=self.length, unit="m"))
        set_(self, "inertia", check_range("Link", "inertia", self.inertia, low=0, low_open=True,
                                     unit="kg·m²"))

    @classmethod
    def uniform_rod(cls, length: float, mass: float) -> "Link":
        """A uniform rod: ``l_c = l/2`` (assumed), ``I = m l²/12`` (eq. 7)."""
        return cls(length=length, mass=mass, com=length / 2, inertia=mass * length**2 / 12)


@dataclass(frozen=True)
class Rotor:
    """The rotor (motor shaft) driving one joint: inertia ``J_mi`` (eq. 8)."""

    inertia: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "inertia", check_range("Rotor", "inertia", self.inertia, low=0,
                                                   low_open=True, unit="kg·m²"))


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
        set_ = object.__setattr__
        set_(self, "stiffness", check_range("Joint", "stiffness", self.stiffness, low=0, low_open=True,
                                       unit="N·m/rad"))
        set_(self, "a1", check_range("Joint", "a1", self.a1, low=0, unit="N·m/rad³"))
        set_(self, "a2", check_range("Joint", "a2", self.a2, low=0, low_open=True, unit="N·m/rad"))
        set_(self, "a_sw", check_range("Joint", "a_sw", self.a_sw, low=0, low_open=True, unit="1/rad²"))
        set_(self, "k_sw", check_range("Joint", "k_sw", self.k_sw, low=0, high=self.a2,
                                  unit="N·m/rad (below a2, so that the joint stays stiff at δ = 0)"))
        if self.k_sw == self.a2:
            raise ValueError(f"Joint.k_sw = {self.k_sw:g} equals a2: zero stiffness at zero "
                             f"torsion; allowed range [0, {self.a2:g}) N·m/rad")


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
        for f in dataclasses.fields(self):
            object.__setattr__(self, f.name, check_range("Friction", f.name, getattr(self, f.name),
                                                    low=0))
        if self.gamma2 < self.gamma3:
            raise ValueError(f"Friction.gamma2 = {self.gamma2:g} is out of range; allowed range "
                             f"[gamma3 = {self.gamma3:g}, inf) so that friction dissipates")

    @property
    def gammas(self) -> tuple[float, ...]:
        return tuple(getattr(self, f"gamma{i}") for i in range(1, 7))

    @classmethod
    def off(cls) -> "Friction":
        return cls(0, 0, 0, 0, 0, 0)


PAPER_LINK = Link.uniform_rod(length=4.5, mass=1.5075)
PAPER_ROTOR = Rotor(inertia=1.0)
PAPER_JOINT = Joint(stiffness=500.0, a1=500.0, a2=500.0, k_sw=10.0, a_sw=3000.0)
PAPER_FRICTION = Friction(0.5, 150.0, 50.0, 2.0, 100.0, 0.5)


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


def paper_parameters(n_links: int = 2) -> ArmParameters:
    """The Section VI parameter set, its per-link values repeated for ``n_links`` links."""
    if isinstance(n_links, bool) or not isinstance(n_links, (int, np.integer)) or n_links < 1:
        raise ValueError(f"n_links = {n_links!r} is out of range; allowed range [1, inf) "
                         "(an integer)")
    n = int(n_links)
    return ArmParameters(links=(PAPER_LINK,) * n, rotors=(PAPER_ROTOR,) * n,
                         joints=(PAPER_JOINT,) * n, friction=(PAPER_FRICTION,) * n)


@dataclass(frozen=True)
class ParameterLayout:
    """Order of the packed parameter vector ``p``: one block of ``FIELDS`` per link.

    ``p = [l_1, m_1, lc_1, I_1, Jm_1, k_1, a1_1, a2_1, ksw_1, asw_1, g1_1, …, g6_1, l_2, …]``.
    One compiled CasADi Function serves any parameter set of the same length.
    """

    n_links: int
    #: (short name, unit) of each entry of one link's block
    FIELDS: ClassVar[tuple[tuple[str, str], ...]] = (
        ("l", "m"), ("m", "kg"), ("lc", "m"), ("I", "kg*m^2"), ("Jm", "kg*m^2"),
        ("k", "N*m/rad"), ("a1", "N*m/rad^3"), ("a2", "N*m/rad"), ("ksw", "N*m/rad"),
        ("asw", "1/rad^2"), ("g1", "N*m"), ("g2", "s/rad"), ("g3", "s/rad"), ("g4", "N*m"),
        ("g5", "s/rad"), ("g6", "N*m*s/rad"))

    @property
    def size(self) -> int:
        return len(self.FIELDS) * self.n_links

    @property
    def names(self) -> list[str]:
        return [f"{f}_{i + 1}" for i in range(self.n_links) for f, _ in self.FIELDS]

    @property
    def units(self) -> list[str]:
        return [u for _ in range(self.n_links) for _, u in self.FIELDS]

    def index(self, field_name: str, link: int) -> int:
        """Position of ``field_name`` of link ``link`` (0-based) in ``p``."""
        keys = [f for f, _ in self.FIELDS]
        return link * len(keys) + keys.index(field_name)

    def split(self, p: Sequence) -> dict[str, list]:
        """``{field: [value of link 1, ..., link n]}`` for a numeric or symbolic ``p``."""
        keys = [f for f, _ in self.FIELDS]
        if p.shape[0] != self.size:
            raise ValueError(f"parameter vector has {p.shape[0]} entries; expected {self.size} "
                             f"for {self.n_links} links")
        return {k: [p[self.index(k, i)] for i in range(self.n_links)] for k in keys}

    def pack(self, params: ArmParameters) -> np.ndarray:
        if params.n_links != self.n_links:
            raise ValueError(f"parameters have {params.n_links} links; layout has {self.n_links}")
        out = []
        for link, rotor, joint, fr in zip(params.links, params.rotors, params.joints,
                                          params.friction):
            out += [link.length, link.mass, link.com, link.inertia, rotor.inertia,
                    joint.stiffness, joint.a1, joint.a2, joint.k_sw, joint.a_sw, *fr.gammas]
        return np.asarray(out, dtype=float)

    def unpack(self, p: Sequence[float]) -> ArmParameters:
        """The validated ``ArmParameters`` of a numeric ``p`` (inverse of ``pack``)."""
        v = self.split(np.asarray(p, dtype=float))
        n = range(self.n_links)
        return ArmParameters(
            links=tuple(Link(v["l"][i], v["m"][i], v["lc"][i], v["I"][i]) for i in n),
            rotors=tuple(Rotor(v["Jm"][i]) for i in n),
            joints=tuple(Joint(v["k"][i], v["a1"][i], v["a2"][i], v["ksw"][i], v["asw"][i])
                         for i in n),
            friction=tuple(Friction(*(v[f"g{j}"][i] for j in range(1, 7))) for i in n))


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

