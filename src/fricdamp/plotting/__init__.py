"""Figures. The only package that imports matplotlib, lazily; never calls plt.show()."""

from __future__ import annotations


def _pyplot():
    try:
        import matplotlib.pyplot as plt
    except ImportError as error:  # pragma: no cover - depends on the environment
        raise ImportError("plotting needs matplotlib: pip install 'fricdamp[plot]'") from error
    return plt


def _axes(ax, figsize):
    """(figure, axes): a new figure of ``figsize`` inches, or the given axes' figure."""
    if ax is None:
        return _pyplot().subplots(figsize=figsize, layout="constrained")
    return ax.figure, ax


def plot_time_response(result, *, dof: int = 0, contact: int = 0, title: str | None = None):
    """Displacement, friction force and normal force against time; returns the Figure.

    Stuck intervals of the contact are shaded.
    """
    plt = _pyplot()
    x = result.displacement if result.displacement.ndim == 1 else result.displacement[:, dof]
    f = (
        result.friction_force
        if result.friction_force.ndim == 1
        else result.friction_force[:, contact]
    )
    n = result.normal_force if result.normal_force.ndim == 1 else result.normal_force[:, contact]
    stuck = result.sticking if result.sticking.ndim == 1 else result.sticking[:, contact]
    figure, axes = plt.subplots(3, 1, sharex=True, figsize=(8, 6.5), layout="constrained")
    t = result.time
    axes[0].plot(t, x, color="C0")
    axes[0].set_ylabel(f"displacement x[{dof}] (m)")
    axes[1].plot(t, f, color="C3")
    axes[1].set_ylabel(f"friction force f[{contact}] (N)")
    axes[2].plot(t, n, color="C2")
    axes[2].set_ylabel("normal force N (N)")
    axes[2].set_xlabel("time (s)")
    if stuck.size and stuck.any():
        for axis in axes:
            axis.fill_between(
                t,
                0,
                1,
                where=stuck,
                transform=axis.get_xaxis_transform(),
                color="0.85",
                step="post",
                label="stuck",
            )
        axes[0].legend(loc="upper right")
    method = result.parameters.get("method", "")
    axes[0].set_title(
        title
        or f"fricdamp {result.version}, method {method}, "
        f"dt = {result.parameters.get('dt', float('nan')):.3g} s"
    )
    return figure


def plot_sweep(sweep, *, title: str | None = None):
    """Frequency response magnitude (log) and phase against frequency (the receptance of a
    force sweep, the transmissibility of a base-motion sweep); the down branch dashed.

    Points without a periodic orbit are crossed (their values: a window of the irregular
    response, see steady_state's window_periods); subharmonic orbits (of n > 1 forcing
    periods, receptance of their first harmonic at the forcing frequency) are ringed.
    Where the up and down branches follow different responses
    (``FrequencySweep.coexisting_responses``) the band is shaded.
    """
    import numpy as np

    plt = _pyplot()
    figure, axes = plt.subplots(2, 1, sharex=True, figsize=(8, 6), layout="constrained")
    branches = [(sweep, "-", sweep.direction)]
    if sweep.down is not None:
        branches.append((sweep.down, "--", "down"))
    for branch, style, label in branches:
        f = branch.omega / (2 * np.pi)
        response = branch.frequency_response
        axes[0].semilogy(f, np.abs(response), style, label=f"sweep {label}")
        axes[1].plot(f, np.degrees(branch.phase), style)
        bad = ~branch.converged
        if bad.any():
            axes[0].semilogy(f[bad], np.abs(response[bad]), "rx", label="no periodic orbit")
        subharmonic = branch.converged & (branch.order > 1)
        if subharmonic.any():
            axes[0].semilogy(
                f[subharmonic],
                np.abs(response[subharmonic]),
                "o",
                markerfacecolor="none",
                color="tab:orange",
                label="subharmonic (orbit of n > 1 periods)",
            )
    if sweep.down is not None:
        for number, band in enumerate(sweep.coexisting_responses()):
            for axis in axes:
                axis.axvspan(
                    band["from_omega"] / (2 * np.pi),
                    band["to_omega"] / (2 * np.pi),
                    color="0.85",
                    zorder=0,
                    label="up and down differ" if number == 0 and axis is axes[0] else None,
                )
    axes[0].set_ylabel(f"|{sweep.frequency_response_name}| ({sweep.frequency_response_unit})")
    axes[1].set_ylabel("phase (deg)")
    axes[1].set_xlabel("frequency (Hz)")
    axes[0].legend()
    drive = (
        f"F0 = {sweep.force_amplitude:g} N"
        if sweep.excitation == "force"
        else f"base motion Y0 = {sweep.base_amplitude:g} m"
    )
    axes[0].set_title(title or f"fricdamp {sweep.version}: {drive}")
    return figure


def plot_harmonic_balance(balance, *, title: str | None = None):
    """|receptance| or |transmissibility| (log) and phase of a harmonic balance against
    frequency; points whose residual stayed above the tolerance crossed."""
    import numpy as np

    plt = _pyplot()
    figure, axes = plt.subplots(2, 1, sharex=True, figsize=(8, 6), layout="constrained")
    f = balance.omega / (2 * np.pi)
    response = balance.frequency_response
    axes[0].semilogy(f, np.abs(response), label=f"harmonic balance, H = {balance.harmonics}")
    axes[1].plot(f, np.degrees(balance.phase))
    bad = ~balance.converged
    if bad.any():
        axes[0].semilogy(f[bad], np.abs(response[bad]), "rx", label="not converged")
    force = balance.excitation == "force"
    axes[0].set_ylabel("|receptance| (m/N)" if force else "|transmissibility| (1)")
    axes[1].set_ylabel("phase (deg)")
    axes[1].set_xlabel("frequency (Hz)")
    axes[0].legend()
    drive = f"F0 = {balance.force_amplitude:g} N" if force else f"Y0 = {balance.base_amplitude:g} m"
    axes[0].set_title(title or f"fricdamp {balance.version}: {drive}")
    return figure


def plot_response_curve(curve, *, title: str | None = None):
    """max |x| of a continued response curve against frequency: the harmonic balance,
    solid where the exact orbit is stable, dashed where unstable, dotted where not solved;
    the exact orbits' max |x| as dots; folds marked (matplotlib Figure)."""
    import numpy as np

    plt = _pyplot()
    figure, axis = plt.subplots(figsize=(8, 5), layout="constrained")
    f = curve.omega / (2 * np.pi)
    amplitude = curve.amplitude
    known = curve.stability_known
    for mask, style, label in (
        (known & curve.stable, "-", "stable (exact orbit)"),
        (known & ~curve.stable, "--", "unstable (exact orbit)"),
        (~known, ":", "stability not solved"),
    ):
        if mask.any():
            # break the line where the class changes, so each stretch is drawn apart
            axis.plot(f, np.where(mask, amplitude, np.nan), style, color="C0", label=label)
    if known.any():
        axis.plot(
            f[known],
            curve.exact_amplitude[known],
            ".",
            color="C1",
            ms=3,
            label="exact orbit, max |x|",
        )
    if curve.fold_omega.size:
        axis.plot(curve.fold_omega / (2 * np.pi), curve.fold_amplitude, "kx", ms=8, label="fold")
    axis.set_xlabel("frequency (Hz)")
    axis.set_ylabel("max |x| (m)")
    axis.legend()
    balance = curve.balance
    drive = (
        f"F0 = {balance.force_amplitude:g} N"
        if balance.excitation == "force"
        else f"Y0 = {balance.base_amplitude:g} m"
    )
    axis.set_title(
        title
        or f"fricdamp {curve.version}: response curve by continuation, H = {balance.harmonics}, "
        f"{drive}"
    )
    return figure


def plot_basin_check(check, *, title: str | None = None):
    """A basin check: per perturbation size (log axis) and direction, a marker per outcome
    (filled: returned; half: nearby, a neighbour in the orbit's family; open: another
    orbit; x: irregular or failed) (matplotlib Figure)."""
    import numpy as np

    plt = _pyplot()
    figure, axis = plt.subplots(figsize=(7, 3.5), layout="constrained")
    styles = {
        "returned": dict(marker="o", fillstyle="full"),
        "nearby": dict(marker="o", fillstyle="left"),
        "elsewhere": dict(marker="o", fillstyle="none"),
        "irregular": dict(marker="x"),
        "failed": dict(marker="x"),
    }
    for outcome, style in styles.items():
        rows, columns = np.nonzero(check.outcome == outcome)
        if rows.size:
            axis.semilogx(
                check.sizes[rows],
                columns,
                linestyle="none",
                color="C0" if outcome in ("returned", "nearby") else "C3",
                ms=9,
                label=outcome,
                **style,
            )
    axis.set_yticks(range(len(check.directions)), check.directions)
    axis.set_ylim(-0.7, len(check.directions) - 0.3)
    axis.set_xlabel("perturbation size (relative to max |x|)")
    axis.set_ylabel("perturbed")
    axis.legend(loc="upper left", fontsize=8)
    axis.set_title(
        title
        or f"basin check at {check.omega / (2 * np.pi):.4g} Hz: returned up to "
        f"{check.largest_returning_size:g}, stayed up to {check.largest_staying_size:g}"
    )
    return figure


def plot_nonlinear_mode(mode, *, title: str | None = None):
    """A nonlinear mode's natural frequency (Hz) and damping ratio against its modal
    amplitude (log); amplitudes whose residual stayed above the tolerance crossed."""
    import numpy as np

    plt = _pyplot()
    figure, axes = plt.subplots(2, 1, sharex=True, figsize=(8, 6), layout="constrained")
    q = mode.modal_amplitude
    axes[0].semilogx(q, mode.frequency / (2 * np.pi), label=f"H = {mode.harmonics}")
    for value, style, label in (
        (mode.linear_frequency, "--", "dampers stuck"),
        (mode.free_frequency, ":", "dampers free"),
    ):
        axes[0].axhline(value / (2 * np.pi), color="k", lw=1, ls=style, label=label)
    axes[1].semilogx(q, mode.damping_ratio)
    bad = ~mode.converged
    if bad.any():
        axes[0].semilogx(q[bad], mode.frequency[bad] / (2 * np.pi), "rx", label="not converged")
        axes[1].semilogx(q[bad], mode.damping_ratio[bad], "rx")
    axes[0].set_ylabel("natural frequency (Hz)")
    axes[1].set_ylabel("damping ratio (1)")
    axes[1].set_xlabel("modal amplitude q (m kg^0.5)")
    axes[0].legend()
    for axis in axes:
        axis.grid(True, which="both", alpha=0.3)
    axes[0].set_title(title or f"fricdamp {mode.version}: mode {mode.mode} against amplitude")
    return figure


def plot_loop(loop, *, normalised: bool = True, axis=None, label: str | None = None):
    """A hysteresis loop; normalised u/U against f/(kt U) when kt is known."""
    plt = _pyplot()
    if axis is None:
        figure, axis = plt.subplots(figsize=(5.5, 4.5), layout="constrained")
    else:
        figure = axis.figure
    if normalised and loop.tangential_stiffness is not None:
        axis.plot(loop.normalised_deformation, loop.normalised_force, label=label)
        axis.set_xlabel("u / U")
        axis.set_ylabel("f / (kt U)")
    else:
        axis.plot(loop.deformation, loop.force, label=label)
        axis.set_xlabel("deformation u (m)")
        axis.set_ylabel("friction force f (N)")
    if label:
        axis.legend()
    axis.grid(True, alpha=0.3)
    return figure


def plot_free_decay(fit, *, ax=None):
    """Measured free decay with the fitted viscous + Coulomb model; returns the Figure."""
    figure, ax = _axes(ax, (7, 4))
    ax.plot(fit.time, fit.displacement, ".", markersize=2, color="0.4", label="measured")
    ax.plot(
        fit.time,
        fit.fitted,
        color="C3",
        label=f"fit: zeta = {fit.damping_ratio:.4f}, wn = {fit.natural_frequency:.3f} rad/s",
    )
    ax.set_xlabel("time (s)")
    ax.set_ylabel("displacement (m or rad)")
    ax.legend()
    ax.grid(True, alpha=0.3)
    return figure


def plot_friction_line(fit, *, ax=None):
    """Friction against normal force with the fitted line; returns the Figure."""
    import numpy as np

    figure, ax = _axes(ax, (6, 4))
    ax.plot(fit.normal_force, fit.friction, "o", label="measured")
    grid = np.linspace(0.0, float(np.max(fit.normal_force)) * 1.1, 50)
    ax.plot(
        grid,
        fit.coefficient * grid + fit.intercept,
        label=f"fit: slope {fit.coefficient:.4g}, intercept {fit.intercept:.3g}, "
        f"R^2 {fit.r_squared:.4f}",
    )
    ax.set_xlabel("normal force (N)")
    ax.set_ylabel("friction (N or N m)")
    ax.legend()
    ax.grid(True, alpha=0.3)
    return figure


def plot_jenkins_loop(fit, *, ax=None):
    """Measured force-displacement loop with the fitted Jenkins element; returns the Figure."""
    figure, ax = _axes(ax, (6, 4.5))
    ax.plot(fit.displacement, fit.force, ".", markersize=2, color="0.4", label="measured")
    ax.plot(
        fit.displacement,
        fit.fitted,
        color="C3",
        lw=1,
        label=f"fit: Fs = {fit.slip_force:.4g} N, kt = {fit.tangential_stiffness:.4g} N/m",
    )
    ax.set_xlabel("displacement (m)")
    ax.set_ylabel("force (N)")
    ax.legend()
    ax.grid(True, alpha=0.3)
    return figure


def plot_receptance_fit(fit):
    """Measured receptance or transmissibility (points used and left out) with the 1-DOF
    fit (a ReceptanceFit or TransmissibilityFit); returns the Figure."""
    import numpy as np

    plt = _pyplot()
    figure, axes = plt.subplots(2, 1, sharex=True, figsize=(7, 6), layout="constrained")
    model = fit.model(fit.omega)
    measured = getattr(fit, "receptance", None)
    if measured is None:
        measured = fit.transmissibility
        text = f"fit: wn = {fit.natural_frequency:.4g} rad/s, zeta = {fit.damping_ratio:.4g}"
        ylabel = "|X / Y|"
    else:
        text = (
            f"fit: m = {fit.mass:.4g} kg, k = {fit.stiffness:.4g} N/m, c = {fit.damping:.4g} N s/m"
        )
        ylabel = "|X / F| (m/N)"
    for mask, style, label in ((fit.used, "o", "used"), (~fit.used, "x", "left out")):
        if mask.any():
            axes[0].semilogy(fit.omega[mask], np.abs(measured[mask]), style, ms=3, label=label)
            axes[1].plot(fit.omega[mask], np.degrees(np.angle(measured[mask])), style, ms=3)
    axes[0].semilogy(fit.omega, np.abs(model), color="C3", label=text)
    axes[1].plot(fit.omega, np.degrees(np.angle(model)), color="C3")
    axes[0].set_ylabel(ylabel)
    axes[1].set_ylabel("phase (deg)")
    axes[1].set_xlabel("omega (rad/s)")
    axes[0].legend(fontsize=8)
    for axis in axes:
        axis.grid(True, which="both", alpha=0.3)
    return figure


def plot_comparisons(comparisons, *, ax=None):
    """Measured (points) against simulated (lines) receptances, one colour per curve, with
    each curve's RMS error in the legend (Coelho et al. Fig. 8 style); returns the Figure."""
    import numpy as np

    figure, ax = _axes(ax, (7, 5))
    for index, item in enumerate(comparisons):
        colour = f"C{index}"
        ax.semilogy(item.omega, np.abs(item.measured), "o", ms=3, color=colour)
        ax.semilogy(
            item.omega,
            np.abs(item.simulated),
            "-",
            color=colour,
            label=f"{item.label}: RMS error {item.rms_error_db:.2f} dB",
        )
    ax.set_xlabel("omega (rad/s)")
    ax.set_ylabel("|X / F| (m/N)")
    ax.set_title("measured (points) against simulated (lines)", fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    return figure


def plot_time_history_comparison(comparisons):
    """Measured against simulated time history (top) and their difference (bottom), with the
    normalised RMS error in the title; several comparisons (a joint fit's records) side by
    side, a column each. Returns the Figure."""
    plt = _pyplot()
    if isinstance(comparisons, (list, tuple)):
        comparisons = list(comparisons)
    else:
        comparisons = [comparisons]
    columns = len(comparisons)
    figure, axes = plt.subplots(
        2,
        columns,
        sharex="col",
        figsize=(8 if columns == 1 else 5.5 * columns, 5.5),
        layout="constrained",
        height_ratios=(2, 1),
        squeeze=False,
    )
    for column, comparison in enumerate(comparisons):
        top, bottom = axes[0, column], axes[1, column]
        symbol = f"{comparison.quantity} ({comparison.unit})"
        top.plot(comparison.time, comparison.measured, color="0.3", lw=1.0, label="measured")
        top.plot(
            comparison.time, comparison.simulated, color="C0", lw=1.0, ls="--", label="simulated"
        )
        top.set_ylabel(symbol)
        top.legend(fontsize=8, loc="upper right")
        bottom.plot(comparison.time, comparison.simulated - comparison.measured, color="C3", lw=0.8)
        bottom.set_ylabel(f"simulated - measured ({comparison.unit})")
        bottom.set_xlabel("time (s)")
        label = f"{comparison.label}: " if comparison.label else ""
        separator = ", " if columns == 1 else "\n"
        top.set_title(
            f"{label}RMS error {comparison.normalised_rms_error:.2%} of the measured RMS"
            f"{separator}correlation {comparison.correlation:.4f}",
            fontsize=10,
        )
        for axis in (top, bottom):
            axis.grid(True, alpha=0.3)
    return figure


def plot_optimisation(optimisation):
    """An optimisation: its metric per evaluation (the scan grey, the search blue,
    infeasible ones as crosses, the best so far as a line) and the best sweep's response
    (a suite's search: the metric per record at the best); returns the Figure."""
    import numpy as np

    plt = _pyplot()
    figure, (search, response) = plt.subplots(1, 2, figsize=(11, 4.2), layout="constrained")
    values = optimisation.metric_values
    index = np.arange(values.size)
    feasible = optimisation.feasible
    scanned = index < optimisation.scanned
    for mask, colour, label in ((scanned, "0.55", "scan"), (~scanned, "C0", "search")):
        search.plot(
            index[mask & feasible], values[mask & feasible], "o", ms=4, color=colour, label=label
        )
    search.plot(index[~feasible], values[~feasible], "x", color="C3", label="infeasible")
    worst = -np.inf if optimisation.maximise else np.inf  # an infeasible one is never best
    scores = np.where(feasible, values, worst)
    best = np.maximum.accumulate(scores) if optimisation.maximise else np.minimum.accumulate(scores)
    search.step(
        index,
        np.where(np.isfinite(best), best, np.nan),
        where="post",
        color="k",
        lw=1.0,
        label="best so far",
    )
    search.set_xlabel("evaluation")
    search.set_ylabel(optimisation.metric)
    search.legend(fontsize=8)
    sweep = optimisation.sweep
    best_text = ", ".join(f"{k} = {v:.4g}" for k, v in optimisation.best.items())
    response.set_title(f"best: {best_text}", fontsize=9)
    if sweep is None and optimisation.records is None:  # a function's: where it looked
        points = optimisation.evaluations
        feasible = optimisation.feasible
        if points.shape[1] == 1:
            response.semilogx(points[feasible, 0], values[feasible], "o", ms=4, color="C0")
            response.set_xlabel(optimisation.names[0])
            response.set_ylabel(optimisation.metric)
        else:
            shown = response.scatter(
                points[feasible, 0], points[feasible, 1], c=values[feasible], s=18
            )
            response.plot(points[~feasible, 0], points[~feasible, 1], "x", color="C3")
            response.set_xscale("log")
            response.set_yscale("log")
            response.set_xlabel(optimisation.names[0])
            response.set_ylabel(optimisation.names[1])
            figure.colorbar(shown, ax=response, label=optimisation.metric)
        best = [optimisation.best[n] for n in optimisation.names[:2]]
        if len(best) == 2:
            response.plot(*best, "*", ms=14, color="k")
        response.grid(True, which="both", alpha=0.3)
        search.grid(True, alpha=0.3)
        return figure
    if sweep is None:  # a suite of records: the metric per record at the best
        per_record = optimisation.records[optimisation.metric]
        response.bar(range(len(per_record)), list(per_record.values()), color="C0")
        response.set_xticks(range(len(per_record)), list(per_record), rotation=30, fontsize=8)
        response.set_ylabel(f"{optimisation.metric} at the best")
        for axis in (search, response):
            axis.grid(True, alpha=0.3)
        return figure
    if optimisation.reference is not None:
        free = optimisation.reference
        response.semilogy(
            free.omega,
            np.abs(free.frequency_response),
            "--",
            color="0.5",
            label="free damper (N = 0)",
        )
    response.semilogy(sweep.omega, np.abs(sweep.frequency_response), color="C0", label="best")
    response.legend(fontsize=8)
    kind = "receptance (m/N)" if sweep.excitation == "force" else "transmissibility"
    response.set_xlabel("omega (rad/s)")
    response.set_ylabel(f"|{kind}|")
    for axis in (search, response):
        axis.grid(True, which="both", alpha=0.3)
    return figure


def plot_frf_estimate(estimate):
    """H1 magnitude and coherence against frequency; returns the Figure."""
    import numpy as np

    plt = _pyplot()
    figure, axes = plt.subplots(2, 1, sharex=True, figsize=(7, 5.5), layout="constrained")
    axes[0].semilogy(estimate.frequency, np.abs(estimate.receptance))
    axes[0].set_ylabel("|H1| (m/N)")
    axes[1].plot(estimate.frequency, estimate.coherence)
    axes[1].set_ylim(0, 1.05)
    axes[1].set_ylabel("coherence")
    axes[1].set_xlabel("frequency (Hz)")
    axes[0].set_title(f"H1 estimate ({estimate.segments} segments)", fontsize=10)
    for axis in axes:
        axis.grid(True, which="both", alpha=0.3)
    return figure


def _metric_label(study, metric: str) -> str:
    import dataclasses

    units = {f.name: f.metadata["unit"] for f in dataclasses.fields(study)}
    if metric not in study.metrics:
        from ..errors import ParameterError

        raise ParameterError(f"metric must be one of {study.metrics}, got {metric!r}")
    name = metric.replace("_", " ")
    if hasattr(study, "records"):
        name = f"mean {name} over {len(study.records)} records"
    return f"{name} ({units[metric]})" if units[metric] not in ("", "1") else name


def _numeric(values) -> bool:
    return all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)


def _hashable(values):
    """A study's values (an object array) with lists and arrays as their text, so they can
    label and index an axis."""
    import numpy as np

    out = np.empty(values.shape, dtype=object)
    for index, value in np.ndenumerate(values):
        out[index] = value if isinstance(value, (str, bool, int, float)) else str(value)
    return out


def _grid_axis(axis, values, which: str) -> list:
    """Positions for a key's values on a categorical axis (ticks labelled); the values in
    their grid order."""
    unique = list(dict.fromkeys(values.tolist()))
    ticks = range(len(unique))
    labels = [f"{v:g}" if _numeric([v]) else str(v) for v in unique]
    (axis.set_xticks if which == "x" else axis.set_yticks)(ticks, labels)
    return unique


def plot_study(study, metric: str = "peak_reduction", *, title: str | None = None):
    """A ParameterStudy's (or TimeHistoryStudy's: the mean over its suite) metric over its
    grid: against the key for one key (log axis where
    the values are positive and span a factor 20), a map over two (each cell labelled with
    the value and the frequencies with a periodic orbit), curves against the first key, one
    per combination of the others, for more. A sample (combinations that are not a full
    grid): the first two keys as a scatter coloured by the metric, or the metric against
    the first key as points."""
    import numpy as np

    plt = _pyplot()
    label = _metric_label(study, metric)
    metric_values = np.asarray(study.metric_values(metric), dtype=float)
    names, values = study.names, _hashable(study.values)
    if not names:
        from ..errors import ParameterError

        raise ParameterError("the study has no grid (one combination): nothing to plot over")
    rows_of_values = [tuple(row) for row in values.tolist()]
    distinct = [len(set(column)) for column in zip(*rows_of_values, strict=True)]
    # a full grid: every combination of the keys' values, each once
    grid = len(set(rows_of_values)) == len(rows_of_values) == int(np.prod(distinct))
    if not grid and len(names) >= 2 and all(_numeric(values[:, j].tolist()) for j in (0, 1)):
        # a sample (a list of combinations): the first two keys as a scatter, coloured
        figure, axis = plt.subplots(figsize=(7.5, 4.8), layout="constrained")
        x, y = values[:, 0].astype(float), values[:, 1].astype(float)
        points = axis.scatter(x, y, c=metric_values, cmap="viridis", s=24)
        for which, data in (("x", x), ("y", y)):
            if np.all(data > 0) and data.max() >= 20 * data.min():
                (axis.set_xscale if which == "x" else axis.set_yscale)("log")
        axis.set_xlabel(names[0])
        axis.set_ylabel(names[1])
        figure.colorbar(points, ax=axis, label=label)
        axis.grid(True, alpha=0.3)
    elif len(names) == 2 and grid:
        figure, axis = plt.subplots(figsize=(7.5, 4.8), layout="constrained")
        columns = _grid_axis(axis, values[:, 1], "x")
        rows = _grid_axis(axis, values[:, 0], "y")
        table = np.full((len(rows), len(columns)), np.nan)
        for k in range(len(metric_values)):
            i, j = rows.index(values[k, 0]), columns.index(values[k, 1])
            table[i, j] = metric_values[k]
        image = axis.imshow(table, origin="lower", cmap="viridis", aspect="auto")
        finite = table[np.isfinite(table)]
        middle = 0.5 * (finite.min() + finite.max()) if finite.size else 0.0
        for k in range(len(metric_values)):
            i, j = rows.index(values[k, 0]), columns.index(values[k, 1])
            colour = "k" if np.isfinite(table[i, j]) and table[i, j] > middle else "w"
            axis.text(
                j,
                i,
                f"{metric_values[k]:.3g}" + _cell_note(study, k),
                ha="center",
                va="center",
                color=colour,
                fontsize=8,
            )
        axis.set_xlabel(names[1])
        axis.set_ylabel(names[0])
        figure.colorbar(image, ax=axis, label=label)
    else:
        figure, axis = plt.subplots(figsize=(7.5, 4.5), layout="constrained")
        first = values[:, 0]
        numeric = _numeric(first.tolist())
        if numeric:
            x = first.astype(float)
            if np.all(x > 0) and x.max() >= 20 * x.min():
                axis.set_xscale("log")
        else:
            unique = _grid_axis(axis, first, "x")
            x = np.array([unique.index(v) for v in first], dtype=float)
        groups: dict = {}
        for k in np.argsort(x, kind="stable"):
            key = tuple(values[k, 1:].tolist()) if grid else ()
            groups.setdefault(key, []).append(int(k))
        for key, members in groups.items():
            text = ", ".join(
                f"{n} = {v:g}" if _numeric([v]) else f"{n} = {v}"
                for n, v in zip(names[1:], key, strict=True)
            )
            # categories (strings) and samples as points, a grid's numbers as curves
            style = "o-" if numeric and grid else "o"
            axis.plot(x[members], metric_values[members], style, label=text or None)
        if len(groups) > 1:
            axis.legend(fontsize=8)
        axis.set_xlabel(names[0])
        axis.set_ylabel(label)
        axis.grid(True, alpha=0.3)
    runs = (
        f"{len(metric_values)} sweeps"
        if hasattr(study, "omega")
        else f"{len(metric_values)} combinations x {len(study.records)} records (means)"
    )
    axis.set_title(title or f"fricdamp {study.version}: parameter study, {runs}")
    return figure


def _cell_note(study, k: int) -> str:
    """A grid cell's second line: a sweep study's periodic frequencies; nothing else."""
    if hasattr(study, "converged") and hasattr(study, "omega"):
        return f"\n{int(study.converged[k])}/{study.omega.size} periodic"
    return ""


def plot_study_receptances(study, *, title: str | None = None):
    """|receptance| (|transmissibility| in a base-motion study) against frequency for every
    combination of a ParameterStudy, with the free damper's (N = 0) dashed; the legend names
    each combination's values (up to 12; colours only beyond)."""
    import numpy as np

    plt = _pyplot()
    figure, axis = plt.subplots(figsize=(8, 5), layout="constrained")
    f = study.omega / (2 * np.pi)
    shown = set()
    for reference in study.references:
        if id(reference) in shown:
            continue
        shown.add(id(reference))
        axis.semilogy(
            f,
            np.abs(reference.frequency_response),
            "--",
            color="0.5",
            label="free damper (N = 0)" if len(shown) == 1 else None,
        )
    colours = plt.get_cmap("viridis")(np.linspace(0.0, 0.9, len(study.sweeps)))
    for k, sweep in enumerate(study.sweeps):
        text = ", ".join(
            f"{n} = {v:g}" if _numeric([v]) else f"{n} = {v}"
            for n, v in zip(study.names, _hashable(study.values)[k], strict=True)
        )
        axis.semilogy(
            f,
            np.abs(sweep.frequency_response),
            color=colours[k],
            label=text if len(study.sweeps) <= 12 else None,
        )
    axis.set_xlabel("frequency (Hz)")
    name, unit = ("receptance", "m/N") if study.excitation == "force" else ("transmissibility", "1")
    axis.set_ylabel(f"|{name}| ({unit})")
    axis.legend(fontsize=7)
    axis.grid(True, which="both", alpha=0.3)
    axis.set_title(
        title or f"fricdamp {study.version}: {len(study.sweeps)} sweeps of a parameter study"
    )
    return figure
