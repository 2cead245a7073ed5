"""``fjm laws``: the registered control laws and their settings, as each declares them
(name, the paper's symbol, unit, allowed range, default, meaning): what ``--set
NAME=VALUE``, a settings file's ``[settings]``, the C's ``FJ_<LAW>_G_<NAME>`` and the FMU's
parameters take; then a robot's laws (``joint:msac``, ``task:nonadaptive``, ...: ``fjm
simulate --urdf``), whose per-joint gains a rule gives (``joint_gains``, ``task_gains``)."""

from __future__ import annotations

import argparse
import json
import math

__all__ = ["add_arguments", "run", "settings_table", "listed_laws"]


def add_arguments(p: argparse.ArgumentParser, name: str) -> None:
    p.add_argument("law", nargs="?", default=None, help="one law: a planar law (msac, ...) or "
                   "a robot's (joint:msac, task:nonadaptive, ...); default: every law")
    p.add_argument("--json", action="store_true")


def _default(v) -> str:
    if v is None:
        return "given"                     # by the user or the rule
    if v == ():
        return "none"
    return "inf" if isinstance(v, float) and math.isinf(v) else f"{v:g}"


def settings_table(law) -> list[dict]:
    """One row per declared setting of ``law`` (a ``Law``, or a settings class); a setting
    given per joint or axis says so in its range."""
    from ..control.settings import declared_settings
    declared = law.declared if hasattr(law, "declared") else declared_settings(law)
    return [{"name": d.name, "symbol": d.symbol, "unit": d.unit,
             "range": d.range.describe() + (f" per {d.per}" if d.per else ""),
             "default": _default(d.default), "doc": d.doc}
            for d in declared]


def listed_laws(name: str | None) -> list[tuple[str, str, object]]:
    """(name, title, Law or settings class) of the laws asked for."""
    from ..control.law import law_named, registered_laws
    from ..control.robot_laws import ROBOT_SETTINGS
    robot = [(key, f"a robot's {key.split(':')[0]}-space {key.split(':')[1]} law "
              f"({cls.__name__})", cls) for key, cls in ROBOT_SETTINGS.items()]
    if name is None:
        return [(law.name, law.title, law) for law in registered_laws()] + robot
    if ":" in name:
        hit = [r for r in robot if r[0] == name]
        if not hit:
            raise ValueError(f"unknown robot law {name!r}; allowed: "
                             f"{', '.join(ROBOT_SETTINGS)}")
        return hit
    law = law_named(name)
    return [(law.name, law.title, law)]


def run(args: argparse.Namespace) -> int:
    laws = listed_laws(args.law)
    if args.json:
        print(json.dumps({name: {"title": title, "settings": settings_table(law)}
                          for name, title, law in laws}, indent=1, ensure_ascii=False))
        return 0
    for name, title, law in laws:
        rows = settings_table(law)
        print(f"{name}: {title}")
        width = max(len(r["name"]) for r in rows) if rows else 4
        for r in rows:
            print(f"  {r['name']:<{width}}  {r['symbol']:<6} {r['range']:<36} "
                  f"default {r['default']:<6}  {r['doc']}")
        print()
    return 0
