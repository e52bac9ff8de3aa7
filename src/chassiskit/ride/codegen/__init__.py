"""A control law as code: C99 for an ECU (:mod:`.c`, compiled and run by :mod:`.compiler`), numba code
with its coefficients in it (:mod:`.lawgen`), and replaying a simulation's measurements through it (:mod:`.replay`)."""
