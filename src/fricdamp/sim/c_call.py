"""Calling an exported law's compiled C step function from the stepping loop (internal).

``call_c_law(address, state, deformation, rate)`` calls ``double step(double *state, double
deformation, double deformation_rate)`` at ``address`` (a float holding the function's
address, exact below 2**53) with the law's state row, which the C code updates in place.
Compiled, it is a numba intrinsic that turns the address into a function pointer (numba has
none built in: numba/numba#9064; calling a ctypes object as a global would freeze the
address into the machine code and compile the whole loop again for every library), so the
one cached kernel runs any exported law. In the plain-Python copy of the kernel it is the
same call through ctypes.
"""

from __future__ import annotations

import ctypes

import numpy as np

_C_STEP = ctypes.CFUNCTYPE(ctypes.c_double, ctypes.c_void_p, ctypes.c_double, ctypes.c_double)


def call_c_law_python(address, state, deformation, rate) -> float:
    """The call through ctypes (the plain-Python kernel's path); NaN (which stops the run)
    unless ``state`` is a contiguous float64 array, the struct's memory."""
    if state.dtype != np.float64 or not state.flags.c_contiguous:
        return np.nan
    return _C_STEP(int(address))(state.ctypes.data, float(deformation), float(rate))


def _make_intrinsic():
    from llvmlite import ir
    from numba import types
    from numba.extending import intrinsic

    @intrinsic
    def call_c_law(typingctx, address, state, deformation, rate):
        signature = types.float64(types.float64, state, types.float64, types.float64)
        if not (isinstance(state, types.Array) and state.layout == "C" and state.ndim == 1):
            # not the struct's memory: NaN, which stops the run (a caller's strided state)
            def not_contiguous(context, builder, signature, arguments):
                return context.get_constant(types.float64, float("nan"))

            return signature, not_contiguous

        def codegen(context, builder, signature, arguments):
            address_value, state_value, deformation_value, rate_value = arguments
            array = context.make_array(signature.args[1])(context, builder, state_value)
            double = ir.DoubleType()
            function_type = ir.FunctionType(double, [array.data.type, double, double])
            integer = builder.fptoui(address_value, ir.IntType(64))
            pointer = builder.inttoptr(integer, function_type.as_pointer())
            return builder.call(pointer, [array.data, deformation_value, rate_value])

        return signature, codegen

    return call_c_law


call_c_law = _make_intrinsic()
