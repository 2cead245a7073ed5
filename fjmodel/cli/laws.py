"""``fjm laws``: the registered control laws and their settings, as each declares them
(name, the paper's symbol, unit, allowed range, default, meaning): what ``--set
NAME=VALUE``, a settings file's ``[settings]``, the C's ``FJ_<LAW>_G_<NAME>`` and the FMU's
parameters take."""

from __future__ import annotations

import argparse
import json
import math

__all__ = ["add_arguments", "run", "settings_table"]


def add_arguments(p: argparse.ArgumentParser, name: str) -> None:
    p.add_argument("law", nargs="?", default=None, help="one law (default: every law)")
    p.add_argument("--json", action="store_true")


def _default(v) -> str:
    return "inf" if isinstance(v, float) and math.isinf(v) else f"{v:g}"


def settings_table(law) -> list[dict]:
    """One row per declared setting of ``law``."""
    return [{"name": d.name, "symbol": d.symbol, "unit": d.unit,
             "range": d.range.describe(), "default": _default(d.default), "doc": d.doc}
            for d in law.declared]


def run(args: argparse.Namespace) -> int:
    from ..control.law import law_named, registered_laws
    laws = [law_named(args.law)] if args.law else list(registered_laws())
    if args.json:
        print(json.dumps({law.name: {"title": law.title, "settings": settings_table(law)}
                          for law in laws}, indent=1, ensure_ascii=False))
        return 0
    for law in laws:
        rows = settings_table(law)
        print(f"{law.name}: {law.title}")
        width = max(len(r["name"]) for r in rows) if rows else 4
        for r in rows:
            print(f"  {r['name']:<{width}}  {r['symbol']:<6} {r['range']:<28} "
                  f"default {r['default']:<6}  {r['doc']}")
        print()
    return 0
