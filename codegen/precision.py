"""The real type of an export: double (the default) or single precision for an MCU's FPU.

CasADi's ``casadi_real="float"`` option alone is not single precision: its code still calls
the double ``sin``, ``cos``, ``tanh``, ``exp``, ``fmax`` and uses double literals, so every
operation is promoted to double and an FPU without double support (a Cortex-M4F) falls
back to software routines. ``single_precision_source`` completes it on the generated text:
the float math functions (``sinf``, …) and float literals (``2.f``), so that the kernels
compile under ``-Wdouble-promotion -Wfloat-conversion -Werror`` (a test builds them so).
Integers are 32-bit (``casadi_int`` = ``int``).

The embedded API and the generated tables use ``fj_real``, ``FJ_R(literal)`` and
the ``FJ_SQRT``/``FJ_FABS``/``FJ_FLOOR``/``FJ_HUGE`` macros that ``fj_config.h`` defines per precision.

Examples
--------
>>> single_precision_source("  a1=(2.*sin(a0));\\n  a2=fmax(a1,1.5000000000000000e-01);")
'  a1=(2.f*sinf(a0));\\n  a2=fmaxf(a1,1.5000000000000000e-01f);'
"""

from __future__ import annotations

import re

from fjmodel.core.choices import Choice

__all__ = ["Precision", "single_precision_source", "MATH_FUNCTIONS"]


class Precision(Choice):
    DOUBLE = "double"
    SINGLE = "single"
    label = classmethod(lambda cls: "precision")

    @property
    def real(self) -> str:
        """The C type of casadi_real / fj_real."""
        return "double" if self is Precision.DOUBLE else "float"

    @property
    def integer(self) -> str:
        """The C type of casadi_int (CasADi's default for double; 32-bit for single)."""
        return "long long int" if self is Precision.DOUBLE else "int"

    @property
    def codegen_options(self) -> dict:
        return {"with_header": True, "casadi_real": self.real, "casadi_int": self.integer}

    def config_prelude(self) -> list[str]:
        """The lines of fj_config.h that fix the real type and its math."""
        single = self is Precision.SINGLE
        suffix = "f" if single else ""
        return [f"/* the real type of this export (fjm codegen --precision {self.value}) */",
                f"typedef {self.real} fj_real;",
                f"#define FJ_PRECISION_SINGLE {int(single)}",
                "#define FJ_R(x) x##f  /* a real literal */" if single else
                "#define FJ_R(x) x  /* a real literal */",
                f"#define FJ_HUGE HUGE_VAL{'F' if single else ''}",
                f"#define FJ_SQRT sqrt{suffix}", f"#define FJ_FABS fabs{suffix}",
                f"#define FJ_FLOOR floor{suffix}",
                "/* the relative resolution of fj_real */",
                f"#define FJ_EPSILON FJ_R({'1.1920929e-07' if single else '2.220446049250313e-16'})"]


#: the C99 math functions CasADi's generated code may call (each has an ``f`` variant)
MATH_FUNCTIONS = ("sin", "cos", "tan", "asin", "acos", "atan", "atan2", "sinh", "cosh",
                  "tanh", "asinh", "acosh", "atanh", "exp", "expm1", "log", "log1p", "log10",
                  "sqrt", "cbrt", "pow", "fabs", "floor", "ceil", "fmin", "fmax", "fmod",
                  "erf", "hypot", "copysign")
_CALL = re.compile(r"\b(" + "|".join(MATH_FUNCTIONS) + r")\(")
_LITERAL = re.compile(r"(?<![\w.])(\d+\.\d*(?:[eE][-+]?\d+)?|\d+[eE][-+]?\d+|\.\d+(?:[eE][-+]?\d+)?)"
                      r"(?![\w.])")


def single_precision_source(text: str) -> str:
    """Generated C with float math calls and float literals, comments left alone."""
    out = []
    in_comment = False
    for line in text.split("\n"):
        stripped = line.lstrip()
        if in_comment or stripped.startswith(("/*", "*")) or stripped.startswith("#"):
            in_comment = (in_comment or stripped.startswith("/*")) and "*/" not in line
            out.append(line)
            continue
        line = _CALL.sub(lambda m: f"{m.group(1)}f(", line)
        out.append(_LITERAL.sub(lambda m: f"{m.group(1)}f", line))
    return "\n".join(out)
