"""The stepping loop's call of an exported C step function by its address (fricdamp.sim.c_call),
compiled and interpreted, against the C function called by ctypes."""

import ctypes
import shutil
import subprocess

import numpy as np
import pytest
from numba import njit

from fricdamp.sim.c_call import call_c_law, call_c_law_python

COMPILER = next((shutil.which(c) for c in ("cc", "gcc", "clang") if shutil.which(c)), None)
SOURCE = """
typedef struct { double count; double last; } step_state;
double step(step_state *state, double deformation, double deformation_rate)
{
    state->count += 1.0;
    state->last = deformation_rate;
    return 3.0 * deformation + state->count;
}
"""


@pytest.fixture(scope="module")
def library(tmp_path_factory):
    if COMPILER is None:
        pytest.skip("no C compiler on this machine")
    folder = tmp_path_factory.mktemp("c_call")
    (folder / "step.c").write_text(SOURCE)
    library = folder / "libstep.so"
    subprocess.run(
        [COMPILER, "-shared", "-fPIC", "-o", str(library), str(folder / "step.c")], check=True
    )
    return ctypes.CDLL(str(library))


@pytest.fixture
def address(library):
    """The step function's address as the loop's parameters hold it (the library stays
    loaded for the module)."""
    return float(ctypes.cast(library.step, ctypes.c_void_p).value)


@njit
def _compiled(address, state, deformation, rate):
    return call_c_law(address, state, deformation, rate)


@pytest.mark.parametrize("call", [_compiled, call_c_law_python], ids=["compiled", "python"])
def test_the_call_runs_the_function_on_the_state_row_in_place(address, call):
    rows = np.zeros((3, 4))
    assert call(address, rows[1], 0.5, -2.0) == 2.5
    assert call(address, rows[1], 1.0, 7.0) == 5.0
    np.testing.assert_array_equal(rows, [[0, 0, 0, 0], [2.0, 7.0, 0, 0], [0, 0, 0, 0]])


@pytest.mark.parametrize("call", [_compiled, call_c_law_python], ids=["compiled", "python"])
def test_a_strided_state_is_refused_with_nan_and_left_alone(address, call):
    rows = np.zeros((4, 3))
    assert np.isnan(call(address, rows[:, 1], 0.5, -2.0))  # a column: not the struct's memory
    assert not rows.any()
