"""The VPDA study of Laffranchi, Tsagarakis & Caldwell (2010), re-created on the simulated rig.

Every experiment runs the controller through :func:`fricdamp.rig.run_loop` on a
:class:`~fricdamp.rig.SimulatedRig` (12-bit encoder, noisy torque sensor and load cell,
1 kHz), and every number is computed from the logged measurements as on the real rig:

1. identification (the paper's Figs. 4-6): a free response from 0.35 rad without control,
   C from its decay (logarithmic decrement as in the paper, and the viscous + Coulomb fit
   that the bearing friction does not bias); friction torque at several normal forces set
   by the screw, mu_d from a least-squares line (whose intercept is the bearing friction);
2. damping regulation with the spring removed (Fig. 9): the link is pushed back and forth
   by a hand-like torque (raised-cosine pushes of random length, sign and speed, seeded),
   torque against velocity fitted by a line;
3. free responses from 0.35 rad at desired damping ratios 0.2-0.7 (Fig. 10), against the
   reference model of Eq. 4, with the inner force loop and without it (open-loop voltage
   from the static force model; the future-work variant);
4. the inner force loop's step response and bandwidth.

Choices the paper leaves open (all parameters of :func:`run`, recorded in summary.json): the
actuator is the estimated one of spec 5.2 with Bouc-Wen hysteresis; bearing friction 0.03
N m; the mechanical stops are left out of the free responses, because the paper's 0.35 rad
start lies beyond its own +-18 degree stops (20.05 degrees).
"""

from __future__ import annotations

import math
from dataclasses import asdict, replace
from pathlib import Path

import numpy as np
import scipy.signal

from .. import __version__
from ..devices import BoucWen
from ..identify import coulomb_viscous_decay, free_decay, friction_line
from ..laws.laffranchi import ConstantCommand, ForceTracking, VpdaController
from ..presets import Vpda, vpda2010
from ..rig import SimulatedRig, run_loop
from ..runs import write_json, write_npz, write_table

INITIAL_ANGLE = 0.35  # rad, the paper's release angle


def hand_pushes(duration: float, damping: float, seed: int, *, torque_cap: float = 3.0):
    """A hand pushing the link back and forth: raised-cosine torque pushes, N m.

    Each push lasts 0.3-0.7 s with a random sign, separated by 0.05-0.3 s; its peak is the
    torque that would drive the commanded ``damping`` (N m s/rad) at 0.4-1.5 rad/s, capped
    at ``torque_cap`` (a hand's strength on a short link). Returns ``torque(t)``.
    """
    generator = np.random.default_rng(seed)
    starts, lengths, peaks = [], [], []
    t = 0.2
    while t < duration:
        length = generator.uniform(0.3, 0.7)
        speed = generator.uniform(0.4, 1.5)
        sign = generator.choice((-1.0, 1.0))
        starts.append(t)
        lengths.append(length)
        peaks.append(sign * min(damping * speed, torque_cap))
        t += length + generator.uniform(0.05, 0.3)
    starts, lengths, peaks = (np.array(v) for v in (starts, lengths, peaks))

    def torque(time):
        time = np.atleast_1d(np.asarray(time, dtype=float))
        phase = (time[:, None] - starts[None, :]) / lengths[None, :]
        inside = (phase >= 0.0) & (phase <= 1.0)
        shape = np.where(inside, 0.5 * (1.0 - np.cos(2.0 * math.pi * phase)), 0.0)
        return shape @ peaks

    return torque


def _offline_velocity(time: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Zero-lag velocity from encoder angles (Savitzky-Golay derivative, 31 ms window)."""
    step = float(np.median(np.diff(time)))
    window = min(31, angle.size - (1 - angle.size % 2))
    return scipy.signal.savgol_filter(angle, window, 3, deriv=1, delta=step)


def _encoder_angle(device: Vpda, log) -> np.ndarray:
    return np.array([device.encoder.angle(c) for c in log["encoder"]])


def _crossing(time: np.ndarray, values: np.ndarray, level: float) -> float:
    """First time ``values`` reach ``level`` (NaN if never)."""
    reached = np.flatnonzero(values >= level)
    return float(time[reached[0]]) if reached.size else math.nan


# --- 1. identification -------------------------------------------------------------------
def _identify(device: Vpda, seed: int, normal_forces, free_duration: float) -> dict:
    rig = SimulatedRig(replace(device, stop_angle=None), initial_angle=INITIAL_ANGLE, seed=seed)
    log = run_loop(rig, ConstantCommand(0.0), free_duration)
    angle = _encoder_angle(device, log)
    decay = free_decay(log["time"], angle, mass=device.inertia)
    decrement_damping = (
        2.0 * decay.decrement_damping_ratio * device.inertia * decay.natural_frequency
    )
    model = coulomb_viscous_decay(
        log["time"], 0.0, INITIAL_ANGLE, device.natural_frequency, device.damping_ratio, 0.0
    )

    free = device.without_spring()
    loops, slip_torques, measured_normal = {}, [], []
    for index, normal in enumerate(normal_forces):
        preload = replace(free.piezo, gap=-normal / free.piezo.contact_stiffness)
        rig_device = replace(free, piezo=preload)
        breakaway = device.friction_coefficient * normal + device.bearing_friction_torque
        amplitude = 1.3 * breakaway

        def torque(t, amplitude=amplitude):
            return amplitude * np.sin(2.0 * math.pi * 0.5 * np.asarray(t))

        rig = SimulatedRig(rig_device, external_torque=torque, seed=seed + 1 + index)
        run = run_loop(rig, ConstantCommand(0.0), 4.0)
        theta = _encoder_angle(device, run)
        velocity = _offline_velocity(run["time"], theta)
        slipping = np.abs(velocity) > 0.05
        # friction = joint torque minus its viscous part (C from the free decay)
        friction = np.abs(run["torque"][slipping] - decay.damping * velocity[slipping])
        slip_torques.append(float(np.median(friction)))
        measured_normal.append(float(np.mean(run["load_cell"])))
        loops[normal] = (theta, run["torque"])
    line = friction_line(measured_normal, slip_torques, intercept=True)
    return {
        "decay": decay,
        "decrement_damping": decrement_damping,
        "time": log["time"],
        "angle": angle,
        "model": model,
        "line": line,
        "loops": loops,
    }


# --- 2. damping regulation -----------------------------------------------------------------
def _damping_regulation(device: Vpda, targets, seed: int, duration: float) -> tuple[list, dict]:
    free = device.without_spring()
    rows, traces = [], {}
    for index, target in enumerate(targets):
        torque = hand_pushes(duration, target, seed + 100 + index)
        rig = SimulatedRig(free, external_torque=torque, seed=seed + 200 + index)
        controller = VpdaController(free, target=target, mode="damping")
        log = run_loop(rig, controller, duration)
        theta = _encoder_angle(device, log)
        velocity = _offline_velocity(log["time"], theta)
        moving = np.abs(velocity) > 0.1
        design = np.column_stack([velocity[moving], np.ones(int(moving.sum()))])
        (slope, offset), *_ = np.linalg.lstsq(design, log["torque"][moving], rcond=None)
        saturated = float(np.mean(log["force_saturated"][moving] > 0.5))
        demand_peak = float(
            np.max(
                (target - device.damping) * np.abs(log["velocity"]) / device.friction_coefficient
            )
        )
        rows.append(
            {
                "c_desired": float(target),
                "c_fitted": float(slope),
                "relative_error": float(slope / target - 1.0),
                "force_saturated_fraction": saturated,
                "unclipped_force_peak_over_limit": demand_peak / controller.force_limit,
                "within_10_percent": bool(abs(slope / target - 1.0) <= 0.10),
            }
        )
        traces[float(target)] = (velocity[moving], log["torque"][moving], slope, offset)
    return rows, traces


# --- 3. free responses -----------------------------------------------------------------------
def _free_responses(device: Vpda, targets, seed: int, duration: float) -> tuple[list, dict]:
    free_device = replace(device, stop_angle=None)
    rows, traces = [], {}
    for index, zeta in enumerate(targets):
        reference = coulomb_viscous_decay(
            np.arange(int(round(duration * device.sample_rate))) / device.sample_rate,
            0.0,
            INITIAL_ANGLE,
            device.natural_frequency,
            zeta,
            0.0,
        )
        row = {"zeta_desired": float(zeta)}
        for variant, loop in (("force_loop", True), ("sensorless", False)):
            rig = SimulatedRig(free_device, initial_angle=INITIAL_ANGLE, seed=seed + 300 + index)
            controller = VpdaController(free_device, target=zeta, force_loop=loop)
            log = run_loop(rig, controller, duration)
            angle = _encoder_angle(device, log)
            fit = free_decay(
                log["time"],
                angle,
                mass=device.inertia,
                natural_frequency=device.natural_frequency,
                coulomb=False,
            )
            rms = float(np.sqrt(np.mean((angle - reference) ** 2)))
            key = "" if loop else "sensorless_"
            row[f"{key}zeta_achieved"] = float(fit.damping_ratio)
            row[f"{key}relative_error"] = float(fit.damping_ratio / zeta - 1.0)
            row[f"{key}rms_error_rad"] = rms
            row[f"{key}force_saturated_fraction"] = float(np.mean(log["force_saturated"]))
            traces[(float(zeta), variant)] = (log["time"], angle, reference)
        row["within_10_percent"] = bool(abs(row["relative_error"]) <= 0.10)
        rows.append(row)
    return rows, traces


# --- 4. inner force loop ---------------------------------------------------------------------
def _force_loop(device: Vpda, seed: int, frequencies) -> dict:
    free = device.without_spring()
    results = {}
    step_time, level = 0.02, 100.0

    def step_reference(t):
        return level if t >= step_time else 0.0

    for variant, loop in (("force_loop", True), ("sensorless", False)):
        controller = VpdaController(free, target=1.0, mode="damping", force_loop=loop)
        rig = SimulatedRig(free, seed=seed + 400)
        log = run_loop(rig, ForceTracking(controller, step_reference), 0.3)
        time, force = log["time"], rig.truth()["piezo_force"]
        after = time >= step_time

        rise = _crossing(time[after], force[after], 0.9 * level) - _crossing(
            time[after], force[after], 0.1 * level
        )
        outside = np.flatnonzero(np.abs(force - level) > 0.02 * level)
        settling = float(time[outside[-1]] - step_time) if outside.size else 0.0
        if outside.size and outside[-1] == time.size - 1:
            settling = math.nan  # never settled within 2 %
        tail = time >= time[-1] - 0.1
        gains, phases = [], []
        for frequency in frequencies:
            span = max(0.5, 4.0 / frequency)
            rig = SimulatedRig(free, seed=seed + 401)

            def reference(t, f=frequency):
                return 100.0 + 20.0 * math.sin(2.0 * math.pi * f * t)

            run = run_loop(rig, ForceTracking(controller, reference), span + 0.2)
            t, f = run["time"], rig.truth()["piezo_force"]
            window = t >= 0.2
            periods = math.floor((t[window][-1] - 0.2) * frequency)
            window &= t < 0.2 + periods / frequency
            rotor = np.exp(-2j * math.pi * frequency * t[window])
            response = (f[window] - 100.0) @ rotor
            demand = 20.0 * np.sin(2.0 * math.pi * frequency * t[window]) @ rotor
            gains.append(abs(response / demand))
            phases.append(math.degrees(np.angle(response / demand)))
        gains = np.array(gains)
        below = np.flatnonzero(gains < 10 ** (-3 / 20))
        bandwidth = float(frequencies[below[0]]) if below.size else math.inf
        if below.size and below[0] > 0:
            i = below[0]
            g0, g1 = 20 * np.log10(gains[i - 1]), 20 * np.log10(gains[i])
            f0, f1 = np.log10(frequencies[i - 1]), np.log10(frequencies[i])
            bandwidth = float(10 ** (f0 + (-3 - g0) * (f1 - f0) / (g1 - g0)))
        results[variant] = {
            "step_N": level,
            "rise_time_10_90_s": rise,
            "overshoot_percent": float(max(100.0 * (force.max() - level) / level, 0.0)),
            "settling_time_2_percent_s": settling,
            "steady_state_rms_error_percent": float(
                100.0 * np.sqrt(np.mean((force[tail] - level) ** 2)) / level
            ),
            "bandwidth_hz": bandwidth,
            "frequencies_hz": [float(v) for v in frequencies],
            "gain": [float(v) for v in gains],
            "phase_deg": [float(v) for v in phases],
            "step_time_s": time.tolist(),
            "step_force_N": force.tolist(),
        }
    return results


def run(
    out_dir,
    *,
    seed: int = 0,
    bearing_friction_torque: float = 0.03,
    piezo_hysteresis: bool = True,
    damping_targets=(0.4, 0.8, 1.5, 2.0, 4.0, 6.0, 8.0, 10.0),
    damping_ratio_targets=(0.2, 0.3, 0.4, 0.5, 0.6, 0.7),
    push_duration: float = 6.0,
    free_duration: float = 2.0,
    friction_normal_forces=(30.0, 60.0, 90.0, 120.0),
    force_loop_frequencies=(2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 300.0),
    progress: bool = False,
) -> dict:
    """Run the four experiments, write figures, CSVs and summary.json; return the summary.

    ``progress`` shows a progress bar over the experiments on stderr.
    """
    from tqdm import tqdm

    bar = tqdm(total=4, desc="laffranchi2010", unit="experiment", disable=not progress)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    device = vpda2010(bearing_friction_torque=bearing_friction_torque)
    if piezo_hysteresis:
        device = replace(device, piezo=replace(device.piezo, hysteresis=BoucWen()))

    identification = _identify(device, seed, friction_normal_forces, 3.0)
    bar.update()
    regulation, regulation_traces = _damping_regulation(
        device, damping_targets, seed, push_duration
    )
    bar.update()
    responses, response_traces = _free_responses(device, damping_ratio_targets, seed, free_duration)
    bar.update()
    force_loop = _force_loop(device, seed, np.array(force_loop_frequencies))
    bar.update()
    bar.close()

    decay, line = identification["decay"], identification["line"]
    summary = {
        "study": "laffranchi2010",
        "fricdamp_version": __version__,
        "seed": seed,
        "note": "simulated rig (spec 5.2 actuator estimates); no measured data",
        "device": _jsonable(asdict(device)),
        "identification": {
            "damping_true": device.damping,
            "damping_fit_viscous_coulomb": decay.damping,
            "damping_logarithmic_decrement": identification["decrement_damping"],
            "bearing_friction_fit_N_m": decay.coulomb_force,
            "natural_frequency_fit_rad_s": decay.natural_frequency,
            "friction_coefficient_true_m": device.friction_coefficient,
            "friction_coefficient_fit_m": line.coefficient,
            "friction_coefficient_standard_error_m": line.coefficient_error,
            "friction_line_intercept_N_m": line.intercept,
            "friction_line_r_squared": line.r_squared,
        },
        "damping_regulation": regulation,
        "free_response": responses,
        "sensorless": {
            "description": "no inner force loop: open-loop voltage from the static force model, "
            "the outer damping-ratio loop absorbing the hysteresis",
            "zeta_desired": [r["zeta_desired"] for r in responses],
            "zeta_achieved_force_loop": [r["zeta_achieved"] for r in responses],
            "zeta_achieved_sensorless": [r["sensorless_zeta_achieved"] for r in responses],
            "rms_error_rad_force_loop": [r["rms_error_rad"] for r in responses],
            "rms_error_rad_sensorless": [r["sensorless_rms_error_rad"] for r in responses],
        },
        "inner_force_loop": {
            variant: {k: v for k, v in values.items() if not k.startswith("step_")}
            for variant, values in force_loop.items()
        },
        "targets": {
            "free_response_within_10_percent": all(r["within_10_percent"] for r in responses),
            "damping_regulation_within_10_percent_where_not_saturated": all(
                r["within_10_percent"] for r in regulation if r["force_saturated_fraction"] < 0.01
            ),
            "published_force_loop_bandwidth_hz": 11.0,
        },
    }
    write_json(out / "summary.json", summary)
    series = {}
    for (zeta, variant), (time, angle, reference) in response_traces.items():
        key = f"zeta{zeta:g}_{variant}"
        series |= {f"{key}_time": time, f"{key}_angle": angle, f"{key}_reference": reference}
    write_npz(out / "free_response_timeseries.npz", **series)
    write_table(
        out / "damping_regulation.csv", list(regulation[0]), [r.values() for r in regulation]
    )
    write_table(out / "free_response.csv", list(responses[0]), [r.values() for r in responses])
    _figures(out, device, identification, regulation_traces, response_traces, force_loop)
    return summary


def _jsonable(value):
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _figures(out, device, identification, regulation, responses, force_loop) -> None:
    from ..plotting import _pyplot
    from ..runs import save_figure

    plt = _pyplot()
    note = "simulated VPDA (estimated actuator)"
    figure, axes = plt.subplots(1, 2, figsize=(11, 4.2), layout="constrained")
    for normal in (90.0, 60.0):
        if normal in identification["loops"]:
            theta, torque = identification["loops"][normal]
            axes[0].plot(np.degrees(theta), torque, lw=0.8, label=f"N = {normal:g} N")
    axes[0].set_xlabel("angle (deg)")
    axes[0].set_ylabel("measured torque (N m)")
    axes[0].set_title(f"Fig. 4 re-created: friction profiles ({note})", fontsize=9)
    axes[0].legend()
    identification["line"].plot(ax=axes[1])
    axes[1].set_title("Fig. 5 re-created: friction torque against normal force", fontsize=9)
    save_figure(figure, out, "fig4_5_friction")

    figure, axis = plt.subplots(figsize=(7, 4), layout="constrained")
    axis.plot(identification["time"], identification["angle"], color="0.3", label="measured")
    axis.plot(
        identification["time"], identification["model"], "--", color="C3", label="model, Eq. 3"
    )
    axis.set_xlabel("time (s)")
    axis.set_ylabel("angle (rad)")
    axis.set_title(f"Fig. 6 re-created: free response without control ({note})", fontsize=9)
    axis.legend()
    axis.grid(True, alpha=0.3)
    save_figure(figure, out, "fig6_free_response_identification")

    shown = [c for c in (0.8, 4.0) if c in regulation]
    figure, axes = plt.subplots(1, max(len(shown), 1), figsize=(10, 4), layout="constrained")
    for axis, target in zip(np.atleast_1d(axes), shown, strict=False):
        velocity, torque, slope, offset = regulation[target]
        axis.plot(velocity, torque, ".", markersize=1.5, color="0.4")
        grid = np.linspace(velocity.min(), velocity.max(), 10)
        axis.plot(grid, slope * grid + offset, color="C3", label=f"fit {slope:.3f} N m s/rad")
        axis.plot(grid, target * grid, "--", color="C0", label=f"desired {target:g}")
        axis.set_xlabel("velocity (rad/s)")
        axis.set_ylabel("measured torque (N m)")
        axis.legend()
        axis.set_title(f"Fig. 9 re-created: C_des = {target:g} N m s/rad", fontsize=9)
    save_figure(figure, out, "fig9_damping_regulation")

    figure, axes = plt.subplots(1, 2, figsize=(12, 4.5), layout="constrained", sharey=True)
    for axis, variant in zip(axes, ("force_loop", "sensorless"), strict=True):
        for index, (key, (time, angle, reference)) in enumerate(
            (k, v) for k, v in responses.items() if k[1] == variant
        ):
            colour = f"C{index}"
            axis.plot(time, angle, color=colour, label=f"zeta_des = {key[0]:g}")
            axis.plot(time, reference, "--", color=colour, lw=0.8)
        axis.set_xlabel("time (s)")
        axis.set_title(
            f"Fig. 10 re-created ({variant.replace('_', ' ')}): measured (solid), reference "
            "Eq. 4 (dashed)",
            fontsize=9,
        )
        axis.grid(True, alpha=0.3)
    axes[0].set_ylabel("angle (rad)")
    axes[0].legend(fontsize=8)
    save_figure(figure, out, "fig10_free_response_damping_ratio")

    figure, axes = plt.subplots(1, 2, figsize=(11, 4), layout="constrained")
    for variant, values in force_loop.items():
        axes[0].plot(values["step_time_s"], values["step_force_N"], label=variant)
        axes[1].semilogx(
            values["frequencies_hz"],
            20 * np.log10(values["gain"]),
            "o-",
            label=f"{variant}: -3 dB at {values['bandwidth_hz']:.3g} Hz",
        )
    axes[0].set_xlabel("time (s)")
    axes[0].set_ylabel("piezo force (N)")
    axes[0].set_title("Inner force loop: 100 N step", fontsize=9)
    axes[1].axhline(-3, color="0.5", lw=0.8)
    axes[1].set_xlabel("frequency (Hz)")
    axes[1].set_ylabel("|F / F_ref| (dB)")
    axes[1].set_title("100 +- 20 N sine tracking", fontsize=9)
    for axis in axes:
        axis.legend(fontsize=8)
        axis.grid(True, which="both", alpha=0.3)
    save_figure(figure, out, "force_loop")
