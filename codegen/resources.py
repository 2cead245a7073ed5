"""Where the C sources are, in a source checkout and in an installed wheel alike.

The package ``fjmodel.codegen`` is the folder ``codegen/`` of the source tree; its C
runtime, harness and Makefile travel with it as package data, and ``generated_c/`` travels
as ``fjmodel/generated_c`` beside it, so ``../generated_c`` from the Makefile is the same
folder in both layouts. Builds go to ``$FJMODEL_BUILD_DIR``, else the checkout's
``build/``, else ``~/.cache/fjmodel/build`` (an installed package never writes into
site-packages).
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["codegen_dir", "generated_dir", "source_tree", "build_root"]


def codegen_dir() -> Path:
    """The folder with the Makefile and harness/."""
    return Path(__file__).resolve().parent


def source_tree() -> Path | None:
    """The checkout this package runs from, or None when it is installed from a wheel."""
    root = codegen_dir().parent
    return root if (root / "pyproject.toml").is_file() and (root / "fjmodel").is_dir() else None


def generated_dir(writable: bool = False) -> Path:
    """The generated C this package carries; with ``writable``, only in a source checkout
    (an installed package is regenerated with ``fjm codegen --out DIR``)."""
    path = codegen_dir().parent / "generated_c"
    if writable and source_tree() is None:
        raise ValueError("fjm codegen writes into the source tree's generated_c/ only from a "
                         "checkout; an installed fjmodel needs --out DIR")
    return path


def build_root() -> Path:
    env = os.environ.get("FJMODEL_BUILD_DIR")
    if env:
        return Path(env)
    root = source_tree()
    if root is not None:
        return root / "build"
    return Path.home() / ".cache" / "fjmodel" / "build"
