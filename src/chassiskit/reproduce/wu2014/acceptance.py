"""The hierarchical scheme's acceptance grid: against the passive car and the centralized design, over speeds and seeds.

Paper A runs one road (class D/A, 60 km/h). A result about the scheme must hold on any road of the
kind, so this grid runs each speed and seed of a set, 60 s each, and per road compares the
hierarchical law (each strategy mix given) with the passive car and the centralized H-infinity
design on the same road (default designs, 1 ms, the 2000 N force limit). A road passes when:

* every acceleration std (seat, body z, y, pitch, roll, yaw) is at most :data:`MAX_STD_RATIO` x passive;
* the seat's ISO 2631-1 weighted RMS ``a_w`` is at most :data:`MAX_AW_RATIO` x passive;
* suspension travel and tyre deflection are beyond their limits (paper A: 0.1 m, 0.02 m) no more
  often than with the centralized design;
* under :data:`MAX_CHATTER` of each corner's vertical force power lies above :data:`CHATTER_HZ`.

Measured on wu2014 (speeds 30-120 km/h, seeds 1-5, H-inf x8 and H-inf vertical + skyhook lateral):
every road passes; worst std ratio 1.043 (body z, 40 km/h), seat a_w at most 0.782 x passive,
travel never beyond 0.1 m (without the end-stop guard, :mod:`chassiskit.ride.control.travel_guard`:
0.017 % and 0.043 % of the corner-samples at 100 km/h on seeds 2 and 4, where the centralized
design has none), force power above 200 Hz at most 2e-5.

Run it: ``python -m chassiskit.reproduce.wu2014.acceptance [--speeds 30,60,100] [--seeds 1,2] [--duration-s 60]``
(about 10 s per road and strategy on one core).
"""

from __future__ import annotations

import numpy as np

from ...ride.metrics import DEFAULT_FORCE_LIMIT_N

#: Acceleration channels whose std must stay within MAX_STD_RATIO x passive.
CHANNELS = ("seat_z_acc", "body_z_acc", "body_y_acc", "body_pitch_acc", "body_roll_acc", "body_yaw_acc")
MAX_STD_RATIO = 1.05
MAX_AW_RATIO = 0.9
CHATTER_HZ = 200.0
MAX_CHATTER = 0.1
#: The strategy mixes of the grid (fz_1..4, fy_1..4).
STRATEGIES = ("hinf", "hinf,hinf,hinf,hinf,skyhook,skyhook,skyhook,skyhook")
SPEEDS_KMH = (30.0, 40.0, 60.0, 80.0, 100.0, 120.0)
SEEDS = (1, 2, 3, 4, 5)


def power_above(force: np.ndarray, dt: float, f_hz: float = CHATTER_HZ) -> float:
    """Fraction of the power of ``force`` (its mean removed) above ``f_hz`` [Hz], from its periodogram (0 if flat zero)."""
    f = np.asarray(force, float) - np.mean(force)
    p = np.abs(np.fft.rfft(f)) ** 2
    total = p.sum()
    return float(p[np.fft.rfftfreq(f.size, dt) > f_hz].sum() / total) if total > 0 else 0.0


def road_row(speed_kmh: float, seed: int, strategy: str, runs: dict, dt: float) -> dict:
    """One road's row from its runs ``{"passive", "centralized", "hierarchical"}`` (SimulationResult each)."""
    m = {k: r.metrics().to_dict() for k, r in runs.items()}
    ratios = {c: m["hierarchical"]["std"][c] / m["passive"]["std"][c] for c in CHANNELS}
    worst = max(ratios, key=ratios.get)
    lim = {k: v["limits"] for k, v in m.items()}
    h = runs["hierarchical"]
    chatter = max(power_above(h.channel(f"force_z_{i}"), dt) for i in range(1, 5))
    row = dict(speed_kmh=float(speed_kmh), seed=int(seed), strategy=strategy, worst_std_ratio=ratios[worst],
               worst_channel=worst,
               aw_ratio=m["hierarchical"]["iso2631"]["seat_z_aw"] / m["passive"]["iso2631"]["seat_z_aw"],
               travel_exceed=lim["hierarchical"]["susp_travel_exceed_frac"],
               travel_exceed_centralized=lim["centralized"]["susp_travel_exceed_frac"],
               travel_exceed_passive=lim["passive"]["susp_travel_exceed_frac"],
               tyre_exceed=lim["hierarchical"]["tire_defl_exceed_frac"],
               tyre_exceed_centralized=lim["centralized"]["tire_defl_exceed_frac"],
               chatter=chatter)
    row["passes"] = bool(row["worst_std_ratio"] <= MAX_STD_RATIO and row["aw_ratio"] <= MAX_AW_RATIO
                         and row["travel_exceed"] <= row["travel_exceed_centralized"]
                         and row["tyre_exceed"] <= row["tyre_exceed_centralized"] and chatter < MAX_CHATTER)
    return row


def grid(car=None, speeds=SPEEDS_KMH, seeds=SEEDS, strategies=STRATEGIES, duration_s: float = 60.0, dt: float = 0.001,
         force_limit: float = DEFAULT_FORCE_LIMIT_N, hierarchical_options: dict | None = None, progress=None) -> list[dict]:
    """The acceptance rows (:func:`road_row`), one per speed, seed and strategy, on class D / A roads."""
    from ...ride import fullcar
    from ...ride import road as road_mod
    from ...ride.control.laws import spectral_radius
    from ...ride.control.registry import BUILDERS
    from ...ride.simulation import simulate
    from ...vehicle import preset

    car = car if car is not None else preset("wu2014")
    model = fullcar.state_space(car)
    central = BUILDERS["hinf"](model, car, dt, {})
    laws = {s: BUILDERS["hierarchical"](model, car, dt, dict(hierarchical_options or {}, strategy=s)) for s in strategies}
    radius = {s: spectral_radius(law, model) for s, law in laws.items()}
    rows = []
    for v in speeds:
        for seed in seeds:
            spec = road_mod.RoadSpec(road_class="D", lateral_class="A", speed_kmh=v, duration_s=duration_s, dt_s=dt, seed=seed)
            w = road_mod.generate(spec, car.wheelbase)
            base = {"passive": simulate(model, w, None, force_limit=force_limit),
                    "centralized": simulate(model, w, central, force_limit=force_limit)}
            for s, law in laws.items():
                row = road_row(v, seed, s, dict(base, hierarchical=simulate(model, w, law, force_limit=force_limit)), dt)
                row["spectral_radius"] = radius[s]
                rows.append(row)
                if progress is not None:
                    progress(row)
    return rows


def summary(rows: list[dict]) -> dict:
    """Worst figures over the rows, and whether every road passes."""
    return dict(roads=len(rows), all_pass=all(r["passes"] for r in rows),
                worst_std_ratio=max(r["worst_std_ratio"] for r in rows), worst_aw_ratio=max(r["aw_ratio"] for r in rows),
                worst_travel_excess=max(r["travel_exceed"] - r["travel_exceed_centralized"] for r in rows),
                worst_tyre_excess=max(r["tyre_exceed"] - r["tyre_exceed_centralized"] for r in rows),
                worst_chatter=max(r["chatter"] for r in rows), worst_spectral_radius=max(r["spectral_radius"] for r in rows))


def _main(argv=None) -> int:
    import argparse
    import json

    ap = argparse.ArgumentParser(prog="python -m chassiskit.reproduce.wu2014.acceptance", description=__doc__.split("\n")[0])
    floats = lambda s: tuple(float(x) for x in s.split(","))  # noqa: E731
    ap.add_argument("--speeds", type=floats, default=SPEEDS_KMH, help="km/h, comma-separated")
    ap.add_argument("--seeds", type=lambda s: tuple(int(x) for x in s.split(",")), default=SEEDS)
    ap.add_argument("--duration-s", type=float, default=60.0)
    ap.add_argument("--json-out", default=None, help="write the rows and the summary to this JSON file")
    a = ap.parse_args(argv)

    def show(r):
        print(f"{r['speed_kmh']:5.0f} km/h seed {r['seed']} {r['strategy'][:12]:12s} std {r['worst_std_ratio']:.3f} "
              f"({r['worst_channel']}) a_w {r['aw_ratio']:.3f} travel {r['travel_exceed']:.5f}/{r['travel_exceed_centralized']:.5f} "
              f"tyre {r['tyre_exceed']:.5f}/{r['tyre_exceed_centralized']:.5f} chatter {r['chatter']:.1e}"
              + ("" if r["passes"] else "  FAIL"), flush=True)

    rows = grid(speeds=a.speeds, seeds=a.seeds, duration_s=a.duration_s, progress=show)
    s = summary(rows)
    print(json.dumps(s))
    if a.json_out:
        from ...files import write_json

        write_json(dict(rows=rows, summary=s), a.json_out)
    return 0 if s["all_pass"] else 1


if __name__ == "__main__":
    raise SystemExit(_main())
