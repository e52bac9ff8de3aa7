"""The defaults of one ride case, written once.

The case model (:class:`chassiskit.study.case.Case`), its road (:class:`chassiskit.ride.road.RoadSpec`),
the actuator limit (:data:`chassiskit.ride.metrics.DEFAULT_FORCE_LIMIT_N`) and the CLI's help read
them here. The module imports nothing, so ``chassiskit ... --help`` can show the numbers without
loading the numerical stack.
"""

#: The generated road (ISO 8608 class of the vertical profile and of the lateral input, speed [km/h],
#: duration [s], time step [s], seed, left/right track coherence 0..1).
ROAD_CLASS = "D"
LATERAL_CLASS = "A"
SPEED_KMH = 60.0
DURATION_S = 20.0
DT_S = 0.001
SEED = 1
TRACK_COHERENCE = 0.0

#: Actuator force limit [N] (paper A: 2000 N) and control latency [s].
FORCE_LIMIT_N = 2000.0
LATENCY_S = 0.0

#: Each case field with a default here, by its name in the case model.
BY_FIELD = {"road_class": ROAD_CLASS, "lateral_class": LATERAL_CLASS, "speed_kmh": SPEED_KMH,
            "duration_s": DURATION_S, "dt_s": DT_S, "seed": SEED, "track_coherence": TRACK_COHERENCE,
            "force_limit": FORCE_LIMIT_N, "latency_s": LATENCY_S}
