"""Figures are built from results and returned, never shown."""

import matplotlib
import numpy as np

import fricdamp as fd

matplotlib.use("Agg")


def test_time_response_figure_shades_stuck_intervals(tmp_path):
    result = fd.simulate(
        fd.Oscillator(1.0, 100.0, 0.0),
        fd.Coulomb(0.5),
        fd.laws.Passive(1.0),
        None,
        dt=0.01,
        duration=8.0,
        x0=0.2,
    )
    figure = result.plot()
    assert len(figure.axes) == 3
    # the mass stops, so the stuck interval is shaded on every axis
    assert all(len(axis.collections) >= 1 for axis in figure.axes)
    np.testing.assert_array_equal(figure.axes[0].lines[0].get_ydata(), result.displacement)
    path = tmp_path / "response.png"
    figure.savefig(path)
    assert path.stat().st_size > 1000
