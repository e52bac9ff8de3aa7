"""The CSV reader core: the compiled number pass gives Python's ``float`` bit for bit or declines, the
chunked reading gives what reading the whole text gives, and a file is refused at its first bad chunk."""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest

from chassiskit import csvnumbers, csvread
from chassiskit.errors import InputError

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402


def _bits(a) -> np.ndarray:
    return np.asarray(a, dtype=float).view(np.int64)


@pytest.mark.parametrize("compiled", [True, False], ids=["compiled", "python"])
def test_plain_numbers_are_floats_bit_for_bit(compiled):
    """Doubles written as exports write them (shortest repr, %.17g, %.10g, %.6e, fixed with 3 decimals,
    tiny and huge magnitudes) parse to what ``float`` gives for each cell."""
    rng = np.random.default_rng(7)
    x = np.concatenate([rng.normal(0, 0.01, 300), rng.uniform(-1e8, 1e8, 100), 10.0 ** rng.uniform(-30, 30, 100),
                        [0.0, -0.0, 1e-300, 9007199254740993.0, 123456789012345678.0]])
    forms = [repr, lambda v: f"{v:.17g}", lambda v: f"{v:.10g}", lambda v: f"{v:.6e}", lambda v: f"{v:.3f}",
             lambda v: f"{v:+.4E}", lambda v: f" {v:.12g}  "]
    cells = [[form(float(v)) for form in forms] for v in x]
    text = "\n".join(",".join(row) for row in cells) + "\n"
    got = csvnumbers.parse_rows(text.encode(), len(forms), csvread.FIELD_LIMIT, True, compiled=compiled)
    want = [[float(c) for c in row] for row in cells]
    assert got is not None and got.shape == (x.size, len(forms))
    assert np.array_equal(_bits(got), _bits(want))


CELL = st.text(alphabet="0123456789.eE+- ", max_size=12)


@settings(max_examples=400, deadline=None)
@given(st.lists(st.lists(CELL, min_size=3, max_size=3), min_size=1, max_size=4), st.booleans())
def test_fast_pass_is_the_rule_or_declines(rows, crlf):
    """On any cells of digits, signs, points, exponents and spaces: the compiled pass either declines
    (the row-by-row reading then applies the rules) or gives exactly the values of the cells, and it
    declines nothing the rule takes (every cell a :data:`NUMBER`)."""
    end = "\r\n" if crlf else "\n"
    data = "".join(",".join(r) + end for r in rows).encode()
    got = csvnumbers.parse_rows(data, 3, csvread.FIELD_LIMIT, True)
    plain = all(csvread.NUMBER.fullmatch(c) for r in rows for c in r)
    if got is None:
        assert not plain, rows
    else:
        assert plain, rows
        assert np.array_equal(_bits(got), _bits([[float(c) for c in r] for r in rows]))
        assert np.array_equal(_bits(got), _bits(csvnumbers.parse_rows(data, 3, csvread.FIELD_LIMIT, True, compiled=False)))


@pytest.mark.parametrize("data", [b"1,2\n\n3,4\n", b"1,2\n3\n", b"1,2,3\n", b"1,2\r3,4\n", b'"1",2\n', b"1,nan\n",
                                  b"1,inf\n", b"1,0x5\n", b"1,1_5\n", b"1,\n", b",\n"])
def test_fast_pass_declines_what_needs_the_rules(data):
    assert csvnumbers.parse_rows(data, 2, csvread.FIELD_LIMIT, True) is None


def test_trailing_blank_lines_only_in_the_last_chunk():
    assert csvnumbers.parse_rows(b"1,2\n\n \r\n", 2, 1000, True).tolist() == [[1.0, 2.0]]
    assert csvnumbers.parse_rows(b"1,2\n\n", 2, 1000, False) is None


def _columns(header, where):
    if header != ["a", "b"]:
        raise InputError(f"bad header {header}", where=where)


def _limit(col):
    return (1e3, "m")


def test_chunks_give_what_the_whole_text_gives(tmp_path, monkeypatch):
    """Chunks of 64 bytes (a line longer than a chunk, a quoted cell, blank lines, CRLF): the same table and
    line numbers as one chunk, and the same text as the file's."""
    p = tmp_path / "t.csv"
    body = "a,b\r\n" + "".join(f"{k * 0.25:g},{-k:d}\r\n" for k in range(40)) + '\r\n"7",8\r\n' + \
           "".join(f"{k},{k}.5\n" for k in range(30)) + "1" + " " * 150 + ",2\n\n\n"
    p.write_bytes(b"\xef\xbb\xbf" + body.encode())
    whole = csvread.read_numbers(p, _columns, _limit)
    assert csvread.read_text(p) == body
    monkeypatch.setattr(csvread, "CHUNK_BYTES", 64)
    assert len(list(csvread.chunks(p))) >= 8  # the default size is CHUNK_BYTES at the call
    small = csvread.read_numbers(p, _columns, _limit)
    assert csvread.read_text(p) == body
    assert np.array_equal(_bits(whole.values), _bits(small.values)) and whole.values.shape == (72, 2)
    assert whole.lines.tolist() == small.lines.tolist()
    assert whole.lines[40] == 43 and whole.values[40].tolist() == [7.0, 8.0]  # the quoted row after a blank line


def test_a_sparse_file_with_nul_bytes_is_refused_at_its_first_chunk(tmp_path):
    """A road file of 2 GB, its text then a hole (NUL bytes, no disk): refused naming the line of the first
    NUL, having read one chunk past the text (the whole file is never read nor held)."""
    from chassiskit.ride.road import read_wheel_input

    p = tmp_path / "sparse.csv"
    text = "t_s,zr_1,zr_2,zr_3,zr_4,yr_1,yr_2,yr_3,yr_4\n" + "".join(f"{k / 1000:g},0,0,0,0,0,0,0,0\n" for k in range(200))
    p.write_text(text)
    with open(p, "r+b") as fh:
        fh.truncate(2 * 1024 ** 3)
    tracemalloc.start()
    try:
        with pytest.raises(InputError, match="NUL byte") as e:
            read_wheel_input(p)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert "line 202" in str(e.value) and str(p) in str(e.value)
    assert peak < 8 * csvread.CHUNK_BYTES, peak  # a few chunks, not 2 GB


def test_a_long_road_file_is_held_as_numbers_not_text(tmp_path):
    """200,001 rows (9 columns): the reading's peak memory stays within a small multiple of the numbers
    themselves (the text and Python floats are never all held), and they are the file's numbers."""
    from chassiskit.ride import road

    w = road.generate(road.RoadSpec(duration_s=200.0, seed=3), 3.7)
    p = tmp_path / "long.csv"
    w.to_csv(p)
    size = w.t.size * 9 * 8
    tracemalloc.start()
    try:
        r = road.read_wheel_input(p)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert r.t.size == 200_001
    assert peak < 4 * size, (peak, size)
    cells = np.array([[float(c) for c in line.split(",")] for line in p.read_text().splitlines()[1:1001]])
    assert np.array_equal(_bits(np.column_stack([r.t, r.zr, r.yr])[:1000]), _bits(cells))
