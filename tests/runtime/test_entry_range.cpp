// ENTRY x IN [lo, hi] at run time (language.md 5.6): a model primitive takes the held value
// clamped into the range; after any primitive's enter() the automaton checks the value in the
// model state against the range (bounds on the state before entry) and otherwise takes the safe
// stop, FaultKind::EntryRange. The oracle is the range itself.
#include <catch2/catch.hpp>

#include "mmca/runtime/engine.hpp"
#include "mmca/runtime/model_primitive.hpp"
#include "programs.hpp"

using namespace mmca;
using namespace mmca::runtime;
using namespace mmca::runtime::test;

namespace {

// One node Approach: ex IN [0, hi] on entry, Done WHEN t >= 50 ms (a model primitive sees its
// own guard; the C++ one below reports Done itself) -> End. ex starts at `held` (VERIFY INIT).
std::shared_ptr<ir::Program> range_program(double held, double hi) {
  auto p = std::make_shared<ir::Program>(skeleton());
  const int t = add_type(*p, "Measure", {"Done"}, true);
  const int ex = add_var(*p, "ex", Dim::length());
  const int s = add_var(*p, "s", Dim::time());
  auto& n =
      add_node(*p, "Approach", t, {op(Op::Ge, {var(s, Dim::time()), num(0.045, Dim::time())})});
  n.entry_ranges.push_back({ex, num(0.0, Dim::length()), num(hi, Dim::length()), {}});
  add_reset(n, s, num(0.0, Dim::time()));
  add_flow(n, s, num(1.0));
  add_transition(*p, 0, 0, ir::kEndNode);
  p->initial_node = 0;
  ir::Verify v;
  v.init.push_back({ex, {held, held}, {}});
  p->verify = v;
  return p;
}

/// A C++ primitive that "measures" ex on entry and exposes it in the model state.
class Measure : public Primitive {
 public:
  Measure(std::span<double> x, double measured) : x_(x), measured_(measured) {}
  void enter(const Context&) override { x_[0] = measured_; }
  void desired_state(const Context&, State&) override {}
  int jump(const Context& ctx) override { return ctx.t_node >= 0.045 ? 0 : kNoEvent; }

 private:
  std::span<double> x_;
  double measured_;
};

RunResult run(std::shared_ptr<ir::Program> p, const PrimitiveRegistry& reg) {
  FakeInterface iface;
  Engine e(iface);
  e.add(std::move(p), {}, reg);
  return e.run_for(1.0);
}

PrimitiveRegistry measuring(double measured) {
  PrimitiveRegistry reg;
  reg.add({"Measure", {}, {"Done"}, [measured](const BindContext& b) {
             return std::make_unique<Measure>(b.model_state, measured);
           }});
  return reg;
}

}  // namespace

TEST_CASE("entry range: a C++ primitive that exposes a value outside faults", "[entry_range]") {
  const auto r = run(range_program(0.2, 1.0), measuring(1.5));
  CHECK(r.reason == StopReason::Fault);
  REQUIRE(r.fault);
  CHECK(r.fault->kind == FaultKind::EntryRange);
  CHECK(std::string(fault_kind_name(r.fault->kind)) == "entry_range");
  CHECK(r.fault->message ==
        "node 'Approach' (type Measure): on entry ex = 1.5 lies outside its ENTRY range [0, 1]: "
        "the run left the model, safe stop");
  CHECK_THAT(r.fault->t_s,
             Catch::Matchers::WithinAbs(0.0, 1e-12));  // on the first cycle, before any command
}

TEST_CASE("entry range: the status names the node a failed first entry stopped in",
          "[entry_range]") {
  FakeInterface iface;
  Engine e(iface);
  e.add(range_program(0.2, 1.0), {}, measuring(1.5));
  CHECK(e.status(0).node_name.empty());  // no cycle yet: no node (in particular not End)
  const auto r = e.run_for(1.0);
  REQUIRE(r.fault);
  CHECK(r.fault->node == 0);
  const AutomatonStatus st = e.status(0);
  CHECK(st.node == 0);
  CHECK(st.node_name == "Approach");
  CHECK_FALSE(st.ended);
  CHECK(st.cycles == 1);
}

TEST_CASE("entry range: a C++ primitive inside the range runs on", "[entry_range]") {
  for (const double measured : {0.0, 0.7, 1.0}) {  // both bounds belong to the range
    const auto r = run(range_program(0.2, 1.0), measuring(measured));
    INFO("measured " << measured);
    CHECK(r.reason == StopReason::AllEnded);
    CHECK_FALSE(r.fault);
  }
  const auto nan = run(range_program(0.2, 1.0), measuring(std::nan("")));
  REQUIRE(nan.fault);
  CHECK(nan.fault->kind == FaultKind::EntryRange);
}

TEST_CASE("entry range: a model primitive clamps the held value into the range", "[entry_range]") {
  const auto p = range_program(0.4, 1.0);
  for (const auto& [held, expect] :
       std::vector<std::pair<double, double>>{{0.4, 0.4}, {3.0, 1.0}, {-2.0, 0.0}}) {
    std::vector<double> x = {held, 7.0};
    ModelPrimitive m(BindContext{*p, 0, {}, {}, std::span<double>(x), 0.01, 4, nullptr});
    m.enter(Context{});
    INFO("held " << held);
    CHECK(x[0] == expect);
    CHECK(x[1] == 0.0);  // the = reset of the clock s
  }
  // Through the engine: the run enters and ends (no fault: the clamped value is inside).
  PrimitiveRegistry none;
  const auto ok = run(range_program(3.0, 1.0), none);
  CHECK(ok.reason == StopReason::AllEnded);
  CHECK_FALSE(ok.fault);
  // An empty range (lo > hi): no value; the model primitive keeps the held one and the check
  // faults.
  auto bad = range_program(0.5, 1.0);
  bad->nodes[0].entry_ranges[0].hi = num(-1.0, Dim::length());
  const auto r = run(bad, none);
  REQUIRE(r.fault);
  CHECK(r.fault->kind == FaultKind::EntryRange);
}

namespace {

/// Exposes `measured` (read when bound) as ex on every entry and never ends the node.
class Keep : public Primitive {
 public:
  Keep(std::span<double> x, double measured) : x_(x), measured_(measured) {}
  void enter(const Context&) override { x_[0] = measured_; }
  void desired_state(const Context&, State&) override {}
  int jump(const Context&) override { return kNoEvent; }

 private:
  std::span<double> x_;
  double measured_;
};

}  // namespace

// A hot node swap (Engine::swap_node) brings the node's new parameter values, folded into its
// ENTRY range bounds (as compiling again, or compiler::rebind_param, gives them): the check
// after the re-entry must use the replacement's bounds, not those of the program the automaton
// was built with. The oracle is the range: 1.5 lies inside [0, 2] and outside [0, 1.2].
TEST_CASE("entry range: a node swap that widens or narrows the bound moves the check with it",
          "[entry_range][engine]") {
  auto measured = std::make_shared<double>(0.5);
  PrimitiveRegistry reg;
  reg.add({"Measure", {}, {"Done"}, [measured](const BindContext& b) {
             return std::make_unique<Keep>(b.model_state, *measured);
           }});
  const auto p = range_program(0.2, 1.0);  // ex IN [0, 1]
  FakeInterface iface;
  Engine e(iface);
  e.add(p, {}, reg);
  auto r = e.run_for(0.1);
  REQUIRE_FALSE(r.fault);  // 0.5 in [0, 1]
  // Widen to [0, 2] and expose 1.5 (outside the old bound) from the swapped-in primitive.
  ir::Node wide = p->nodes[0];
  wide.entry_ranges[0].hi = num(2.0, Dim::length());
  *measured = 1.5;
  e.swap_node(0, wide);
  r = e.run_for(0.1);
  INFO((r.fault ? r.fault->message : std::string("no fault")));
  CHECK_FALSE(r.fault);                     // re-entered with 1.5 in [0, 2]
  CHECK(e.status(0).time_in_node_s < 0.1);  // the swap re-entered the node
  // Narrow to [0, 1.2] with the same 1.5: the re-entry faults, naming the new bound.
  ir::Node narrow = p->nodes[0];
  narrow.entry_ranges[0].hi = num(1.2, Dim::length());
  e.swap_node(0, narrow);
  r = e.run_for(0.1);
  REQUIRE(r.fault);
  CHECK(r.fault->kind == FaultKind::EntryRange);
  CHECK(r.fault->message ==
        "node 'Approach' (type Measure): on entry ex = 1.5 lies outside its ENTRY range [0, 1.2]: "
        "the run left the model, safe stop");
}

// A program swap builds a new automaton: its checks are the new program's (the same oracle).
TEST_CASE("entry range: a program swap checks with the new program's bound",
          "[entry_range][engine]") {
  auto measured = std::make_shared<double>(1.5);
  PrimitiveRegistry reg;
  reg.add({"Measure", {}, {"Done"}, [measured](const BindContext& b) {
             return std::make_unique<Keep>(b.model_state, *measured);
           }});
  FakeInterface iface;
  Engine e(iface);
  e.add(range_program(0.2, 2.0), {}, reg);
  REQUIRE_FALSE(e.run_for(0.1).fault);  // 1.5 in [0, 2]
  e.swap_program(0, range_program(0.2, 1.0));
  const auto r = e.run_for(0.1);
  REQUIRE(r.fault);
  CHECK(r.fault->kind == FaultKind::EntryRange);
  CHECK(r.fault->message.find("[0, 1]") != std::string::npos);
}
