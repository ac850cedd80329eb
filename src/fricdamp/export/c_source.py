"""C99 source of a control law or of the VPDA controller, for a real-time target.

The generated step function does, operation for operation, what the law does in a
simulation (fricdamp.sim.law_kernels for the laws of Coelho et al. 2014,
fricdamp.laws.laffranchi.VpdaController for the VPDA): the parameters are baked in as
constants printed to the last bit (Python's shortest round-trip repr), constants that
involve exp() are computed once here with the same call the simulation makes, and each
expression keeps the simulation's order of operations. Compiled without floating-point
contraction (``-ffp-contract=off``: no fused multiply-adds) it reproduces the simulated
law to the rounding of libm's tanh (cases C and D) and to the last bit otherwise
(tests/unit/export). Only <math.h>; no allocation, no globals: the state is the caller's.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

import numpy as np

from .. import __version__
from ..errors import ParameterError
from ..laws.base import KIND_PASSIVE, Law, Passive
from ..laws.coelho import STATE_FIELDS, SemiActiveLaw
from ..laws.laffranchi import VpdaController

#: the flags the generated code is meant to be compiled with (no fused multiply-adds, so
#: the arithmetic is the simulation's; C99 for INFINITY and isnan)
COMPILE_FLAGS = ("-std=c99", "-O2", "-ffp-contract=off")

#: units of the inputs and outputs (the test vectors' column headers)
UNITS = {
    "deformation": "m",
    "deformation_rate": "m/s",
    "normal_force": "N",
    "encoder": "counts",
    "torque": "N m",
    "load_cell": "N",
    "command": "V",
}

_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


@dataclass(frozen=True)
class CSource:
    """A generated controller: ``header`` (NAME.h) and ``source`` (NAME.c) texts.

    ``kind`` is "law" (``NAME_step(state, deformation, deformation_rate)`` -> normal force,
    N) or "vpda" (``NAME_step(state, encoder_counts, torque, load_cell)`` -> amplifier
    command, V); ``inputs`` names the step's arguments after the state and ``output`` its
    result as the columns of a measurement file (a rig loop log's for the VPDA), in
    ``UNITS``; ``sample_period`` (s) is the rate the code was generated for (lags, rate
    limits, filters and predictors depend on it); ``state_fields`` the state struct's members;
    ``constants`` the baked parameters by name; ``controller`` the object it came from and,
    for a law, ``parameters`` the array the simulation hands it (its gain resolved);
    ``rate_independent`` is True for a law none of whose constants depends on the sample
    period (no lag, no rate limit, no linear predictor): the code is right at any rate, and
    built from a law that samples every step (``sample_period=None``) its ExportedLaw does
    too, so it sweeps as that law does.
    """

    name: str
    kind: str
    header: str
    source: str
    sample_period: float
    inputs: tuple[str, ...]
    output: str
    state_fields: tuple[str, ...]
    constants: dict[str, float] = field(default_factory=dict)
    controller: object = None
    parameters: tuple[float, ...] = ()
    rate_independent: bool = False

    @property
    def files(self) -> dict[str, str]:
        """File name -> text of the two files."""
        return {f"{self.name}.h": self.header, f"{self.name}.c": self.source}


def controller_c(
    controller,
    *,
    contact=None,
    sample_period: float | None = None,
    name: str = "fricdamp_controller",
) -> CSource:
    """C source of ``controller``: a built-in law (passive, cases A-D) or a VpdaController.

    Parameters
    ----------
    controller : Law or VpdaController
        What to export. A law's gain=None is resolved against ``contact``.
    contact : Jenkins, optional
        The contact the law drives (needed when a gain is None: kt / (2 mu)).
    sample_period : float, optional
        The law's sample period, s; required when the law has none (``sample_period=None``
        in a simulation means every step: give the step). A VpdaController's is its
        device's sample rate, and a different value is refused.
    name : str
        C identifier prefixing every exported symbol and naming the files.
    """
    if not isinstance(name, str) or not _NAME.match(name):
        raise ParameterError(f"name must be a C identifier (letters, digits, _), got {name!r}")
    if isinstance(controller, VpdaController):
        if sample_period is not None and not math.isclose(
            sample_period, controller.sample_period, rel_tol=1e-12
        ):
            raise ParameterError(
                f"sample_period={sample_period!r} s, but the VpdaController runs at its device's "
                f"rate ({controller.sample_period!r} s); change device.sample_rate instead"
            )
        return _vpda_source(controller, name)
    if isinstance(controller, Law):
        return _law_source(controller, contact, sample_period, name)
    raise ParameterError(
        f"controller must be a fricdamp law or a VpdaController, got {type(controller).__name__}"
    )


# --- literals --------------------------------------------------------------------------------
def literal(value: float) -> str:
    """A C double literal equal to ``value`` to the last bit (INFINITY for inf)."""
    value = float(value)
    if math.isnan(value):
        raise ParameterError("a NaN parameter cannot be exported")
    if math.isinf(value):
        return "INFINITY" if value > 0 else "(-INFINITY)"
    text = repr(value)
    return text if any(c in text for c in ".en") else text + ".0"


def _constants_block(constants: dict[str, float]) -> str:
    return "\n".join(
        f"static const double {key} = {literal(value)};" for key, value in constants.items()
    )


def _used(constants: dict[str, float], *texts: str) -> dict[str, float]:
    """The constants the code reads (a mode's unread ones would draw compiler warnings)."""
    code = "\n".join(texts)
    return {key: value for key, value in constants.items() if re.search(rf"\b{key}\b", code)}


def _banner(controller, sample_period: float) -> str:
    described = repr(controller).replace("*/", "* /")
    return (
        f"/* Generated by fricdamp {__version__} (fricdamp.export.controller_c); do not edit.\n"
        f" * From: {described}\n"
        f" * Sample period: {literal(sample_period)} s (call the step once per sample).\n"
        f" * Compile with: cc {' '.join(COMPILE_FLAGS)} -c <file>.c  (-ffp-contract=off keeps\n"
        " * the arithmetic the simulation's: no fused multiply-adds). Link with -lm. */"
    )


def _header(
    controller, name, period, period_note, state_note, fields, init_note, step_note, step_prototype
) -> str:
    """NAME.h: the banner, the sample period, the state struct, init's and step's prototypes."""
    state_type = f"{name}_state"
    guard = f"{name.upper()}_H"
    members = "\n".join(f"    double {member};" for member in fields)
    return f"""{_banner(controller, period)}
#ifndef {guard}
#define {guard}

/* {period_note} */
#define {name.upper()}_SAMPLE_PERIOD {literal(period)}

/* {state_note} */
typedef struct {{
{members}
}} {state_type};

/* {init_note} */
void {name}_init({state_type} *state);

/* {step_note} */
{step_prototype}

#endif
"""


# --- the laws of Coelho et al. 2014 ----------------------------------------------------------
def _law_source(law: Law, contact, sample_period: float | None, name: str) -> CSource:
    if not isinstance(law, (Passive, SemiActiveLaw)):
        what = type(law).__name__
        raise ParameterError(
            f"only the built-in laws (passive, case-a .. case-d) and VpdaController export to C; "
            f"{what} does not (a schedule replays a record: play the record on the target; a "
            f"CompiledLaw or Python law is your own code: port it by hand)"
        )
    period = law.sample_period if sample_period is None else sample_period
    if period is None:
        raise ParameterError(
            f"{type(law).__name__} has sample_period=None (every simulation step): pass "
            f"sample_period= (s), the rate the target will run it at"
        )
    period = float(period)
    if not (math.isfinite(period) and period > 0.0):
        raise ParameterError(f"sample_period must be > 0 s, got {period!r}")
    if law.sample_period is not None and not math.isclose(period, law.sample_period, rel_tol=1e-12):
        raise ParameterError(
            f"sample_period={period!r} s, but the law samples every {law.sample_period!r} s; "
            f"pass a law with the target's sample_period instead"
        )
    values = law.parameters(contact, period)
    if law.kind == KIND_PASSIVE:
        constants = {"NORMAL_FORCE": values[0]}
        body = "    (void)state;\n    return NORMAL_FORCE;"
        return _law_files(law, name, period, constants, body, "", values)
    constants, command = _semi_active(law, values)
    body = _SEMI_ACTIVE_STEP.format(command=command)
    phi = "".join(text + "\n\n" for key, text in _PHI.items() if key in command)
    helpers = _SEMI_ACTIVE_HELPERS.replace("PHI", phi)
    return _law_files(law, name, period, constants, body, helpers, values)


def _semi_active(law: SemiActiveLaw, values: np.ndarray) -> tuple[dict[str, float], str]:
    """Constants and the command expression of one semi-active law (layout of
    fricdamp.sim.law_kernels: the common block, then the law's own parameters)."""
    minimum, maximum, rate, tau, period, band, initial = (float(v) for v in values[:7])
    specific = [float(v) for v in values[7:]]
    constants = {
        "MINIMUM_FORCE": minimum,
        "MAXIMUM_FORCE": maximum,
        # the largest change a sample, rate * period, as the simulation computes it
        "LARGEST_CHANGE": float(np.float64(rate) * np.float64(period)),
        # the lag's factor 1 - exp(-T / tau), by the call the simulation makes (0: no lag)
        "LAG_FACTOR": float(1.0 - np.exp(-np.float64(period) / np.float64(tau)))
        if tau > 0.0
        else 0.0,
        "PEAK_BAND": band,
        "INITIAL_PEAK": initial,
    }
    has_lag = "1" if tau > 0.0 else "0"
    kind = law.kind
    if kind == 1:  # case A
        constants["GAIN"] = specific[0]
        command = "GAIN * peak"
    elif kind == 2:  # case B
        constants["GAIN"] = specific[0]
        constants["OFF_FORCE"] = specific[1]
        command = "(deformation * deformation_rate > 0.0) ? GAIN * peak : OFF_FORCE"
    elif kind == 3:  # case C
        constants["GAIN"], constants["ETA"] = specific[0], specific[1]
        command = f"GAIN * peak * {_phi(specific[2])}(deformation_rate / ETA)"
    else:  # case D
        gain, eta, code, extra, horizon, predictor, omega = specific
        constants.update(GAIN=gain, ETA=eta, EXTRA_GAIN=extra)
        if predictor == 1.0:  # harmonic: K = u' - tau omega^2 u
            constants["HORIZON_OMEGA_SQUARED"] = horizon * omega * omega
            previous = ""
            predicted = "deformation_rate - HORIZON_OMEGA_SQUARED * deformation"
        else:  # linear: K = u'_k + (tau / T)(u'_k - u'_{k-1})
            constants["HORIZON_OVER_PERIOD"] = horizon / period
            previous = (
                "        const double previous = state->started > 1.0 ? state->previous_rate "
                ": deformation_rate;\n"
            )
            predicted = "deformation_rate + HORIZON_OVER_PERIOD * (deformation_rate - previous)"
        command = (
            "0.0;\n"
            "    {\n"
            f"{previous}"
            f"        const double predicted = {predicted};\n"
            "        state->previous_rate = deformation_rate;\n"
            "        state->started = 2.0;\n"
            f"        command = GAIN * peak * {_phi(code)}(EXTRA_GAIN * predicted / ETA);\n"
            "    }"
        )
    constants["HAS_LAG"] = float(has_lag)
    return constants, command


_PHI = {
    "abs_tanh_phi": "static double abs_tanh_phi(double x) { return fabs(tanh(x)); }",
    "saturation_phi": "static double saturation_phi(double x) { return fmin(fabs(x), 1.0); }",
}


def _phi(code: float) -> str:
    return "saturation_phi" if code == 1.0 else "abs_tanh_phi"


_SEMI_ACTIVE_HELPERS = """
/* Peak detector with a hysteresis band: the last confirmed peak or valley of u. */
static double update_peak(STATE *state, double u)
{
    if (state->started == 0.0) {
        state->started = 1.0;
        state->extremum = u;
        state->direction = 0.0;
        return state->peak;
    }
    if (state->direction > 0.0) {
        if (u >= state->extremum) {
            state->extremum = u;
        } else if (u < state->extremum - PEAK_BAND) {
            state->peak = state->extremum;
            state->direction = -1.0;
            state->extremum = u;
        }
    } else if (state->direction < 0.0) {
        if (u <= state->extremum) {
            state->extremum = u;
        } else if (u > state->extremum + PEAK_BAND) {
            state->peak = state->extremum;
            state->direction = 1.0;
            state->extremum = u;
        }
    } else {
        if (u > state->extremum + PEAK_BAND) {
            state->direction = 1.0;
            state->extremum = u;
        } else if (u < state->extremum - PEAK_BAND) {
            state->direction = -1.0;
            state->extremum = u;
        }
    }
    return state->peak;
}

PHI/* Clip to [min, max], then the actuator's first-order lag and rate limit. */
static double condition(STATE *state, double command)
{
    double target = fmin(fmax(command, MINIMUM_FORCE), MAXIMUM_FORCE);
    const double previous = state->output;
    if (HAS_LAG != 0.0) {
        target = previous + (target - previous) * LAG_FACTOR;
    }
    if (target > previous + LARGEST_CHANGE) {
        target = previous + LARGEST_CHANGE;
    } else if (target < previous - LARGEST_CHANGE) {
        target = previous - LARGEST_CHANGE;
    }
    target = fmin(fmax(target, MINIMUM_FORCE), MAXIMUM_FORCE);
    state->output = target;
    return target;
}
"""

_SEMI_ACTIVE_STEP = """    const double peak = fabs(update_peak(state, deformation));
    double command = {command};
    return condition(state, command);"""


def _law_files(law, name, period, constants, body, initial, values) -> CSource:
    fields = STATE_FIELDS if isinstance(law, SemiActiveLaw) else ("unused",)
    state_type = f"{name}_state"
    header = _header(
        law,
        name,
        period,
        "The rate this code was generated for, s.",
        "The law's memory (peak detector, actuator output, previous rate); the caller owns it.",
        fields,
        "Sets the state to the law's start-up values.",
        "One sample: the damper deformation u (m) and its rate du/dt (m/s) measured now; "
        "returns\n * the normal force to command (N), held until the next sample.",
        f"double {name}_step({state_type} *state, double deformation, double deformation_rate);",
    )
    unused = [n for n in ("deformation", "deformation_rate") if not re.search(rf"\b{n}\b", body)]
    body = "".join(f"    (void){n}; /* not read by this law */\n" for n in unused) + body
    initial_values = law.initial_state() if isinstance(law, SemiActiveLaw) else np.zeros(1)
    init_lines = "\n".join(
        f"    state->{member} = {_initial_literal(member, value, constants)};"
        for member, value in zip(fields, initial_values, strict=True)
    )
    helpers = initial.replace("STATE", state_type)
    constants = _used(constants, helpers, body, init_lines)
    source = f"""{_banner(law, period)}
#include <math.h>

#include "{name}.h"

{_constants_block(constants)}
{helpers}
void {name}_init({state_type} *state)
{{
{init_lines}
}}

double {name}_step({state_type} *state, double deformation, double deformation_rate)
{{
{body}
}}
"""
    independent = True  # a passive law
    if isinstance(law, SemiActiveLaw):  # the rate limit and lag (fricdamp.sim.law_kernels)
        rate, tau = float(values[2]), float(values[3])
        independent = tau == 0.0 and math.isinf(rate) and "HORIZON_OVER_PERIOD" not in constants
    return CSource(
        name=name,
        kind="law",
        header=header,
        source=source,
        sample_period=period,
        inputs=("deformation", "deformation_rate"),
        output="normal_force",
        state_fields=tuple(fields),
        constants=dict(constants),
        controller=law,
        parameters=tuple(float(v) for v in values),
        rate_independent=independent,
    )


def _initial_literal(member: str, value: float, constants: dict[str, float]) -> str:
    if member == "peak" and value == constants.get("INITIAL_PEAK"):
        return "INITIAL_PEAK"
    if member == "output" and value == constants.get("MINIMUM_FORCE"):
        return "MINIMUM_FORCE"
    return literal(value)


# --- the VPDA controller of Laffranchi et al. 2010 -------------------------------------------
VPDA_STATE_FIELDS = (
    "started",
    "last_angle",
    "velocity",
    "estimate",
    "outer_integral",
    "outer_last_error",
    "outer_derivative",
    "inner_integral",
    "inner_last_error",
    "inner_derivative",
    "correction",
    "force_demand",
    "saturated",
)


def _vpda_source(controller: VpdaController, name: str) -> CSource:
    device = controller.device
    period = controller.sample_period
    differentiator, estimator, outer, inner = controller._blocks()
    piezo = device.piezo
    encoder = device.encoder
    low, high = piezo.voltage_range
    velocity_pole = 0.0 if math.isinf(differentiator.cutoff_hz) else _pole(differentiator)
    constants = {
        "SAMPLE_PERIOD": period,
        "TARGET": controller.target,
        "RESOLUTION": encoder.resolution,
        "STIFFNESS": device.stiffness,
        "CRITICAL_DAMPING": device.critical_damping,
        "DEVICE_DAMPING": device.damping,
        "FRICTION_COEFFICIENT": device.friction_coefficient,
        "FRICTION_COMPENSATION": controller.friction_compensation,
        "FORCE_LIMIT": controller.force_limit,
        "VELOCITY_POLE": velocity_pole,
        "VELOCITY_THRESHOLD": controller.velocity_threshold,
        "ESTIMATOR_POLE": _pole(estimator),
        "OUTER_KP": outer.proportional,
        "OUTER_KI": outer.integral,
        "OUTER_KD": outer.derivative,
        "OUTER_POLE": _pole(outer, derivative=True),
        "OUTER_LOW": outer.output_limits[0],
        "OUTER_HIGH": outer.output_limits[1],
        "INNER_KP": inner.proportional,
        "INNER_KI": inner.integral,
        "INNER_KD": inner.derivative,
        "INNER_POLE": _pole(inner, derivative=True),
        "VOLTAGE_LOW": low,
        "VOLTAGE_HIGH": high,
        "CONTACT_STIFFNESS": piezo.contact_stiffness,
        "GAP": piezo.gap,
        "STROKE_PER_VOLT": piezo.stroke_per_volt,
    }
    ratio = controller.mode == "damping-ratio"
    state_type = f"{name}_state"
    header = _header(
        controller,
        name,
        period,
        "The controller's rate, s (the device's sample rate).",
        "The controller's memory (differentiator, estimator, both PIDs, last signals).",
        VPDA_STATE_FIELDS,
        "Sets the state to the controller's start-up values.",
        "One sample from the encoder (counts), the torque sensor (N m) and the load cell "
        "(N);\n * returns the amplifier command (V), held until the next sample. "
        "state->velocity,\n * estimate, correction, force_demand (N) and saturated (0/1) are "
        "this sample's signals.",
        f"double {name}_step({state_type} *state, long long encoder_counts, double torque,\n"
        "                   double load_cell);",
    )
    mode_estimate = "raw = raw / CRITICAL_DAMPING;" if ratio else "/* mode: damping */"
    scale = "CRITICAL_DAMPING" if ratio else "1.0"
    inner_step = (
        """        const double error = demand - load_cell;
        command = pid_step(&state->inner_integral, &state->inner_last_error,
                           &state->inner_derivative, error, feedforward, INNER_KP, INNER_KI,
                           INNER_KD, INNER_POLE, VOLTAGE_LOW, VOLTAGE_HIGH);"""
        if controller.force_loop
        else """        (void)load_cell; /* open loop: the load cell is not read */
        command = feedforward;
        state->inner_integral = 0.0;
        state->inner_last_error = NAN;
        state->inner_derivative = 0.0;"""
    )
    source = f"""{_banner(controller, period)}
#include <math.h>

#include "{name}.h"

CONSTANTS
static const long long COUNTS_PER_REVOLUTION = {encoder.counts_per_revolution}LL;
static const long long ZERO_COUNT = {encoder.zero_count}LL;

/* Parallel PID with a filtered derivative and clamping anti-windup
 * (fricdamp.laws.blocks.PID.step); updates its three state entries, returns the output. */
static double pid_step(double *integral, double *last_error, double *derivative,
                       double error, double feedforward, double kp, double ki, double kd,
                       double pole, double low, double high)
{{
    const double previous_error = isnan(*last_error) ? error : *last_error;
    const double filtered = pole * *derivative
                            + (1.0 - pole) * (error - previous_error) / SAMPLE_PERIOD;
    double candidate = *integral + ki * error * SAMPLE_PERIOD;
    const double rest = feedforward + kp * error + kd * filtered;
    const double unclipped = rest + candidate;
    if (unclipped > high && error > 0.0) {{
        candidate = fmin(candidate, fmax(*integral, high - rest));
    }} else if (unclipped < low && error < 0.0) {{
        candidate = fmax(candidate, fmin(*integral, low - rest));
    }}
    *integral = candidate;
    *last_error = error;
    *derivative = filtered;
    return fmin(fmax(rest + candidate, low), high);
}}

void {name}_init({state_type} *state)
{{
    state->started = 0.0;
    state->last_angle = 0.0;
    state->velocity = 0.0;
    state->estimate = TARGET;
    state->outer_integral = 0.0;
    state->outer_last_error = NAN;
    state->outer_derivative = 0.0;
    state->inner_integral = 0.0;
    state->inner_last_error = NAN;
    state->inner_derivative = 0.0;
    state->correction = 0.0;
    state->force_demand = 0.0;
    state->saturated = 0.0;
}}

double {name}_step({state_type} *state, long long encoder_counts, double torque,
                   double load_cell)
{{
    const long long half = COUNTS_PER_REVOLUTION / 2;
    long long relative = (encoder_counts - ZERO_COUNT + half) % COUNTS_PER_REVOLUTION;
    if (relative < 0) {{
        relative += COUNTS_PER_REVOLUTION;
    }}
    const double angle = (double)(relative - half) * RESOLUTION;
    if (state->started == 0.0) {{
        state->started = 1.0;
        state->last_angle = angle;
        state->velocity = 0.0;
    }}
    const double raw_rate = (angle - state->last_angle) / SAMPLE_PERIOD;
    const double velocity = VELOCITY_POLE * state->velocity + (1.0 - VELOCITY_POLE) * raw_rate;
    state->last_angle = angle;
    state->velocity = velocity;

    double raw = TARGET;
    if (fabs(velocity) > VELOCITY_THRESHOLD) {{
        const double damping_torque = torque - STIFFNESS * angle;
        raw = damping_torque / velocity;
        {mode_estimate}
    }}
    const double estimate = ESTIMATOR_POLE * state->estimate + (1.0 - ESTIMATOR_POLE) * raw;
    state->estimate = estimate;

    double correction = state->correction;
    if (!(state->saturated > 0.5)) {{ /* anti-windup through the force limit */
        correction = pid_step(&state->outer_integral, &state->outer_last_error,
                              &state->outer_derivative, TARGET - estimate, 0.0, OUTER_KP,
                              OUTER_KI, OUTER_KD, OUTER_POLE, OUTER_LOW, OUTER_HIGH);
    }}
    const double extra_damping = (TARGET + correction) * {scale} - DEVICE_DAMPING;
    const double damping_demand = fmax(extra_damping, 0.0) * fabs(velocity) - FRICTION_COMPENSATION;
    double demand = fmax(damping_demand, 0.0) / FRICTION_COEFFICIENT;
    const double saturated = demand > FORCE_LIMIT ? 1.0 : 0.0;
    demand = fmin(demand, FORCE_LIMIT);

    double command = 0.0;
    if (demand <= 0.0) {{ /* released: 0 V, the force loop reset */
        state->inner_integral = 0.0;
        state->inner_last_error = NAN;
        state->inner_derivative = 0.0;
    }} else {{
        const double volts = (fmax(demand, 0.0) / CONTACT_STIFFNESS + GAP) / STROKE_PER_VOLT;
        const double feedforward = fmin(fmax(volts, VOLTAGE_LOW), VOLTAGE_HIGH);
{inner_step}
    }}
    state->correction = correction;
    state->force_demand = demand;
    state->saturated = saturated;
    return command;
}}
"""
    constants = _used(constants, source)
    source = source.replace("CONSTANTS", _constants_block(constants), 1)
    return CSource(
        name=name,
        kind="vpda",
        header=header,
        source=source,
        sample_period=period,
        inputs=("encoder", "torque", "load_cell"),
        output="command",
        state_fields=VPDA_STATE_FIELDS,
        constants=dict(constants),
        controller=controller,
    )


def _pole(block, derivative: bool = False) -> float:
    """The block's discrete pole exp(-2 pi f T), by the simulation's own call."""
    from ..laws.blocks import _pole as pole

    cutoff = block.derivative_cutoff_hz if derivative else block.cutoff_hz
    return pole(cutoff, block.sample_period)
