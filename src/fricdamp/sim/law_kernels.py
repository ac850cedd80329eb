"""Compiled implementations of the built-in control laws (dispatched by kind code).

Each law is ``law(kind, parameters, state, observation) -> normal_force`` and may update
``state`` in place; kinds and the observation layout are defined in fricdamp.laws.base.
"""

from __future__ import annotations

from ..laws.base import KIND_PASSIVE
from ._jit import jit as _jit

jit = _jit(globals())


@jit
def builtin_law(kind, parameters, state, observation):
    """Normal force (N) commanded by built-in law ``kind``; NaN for an unknown kind."""
    if kind == KIND_PASSIVE:
        return parameters[0]
    return float("nan")
