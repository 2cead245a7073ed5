"""Former public names, kept one release: ``renamed`` makes a module's ``__getattr__``
(PEP 562) that gives each former name the value of its new one, with a
``DeprecationWarning`` naming the new name; ``former_key`` is the notice for a file key or
a CLI option renamed (a ``FutureWarning``, shown to the user: ``fjm`` prints it as one
line).

>>> import warnings, fjmodel.control.msac as m
>>> with warnings.catch_warnings(record=True) as w:
...     warnings.simplefilter("always")
...     m.MsacGains is m.MsacSettings, str(w[0].message)
(True, 'fjmodel.control.msac.MsacGains is now MsacSettings (a law has settings, not only gains)')
"""

from __future__ import annotations

import warnings

__all__ = ["renamed", "former_key"]


def former_key(where: str, old: str, new: str) -> None:
    """The one-line notice that ``where`` (a file, a command) used ``old``, read as its new
    name ``new`` until 0.3.

    Parameters
    ----------
    where : str
        The file or command.
    old, new : str
        The former and the new name.
    """
    warnings.warn(f"{where}: {old!r} is now {new!r} (read as {new!r} until 0.3)",
                  FutureWarning, stacklevel=3)


def renamed(module: str, names: dict[str, str], why: str = ""):
    """A module ``__getattr__`` for ``module`` (its ``__name__``) mapping each former name
    of ``names`` (former -> new) to the new one, warning once per use.

    Parameters
    ----------
    module : str
        The module's ``__name__``.
    names : dict
        Former name -> new name (an attribute of the module).
    why : str, optional
        The reason, in parentheses after the notice.
    """
    import sys

    def __getattr__(name: str):
        if name not in names:
            raise AttributeError(f"module {module!r} has no attribute {name!r}")
        new = names[name]
        warnings.warn(f"{module}.{name} is now {new}" + (f" ({why})" if why else ""),
                      DeprecationWarning, stacklevel=2)
        return getattr(sys.modules[module], new)
    return __getattr__
