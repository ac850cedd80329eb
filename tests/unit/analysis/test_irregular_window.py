"""Points without a periodic orbit: the record describes a window of the irregular response.

Case B (the smart spring) on the study's placeholder rig wanders without a periodic orbit
near resonance (1.02 omega_n: the change from cycle to cycle stays at a few per cent). The
checks run the window again with the engine's plain simulation from the state marching
ended on and compute its statistics with numpy (the mean first harmonic by an FFT per
period), not with steady_state's own code.
"""

import numpy as np
import pytest

import fricdamp as fd
from fricdamp.analysis import hysteresis_loop
from fricdamp.errors import ParameterError
from fricdamp.sim.engine import prepare
from fricdamp.studies.coelho2014 import Rig, laws

RIG = Rig()
LAW = laws(RIG)["case B"]
WN = RIG.natural_frequency
STEPS = 100


def _excitation(ratio):
    return fd.Harmonic(RIG.force_amplitude, ratio * WN)


@pytest.fixture(scope="module")
def irregular():
    ss = fd.steady_state(
        RIG.plant, RIG.contact, LAW, _excitation(1.02), window_periods=30, stagnation_periods=60
    )
    assert not ss.converged and ss.solver == "marching"
    return ss


def test_the_window_is_the_response_after_marching_ended(irregular):
    period = 2 * np.pi / (1.02 * WN)
    window = prepare(
        RIG.plant, RIG.contact, LAW, _excitation(1.02), dt=period / STEPS, duration=30 * period
    )
    x0, v0, slider, law_state = irregular.state["state"]
    again = window.run(x0, v0, slider_position=slider, law_state=law_state)
    assert irregular.orbit_periods == 30 and irregular.order == 1
    assert irregular.orbit.time.size == 30 * STEPS + 1
    np.testing.assert_array_equal(irregular.orbit.displacement, again.displacement)
    x = again.displacement
    assert irregular.amplitude[0] == np.max(np.abs(x))
    # the first harmonic of each period (FFT bin 1, phase from its start time), averaged
    periods = x[:-1].reshape(30, STEPS)
    starts = np.arange(30) * period
    per_period = 2 * np.fft.fft(periods, axis=1)[:, 1] / STEPS
    per_period *= np.exp(-1j * 1.02 * WN * starts)
    mean = per_period.mean()
    assert abs(irregular.first_harmonic[0] - mean) <= 1e-12 * abs(mean)
    assert irregular.receptance[0] == pytest.approx(mean / RIG.force_amplitude, rel=1e-12)
    # the response does wander: the periods' first harmonics differ by more than rounding
    assert np.ptp(np.abs(per_period)) > 1e-3 * np.abs(mean)
    # the energy and the stops are means per forcing period
    dissipated = again.friction_dissipation
    assert irregular.energy_per_cycle[0] == pytest.approx(
        (dissipated[-1] - dissipated[0]) / 30, rel=1e-12
    )
    assert irregular.stops_per_cycle[0] == again.statistics.stick_events[0] / 30
    # and the hysteresis loop of the result is the window's last cycle
    loop = hysteresis_loop(irregular)
    assert loop.deformation.size == STEPS + 1
    np.testing.assert_array_equal(loop.deformation, again.deformation[-STEPS - 1 :])


def test_without_a_window_the_last_period_is_described():
    ss = fd.steady_state(
        RIG.plant, RIG.contact, LAW, _excitation(1.02), window_periods=0, stagnation_periods=60
    )
    assert not ss.converged and ss.orbit_periods == 1 and ss.orbit.time.size == STEPS + 1


def test_a_periodic_orbit_is_recorded_over_its_own_periods():
    # case B's three-period orbit (marching from rest, see test_subharmonic): the record is
    # the orbit, and the energy and stops are per forcing period (a third of the orbit's)
    ss = fd.steady_state(RIG.plant, RIG.contact, LAW, _excitation(0.808), solver="marching")
    assert ss.converged and ss.order == 3 and ss.orbit_periods == 3
    assert ss.orbit.time.size == 3 * STEPS + 1
    dissipated = ss.orbit.friction_dissipation
    assert ss.energy_per_cycle[0] == pytest.approx((dissipated[-1] - dissipated[0]) / 3)
    assert hysteresis_loop(ss).energy == pytest.approx(3 * ss.energy_per_cycle[0], rel=1e-12)
    assert ss.stops_per_cycle[0] == ss.orbit.statistics.stick_events[0] / 3


def test_a_sweep_reports_the_window_and_says_so():
    omegas = np.array([1.0, 1.02]) * WN
    sweep = fd.frequency_sweep(
        RIG.plant,
        RIG.contact,
        LAW,
        omegas,
        force_amplitude=RIG.force_amplitude,
        jobs=1,
        progress=False,
        stagnation_periods=60,
        window_periods=10,
    )
    assert not sweep.converged.any()
    assert all("the 10 periods after" in error for error in sweep.errors)
    single = fd.steady_state(
        RIG.plant,
        RIG.contact,
        LAW,
        _excitation(1.0),
        stagnation_periods=60,
        window_periods=10,
    )
    assert sweep.amplitude[0] == single.amplitude[0]
    assert sweep.energy_per_cycle[0] == pytest.approx(single.energy_per_cycle[0], rel=1e-15)
    friction = single.orbit.friction_force
    assert sweep.friction_force_max[0] == np.max(np.abs(friction))


@pytest.mark.parametrize("bad", [-1, 2.5, True, "20"])
def test_window_periods_must_be_a_whole_number(bad):
    with pytest.raises(ParameterError, match="window_periods"):
        fd.steady_state(RIG.plant, RIG.contact, LAW, _excitation(1.0), window_periods=bad)


def test_a_subharmonic_loop_reports_per_period_ratios():
    # the three-period orbit's loop spans three forcing periods: its energy is theirs, the
    # energy ratio and the equivalent damping ratio are per forcing period
    ss = fd.steady_state(RIG.plant, RIG.contact, LAW, _excitation(0.808), solver="marching")
    loop = hysteresis_loop(ss)
    assert ss.order == 3 and loop.periods == 3
    kt = RIG.contact.tangential_stiffness
    assert loop.energy_ratio == pytest.approx(ss.energy_per_cycle[0] / (kt * loop.amplitude**2))
    zeta = ss.energy_per_cycle[0] / (4 * np.pi * 0.5 * RIG.stiffness * loop.amplitude**2)
    assert loop.equivalent_damping_ratio(RIG.stiffness) == pytest.approx(zeta)


def test_a_checkpoint_written_before_the_window_is_refused(tmp_path):
    # its points without a periodic orbit describe one cycle, not a window: not mixed in
    import json

    omegas = np.array([1.3, 1.4]) * WN
    options = dict(force_amplitude=1.0, jobs=1, progress=False, checkpoint=tmp_path)
    first = fd.frequency_sweep(RIG.plant, RIG.contact, LAW, omegas, **options)
    again = fd.frequency_sweep(RIG.plant, RIG.contact, LAW, omegas, **options)
    np.testing.assert_array_equal(first.amplitude, again.amplitude)  # resumed as written
    manifest = tmp_path / "sweep.json"
    older = json.loads(manifest.read_text())
    del older["point_format"]
    manifest.write_text(json.dumps(older))
    with pytest.raises(ParameterError, match="point_format"):
        fd.frequency_sweep(RIG.plant, RIG.contact, LAW, omegas, **options)
