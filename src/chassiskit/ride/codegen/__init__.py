"""A control law as code: C99 for an ECU (:mod:`.c`, compiled and run by :mod:`.compiler`), FMI 2.0 FMUs of
the law and the car (:mod:`.fmu`), numba code
with its coefficients in it (:mod:`.lawgen`), and replaying a simulation's measurements through it (:mod:`.replay`)."""
