"""Readers never half-load: any corruption of a valid CSV is refused with a ParameterError,
and a valid CSV always comes back exactly."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from fricdamp.errors import ParameterError
from fricdamp.identify import read_measurements

finite = st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False)


def valid_table(draw):
    rows = draw(st.integers(2, 30))
    steps = draw(st.lists(st.floats(1e-4, 10.0), min_size=rows - 1, max_size=rows - 1))
    time = np.concatenate([[0.0], np.cumsum(steps)])
    values = draw(st.lists(finite, min_size=rows, max_size=rows))
    return time, np.array(values)


@st.composite
def tables(draw):
    return valid_table(draw)


def render(time, values, header="time [s],displacement [m]"):
    lines = [header] + [f"{float(t)!r},{float(v)!r}" for t, v in zip(time, values, strict=True)]
    return "\n".join(lines) + "\n"


@settings(max_examples=60, deadline=None)
@given(tables())
def test_valid_tables_come_back_exactly(tmp_path_factory, table):
    time, values = table
    if np.any(np.diff(time) <= 0):  # rounding can merge tiny steps
        return
    path = tmp_path_factory.mktemp("csv") / "ok.csv"
    path.write_text(render(time, values))
    data = read_measurements(path)
    np.testing.assert_array_equal(data["time"], time)
    np.testing.assert_array_equal(data["displacement"], values)


corruptions = st.sampled_from(["nan", "inf", "swap", "repeat", "drop", "text", "unit", "extra"])


@settings(max_examples=120, deadline=None)
@given(tables(), corruptions, st.integers(0, 10_000))
def test_corrupted_tables_are_refused(tmp_path_factory, table, corruption, where):
    time, values = table
    if np.any(np.diff(time) <= 0):
        return
    rows = [[repr(float(t)), repr(float(v))] for t, v in zip(time, values, strict=True)]
    i = where % len(rows)
    header = "time [s],displacement [m]"
    if corruption == "nan":
        rows[i][1] = "nan"
    elif corruption == "inf":
        rows[i][0] = "inf"
    elif corruption in ("swap", "repeat"):
        j = i if i + 1 < len(rows) else i - 1
        if corruption == "swap":
            rows[j][0], rows[j + 1][0] = rows[j + 1][0], rows[j][0]
        else:
            rows[j + 1][0] = rows[j][0]
    elif corruption == "drop":
        rows[i] = rows[i][:1]
    elif corruption == "text":
        rows[i][1] = "1.0.0"
    elif corruption == "unit":
        header = "time [s],displacement [parsec]"
    elif corruption == "extra":
        rows[i] = rows[i] + ["3.0"]
    path = tmp_path_factory.mktemp("csv") / "bad.csv"
    path.write_text("\n".join([header] + [",".join(r) for r in rows]) + "\n")
    try:
        read_measurements(path)
    except ParameterError:
        return
    raise AssertionError(f"corruption {corruption!r} at row {i} was accepted")
