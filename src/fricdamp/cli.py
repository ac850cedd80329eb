"""Command line: thin; parses, calls the library, prints. Nothing imports it."""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from . import __version__
from .errors import FricdampError, ParameterError


def _demo(out: Path, quiet: bool) -> int:
    """Den Hartog check, then both papers' key figures on reduced settings."""
    import fricdamp as fd

    from .runs import RunRecord

    out.mkdir(parents=True, exist_ok=True)
    record = RunRecord(out, "demo", 0, "fricdamp demo: both papers on reduced settings")
    from .runs import write_config

    write_config(
        out / "config.toml",
        {
            "den_hartog": {"frequency_ratio": 0.8, "friction_over_force": 0.3, "steps": 50},
            "coelho2014": {"n_frequencies": 30},
            "laffranchi2010": {k: list(v) for k, v in DEMO_LAFFRANCHI.items()},
        },
    )
    say = (lambda *a: None) if quiet else print
    plant = fd.Oscillator(mass=1.0, stiffness=1.0, damping=0.0)
    ratio, slip = 0.8, 0.3
    omega = ratio * plant.natural_frequency
    period = 2 * np.pi / omega
    excitation = fd.Harmonic(amplitude=1.0, omega=omega)
    start = time.perf_counter()
    contact, law = fd.Coulomb(1.0), fd.laws.Passive(slip)

    def run(**kwargs):
        return fd.simulate(plant, contact, law, excitation, **kwargs)

    settle = run(dt=period / 50, duration=200 * period, save_every=50)
    last = run(dt=period / 20000, duration=period, initial_state=settle.final_state)
    lu = run(dt=period / 50, duration=200 * period, method="lu2006")
    elapsed = time.perf_counter() - start
    u = np.sin(np.pi / ratio) / (ratio * (1 + np.cos(np.pi / ratio)))
    den_hartog = np.sqrt(1 / (1 - ratio**2) ** 2 - (slip * u) ** 2)
    x = last.displacement
    i = int(np.argmax(x))
    a, b, c = x[max(i - 1, 0)], x[i], x[min(i + 1, x.size - 1)]
    # peak between output samples: vertex of the parabola through the top three samples
    amplitude = b - 0.125 * (c - a) ** 2 / (a - 2 * b + c) if a - 2 * b + c < 0 else b
    x_lu = lu.displacement[-50:]
    amplitude_lu = 0.5 * (x_lu.max() - x_lu.min())
    say(f"fricdamp {__version__} demo: forced Coulomb oscillator, r = {ratio}, Ff/F0 = {slip}")
    say(f"  Den Hartog closed form    X k/F0 = {den_hartog:.9f}")
    say(
        f"  exact method (dt = T/50)  X k/F0 = {amplitude:.9f}  "
        f"(relative difference {amplitude / den_hartog - 1:+.1e})"
    )
    say(
        f"  lu2006       (dt = T/50)  X k/F0 = {amplitude_lu:.9f}  "
        f"(relative difference {amplitude_lu / den_hartog - 1:+.1e})"
    )
    say(f"  ({elapsed:.2f} s; the first run after installing also compiles the kernel, ~30 s)")
    from .plotting import _pyplot

    plt = _pyplot()
    figure = last.plot(title="Steady state of the forced Coulomb oscillator (exact method)")
    path = out / "coulomb_steady_state.png"
    figure.savefig(path, dpi=120)
    plt.close(figure)
    say(f"  figure: {path}")

    from .studies import coelho2014, laffranchi2010

    start = time.perf_counter()
    coelho = coelho2014.run(out / "coelho2014", n_frequencies=30, progress=False)
    say(
        f"coelho2014 (30 frequencies; full study: fricdamp reproduce coelho2014), "
        f"{time.perf_counter() - start:.0f} s: Figs. 2, 6, 8 in {out / 'coelho2014'}/"
    )
    for law, values in coelho["metrics"].items():
        if law.startswith("case"):
            bands = coelho["coexisting_responses"].get(law, [])
            where = ", ".join(_band_text(band) for band in bands)
            say(
                f"  {law}: peak {values['peak_reduction_vs_passive_dB']:.1f} dB below passive N=0"
                + (f"; up and down sweeps differ at omega/omega_n {where}" if bands else "")
            )
    start = time.perf_counter()
    laffranchi = laffranchi2010.run(out / "laffranchi2010", **DEMO_LAFFRANCHI)
    say(
        f"laffranchi2010 (reduced; full study: fricdamp reproduce laffranchi2010), "
        f"{time.perf_counter() - start:.0f} s: Figs. 4-6, 9, 10 in {out / 'laffranchi2010'}/"
    )
    for row in laffranchi["free_response"]:
        say(
            f"  zeta desired {row['zeta_desired']:.2f} -> achieved {row['zeta_achieved']:.3f} "
            f"(without force sensor {row['sensorless_zeta_achieved']:.3f})"
        )
    for row in laffranchi["damping_regulation"]:
        say(
            f"  damping desired {row['c_desired']:.2f} -> fitted {row['c_fitted']:.3f} N m s/rad "
            f"(force saturated {100 * row['force_saturated_fraction']:.0f} % of the time)"
        )
    summary = {
        "den_hartog": {
            "closed_form": den_hartog,
            "exact_method": amplitude,
            "lu2006": amplitude_lu,
        },
        "coelho2014_paper_claims": coelho["paper_claims"],
        "laffranchi2010_targets": laffranchi["targets"],
        "laffranchi2010_free_response": laffranchi["free_response"],
        "laffranchi2010_damping_regulation": laffranchi["damping_regulation"],
    }
    report = record.finish(summary)
    say(f"report: {report}")
    return 0


#: the demo's reduced VPDA study (the full one is ``fricdamp reproduce laffranchi2010``)
DEMO_LAFFRANCHI = {
    "damping_targets": (0.8, 4.0, 10.0),
    "damping_ratio_targets": (0.2, 0.4, 0.7),
    "friction_normal_forces": (30.0, 60.0, 90.0),
    "force_loop_frequencies": (5.0, 20.0, 100.0, 300.0),
}


def _reproduce(args) -> int:
    from .config import study_options
    from .runs import RunRecord
    from .studies import coelho2014, laffranchi2010

    study = {"coelho2014": coelho2014, "laffranchi2010": laffranchi2010}[args.study]
    out = args.out or Path("runs") / args.study
    options = study_options(args.config, study.run) if args.config else {}
    if args.study == "coelho2014":
        options.setdefault("n_frequencies", args.frequencies)
        if options["n_frequencies"] < 2:
            raise ParameterError("--frequencies (n_frequencies) must be at least 2")
        options.setdefault("jobs", args.jobs)
    options.setdefault("progress", not args.quiet)
    record = RunRecord(out, f"reproduce {args.study}", options.get("seed"))
    _write_study_config(out, study.run, options)
    start = time.perf_counter()
    summary = study.run(out, **options)
    report = record.finish(summary)
    if not args.quiet:
        print(f"{args.study} re-created in {time.perf_counter() - start:.0f} s: {out}/")
        key = "paper_claims" if args.study == "coelho2014" else "targets"
        print(json.dumps(summary[key], indent=2))
        print(f"report: {report}")
    return 0


def _write_study_config(out: Path, run_function, options: dict) -> None:
    """config.toml of a study run: every option of its run(), defaults filled in."""
    import inspect

    from .runs import write_config

    resolved = {}
    for name, parameter in inspect.signature(run_function).parameters.items():
        if name == "out_dir":
            continue
        value = options.get(name, parameter.default)
        if isinstance(value, (bool, int, float, str)):
            resolved[name] = value
        elif isinstance(value, tuple) and all(isinstance(v, (int, float)) for v in value):
            resolved[name] = list(value)
    write_config(out / "config.toml", resolved)


def _run_folder(args, config_path: Path) -> Path:
    return args.out or Path("runs") / config_path.stem


def _simulate(args) -> int:
    import fricdamp as fd

    from . import config as configs
    from .runs import RunRecord, save_figure, write_config, write_json, write_table

    settings = configs.load(args.config, "simulate")
    plant, contact, law = configs.build(settings, args.config)
    folder = Path(args.config).parent
    try:
        if settings.record is not None:
            excitation = {item.name: item.build(folder) for item in settings.record}
        else:
            excitation = settings.excitation.build(folder)
    except ParameterError as error:
        raise configs.ConfigError(f"{args.config}: {error}") from None
    if settings.optimise is not None:
        records = excitation if isinstance(excitation, dict) else {"excitation": excitation}
        return _optimisation(
            args, settings, (plant, contact, law), _run_folder(args, args.config), records
        )
    if settings.study():
        return _time_history_study(args, settings, (plant, contact, law), excitation)
    out = _run_folder(args, args.config)
    record = RunRecord(out, "simulate", settings.seed, settings.title)
    write_config(out / "config.toml", configs.resolved(settings, Path(args.config).parent))
    run = settings.simulation
    try:
        result = fd.simulate(
            plant,
            contact,
            law,
            excitation,
            dt=run.dt,
            duration=run.duration,
            x0=run.x0,
            v0=run.v0,
            method=run.method,
            save_every=run.save_every,
        )
    except ParameterError as error:
        raise configs.ConfigError(f"{args.config}: {error}") from None
    result.save(out / "timeseries.npz")
    statistics = {k: v for k, v in result.statistics.__dict__.items()}
    summary = {
        "status": result.status,
        "samples": int(result.time.size),
        "input_work_J": float(result.input_work[-1]),
        "viscous_dissipation_J": float(result.viscous_dissipation[-1]),
        "friction_dissipation_J": float(np.sum(np.atleast_1d(result.friction_dissipation[-1]))),
        "stored_energy_J": float(result.stored_energy[-1]),
        "energy_balance_residual_J": float(np.max(np.abs(result.energy_balance_residual))),
        "statistics": statistics,
    }
    write_json(out / "summary.json", summary)
    rows = [[name, value] for name, value in statistics.items()]
    table = write_table(out / "statistics.csv", ["statistic", "value"], rows)
    save_figure(result.plot(title=settings.title or None), out, "time_response")
    report = record.finish(summary, {"statistics": table})
    _say(args, f"simulated {run.duration} s ({result.status}): {out}/  report: {report}")
    return 0


def _sweep_options(sweep_settings) -> dict:
    """frequency_sweep's keyword arguments from a [sweep] table (force and jobs aside)."""
    return {
        "direction": sweep_settings.direction,
        "after_irregular": sweep_settings.after_irregular,
        "steps_per_period": sweep_settings.steps_per_period,
        "tolerance": sweep_settings.tolerance,
        "solver": sweep_settings.solver,
        "max_periods": sweep_settings.max_periods,
        "stagnation_periods": sweep_settings.stagnation_periods,
        "window_periods": sweep_settings.window_periods,
        "fresh_monodromy": sweep_settings.fresh_monodromy,
        "dof": sweep_settings.dof,
        "excitation_dof": sweep_settings.excitation_dof,
    }


def _sweep(args) -> int:
    import fricdamp as fd

    from . import config as configs
    from .runs import RunRecord, save_figure, write_config, write_json

    settings = configs.load(args.config, "sweep")
    plant, contact, law = configs.build(settings, args.config)
    out = _run_folder(args, args.config)
    points = out / "points"
    finished = sorted(points.rglob("*.npz")) if points.exists() else []
    if finished and not args.resume:
        raise ParameterError(
            f"{out} already holds {len(finished)} finished sweep points; pass --resume to "
            "continue that sweep, or choose another --out"
        )
    if settings.grid is not None:
        return _grid_study(args, settings, (plant, contact, law), out, finished)
    if settings.optimise is not None:
        return _optimisation(args, settings, (plant, contact, law), out)
    record = RunRecord(out, "sweep", settings.seed, settings.title)
    write_config(out / "config.toml", configs.resolved(settings, Path(args.config).parent))
    sweep_settings = settings.sweep
    omegas = sweep_settings.frequencies()
    if finished:
        _say(args, f"resuming: {len(finished)} finished points read from {points}/")
    try:
        sweep = fd.frequency_sweep(
            plant,
            contact,
            law,
            omegas,
            **sweep_settings.amplitude(),
            jobs=args.jobs,
            progress=not args.quiet,
            checkpoint=points,
            **_sweep_options(sweep_settings),
        )
    except ParameterError as error:
        raise configs.ConfigError(f"{args.config}: {error}") from None
    tables = {}
    branches = [("up" if sweep.direction == "up" else sweep.direction, sweep)]
    if sweep.down is not None:
        branches.append(("down", sweep.down))
    summary = {"direction": sweep_settings.direction, "frequencies": int(omegas.size)}
    for (name, branch), path in zip(branches, sweep.save(out / "sweep.csv"), strict=True):
        tables[f"{name} sweep"] = path
        peak = int(np.nanargmax(branch.amplitude)) if np.any(np.isfinite(branch.amplitude)) else 0
        response = np.abs(branch.frequency_response)
        response_key = (
            "peak_receptance_m_per_N" if branch.excitation == "force" else "peak_transmissibility"
        )
        summary[name] = {
            "peak_amplitude_m": float(branch.amplitude[peak]),
            "peak_omega_rad_s": float(branch.omega[peak]),
            response_key: float(np.nanmax(response)) if np.isfinite(response).any() else None,
            "stroke_max_m": (
                float(np.nanmax(branch.stroke)) if np.isfinite(branch.stroke).any() else None
            ),
            "converged": int(np.sum(branch.converged)),
            # no periodic orbit within reach (values: a window of the irregular response)
            "not_converged_rad_s": [
                float(w)
                for w, e, ok in zip(branch.omega, branch.errors, branch.converged, strict=True)
                if not ok and e.startswith("not converged")
            ],
            # the solve raised (the point's values are NaN; errors in sweep.csv)
            "failed_rad_s": [
                float(w)
                for w, e, ok in zip(branch.omega, branch.errors, branch.converged, strict=True)
                if not ok and not e.startswith("not converged")
            ],
        }
    if sweep_settings.universal_file:
        summary["universal_file"] = sweep.save(out / "sweep.uff")[0].name
    write_json(out / "summary.json", summary)
    save_figure(sweep.plot(title=settings.title or None), out, sweep.frequency_response_name)
    report = record.finish(summary, tables)
    converged = summary[branches[0][0]]["converged"]
    _say(args, f"swept {omegas.size} frequencies ({converged} converged): {out}/  report: {report}")
    return 0


def _optimisation(args, settings, model, out: Path, records=None) -> int:
    """fricdamp sweep (or, with ``records``, simulate) with [optimise]: fricdamp.optimise
    over the bounds; writes its tables, figure, summary and optimised.toml (the config
    with the best values)."""
    import fricdamp as fd

    from . import config as configs
    from .runs import RunRecord, save_figure, write_config, write_json

    if getattr(args, "resume", False):
        raise ParameterError("an [optimise] search does not resume: run it again")
    task = settings.optimise
    if records is None:  # a sweep's metrics
        sweep_settings = settings.sweep
        problem = {
            "omegas": sweep_settings.frequencies(),
            **sweep_settings.amplitude(),
            "min_periodic": task.min_periodic,
            **_sweep_options(sweep_settings),
        }
    else:  # the runs' under the records
        run = settings.simulation
        problem = {
            "excitations": records,
            "dt": run.dt,
            "duration": run.duration,
            "aggregate": task.aggregate,
            "x0": run.x0,
            "v0": run.v0,
            "method": run.method,
        }
    record = RunRecord(
        out, "sweep" if records is None else "simulate", settings.seed, settings.title
    )
    resolved = configs.resolved(settings, Path(args.config).parent)
    write_config(out / "config.toml", resolved)
    try:
        found = fd.optimise(
            *model,
            bounds=task.search_bounds(),
            metric=task.metric,
            maximise=task.maximise,
            limits=dict(task.limits),
            start=task.search_start(),
            scan=task.scan,
            max_evaluations=task.max_evaluations,
            jobs=args.jobs,
            progress=not args.quiet,
            **problem,
        )
    except ParameterError as error:
        raise configs.ConfigError(f"{args.config}: {error}") from None
    paths = found.save(out)
    summary = {
        "metric": found.metric,
        "best": found.best,
        "best_metrics": found.best_metrics,
        "evaluations": int(found.metric_values.size),
        "runs": found.runs,
        "message": found.message,
    }
    fields = {k: v for k, v in found.best.items() if k.split(".")[0].split("[")[0] in _MODEL}
    if len(fields) == len(found.best):  # the config with the best values in their keys
        optimised = configs.with_estimates(resolved, fields)
        optimised.pop("optimise", None)
        write_config(out / "optimised.toml", optimised)
        summary["optimised_config"] = "optimised.toml"
    write_json(out / "summary.json", summary)
    save_figure(found.plot(), out, "optimisation")
    report = record.finish(summary, {"evaluations": paths[0]})
    best = ", ".join(f"{k} = {v:.6g}" for k, v in found.best.items())
    _say(
        args,
        f"{found.metric} = {found.best_metrics[found.metric]:.6g} at {best} "
        f"({found.metric_values.size} evaluations, {found.runs} runs; {found.message})",
    )
    _say(args, f"{out}/  report: {report}")
    return 0


#: the model sections a search's keys may name
_MODEL = ("plant", "contact", "law")


def _mode(args) -> int:
    """fricdamp mode CONFIG: a nonlinear mode's frequency and damping ratio against
    amplitude, and the resonance it predicts at the [mode] forces."""
    import fricdamp as fd

    from . import config as configs
    from .runs import RunRecord, save_figure, write_config, write_json, write_table

    settings = configs.load(args.config, "mode")
    plant, contact, law = configs.build(settings, args.config)
    task = settings.mode
    amplitudes = task.modal_amplitudes()
    options = {"mode": task.mode, "phase_dof": task.phase_dof}
    if task.tolerance is not None:
        options["tolerance"] = task.tolerance
    try:
        if task.method == "harmonic-balance":
            laws = law if isinstance(law, list) else [law]
            if not all(isinstance(item, fd.laws.Passive) for item in laws):
                raise ParameterError(
                    "[mode] method = 'harmonic-balance' takes passive laws (constant normal "
                    "forces) only; use method = 'exact' for the control laws"
                )
            mode = fd.analysis.nonlinear_mode(
                plant,
                contact,
                [item.normal_force for item in laws],
                amplitudes,
                harmonics=task.harmonics,
                max_change=task.max_change,
                **options,
            )
        else:
            mode = fd.analysis.exact_nonlinear_mode(
                plant,
                contact,
                law,
                amplitudes,
                steps_per_period=task.steps_per_period,
                **({"harmonics": task.harmonics} if task.harmonics is not None else {}),
                **options,
            )
        syntheses = [
            mode.forced_response(force, excitation_dof=task.excitation_dof, dof=task.dof)
            for force in task.forces or []
        ]
    except ParameterError as error:
        raise configs.ConfigError(f"{args.config}: {error}") from None
    out = _run_folder(args, args.config)
    record = RunRecord(out, "mode", settings.seed, settings.title)
    write_config(out / "config.toml", configs.resolved(settings, Path(args.config).parent))
    tables = {
        "mode": write_table(
            out / "mode.csv",
            [
                "modal amplitude [m kg^0.5]",
                "frequency [Hz]",
                "damping ratio [1]",
                f"amplitude of dof {mode.phase_dof} [m]",
                "friction energy per cycle [J]",
                "converged",
                "requested",  # False: a row the solver added between requested amplitudes
            ],
            [
                [q, w / (2 * np.pi), z, a, float(np.sum(e)), bool(ok), bool(asked)]
                for q, w, z, a, e, ok, asked in zip(
                    mode.modal_amplitude,
                    mode.frequency,
                    mode.damping_ratio,
                    mode.amplitude[:, mode.phase_dof],
                    mode.energy_per_cycle,
                    mode.converged,
                    mode.requested,
                    strict=True,
                )
            ],
        )
    }
    resonances = [
        {
            "force_N": synthesis.force_amplitude,
            "peak_receptance_m_per_N": _json_value(synthesis.peak_receptance),
            "peak_frequency_Hz": _json_value(synthesis.peak_omega / (2 * np.pi)),
        }
        for synthesis in syntheses
    ]
    if resonances:
        tables["resonance"] = write_table(
            out / "resonance.csv",
            ["F0 [N]", "peak receptance [m/N]", "peak frequency [Hz]"],
            [list(item.values()) for item in resonances],
        )
    ok = mode.converged
    summary = {
        "method": task.method,
        "mode": mode.mode,
        "amplitudes": int(mode.modal_amplitude.size),
        "converged": int(ok.sum()),
        "stuck_frequency_Hz": mode.linear_frequency / (2 * np.pi),
        "free_frequency_Hz": mode.free_frequency / (2 * np.pi),
        "largest_damping_ratio": float(np.max(mode.damping_ratio[ok])) if ok.any() else None,
        "at_modal_amplitude": (
            float(mode.modal_amplitude[ok][np.argmax(mode.damping_ratio[ok])]) if ok.any() else None
        ),
        "resonances": resonances,
    }
    write_json(out / "summary.json", summary)
    save_figure(mode.plot(title=settings.title or None), out, "mode")
    report = record.finish(summary, tables)
    _say(
        args,
        f"mode {mode.mode}: {int(ok.sum())} of {ok.size} amplitudes converged: {out}/  "
        f"report: {report}",
    )
    return 0


def _time_history_study(args, settings, model, excitation) -> int:
    """fricdamp simulate with [grid] or [[record]] tables: a time-history study."""
    import dataclasses

    import fricdamp as fd

    from . import config as configs
    from .runs import RunRecord, save_figure, write_config, write_json

    run = settings.simulation
    grid = settings.study_grid() if settings.grid is not None else None
    try:
        if grid is not None:  # every combination built (and validated) before any file
            fd.analysis.grid_combinations(*model, grid)
        records = excitation if isinstance(excitation, dict) else {"excitation": excitation}
        for name, item in records.items():  # every record fit for the model: one step
            try:
                fd.simulate(*model, item, dt=run.dt, duration=run.dt, method=run.method)
            except ParameterError as error:
                raise ParameterError(f"record {name!r}: {error}") from None
    except ParameterError as error:
        raise configs.ConfigError(f"{args.config}: {error}") from None
    out = _run_folder(args, args.config)
    record = RunRecord(out, "simulate", settings.seed, settings.title)
    write_config(out / "config.toml", configs.resolved(settings, Path(args.config).parent))
    try:
        study = fd.time_history_study(
            *model,
            records,
            dt=run.dt,
            duration=run.duration,
            grid=grid,
            jobs=args.jobs,
            progress=not args.quiet,
            x0=run.x0,
            v0=run.v0,
            method=run.method,
        )
    except ParameterError as error:
        raise configs.ConfigError(f"{args.config}: {error}") from None
    runs_table, study_table = study.save(out)
    means = {name: study.mean(name) for name in study.metrics}
    combinations = [
        {
            "values": {n: _json_value(v) for n, v in zip(study.names, row, strict=True)},
            **{f"mean_{name}": float(means[name][i]) for name in study.metrics},
        }
        for i, row in enumerate(study.values)
    ]
    reductions = means["peak_reduction"]
    usable = [i for i in range(len(combinations)) if np.isfinite(reductions[i])]
    best = max(usable, key=lambda i: reductions[i]) if usable else None
    units = {f.name: f.metadata["unit"] for f in dataclasses.fields(study)}
    summary = {
        "records": list(study.records),
        "runs": int(study.errors.size),
        "failed_runs": int(np.sum(study.errors != "")),
        "units": {name: units[name] for name in study.metrics},
        "largest_mean_peak_reduction": None if best is None else combinations[best],
        "combinations": combinations,
    }
    write_json(out / "summary.json", summary)
    if study.names:
        save_figure(study.plot(title=settings.title or None), out, "study")
    report = record.finish(summary, {"runs": runs_table, "means per combination": study_table})
    _say(
        args,
        f"simulated {len(combinations)} combinations x {len(study.records)} records: {out}/  "
        f"report: {report}",
    )
    return 0


def _json_value(value):
    """A grid value for summary.json (a number or text as it is, anything else as text)."""
    if isinstance(value, (int, float, str, bool)):
        return value
    if isinstance(value, np.generic):
        return value.item()
    return str(value)


def _grid_study(args, settings, model, out: Path, finished) -> int:
    """fricdamp sweep with a [grid] table: a parameter study (a sweep per combination)."""
    import dataclasses

    import fricdamp as fd

    from . import config as configs
    from .runs import RunRecord, save_figure, write_config, write_json

    grid = settings.study_grid()
    sweep_settings = settings.sweep
    omegas = sweep_settings.frequencies()
    try:  # every combination built (and validated) before anything is written
        fd.analysis.grid_combinations(*model, grid, **sweep_settings.amplitude())
    except ParameterError as error:
        raise configs.ConfigError(f"{args.config}: [grid]: {error}") from None
    record = RunRecord(out, "sweep", settings.seed, settings.title)
    write_config(out / "config.toml", configs.resolved(settings, Path(args.config).parent))
    if finished:
        _say(args, f"resuming: {len(finished)} finished points read from {out / 'points'}/")
    try:
        study = fd.parameter_study(
            *model,
            omegas,
            **sweep_settings.amplitude(),
            grid=grid,
            jobs=args.jobs,
            progress=not args.quiet,
            checkpoint=out / "points",
            **_sweep_options(sweep_settings),
        )
    except ParameterError as error:
        raise configs.ConfigError(f"{args.config}: {error}") from None
    _, rows = study.table()
    tables = {"parameter study": study.save(out)[0]}
    units = {f.name: f.metadata["unit"] for f in dataclasses.fields(study)}
    combinations = [
        {
            "values": dict(zip(study.names, row[: len(study.names)], strict=True)),
            **{name: row[len(study.names) + i] for i, name in enumerate(study.metrics)},
        }
        for row in rows
    ]
    usable = [k for k in range(len(rows)) if np.isfinite(study.peak_reduction[k])]
    best = max(usable, key=lambda k: study.peak_reduction[k]) if usable else None
    summary = {
        "grid": grid,
        "frequencies": int(omegas.size),
        "sweeps": len(rows),
        "units": {name: units[name] for name in study.metrics},
        "largest_peak_reduction": None if best is None else combinations[best],
        "combinations": combinations,
    }
    write_json(out / "summary.json", summary)
    title = settings.title or None
    save_figure(study.plot(title=title), out, "study")
    save_figure(study.plot_receptances(title=title), out, "receptances")
    report = record.finish(summary, tables)
    text = (
        ""
        if best is None
        else f"; largest peak reduction {study.peak_reduction[best]:.1f} dB at "
        + ", ".join(f"{n} = {v}" for n, v in zip(study.names, study.values[best], strict=True))
    )
    _say(args, f"{len(rows)} sweeps of {omegas.size} frequencies{text}: {out}/  report: {report}")
    return 0


_FIT_COLUMNS = {
    "free_decay": (("time",), ("displacement", "angle")),
    "friction_line": (("normal_force",), ("friction", "friction_force", "torque")),
    "jenkins_loop": (("displacement", "deformation"), ("force", "friction_force")),
    "receptance": (("omega",), ("receptance",)),
    "transmissibility": (("omega",), ("transmissibility",)),
    "compare_receptance": (("omega",), ("receptance",)),
    "compare_time_history": (("time",), ("displacement", "angle")),
    "time_history": (("time",), ("displacement", "angle")),
}


def _identify(args) -> int:
    from . import config as configs
    from . import identify
    from .identify import read_measurements
    from .runs import RunRecord, save_figure, write_config, write_json, write_table

    settings = configs.load(args.config, "identify")
    task = settings.identify
    out = _run_folder(args, args.config)
    columns = []
    if task.fit == "receptance_model":  # several files: [[identify.test]]
        tests = _receptance_tests(args, task)
        data_path = [str(Path(args.config).parent / test.file) for test in task.test]
    elif task.fit == "time_history_model":
        tests, quantity, quantity_unit = _time_history_tests(args, task)
        data_path = [str(Path(args.config).parent / test.file) for test in task.test]
    else:
        data_path = Path(task.file)
        if not data_path.is_absolute():
            data_path = Path(args.config).parent / data_path
        data = read_measurements(data_path)
    for choices in _FIT_COLUMNS.get(task.fit, ()):
        name = next((c for c in choices if c in data), None)
        if name is None:
            raise configs.ConfigError(
                f"{args.config}: identify.file {data_path} has no column {' or '.join(choices)} "
                f"(it has {list(data.columns)})"
            )
        columns.append(data[name])
    record = RunRecord(out, "identify", settings.seed, settings.title)
    write_config(out / "config.toml", configs.resolved(settings, Path(args.config).parent))
    if task.fit == "free_decay":
        fit = identify.free_decay(*columns, mass=task.mass)
        names = ["damping_ratio", "natural_frequency", "coulomb_displacement", "offset"]
        estimates = {n: getattr(fit, n) for n in names} | {
            "decrement_damping_ratio": fit.decrement_damping_ratio,
            "damping": fit.damping,
            "coulomb_force": fit.coulomb_force,
        }
        errors = fit.standard_errors
    elif task.fit == "friction_line":
        fit = identify.friction_line(*columns, intercept=task.intercept)
        estimates = {
            "coefficient": fit.coefficient,
            "intercept": fit.intercept,
            "r_squared": fit.r_squared,
        }
        errors = {"coefficient": fit.coefficient_error, "intercept": fit.intercept_error}
    elif task.fit == "jenkins_loop":
        fit = identify.jenkins_loop(*columns, normal_force=task.normal_force)
        estimates = {
            "slip_force": fit.slip_force,
            "tangential_stiffness": fit.tangential_stiffness,
            "friction_coefficient": fit.friction_coefficient,
        }
        errors = fit.standard_errors
    elif task.fit == "compare_receptance":
        import fricdamp as fd

        if task.simulated is not None:
            # a saved sweep (a fricdamp sweep run's table) instead of sweeping a model
            saved = Path(task.simulated)
            if not saved.is_absolute():
                saved = Path(args.config).parent / saved
            try:
                sweep = fd.FrequencySweep.load(saved)
            except fd.ParameterError as error:
                raise configs.ConfigError(f"{args.config}: identify.simulated: {error}") from None
            if sweep.excitation != "force":
                raise configs.ConfigError(
                    f"{args.config}: identify.simulated {saved} is a base-motion sweep (a "
                    "transmissibility); compare_receptance needs a force sweep's receptance"
                )
        else:
            plant, contact, law = configs.build(settings, args.config)
            sweep = fd.frequency_sweep(
                plant,
                contact,
                law,
                columns[0],
                force_amplitude=task.force_amplitude,
                jobs=1,
                progress=not args.quiet,
            )
        fit = identify.compare_receptance(
            columns[0], columns[1], sweep.omega, sweep.receptance, label=settings.title or "model"
        )
        estimates = {
            "rms_error_db": fit.rms_error_db,
            "peak_frequency_error": fit.peak_frequency_error,
            "peak_amplitude_error_db": fit.peak_amplitude_error_db,
            "points_not_converged": float(np.sum(~sweep.converged)),
        }
        errors = {}
    elif task.fit in ("receptance_model", "time_history_model"):
        try:
            plant = settings.plant.build(Path(args.config).parent)
            contacts = [item.build() for item in settings.contact]
            contact = contacts[0] if len(contacts) == 1 else contacts
            if task.fit == "receptance_model":
                fit = identify.fit_receptance_model(
                    plant, contact, tests, task.parameters, steps_per_period=task.steps_per_period
                )
            else:
                fit = identify.fit_time_history_model(
                    plant, contact, tests, task.parameters, quantity=quantity, unit=quantity_unit
                )
        except ParameterError as error:
            raise configs.ConfigError(f"{args.config}: {error}") from None
        errors = dict(fit.standard_errors)
        if task.fit == "receptance_model":
            estimates = dict(fit.estimates) | {
                f"rms_error_db ({c.label})": c.rms_error_db for c in fit.comparisons
            }
        else:
            estimates = dict(fit.estimates) | {
                f"normalised_rms_error ({c.label})": c.normalised_rms_error for c in fit.comparisons
            }
            _write_record_comparisons(out / "comparison.csv", fit.comparisons, quantity_unit)
    elif task.fit == "time_history":
        fit = _compare_time_history(args, settings, data, columns, out)
        estimates = dict(fit.estimates)
        errors = dict(fit.standard_errors)
        estimates |= {
            "normalised_rms_error": fit.comparison.normalised_rms_error,
            "correlation": fit.comparison.correlation,
        }
    elif task.fit == "compare_time_history":
        fit = _compare_time_history(args, settings, data, columns, out)
        estimates = {
            "rms_error": fit.rms_error,
            "normalised_rms_error": fit.normalised_rms_error,
            "peak_error": fit.peak_error,
            "correlation": fit.correlation,
            "max_error": fit.max_error,
        }
        errors = {}
    elif task.fit == "transmissibility":
        fit = identify.transmissibility(
            *columns, mass=task.mass, exclude=task.exclude, band=task.band
        )
        estimates = {
            "natural_frequency": fit.natural_frequency,
            "damping_ratio": fit.damping_ratio,
            "stiffness": fit.stiffness,
            "damping": fit.damping,
            "rms_relative_error": fit.rms_relative_error,
        }
        errors = fit.standard_errors
    else:
        fit = identify.receptance(*columns, exclude=task.exclude, band=task.band)
        estimates = {
            "mass": fit.mass,
            "stiffness": fit.stiffness,
            "damping": fit.damping,
            "natural_frequency": fit.natural_frequency,
            "damping_ratio": fit.damping_ratio,
            "rms_relative_error": fit.rms_relative_error,
        }
        errors = fit.standard_errors
    robust = dict(getattr(fit, "robust_standard_errors", {}))
    rows = [
        [n, v, errors.get(n, "")] + ([robust.get(n, "")] if robust else [])
        for n, v in estimates.items()
        if v is not None
    ]
    header = ["estimate", "value", "standard_error"] + (["robust_standard_error"] if robust else [])
    table = write_table(out / "estimates.csv", header, rows)
    summary = {
        "fit": task.fit,
        "file": data_path if isinstance(data_path, list) else str(data_path),
        "estimates": estimates,
        "standard_errors": errors,
    }
    if robust:  # a model fit: its standard errors allowing for correlated residuals
        summary["robust_standard_errors"] = robust
    if hasattr(fit, "estimate_correlation"):  # a model fit: how its fields trade off
        summary["estimate_correlation"] = {
            a: dict(zip(fit.names, row, strict=True))
            for a, row in zip(fit.names, fit.estimate_correlation, strict=True)
        }
        # the config again with the fitted values: its model sections are the fitted model
        resolved = configs.resolved(settings, Path(args.config).parent)
        write_config(out / "fitted.toml", configs.with_estimates(resolved, fit.estimates))
    write_json(out / "summary.json", summary)
    save_figure(fit.plot(), out, "fit")
    report = record.finish(summary, {"estimates": table})

    def shown(name, value):
        error = errors.get(name)
        spread = f" +- {error:.2g}" if isinstance(error, float) and error > 0.0 else ""
        if spread and name in robust:
            spread += f" (robust {robust[name]:.2g})"
        return f"{name} = {value:.6g}{spread}"

    _say(
        args,
        f"{task.fit}: "
        + ", ".join(shown(n, v) for n, v in estimates.items() if isinstance(v, float)),
    )
    _say(args, f"{out}/  report: {report}")
    return 0


def _receptance_tests(args, task) -> list:
    """The [[identify.test]] tables of fit = "receptance_model" as ReceptanceTests (or
    TransmissibilityTests, where a table gives base_amplitude)."""
    from . import config as configs
    from . import identify
    from .identify import read_measurements
    from .laws import Passive

    tests = []
    for k, table in enumerate(task.test, start=1):
        path = Path(table.file)
        if not path.is_absolute():
            path = Path(args.config).parent / path
        label = table.label or f"N = {table.normal_force:g} N"
        try:
            if table.base_amplitude is not None:  # a shaker table: X / Y
                data = read_measurements(path, required=("omega", "transmissibility"))
                test = identify.TransmissibilityTest(
                    Passive(table.normal_force),
                    data["omega"],
                    data["transmissibility"],
                    table.base_amplitude,
                    label=label,
                )
            else:
                data = read_measurements(path, required=("omega", "receptance"))
                test = identify.ReceptanceTest(
                    Passive(table.normal_force),
                    data["omega"],
                    data["receptance"],
                    table.force_amplitude or task.force_amplitude,
                    label=label,
                )
            tests.append(test)
        except (OSError, ValueError) as error:
            raise configs.ConfigError(f"{args.config}: [[identify.test]] {k}: {error}") from None
    return tests


def _write_record_comparisons(path: Path, comparisons, unit: str) -> None:
    """A joint time-domain fit's comparisons as one table, a row per sample."""
    from .runs import write_table

    rows = [
        [c.label, t, a, b]
        for c in comparisons
        for t, a, b in zip(c.time, c.measured, c.simulated, strict=True)
    ]
    write_table(path, ["record", "time_s", f"measured_{unit}", f"simulated_{unit}"], rows)


def _time_history_tests(args, task) -> tuple[list, str, str]:
    """The [[identify.test]] tables of fit = "time_history_model" as TimeHistoryTests (a
    constant normal force, or the file's normal_force column replayed), with the response's
    name and unit (one for every record)."""
    import fricdamp as fd

    from . import config as configs
    from . import identify
    from .identify import read_measurements
    from .laws import Passive

    tests, kinds = [], set()
    for k, table in enumerate(task.test, start=1):
        path = Path(table.file)
        if not path.is_absolute():
            path = Path(args.config).parent / path
        where = f"{args.config}: [[identify.test]] {k} ({table.file})"
        try:
            data = read_measurements(path, required=("time",))
            name = next((c for c in ("displacement", "angle") if c in data), None)
            if name is None:
                raise ValueError(f"it has no column displacement or angle: {list(data.columns)}")
            kinds.add((name, data.units[name]))
            time = data["time"]
            if table.normal_force is not None:
                law = Passive(table.normal_force)
            elif "normal_force" in data:
                law = identify.schedule_from(time, data["normal_force"])
            else:
                raise ValueError(
                    "give its normal_force (N), or a normal_force column to replay: it has "
                    f"{list(data.columns)}"
                )
            force_name = next((c for c in ("force", "torque") if c in data), None)
            excitation = (
                None
                if force_name is None
                else fd.ForceSeries(time, data[force_name], dof=task.excitation_dof)
            )
            tests.append(
                identify.TimeHistoryTest(
                    law,
                    excitation,
                    time,
                    data[name],
                    dof=task.dof,
                    x0=table.x0,
                    v0=table.v0,
                    window=table.window,
                    noise=table.noise,
                    label=table.label or Path(table.file).stem,
                )
            )
        except (OSError, ValueError) as error:  # a ParameterError is a ValueError
            raise configs.ConfigError(f"{where}: {error}") from None
    if len(kinds) > 1:
        raise configs.ConfigError(
            f"{args.config}: the records measure different things ({sorted(kinds)}); a joint "
            "fit compares one quantity in one unit"
        )
    (quantity, quantity_unit), *_ = kinds
    return tests, quantity, quantity_unit


def _compare_time_history(args, settings, data, columns, out: Path):
    """fit = "compare_time_history": the model driven by the record's force (column force
    or torque; none: a free response) from the config's start, on the record's own sample
    grid, against its response; fit = "time_history": the same, the fields of
    identify.parameters fitted first. Writes the (fitted) model's simulation and the
    comparison table; returns the comparison, or the fit."""
    import fricdamp as fd

    from . import config as configs
    from . import identify
    from .runs import write_table

    task = settings.identify
    time, response = columns
    name = "displacement" if "displacement" in data else "angle"
    try:
        spacing = identify.time_domain.record_step(time, f"identify.file {task.file}")
        plant, contact, law = configs.build(settings, args.config)
        force_name = next((c for c in ("force", "torque") if c in data), None)
        excitation = (
            None
            if force_name is None
            else fd.ForceSeries(time, data[force_name], dof=task.excitation_dof)
        )
        fitted = None
        if task.fit == "time_history":
            fitted = identify.fit_time_history(
                plant,
                contact,
                law,
                excitation,
                time,
                response,
                task.parameters,
                dof=task.dof,
                x0=task.x0,
                v0=task.v0,
                quantity=name,
                unit=data.units[name],
                label=settings.title or "fitted model",
                window=task.window,
            )
            plant, contact, law = fitted.model
        result = fd.simulate(
            plant,
            contact,
            law,
            excitation,
            dt=spacing,
            duration=spacing * (time.size - 1),
            x0=task.x0 if fitted is None else fitted.x0,
            v0=task.v0 if fitted is None else fitted.v0,
        )
    except fd.ParameterError as error:
        raise configs.ConfigError(f"{args.config}: {error}") from None
    if result.status != "ok":
        raise fd.SimulationError(f"{args.config}: the model's run ended {result.status}")
    if task.dof >= plant.n_dof:
        raise configs.ConfigError(
            f"{args.config}: identify.dof {task.dof}: the plant has {plant.n_dof} dof(s)"
        )
    result.save(out / "timeseries.npz")
    simulated = np.asarray(result.displacement)
    simulated = simulated[:, task.dof] if simulated.ndim > 1 else simulated
    fit = identify.compare_time_history(
        time,
        response,
        result.time,
        simulated,
        label=settings.title or "model",
        quantity=name,
        unit=data.units[name],
        window=task.window,
    )
    write_table(
        out / "comparison.csv",
        ["time_s", f"measured_{fit.unit}", f"simulated_{fit.unit}"],
        np.column_stack([fit.time, fit.measured, fit.simulated]).tolist(),
    )
    return fit if fitted is None else fitted


def _export(args) -> int:
    """The law of a simulate config as C code, with test vectors and a check program; the
    check compiled and run here when a C compiler is found."""
    import fricdamp as fd

    from . import config as configs
    from .runs import RunRecord

    settings = configs.load(args.config, "simulate")
    plant, contact, law = configs.build(settings, args.config)
    if isinstance(law, (list, tuple)) or isinstance(contact, (list, tuple)):
        raise ParameterError(
            f"{args.config}: export writes one law; this config has several contacts or laws"
        )
    period = law.sample_period or settings.simulation.dt
    code = fd.export.controller_c(law, contact=contact, sample_period=period, name=args.name)
    if args.inputs is not None:
        from .identify import read_measurements

        record = read_measurements(args.inputs, required=code.inputs, allow_unknown=True)
        inputs, origin = {name: record[name] for name in code.inputs}, str(args.inputs)
    elif args.synthetic is not None or law.constant:
        count = args.synthetic or 4000
        inputs, origin = fd.export.sample_inputs(code, count), f"synthetic ({count} samples)"
    else:  # what the law reads in the config's own run
        folder = Path(args.config).parent
        try:
            if settings.record is not None:
                excitation = settings.record[0].build(folder)
            else:
                excitation = settings.excitation.build(folder)
        except ParameterError as error:
            raise configs.ConfigError(f"{args.config}: {error}") from None
        run = settings.simulation
        inputs = fd.export.simulated_inputs(
            code,
            plant,
            contact,
            excitation,
            dt=run.dt,
            duration=run.duration,
            x0=run.x0,
            v0=run.v0,
            method=run.method,
        )
        origin = "the config's simulation"
    out = args.out or Path("runs") / f"{Path(args.config).stem}_c"
    record = RunRecord(out, "export", settings.seed, settings.title)
    paths = fd.export.write(code, out, inputs)
    for role, path in paths.items():
        _say(args, f"{role}: {path}")
    _say(args, f"test vectors from {origin}")
    summary = {
        "law": repr(law),
        "sample_period_s": period,
        "sample_period_from": "law" if law.sample_period else "simulation.dt",
        "name": code.name,
        "constants": code.constants,
        "vectors": int(next(iter(inputs.values())).size),
        "vectors_from": origin,
    }
    try:
        fd.export.find_compiler()
    except ParameterError as error:
        summary["check"] = f"not run here: {error}"
        _say(args, f"check: {summary['check']}")
        record.finish(summary)
        return 0
    result = fd.export.check(paths)
    summary["check"] = result.line
    summary["check_command"] = " ".join(result.command)
    _say(args, f"check ({' '.join(Path(c).name for c in result.command[:4])} ...): {result.line}")
    record.finish(summary, status="finished" if result.agree else "disagree")
    return 0 if result.agree else 1


def _say(args, text: str) -> None:
    if not getattr(args, "quiet", False):
        print(text)


_EXAMPLES = {
    "demo": "example: fricdamp demo --out runs/demo",
    "simulate": "example: fricdamp simulate examples/simulate_case_a.toml --out runs/case_a",
    "sweep": "example: fricdamp sweep examples/sweep_case_c.toml --jobs 2  "
    "(interrupted? run it again with --resume)",
    "identify": "example: fricdamp identify examples/identify_free_decay.toml",
    "mode": "example: fricdamp mode examples/mode_blade_damper.toml",
    "export": "example: fricdamp export examples/simulate_case_a.toml --out runs/case_a_c",
    "reproduce": "example: fricdamp reproduce laffranchi2010 --out runs/vpda  or  "
    "fricdamp reproduce coelho2014 --config examples/coelho2014.toml",
}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="fricdamp",
        description="Exact simulation of structures with semi-active friction dampers.",
        epilog="\n".join(_EXAMPLES.values()),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"fricdamp {__version__}")
    commands = parser.add_subparsers(dest="command", required=True)

    def command(name, text):
        epilog = _EXAMPLES[name]
        if name == "identify":  # the fits a config's identify.fit names
            from typing import get_args

            from .config import IdentifyConfig

            fits = ", ".join(get_args(IdentifyConfig.model_fields["fit"].annotation))
            epilog += f"\nidentify.fit is one of: {fits}"
        sub = commands.add_parser(
            name,
            help=f"{text} ({_EXAMPLES[name]})",
            epilog=epilog,
            formatter_class=argparse.RawDescriptionHelpFormatter,
        )
        sub.add_argument("--quiet", action="store_true", help="no progress bars or output")
        return sub

    demo = command("demo", "reproduce the key figures of both papers on reduced settings")
    demo.add_argument("--out", type=Path, default=Path("runs/demo"), help="run folder")
    for name, text in (
        (
            "simulate",
            "time response of the model in CONFIG, or with [grid] / [[record]] a time-history "
            "study, or with [optimise] a design search over the runs",
        ),
        (
            "sweep",
            "receptance (or, with base_amplitude, transmissibility) sweep of the model in CONFIG, "
            "or with [grid] a parameter study (resumable), or with [optimise] a design search",
        ),
        ("identify", "fit the model of CONFIG to measurement files"),
        (
            "mode",
            "a nonlinear mode of the model in CONFIG: frequency and damping ratio against "
            "amplitude, and the resonance at given forces",
        ),
    ):
        sub = command(name, text)
        sub.add_argument("config", type=Path, help="TOML config (see examples/)")
        sub.add_argument("--out", type=Path, default=None, help="run folder (runs/<config>)")
        if name in ("sweep", "simulate"):
            sub.add_argument("--jobs", type=int, default=None, help="processes (all cores)")
        if name == "sweep":
            sub.add_argument(
                "--resume", action="store_true", help="continue an interrupted sweep in --out"
            )
    exporting = command(
        "export", "the law of CONFIG as C code for a real-time target, with a check program"
    )
    exporting.add_argument("config", type=Path, help="TOML simulate config with [law]")
    exporting.add_argument("--out", type=Path, default=None, help="folder (runs/<config>_c)")
    exporting.add_argument(
        "--name", default="fricdamp_controller", help="C prefix and file name of the code"
    )
    exporting.add_argument(
        "--inputs",
        type=Path,
        default=None,
        help="file of the step's inputs (columns deformation, deformation_rate) for the "
        "test vectors, a measured record say (default: what the law reads in the config's "
        "simulation)",
    )
    exporting.add_argument(
        "--synthetic",
        type=int,
        default=None,
        metavar="N",
        help="N synthetic test vectors instead (a passive law's default, 4000)",
    )
    reproduce = command("reproduce", "re-create a paper's figures")
    reproduce.add_argument("study", choices=["coelho2014", "laffranchi2010"], help="which paper")
    reproduce.add_argument(
        "--out", type=Path, default=None, help="output folder (default runs/<study>)"
    )
    reproduce.add_argument("--config", type=Path, default=None, help="TOML of study options")
    reproduce.add_argument(
        "--frequencies",
        type=int,
        default=120,
        help="frequencies per receptance curve (coelho2014; default 120)",
    )
    reproduce.add_argument(
        "--jobs", type=int, default=None, help="parallel processes (default: all cores)"
    )
    args = parser.parse_args(argv)
    handlers = {
        "demo": lambda a: _demo(a.out, a.quiet),
        "simulate": _simulate,
        "sweep": _sweep,
        "identify": _identify,
        "mode": _mode,
        "export": _export,
        "reproduce": _reproduce,
    }
    try:
        return handlers[args.command](args)
    except (FricdampError, FileNotFoundError) as error:
        print(f"fricdamp: error: {error}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # the output piped into a reader that stopped (| head)
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())


def _band_text(band: dict) -> str:
    """A coexisting-responses band as omega / omega_n: "0.51-0.58", or "0.50" for a point."""
    low, high = f"{band['from_omega_over_wn']:.2f}", f"{band['to_omega_over_wn']:.2f}"
    return low if band["points"] == 1 else f"{low}-{high}"
