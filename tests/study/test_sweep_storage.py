"""Sweep storage: the result columns' Arrow arrays (values of each column's own kind only), and
parts written and merged into results.parquet in the order asked for."""

import json
import math
import subprocess
import sys
import textwrap

import pyarrow as pa
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from chassiskit.study.sweep.storage import arrow_array

TYPES = {
    "string": (pa.string(), st.text()),
    "bool": (pa.bool_(), st.booleans()),
    "int64": (pa.int64(), st.integers(min_value=-2**63, max_value=2**63 - 1)),
    "float64": (pa.float64(), st.floats(allow_nan=True, allow_infinity=True)),
}


@pytest.mark.parametrize("name", sorted(TYPES))
@settings(max_examples=300, deadline=None)
@given(data=st.data())
def test_values_of_the_columns_kind_are_taken_as_pa_array_takes_them(name, data):
    type_, values = TYPES[name]
    vals = data.draw(st.lists(st.one_of(st.none(), values), max_size=40))
    got, want = arrow_array(vals, type_), pa.array(vals, type=type_)
    got.validate(full=True)
    assert got.type == want.type and got.null_count == want.null_count
    if name == "float64":  # NaN != NaN: compare the values, NaN where NaN
        g, w = got.to_pylist(), want.to_pylist()
        assert all((a is None and b is None) or (a is not None and b is not None and (a == b or math.isnan(a) and math.isnan(b)))
                   for a, b in zip(g, w)) and len(g) == len(w)
        assert [math.copysign(1.0, a) for a in g if a is not None and a == 0.0] == \
               [math.copysign(1.0, b) for b in w if b is not None and b == 0.0]  # -0.0 kept
    else:
        assert got.equals(want)


def test_arrow_array_empty_and_all_null_and_unencodable_text():
    for type_ in (pa.string(), pa.bool_(), pa.int64(), pa.float64()):
        assert arrow_array([], type_).equals(pa.array([], type=type_))
        assert arrow_array([None, None], type_).equals(pa.array([None, None], type=type_))
    # a lone surrogate (an undecodable file name in an error text): escaped, where pa.array raises
    got = arrow_array(["bad \udcff name", "ok"], pa.string())
    got.validate(full=True)
    assert got.to_pylist() == ["bad \\udcff name", "ok"]
    big = arrow_array([2**63 - 1, 3], pa.float64())  # an int of a float column: float(), as NumPy's float64
    assert big.type == pa.float64() and big.to_pylist() == [float(2**63 - 1), 3.0]
    with pytest.raises(TypeError):
        arrow_array([1], pa.int32())
    for vals, type_ in (([3], pa.string()), ([b"x"], pa.string()), ([True], pa.int64()), ([2.5], pa.int64()),
                        (["3"], pa.int64()), ([True], pa.float64()), ([1], pa.bool_()), (["x"], pa.float64())):
        with pytest.raises(TypeError):  # a value of another kind: refused, not converted as pa.array may
            arrow_array(vals, type_)


def test_writing_and_consolidating_parts(tmp_path):
    code = textwrap.dedent(f"""
        import json
        from pathlib import Path
        from chassiskit.study.sweep import consolidate, parse_spec
        from chassiskit.study.sweep.execute import result_row
        from chassiskit.study.sweep.storage import PARTS_DIR, column_types, results_schema, rows_table, write_table
        out = Path({str(tmp_path)!r})
        cases = parse_spec({{"duration_s": 1, "grid": {{"seed": [1, 2, 3]}}}}).cases()
        plan = column_types(cases)
        schema = results_schema(plan)
        (out / PARTS_DIR).mkdir()
        for i, cs in enumerate(cases):
            row = result_row(cs, "ok" if i else "error", None if i else "ValueError: x", None, bool(i), 0.5)
            write_table(rows_table([row], plan, schema), out / PARTS_DIR / f"part-{{i:020d}}.parquet")
        path = consolidate(out, [cs.case_id for cs in reversed(cases)])
        print(json.dumps({{"path": str(path)}}))
    """)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    got = json.loads(done.stdout)
    import pyarrow.parquet as pq

    table = pq.read_table(got["path"])
    assert table.column("status").to_pylist() == ["ok", "ok", "error"]  # in the order asked for
    assert table.column("error").to_pylist() == [None, None, "ValueError: x"]
    assert table.column("batched").to_pylist() == [True, True, False]
    assert table.column("wall_s").to_pylist() == [0.5, 0.5, 0.5]
    assert all(math.isnan(v) for v in table.column("std_body_z_acc").to_pylist())
