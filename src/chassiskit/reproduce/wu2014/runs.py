"""Paper A's runs: the Table 1 car on a class D / A road at 60 km/h, every scheme on the same road,
and the studies around them (:mod:`.experiment`, :mod:`.periods`, :mod:`.pareto`, :mod:`.diagnosis`,
:mod:`.signals`, :mod:`.ccode`); Table 2 itself is :mod:`.table2`.

Paper A: Wu Long, "Hierarchical modeling and control of four-wheel-independent-vibration-
absorbing (4WIV) vehicle", J. Chongqing Univ. 37(4), 2014 (Table 1 vehicle, Table 2, Figs. 5-11).
"""

from __future__ import annotations

import contextlib

from . import ccode, diagnosis, experiment, nonlinear_car, pareto, periods, signals
from .signals import std_standard_error
from ..settings import Settings

#: Our variant of the hierarchical scheme (not the paper's): H-infinity on the four vertical
#: quarter cars, skyhook on the four lateral ones.
VARIANT_STRATEGY = "hinf,hinf,hinf,hinf,skyhook,skyhook,skyhook,skyhook"

#: Display names and order of the runs.
RUN_LABELS = {"passive": "passive", "hinf": "centralized H-inf",
              "hierarchical": "hierarchical 4WIV, ours (H-inf x8, robust designs, body-equation upper level)",
              "hierarchical_variant": "hierarchical, ours with lateral skyhook"}


def road_spec(s: Settings):
    from ...ride import road

    return road.RoadSpec(road_class="D", lateral_class="A", speed_kmh=60.0, duration_s=s.duration_s, dt_s=s.dt_s,
                         seed=s.seed)


def run_paper_a(s: Settings, step=lambda i: None, background=(), designs=None) -> dict:
    """Paper A's comparison on the Table 1 car (``wu2014``), class D / A road at 60 km/h.

    Parameters
    ----------
    s : Settings
    step : callable
        Called with the index into :data:`STEPS` when a step starts.
    background : sequence of Background
        Workers making the studies' designs (:meth:`DesignCache.prefetch_laws`), waited for
        before the period study.
    designs : object, optional
        Where the H-infinity designs come from (:mod:`chassiskit.ride.control.design_source`;
        a :class:`chassiskit.study.design_cache.DesignCache`, or None for the in-process designs).

    Returns
    -------
    dict
        ``compare`` (the :func:`chassiskit.reproduce.wu2014.table2.compare` output for passive, hinf and
        hierarchical), ``variant`` (body and result of our variant), ``diagnosis``, ``modes``,
        ``frf``, ``road``, ``stationary`` (exact passive std), ``wheel_input``, ``nonlinear_car`` (the rows of
        :func:`chassiskit.reproduce.wu2014.nonlinear_car.rows`).
    """
    from ...ride import fullcar
    from ...ride import road as _road
    from ...ride.stationary import stationary_std
    from ...vehicle import preset
    from ...study.case import Case
    from .table2 import compare

    car = preset("wu2014")
    spec = road_spec(s)
    order = {"passive": 2, "hierarchical": 3, "hinf": 4}
    # The centralized scheme last: its design may still be synthesizing in the background.
    cmp = compare(Case(car, road=spec, designs=designs, time_cycle=True, cycle_source="generated law"), schemes=("passive", "hierarchical", "hinf"), progress=lambda name: step(order[name]))
    step(5)
    var = compare(Case(car, road=spec, designs=designs), schemes=("hierarchical",), options={"hierarchical": {"strategy": VARIANT_STRATEGY}})
    step(6)
    diag = diagnosis.diagnosis(car, spec, designs)
    # paper A's schemes on the same car with end stops, lift-off, a digressive damper and a 10 Hz actuator
    # (designs unchanged: on the linear model), beside the linear runs above
    nonlinear = nonlinear_car.rows({"linear": cmp, "nonlinear": compare(
        Case(nonlinear_car.nonlinear_car(car), road=spec, designs=designs), schemes=nonlinear_car.SCHEMES)})
    # which element makes the largest change: the active schemes with one element alone, or all but one
    nonlinear_ablation = nonlinear_car.ablation(Case(car, road=spec, designs=designs), cmp)
    step(7)
    w = _road.generate(spec, car.wheelbase)
    results = {"passive": cmp["results"]["passive"], "hinf": cmp["results"]["hinf"],
               "hierarchical": cmp["results"]["hierarchical"], "hierarchical_variant": var["results"]["hierarchical"]}
    step(8)
    exp = experiment.run(car, spec, s.seeds, designs=designs)
    step(9)
    for job in background:
        with contextlib.suppress(Exception):  # a design the worker did not make is made here
            job.result()
    period_rows = periods.run(car, w, designs=designs)
    pareto_rows = pareto.run(car, w, designs=designs)
    model = fullcar.state_space(car)
    channels = [r["channel"] for r in cmp["table2"]]
    c_times = ccode.c_cycle_times({k: cmp["results"][k].info["law"] for k in ("hinf", "hierarchical")},
                                  cmp["results"]["hinf"].force_limit)
    cycles = ccode.law_cycle_times({k: results[k].info["law"] for k in ("hinf", "hierarchical", "hierarchical_variant")},
                                   model, cmp["results"]["hinf"].force_limit)
    return {"car": car, "spec": spec, "compare": cmp, "experiment": exp, "periods": period_rows, "pareto": pareto_rows,
            "ccode": c_times, "cycles": cycles, "variant": {"body": var["schemes"]["hierarchical"]},
            "nonlinear_car": nonlinear, "nonlinear_ablation": nonlinear_ablation,
            "results": results, "diagnosis": diag, "modes": fullcar.modes(car),
            "frf": signals.frequency_responses(car, spec, results, w), "road": signals.road_psd(car, spec, w),
            "stationary": stationary_std(model, spec, car.wheelbase, outputs=channels),
            "passive_std_se": {ch: std_standard_error(results["passive"].channel(ch), w.dt, 4096) for ch in channels}}


def add_variant(a: dict) -> None:
    """Our variant's std per Table 2 channel and its reduction against centralized H-inf."""
    vb = a["variant"]["body"]["std"]
    a["variant_rows"] = []
    for r in a["compare"]["table2"]:
        v = vb[r["channel"]]
        r["ours_hierarchical_variant"] = v
        r["ours_variant_reduction_pct"] = 100.0 * (1.0 - v / r["ours_hinf"])
        a["variant_rows"].append(v)
