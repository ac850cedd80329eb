"""The VPDA study end to end on the simulated rig: the issue's targets, checked against the
desired values (not against numbers this code produced)."""

import json
import math

import pytest

from fricdamp.studies import laffranchi2010

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def summary(tmp_path_factory):
    out = tmp_path_factory.mktemp("laffranchi2010")
    result = laffranchi2010.run(
        out,
        damping_targets=(0.8, 4.0, 10.0),
        damping_ratio_targets=(0.2, 0.7),
        friction_normal_forces=(30.0, 60.0, 90.0),
        force_loop_frequencies=(2.0, 20.0, 100.0, 300.0),
    )
    result["_out"] = out
    return result


def test_files_are_written(summary):
    out = summary["_out"]
    for name in (
        "summary.json",
        "damping_regulation.csv",
        "free_response.csv",
        "fig4_5_friction.png",
        "fig6_free_response_identification.png",
        "fig9_damping_regulation.png",
        "fig10_free_response_damping_ratio.png",
        "force_loop.png",
        "force_loop.svg",
        "free_response_timeseries.npz",
    ):
        assert (out / name).stat().st_size > 0, name
    stored = json.loads((out / "summary.json").read_text())
    assert {"damping_regulation", "free_response", "sensorless"} <= set(stored)
    assert {"c_desired", "c_fitted", "force_saturated_fraction"} <= set(
        stored["damping_regulation"][0]
    )
    assert {"zeta_desired", "zeta_achieved", "rms_error_rad"} <= set(stored["free_response"][0])


def test_identification_recovers_table_1(summary):
    identification = summary["identification"]
    assert identification["damping_fit_viscous_coulomb"] == pytest.approx(0.12, rel=0.03)
    assert identification["friction_coefficient_fit_m"] == pytest.approx(3.3e-3, rel=0.02)
    # the bearing friction shows up as the line's intercept and the decay's Coulomb term
    assert identification["friction_line_intercept_N_m"] == pytest.approx(0.03, abs=0.005)
    assert identification["bearing_friction_fit_N_m"] == pytest.approx(0.03, abs=0.005)


def test_damping_regulation_within_10_percent_unless_saturated(summary):
    for row in summary["damping_regulation"]:
        if row["force_saturated_fraction"] < 0.01:
            assert row["c_fitted"] == pytest.approx(row["c_desired"], rel=0.10), row
    assert summary["damping_regulation"][-1]["force_saturated_fraction"] > 0.05  # 10 N m s/rad


def test_free_response_damping_ratio_within_10_percent(summary):
    for row in summary["free_response"]:
        assert row["zeta_achieved"] == pytest.approx(row["zeta_desired"], rel=0.10), row
        assert row["rms_error_rad"] < 0.01


def test_inner_force_loop_removes_the_hysteresis_error(summary):
    loop = summary["inner_force_loop"]
    assert loop["force_loop"]["steady_state_rms_error_percent"] < 0.5
    assert loop["sensorless"]["steady_state_rms_error_percent"] > 5.0  # open loop + hysteresis
    assert loop["force_loop"]["bandwidth_hz"] > 11.0
    assert math.isfinite(loop["force_loop"]["rise_time_10_90_s"])
