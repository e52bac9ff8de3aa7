"""Result objects, figures and the sweep split (references: forward model, definitions)."""

import json

import numpy as np
import pytest

from chassiskit.kingpin import (
    AxisGeometry,
    RESULT_KEYS,
    plot_parameters_vs_steer,
    plot_result,
    plot_sweep,
    solve,
    split_sweeps,
    steer_sweep,
    synthesize,
)
from chassiskit.kingpin.pipeline import turning_points

GEOM = AxisGeometry.from_parameters(6.0, 12.0, 15.0, 20.0, 300.0)


@pytest.fixture(scope="module")
def noisy():
    return synthesize(GEOM, np.linspace(-20, 20, 41), noise_deg=0.02, noise_mm=0.2, seed=8)


def test_to_pandas_and_dict_agree(noisy):
    r = solve(noisy, n_boot=50)
    df = r.to_pandas()
    d = r.to_dict()
    assert list(df.index) == list(RESULT_KEYS)
    for k in RESULT_KEYS:
        assert df.loc[k, "value"] == d[k] == r.parameters[k]
        assert (df.loc[k, "ci95_low"], df.loc[k, "ci95_high"]) == tuple(d["ci95"][k])
    json.dumps(d)  # plain JSON types


@pytest.mark.parametrize("method", ["axis", "symmetric_difference", "virtual"])
def test_plots_take_a_figure_axes_or_path(method, noisy, tmp_path):
    from matplotlib.figure import Figure

    r = solve(noisy, method, n_boot=0)
    fig = plot_result(r, noisy)
    assert len(fig.axes) >= 4
    f2 = Figure()
    axes = f2.subplots(1, 2)
    assert plot_parameters_vs_steer(r, axes) is f2
    assert plot_sweep(noisy, Figure()).axes
    p = tmp_path / f"{method}.png"
    r.plot(p, data=noisy)
    assert p.read_bytes()[:4] == b"\x89PNG"


def test_reproduction_plot(tmp_path):
    from chassiskit.reproduce.guo2011.runs import reproduce_paper_b

    r = reproduce_paper_b(n_boot=0 + 50)
    p = tmp_path / "moving.png"
    r.plot(p)
    assert p.stat().st_size > 1000
    assert "Table 2" in r.table()


def test_sweep_split_on_a_long_noisy_rig_file():
    # a dense up-down test (10^4 rows) with noise on steer: exactly three runs
    s, _ = steer_sweep(20.0, 41, "updown")
    dense = np.interp(np.linspace(0, s.size - 1, 10_000), np.arange(s.size), s)
    dense += np.random.default_rng(3).normal(0.0, 0.05, dense.size)
    tp = turning_points(dense)
    assert len(tp) == 4
    np.testing.assert_allclose(dense[tp[1]], 20.0, atol=0.25)
    np.testing.assert_allclose(dense[tp[2]], -20.0, atol=0.25)
    parts = split_sweeps(dense)
    assert parts["up"].size + parts["down"].size == dense.size


def test_single_sweep_has_no_split():
    assert split_sweeps(np.linspace(-20, 20, 41)) is None
    assert split_sweeps(np.r_[np.linspace(0, 20, 21), np.linspace(19, 5, 15)]) is None  # down never crosses 0


def test_json_out_is_written(tmp_path, capsys):
    from chassiskit import cli
    from chassiskit.kingpin import write_steer_test

    src = tmp_path / "t.csv"
    write_steer_test(synthesize(GEOM, np.linspace(-20, 20, 21)), src)
    out = tmp_path / "res" / "r.json"
    code = cli.main(["kingpin", "solve", str(src), "--json-out", str(out), "--bootstrap", "0"])
    capsys.readouterr()
    assert code == 0
    d = json.loads(out.read_text())
    for k, v in GEOM.parameters().items():
        if k in RESULT_KEYS:
            np.testing.assert_allclose(d[k], v, atol=1e-8)
