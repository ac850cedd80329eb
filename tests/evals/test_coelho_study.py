"""The Coelho et al. study runs end to end and writes its figures, tables and summary."""

import json
import math

import matplotlib
import numpy as np
import pytest

from fricdamp.analysis import harmonic_balance
from fricdamp.cli import main
from fricdamp.errors import SimulationError
from fricdamp.studies import coelho2014

matplotlib.use("Agg")


@pytest.mark.slow
def test_study_writes_everything_and_reports_the_claims(tmp_path):
    summary = coelho2014.run(tmp_path, n_frequencies=12, jobs=1, progress=False)
    for name in (
        "fig2_hysteresis.png",
        "fig6_receptance.png",
        "fig8_constant_normal_force.png",
        "receptance_cases.csv",
        "receptance_constant_normal_force.csv",
        "hysteresis_loops.csv",
        "response_curves_constant_normal_force.csv",
        "metrics.csv",
        "summary.json",
    ):
        assert (tmp_path / name).stat().st_size > 100, name
    saved = json.loads((tmp_path / "summary.json").read_text())
    assert saved["metrics"].keys() == summary["metrics"].keys()
    # what the reconstruction must show whatever the gains: case A beats the bare system at
    # resonance, and is exactly the optimum-gain Jenkins loop there
    assert summary["metrics"]["case A"]["reduction_at_wn_vs_passive"] > 10
    assert len(summary["paper_claims"]) == 5
    assert "placeholder" in saved["note"]
    # each law swept both ways (the linear N = 0 damper up only), the down sweep in the CSV
    laws = [name for name in summary["metrics"] if name != "passive N=0"]
    assert summary["sweep_directions"] == "both"
    assert list(saved["coexisting_responses"]) == laws == list(saved["sweep_convergence_down"])
    header = (tmp_path / "receptance_cases.csv").read_text().splitlines()[0]
    assert all(f"|H| {name} down (m/N)" in header for name in laws)
    assert "|H| passive N=0 down" not in header
    # the linear references' peaks are exact (closed forms), not the 12-point grid's
    rig = coelho2014.Rig()
    m, k, c = rig.plant.mass, rig.plant.stiffness, rig.plant.damping
    exact = {}
    for name, stiffness in (("passive N=0", k), ("stuck damper", k + 2 * k)):
        zeta = c / (2 * math.sqrt(stiffness * m))
        exact[name] = 1 / (2 * zeta * math.sqrt(1 - zeta**2) * stiffness)
        peak = saved["peaks"][name]
        assert peak["receptance_m_per_N"] == pytest.approx(exact[name], rel=1e-10)
        assert peak["largest_swept_m_per_N"] < peak["receptance_m_per_N"]
    passive = saved["metrics"]["passive N=0"]
    assert passive["peak_receptance_m_per_N"] == pytest.approx(exact["passive N=0"], rel=1e-10)
    assert passive["peak_reduction_vs_stuck_dB"] == pytest.approx(
        20 * math.log10(exact["stuck damper"] / exact["passive N=0"]), rel=1e-9
    )
    # Fig. 8's peaks (continuation, then a bounded search of exact orbits) against harmonic
    # balance with 15 harmonics (frequency domain, truncation ~1e-6): equal at the peak,
    # lower a per mille either side, and above every swept point
    assert list(saved["figure8_peaks"]) == ["0.1", "0.5", "2.0"]
    for ratio, peak in saved["figure8_peaks"].items():
        omega = peak["omega_over_wn"] * rig.natural_frequency
        balance = harmonic_balance(
            rig.plant,
            rig.contact,
            1.0 / float(ratio),
            omega * np.array([0.999, 1.0, 1.001]),
            force_amplitude=1.0,
            harmonics=15,
        )
        below, top, above = np.abs(balance.receptance)
        assert top == pytest.approx(peak["receptance_m_per_N"], rel=2e-5)
        assert below < top and above < top
        assert peak["largest_swept_m_per_N"] < peak["receptance_m_per_N"]
    curves = (tmp_path / "response_curves_constant_normal_force.csv").read_text().splitlines()
    assert curves[0].startswith("ratio,omega_rad_s") and len(curves) > 3 * 30
    for name in laws:
        largest = saved["peaks"][name]["receptance_m_per_N"]
        assert saved["metrics"][name]["peak_reduction_vs_passive_dB"] == pytest.approx(
            20 * math.log10(exact["passive N=0"] / largest), rel=1e-9
        )


@pytest.mark.slow
def test_study_can_sweep_up_only(tmp_path):
    with pytest.raises(ValueError, match="directions"):
        coelho2014.run(tmp_path, n_frequencies=4, directions="down")
    summary = coelho2014.run(tmp_path, n_frequencies=4, jobs=1, progress=False, directions="up")
    assert summary["coexisting_responses"] == {} and summary["sweep_convergence_down"] == {}
    assert " down (m/N)" not in (tmp_path / "receptance_cases.csv").read_text().splitlines()[0]


@pytest.mark.slow
def test_a_fig8_curve_the_continuation_cannot_start_falls_back_to_the_sweep(tmp_path, monkeypatch):
    traced = coelho2014.response_curve

    def failing(plant, contact, normal_force, *args, **kwargs):
        if normal_force == 2.0:  # F0/N = 0.5
            raise SimulationError("the balance did not converge at the start")
        return traced(plant, contact, normal_force, *args, **kwargs)

    monkeypatch.setattr(coelho2014, "response_curve", failing)
    summary = coelho2014.run(tmp_path, n_frequencies=6, jobs=1, progress=False, directions="up")
    status = summary["figure8_continuation"]
    assert status["0.5"].startswith("not traced: the balance did not converge")
    assert status["0.1"].startswith("left the range") and status["2.0"].startswith("left")
    peak = summary["figure8_peaks"]["0.5"]
    assert peak["method"].startswith("largest swept")
    assert peak["receptance_m_per_N"] == peak["largest_swept_m_per_N"]
    rows = (tmp_path / "response_curves_constant_normal_force.csv").read_text().splitlines()
    assert {row.split(",")[0] for row in rows[1:]} == {"0.1", "2.0"}
    assert (tmp_path / "fig8_constant_normal_force.png").stat().st_size > 1000


@pytest.mark.slow
def test_reproduce_command(tmp_path, capsys):
    assert (
        main(
            ["reproduce", "coelho2014", "--out", str(tmp_path), "--frequencies", "4", "--jobs", "1"]
        )
        == 0
    )
    assert "paper_claims" not in capsys.readouterr().err
    assert (tmp_path / "summary.json").exists()


@pytest.mark.slow
def test_figure8_ratio_can_be_read_either_way(tmp_path):
    import numpy as np

    with pytest.raises(ValueError, match="figure8_ratio"):
        coelho2014.run(tmp_path, n_frequencies=4, figure8_ratio="N/F0")
    coelho2014.run(tmp_path, n_frequencies=16, jobs=1, progress=False, figure8_ratio="muN/F0")
    header = (tmp_path / "receptance_constant_normal_force.csv").read_text().splitlines()[0]
    assert "muN/F0=2.0" in header
    data = np.loadtxt(tmp_path / "receptance_constant_normal_force.csv", delimiter=",", skiprows=1)
    # slip force mu N = 2 F0: where the stuck damper's spring force kt X stays below it the
    # damper never slips (stuck receptance exactly); near the stuck resonance it slips
    rig = coelho2014.Rig()
    omega = data[:, 0]
    kt = rig.contact.tangential_stiffness
    c = rig.plant.damping
    stuck = 1 / np.abs(rig.stiffness + kt - rig.mass * omega**2 + 1j * c * omega)
    spring_force = kt * stuck * rig.force_amplitude
    holds = spring_force < 2.0 * rig.force_amplitude
    slips = spring_force > 1.02 * 2.0 * rig.force_amplitude
    assert holds.sum() >= 8 and slips.sum() >= 2
    np.testing.assert_allclose(data[holds, 4], stuck[holds], rtol=1e-7)
    assert np.all(np.abs(data[slips, 4] / stuck[slips] - 1) > 1e-3)
    assert json.loads((tmp_path / "summary.json").read_text())["figure8_ratio"] == "muN/F0"


def test_a_rig_gives_the_same_plant_and_contact_objects_each_time():
    # the engine reuses packed matrices for the very same model objects, so a loop over
    # rig.plant must not build a new plant (and pack it again) on every read
    rig = coelho2014.Rig()
    assert rig.plant is rig.plant and rig.contact is rig.contact
    assert rig == coelho2014.Rig() and hash(rig) == hash(coelho2014.Rig())
