"""The one generator of the export's text files: each target is a folder of Jinja2
templates under ``codegen/templates/`` (``fmu/``: modelDescription.xml and the model
header; ``spatial/``: a URDF robot's header; ``controller/``: the embedded controller API
of every exported law, its table and its C++17 wrapper; ``robot_controller/``: a URDF
robot's controller and its firmware), rendered with the filters below. CasADi writes the
kernels; everything around them is rendered here (acados' ``c_templates_tera`` is the
model).
"""

from __future__ import annotations

import math
from functools import lru_cache
from pathlib import Path
from xml.sax.saxutils import quoteattr

import jinja2

from fjmodel import __version__

__all__ = ["render", "TEMPLATES", "c_real", "xml_number"]

TEMPLATES = Path(__file__).resolve().parent / "templates"


def c_real(v: float, single: bool = False, config: bool = False) -> str:
    """A real as C reads it back exactly: the one C number formatter of the export.

    A double literal (infinities as ``HUGE_VAL``); ``single``: a float literal (``2.5f``,
    ``HUGE_VALF``), the double's nearest float; ``config``: a literal of the export's
    own type, ``FJ_R(2.5)`` (infinities ``FJ_HUGE``), which ``fj_config.h`` makes a
    double or a float (the tables of the generated headers)."""
    v = float(v)
    if math.isinf(v):
        sign = "-" if v < 0 else ""
        return sign + ("FJ_HUGE" if config else "HUGE_VALF" if single else "HUGE_VAL")
    if config:
        return f"FJ_R({v!r})"
    if single:
        import numpy as np
        text = str(np.float32(v))            # the shortest text of the float
        return text + ("f" if "." in text or "e" in text else ".f")
    return repr(v)


def xml_number(v: float) -> str:
    """xs:double (infinities are INF, -INF)."""
    v = float(v)
    return "INF" if v == math.inf else "-INF" if v == -math.inf else repr(v)


@lru_cache(maxsize=1)
def _environment() -> jinja2.Environment:
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(str(TEMPLATES)),
                             undefined=jinja2.StrictUndefined, keep_trailing_newline=True,
                             trim_blocks=True, lstrip_blocks=True, autoescape=False)
    env.filters.update(c_real=c_real, xml_number=xml_number, quoteattr=quoteattr,
                       repr=repr)
    env.globals.update(version=__version__)
    return env


def render(template: str, **context) -> str:
    """``template`` (a path under ``codegen/templates/``, e.g. ``"fmu/modelDescription.xml.j2"``)
    rendered with ``context``; a name the template uses but the context lacks is an error."""
    return _environment().get_template(template).render(**context)
