"""Compiled implementations of the built-in control laws (dispatched by kind code).

Each law is ``law(kind, parameters, state, observation) -> normal_force`` and updates
``state`` in place; kinds, parameter and state layouts and the observation layout are
defined in fricdamp.laws (base.py, coelho.py).
"""

from __future__ import annotations

import numpy as np

from ..laws.base import KIND_EXPORTED_C, KIND_PASSIVE, KIND_SCHEDULE
from ._jit import is_pure as _is_pure
from ._jit import jit as _jit
from ._jit import jit_inline as _jit_inline
from ._jit import jit_plain as _jit_plain

jit = _jit(globals())
jit_inline = _jit_inline(globals())
jit_plain = _jit_plain(globals())

if _is_pure(globals()):
    from .c_call import call_c_law_python as call_c_law
else:
    from .c_call import call_c_law

KIND_CASE_A, KIND_CASE_B, KIND_CASE_C, KIND_CASE_D = 1, 2, 3, 4
# common parameter block
P_MIN, P_MAX, P_RATE, P_TAU, P_PERIOD, P_BAND, P_INITIAL = 0, 1, 2, 3, 4, 5, 6
P_SPECIFIC = 7
# state
S_PEAK, S_EXTREMUM, S_DIRECTION, S_STARTED, S_OUTPUT, S_PREVIOUS_RATE = 0, 1, 2, 3, 4, 5


@jit_inline
def update_peak(parameters, state, u):
    """Peak detector with a hysteresis band: returns the last confirmed peak or valley.

    An extremum of the sampled deformation u counts once u has moved back from it by more
    than the band; before the first one the value is the initial peak.
    """
    band = parameters[P_BAND]
    if state[S_STARTED] == 0.0:
        state[S_STARTED] = 1.0
        state[S_EXTREMUM] = u
        state[S_DIRECTION] = 0.0
        return state[S_PEAK]
    direction = state[S_DIRECTION]
    extremum = state[S_EXTREMUM]
    if direction > 0.0:
        if u >= extremum:
            state[S_EXTREMUM] = u
        elif u < extremum - band:
            state[S_PEAK] = extremum
            state[S_DIRECTION] = -1.0
            state[S_EXTREMUM] = u
    elif direction < 0.0:
        if u <= extremum:
            state[S_EXTREMUM] = u
        elif u > extremum + band:
            state[S_PEAK] = extremum
            state[S_DIRECTION] = 1.0
            state[S_EXTREMUM] = u
    else:
        if u > extremum + band:
            state[S_DIRECTION] = 1.0
            state[S_EXTREMUM] = u
        elif u < extremum - band:
            state[S_DIRECTION] = -1.0
            state[S_EXTREMUM] = u
    return state[S_PEAK]


@jit_inline
def shape(code, x):
    """Boundary-layer function phi: 0 = |tanh(x)|, 1 = min(|x|, 1)."""
    if code == 1.0:
        return min(abs(x), 1.0)
    return abs(np.tanh(x))


@jit_inline
def condition(parameters, state, command):
    """Clip to [min, max], then first-order lag and rate limit of the actuator."""
    lo = parameters[P_MIN]
    hi = parameters[P_MAX]
    target = min(max(command, lo), hi)
    previous = state[S_OUTPUT]
    period = parameters[P_PERIOD]
    tau = parameters[P_TAU]
    if tau > 0.0:
        target = previous + (target - previous) * (1.0 - np.exp(-period / tau))
    largest = parameters[P_RATE] * period
    if target > previous + largest:
        target = previous + largest
    elif target < previous - largest:
        target = previous - largest
    target = min(max(target, lo), hi)
    state[S_OUTPUT] = target
    return target


@jit_plain
def builtin_law(kind, parameters, state, observation):
    """Normal force (N) commanded by built-in law ``kind``; NaN for an unknown kind."""
    if kind == KIND_PASSIVE:
        return parameters[0]
    if kind == KIND_SCHEDULE:
        # state: the index of this sample, then the table (parameters[0] entries); the
        # last entry is held once the table ends
        index = int(state[0])
        state[0] = index + 1.0
        last = int(parameters[0]) - 1
        return state[1 + min(index, last)]
    if kind == KIND_EXPORTED_C:
        # the exported C code's step (fricdamp.export.ExportedLaw): it clips, lags and
        # keeps its memory in the state row itself
        return call_c_law(parameters[0], state, observation[1], observation[2])
    u = observation[1]
    rate = observation[2]
    peak = abs(update_peak(parameters, state, u))
    if kind == KIND_CASE_A:
        command = parameters[P_SPECIFIC] * peak
    elif kind == KIND_CASE_B:
        if u * rate > 0.0:
            command = parameters[P_SPECIFIC] * peak
        else:
            command = parameters[P_SPECIFIC + 1]
    elif kind == KIND_CASE_C:
        gain = parameters[P_SPECIFIC]
        eta = parameters[P_SPECIFIC + 1]
        command = gain * peak * shape(parameters[P_SPECIFIC + 2], rate / eta)
    elif kind == KIND_CASE_D:
        gain = parameters[P_SPECIFIC]
        eta = parameters[P_SPECIFIC + 1]
        code = parameters[P_SPECIFIC + 2]
        extra = parameters[P_SPECIFIC + 3]
        horizon = parameters[P_SPECIFIC + 4]
        if parameters[P_SPECIFIC + 5] == 1.0:
            omega = parameters[P_SPECIFIC + 6]
            predicted = rate - horizon * omega * omega * u
        else:
            previous = state[S_PREVIOUS_RATE] if state[S_STARTED] > 1.0 else rate
            predicted = rate + horizon / parameters[P_PERIOD] * (rate - previous)
        state[S_PREVIOUS_RATE] = rate
        state[S_STARTED] = 2.0
        command = gain * peak * shape(code, extra * predicted / eta)
    else:
        return np.nan
    return condition(parameters, state, command)
