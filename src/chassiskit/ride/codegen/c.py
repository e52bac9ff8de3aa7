"""A control law as C99 code for an ECU.

:func:`c_code` writes one law (:class:`chassiskit.ride.law.DiscreteLaw`) as a C99 source and
header with its coefficients in the code, static state, no allocation and no libm, in ``double``
or ``float``: ``<p>_init()``, ``<p>_reset()`` and ``<p>_step(const <p>_meas *, <p>_cmd *)`` with
``<p>`` the law's prefix (``ck_hinf``, ...). One step is one cycle of the kernel's law
(:func:`chassiskit.ride.engine.kernels.law_cycle`) in the same order of operations:

1. ``[c; xc+] = L [xc; m]`` with ``L = [[Cc, Dc], [Ac, Bc]]``, each row summed over its nonzeros in
   ascending column order of the law as :func:`chassiskit.ride.law.grouped` orders it (the
   kernel's and :mod:`chassiskit.ride.codegen.lawgen`'s order): written out term by term, or for a large dense
   block in float (the centralized law) a loop over a constant array, column by column
   (:data:`STRAIGHT_LINE_MAX`);
2. the upper level's constant allocation ``c <- T c`` when the law has one (paper A's hierarchical
   scheme: its body equations), then the end-stop guard when the law has one
   (:class:`chassiskit.ride.law.TravelGuard`);
3. per actuator: the carried shortfall of the previous cycle added (paper A step 6, when the law
   carries it), the semi-active rule (a damper's command kept only if ``c v <= 0``, ``v`` its
   extension velocity, one of the measurements), the force limit ``|c| <= u_max``; the new
   shortfall is ``cmd - clip(cmd)`` of this cycle's own command (:func:`chassiskit.ride.engine.kernels.shortfall`);
4. the anti-windup when the law has one: ``xc += Aw (force - cmd)``
   (:func:`chassiskit.ride.engine.kernels.back_calculate`).

Both precisions sum in the kernel's order (``cc -std=c99`` makes no fused multiply-adds, so the
``double`` code agrees with the Python law to rounding, not bit for bit). ``float`` rounds every
coefficient, measurement, state and product to float32; tried on the hierarchical law, a delta form of
the state update (``xc + ((Ac - I) xc + Bc m)``), a real Schur, a modal and a balanced realization did
not lower its difference from the Python law reliably (rounding the measurements alone accounts for
2.5e-6 of the largest force, the coefficients alone for 2.5e-6), so the law's own realization is kept.

A law's road feedforward (paper A's printed upper level: trigonometry and a 5x5 solve, least
squares when it is singular) is not exported: :func:`c_code` raises
:class:`~chassiskit.errors.InputError` for a law with one.

Compiling and running the code: :mod:`chassiskit.ride.codegen.compiler`; replaying a simulation's
measurements through the generated law to check it: :mod:`chassiskit.ride.codegen.replay`;
timing its step: :func:`chassiskit.ride.timing.c_step_ns`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...errors import InputError
from ..fullcar import ACTUATORS
from ..law import DiscreteLaw, block_groups, driven_actuators, grouped, guard_arrays, law_matrix
from ..metrics import DEFAULT_FORCE_LIMIT_N
from ..sensors import measurement_range

#: Precisions of the exported code -> the C type of its coefficients, states and arithmetic.
PRECISIONS = {"double": "double", "float": "float"}

#: Per precision: blocks of ``L`` with at most this many nonzeros are written out term by term, larger
#: ones loop over a constant array, column by column. Measured on the centralized law (1584 multiply-adds,
#: x86-64, gcc 12 -O2, best of 9 alternated rounds): double straight-line 221 ns, loop 642 ns (gcc leaves
#: that loop scalar); float loop 206 ns (vectorised, 4 lanes), straight-line 495 ns. Each the faster.
#: The sums are in the same order either way.
STRAIGHT_LINE_MAX = {"double": 10**6, "float": 400}

#: The flags the harness and the timing compile with (the generated file's build line ``cc -O2 -std=c99``), warnings on.
CFLAGS = ("-O2", "-std=c99", "-Wall", "-Wextra", "-pedantic")

#: The commands the law computes inside (the full car's actuators); the step writes the driven ones.
N_CMD = 8


@dataclass(frozen=True)
class CCode:
    """One law as C: file texts and the interface they define.

    Attributes
    ----------
    prefix : str
        Prefix of every public C name (``ck_hinf``); the files are ``<prefix>.c`` and ``<prefix>.h``.
    precision : {"double", "float"}
    measurements : tuple of str
        The law's measurements, in the order of the input array ``meas.m`` [SI].
    period_s : float
        Sample period the law was designed / discretised for [s].
    force_limit : float
        Actuator force limit built into the code [N].
    header, source, readme : str
        The texts of ``<prefix>.h``, ``<prefix>.c`` and ``README``.
    multiply_adds : int
        Multiply-adds of one step's linear part (the law's nonzeros and its allocation's).
    commands : tuple of str
        The actuators whose forces the step writes, in the order of ``cmd.force``
        (:func:`chassiskit.ride.law.driven_actuators`: ``fz_1..fz_4`` for a law on vertical actuators).
    """

    prefix: str
    precision: str
    measurements: tuple
    period_s: float
    force_limit: float
    header: str
    source: str
    readme: str
    multiply_adds: int
    commands: tuple = tuple(ACTUATORS)

    def files(self) -> dict:
        """``{file name: text}`` of the three files."""
        return {f"{self.prefix}.h": self.header, f"{self.prefix}.c": self.source, "README": self.readme}


def _literal(v: float, precision: str) -> str:
    # float: the shortest decimal of the float32 value itself (exact, so the compiler's rounding is moot)
    return repr(float(np.float32(v))) + "f" if precision == "float" else repr(float(v))


def _check_precision(precision: str) -> None:
    if precision not in PRECISIONS:
        raise InputError(f"must be one of {', '.join(PRECISIONS)}, got {precision!r}", where="--precision")


def _c_ident(name: str) -> str:
    return "".join(ch if ch.isalnum() else "_" for ch in name).upper()


def c_code(law: DiscreteLaw | None, *, precision: str = "double", force_limit: float = DEFAULT_FORCE_LIMIT_N,
           prefix: str | None = None, period_s: float | None = None, settable_limit: bool = False) -> CCode:
    """The C99 source, header and README of ``law`` (``None``: the passive car, zero commands).

    Parameters
    ----------
    law : DiscreteLaw or None
        The law (e.g. from :func:`chassiskit.study.case.build_law`).
    precision : {"double", "float"}
        C type of the coefficients, states and arithmetic.
    force_limit : float
        Actuator force limit [N], built into the code.
    prefix : str, optional
        Prefix of the C names; default ``ck_<law name>``.
    period_s : float, optional
        Sample period for the passive car's README [s] (a law carries its own).
    settable_limit : bool
        Hold the force limit in a static variable, ``force_limit`` at start, with a setter
        ``<p>_set_force_limit(u)`` [N] (the FMU's parameter, :mod:`chassiskit.ride.codegen.fmu`);
        default: a literal in the code.

    Raises
    ------
    InputError
        Unknown precision, a negative force limit, or a law with a road feedforward.

    Examples
    --------
    >>> from chassiskit.ride.control import semiactive
    >>> code = c_code(semiactive.skyhook(0.002), precision="float")
    >>> sorted(code.files()), code.measurements[:2], code.multiply_adds
    (['README', 'ck_skyhook.c', 'ck_skyhook.h'], ('body_z_vel_1', 'susp_vel_1'), 8)
    """
    _check_precision(precision)
    if not (np.isfinite(force_limit) and force_limit >= 0):
        raise InputError(f"must be >= 0 [N], got {force_limit}", where="--force-limit-n")
    name = "passive" if law is None else law.name
    commands = driven_actuators(law)
    nd = len(commands)
    if law is not None and law.feedforward is not None:
        raise InputError(f"controller '{name}' has a road feedforward ({law.feedforward.name}), which the C export "
                         "does not write: use an upper level without one", where="--controller")
    p = prefix or f"ck_{''.join(ch if ch.isalnum() else '_' for ch in name).lower()}"
    P = p.upper()
    real = PRECISIONS[precision]
    lit = lambda v: _literal(v, precision)  # noqa: E731
    meas = () if law is None else tuple(law.measurements)
    nm, nc = len(meas), (0 if law is None else law.Ac.shape[0])
    period = float(law.period_s if law is not None else (period_s if period_s is not None else 0.001))
    body, consts, macs = [], [], 0
    carry = law is not None and bool(law.carry_error)
    if law is not None:
        g = grouped(law)
        M = law_matrix(g)
        gm = [meas.index(s) for s in g.measurements]  # grouped measurement j is the caller's m[gm[j]]
        src = lambda j: f"xc[{j}]" if j < nc else f"m[{gm[j - nc]}]"  # noqa: E731
        macs = int(np.count_nonzero(M)) + (0 if g.allocation is None else int(np.count_nonzero(g.allocation)))
        covered = set()
        for k, group in enumerate(block_groups(g)):
            for b, (rb, cb) in enumerate(group):
                covered.update(int(r) for r in rb)
                B = M[np.ix_(rb, cb)]
                drives = [ACTUATORS[int(r)] for r in rb if r < N_CMD]
                n_states = int(np.sum(rb >= N_CMD))
                body.append(f"    /* {'local law' if len(drives) == 1 else 'law'} for {', '.join(drives) or 'no command'}: "
                            f"{n_states} states */")
                if np.count_nonzero(B) <= STRAIGHT_LINE_MAX[precision]:
                    for i, r in enumerate(rb):
                        terms = [f"{lit(B[i, j])} * {src(int(cb[j]))}" for j in np.flatnonzero(B[i])]
                        body.append(f"    o[{int(r)}] = " + (" +\n        ".join(terms) if terms else lit(0.0)) + ";")
                else:  # a dense block: column by column over a constant array, the rows contiguous (vectorises)
                    nr, ncb = rb.size, cb.size
                    V = np.ascontiguousarray(B.T)  # (ncb, nr)
                    consts.append(f"static const {real} V{k}_{b}[{ncb}][{nr}] = {{\n" + ",\n".join(
                        "    {" + ", ".join(lit(v) for v in row) + "}" for row in V) + "\n};")
                    consts.append(f"static const int R{k}_{b}[{nr}] = {{" + ", ".join(str(int(r)) for r in rb) + "};")
                    # the inputs of the block in column order: states, then the caller's measurements
                    cols = [f"xc[{int(c)}]" if c < nc else f"m[{gm[int(c) - nc]}]" for c in cb]
                    body += [f"    {{", f"        {real} t[{nr}] = {{{lit(0.0)}}};",
                             f"        const {real} x[{ncb}] = {{" + ", ".join(cols) + "};",
                             f"        int j, q;",
                             f"        for (j = 0; j < {ncb}; ++j)",
                             f"            for (q = 0; q < {nr}; ++q)",
                             f"                t[q] += V{k}_{b}[j][q] * x[j];",
                             f"        for (q = 0; q < {nr}; ++q)",
                             f"            o[R{k}_{b}[q]] = t[q];",
                             f"    }}"]
        for r in sorted(set(range(M.shape[0])) - covered):
            body.append(f"    o[{r}] = {lit(0.0)};")
        body.append(f"    for (i = 0; i < {N_CMD}; ++i) cmd[i] = o[i];")
        if nc:
            body.append(f"    for (i = 0; i < {nc}; ++i) xc[i] = o[{N_CMD} + i];")
        if g.allocation is not None:  # the upper level: c <- T c, zero coefficients skipped (as the kernel's sum)
            T = np.asarray(g.allocation, dtype=float)
            body.append("    /* upper level: the constant allocation of the local laws' requests, c <- T c */")
            for i in range(N_CMD):
                terms = [f"{lit(T[i, j])} * cmd[{j}]" for j in np.flatnonzero(T[i])]
                body.append(f"    t8[{i}] = " + (" +\n        ".join(terms) if terms else lit(0.0)) + ";")
            body.append(f"    for (i = 0; i < {N_CMD}; ++i) cmd[i] = t8[i];")
        if law.travel_guard is not None:  # the end-stop guard, as the engine evaluates it
            gi, gp = guard_arrays(law.travel_guard, meas, N_CMD)
            body.append("    /* end-stop guard: beyond the threshold the projected travel p = x + lead v is pushed back */")
            for i in np.flatnonzero(gp[:, 1] > 0):
                thr, k, lead = (lit(v) for v in gp[i])
                body += [f"    {{", f"        const {real} p = m[{gi[i, 0]}] + {lead} * m[{gi[i, 1]}];",
                         f"        const {real} e = (p < {lit(0.0)} ? -p : p) - {thr};",
                         f"        if (e > {lit(0.0)}) {{",
                         f"            if (p > {lit(0.0)}) cmd[{i}] -= {k} * e; else cmd[{i}] += {k} * e;",
                         f"        }}", f"    }}"]
                macs += 3
        semi = [i for i in range(N_CMD) if law.semi_active[i]]
        vrel = {i: meas.index(law.vrel[i]) for i in semi}
    else:
        body.append(f"    for (i = 0; i < {N_CMD}; ++i) cmd[i] = {lit(0.0)};")
        semi, vrel = [], {}
    limit = "u_max" if settable_limit else lit(force_limit)
    body.append("    /* per actuator: " + ("carried shortfall, " if carry else "") + ("semi-active rule, " if semi else "")
                + "force limit */")
    body.append(f"    for (i = 0; i < {N_CMD}; ++i) {{")
    body.append(f"        {real} c = {'cmd[i] + err[i]' if carry else 'cmd[i]'};")
    if semi:
        body.append("        if (SEMI_ACTIVE[i] && c * m[VREL[i]] > " + lit(0.0) + ") c = " + lit(0.0) + ";")
    body.append(f"        f = clip(c);")
    body.append("        fa[i] = f;")
    body.append("        if (f != c) sat = 1;")
    if carry:
        body.append("        err[i] = cmd[i] - clip(cmd[i]);  /* this cycle's own cut, carried once */")
    body.append("    }")
    windup = law is not None and law.anti_windup is not None and nc > 0
    if windup:  # the kernels' back_calculate: the part the limit stage took off, back into the state
        Aw = np.asarray(g.anti_windup, dtype=float)  # rows in the grouped state order, as xc here
        body.append("    /* anti-windup: d = force - cmd (what the limit stage took off), xc += Aw d */")
        body.append(f"    for (i = 0; i < {N_CMD}; ++i) d[i] = fa[i] - cmd[i];")
        for j in range(N_CMD):
            rows = np.flatnonzero(Aw[:, j])
            if rows.size:
                body.append(f"    if (d[{j}] != {lit(0.0)}) {{")
                body += [f"        xc[{int(i)}] += {lit(Aw[i, j])} * d[{j}];" for i in rows]
                body.append("    }")
    body.append("    /* the driven actuators' forces out, remembered for a step with a faulty measurement */")
    body += [f"    out->force[{k}] = last[{k}] = fa[{i}];" for k, i in enumerate(commands)]
    body.append("    out->saturated = sat;")
    body += ["    out->fault = 0;", "    out->fault_index = -1;"]
    # the measurement check, first: a faulty reading leaves the law's state and memory as they were
    check = []
    for j, sname in enumerate(meas):
        r = measurement_range(sname)
        cond = f"!(m[{j}] - m[{j}] == {lit(0.0)})" if r is None else f"!(m[{j}] >= {lit(-r)} && m[{j}] <= {lit(r)})"
        check.append(f"    if ({cond}) bad = {j};  /* {sname}: {'finite' if r is None else f'|m| <= {r:g}'} */")
    if check:
        check = (["    /* measurement check: NaN or outside its range -> hold the last forces, flag the fault */", "    bad = -1;"]
                 + check[::-1]  # the lowest faulty index last, so it is the one reported
                 + ["    if (bad >= 0) {",
                    f"        for (i = 0; i < {P}_N_CMD; ++i) out->force[i] = last[i];",
                    "        out->saturated = 0;", "        out->fault = 1;", "        out->fault_index = bad;",
                    "        return;", "    }"])
    body[:0] = check

    n_state = max(nc, 1)
    enum = ",\n".join(f"    {P}_M_{_c_ident(s)} = {j}" for j, s in enumerate(meas))
    cenum = ",\n".join(f"    {P}_F_{_c_ident(ACTUATORS[i])} = {k}" for k, i in enumerate(commands))
    header = f"""/* {p}.h: chassiskit controller '{name}' as C99 ({precision}). Generated by chassiskit.ride.codegen.c; do not edit.
 *
 * Call {p}_init() once, then {p}_step() every {period:g} s with the measurements of that instant;
 * {p}_reset() returns the law to its initial state. No allocation, no libm, static state (one instance).
 * Measurements and forces in SI units (m, m/s, m/s^2, rad, N); see README for the order and signs.
 */
#ifndef {P}_H
#define {P}_H

typedef {real} {p}_real;

#define {P}_N_MEAS {nm}
#define {P}_N_CMD {nd}
#define {P}_N_STATES {nc}
#define {P}_PERIOD_S {period!r}
#define {P}_FORCE_LIMIT_N {float(force_limit)!r}
#define {P}_MULTIPLY_ADDS {macs}
""" + (f"""
/* index of each measurement in {p}_meas.m */
enum {{
{enum}
}};
""" if nm else "") + f"""
typedef struct {{
    {p}_real m[{max(nm, 1)}];  /* the measurements in the order above{' (unused: the passive car reads none)' if not nm else ''} */
}} {p}_meas;

/* index of each actuator's force in {p}_cmd.force: the actuators the law drives */
enum {{
{cenum}
}};

typedef struct {{
    {p}_real force[{P}_N_CMD];  /* the driven actuators' forces, in the order above [N] */
    int saturated;  /* 1 if the force limit clipped a command this step */
    int fault;  /* 1 if a measurement was NaN or outside its range: the forces are the last step's, held */
    int fault_index;  /* the first such measurement's index in {p}_meas.m, -1 if none */
}} {p}_cmd;

void {p}_init(void);
void {p}_reset(void);
void {p}_step(const {p}_meas *in, {p}_cmd *out);
""" + (f"""void {p}_set_force_limit({p}_real u_max);  /* [N], >= 0; {p}_reset() leaves it */
""" if settable_limit else "") + f"""
#endif
"""
    tables = []
    if semi:
        tables.append(f"static const int SEMI_ACTIVE[{N_CMD}] = {{" + ", ".join("1" if i in semi else "0" for i in range(N_CMD)) + "};")
        tables.append(f"static const int VREL[{N_CMD}] = {{" + ", ".join(str(vrel.get(i, 0)) for i in range(N_CMD)) + "};")
    decl = [f"    {real} cmd[{N_CMD}];", f"    {real} fa[{N_CMD}];", f"    {real} f;", "    int i, sat = 0;"]
    if meas:
        decl.append("    int bad;")
    if law is not None:
        decl.insert(0, f"    {real} o[{N_CMD + nc}];")
        if law.allocation is not None:
            decl.insert(1, f"    {real} t8[{N_CMD}];")
        if law.anti_windup is not None and nc:
            decl.insert(1, f"    {real} d[{N_CMD}];")
        decl.append(f"    const {p}_real *m = in->m;")
    else:
        decl.append("    (void)in;")
    source = f"""/* {p}.c: chassiskit controller '{name}' as C99 ({precision}). Generated by chassiskit.ride.codegen.c; do not edit.
 * One step = one control cycle of chassiskit's kernel law, in its order of operations:
 * law products [cmd; xc+] = [[Cc, Dc], [Ac, Bc]] [xc; m]{', upper-level allocation cmd <- T cmd' if law is not None and law.allocation is not None else ''},
 * {'carried shortfall (paper A step 6), ' if carry else ''}{'semi-active rule, ' if semi else ''}force limit |f| <= {force_limit:g} N.
 */
#include "{p}.h"

static {real} xc[{n_state}];  /* the law's state{' (unused: a static law)' if not nc else ''} */
static {real} err[{N_CMD}];  /* the force limit's cut of the previous command, carried once{' (unused)' if not carry else ''} */
static {real} last[{nd}];  /* the forces of the last step, held on a step with a faulty measurement */
{"".join(x + chr(10) for x in consts + tables)}{f"static {real} u_max = {lit(force_limit)};  /* the force limit [N] */{chr(10)}" if settable_limit else ""}
static {real} clip({real} c)
{{
    if (c > {limit}) return {limit};
    if (c < -{limit}) return -{limit};
    return c;
}}

void {p}_reset(void)
{{
    int i;
    for (i = 0; i < {n_state}; ++i) xc[i] = {lit(0.0)};
    for (i = 0; i < {N_CMD}; ++i) err[i] = {lit(0.0)};
    for (i = 0; i < {nd}; ++i) last[i] = {lit(0.0)};
}}

void {p}_init(void)
{{
    {p}_reset();
}}
""" + (f"""
void {p}_set_force_limit({real} limit)
{{
    u_max = limit;
}}
""" if settable_limit else "") + f"""
void {p}_step(const {p}_meas *in, {p}_cmd *out)
{{
{chr(10).join(decl)}
{chr(10).join(body)}
}}
"""
    readme = _readme(p, name, precision, meas, period, force_limit, nc, macs, semi, vrel, carry,
                     law is not None and law.allocation is not None, None if law is None else law.travel_guard, windup,
                     commands)
    return CCode(p, precision, meas, period, float(force_limit), header, source, readme, macs,
                 tuple(ACTUATORS[i] for i in commands))


def _readme(p, name, precision, meas, period, force_limit, nc, macs, semi, vrel, carry, allocation, guard=None,
            windup=False, commands=tuple(range(N_CMD))) -> str:
    from ..fullcar import OUTPUT_UNITS

    lines = [f"chassiskit controller '{name}' as C99 ({precision})", "",
             f"Files: {p}.h, {p}.c (C99, no allocation, no libm, static state: one instance per program).",
             f"Build: cc -O2 -std=c99 -c {p}.c", "",
             f"Sample period: {period:g} s. Call {p}_init() once, then {p}_step(&meas, &cmd) every {period:g} s",
             f"with the measurements of that instant; the forces hold until the next step. {p}_reset() zeroes the state.",
             f"Force limit: |force| <= {force_limit:g} N on every actuator, built in.",
             f"States: {nc}; multiply-adds per step: {macs}.", "",
             "Inputs (meas.m[i], SI units: m, m/s, m/s^2, rad, rad/s; signals as chassiskit names them,",
             "chassiskit.ride.fullcar.StateSpaceModel.signal_rows and chassiskit.conventions):"]
    for j, s in enumerate(meas):
        u = OUTPUT_UNITS.get(s) or signal_unit(s)
        r = measurement_range(s)
        lines.append(f"  m[{j:2d}]  {s}  [{u}]  valid: " + ("finite" if r is None else f"|m| <= {r:g} {u}"))
    if not meas:
        lines.append("  none (the passive car: every force is 0)")
    lines += ["", "Outputs (cmd.force[k], N; positive as chassiskit's actuator forces; the actuators the law drives,",
              "the others' commands are 0 and not written):"]
    lines += [f"  force[{k}]  {ACTUATORS[i]}" for k, i in enumerate(commands)]
    lines.append("  saturated: 1 when the force limit clipped a command this step")
    lines.append("  fault: 1 when a measurement was NaN or outside its valid range (above); fault_index: the first")
    lines.append("  such measurement (-1: none)")
    if meas:
        lines += ["", "Faulty measurements: a step with any measurement NaN or outside its valid range changes nothing",
                  "inside the law (its state, the carried shortfall, the anti-windup) and returns the forces of the last",
                  "good step (0 before the first) with fault = 1, saturated = 0. The next step whose measurements are all",
                  "valid continues the law as though the faulty steps had not happened: the fault does not latch",
                  f"(count or latch it in the caller; {p}_reset() restarts the law)."]
    steps = (["measurement check: any m[j] NaN or outside its range -> hold the last forces, fault = 1, return"]
             if meas else [])
    steps.append("[cmd; xc+] = [[Cc, Dc], [Ac, Bc]] [xc; m]")
    if allocation:
        steps.append("upper level: cmd <- T cmd (the body equations' constant allocation of the eight local laws)")
    if guard is not None:
        steps.append(f"end-stop guard on force[{', '.join(str(c - 1) for c in guard.corners)}]: p = susp_travel + "
                     f"{guard.lead_s:g} s * susp_vel of that corner; where |p| > {guard.threshold_m:g} m, "
                     f"cmd -= sign(p) * {guard.stiffness_n_per_m:g} N/m * (|p| - {guard.threshold_m:g} m)")
    if carry:
        steps.append("c = cmd + err (the force limit's cut of the previous command, paper A step 6)")
    if semi:
        steps.append("semi-active actuators (" + ", ".join(f"force[{i}] on m[{vrel[i]}]" for i in semi)
                     + "): c = 0 when c * v > 0 (a damper cannot push along its extension velocity v)")
    steps.append(f"force = clip(c, +-{force_limit:g} N)" + ("; err = cmd - clip(cmd)" if carry else ""))
    if windup:
        steps.append("anti-windup: xc += Aw (force - cmd), the part the limit took off fed back into the law's state "
                     "(nothing when the limit does not act)")
    lines += ["", "Order of operations in one step (as chassiskit.ride.engine.kernels.law_cycle):"]
    lines += [f"  {i}. {s}" for i, s in enumerate(steps, 1)]
    return "\n".join(lines) + "\n"


def signal_unit(signal: str) -> str:
    """The unit of a measurement that is not an output channel (a state or a derived signal)."""
    angle = any(a in signal for a in ("pitch", "roll", "yaw", "phi", "theta", "psi"))
    if "acc" in signal:
        return "rad/s^2" if angle else "m/s^2"
    if "vel" in signal or "dot" in signal:
        return "rad/s" if angle else "m/s"
    return "rad" if angle else "m"
