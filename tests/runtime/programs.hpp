// Hand-built IR programs and a fake interface for the runtime tests: no compiler involved, so
// every expectation below comes from the math of the program, not from another component.
#pragma once

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "mmca/ir/ir.hpp"
#include "mmca/runtime/interface.hpp"

namespace mmca::runtime::test {

using ir::Dim;
using ir::Expr;
using ir::Op;

inline Expr num(double v, Dim d = {}) {
  return ir::make_const(v, d);
}
inline Expr var(int i, Dim d = Dim::length()) {
  return ir::make_var(i, d);
}
inline Expr op(Op o, std::vector<Expr> a) {
  return ir::make_op(o, std::move(a));
}

/// INTERFACE Puma560_XR4000: arm[6] at 100 Hz, platform[3] at 10 Hz.
inline ir::Interface puma_interface() {
  ir::Interface i;
  i.name = "Puma560_XR4000";
  ir::Channel arm;
  arm.name = "arm";
  arm.size = 6;
  arm.units.assign(6, Dim::angle());
  arm.rate_hz = 100.0;
  ir::Channel platform;
  platform.name = "platform";
  platform.size = 3;
  platform.units = {Dim::length(), Dim::length(), Dim::angle()};
  platform.rate_hz = 10.0;
  i.channels = {arm, platform};
  return i;
}

/// A program skeleton with the Puma interface and one file name.
inline ir::Program skeleton() {
  ir::Program p;
  p.files = {"test.mmca"};
  p.interface = puma_interface();
  return p;
}

inline int add_type(ir::Program& p, const std::string& name, std::vector<std::string> events,
                    bool has_model, std::vector<ir::ParamDecl> params = {}) {
  ir::PrimitiveType t;
  t.name = name;
  t.events = std::move(events);
  t.has_model = has_model;
  t.params = std::move(params);
  p.types.push_back(t);
  return static_cast<int>(p.types.size()) - 1;
}

inline int add_var(ir::Program& p, const std::string& name, Dim d) {
  ir::Variable v;
  v.name = name;
  v.dim = d;
  p.variables.push_back(v);
  return static_cast<int>(p.variables.size()) - 1;
}

/// A node of type `type` with the type's events (guards given or sensor-driven).
inline ir::Node& add_node(ir::Program& p, const std::string& name, int type,
                          std::vector<std::optional<Expr>> guards = {}) {
  ir::Node n;
  n.name = name;
  n.type = p.types[static_cast<std::size_t>(type)].name;
  n.type_index = type;
  const auto& events = p.types[static_cast<std::size_t>(type)].events;
  for (std::size_t e = 0; e < events.size(); ++e) {
    ir::Event ev;
    ev.name = events[e];
    if (e < guards.size()) ev.guard = guards[e];
    n.events.push_back(ev);
  }
  p.nodes.push_back(n);
  return p.nodes.back();
}

inline void add_transition(ir::Program& p, int node, int event, int target) {
  ir::Transition t;
  t.event = event;
  t.target = target;
  p.nodes[static_cast<std::size_t>(node)].transitions.push_back(t);
}

inline void add_flow(ir::Node& n, int v, Expr rhs) {
  ir::Flow f;
  f.var = v;
  f.rhs = std::move(rhs);
  n.flows.push_back(f);
}

inline void add_reset(ir::Node& n, int v, Expr value) {
  ir::Reset r;
  r.var = v;
  r.value = std::move(value);
  n.entry.push_back(r);
}

/// One node `Servo`: ex' = -k ex, event Done WHEN abs(ex) <= tol -> End; ex(0) from VERIFY INIT.
inline std::shared_ptr<ir::Program> decay_program(double k, double x0, double tol) {
  auto p = std::make_shared<ir::Program>(skeleton());
  const int t = add_type(*p, "Decay", {"Done"}, true);
  const int ex = add_var(*p, "ex", Dim::length());
  auto& n =
      add_node(*p, "Servo", t, {op(Op::Le, {op(Op::Abs, {var(ex)}), num(tol, Dim::length())})});
  add_flow(n, ex, op(Op::Mul, {num(-k), var(ex)}));
  add_transition(*p, 0, 0, ir::kEndNode);
  p->initial_node = 0;
  ir::Verify v;
  ir::InitRange init;
  init.var = ex;
  init.range = {x0, x0};
  v.init.push_back(init);
  p->verify = v;
  return p;
}

/// The door automaton of the seed paper with model primitives:
///   Approach (Visual_Servo: ex' = -g ex, End_Position WHEN |ex| <= tol) -> Grasp
///   Grasp (g := 0; g' = rate; Got_Grip WHEN g >= 1 -> Pull; Lost_Grip sensor-driven -> Approach)
///   Pull (phi := 0; phi' = speed; Ready WHEN phi >= angle -> End)
struct DoorNumbers {
  double gain = 2.0, tol = 0.005, ex0 = 0.3;
  double close_rate = 1.0;
  double angle = M_PI / 2, speed = 0.5;
};
inline std::shared_ptr<ir::Program> door_program(const DoorNumbers& d = {}) {
  auto p = std::make_shared<ir::Program>(skeleton());
  const int servo = add_type(*p, "Visual_Servo", {"End_Position"}, true);
  const int grasp = add_type(*p, "Grasp_Object", {"Got_Grip", "Lost_Grip"}, true);
  const int arc = add_type(*p, "Follow_Arc", {"Ready"}, true);
  const int ex = add_var(*p, "ex", Dim::length());
  const int g = add_var(*p, "g", Dim::none());
  const int phi = add_var(*p, "phi", Dim::angle());
  auto& a = add_node(*p, "Approach", servo,
                     {op(Op::Le, {op(Op::Abs, {var(ex)}), num(d.tol, Dim::length())})});
  add_flow(a, ex, op(Op::Mul, {num(-d.gain), var(ex)}));
  auto& gr =
      add_node(*p, "Grasp", grasp, {op(Op::Ge, {var(g, Dim::none()), num(1.0)}), std::nullopt});
  add_reset(gr, g, num(0.0));
  add_flow(gr, g, num(d.close_rate));
  auto& pu =
      add_node(*p, "Pull", arc, {op(Op::Ge, {var(phi, Dim::angle()), num(d.angle, Dim::angle())})});
  add_reset(pu, phi, num(0.0, Dim::angle()));
  add_flow(pu, phi, num(d.speed));
  add_transition(*p, 0, 0, 1);
  add_transition(*p, 1, 0, 2);
  add_transition(*p, 1, 1, 0);
  add_transition(*p, 2, 0, ir::kEndNode);
  p->initial_node = 0;
  ir::Verify v;
  ir::InitRange init;
  init.var = ex;
  init.range = {d.ex0, d.ex0};
  v.init.push_back(init);
  p->verify = v;
  return p;
}

/// A program with one node of a C++ type `type` with the given events (all sensor-driven),
/// every event mapped to End unless `unmapped` lists it.
inline std::shared_ptr<ir::Program> single_node_program(const std::string& type,
                                                        const std::vector<std::string>& events,
                                                        std::vector<ir::ParamDecl> decls = {},
                                                        std::vector<ir::ParamValue> values = {},
                                                        const std::vector<int>& unmapped = {}) {
  auto p = std::make_shared<ir::Program>(skeleton());
  const int t = add_type(*p, type, events, false, std::move(decls));
  auto& n = add_node(*p, "Only", t);
  n.params = std::move(values);
  for (int e = 0; e < static_cast<int>(events.size()); ++e) {
    bool skip = false;
    for (int u : unmapped) skip = skip || u == e;
    if (!skip) add_transition(*p, 0, e, ir::kEndNode);
  }
  p->initial_node = 0;
  return p;
}

inline ir::ParamDecl quantity_decl(const std::string& name, Dim d) {
  ir::ParamDecl decl;
  decl.name = name;
  decl.kind = ir::ParamKind::Quantity;
  decl.dim = d;
  return decl;
}

inline ir::ParamValue quantity_value(const std::string& name, double v, Dim d) {
  ir::ParamValue pv;
  pv.name = name;
  pv.kind = ir::ParamKind::Quantity;
  pv.number = v;
  pv.dim = d;
  return pv;
}

/// A perfect robot: the measured arm is the last commanded arm, the platform likewise; it
/// records every write and can be told to stop answering from a given time on.
class FakeInterface : public Interface {
 public:
  FakeInterface() {
    info_.name = "Puma560_XR4000";
    info_.backend = "fake";
    info_.command = {{"arm", 6, 100.0}, {"platform", 3, 10.0}};
    info_.sensors = info_.command;
    info_.probe_columns = {"probe"};
    arm_writes.reserve(100000);
    platform_writes.reserve(100000);
  }
  const InterfaceInfo& info() const override { return info_; }
  bool read(double t_s, State& measured) override {
    ++reads;
    if (t_s >= silent_from) return false;
    for (int i = 0; i < 6; ++i) measured.at(0, i) = arm[static_cast<std::size_t>(i)];
    for (int i = 0; i < 3; ++i) measured.at(1, i) = platform[static_cast<std::size_t>(i)];
    measured.set_updated(0);
    measured.set_updated(1);
    measured.set_stamp(0, t_s);
    measured.set_stamp(1, t_s);
    return true;
  }
  void write(double t_s, const State& desired) override {
    if (desired.updated(0)) {
      for (int i = 0; i < 6; ++i) arm[static_cast<std::size_t>(i)] = desired.at(0, i);
      arm_writes.push_back(t_s);
    }
    if (desired.updated(1)) {
      for (int i = 0; i < 3; ++i) platform[static_cast<std::size_t>(i)] = desired.at(1, i);
      platform_writes.push_back(t_s);
    }
  }
  void safe_stop(double t_s, std::string_view reason) noexcept override {
    stopped = true;
    stop_time = t_s;
    stop_reason = std::string(reason);
  }
  void probe(std::span<double> out) const override { out[0] = 42.0; }

  InterfaceInfo info_;
  std::array<double, 6> arm{};
  std::array<double, 3> platform{};
  std::vector<double> arm_writes, platform_writes;
  double silent_from = 1e300;
  long reads = 0;
  bool stopped = false;
  double stop_time = -1.0;
  std::string stop_reason;
};

}  // namespace mmca::runtime::test
