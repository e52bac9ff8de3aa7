"""A control law and the linear car as FMI 2.0 co-simulation FMUs.

:func:`law_fmu` wraps the C99 of :func:`chassiskit.ride.codegen.c.c_code` (the same code as
``ride export-c``, its force limit made a parameter) behind the FMI 2.0 co-simulation interface;
:func:`plant_fmu` writes the car's exact discretisation at one step as C. :func:`write_fmu`
compiles either for this platform and writes the archive: ``modelDescription.xml``,
``binaries/<platform>/<modelIdentifier>.so`` and ``sources/`` (the C files, listed in the model
description, so any importer can rebuild the binary). The C files are self-contained: they declare
the FMI 2.0 types they use instead of including the standard headers, so the FMU builds with a
plain C99 compiler.

Law FMU. Inputs: the law's measurements (:attr:`chassiskit.ride.law.DiscreteLaw.measurements`,
chassiskit's signal names and SI units); outputs: the commands of the actuators the law drives
(:attr:`chassiskit.ride.codegen.c.CCode.commands`: ``fz_1..fz_4, fy_1..fy_4``, or ``fz_1..fz_4`` for a
law on vertical actuators) [N], ``saturated`` and ``fault`` (a measurement NaN or outside its valid
range, :mod:`chassiskit.ride.codegen.c`: the commands held); parameter ``force_limit_n`` [N]. A doStep from ``t`` runs one
control cycle when ``t`` has reached the law's next sample instant: with ``t0`` the start time and
``P`` the period, cycle ``n = floor((t - t0) / P + 1e-6)`` runs at the first doStep whose ``n``
exceeds the last cycle's. The cycle reads the inputs as set before that doStep and its commands are
the outputs from then on, held until the next cycle. A communication step longer than ``P`` is
refused (fmi2Error): the law would run slower than it was designed for. The generated law keeps
its state in static variables, so one instance per process (``canBeInstantiatedOnlyOncePerProcess``).

The inputs are built by one function, :func:`law_inputs`: the law's measurements as the simulator
forms them. On the production sensors (``--sensors ecu``) they are the ECU signals themselves (body
and wheel accelerometers, travel sensors, :func:`chassiskit.ride.sensors.signals`), which the car FMU
outputs by the same names, so no mapping is needed; with ``--actuators vertical`` the outputs are
``fz_1..fz_4``.

Car FMU. Inputs: the actuator forces ``fz_1..fy_4`` [N] and the road displacements
``zr_1..yr_4`` [m]; outputs: every channel ``ride simulate`` writes
(:data:`chassiskit.ride.fullcar.OUTPUTS`), every state and every extra signal of the model
(:attr:`chassiskit.ride.fullcar.StateSpaceModel.signals`), so any law's measurements, by the same
names. It steps the discretisation ``ride simulate`` steps (:func:`chassiskit.ride.discretize.discretize`:
forces held, road linear between samples) in the shifted state ``z = x - Bw1 w``
(:func:`chassiskit.ride.discretize.shift_foh`), where the road's first-order hold needs no look-ahead:
``z+ = Ad z + Bu u + Bw w_k`` and ``y = C z + Du u + Dw w``. The outputs therefore depend on the
inputs directly (set the inputs of ``t_k``, read the outputs of ``t_k``, then doStep). The step is
fixed at export (``--dt-s``); a doStep of any other size returns fmi2Error with a logged message.
At the end of initialisation the state is the static equilibrium on the road inputs set then, with no
force (parameter ``start_at_equilibrium``, default true, as ``ride simulate``'s ``start="equilibrium"``),
or rest (``x = 0``).
"""

from __future__ import annotations

import hashlib
import os
import platform
import subprocess
import tempfile
import uuid
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from ... import __version__
from ...conventions import GLOSSARY
from ...errors import InputError
from ...files import atomic_path
from .. import fullcar
from ..discretize import discretize, shift_foh
from ..law import DiscreteLaw
from ..metrics import DEFAULT_FORCE_LIMIT_N
from .c import c_code, signal_unit
from .compiler import CompilerError, find_compiler

#: SI base-unit exponents of every unit a variable carries (FMI 2.0 ``UnitDefinitions``).
UNITS = {"m": {"m": 1}, "m/s": {"m": 1, "s": -1}, "m/s^2": {"m": 1, "s": -2}, "rad": {"rad": 1},
         "rad/s": {"rad": 1, "s": -1}, "rad/s^2": {"rad": 1, "s": -2}, "N": {"kg": 1, "m": 1, "s": -2}}

#: Relative tolerance on a communication step against the car's fixed step.
STEP_RTOL = 1e-6

#: The compiler flags of the shipped binary.
SO_FLAGS = ("-O2", "-std=c99", "-shared", "-fPIC", "-fvisibility=hidden")


@dataclass(frozen=True)
class Variable:
    """One FMI scalar variable: ``kind`` "Real" or "Boolean", ``causality`` input/output/parameter."""

    name: str
    causality: str
    kind: str = "Real"
    unit: str | None = None
    start: float | bool | None = None
    description: str = ""


@dataclass(frozen=True)
class Fmu:
    """An FMU's model description and C sources, before compiling (:func:`write_fmu`).

    ``variables`` are numbered in order: variable ``i`` has value reference ``i`` (and index ``i + 1``).
    ``sources`` maps file names to texts, the ``.c`` files compiled together.
    """

    model_identifier: str
    model_name: str
    description: str
    variables: tuple
    sources: dict
    step_s: float
    variable_step: bool
    once_per_process: bool
    feedthrough: bool
    guid: str = field(default="")

    def model_description(self) -> str:
        """The text of ``modelDescription.xml``."""
        q = quoteattr
        units = sorted({v.unit for v in self.variables if v.unit})
        lines = ['<?xml version="1.0" encoding="UTF-8"?>',
                 f'<fmiModelDescription fmiVersion="2.0" modelName={q(self.model_name)} guid={q(self.guid)}',
                 f'  description={q(self.description)} generationTool={q("chassiskit " + __version__)}',
                 '  variableNamingConvention="flat" numberOfEventIndicators="0">',
                 f'  <CoSimulation modelIdentifier={q(self.model_identifier)} needsExecutionTool="false"',
                 f'    canHandleVariableCommunicationStepSize="{str(self.variable_step).lower()}"',
                 '    canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false"',
                 f'    canBeInstantiatedOnlyOncePerProcess="{str(self.once_per_process).lower()}"',
                 '    canNotUseMemoryManagementFunctions="false" canGetAndSetFMUstate="false"',
                 '    canSerializeFMUstate="false" providesDirectionalDerivative="false">',
                 '    <SourceFiles>']
        lines += [f'      <File name={q(n)}/>' for n in self.sources if n.endswith(".c")]
        lines += ['    </SourceFiles>', '  </CoSimulation>', '  <UnitDefinitions>']
        for u in units:
            base = " ".join(f'{k}="{e}"' for k, e in UNITS[u].items())
            lines.append(f'    <Unit name={q(u)}><BaseUnit {base}/></Unit>')
        lines += ['  </UnitDefinitions>', '  <LogCategories>', '    <Category name="logStatusError"/>',
                  '    <Category name="logStatusWarning"/>', '  </LogCategories>',
                  f'  <DefaultExperiment startTime="0" stepSize="{self.step_s!r}"/>', '  <ModelVariables>']
        for vr, v in enumerate(self.variables):
            variability = {"input": "continuous", "parameter": "fixed"}.get(
                v.causality, "continuous" if self.feedthrough else "discrete")
            if v.kind == "Boolean" and variability == "continuous":
                variability = "discrete"
            attrs = f'name={q(v.name)} valueReference="{vr}" causality="{v.causality}" variability="{variability}"'
            if v.causality == "parameter":
                attrs += ' initial="exact"'
            lines.append(f'    <!-- index {vr + 1} -->')
            lines.append(f'    <ScalarVariable {attrs} description={q(v.description)}>')
            inner = []
            if v.unit:
                inner.append(f'unit={q(v.unit)}')
            if v.start is not None:
                inner.append(f'start="{str(v.start).lower() if isinstance(v.start, bool) else repr(float(v.start))}"')
            lines.append(f'      <{v.kind} {" ".join(inner)}/>'.replace(" />", "/>"))
            lines.append('    </ScalarVariable>')
        lines += ['  </ModelVariables>', '  <ModelStructure>', '    <Outputs>']
        outs = [i + 1 for i, v in enumerate(self.variables) if v.causality == "output"]
        # the law's outputs change only at a doStep (no direct feedthrough); the car's follow its inputs
        dep = "" if self.feedthrough else ' dependencies=""'
        lines += [f'      <Unknown index="{i}"{dep}/>' for i in outs]
        lines += ['    </Outputs>', '    <InitialUnknowns>']
        lines += [f'      <Unknown index="{i}"{dep}/>' for i in outs]
        lines += ['    </InitialUnknowns>', '  </ModelStructure>', '</fmiModelDescription>']
        return "\n".join(lines) + "\n"

    def with_guid(self) -> "Fmu":
        """This FMU with its GUID: a UUID from the hash of its description and sources (the same
        export, the same GUID), written into the model description and the wrapper."""
        h = hashlib.sha256(self.model_description().encode())
        for name, text in sorted(self.sources.items()):
            h.update(name.encode() + b"\0" + text.encode())
        guid = "{" + str(uuid.UUID(bytes=h.digest()[:16], version=4)) + "}"
        sources = {n: t.replace("@GUID@", guid) for n, t in self.sources.items()}
        return Fmu(self.model_identifier, self.model_name, self.description, self.variables, sources, self.step_s,
                   self.variable_step, self.once_per_process, self.feedthrough, guid)


def _unit_of(name: str) -> str:
    if name in fullcar.OUTPUT_UNITS:
        return fullcar.OUTPUT_UNITS[name]
    if name in GLOSSARY and GLOSSARY[name].unit in UNITS:
        return GLOSSARY[name].unit
    dof = name[:-4] if name.endswith("_dot") else name
    if dof in fullcar.DOF:
        u = fullcar.DOF_UNITS[fullcar.DOF.index(dof)]
        return u + "/s" if name.endswith("_dot") else u
    return signal_unit(name)


def _describe(name: str) -> str:
    return GLOSSARY[name].description if name in GLOSSARY else name


def law_inputs(law: DiscreteLaw | None) -> tuple:
    """The law FMU's inputs: the signals the law reads, in its order (the passive car reads none)."""
    return () if law is None else tuple(law.measurements)


def _c_array(name: str, M: np.ndarray) -> str:
    M = np.atleast_2d(np.asarray(M, dtype=float))
    rows = ",\n".join("    {" + ", ".join(repr(float(v)) for v in row) + "}" for row in M)
    return f"static const double {name}[{M.shape[0]}][{M.shape[1]}] = {{\n{rows}\n}};\n"


def law_fmu(law: DiscreteLaw | None, *, force_limit: float = DEFAULT_FORCE_LIMIT_N,
            period_s: float | None = None) -> Fmu:
    """The FMU of ``law`` (``None``: the passive car, zero commands) with the force limit [N] as
    the start of its parameter ``force_limit_n``.

    Raises
    ------
    InputError
        What :func:`chassiskit.ride.codegen.c.c_code` refuses (a road feedforward, a bad limit).

    Examples
    --------
    >>> from chassiskit.ride.control import semiactive
    >>> f = law_fmu(semiactive.skyhook(0.002))
    >>> f.model_identifier, [v.name for v in f.variables][:2], f.guid[:1]
    ('ck_skyhook', ['body_z_vel_1', 'susp_vel_1'], '{')
    """
    code = c_code(law, precision="double", force_limit=force_limit, period_s=period_s, settable_limit=True)
    p, P = code.prefix, code.prefix.upper()
    ins = law_inputs(law)
    nm = len(ins)
    variables = [Variable(s, "input", unit=_unit_of(s), start=0.0, description=_describe(s)) for s in ins]
    variables += [Variable(a, "output", unit="N", description=f"actuator force command {a}, held between cycles")
                  for a in code.commands]
    nout = len(code.commands)
    variables.append(Variable("force_limit_n", "parameter", unit="N", start=float(force_limit),
                              description="actuator force limit |f| <= force_limit_n"))
    variables.append(Variable("saturated", "output", kind="Boolean",
                              description="the force limit clipped a command in the last cycle"))
    variables.append(Variable("fault", "output", kind="Boolean",
                              description="a measurement of the last cycle was NaN or outside its valid range: "
                                          "the commands are the previous cycle's, held"))
    vr_out, vr_lim, vr_sat = nm, nm + nout, nm + nout + 1
    vr_fault = vr_sat + 1
    model = f"""#include "{p}.h"

#define NM {nm}
#define NOUT {nout}
#define VR_OUT {vr_out}
#define VR_LIMIT {vr_lim}
#define VR_SAT {vr_sat}
#define VR_FAULT {vr_fault}
#define N_VR {vr_fault + 1}

typedef struct {{
    double in[NM + 1];
    double out[NOUT];
    int sat;
    int fault;
    double force_limit;
    long last_cycle;
}} Model;
@FUNCTIONS@

static int live = 0;  /* the generated law's state is static: one instance per process */
static const long n_meas = NM;  /* a variable: no always-false comparison when the law reads none */

static void model_defaults(Model *m)
{{
    int i;
    for (i = 0; i < NM + 1; ++i) m->in[i] = 0.0;
    for (i = 0; i < NOUT; ++i) m->out[i] = 0.0;
    m->sat = 0;
    m->fault = 0;
    m->force_limit = {float(force_limit)!r};
    m->last_cycle = -1;
}}

static int model_claim(void)
{{
    if (live) return 0;
    live = 1;
    return 1;
}}

static void model_release(void) {{ live = 0; }}

static fmi2Status model_start(Instance *c)
{{
    Model *m = &c->model;
    int i;
    if (!(m->force_limit >= 0.0)) {{  /* also NaN */
        logError(c, "force_limit_n must be >= 0 [N], got %g", m->force_limit);
        return fmi2Error;
    }}
    {p}_init();
    {p}_set_force_limit(({p}_real)m->force_limit);
    for (i = 0; i < NOUT; ++i) m->out[i] = 0.0;
    m->sat = 0;
    m->fault = 0;
    m->last_cycle = -1;
    return fmi2OK;
}}

static fmi2Status model_get_real(Instance *c, fmi2ValueReference vr, fmi2Real *v)
{{
    Model *m = &c->model;
    if ((long)vr < n_meas) *v = m->in[vr];
    else if (vr < VR_OUT + NOUT) *v = m->out[vr - VR_OUT];
    else if (vr == VR_LIMIT) *v = m->force_limit;
    else return fmi2Error;
    return fmi2OK;
}}

static fmi2Status model_set_real(Instance *c, fmi2ValueReference vr, fmi2Real v)
{{
    Model *m = &c->model;
    if ((long)vr < n_meas) m->in[vr] = v;
    else if (vr == VR_LIMIT) {{
        if (c->state == STEP_MODE) {{
            logError(c, "force_limit_n is fixed after initialisation");
            return fmi2Error;
        }}
        m->force_limit = v;
    }}
    else return fmi2Error;
    return fmi2OK;
}}

static fmi2Status model_get_boolean(Instance *c, fmi2ValueReference vr, fmi2Boolean *v)
{{
    if (vr == VR_SAT) *v = c->model.sat ? fmi2True : fmi2False;
    else if (vr == VR_FAULT) *v = c->model.fault ? fmi2True : fmi2False;
    else return fmi2Error;
    return fmi2OK;
}}

static fmi2Status model_set_boolean(Instance *c, fmi2ValueReference vr, fmi2Boolean v)
{{
    (void)c; (void)vr; (void)v;
    return fmi2Error;
}}

static fmi2Status model_step(Instance *c, fmi2Real t, fmi2Real h)
{{
    Model *m = &c->model;
    const double period = {P}_PERIOD_S;
    long n;
    int i;
    if (h > period * (1.0 + 1e-9)) {{
        logError(c, "communication step %g s is longer than the law's period %g s: export the law at a period "
                    ">= the step (--control-period-s)", h, period);
        return fmi2Error;
    }}
    if (t < c->start_time - 1e-9 * period) {{
        logError(c, "doStep at t = %g s before the start time %g s", t, c->start_time);
        return fmi2Error;
    }}
    n = (long)((t - c->start_time) / period + 1e-6);  /* >= 0: truncation is floor */
    if (n > m->last_cycle) {{  /* the law's next sample instant is reached: one control cycle */
        {p}_meas meas;
        {p}_cmd cmd;
        for (i = 0; i < NM; ++i) meas.m[i] = ({p}_real)m->in[i];
        {"meas.m[0] = 0;" if nm == 0 else ""}
        {p}_step(&meas, &cmd);
        for (i = 0; i < NOUT; ++i) m->out[i] = (double)cmd.force[i];
        m->sat = cmd.saturated;
        m->fault = cmd.fault;
        m->last_cycle = n;
    }}
    return fmi2OK;
}}
"""
    sources = dict(code.files())
    sources.pop("README")
    sources[f"fmi2_{p}.c"] = _wrapper(p, model, vr_count=vr_fault + 1)
    sources["README"] = code.readme + _LAW_NOTE.format(p=p)
    name = "passive" if law is None else law.name
    return Fmu(p, f"chassiskit controller {name}", f"chassiskit controller '{name}' (period {code.period_s:g} s), "
               "measurements in, actuator force commands out", tuple(variables), sources, code.period_s,
               variable_step=True, once_per_process=True, feedthrough=False).with_guid()


_LAW_NOTE = """
FMU wrapper: fmi2_{p}.c (FMI 2.0 co-simulation). Build: cc -O2 -std=c99 -shared -fPIC -o {p}.so *.c
"""


def plant_signals(model: fullcar.StateSpaceModel) -> tuple:
    """The car FMU's outputs: the output channels, the states, then the extra signals (the road
    inputs ``zr_i``, ``yr_i`` are the FMU's inputs and not repeated)."""
    extra = [s for s in model.signals if s not in fullcar.ROAD_INPUTS]
    return tuple(model.outputs) + tuple(model.states) + tuple(extra)


def plant_fmu(model: fullcar.StateSpaceModel, dt: float = 0.001, *, name: str = "car") -> Fmu:
    """The car ``model`` stepped at ``dt`` [s] as a co-simulation FMU (module docstring); ``name``
    (the vehicle's) goes into its model name, its ``modelIdentifier`` is ``ck_car``.

    Raises
    ------
    InputError
        A step that is not positive and finite, a model with another input layout than the full
        car's, or one whose static equilibrium does not exist (a singular ``A``).
    """
    if not (np.isfinite(dt) and dt > 0):
        raise InputError(f"must be a positive time step [s], got {dt}", where="--dt-s")
    if tuple(model.inputs) != fullcar.INPUTS:
        raise InputError(f"the car FMU takes the full car's inputs {', '.join(fullcar.INPUTS)}", where="vehicle")
    nu = model.n_actuators
    nx = model.A.shape[0]
    Ad, Bu, Bw0, Bw1 = discretize(model.A, model.B[:, :nu], model.B[:, nu:], dt)
    names = plant_signals(model)
    Cy, Dy = model.signal_rows(names)
    Bw, Dwz = shift_foh(Ad, Bu, Bw0, Bw1, Cy, Dy[:, nu:])
    try:
        E = np.linalg.solve(model.A, -model.B[:, nu:])  # equilibrium per road input (engine.prepare.equilibrium_state)
    except np.linalg.LinAlgError:
        raise InputError("the car has no static equilibrium (its A matrix is singular): a mode without stiffness",
                         where="vehicle") from None
    if not all(np.all(np.isfinite(M)) for M in (Ad, Bu, Bw, Cy, Dy, Dwz, E)):
        raise InputError("the car's discretisation is not finite (masses, stiffnesses out of range)", where="vehicle")
    ny = len(names)
    variables = [Variable(a, "input", unit="N", start=0.0, description=f"actuator force {a}, held over the step")
                 for a in fullcar.ACTUATORS]
    variables += [Variable(r, "input", unit="m", start=0.0, description=_describe(r) + " (linear between steps)")
                  for r in fullcar.ROAD_INPUTS]
    variables += [Variable(s, "output", unit=_unit_of(s), description=_describe(s)) for s in names]
    variables.append(Variable("start_at_equilibrium", "parameter", kind="Boolean", start=True,
                              description="start at the static equilibrium on the initial road inputs (else at rest)"))
    p = "ck_car"
    data = "".join([_c_array("AD", Ad), _c_array("BU", Bu), _c_array("BW", Bw), _c_array("CY", Cy),
                    _c_array("DU", Dy[:, :nu]), _c_array("DW", Dwz), _c_array("Z_EQ", E - Bw1),
                    _c_array("Z_REST", -Bw1)])
    model_c = f"""#define NX {nx}
#define NY {ny}
#define VR_Y 16
#define VR_EQ {16 + ny}
#define STEP_S {float(dt)!r}

/* the car's exact discretisation at STEP_S (forces held, road linear between samples), shifted state
 * z = x - Bw1 w: z+ = AD z + BU u + BW w, y = CY z + DU u + DW w; Z_EQ, Z_REST: z0 per road input */
{data}
typedef struct {{
    double z[NX];
    double zn[NX];
    double u[8];
    double w[8];
    int equilibrium;
}} Model;
@FUNCTIONS@

static void model_defaults(Model *m)
{{
    int i;
    for (i = 0; i < NX; ++i) m->z[i] = 0.0;
    for (i = 0; i < 8; ++i) m->u[i] = m->w[i] = 0.0;
    m->equilibrium = 1;
}}

static int model_claim(void) {{ return 1; }}

static void model_release(void) {{ }}

static void initial_state(Model *m)
{{
    int i, j;
    for (i = 0; i < NX; ++i) {{
        double s = 0.0;
        for (j = 0; j < 8; ++j) s += (m->equilibrium ? Z_EQ[i][j] : Z_REST[i][j]) * m->w[j];
        m->z[i] = s;
    }}
}}

static fmi2Status model_start(Instance *c)
{{
    initial_state(&c->model);
    return fmi2OK;
}}

static fmi2Status model_get_real(Instance *c, fmi2ValueReference vr, fmi2Real *v)
{{
    Model *m = &c->model;
    if (vr < 8) *v = m->u[vr];
    else if (vr < 16) *v = m->w[vr - 8];
    else if (vr < VR_Y + NY) {{
        const int k = (int)(vr - VR_Y);
        double y = 0.0;
        int i;
        if (c->state != STEP_MODE) initial_state(m);  /* initialisation: the state follows the inputs */
        for (i = 0; i < NX; ++i) y += CY[k][i] * m->z[i];
        for (i = 0; i < 8; ++i) y += DU[k][i] * m->u[i];
        for (i = 0; i < 8; ++i) y += DW[k][i] * m->w[i];
        *v = y;
    }}
    else return fmi2Error;
    return fmi2OK;
}}

static fmi2Status model_set_real(Instance *c, fmi2ValueReference vr, fmi2Real v)
{{
    Model *m = &c->model;
    if (vr < 8) m->u[vr] = v;
    else if (vr < 16) m->w[vr - 8] = v;
    else return fmi2Error;
    return fmi2OK;
}}

static fmi2Status model_get_boolean(Instance *c, fmi2ValueReference vr, fmi2Boolean *v)
{{
    if (vr != VR_EQ) return fmi2Error;
    *v = c->model.equilibrium ? fmi2True : fmi2False;
    return fmi2OK;
}}

static fmi2Status model_set_boolean(Instance *c, fmi2ValueReference vr, fmi2Boolean v)
{{
    if (vr != VR_EQ) return fmi2Error;
    if (c->state == STEP_MODE) {{
        logError(c, "start_at_equilibrium is fixed after initialisation");
        return fmi2Error;
    }}
    c->model.equilibrium = v ? 1 : 0;
    return fmi2OK;
}}

static fmi2Status model_step(Instance *c, fmi2Real t, fmi2Real h)
{{
    Model *m = &c->model;
    int i, j;
    double d = h - STEP_S;
    (void)t;
    if (d < 0) d = -d;
    if (d > {STEP_RTOL!r} * STEP_S) {{
        logError(c, "communication step %.17g s: this car steps only at %.17g s (export it with --dt-s)", h, STEP_S);
        return fmi2Error;
    }}
    for (i = 0; i < NX; ++i) {{
        double s = 0.0;
        for (j = 0; j < NX; ++j) s += AD[i][j] * m->z[j];
        for (j = 0; j < 8; ++j) s += BU[i][j] * m->u[j];
        for (j = 0; j < 8; ++j) s += BW[i][j] * m->w[j];
        m->zn[i] = s;
    }}
    for (i = 0; i < NX; ++i) {{
        m->z[i] = m->zn[i];
        if (!(m->z[i] - m->z[i] == 0.0)) {{
            logError(c, "the state went non-finite at t = %g s", t + h);
            return fmi2Error;
        }}
    }}
    return fmi2OK;
}}
"""
    sources = {f"fmi2_{p}.c": _wrapper(p, model_c, vr_count=16 + ny + 1),
               "README": (f"chassiskit car '{name}' as an FMI 2.0 co-simulation FMU, fixed step {dt:g} s.\n"
                          f"Build: cc -O2 -std=c99 -shared -fPIC -o {p}.so fmi2_{p}.c\n")}
    return Fmu(p, f"chassiskit car {name}", f"chassiskit linear full car '{name}', exact discretisation at {dt:g} s",
               tuple(variables), sources, float(dt), variable_step=False, once_per_process=False,
               feedthrough=True).with_guid()


def platform_folder() -> tuple[str, str]:
    """``(binaries folder, shared-library suffix)`` of this platform in FMI 2.0's names.

    Raises
    ------
    InputError
        A platform the export does not build for (64-bit Linux and macOS).
    """
    system, bits = platform.system(), 64 if platform.architecture()[0] == "64bit" else 32
    if system == "Linux":
        return f"linux{bits}", ".so"
    if system == "Darwin":
        return "darwin64", ".dylib"
    raise InputError(f"builds on 64-bit Linux and macOS, not {system}", where="export-fmu")


def compile_fmu(fmu: Fmu, folder: Path) -> Path:
    """Compile ``fmu``'s sources in ``folder`` into its shared library; returns its path.

    Raises
    ------
    CompilerError
        No C compiler, or it failed.
    """
    cc = find_compiler()
    if cc is None:
        raise CompilerError("no C compiler found (set CC or install cc, e.g. apt-get install gcc): "
                            "an FMU needs its binary")
    for n, text in fmu.sources.items():
        (folder / n).write_text(text)
    _, suffix = platform_folder()
    lib = folder / (fmu.model_identifier + suffix)
    cmd = [cc, *SO_FLAGS, "-o", str(lib), *(str(folder / n) for n in fmu.sources if n.endswith(".c"))]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise CompilerError(f"{' '.join(cmd)} failed: {r.stderr.strip()[:2000]}")
    return lib


def write_fmu(fmu: Fmu, out: str | os.PathLike) -> Path:
    """Compile ``fmu`` and write the archive to ``out`` atomically (nothing at ``out`` on failure)."""
    out = Path(out)
    binaries, _ = platform_folder()
    with tempfile.TemporaryDirectory(prefix="chassiskit-fmu-") as d:
        lib = compile_fmu(fmu, Path(d))
        with atomic_path(out) as tmp:
            with zipfile.ZipFile(tmp, "w", compression=zipfile.ZIP_DEFLATED) as z:
                z.writestr("modelDescription.xml", fmu.model_description())
                z.write(lib, f"binaries/{binaries}/{lib.name}")
                for n, text in fmu.sources.items():
                    z.writestr(f"sources/{n}", text)
    return out


def _wrapper(p: str, model: str, vr_count: int) -> str:
    """The FMI 2.0 co-simulation functions around ``model`` (which defines ``Model`` and its hooks)."""
    types, functions = model.split("@FUNCTIONS@")
    return (_WRAPPER_HEAD.format(p=p) + types + _INSTANCE + functions
            + _WRAPPER_TAIL.replace("@VR_COUNT@", str(vr_count)))


_WRAPPER_HEAD = """/* fmi2_{p}.c: FMI 2.0 co-simulation interface of {p}. Generated by chassiskit.ride.codegen.fmu; do not edit.
 * Self-contained: the FMI 2.0 types this file uses are declared here, as the standard's headers declare them. */
#include <stddef.h>
#include <stdio.h>
#include <stdarg.h>
#include <string.h>

#define GUID "@GUID@"

#if defined(_WIN32)
#define FMI2_EXPORT __declspec(dllexport)
#else
#define FMI2_EXPORT __attribute__((visibility("default")))
#endif

typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef char fmi2Char;
typedef const fmi2Char *fmi2String;
typedef char fmi2Byte;
#define fmi2True 1
#define fmi2False 0

typedef enum {{ fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending }} fmi2Status;
typedef enum {{ fmi2ModelExchange, fmi2CoSimulation }} fmi2Type;
typedef enum {{ fmi2DoStepStatus, fmi2PendingStatus, fmi2LastSuccessfulTime, fmi2Terminated }} fmi2StatusKind;
typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
typedef void *(*fmi2CallbackAllocateMemory)(size_t, size_t);
typedef void (*fmi2CallbackFreeMemory)(void *);
typedef void (*fmi2StepFinished)(fmi2ComponentEnvironment, fmi2Status);
typedef struct {{
    const fmi2CallbackLogger logger;
    const fmi2CallbackAllocateMemory allocateMemory;
    const fmi2CallbackFreeMemory freeMemory;
    const fmi2StepFinished stepFinished;
    const fmi2ComponentEnvironment componentEnvironment;
}} fmi2CallbackFunctions;

enum {{ INSTANTIATED, INIT_MODE, STEP_MODE, TERMINATED, FAILED }};

struct Instance;
typedef struct Instance Instance;
static void logError(Instance *c, const char *fmt, ...);

"""

_INSTANCE = """
struct Instance {
    const fmi2CallbackFunctions *cb;
    char name[128];
    int state;
    int logging;
    double start_time;
    double time;
    Model model;
};
"""

_WRAPPER_TAIL = """
static void logMessage(Instance *c, fmi2Status status, const char *category, const char *fmt, va_list ap)
{
    char msg[512], esc[1024];
    size_t i, j = 0;
    if (c == NULL || c->cb == NULL || c->cb->logger == NULL) return;
    vsnprintf(msg, sizeof msg, fmt, ap);
    /* the message is the logger's format, '%' doubled: a logger that does not format (one written in a
     * language without C varargs) still shows it whole */
    for (i = 0; msg[i] != '\\0' && j + 2 < sizeof esc; ++i) {
        if (msg[i] == '%') esc[j++] = '%';
        esc[j++] = msg[i];
    }
    esc[j] = '\\0';
    c->cb->logger(c->cb->componentEnvironment, c->name, status, category, esc);
}

static void logError(Instance *c, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    logMessage(c, fmi2Error, "logStatusError", fmt, ap);
    va_end(ap);
}

static fmi2Status refuse(fmi2Component c, const char *what)
{
    logError((Instance *)c, "%s is not supported", what);
    return fmi2Error;
}

static int vr_ok(Instance *c, fmi2ValueReference vr)
{
    if (vr < @VR_COUNT@) return 1;
    logError(c, "unknown value reference %u", vr);
    return 0;
}

FMI2_EXPORT const char *fmi2GetTypesPlatform(void) { return "default"; }
FMI2_EXPORT const char *fmi2GetVersion(void) { return "2.0"; }

FMI2_EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t n, const fmi2String categories[])
{
    (void)n; (void)categories;
    ((Instance *)c)->logging = loggingOn;
    return fmi2OK;
}

FMI2_EXPORT fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                                          fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                                          fmi2Boolean visible, fmi2Boolean loggingOn)
{
    Instance *c;
    Instance probe;
    (void)fmuResourceLocation; (void)visible;
    if (functions == NULL || functions->allocateMemory == NULL || functions->freeMemory == NULL) return NULL;
    memset(&probe, 0, sizeof probe);
    probe.cb = functions;
    strncpy(probe.name, instanceName ? instanceName : "", sizeof probe.name - 1);
    if (fmuType != fmi2CoSimulation) {
        logError(&probe, "this FMU is for co-simulation only");
        return NULL;
    }
    if (fmuGUID == NULL || strcmp(fmuGUID, GUID) != 0) {
        logError(&probe, "GUID %s does not match this FMU's %s", fmuGUID ? fmuGUID : "(none)", GUID);
        return NULL;
    }
    if (!model_claim()) {
        logError(&probe, "one instance per process: free the other instance first");
        return NULL;
    }
    c = (Instance *)functions->allocateMemory(1, sizeof(Instance));
    if (c == NULL) {
        model_release();
        return NULL;
    }
    *c = probe;
    c->logging = loggingOn;
    c->state = INSTANTIATED;
    model_defaults(&c->model);
    return c;
}

FMI2_EXPORT void fmi2FreeInstance(fmi2Component c)
{
    Instance *i = (Instance *)c;
    if (i == NULL) return;
    model_release();
    i->cb->freeMemory(i);
}

FMI2_EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                                           fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    Instance *i = (Instance *)c;
    (void)toleranceDefined; (void)tolerance; (void)stopTimeDefined; (void)stopTime;
    if (i->state != INSTANTIATED) {
        logError(i, "fmi2SetupExperiment is allowed only after fmi2Instantiate");
        return fmi2Error;
    }
    i->start_time = i->time = startTime;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    Instance *i = (Instance *)c;
    if (i->state != INSTANTIATED) {
        logError(i, "fmi2EnterInitializationMode is allowed only after fmi2Instantiate");
        return fmi2Error;
    }
    i->state = INIT_MODE;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    Instance *i = (Instance *)c;
    fmi2Status s;
    if (i->state != INIT_MODE) {
        logError(i, "fmi2ExitInitializationMode is allowed only in initialisation mode");
        return fmi2Error;
    }
    s = model_start(i);
    i->state = s == fmi2OK ? STEP_MODE : FAILED;
    return s;
}

FMI2_EXPORT fmi2Status fmi2Terminate(fmi2Component c)
{
    ((Instance *)c)->state = TERMINATED;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2Reset(fmi2Component c)
{
    Instance *i = (Instance *)c;
    i->state = INSTANTIATED;
    i->start_time = i->time = 0.0;
    model_defaults(&i->model);
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[])
{
    Instance *i = (Instance *)c;
    size_t k;
    for (k = 0; k < nvr; ++k)
        if (!vr_ok(i, vr[k]) || model_get_real(i, vr[k], &value[k]) != fmi2OK) {
            logError(i, "value reference %u is not a Real to get", vr[k]);
            return fmi2Error;
        }
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[])
{
    Instance *i = (Instance *)c;
    size_t k;
    for (k = 0; k < nvr; ++k)
        if (!vr_ok(i, vr[k]) || model_set_real(i, vr[k], value[k]) != fmi2OK) {
            logError(i, "value reference %u is not a Real to set here", vr[k]);
            return fmi2Error;
        }
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[])
{
    Instance *i = (Instance *)c;
    size_t k;
    for (k = 0; k < nvr; ++k)
        if (!vr_ok(i, vr[k]) || model_get_boolean(i, vr[k], &value[k]) != fmi2OK) {
            logError(i, "value reference %u is not a Boolean to get", vr[k]);
            return fmi2Error;
        }
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[])
{
    Instance *i = (Instance *)c;
    size_t k;
    for (k = 0; k < nvr; ++k)
        if (!vr_ok(i, vr[k]) || model_set_boolean(i, vr[k], value[k]) != fmi2OK) {
            logError(i, "value reference %u is not a Boolean to set here", vr[k]);
            return fmi2Error;
        }
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[])
{
    (void)vr; (void)value;
    return nvr == 0 ? fmi2OK : refuse(c, "fmi2GetInteger (the FMU has no Integer variables)");
}

FMI2_EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[])
{
    (void)vr; (void)value;
    return nvr == 0 ? fmi2OK : refuse(c, "fmi2SetInteger (the FMU has no Integer variables)");
}

FMI2_EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[])
{
    (void)vr; (void)value;
    return nvr == 0 ? fmi2OK : refuse(c, "fmi2GetString (the FMU has no String variables)");
}

FMI2_EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[])
{
    (void)vr; (void)value;
    return nvr == 0 ? fmi2OK : refuse(c, "fmi2SetString (the FMU has no String variables)");
}

FMI2_EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                                  fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    Instance *i = (Instance *)c;
    fmi2Status s;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (i->state != STEP_MODE) {
        logError(i, "fmi2DoStep is allowed only after fmi2ExitInitializationMode");
        return fmi2Error;
    }
    if (!(communicationStepSize > 0.0)) {
        logError(i, "communication step %g s must be > 0", communicationStepSize);
        return fmi2Error;
    }
    s = model_step(i, currentCommunicationPoint, communicationStepSize);
    if (s == fmi2OK) i->time = currentCommunicationPoint + communicationStepSize;
    return s;
}

FMI2_EXPORT fmi2Status fmi2CancelStep(fmi2Component c) { return refuse(c, "fmi2CancelStep (doStep never runs asynchronously)"); }

FMI2_EXPORT fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value)
{
    (void)s; (void)value;
    return refuse(c, "fmi2GetStatus");
}

FMI2_EXPORT fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value)
{
    if (s == fmi2LastSuccessfulTime) {
        *value = ((Instance *)c)->time;
        return fmi2OK;
    }
    return refuse(c, "fmi2GetRealStatus for this status kind");
}

FMI2_EXPORT fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value)
{
    (void)s; (void)value;
    return refuse(c, "fmi2GetIntegerStatus");
}

FMI2_EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value)
{
    (void)s; (void)value;
    return refuse(c, "fmi2GetBooleanStatus");
}

FMI2_EXPORT fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value)
{
    (void)s; (void)value;
    return refuse(c, "fmi2GetStringStatus");
}

FMI2_EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state)
{
    (void)state;
    return refuse(c, "fmi2GetFMUstate");
}

FMI2_EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state)
{
    (void)state;
    return refuse(c, "fmi2SetFMUstate");
}

FMI2_EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state)
{
    (void)state;
    return refuse(c, "fmi2FreeFMUstate");
}

FMI2_EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size)
{
    (void)state; (void)size;
    return refuse(c, "fmi2SerializedFMUstateSize");
}

FMI2_EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[], size_t size)
{
    (void)state; (void)bytes; (void)size;
    return refuse(c, "fmi2SerializeFMUstate");
}

FMI2_EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size, fmi2FMUstate *state)
{
    (void)state; (void)bytes; (void)size;
    return refuse(c, "fmi2DeSerializeFMUstate");
}

FMI2_EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown[], size_t nUnknown,
                                                    const fmi2ValueReference vKnown[], size_t nKnown,
                                                    const fmi2Real dvKnown[], fmi2Real dvUnknown[])
{
    (void)vUnknown; (void)nUnknown; (void)vKnown; (void)nKnown; (void)dvKnown; (void)dvUnknown;
    return refuse(c, "fmi2GetDirectionalDerivative");
}

FMI2_EXPORT fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                                   const fmi2Integer order[], const fmi2Real value[])
{
    (void)vr; (void)nvr; (void)order; (void)value;
    return refuse(c, "fmi2SetRealInputDerivatives (canInterpolateInputs is false)");
}

FMI2_EXPORT fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                                    const fmi2Integer order[], fmi2Real value[])
{
    (void)vr; (void)nvr; (void)order; (void)value;
    return refuse(c, "fmi2GetRealOutputDerivatives (maxOutputDerivativeOrder is 0)");
}
"""
