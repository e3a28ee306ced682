"""A hybrid automaton read from mmca's IR (`mmca compile`, ir_json.cpp), run with scipy's solve_ivp.

An implementation of docs/simulation.md's continuous-time rules independent of mmca's simulator,
so that the benchmark's peer runs the spec's current model and not a copy written by hand:
- flows x' = f(x, u) (a variable without a flow keeps its value); inputs held at 0, or at the
  midpoint of their range when 0 is outside it;
- initial state: 0 clamped into each variable's range, then the midpoint of each VERIFY INIT;
- every guard becomes a witness w (positive where the guard holds: a <= b -> b - a, AND -> min,
  OR -> max, NOT -> -w, ...), a terminal solve_ivp event rising through zero; each top-level
  conjunct of a node's invariant one falling through zero;
- at a located root the first event in declaration order that crossed or holds is taken; an
  event without a TRANSITION is ignored (a FAULT EVENT without one stops the run: fault);
- entry: the range resets `ENTRY x IN [lo, hi]` first (bounds on the pre-state; the held value
  clamped into [lo, hi], ir::range_reset_choice), then the `ENTRY x = e` on that state, all read
  before any is written; then zero-time jumps while a guard holds on entry, unless it grazes
  (|w| <= 1e-9 and dw/dt < 0 along the new node's flow);
- End stops the run; the horizon is VERIFY's HORIZON (else 10 s).
Expressions are compiled once to Python source (one lambda per flow vector, witness, reset), so
scipy's cost is its own, not an interpreter's. run() returns the final time and state and the
event sequence [from, event, to] (to: a node name, "End", null for ignored or fault).
"""
import json
import math

from scipy.integrate import solve_ivp

EVENT_TOL = 1e-9
END = -1

_BINARY = {"+": "+", "-": "-", "*": "*", "/": "/", "^": "**"}
_CALLS = {"sin": "math.sin", "cos": "math.cos", "tan": "math.tan", "asin": "math.asin",
          "acos": "math.acos", "atan": "math.atan", "atan2": "math.atan2", "exp": "math.exp",
          "log": "math.log", "sqrt": "math.sqrt", "abs": "abs", "min": "min", "max": "max"}


class IrModel:
    def __init__(self, path, solve):
        ir = json.load(open(path))
        self.solve = solve  # solve_ivp, or a wrapper that counts its work
        self.names = [v["name"] for v in ir["variables"]]
        self.n = len(self.names)
        self.nodes = [node["name"] for node in ir["nodes"]]
        self.initial = ir["initial_node"]
        verify = ir.get("verify") or {}
        self.horizon = verify.get("horizon_s") or 10.0
        x0 = [0.0] * self.n
        for k, v in enumerate(ir["variables"]):
            if v.get("range"):
                x0[k] = min(max(0.0, v["range"]["lo"]), v["range"]["hi"])
        for init in verify.get("init", []):
            x0[init["var"]] = 0.5 * (init["range"]["lo"] + init["range"]["hi"])
        self.x0 = x0
        self.compiled = [self._node(node) for node in ir["nodes"]]

    # --- expressions to Python source over x (the state) and the node's held inputs ---------
    def _src(self, e, u):
        op, args = e["op"], e.get("args", [])
        if op == "const":
            return repr(float(e["value"]))
        if op == "var":
            return f"x[{e['index']}]"
        if op == "input":
            return repr(u[e["index"]])
        if op == "neg":
            return f"(-{self._src(args[0], u)})"
        if op in _BINARY:  # n-ary + and * fold left, as the IR's evaluation does
            return "(" + f" {_BINARY[op]} ".join(self._src(a, u) for a in args) + ")"
        if op in _CALLS:
            return f"{_CALLS[op]}(" + ", ".join(self._src(a, u) for a in args) + ")"
        raise ValueError(f"ir_model: operator '{op}' outside a predicate is not supported")

    def _witness(self, p, u):
        op, a = p["op"], p.get("args", [])
        if op == "const":
            return "1.0" if p["value"] != 0.0 else "-1.0"
        if op in ("<", "<="):
            return f"({self._src(a[1], u)} - {self._src(a[0], u)})"
        if op in (">", ">="):
            return f"({self._src(a[0], u)} - {self._src(a[1], u)})"
        if op == "!=":
            return f"abs({self._src(a[0], u)} - {self._src(a[1], u)})"
        if op == "==":
            return f"(-abs({self._src(a[0], u)} - {self._src(a[1], u)}))"
        if op in ("AND", "OR"):
            return ("min(" if op == "AND" else "max(") + ", ".join(
                self._witness(b, u) for b in a) + ")"
        if op == "NOT":
            return f"(-{self._witness(a[0], u)})"
        raise ValueError(f"ir_model: '{op}' is not a predicate")

    @staticmethod
    def _fn(args, body):
        return eval(f"lambda {args}: {body}", {"math": math})

    def _node(self, node):
        u = [0.0 if i["range"]["lo"] <= 0.0 <= i["range"]["hi"] else
             0.5 * (i["range"]["lo"] + i["range"]["hi"]) for i in node["inputs"]]
        rhs = ["0.0"] * self.n
        for f in node["flows"]:
            rhs[f["var"]] = self._src(f["rhs"], u)
        targets = {t["event"]: t["target"] for t in node["transitions"]}
        events = []
        for k, ev in enumerate(node["events"]):
            w = self._fn("t, x", self._witness(ev["guard"], u)) if ev.get("guard") else None
            events.append({"name": ev["name"], "w": w, "fault": ev.get("fault", False),
                           "target": targets.get(k)})
        inv = []
        stack = [node["invariant"]] if node.get("invariant") else []
        while stack:  # top-level conjuncts, in declaration order
            c = stack.pop(0)
            if c["op"] == "AND":
                stack = c["args"] + stack
            else:
                inv.append(self._fn("t, x", self._witness(c, u)))
        ranges = [(r["var"], self._fn("x", self._src(r["lo"], u)), self._fn("x", self._src(r["hi"], u)))
                  for r in node["entry"] if "lo" in r]
        resets = [(r["var"], self._fn("x", self._src(r["value"], u)))
                  for r in node["entry"] if "value" in r]
        roots = []
        for ev in events:
            if ev["w"] is not None:
                ev["w"].terminal, ev["w"].direction = True, 1
                roots.append(ev["w"])
        for w in inv:
            w.terminal, w.direction = True, -1
            roots.append(w)
        return {"name": node["name"], "f": self._fn("t, x", "[" + ", ".join(rhs) + "]"),
                "events": events, "inv": inv, "ranges": ranges, "resets": resets, "roots": roots}

    # --- the hybrid loop ---------------------------------------------------------------------
    def run(self, method, rtol, atol):
        self.x, self.node, self.trace, self.result = list(self.x0), self.initial, [], None
        t = 0.0
        if self._enter(self.initial):
            self._settle(t)
        while self.result is None:
            if t >= self.horizon:
                self.result = "horizon"
                break
            d = self.compiled[self.node]
            sol = self.solve(d["f"], (t, self.horizon), self.x, method=method, rtol=rtol,
                             atol=atol, events=d["roots"] or None)
            t, self.x = float(sol.t[-1]), [float(v) for v in sol.y[:, -1]]
            if sol.status != 1:
                self.result = "horizon" if sol.status == 0 else "error"
                break
            found = [len(te) > 0 for te in sol.t_events]
            self._on_root(t, found)
        return t, self.x, self.trace, self.result

    def _on_root(self, t, found):
        d = self.compiled[self.node]
        k = 0
        for e, ev in enumerate(d["events"]):
            if ev["w"] is None:
                continue
            crossed, k = found[k], k + 1
            if not crossed and ev["w"](t, self.x) < 0.0:
                continue
            if ev["target"] is None and not crossed:
                continue
            if self._jump(e):
                self._settle(t)
            return
        for c, w in enumerate(d["inv"]):
            if found[k + c] or w(t, self.x) < -EVENT_TOL:
                self.result = "invariant_violation"
                return

    def _jump(self, e):
        ev = self.compiled[self.node]["events"][e]
        frm = self.compiled[self.node]["name"]
        if ev["target"] is None:
            self.trace.append([frm, ev["name"], None])
            if ev["fault"]:
                self.result = "fault"
            return self.result is None  # ignored: the node stays
        to = ev["target"]
        self.trace.append([frm, ev["name"], "End" if to == END else self.nodes[to]])
        if to == END:
            self.result = "end"
            return False
        return self._enter(to)

    def _enter(self, target):
        self.node = target
        d = self.compiled[target]
        x = self.x
        chosen = []
        for var, lo, hi in d["ranges"]:
            a, b = lo(x), hi(x)
            if not a <= b:
                self.result = "fault"
                return False
            chosen.append((var, a if not x[var] >= a else min(x[var], b)))
        for var, v in chosen:
            x[var] = v
        values = [(var, e(x)) for var, e in d["resets"]]
        for var, v in values:
            x[var] = v
        if any(w(0.0, x) < -EVENT_TOL for w in d["inv"]):
            self.result = "invariant_violation"
            return False
        return True

    def _settle(self, t):
        while self.result is None:
            d = self.compiled[self.node]
            f = d["f"](t, self.x)
            for e, ev in enumerate(d["events"]):
                if ev["w"] is None or ev["target"] is None:
                    continue
                w = ev["w"](t, self.x)
                if w < 0.0:
                    continue
                if w <= EVENT_TOL and self._rate(ev["w"], f) < 0.0:
                    continue
                if not self._jump(e):
                    return
                break
            else:
                return

    def _rate(self, w, f):
        """dw/dt along the flow f, by a central difference (only its sign is used)."""
        h = 1e-7
        up = [xi + h * fi for xi, fi in zip(self.x, f)]
        down = [xi - h * fi for xi, fi in zip(self.x, f)]
        return (w(0.0, up) - w(0.0, down)) / (2 * h)
