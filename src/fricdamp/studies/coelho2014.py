"""Coelho et al. (2014), "Control strategies for friction dampers": Figs. 2, 6 and 8 and metrics.

The rig's numbers are not recoverable from the paper (its inline numbers were lost in
extraction), so this study uses the placeholder rig of spec/equations.md section 3.2 and
normalised axes: m = 1 kg, k = 2.5e4 N/m (f_n = 25.2 Hz), zeta = 1 %, kt = 2 k, mu = 0.2,
F0 = 1 N. Every figure says so. Gains of cases C and D are not in the paper either; they are
parameters here (defaults below) and recorded in summary.json.

Outputs in out_dir: fig2_hysteresis.png, fig6_receptance.png, fig8_constant_normal_force.png,
receptance_cases.csv, receptance_constant_normal_force.csv (the sweeps),
response_curves_constant_normal_force.csv (Fig. 8's curves by continuation, every point's
exact orbit), hysteresis_loops.csv, metrics.csv and summary.json (metrics per law, each
curve's peak, the paper's qualitative claims checked, and the frequency bands where a law's
up and down sweeps follow different responses).
"""

from __future__ import annotations

import functools
import math
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
from scipy.optimize import minimize_scalar

from .. import __version__
from ..analysis import (
    cycle_metrics,
    frequency_sweep,
    hysteresis_loop,
    linear_peak,
    linear_response,
    peak_reduction,
    response_curve,
    steady_state,
)
from ..analysis.steady_state import WINDOW_PERIODS
from ..errors import SimulationError
from ..laws import BoundaryLayer, Passive, PeakOptimal, PredictiveBoundaryLayer, SmartSpring
from ..models import Harmonic, Jenkins, Oscillator
from ..runs import write_json, write_table

PLACEHOLDER = "placeholder rig (spec 3.2), not the paper's numbers"
FIGURE8_READINGS = ("F0/N", "muN/F0")
SWEEP_DIRECTIONS = ("up", "both")
#: up and down responses differ where their receptances differ by more than this (relative)
DIFFERENT = 0.01
#: harmonics of the continuation that traces Fig. 8's curves (each point's exact orbit is
#: shot from it, so they set only the path, not the values drawn)
FIGURE8_HARMONICS = 5


@dataclass(frozen=True)
class Rig:
    """The placeholder rig of spec/equations.md section 3.2 (SI)."""

    mass: float = 1.0
    stiffness: float = 2.5e4
    damping_ratio: float = 0.01
    stiffness_ratio: float = 2.0  # kt / k
    friction_coefficient: float = 0.2
    force_amplitude: float = 1.0

    # built once per rig: the engine reuses packed matrices for the very same objects
    @functools.cached_property
    def plant(self) -> Oscillator:
        return Oscillator.from_damping_ratio(self.mass, self.stiffness, self.damping_ratio)

    @functools.cached_property
    def contact(self) -> Jenkins:
        return Jenkins(self.friction_coefficient, self.stiffness_ratio * self.stiffness)

    @property
    def natural_frequency(self) -> float:
        """rad/s"""
        return math.sqrt(self.stiffness / self.mass)


def laws(rig: Rig, gain_factor: float = 4.0, eta: float = 1e-3) -> dict:
    """The four cases and the passive references. Cases C and D use gain_factor times the
    case-A gain kt / (2 mu) and boundary layer eta (m/s): the paper gives neither."""
    gain = gain_factor * rig.contact.tangential_stiffness / (2 * rig.friction_coefficient)
    return {
        "passive N=0": Passive(0.0),
        "case A": PeakOptimal(),
        "case B": SmartSpring(),
        "case C": BoundaryLayer(gain=gain, eta=eta),
        "case D": PredictiveBoundaryLayer(gain=gain, eta=eta),
    }


def run(
    out_dir,
    *,
    n_frequencies: int = 120,
    steps_per_period: int = 800,
    jobs: int | None = None,
    progress: bool = True,
    rig: Rig | None = None,
    gain_factor: float = 4.0,
    eta: float = 1e-3,
    figure8_ratio: str = "F0/N",
    directions: str = "both",
) -> dict:
    """Re-create Figs. 2, 6, 8 and the metrics table; returns the summary dictionary.

    ``steps_per_period`` is also how often the laws sample and update (every step): the
    paper's controller rate is not recoverable (spec 7, item 4) and its laws are described
    in continuous time (case C "updates the normal force continuously"). At 800 samples a
    period the receptances are within a median 0.1-0.2 % of those at 1600 (the
    continuous-time limit, approached); at 100 the whole number of samples a law spends
    slipping each cycle puts a sawtooth of up to 10 % on cases C and D above resonance, and
    more of their points have no periodic orbit.

    ``figure8_ratio`` is how Fig. 8's ratios 0.1, 0.5 and 2.0 are read (the paper's text
    lost the definition): "F0/N" (excitation over normal force, N = F0 / ratio) or "muN/F0"
    (slip force over excitation, N = ratio F0 / mu).

    ``directions``: "both" (default) sweeps each law's Fig. 6 curve up and down, draws the
    down sweep where it differs and lists those frequency bands in summary.json
    (``coexisting_responses``); "up" sweeps up only (half the time). The metrics come from
    the up sweeps either way.
    """
    if figure8_ratio not in FIGURE8_READINGS:
        raise ValueError(f"figure8_ratio must be one of {FIGURE8_READINGS}, got {figure8_ratio!r}")
    if directions not in SWEEP_DIRECTIONS:
        raise ValueError(f"directions must be one of {SWEEP_DIRECTIONS}, got {directions!r}")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    rig = rig or Rig()
    plant, contact = rig.plant, rig.contact
    wn = rig.natural_frequency
    omegas = np.linspace(0.5, 2.0, n_frequencies) * wn
    f0 = rig.force_amplitude
    cases = laws(rig, gain_factor, eta)
    options = dict(
        force_amplitude=f0, jobs=jobs, progress=progress, steps_per_period=steps_per_period
    )

    # Fig. 6: receptance of each case (and the passive damper), and the stuck damper
    # (the passive N = 0 damper is the linear oscillator: one response, swept up only)
    sweeps = {
        name: frequency_sweep(
            plant,
            contact,
            law,
            omegas,
            direction="up" if name == "passive N=0" else directions,
            **options,
        )
        for name, law in cases.items()
    }
    stuck = frequency_sweep(plant, contact, Passive(1e6), omegas, **options)
    downs = {n: s.down for n, s in sweeps.items() if s.down is not None}
    write_table(
        out / "receptance_cases.csv",
        ["omega_rad_s", "omega_over_wn"]
        + [f"|H| {n} (m/N)" for n in sweeps]
        + [f"|H| {n} down (m/N)" for n in downs]
        + ["|H| stuck damper (m/N)"],
        zip(
            omegas,
            omegas / wn,
            *[np.abs(s.receptance) for s in sweeps.values()],
            *[np.abs(s.receptance) for s in downs.values()],
            np.abs(stuck.receptance),
            strict=True,
        ),
    )

    # Fig. 8: constant normal force at the ratios 0.1, 0.5, 2.0 (read as figure8_ratio says)
    ratios = (0.1, 0.5, 2.0)

    def normal_for(ratio):
        if figure8_ratio == "F0/N":
            return f0 / ratio
        return ratio * f0 / rig.friction_coefficient

    constant = {
        r: frequency_sweep(plant, contact, Passive(normal_for(r)), omegas, **options)
        for r in ratios
    }
    # the same curves traced by continuation (points gather at the peaks, every point's
    # exact orbit shot): the figure's lines, where the grid passes the sharp peaks low
    curves, curve_status = {}, {}
    for r in ratios:
        try:
            curves[r] = response_curve(
                plant,
                contact,
                normal_for(r),
                (float(omegas[0]), float(omegas[-1])),
                force_amplitude=f0,
                harmonics=FIGURE8_HARMONICS,
            )
            curve_status[str(r)] = curves[r].status
        except SimulationError as error:  # another rig's balance may not start: the sweep
            curve_status[str(r)] = f"not traced: {error}"
    write_table(
        out / "response_curves_constant_normal_force.csv",
        [
            "ratio",
            "omega_rad_s",
            "omega_over_wn",
            "|H| exact orbit (m/N)",
            "|H| harmonic balance (m/N)",
            "floquet_multiplier",
            "stable",
        ],
        [
            [r, w, w / wn, abs(h), abs(b), m, int(st)]
            for r, c in curves.items()
            for w, h, b, m, st in zip(
                c.omega,
                c.exact_response,
                c.balance.receptance,
                c.floquet_multiplier,
                c.stable,
                strict=True,
            )
        ],
    )
    write_table(
        out / "receptance_constant_normal_force.csv",
        ["omega_rad_s", "omega_over_wn"] + [f"|H| {figure8_ratio}={r} (m/N)" for r in ratios],
        zip(omegas, omegas / wn, *[np.abs(constant[r].receptance) for r in ratios], strict=True),
    )

    # the references' peaks exactly: both are linear (N = 0: the damper transmits nothing;
    # stuck: its spring kt), and the grid passes the free peak (0.02 omega_n wide) off its
    # top (at 120 frequencies 0.004 omega_n off, 0.7 dB low)
    band = (float(omegas[0]), float(omegas[-1]))
    references = {
        "passive N=0": (linear_peak(plant, band=band), sweeps["passive N=0"]),
        "stuck damper": (linear_peak(plant, contact, band=band), stuck),
    }
    free_peak = references["passive N=0"][0].magnitude
    stuck_peak = references["stuck damper"][0].magnitude

    # Fig. 2 and metrics: steady state at the natural frequency
    loops, metrics = {}, {}
    passive_at_wn = None
    for name, law in cases.items():
        ss = steady_state(plant, contact, law, Harmonic(f0, wn), steps_per_period=steps_per_period)
        level = cycle_metrics(ss)
        h_wn = abs(ss.receptance[0])
        if name == "passive N=0":
            passive_at_wn = h_wn
        metrics[name] = {
            # the passive damper's exact peak; a law's the largest swept (their peaks are
            # broad: see summary["peaks"])
            "peak_receptance_m_per_N": free_peak
            if name == "passive N=0"
            else float(np.nanmax(np.abs(sweeps[name].receptance))),
            "peak_reduction_vs_passive_dB": 0.0
            if name == "passive N=0"
            else peak_reduction(sweeps[name], free_peak),
            "peak_reduction_vs_stuck_dB": 20.0 * math.log10(stuck_peak / free_peak)
            if name == "passive N=0"
            else peak_reduction(sweeps[name], stuck_peak),
            "receptance_at_wn_m_per_N": h_wn,
            "reduction_at_wn_vs_passive": (passive_at_wn / h_wn) if passive_at_wn else 1.0,
            "friction_force_max_N": level.friction_force_max,
            "friction_force_rms_N": level.friction_force_rms,
            "friction_work_per_cycle_J": level.friction_work,
            "sliding_distance_per_cycle_m": level.sliding_distance,
            "normal_force_max_N": level.normal_force_max,
            "normal_force_rms_N": level.normal_force_rms,
            "actuator_travel_per_cycle_N": level.actuator_travel,
            "steady_state_converged": level.converged,
            "orbit_periods": level.orbit_periods,
        }
        if name != "passive N=0":
            loops[name] = hysteresis_loop(ss)
    write_table(
        out / "metrics.csv",
        ["law"] + list(next(iter(metrics.values()))),
        [[name] + list(values.values()) for name, values in metrics.items()],
    )
    rows = []
    for name, loop in loops.items():
        rows += [
            [name, u, f]
            for u, f in zip(loop.normalised_deformation, loop.normalised_force, strict=True)
        ]
    write_table(out / "hysteresis_loops.csv", ["law", "u/U", "f/(kt U)"], rows)

    # the paper's qualitative claims, checked in this reconstruction
    active = [n for n in cases if n != "passive N=0"]
    peaks = {n: metrics[n]["peak_receptance_m_per_N"] for n in active}
    friction = {n: metrics[n]["friction_force_max_N"] for n in active}
    claims = {
        "every law removes the resonance peak (lower peak than the passive N=0 damper)": all(
            metrics[n]["peak_reduction_vs_passive_dB"] > 0 for n in active
        ),
        "case C about 100 times lower than passive at resonance (>= 30 dB)": metrics["case C"][
            "reduction_at_wn_vs_passive"
        ]
        >= 10**1.5,
        "case D has the lowest peak": min(peaks, key=peaks.get) == "case D",
        "case D has the lowest friction force": min(friction, key=friction.get) == "case D",
        "cases B and C perform similarly (peaks within 3 dB)": abs(
            20 * math.log10(peaks["case B"] / peaks["case C"])
        )
        < 3.0,
    }
    summary = {
        "study": "coelho2014",
        "fricdamp_version": __version__,
        "note": PLACEHOLDER,
        "rig": asdict(rig),
        "case_c_d_gain_factor_over_case_a": gain_factor,
        "case_c_d_eta_m_per_s": eta,
        "n_frequencies": n_frequencies,
        "figure8_ratio": figure8_ratio,
        "steps_per_period": steps_per_period,
        "sweep_directions": directions,
        "sweep_convergence": {n: int(np.sum(s.converged)) for n, s in sweeps.items()},
        "sweep_convergence_down": {n: int(np.sum(s.converged)) for n, s in downs.items()},
        "coexisting_responses": {n: coexisting_responses(sweeps[n], wn) for n in downs},
        "peaks": _peaks(references, {n: s for n, s in sweeps.items() if n in active}, wn),
        "figure8_peaks": {
            str(r): _curve_peak(plant, contact, normal_for(r), f0, curves.get(r), constant[r], wn)
            for r in ratios
        },
        "figure8_continuation": curve_status,
        "metrics": metrics,
        "paper_claims": {text: bool(value) for text, value in claims.items()},
    }
    write_json(out / "summary.json", summary)
    irregular = {name for name, values in metrics.items() if not values["steady_state_converged"]}
    _figures(out, rig, omegas, sweeps, stuck, constant, curves, loops, figure8_ratio, irregular)
    return summary


def _peaks(references, sweeps, natural_frequency: float) -> dict:
    """Each curve's resonance peak as summary.json lists it: the linear references' exact
    (with the largest value their sweep saw), the laws' largest swept value."""
    peaks = {}
    for name, (peak, sweep) in references.items():
        peaks[name] = {
            "method": "exact (linear structure, linear_peak)",
            "omega_over_wn": peak.omega / natural_frequency,
            "receptance_m_per_N": peak.magnitude,
            "largest_swept_m_per_N": float(np.nanmax(np.abs(sweep.receptance))),
        }
    for name, sweep in sweeps.items():
        magnitude = np.abs(sweep.receptance)
        top = int(np.nanargmax(magnitude))
        peaks[name] = {
            "method": "largest swept",
            "omega_over_wn": float(sweep.omega[top]) / natural_frequency,
            "receptance_m_per_N": float(magnitude[top]),
        }
    return peaks


def _curve_peak(plant, contact, normal_force, force, curve, sweep, natural_frequency) -> dict:
    """A constant-normal-force curve's peak as summary.json lists it: the exact orbit's
    largest |H| between the continuation's neighbours of its largest point (a bounded
    search of steady states), with the largest swept value."""
    largest_swept = float(np.nanmax(np.abs(sweep.receptance)))
    magnitude = None if curve is None else np.abs(curve.exact_response)
    if magnitude is None or not np.isfinite(magnitude).any():
        top = int(np.nanargmax(np.abs(sweep.receptance)))
        return {
            "method": "largest swept (no continuation: see figure8_continuation)",
            "omega_over_wn": float(sweep.omega[top]) / natural_frequency,
            "receptance_m_per_N": largest_swept,
            "largest_swept_m_per_N": largest_swept,
        }
    top = int(np.nanargmax(magnitude))
    low = curve.omega[max(top - 1, 0)]
    high = curve.omega[min(top + 1, curve.omega.size - 1)]

    def negative(omega):
        orbit = steady_state(plant, contact, Passive(normal_force), Harmonic(force, omega))
        return -abs(orbit.receptance[0]) if orbit.converged else 0.0  # (not: no peak)

    found = minimize_scalar(
        negative,
        bounds=(min(low, high), max(low, high)),
        method="bounded",
        options={"xatol": 1e-10 * high},
    )
    omega, value = (float(found.x), -float(found.fun))
    if value < magnitude[top]:  # the largest point itself (a peak at the band's end)
        omega, value = float(curve.omega[top]), float(magnitude[top])
    return {
        "method": "bounded search of exact steady states around the continuation's largest",
        "omega_over_wn": omega / natural_frequency,
        "receptance_m_per_N": value,
        "largest_swept_m_per_N": largest_swept,
    }


def coexisting_responses(sweep, natural_frequency: float) -> list[dict]:
    """FrequencySweep.coexisting_responses of a "both" sweep (differences above DIFFERENT)
    with the band's ends as omega / omega_n, as summary.json lists them."""
    return [
        {
            "from_omega_over_wn": band["from_omega"] / natural_frequency,
            "to_omega_over_wn": band["to_omega"] / natural_frequency,
            "points": band["points"],
            "periodic_orbit_in": band["periodic_orbit_in"],
            "largest_receptance_difference": band["largest_difference"],
        }
        for band in sweep.coexisting_responses(DIFFERENT)
    ]


def _differs(sweep) -> np.ndarray:
    """Where a "both" sweep's up and down responses differ (the bands above), per point."""
    differs = np.zeros(sweep.omega.size, dtype=bool)
    for band in sweep.coexisting_responses(DIFFERENT):
        differs |= (sweep.omega >= band["from_omega"]) & (sweep.omega <= band["to_omega"])
    return differs


def _figures(
    out, rig, omegas, sweeps, stuck, constant, curves, loops, figure8_ratio, irregular
) -> None:
    from ..plotting import _pyplot
    from ..runs import save_figure

    plt = _pyplot()
    wn = rig.natural_frequency
    k = rig.stiffness
    figure, axis = plt.subplots(figsize=(7, 5), layout="constrained")
    marked = circled = False
    # the linear references drawn exactly (a fine grid through their peaks), their swept
    # points on top: a sharp peak falls between the sweep's frequencies
    fine = np.linspace(omegas[0], omegas[-1], 4000)
    for name, sweep in sweeps.items():
        if name.startswith("passive"):
            _reference(axis, fine, rig.plant, (), wn, k, sweep, "--", "k", name)
            continue
        (line,) = axis.semilogy(omegas / wn, k * np.abs(sweep.receptance), "-", label=name)
        loose = ~sweep.converged
        if loose.any():  # no periodic orbit within reach: a window's mean is shown, marked
            axis.semilogy(
                omegas[loose] / wn,
                k * np.abs(sweep.receptance[loose]),
                "x",
                color=line.get_color(),
                markersize=4,
                label=None
                if marked
                else f"x: no periodic orbit (mean over {WINDOW_PERIODS} periods)",
            )
            marked = True
        if sweep.down is not None and _differs(sweep).any():
            # the down sweep where it is on another response (a jump between the two)
            shown = np.where(_differs(sweep), k * np.abs(sweep.down.receptance), np.nan)
            axis.semilogy(
                omegas / wn,
                shown,
                "o",
                markerfacecolor="none",
                color=line.get_color(),
                markersize=4,
                label=None if circled else "o: the down sweep, where it differs",
            )
            circled = True
    _reference(axis, fine, rig.plant, rig.contact, wn, k, stuck, ":", "0.5", "stuck damper")
    _finish_receptance(
        plt,
        figure,
        axis,
        "Fig. 6 re-created: receptance per control law",
        out / "fig6_receptance.png",
    )

    # Fig. 8: the continuation's exact orbits as lines (unstable ones dashed), the sweep's
    # grid as dots
    figure, axis = plt.subplots(figsize=(7, 5), layout="constrained")
    unstable_shown = False
    for ratio, sweep in constant.items():
        curve = curves.get(ratio)
        if curve is None:  # not traced (summary.json says why): the sweep's line
            axis.semilogy(
                omegas / wn, k * np.abs(sweep.receptance), label=f"{figure8_ratio} = {ratio}"
            )
            continue
        exact = k * np.abs(curve.exact_response)
        (line,) = axis.semilogy(
            curve.omega / wn,
            np.where(curve.stable, exact, np.nan),
            label=f"{figure8_ratio} = {ratio}",
        )
        if (~curve.stable & np.isfinite(exact)).any():
            axis.semilogy(
                curve.omega / wn,
                np.where(curve.stable, np.nan, exact),
                "--",
                color=line.get_color(),
                label=None if unstable_shown else "unstable orbit",
            )
            unstable_shown = True
        axis.semilogy(
            omegas / wn,
            k * np.abs(sweep.receptance),
            ".",
            color=line.get_color(),
            markersize=3,
            label=None if ratio != next(iter(constant)) else "dots: the frequency sweep",
        )
    _finish_receptance(
        plt,
        figure,
        axis,
        "Fig. 8 re-created: constant normal force (continuation, exact orbits)",
        out / "fig8_constant_normal_force.png",
    )

    figure, axis = plt.subplots(figsize=(6, 5), layout="constrained")
    for name, loop in loops.items():
        label = f"{name} (no periodic orbit: last period)" if name in irregular else name
        loop.plot(axis=axis, label=label)
    axis.set_title(
        f"Fig. 2 re-created: normalised hysteresis at omega_n\n({PLACEHOLDER})", fontsize=10
    )
    save_figure(figure, out, "fig2_hysteresis")


def _reference(axis, fine, plant, contacts, wn, k, sweep, style, color, name) -> None:
    """A linear reference's exact receptance (through its peak) and its swept points."""
    peak = linear_peak(plant, contacts, band=(fine[0], fine[-1]))
    omega = np.sort(np.append(fine, peak.omega))
    exact = np.abs(linear_response(plant, contacts, omega))
    axis.semilogy(omega / wn, k * exact, style, color=color, label=f"{name} (linear, exact)")
    axis.semilogy(
        sweep.omega / wn, k * np.abs(sweep.receptance), ".", color=color, markersize=3, label=None
    )


def _finish_receptance(plt, figure, axis, title, path) -> None:
    from ..runs import save_figure

    axis.set_xlabel("omega / omega_n")
    axis.set_ylabel("k |X / F0|")
    axis.set_title(f"{title}\n({PLACEHOLDER})", fontsize=10)
    axis.legend()
    axis.grid(True, which="both", alpha=0.3)
    save_figure(figure, path.parent, path.stem)
