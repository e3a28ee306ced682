#!/usr/bin/python3
"""The benchmark models of bench/sweep implemented with scipy's solve_ivp and events.

Same hybrid semantics as mmca's simulator: integrate a node's flow until the first terminal
event (guard witness crossing upward), apply the target's entry reset, restart. Prints one JSON
object: per MODEL:METHOD the mean wall and CPU time of one simulation (s), the final time and
state, and the work of the last run summed over its segments (steps, nfev, njev, nlu as
solve_ivp counts them). METHOD is solve_ivp's: RK45 (Dormand-Prince 5(4), the peer of mmca's
dopri5), BDF or Radau (implicit, the peers of mmca's bdf), LSODA (Adams/BDF with automatic
stiffness switching, the peer of mmca's auto).
The door is not written here: it is read from the IR of examples/door_opening/door_verified.mmca
(`--ir door=IR.json`, from `mmca compile`) and run by ir_model.py's rules, so it is always the
spec's current model; its entry also has "x0" (the initial state the rules give), "events" (the
run's [from, event, to]) and "result", which bench_sweep compares with mmca's run.
Usage: scipy_models.py RTOL ATOL REPEATS [--ir door=IR.json] MODEL:METHOD...
       (MODEL: ball, door, robertson)
"""
import json
import math
import sys
import time

import warnings

from scipy.integrate import solve_ivp

from ir_model import IrModel

warnings.simplefilter("ignore")

COUNTS = {}


def solve(*args, **kwargs):
    """solve_ivp, its work added to COUNTS (one simulation may be several segments)."""
    sol = solve_ivp(*args, **kwargs)
    for key, value in (("steps", len(sol.t) - 1), ("nfev", sol.nfev), ("njev", sol.njev),
                       ("nlu", sol.nlu)):
        COUNTS[key] = COUNTS.get(key, 0) + int(value)
    return sol

RTOL, ATOL, REPEATS = float(sys.argv[1]), float(sys.argv[2]), int(sys.argv[3])


def event(fun):
    fun.terminal = True
    fun.direction = 1  # guard becoming true: witness rising through zero
    return fun


def ball(method):
    """examples/simulation/bouncing_ball.mmca from h = 1 m: Stop (first) or Bounce at h <= 0."""
    g, e, rest = 9.81, 0.75, 0.5
    t, y = 0.0, [1.0, 0.0]
    while t < 20.0:
        floor = event(lambda _t, s: -s[0])
        sol = solve(lambda _t, s: [s[1], -g], (t, 20.0), y, method=method, rtol=RTOL,
                        atol=ATOL, events=floor)
        t, y = sol.t[-1], list(sol.y[:, -1])
        if sol.status != 1:
            break
        if y[1] >= -rest:  # Stop: declared first
            return t, y
        y[1] = -e * y[1]
    return t, y


DOOR = None  # the IrModel of the door sample (--ir door=IR.json)


def door(method):
    """examples/door_opening/door_verified.mmca, read from its IR (mmca compile)."""
    return DOOR.run(method, RTOL, ATOL)


def robertson(method):
    """bench/sweep/robertson.mmca over 40 s."""
    def f(_t, y):
        return [-0.04 * y[0] + 1e4 * y[1] * y[2],
                0.04 * y[0] - 1e4 * y[1] * y[2] - 3e7 * y[1] ** 2, 3e7 * y[1] ** 2]
    never = event(lambda _t, y: y[2] - 2.0)
    sol = solve(f, (0, 40), [1.0, 0.0, 0.0], method=method, rtol=RTOL, atol=ATOL,
                    events=never)
    return sol.t[-1], list(sol.y[:, -1])


MODELS = {"ball": ball, "door": door, "robertson": robertson}
out = {}
args = sys.argv[4:]
while args and args[0] == "--ir":
    name, path = args[1].split("=", 1)
    if name != "door":
        sys.exit(f"scipy_models.py: --ir {name}=...: only the door is read from its IR")
    DOOR = IrModel(path, solve)
    args = args[2:]
for key in args:
    name, method = key.split(":")
    model = MODELS[name]
    if model is door and DOOR is None:
        sys.exit("scipy_models.py: door needs --ir door=IR.json (mmca compile)")
    start, cpu = time.perf_counter(), time.process_time()
    for _ in range(REPEATS):
        COUNTS.clear()
        t, y, *structure = model(method)
    out[key] = {"seconds": (time.perf_counter() - start) / REPEATS,
                "cpu_seconds": (time.process_time() - cpu) / REPEATS, "t": t, "state": y, **COUNTS}
    if structure:
        out[key].update(x0=DOOR.x0, events=structure[0], result=structure[1])
print(json.dumps(out))
