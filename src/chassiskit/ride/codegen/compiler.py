"""Compiling and running generated C: the compiler (``$CC`` or ``cc``, run as ``cc -O2 -std=c99``) and a driver
that steps a compiled law once per row of recorded measurements."""

from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from ...errors import ChassiskitError, InputError
from ..fullcar import ACTUATORS
from .c import CFLAGS, CCode


class CompilerError(ChassiskitError, RuntimeError):
    """The C compiler is missing or rejected the generated code."""


def find_compiler() -> str | None:
    """The C compiler: ``$CC`` or ``cc`` on the PATH, or None."""
    return shutil.which(os.environ.get("CC") or "cc")


def compile_with(code: CCode, main: str, folder: Path, extra: tuple = ()) -> Path:
    """Compile ``code`` with the driver ``main`` (C source) in ``folder``; returns the executable.

    Raises
    ------
    CompilerError
        No compiler, or it failed.
    """
    cc = find_compiler()
    if cc is None:
        raise CompilerError("no C compiler found (set CC or install cc, e.g. apt-get install gcc)")
    for fname, text in code.files().items():
        (folder / fname).write_text(text)
    (folder / "main.c").write_text(main)
    exe = folder / "law"
    # two translation units, as on an ECU: the step is called, not inlined into the loop that drives it
    cmd = [cc, *CFLAGS, *extra, "-o", str(exe), str(folder / f"{code.prefix}.c"), str(folder / "main.c")]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise CompilerError(f"{' '.join(cmd)} failed: {r.stderr.strip()[:2000]}")
    return exe


def compile_warnings(code: CCode) -> str:
    """What the compiler says about the law's source with ``-Wall -Wextra -pedantic`` ('' when nothing)."""
    cc = find_compiler()
    if cc is None:
        raise CompilerError("no C compiler found (set CC or install cc, e.g. apt-get install gcc)")
    with tempfile.TemporaryDirectory(prefix="chassiskit-c-") as d:
        for fname, text in code.files().items():
            (Path(d) / fname).write_text(text)
        r = subprocess.run([cc, *CFLAGS, "-c", "-o", os.devnull, str(Path(d) / f"{code.prefix}.c")],
                           capture_output=True, text=True)
        if r.returncode != 0:
            raise CompilerError(r.stderr.strip()[:2000])
        return r.stderr


_RUN_MAIN = """#include <stdio.h>
#include <stdlib.h>
#include "{p}.h"
/* reads n rows of {nm} doubles (measurements), writes n rows of {nu} doubles (forces), a saturation byte,
   a fault byte and the fault index (int32) */
int main(int argc, char **argv)
{{
    long n, k;
    int i;
    FILE *fi, *fo;
    {p}_meas in;
    {p}_cmd out;
    double row[{nm1}], f[{nu}];
    unsigned char s, fl;
    int fi32;
    long reset_every;
    if (argc != 5) return 2;
    n = atol(argv[3]);
    reset_every = atol(argv[4]);
    fi = fopen(argv[1], "rb");
    fo = fopen(argv[2], "wb");
    if (!fi || !fo) return 3;
    {p}_init();
    for (k = 0; k < n; ++k) {{
        if ({nm} > 0 && fread(row, sizeof(double), {nm}, fi) != {nm}) return 4;
        for (i = 0; i < {nm}; ++i) in.m[i] = ({p}_real)row[i];
        if (reset_every > 0 && k > 0 && k % reset_every == 0) {p}_reset();
        {p}_step(&in, &out);
        for (i = 0; i < {nu}; ++i) f[i] = (double)out.force[i];
        s = (unsigned char)out.saturated;
        fl = (unsigned char)out.fault;
        fi32 = out.fault_index;
        if (fwrite(f, sizeof(double), {nu}, fo) != {nu} || fwrite(&s, 1, 1, fo) != 1 || fwrite(&fl, 1, 1, fo) != 1
            || fwrite(&fi32, sizeof(int), 1, fo) != 1) return 5;
    }}
    fclose(fi);
    fclose(fo);
    return 0;
}}
"""


def run_c(code: CCode, meas: np.ndarray, reset_every: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Compile ``code`` with a driver and run its step once per row of ``meas`` (n, n_meas), from init
    (and, with ``reset_every`` > 0, calling its reset before every ``reset_every``-th row).

    Returns the forces (n, 8) [N] in the full car's actuator order (:data:`chassiskit.ride.fullcar.ACTUATORS`,
    as a simulation's applied forces: the step writes those of ``code.commands``, the others are 0) and the
    saturation flags (n,). Compiled in a temporary folder.
    """
    forces, sat, _, _ = run_c_faults(code, meas, reset_every)
    return forces, sat


def run_c_faults(code: CCode, meas: np.ndarray, reset_every: int = 0):
    """:func:`run_c` with the step's fault outputs: ``(forces, saturated, fault (n,) bool, fault_index (n,) int)``."""
    meas = np.ascontiguousarray(meas, dtype=np.float64)
    if meas.ndim != 2 or meas.shape[1] != len(code.measurements):
        raise InputError(f"expected (n, {len(code.measurements)}) measurements, got shape {meas.shape}", where="meas")
    n = meas.shape[0]
    nu = len(code.commands)
    main = _RUN_MAIN.format(p=code.prefix, nm=len(code.measurements), nm1=max(len(code.measurements), 1), nu=nu)
    with tempfile.TemporaryDirectory(prefix="chassiskit-c-") as d:
        folder = Path(d)
        exe = compile_with(code, main, folder)
        meas.tofile(folder / "meas.bin")
        r = subprocess.run([str(exe), str(folder / "meas.bin"), str(folder / "cmd.bin"), str(n), str(int(reset_every))], capture_output=True)
        if r.returncode != 0:
            raise CompilerError(f"the compiled law's driver exited with status {r.returncode}")
        raw = np.fromfile(folder / "cmd.bin", dtype=np.uint8)
    rec = raw.reshape(n, nu * 8 + 2 + 4)
    driven = rec[:, :nu * 8].copy().view(np.float64).reshape(n, nu)
    forces = np.zeros((n, len(ACTUATORS)))
    forces[:, [ACTUATORS.index(a) for a in code.commands]] = driven
    index = rec[:, nu * 8 + 2:].copy().view(np.int32).reshape(n)
    return forces, rec[:, nu * 8].astype(bool), rec[:, nu * 8 + 1].astype(bool), index.astype(np.int64)
