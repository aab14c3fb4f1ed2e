"""Property-based tests (hypothesis): the model never returns NaN or inf silently, and the
command line always ends with 0 or 1, never a traceback, whatever is typed into the book."""
import math
import time

import numpy as np
import openpyxl
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from driftsheet import InputError, simulate
from driftsheet.workbook import layout as L
from driftsheet.xlsx import a1
from driftsheet.model.inputs import BOOK_SPECS as SPECS, paper_example

from helpers import cli, new_book


def finite_everywhere(x, path="result"):
    if isinstance(x, dict):
        for k, v in x.items():
            finite_everywhere(v, f"{path}.{k}")
    elif isinstance(x, (list, tuple)):
        for i, v in enumerate(x):
            finite_everywhere(v, f"{path}[{i}]")
    elif isinstance(x, float):
        assert math.isfinite(x), f"{path} is {x}"


rows = st.lists(st.tuples(st.integers(0, 40), st.one_of(st.floats(0, 360), st.just("VRB")), st.integers(0, 1),
                          st.floats(0, 150)), min_size=1, max_size=8, unique_by=lambda r: r[0])
model_inputs = st.fixed_dictionaries(dict(
    f214_input=rows.map(lambda rs: [list(r) for r in rs]),
    apogee_ft=st.floats(50, 60_000), main_frac=st.floats(0, 1.3), mass_kg=st.floats(0.05, 80),
    body_diameter_in=st.floats(0.3, 15), body_length_in=st.floats(3, 300), fin_area_sqin=st.floats(0, 200),
    drogue_diameter_in=st.one_of(st.just(0.0), st.floats(1, 80)), drogue_cd=st.floats(0.2, 3),
    main_diameter_in=st.floats(3, 300), main_cd=st.floats(0.2, 3), launch_alt_ft=st.floats(-1000, 9000),
    temp0_k=st.floats(200, 330), lapse_k_per_km=st.floats(-6, 12), density0=st.floats(0.3, 1.6),
    slice_ft=st.floats(5, 3000), sigma_dir_deg=st.floats(0, 200), sigma_speed_low_ms=st.floats(0, 20),
    sigma_speed_high_ms=st.floats(0, 20), var_dir_deg=st.floats(0, 400), var_speed_factor=st.floats(0, 5),
    k_random=st.floats(0, 5), k_variability=st.floats(0, 5),
    correlation_ft=st.one_of(st.just(0.0), st.floats(1, 50_000), st.just("profile")),
    apogee_offset_m=st.floats(0, 5000), apogee_offset_bearing_deg=st.floats(0, 360),
    range_radius_m=st.one_of(st.none(), st.floats(1, 20_000)), points=st.integers(1, 300)))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(model_inputs)
def test_the_model_never_returns_nan_or_inf_silently(d):
    inp = paper_example()
    d = dict(d)
    d["main_ft"] = d.pop("main_frac") * d["apogee_ft"]
    inp.update(d)
    try:
        r = simulate(inp, seed=1)
    except InputError as e:
        assert e.key in {s.key for s in SPECS} and str(e)
        return
    finite_everywhere(r.to_dict())
    assert np.all(np.isfinite(r.east_m)) and np.all(np.isfinite(r.north_m))


cell_values = st.one_of(
    st.none(), st.integers(-5, 3000), st.floats(-1e3, 1e5, allow_nan=False), st.sampled_from([0, -1, 1e12, -1e12, 1e-9]),
    st.text(st.characters(blacklist_categories=("Cc", "Cs")), max_size=12), st.sampled_from(["VRB", "auto", "profile", "1e400", "nan", "12x", "", " 7 "]))


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                 HealthCheck.function_scoped_fixture])
@given(st.lists(cell_values, min_size=len(SPECS) + 3 * len(L.TABLE_AREAS), max_size=len(SPECS) + 3 * len(L.TABLE_AREAS)),
       st.integers(0, 2 ** 32 - 1))
def test_fuzzing_every_input_cell_ends_in_0_or_1_never_a_traceback(tmp_path_factory, capsys, values, pick):
    book = new_book(tmp_path_factory.mktemp("fuzz"))
    wb = openpyxl.load_workbook(book)
    ws = wb[L.MAIN_SHEET]
    it = iter(values)
    rng = np.random.default_rng(pick)
    for spec in SPECS:
        if spec.key in L.TABLE_AREAS:  # a few random cells of the table
            area = L.TABLE_AREAS[spec.key]
            r0, c0 = a1.rc(area.data_range().split(":")[0])
            for _ in range(4):
                ws.cell(r0 + int(rng.integers(area.rows)), c0 + int(rng.integers(len(area.columns)))).value = next(it)
        else:
            ws[L.input_cell(spec.key)].value = next(it)
    wb.save(book)
    t0 = time.perf_counter()
    rc, out, err = cli(book, capsys=capsys)
    assert time.perf_counter() - t0 < 60
    assert rc in (0, 1), err
    assert "Traceback" not in err and "unexpected" not in err, err
