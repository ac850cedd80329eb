"""Every identification record draws itself: data and model both on the figure."""

import matplotlib
import numpy as np

from fricdamp import identify

matplotlib.use("Agg")


def _lines(figure):
    return sum(len(axis.get_lines()) for axis in figure.axes)


def test_fit_records_plot_data_and_model():
    import matplotlib.pyplot as plt

    time = np.linspace(0, 3, 3000)
    decay = identify.coulomb_viscous_decay(time, 0.0, 0.35, 16.3, 0.1, 0.003)
    figures = [
        identify.free_decay(time, decay).plot(),
        identify.friction_line([10.0, 20.0, 30.0], [0.1, 0.2, 0.31]).plot(),
    ]
    x = 1e-3 * np.sin(np.linspace(0, 6 * np.pi, 600))
    force = identify.jenkins_response(x, 2.0, 5e3, 0.0)
    figures.append(identify.jenkins_loop(x, force).plot())
    omega = np.linspace(100, 200, 50)
    h = 1 / (2.5e4 - omega**2 + 3j * omega)
    figures.append(identify.receptance(omega, h, exclude=[(190, 200)]).plot())
    figures.append(identify.compare_receptance(omega, h, omega, 1.1 * h, label="x").plot())
    t = np.arange(0, 20, 1e-3)
    f = np.random.default_rng(0).normal(size=t.size)
    figures.append(identify.h1(t, f, np.convolve(f, [0.5, 0.5], "same"), segment_duration=1).plot())
    for figure in figures:
        assert _lines(figure) >= 2
        plt.close(figure)
