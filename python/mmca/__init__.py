"""MMCA from Python: compile, verify and run hybrid-automaton specs; the Puma 560 on numpy.

    import mmca
    door = mmca.compile("examples/door_opening/door.mmca")
    door.nodes[0].type                      # 'Visual_Servo'
    mmca.verify(door)["gate"]               # 'passed'
    result = mmca.run(door, duration=10)
    result["trace"]["t"], result["trace"]["ee_x"]   # numpy structured array, one row a cycle
    mmca.robot.fk(mmca.robot.configurations["qn"])  # 4x4 numpy array
    mmca.reach(door)["properties"]          # SAFE/REACH verdicts; ["segments"]: numpy boxes
    mmca.simulate(door)["trace"]["ex"]      # the model's dense trace
    mmca.sweep(door)["summary"]["classes"]  # the stability sweep of the spec's SWEEP lines

Errors in a spec raise CompileError, whose .diagnostics are the compiler's Diagnostic objects
(the same codes and locations as `mmca check --format json`). See docs/python.md.
"""

import os as _os

from . import _mmca
from ._mmca import BindError, Diagnostic, IrFormatError, Node, Note, Program, load_ir, robot  # noqa: F401
from ._paths import ROBOT_LIB_RELDIR as _ROBOT_LIB_RELDIR

__all__ = ["BindError", "CompileError", "Diagnostic", "IrFormatError", "Node", "Note", "Program", "check",
           "compile", "load_ir", "reach", "robot", "robot_lib_dir", "run", "simulate", "sweep", "verify"]

#: The installed robot library (the one `INTERFACE = Puma560_XR4000;` loads), found next to this
#: package: relative paths only, so an installed or relocated package finds its own.
robot_lib_dir = _os.path.realpath(
    _os.path.join(_os.path.dirname(_os.path.abspath(__file__)), _ROBOT_LIB_RELDIR))


class CompileError(Exception):
    """A spec with errors. `diagnostics` lists every Diagnostic (errors and warnings)."""

    def __init__(self, diagnostics):
        self.diagnostics = list(diagnostics)
        errors = [d for d in self.diagnostics if d.is_error]
        text = "".join(str(d) for d in errors) or "compilation failed"
        super().__init__(f"{len(errors)} error(s):\n{text}")


def _is_path(source):
    if isinstance(source, _os.PathLike):
        return True
    if not isinstance(source, str):
        raise TypeError("expected a path or the text of a spec (str)")
    if "\n" in source or ";" in source:
        return False
    return source.endswith((".mmca", ".ir.json")) or _os.path.isfile(source)


def _options(lib, use_mmca_path, werror):
    if isinstance(lib, (str, _os.PathLike)):
        lib = [lib]
    o = _mmca._CompileOptions()
    o.lib = [_os.fspath(d) for d in lib]
    o.robot_lib = robot_lib_dir
    o.use_mmca_path = use_mmca_path
    o.werror = werror
    return o


def _compile(source, lib, name, use_mmca_path, werror):
    options = _options(lib, use_mmca_path, werror)
    if _is_path(source):
        path = _os.fspath(source)
        if path.endswith(".ir.json"):
            return load_ir(path), []
        return _mmca._compile(path, None, options)
    return _mmca._compile(name, source, options)


def compile(source, lib=(), *, name="<string>", use_mmca_path=True, werror=False):
    """Compiles a spec: a path (str or os.PathLike; .ir.json is read as IR) or the spec's text.

    lib: directories searched for `INTERFACE = X;` libraries before MMCA_PATH and the robot
    library. Returns a Program (its .diagnostics hold the warnings); raises CompileError.
    """
    program, diagnostics = _compile(source, lib, name, use_mmca_path, werror)
    if program is None:
        raise CompileError(diagnostics)
    return program


def check(source, lib=(), *, name="<string>", use_mmca_path=True, werror=False):
    """Every diagnostic of a spec (a path or its text), as Diagnostic objects; never raises for
    errors in the spec."""
    return list(_compile(source, lib, name, use_mmca_path, werror)[1])


def _program(program_or_source, lib):
    if isinstance(program_or_source, Program):
        return program_or_source
    return compile(program_or_source, lib)


def verify(program, *, rate=None, lib=()):
    """The verify gate (`mmca verify`): a dict with findings, properties, passes and gate
    ('passed' or 'failed'), each as in `mmca verify --format json` (docs/analysis.md).

    program: a Program, or a path or text to compile first. rate: the runtime's sample rate
    for sample_skip, Hz (default: the interface's fastest channel)."""
    return _mmca._verify(_program(program, lib), rate)


def run(program, *, duration=0.0, backend="sim", scenario="none", speed=0.0,
        odometry_delay=0.1, odometry_rate=10.0, estimator="none", init=None, events=(),
        sim=None, rate=0.0, substeps=4, lib=()):
    """Runs a program on an interface backend (the simulated Puma560/XR4000 by default), in
    simulated time, as `mmca run` does (docs/runtime.md for every option).

    program: a Program, or a path or text to compile first. duration: engine seconds (0: the
    scenario plus 0.5 s, else 120 s or until End). scenario: none, translate, rotate (scripted
    base motion at `speed`); estimator: none, predict, kalman (Stay's base-pose estimator);
    init: {VAR: value (SI)}; events: [(EVENT, t_s)] sensor-driven events; sim: {KEY: VALUE}
    interface options; rate: control rate in Hz (0: the spec's fastest channel).

    Returns a dict: stop_reason, end_time_s, final_node, cycles, rate_hz, transitions (list of
    dicts t/from/event/to/kind), deviation (the end-effector's peak/RMS deviation in mm, or
    None), fault (None or kind/t/message), columns (the trace's field names) and trace: a numpy
    structured array with one row per control cycle and the fields t (s), node, then every
    column (sensor channels "arm[0]".., commands "desired.arm[0]".., the sim's probes
    "ee_x".., latency_us, exec_us, and dev_x_mm/dev_y_mm/dev_z_mm on the sim).
    Raises BindError when the program does not fit the interface or a primitive."""
    if scenario not in ("none", "translate", "rotate"):
        raise ValueError(f"run: scenario must be none, translate or rotate, not {scenario!r}")
    if estimator not in ("none", "predict", "kalman"):
        raise ValueError(f"run: estimator must be none, predict or kalman, not {estimator!r}")
    a = _mmca._RunArgs()
    a.duration = float(duration)
    a.backend = backend
    a.scenario = scenario
    a.speed = float(speed)
    a.odometry_delay = float(odometry_delay)
    a.odometry_rate = float(odometry_rate)
    a.estimator = estimator
    a.init = {str(k): float(v) for k, v in (init or {}).items()}
    a.events = [(str(e), float(t)) for e, t in events]
    a.sim = {str(k): str(v) for k, v in (sim or {}).items()}
    a.rate = float(rate)
    a.substeps = int(substeps)
    result = _mmca._run(_program(program, lib), a)
    cols = result.pop("trace")
    result["columns"] = ["t", "node"] + list(cols["names"])
    result["trace"] = _trace_array(cols)
    return result


def _trace_array(cols):
    """A numpy structured array (t, node, then the named columns) from the module's columns."""
    import numpy as np

    names, values = cols["names"], cols["values"]
    width = max([len(n) for n in cols["node"]] + [3])
    dtype = [("t", "f8"), ("node", f"U{width}")] + [(n, "f8") for n in names]
    trace = np.zeros(len(cols["t"]), dtype=dtype)
    trace["t"] = cols["t"]
    trace["node"] = cols["node"]
    for j, n in enumerate(names):
        trace[n] = values[:, j]
    return trace


def reach(program, *, horizon=None, step=None, rate=None, max_segments=2_000_000, max_splits=64,
          max_jumps=50, lib=()):
    """Sound reachability (`mmca reach`): the dict of `mmca reach --format json` (properties
    with verdicts safe/unsafe/reached/unreached/unknown and counterexamples, per-node bounds,
    settings, statistics; docs/analysis.md) plus `segments`: every flowpipe segment's interval
    hull as numpy arrays `lo` and `hi` (segments x columns; `columns` the variables then "t"),
    `node` (index into `node_names`).

    horizon, step: s (default: VERIFY HORIZON, else 10 s; horizon/1000). rate: the cycle rate
    in Hz the sampled semantics uses (default: the interface's; 0: continuous time)."""
    a = _mmca._ReachArgs()
    a.horizon = None if horizon is None else float(horizon)
    a.step = None if step is None else float(step)
    a.rate = None if rate is None else float(rate)
    a.max_segments = int(max_segments)
    a.max_splits = int(max_splits)
    a.max_jumps = int(max_jumps)
    return _mmca._reach(_program(program, lib), a)


def simulate(program, *, init=None, params=None, events=(), horizon=None, method="auto", rtol=1e-8,
             atol=1e-10, trace_dt=0.0, rate=None, lib=()):
    """One simulation of the model (`mmca simulate`, with event location): the
    dict of `mmca simulate --format json` (result, t_end, events, final, stats, safe margins;
    docs/simulation.md) with `trace` a numpy structured array (t, node, then every variable).

    init: {VAR: value (SI)}; params: {"Node.Param": value (SI)} (a spec compiled from a file);
    events: [(EVENT, t_s)] sensor-driven events; trace_dt: s between trace points (0: every
    solver step); rate: the cycle rate in Hz (default: the interface's, the runtime's sampled
    cycle; 0: continuous time); method: "auto" (the explicit Dormand-Prince pair, Rodas4 or
    CVODE's BDF once stiffness is detected), "bdf", "adams" (CVODE), "rodas" or "ros4" (Rosenbrock) or
    "dopri5" (docs/simulation.md)."""
    a = _mmca._SimulateArgs()
    a.init = {str(k): float(v) for k, v in (init or {}).items()}
    a.params = {str(k): float(v) for k, v in (params or {}).items()}
    a.events = [(str(e), float(t)) for e, t in events]
    a.horizon = None if horizon is None else float(horizon)
    a.method = method
    a.rtol = float(rtol)
    a.atol = float(atol)
    a.trace_dt = float(trace_dt)
    a.rate = -1.0 if rate is None else float(rate)
    result = _mmca._simulate(_program(program, lib), a)
    result["trace"] = _trace_array(result["trace"])
    return result


def sweep(program, *, axes=(), sampling="grid", samples=64, seed=1, init_steps=5, jobs=1,
          horizon=None, method="auto", rtol=1e-8, atol=1e-10, metrics=(), rate=None, lib=()):
    """A stability sweep (`mmca sweep`): the dict of `mmca sweep --format json` (axes, runs,
    summary with the counts per class, the class boundary, SAFE worst cases; docs/simulation.md)
    plus `points` (runs x axes numpy array, in axis units) and `classes` (one per run).

    axes: ["VAR=lo:hi:n", "Node.Param=lo:hi:n"] (default: the spec's SWEEP lines and INIT
    ranges); sampling: grid, lhs or sobol (`samples` points); rate: as simulate()."""
    a = _mmca._SweepArgs()
    a.axes = [str(x) for x in axes]
    a.sampling = sampling
    a.samples = int(samples)
    a.seed = int(seed)
    a.init_steps = int(init_steps)
    a.jobs = int(jobs)
    a.horizon = None if horizon is None else float(horizon)
    a.method = method
    a.rtol = float(rtol)
    a.atol = float(atol)
    a.metrics = [str(m) for m in metrics]
    a.rate = -1.0 if rate is None else float(rate)
    return _mmca._sweep(_program(program, lib), a)
