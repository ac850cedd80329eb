"""Measurement readers: round trips through every format, and clear refusals."""

import math

import h5py
import numpy as np
import pytest
import pyuff
from conftest import peer_record

from fricdamp.errors import ParameterError
from fricdamp.identify import read_measurements, write_csv


def write(path, text):
    path.write_text(text)
    return path


def test_csv_round_trip_with_units_and_conversion(tmp_path):
    path = write(
        tmp_path / "decay.csv",
        "# synthesised example\n# rig: test\ntime [ms],displacement [mm],force [kN]\n"
        "0,1.5,0.002\n1,1.25,0.003\n2,1.0,0.004\n",
    )
    data = read_measurements(path, required=("time", "displacement"))
    np.testing.assert_allclose(data["time"], [0.0, 1e-3, 2e-3])
    np.testing.assert_allclose(data["displacement"], [1.5e-3, 1.25e-3, 1e-3])
    np.testing.assert_allclose(data["force"], [2.0, 3.0, 4.0])
    assert data.units == {"time": "s", "displacement": "m", "force": "N"}
    assert data.metadata["comments"] == ["synthesised example", "rig: test"]
    again = write_csv(tmp_path / "again.csv", data.columns, data.units)
    back = read_measurements(again)
    for name in data.columns:
        np.testing.assert_array_equal(back[name], data[name])


def test_csv_frf_gives_a_complex_receptance(tmp_path):
    omega = np.linspace(10, 20, 5)
    h = 1 / (100 - omega**2 + 1j * omega)
    path = write_csv(
        tmp_path / "frf.csv",
        {"omega": omega, "receptance": h},
        {"omega": "rad/s", "receptance": "m/N"},
    )
    data = read_measurements(path)
    np.testing.assert_allclose(data["receptance"], h, rtol=1e-15)


@pytest.mark.parametrize(
    "text, message",
    [
        ("time [s],displacement [m]\n0,1\n0,2\n", "repeated"),
        ("time [s],displacement [m]\n1,1\n0,2\n", "unsorted"),
        ("time [s],displacement [m]\n0,1\n1,nan\n", "non-finite"),
        ("time [s],displacement [m]\n0,1\n1\n", "line 3 has 1 values"),
        ("time [s],displacement [furlong]\n0,1\n1,2\n", "unknown unit"),
        ("time [s],wobble [m]\n0,1\n1,2\n", "unknown column"),
        ("time [m],displacement [m]\n0,1\n1,2\n", "must be a time"),
        ("time [s],displacement [m]\n0,1\n1,x\n", "not a number"),
        ("time [s],time [s]\n0,1\n1,2\n", "repeated column"),
        ("# only a comment\n", "no header"),
        ("time [s],displacement [m]\n0,1\n", "at least 2 rows"),
        ("time [s],receptance_real [m/N]\n0,1\n1,2\n", "both receptance_real"),
        ("time [s];displacement [m]\n0;1\n1;2\n", "separated by ';'.*export with commas"),
    ],
)
def test_malformed_csv_is_refused_with_the_reason(tmp_path, text, message):
    with pytest.raises(ParameterError, match=message):
        read_measurements(write(tmp_path / "bad.csv", text))


def test_missing_required_column_and_unknown_suffix(tmp_path):
    path = write(tmp_path / "ok.csv", "time [s],force [N]\n0,1\n1,2\n")
    with pytest.raises(ParameterError, match="missing column"):
        read_measurements(path, required=("time", "displacement"))
    with pytest.raises(ParameterError, match="unknown file type"):
        read_measurements(write(tmp_path / "data.xlsx", "x"))
    with pytest.raises(FileNotFoundError):
        read_measurements(tmp_path / "absent.csv")
    kept = read_measurements(
        write(tmp_path / "extra.csv", "time [s],strain\n0,1\n1,2\n"), allow_unknown=True
    )
    assert "strain" in kept


def test_hdf5_round_trip_including_a_complex_receptance(tmp_path):
    path = tmp_path / "frf.h5"
    frequency = np.linspace(1.0, 50.0, 20)
    h = 1 / (1e4 - (2 * np.pi * frequency) ** 2 + 3j * frequency)
    with h5py.File(path, "w") as handle:
        handle.attrs["rig"] = "synthesised"
        handle.create_dataset("frequency", data=frequency).attrs["unit"] = "Hz"
        handle.create_dataset("receptance", data=h).attrs["unit"] = "m/N"
    data = read_measurements(path)
    np.testing.assert_allclose(data["omega"], 2 * np.pi * frequency)
    np.testing.assert_allclose(data["receptance"], h)
    assert data.metadata["rig"] == "synthesised"
    with h5py.File(tmp_path / "bad.h5", "w") as handle:
        handle.create_dataset("time", data=[0.0, 1.0, 1.0]).attrs["unit"] = "s"
    with pytest.raises(ParameterError, match="repeated"):
        read_measurements(tmp_path / "bad.h5")
    # a missing group: the groups are listed, not the datasets
    with h5py.File(tmp_path / "runs.h5", "w") as handle:
        handle.create_dataset("time", data=[0.0, 1.0]).attrs["unit"] = "s"
        handle.create_group("run2").create_dataset("time", data=[0.0, 1.0]).attrs["unit"] = "s"
    with pytest.raises(ParameterError, match=r"no group 'run3'; groups: \['run2'\]$"):
        read_measurements(tmp_path / "runs.h5", group="run3")


def _uff(path, frequency, data, ordinate, function=4, denominator=13):
    record = pyuff.prepare_58(
        func_type=function,
        rsp_node=1,
        rsp_dir=1,
        ref_node=1,
        ref_dir=1,
        ord_data_type=6,
        data=data,
        x=frequency,
        abscissa_spacing=1,
        abscissa_min=float(frequency[0]),
        abscissa_inc=float(frequency[1] - frequency[0]),
        abscissa_spec_data_type=18,
        ordinate_spec_data_type=ordinate,
        orddenom_spec_data_type=denominator,
        id1="synthesised FRF",
        num_pts=len(frequency),
    )
    pyuff.UFF(str(path)).write_sets(record, mode="add")


@pytest.mark.parametrize("ordinate, power", [(8, 0), (11, 1), (12, 2)])
def test_uff58_frf_round_trip_converted_to_receptance(tmp_path, ordinate, power):
    frequency = np.linspace(2.0, 60.0, 30)
    omega = 2 * math.pi * frequency
    receptance = 1 / (1e4 - omega**2 + 5j * omega)
    stored = receptance * (1j * omega) ** power  # mobility or accelerance as measured
    path = tmp_path / "frf.uff"
    _uff(path, frequency, stored, ordinate)
    data = read_measurements(path)
    np.testing.assert_allclose(data["frequency"], frequency, rtol=1e-12)
    np.testing.assert_allclose(data["receptance"], receptance, rtol=1e-9)
    assert data.metadata["id1"] == "synthesised FRF"


def test_garbage_uff_is_refused(tmp_path):
    path = write(tmp_path / "bad.uff", "    -1\n    58\nnot a dataset\n")
    with pytest.raises(ParameterError, match="dataset 58|UFF"):
        read_measurements(path)


def test_peer_records_are_read_in_si_units(tmp_path):
    values = np.sin(np.arange(23) * 0.4) * 0.3  # 23 samples: the last line holds 3
    data = read_measurements(
        peer_record(tmp_path / "RSN1_TEST.AT2", values), required=("time", "acceleration")
    )
    np.testing.assert_allclose(data["time"], np.arange(23) * 0.01)
    np.testing.assert_allclose(data["acceleration"], values * 9.80665, rtol=1e-7)
    assert data.units == {"time": "s", "acceleration": "m/s^2"}
    assert data.metadata["record"] == "TEST EVENT 1/1/2000, TEST STATION, 090"
    # the older NGA header and centimetres per second squared
    old = peer_record(
        tmp_path / "old.at2", values, units="CM/S/S", count_line="   23    0.0050    NPTS, DT"
    )
    data = read_measurements(old)
    np.testing.assert_allclose(data["time"], np.arange(23) * 0.005)
    np.testing.assert_allclose(data["acceleration"], values * 1e-2, rtol=1e-7)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (dict(count_line="NPTS=  24, DT=   .0100 SEC"), "NPTS = 24 but the file holds 23"),
        (dict(count_line="a line without the count"), "gives no sample count"),
        (dict(units="FURLONGS"), "no known units"),
        (dict(count_line="NPTS=  23, DT=   0.0 SEC"), "DT = 0.0"),
    ],
)
def test_bad_peer_records_are_refused_naming_the_problem(tmp_path, change, message):
    path = peer_record(tmp_path / "bad.AT2", np.zeros(23), **change)
    with pytest.raises(ParameterError, match=message):
        read_measurements(path)


def test_a_peer_velocity_record_is_refused(tmp_path):
    path = peer_record(tmp_path / "v.AT2", np.zeros(10))
    path.write_text(path.read_text().replace("ACCELERATION", "VELOCITY"))
    with pytest.raises(ParameterError, match="only acceleration records"):
        read_measurements(path)


def test_uff58_transmissibility_needs_a_motion_over_the_same_motion(tmp_path):
    # displacement over force under function type 9: not a transmissibility
    path = tmp_path / "t.uff"
    _uff(path, np.linspace(2.0, 60.0, 30), np.ones(30, dtype=complex), 8, function=9)
    with pytest.raises(ParameterError, match="ordinate 8 over 13"):
        read_measurements(path)
