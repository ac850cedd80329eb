"""Base (support) excitation: transmissibility sweeps against closed forms.

With the support moving as y = Y cos(omega t), a linear oscillator's absolute displacement
has the transmissibility T = (k + i c omega) / (k - m omega^2 + i c omega), and the
relative coordinate r = x - y of a Coulomb oscillator whose contact rides on the support
obeys m r'' + k r + F sign(r') = m Y omega^2 cos(omega t): Den Hartog's forced oscillator.
"""

import csv

import numpy as np
import pytest
from conftest import den_hartog_amplitude, linear_receptance

import fricdamp as fd
from fricdamp.errors import ParameterError

MASS, STIFFNESS = 1.0, 2.5e4
DAMPING = 2 * 0.02 * np.sqrt(STIFFNESS * MASS)
KT = 2 * STIFFNESS
WN = np.sqrt(STIFFNESS / MASS)
PLANT = fd.Oscillator(MASS, STIFFNESS, DAMPING)
OMEGAS = np.linspace(0.5, 2.2, 12) * WN
BASE = 1e-3  # m


def linear_transmissibility(mass, stiffness, damping, omega):
    """Closed-form X/Y of a linear 1-DOF oscillator on a moving support (absolute x)."""
    return (stiffness + 1j * damping * omega) * linear_receptance(mass, stiffness, damping, omega)


def sweep(law, omegas=OMEGAS, **options):
    return fd.frequency_sweep(
        PLANT,
        fd.Jenkins(0.2, KT),
        law,
        omegas,
        jobs=1,
        progress=False,
        **({"base_amplitude": BASE} | options),
    )


@pytest.mark.parametrize(
    ("normal_force", "stiffness"), [(0.0, STIFFNESS), (1e7, STIFFNESS + KT)], ids=["free", "stuck"]
)
def test_free_and_stuck_dampers_give_the_linear_transmissibility(normal_force, stiffness):
    result = sweep(fd.laws.Passive(normal_force))
    expected = linear_transmissibility(MASS, stiffness, DAMPING, OMEGAS)
    assert result.excitation == "base" and result.converged.all()
    np.testing.assert_allclose(result.transmissibility, expected, rtol=1e-8)
    np.testing.assert_allclose(result.frequency_response, expected, rtol=1e-8)
    np.testing.assert_allclose(result.phase, np.angle(expected), atol=1e-8)
    # a harmonic response's largest |x| over 100 samples a period: within cos(pi / 100) of
    # its amplitude
    exact = BASE * np.abs(expected)
    assert np.all(result.amplitude <= exact * (1 + 1e-9))
    assert np.all(result.amplitude >= exact * np.cos(np.pi / 100))
    # a harmonic absolute motion accelerates by omega^2 its amplitude
    acceleration = OMEGAS**2 * exact
    assert np.all(result.acceleration_max <= acceleration * (1 + 1e-8))
    assert np.all(result.acceleration_max >= acceleration * np.cos(np.pi / 100))
    # the damper's stroke is the motion relative to the support: Y |T - 1|
    relative = BASE * np.abs(expected - 1.0)
    assert np.all(result.stroke <= relative * (1 + 1e-9))
    assert np.all(result.stroke >= relative * np.cos(np.pi / 100))
    assert np.isnan(result.receptance).all() and np.isnan(result.force_amplitude)
    assert result.base_amplitude == BASE


def test_coulomb_contact_on_the_support_follows_den_hartog_in_the_relative_coordinate():
    plant = fd.Oscillator(1.0, 1.0, 0.0)
    omega, friction = 0.8, 0.3
    amplitude = 1.0 / omega**2  # m Y omega^2 = 1 N, Den Hartog's F0
    ss = fd.steady_state(
        plant,
        fd.Coulomb(1.0),
        fd.laws.Passive(friction),
        fd.BaseMotion(amplitude, omega),
        steps_per_period=4000,
    )
    assert ss.converged and ss.stick_fraction[0] == 0.0
    support = amplitude * np.cos(omega * ss.orbit.time)
    relative = ss.orbit.displacement - support
    assert np.max(np.abs(relative)) == pytest.approx(
        den_hartog_amplitude(1.0, friction, 1.0, omega), rel=1e-6
    )
    assert np.isnan(ss.receptance).all()


def test_the_phase_of_the_input_does_not_change_the_ratio():
    omega = 1.3 * WN
    law, contact = fd.laws.Passive(0.0), fd.Jenkins(0.2, KT)
    moved = fd.steady_state(PLANT, contact, law, fd.BaseMotion(BASE, omega, phase=0.9))
    forced = fd.steady_state(PLANT, contact, law, fd.Harmonic(2.0, omega, phase=-1.1))
    expected_t = linear_transmissibility(MASS, STIFFNESS, DAMPING, omega)
    expected_h = linear_receptance(MASS, STIFFNESS, DAMPING, omega)
    assert moved.transmissibility[0] == pytest.approx(expected_t, rel=1e-9)
    assert forced.receptance[0] == pytest.approx(expected_h, rel=1e-9)
    assert np.isnan(forced.transmissibility).all()


def test_case_a_transmissibility_does_not_depend_on_the_base_amplitude():
    # case A is homogeneous of degree one: x(3 Y) = 3 x(Y), so the ratio is the same
    omegas = np.linspace(0.8, 1.9, 6) * WN
    small = sweep(fd.laws.PeakOptimal(), omegas)
    large = sweep(fd.laws.PeakOptimal(), omegas, base_amplitude=3 * BASE)
    assert small.converged.all()
    np.testing.assert_allclose(large.transmissibility, small.transmissibility, rtol=1e-8)
    np.testing.assert_allclose(large.amplitude, 3 * small.amplitude, rtol=1e-8)
    # and the damper lowers the free structure's peak
    free = sweep(fd.laws.Passive(0.0), omegas)
    assert fd.analysis.peak_reduction(small, free) > 3.0


def test_bad_excitations_are_refused_before_anything_runs():
    law = fd.laws.Passive(0.0)
    with pytest.raises(ParameterError, match="exactly one of force_amplitude"):
        sweep(law, force_amplitude=1.0)
    with pytest.raises(ParameterError, match="exactly one of force_amplitude"):
        fd.frequency_sweep(PLANT, fd.Jenkins(0.2, KT), law, OMEGAS, progress=False)
    with pytest.raises(ParameterError, match="base_amplitude"):
        sweep(law, base_amplitude=-1e-3)
    with pytest.raises(ParameterError, match="force_amplitude must be non-zero"):
        fd.frequency_sweep(PLANT, fd.Jenkins(0.2, KT), law, OMEGAS, force_amplitude=0.0)
    with pytest.raises(ParameterError, match="excitation_dof"):
        sweep(law, excitation_dof=1)
    forced = fd.frequency_sweep(
        PLANT, fd.Jenkins(0.2, KT), law, OMEGAS[:2], force_amplitude=1.0, jobs=1, progress=False
    )
    with pytest.raises(ParameterError, match="one excitation"):
        fd.analysis.peak_reduction(sweep(law, OMEGAS[:2]), forced)


def test_a_base_sweep_saves_and_plots_its_transmissibility(tmp_path):
    result = sweep(fd.laws.Passive(0.5), OMEGAS[:3])
    (path,) = result.save(tmp_path / "base")
    rows = list(csv.DictReader(path.read_text().splitlines()))
    received = [
        complex(float(r["transmissibility_real [1]"]), float(r["transmissibility_imag [1]"]))
        for r in rows
    ]
    np.testing.assert_array_equal(received, result.transmissibility)
    assert not any("receptance" in name for name in rows[0])
    figure = result.plot()
    assert figure.axes[0].get_ylabel() == "|transmissibility| (1)"
    assert "base motion" in figure.axes[0].get_title()


def test_a_checkpoint_belongs_to_one_excitation_and_resumes(tmp_path):
    law = fd.laws.Passive(0.5)
    first = sweep(law, OMEGAS[:4], checkpoint=tmp_path / "points")
    stamps = {p: p.stat().st_mtime_ns for p in (tmp_path / "points").glob("*.npz")}
    assert len(stamps) == 4
    again = sweep(law, OMEGAS[:4], checkpoint=tmp_path / "points")  # read back, not rerun
    assert all(p.stat().st_mtime_ns == stamp for p, stamp in stamps.items())
    np.testing.assert_array_equal(again.transmissibility, first.transmissibility)
    np.testing.assert_array_equal(again.stroke, first.stroke)
    with pytest.raises(ParameterError, match=r"excitation\[0\] differs: 'base' there, 'force' now"):
        fd.frequency_sweep(
            PLANT,
            fd.Jenkins(0.2, KT),
            law,
            OMEGAS[:4],
            force_amplitude=1.0,
            jobs=1,
            progress=False,
            checkpoint=tmp_path / "points",
        )
