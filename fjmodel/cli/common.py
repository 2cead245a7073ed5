"""Argument types shared by the ``fjm`` subcommands."""

from __future__ import annotations

import argparse

__all__ = ["positive_int", "paper_model"]


def positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text}")
    return value


def paper_model(kind: str, stiffness: float | None = None, rotor_coupling=None):
    """The paper's arm as ``kind``, with Spong's k set by ``--stiffness`` (linear only: the
    nonlinear joint is set by a1, a2, k_sw, a_sw, and a stiffness it would not use is
    refused rather than reported)."""
    from ..core.models import build_model
    from ..core.params import paper_parameters

    params = paper_parameters()
    if stiffness is not None:
        if kind != "linear":
            raise ValueError(f"--stiffness sets Spong's k of the linear model; the {kind} "
                             "joint's stiffness is a1, a2, k_sw, a_sw (fjmodel.Joint)")
        params = params.with_joints(stiffness=stiffness)
    return build_model(kind, params, rotor_coupling=rotor_coupling)
