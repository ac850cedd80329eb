"""Controllers exported as C code for a real-time target, checked against the simulation.

* :func:`controller_c`: C99 source (header and implementation) of a built-in law (passive,
  cases A-D of Coelho et al. 2014) or of the VPDA controller (Laffranchi et al. 2010), the
  parameters baked in to the last bit;
* :func:`write`: the files, with test vectors and a C check program for the target;
  :func:`check` compiles and runs that program here;
* :func:`build`: compiled here and loaded, as a law for ``fd.simulate`` or a controller for
  ``fricdamp.rig.run_loop`` (software in the loop);
* :func:`reference_outputs`: the simulation's own commands for a sequence of readings;
  :func:`simulated_inputs` the readings a law sees in a simulation, :func:`sample_inputs`
  synthetic readings that exercise every branch.
"""

from .build import (
    CHECK_TOLERANCE,
    CheckResult,
    ExportedLaw,
    ExportedVpdaController,
    build,
    check,
    find_compiler,
    reference_outputs,
    sample_inputs,
    simulated_inputs,
    write,
)
from .c_source import COMPILE_FLAGS, CSource, controller_c

__all__ = [
    "CHECK_TOLERANCE",
    "COMPILE_FLAGS",
    "CSource",
    "CheckResult",
    "ExportedLaw",
    "ExportedVpdaController",
    "build",
    "check",
    "controller_c",
    "find_compiler",
    "reference_outputs",
    "sample_inputs",
    "simulated_inputs",
    "write",
]
