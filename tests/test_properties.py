"""Property tests: any bytes into a reader (road CSV, vehicle TOML, sweep spec) give a
result or an InputError, nothing else.

Each reader gets 2,000 generated inputs (derandomized, so CI sees the same ones every run):
random bytes, and mutations of a valid file (bytes replaced, inserted, deleted; a cell or a
value replaced by a hostile token), which reach past the header into the cell and field checks.
"""

from __future__ import annotations

import os
import string
import tempfile

import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from chassiskit.errors import InputError  # noqa: E402
from chassiskit.ride.road import WHEEL_INPUT_COLUMNS, WheelInput, read_wheel_input  # noqa: E402
from chassiskit.vehicle import PRESETS_DIR, FullCar, load_toml  # noqa: E402

EXAMPLES = 2000
SETTINGS = settings(max_examples=EXAMPLES, deadline=None, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])

ROAD = ("\n".join([",".join(WHEEL_INPUT_COLUMNS)]
                  + [",".join([f"{0.001 * i:g}"] + [f"{0.01 * (i % 7) - 0.03:g}"] * 4 + ["0"] * 4) for i in range(12)])
        + "\n").encode()
VEHICLE = (PRESETS_DIR / "wu2014.toml").read_bytes()
SPEC = b"""controller = "skyhook"
road_class = "D"
duration_s = 2
dt_s = 0.005
mode = "product"
[vehicle_overrides]
kz = 21000
[controller_options]
c_sky = 1500.0
[grid]
speed_kmh = [40, 60, 80]
seed = { start = 1, stop = 4 }
"vehicle_overrides.c_z" = [1000, 1500]
"""

#: Tokens a hostile or careless file holds: non-numbers, extremes, quotes, separators, other encodings.
TOKENS = [b"", b"nan", b"inf", b"-inf", b"1e300", b"-1e308", b"1e-320", b"0", b"-0", b"1e999", b"0x10", b"1_0",
          b'"', b'""', b'"a\nb"', b",", b";", b"\t", b"\r", b"\r\n", b"\n", b"\x00", b"\xef\xbb\xbf", b"\xff\xfe",
          b"\xe9", b"\xc3", b"\x1b[31m", b"[", b"]", b"{", b"}", b"=", b"#", b"'", b"true", b"[1, 2]", b"{a = 1}",
          b"1979-05-27", b"\"x\"", b"t_s", b"zr_1", b"sprung_mass", b"1" * 2000, b"9" * 400, b"1" * 5000]


#: Short edits: mostly text (numbers, printable ASCII), sometimes any bytes.
JUNK = st.one_of(st.text("0123456789.-+eE", min_size=1, max_size=8).map(str.encode),
                 st.text(string.printable, min_size=1, max_size=8).map(str.encode),
                 st.binary(min_size=1, max_size=8))


def _mutations(valid: bytes):
    """Byte strings near ``valid``: a few replacements, insertions and deletions."""
    edit = st.tuples(st.sampled_from(["replace", "insert", "delete", "token"]),
                     st.integers(0, len(valid)), st.integers(1, 8), JUNK,
                     st.sampled_from(TOKENS))

    def apply(edits):
        b = bytearray(valid)
        for kind, at, n, junk, token in edits:
            at = min(at, len(b))
            if kind == "replace":
                b[at:at + n] = junk
            elif kind == "insert":
                b[at:at] = junk
            elif kind == "delete":
                del b[at:at + n]
            else:  # a whole cell or value: up to the next separator
                end = at
                while end < len(b) and b[end:end + 1] not in (b",", b"\n", b" "):
                    end += 1
                b[at:end] = token
        return bytes(b)

    return st.lists(edit, min_size=1, max_size=4).map(apply)


def _inputs(valid: bytes):
    return st.one_of(st.binary(max_size=300), *[_mutations(valid)] * 5)


@pytest.fixture(scope="module")
def scratch():
    with tempfile.TemporaryDirectory() as d:
        yield d


def _read(reader, data: bytes, folder: str, name: str):
    path = os.path.join(folder, name)
    with open(path, "wb") as fh:
        fh.write(data)
    try:
        return reader(path)
    except InputError as exc:
        assert str(exc)
        return None


def test_sweep_spec_any_bytes(scratch):
    from chassiskit.study.sweep import SweepSpec, load_spec

    @SETTINGS
    @given(_inputs(SPEC))
    def check(data):
        spec = _read(load_spec, data, scratch, "spec.toml")
        assert spec is None or (isinstance(spec, SweepSpec) and 1 <= spec.n_combinations)

    check()


def test_road_reader_any_bytes(scratch):
    @SETTINGS
    @given(_inputs(ROAD))
    def check(data):
        w = _read(read_wheel_input, data, scratch, "road.csv")
        assert w is None or (isinstance(w, WheelInput) and w.t.size >= 2)

    check()


def test_vehicle_toml_any_bytes(scratch):
    @SETTINGS
    @given(_inputs(VEHICLE))
    def check(data):
        car = _read(load_toml, data, scratch, "car.toml")
        assert car is None or isinstance(car, FullCar)

    check()
