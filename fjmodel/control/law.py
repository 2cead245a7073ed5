"""A control law is one object: ``Law`` (the protocol) and one registry of them.

A law says what it is once: its name (the same in the API, the CLI, JSON and as the
prefix of its C kernels), the packed order of its settings g, of its state z (the MSAC
integral gains; empty for a static law) and of the signals it reports beside the torque
(its gains), and how to build its symbolic expressions

    τ = τ(x, y_m, z, g, p),   ż = f_z(x, y_m, z, g, p)

from the plant state x, the tracked signal y_m = [x, y, ẋ, ẏ], the packed arm
parameters p. The closed loop, ``simulate``, the scenarios, the C export and the
benchmarks ask the law; none branches on its name. A law's settings object (its gains,
e.g. ``MsacSettings``) names its law (``settings.law``), carries the tracked signal
(``settings.tracks``) and packs itself (``settings.pack()``); ``simulate(model, path,
settings)`` needs nothing else.

Adding a law: one module with its settings dataclass and a ``Law``, registered with
``register`` (``fjm`` then offers it); see ``tests/test_law_protocol.py`` for a law
defined in a test file alone.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Callable, Protocol

import casadi as ca
import numpy as np

from .composite import ControllerSymbols, controller_symbols, saturated
from .settings import Setting, Tracks, declared_settings

__all__ = ["Law", "Composite", "LawSettings", "LawExpressions", "LawFunctions", "Controller", "register",
           "law_named", "registered_laws"]


class LawSettings(Protocol):
    """What ``simulate`` needs of a law's settings object."""

    tracks: Tracks

    @property
    def law(self) -> "Law": ...

    def pack(self) -> np.ndarray: ...


@dataclass(frozen=True)
class LawExpressions:
    """The symbolic law: torque τ (n), reported signals (``Law.monitor``), state rate ż.
    On an arm with torque limits the torque is saturated after the law (``Law.functions``)."""

    tau: ca.SX
    monitor: ca.SX
    state_rate: ca.SX


@dataclass(frozen=True)
class Composite:
    """What a law of the paper's transpose-Jacobian composite family (eqs. 38, 44) has
    beyond the protocol: its monitor is K_e = [K_p11, K_p22, K_d11, K_d22], bounded (a
    run past the divergence bound on it has diverged) and frozen by the stability
    analysis (``analysis``); ``integral_gains(z)`` is the part of K_e that persists
    between the corners (None: all of K_e)."""

    integral_gains: Callable[[np.ndarray], np.ndarray] | None = None


@dataclass(frozen=True, eq=False)
class LawFunctions:
    """Named CasADi Functions of one law for n links.

    ``torque(x, target, [z,] g, p) -> (tau, monitor)``, ``state_rate`` (laws with a state)
    ``-> z_dot``, ``step`` (all three at once, what an embedded step evaluates)."""

    torque: ca.Function
    state_rate: ca.Function | None
    step: ca.Function
    has_state: bool

    def call_args(self, x, target, z, g, p) -> list:
        """The arguments in the Functions' order (z only for a law with a state)."""
        return [x, target, z, g, p] if self.has_state else [x, target, g, p]


@dataclass(frozen=True, eq=False)
class Law:
    """One control law. ``expressions(s, z, g)`` builds its ``LawExpressions`` from the
    controller symbols ``s`` (x, target, p), its state z and settings g (CasADi SX)."""

    name: str
    title: str
    state: tuple[str, ...]
    monitor: tuple[str, ...]
    expressions: Callable[[ControllerSymbols, ca.SX, ca.SX], LawExpressions]
    #: its settings dataclass: ``settings_type()`` are its defaults, ``tracks=`` a keyword;
    #: the settings it declares (``settings.setting``) are the law's g, in field order
    settings_type: type | None = None
    #: the names of the packed settings g: read from ``settings_type``'s declarations
    #: (give them only for a settings type that declares none)
    settings: tuple[str, ...] = ()
    #: the allowed range of each packed setting (the generated C checks them); () = any;
    #: read from the declarations like ``settings``
    settings_ranges: tuple = ()
    #: (settings, reason) -> a likely cause of a divergence, or None for the generic one
    divergence_hint: Callable[[object, str], str | None] | None = None
    #: the composite family's traits (its monitor K_e bounded and frozen by the analysis),
    #: or None for a law of another family
    composite: Composite | None = None
    #: the units of the monitor and state entries (saved runs name them); () = "1"
    monitor_units: tuple[str, ...] = ()
    state_units: tuple[str, ...] = ()
    #: per state entry, the setting that bounds it from above (None: no bound): the
    #: embedded step projects its explicit-Euler update onto it (``state_rate`` cuts the
    #: rate at the bound already; this keeps a finite step from overshooting it)
    state_ceilings: tuple = ()
    #: the numbers of links the law is built for (None: any)
    link_counts: tuple[int, ...] | None = None
    #: why the law is exported in double precision only (None: single is offered too)
    double_only: str | None = None
    #: (settings, params) -> z(0) (None: zeros, the paper's K_Ie(0) = 0)
    initial: Callable[[object, object], np.ndarray] | None = None
    #: (settings, model, path, x0) -> None, or a ValueError naming why the law cannot run
    #: this path on this arm from this start (None: every law can)
    check: Callable[[object, object, object, np.ndarray], None] | None = None

    def __post_init__(self) -> None:
        declared = declared_settings(self.settings_type)
        if declared:
            if self.settings or self.settings_ranges:
                raise ValueError(f"law {self.name!r}: its settings are declared by "
                                 f"{self.settings_type.__name__}; give neither settings nor "
                                 "settings_ranges")
            object.__setattr__(self, "settings", tuple(d.name for d in declared))
            object.__setattr__(self, "settings_ranges", tuple(d.range for d in declared))
        if not self.name.isidentifier() or self.name != self.name.lower():
            raise ValueError(f"law name {self.name!r} must be a lower-case identifier (it "
                             "prefixes C functions)")
        for what, units, names in (("monitor", self.monitor_units, self.monitor),
                                   ("state", self.state_units, self.state)):
            if units and len(units) != len(names):
                raise ValueError(f"law {self.name!r}: {len(units)} {what} units for "
                                 f"{len(names)} entries")
        if self.state_ceilings and (len(self.state_ceilings) != len(self.state) or any(
                c is not None and c not in self.settings for c in self.state_ceilings)):
            raise ValueError(f"law {self.name!r}: state_ceilings must name, for each of its "
                             f"{len(self.state)} state entries, one of its settings or None")
        if self.settings_ranges and len(self.settings_ranges) != len(self.settings):
            raise ValueError(f"law {self.name!r}: {len(self.settings_ranges)} settings ranges "
                             f"for {len(self.settings)} settings")

    def __repr__(self) -> str:
        return f"Law({self.name!r})"

    @property
    def declared(self) -> tuple[Setting, ...]:
        """Its settings as declared (name, symbol, unit, range, default, meaning); empty
        for a law whose settings type declares none."""
        return declared_settings(self.settings_type)

    @property
    def monitor_bound(self) -> bool:
        """Whether a run is declared diverged past a bound on its monitor (K_e: the
        composite family's)."""
        return self.composite is not None

    @property
    def has_state(self) -> bool:
        return bool(self.state)

    def supports(self, n_links: int) -> bool:
        """True when the law is built for an arm of ``n_links`` links."""
        return self.link_counts is None or n_links in self.link_counts

    def functions(self, n_links: int, gravity: bool = False,
                  torque_limits: bool = False) -> LawFunctions:
        """The law's Functions for n links; ``gravity``, ``torque_limits``: the arm's
        effects its graph handles (``composite.ControllerSymbols``; an arm's are
        ``Law.functions_for(params)``)."""
        return _functions(self, n_links, bool(gravity), bool(torque_limits))

    def functions_for(self, params) -> LawFunctions:
        """The law's Functions for the arm ``params`` (its links and effects)."""
        from ..core.models import Features
        f = Features.of(params)
        return self.functions(params.n_links, f.gravity, f.torque_limits)

    def initial_state(self, settings, params=None) -> np.ndarray:
        """z(0) for the arm ``params``: the law's ``initial`` (a stated prior), else zeros
        (the paper's K_Ie(0) = 0)."""
        if self.initial is None:
            return np.zeros(len(self.state))
        if params is None:
            raise ValueError(f"the {self.name} law's initial state needs the arm's parameters")
        return np.asarray(self.initial(settings, params), dtype=float).ravel()


@lru_cache(maxsize=None)
def _functions(law: Law, n_links: int, gravity: bool, torque_limits: bool) -> LawFunctions:
    s = controller_symbols(n_links, gravity, torque_limits)
    z, g = ca.SX.sym("z", len(law.state)), ca.SX.sym("g", len(law.settings))
    ex = law.expressions(s, z, g)
    ex = LawExpressions(saturated(s, ex.tau), ex.monitor, ex.state_rate)  # ±τ_max, any law
    for name, expr, size in (("tau", ex.tau, n_links), ("monitor", ex.monitor, len(law.monitor)),
                             ("state_rate", ex.state_rate, len(law.state))):
        if expr.shape[0] != size:
            raise ValueError(f"law {law.name!r}: {name} has {expr.shape[0]} entries; expected "
                             f"{size}")
    args = [s.x, s.target] + ([z] if law.has_state else []) + [g, s.p]
    names = ["x", "target"] + (["z"] if law.has_state else []) + ["g", "p"]
    opts = {"cse": True}
    prefix = f"fj_{law.name}"
    torque = ca.Function(f"{prefix}_torque", args, [ex.tau, ex.monitor], names,
                         ["tau", "monitor"], opts)
    rate = ca.Function(f"{prefix}_state_rate", args, [ex.state_rate], names, ["z_dot"], opts) \
        if law.has_state else None
    step = ca.Function(f"{prefix}_law", args, [ex.tau, ex.monitor, ex.state_rate], names,
                       ["tau", "monitor", "z_dot"], opts)
    return LawFunctions(torque, rate, step, law.has_state)


_REGISTRY: dict[str, Law] = {}


def register(law: Law) -> Law:
    """Add ``law`` to the registry (the CLI's choices); returns it."""
    if law.name in _REGISTRY and _REGISTRY[law.name] is not law:
        raise ValueError(f"a law named {law.name!r} is registered already")
    _REGISTRY[law.name] = law
    return law


def law_named(name) -> Law:
    """The registered law of that name (or the law itself)."""
    if isinstance(name, Law):
        return name
    try:
        return _REGISTRY[name]
    except (KeyError, TypeError):
        raise ValueError(f"unknown controller {name!r}; allowed: "
                         f"{', '.join(_REGISTRY)}") from None


def registered_laws() -> tuple[Law, ...]:
    return tuple(_REGISTRY.values())


class Controller:
    """numpy wrapper of one law for one arm: τ, its gains and its state rate.

    >>> import numpy as np
    >>> from fjmodel import paper_parameters, NonadaptiveSettings
    >>> c = Controller(NonadaptiveSettings(), paper_parameters())
    >>> tau, gains = c.torque(np.zeros(8), [9.0, 0.0, 0.0, 0.0])
    >>> tau.round(6).tolist(), gains.tolist()
    ([0.0, 0.0], [7.0, 7.0, 10.0, 10.0])
    """

    def __init__(self, settings: LawSettings, params) -> None:
        self.law: Law = settings.law
        self.functions = self.law.functions_for(params)
        self.g, self.p = settings.pack(), params.pack()

    def _args(self, x, target, z):
        z = np.zeros(len(self.law.state)) if z is None else z
        return self.functions.call_args(x, target, z, self.g, self.p)

    def torque(self, x, target, z=None) -> tuple[np.ndarray, np.ndarray]:
        """(τ [N·m], the law's gains) for plant state x, tracked signal and law state z."""
        tau, monitor = self.functions.torque(*self._args(x, target, z))
        return np.asarray(tau, dtype=float).ravel(), np.asarray(monitor, dtype=float).ravel()

    def state_rate(self, x, target, z=None) -> np.ndarray:
        """ż (empty for a law without a state)."""
        if not self.law.has_state:
            return np.zeros(0)
        return np.asarray(self.functions.state_rate(*self._args(x, target, z)),
                          dtype=float).ravel()
