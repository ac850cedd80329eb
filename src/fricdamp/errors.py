"""Exception classes of fricdamp.

Every error names the argument, the value received and how to fix it.
"""


class FricdampError(Exception):
    """Base class of all fricdamp errors."""


class ParameterError(FricdampError, ValueError):
    """An argument or model parameter is invalid (wrong sign, NaN, out of range, unknown)."""


class SimulationError(FricdampError, RuntimeError):
    """A simulation could not be completed (non-finite state, invalid law output, ...)."""


class FricdampWarning(UserWarning):
    """A run goes ahead, but its input is not what the user probably meant (a sampled
    excitation the step grid cannot follow, ...)."""
