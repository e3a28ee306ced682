// Semantic checks and lowering: the door sample's IR (folded parameters in SI, locations),
// unit conversion of parameter values, literal units in expressions, VERIFY, warnings.
#include <catch2/catch.hpp>

#include <numbers>

#include "mmca/compiler/compiler.hpp"
#include "test_util.hpp"

using namespace mmca;

namespace {
compiler::Options opts() {
  compiler::Options o;
  o.use_mmca_path = false;
  return o;
}
const std::string kDoor = (test::source_dir() / "examples/door_opening/door.mmca").string();
const std::string kDoorVerified =
    (test::source_dir() / "examples/door_opening/door_verified.mmca").string();

std::string codes(const compiler::CompileResult& r) {
  std::string s;
  for (const auto& d : r.diagnostics) s += d.code + " ";
  return s;
}

// A spec with one node of the robot library's Follow_Arc, parameters as given.
compiler::CompileResult pull_with(const std::string& params) {
  return compiler::compile_source("pull.mmca",
                                  "INTERFACE = Puma560_XR4000;\nINITNODE = Pull;\nBEGIN\n"
                                  "  NAME = Pull;\n  TYPE = Follow_Arc;\n" +
                                      params + "\n  TRANSITION[Ready] = End;\nEND\n",
                                  opts());
}
// The fault events of the node's type.
std::vector<std::string> p_types_fault(const ir::Program& p, const ir::Node& n) {
  return p.types[static_cast<std::size_t>(n.type_index)].fault_events;
}
const ir::ParamValue& param(const ir::Node& n, const std::string& name) {
  for (const auto& p : n.params)
    if (p.name == name) return p;
  throw std::runtime_error("no parameter " + name);
}
}  // namespace

TEST_CASE("the paper's door sample is byte for byte the paper's text", "[door]") {
  // The seed paper's sample, section 3, as printed (spacing and comments included).
  const std::string paper =
      "INTERFACE = Puma560_XR4000;\n"
      "INITNODE = Approach;\n"
      "BEGIN\n"
      "  NAME = Approach;\n"
      "  TYPE = Visual_Servo;\n"
      "\n"
      "  Object = Door_Handle;    % Servo on a door handle\n"
      "  TRANSITION[End_Position] = Grasp;\n"
      "END\n"
      "BEGIN\n"
      "  NAME = Grasp;\n"
      "  TYPE = Grasp_Object;\n"
      "\n"
      "  Object = Door_Handle;    % Grasp a door handle\n"
      "  TRANSITION[Got_Grip] = Pull;\n"
      "  TRANSITION[Lost_Grip] = Approach;\n"
      "END\n"
      "BEGIN\n"
      "  NAME = Pull;\n"
      "  TYPE = Follow_Arc;\n"
      "\n"
      "  Radius = 0.8;            % Estimate of the arc radius\n"
      "  Angle = 90;              % Open door 90 deg.\n"
      "  TRANSITION[Ready] = End; % Terminates the control cycle\n"
      "END\n";
  CHECK(test::read_file(kDoor) == paper);
}

TEST_CASE("the door sample compiles clean, with the library found by the interface's name",
          "[door]") {
  const auto r = compiler::compile_file(kDoor, opts());
  INFO(dsl::render_text(r.diagnostics, r.sources));
  REQUIRE(r.diagnostics.empty());
  REQUIRE(r.program);
  const ir::Program& p = *r.program;
  CHECK(p.schema_version == ir::kSchemaVersion);
  REQUIRE(p.files.size() == 2);
  CHECK(p.files[0] == kDoor);
  CHECK(p.files[1].find("robots/lib/Puma560_XR4000.mmca") != std::string::npos);

  // Interface: arm[6] rad at 100 Hz, platform[3] m, m, rad at 10 Hz.
  CHECK(p.interface.name == "Puma560_XR4000");
  REQUIRE(p.interface.channels.size() == 2);
  CHECK(p.interface.channels[0].size == 6);
  CHECK(p.interface.channels[0].units == std::vector<ir::Dim>(6, ir::Dim::angle()));
  CHECK(p.interface.channels[0].rate_hz == 100.0);
  CHECK(p.interface.channels[1].units ==
        std::vector<ir::Dim>{ir::Dim::length(), ir::Dim::length(), ir::Dim::angle()});
  CHECK(p.interface.channels[1].rate_hz == 10.0);

  // Nodes, initial node, transitions (events in the type's declaration order).
  REQUIRE(p.nodes.size() == 3);
  CHECK(p.initial_node == 0);
  CHECK(p.nodes[0].name == "Approach");
  CHECK(p.nodes[1].type == "Grasp_Object");
  CHECK(p.types[static_cast<std::size_t>(p.nodes[1].type_index)].events ==
        std::vector<std::string>{"Got_Grip", "Lost_Grip"});
  REQUIRE(p.nodes[1].transitions.size() == 2);
  CHECK(p.nodes[1].transitions[1].event == 1);   // Lost_Grip
  CHECK(p.nodes[1].transitions[1].target == 0);  // -> Approach
  CHECK(p.nodes[2].transitions[0].target == ir::kEndNode);

  // Variables: the union of the types' VARs.
  std::vector<std::string> vars;
  for (const auto& v : p.variables) vars.push_back(v.name);
  // (t_node: the fault events Out_Of_Reach and Stalled read the clock, so it is a variable,
  // after them)
  CHECK(vars == std::vector<std::string>{"ex", "ey", "ez", "e0", "g", "phi", "t_node"});
  CHECK(p.variables[5].dim == ir::Dim::angle());
  CHECK(p.variables[4].range->hi == 1.0);
}

namespace {

// Pull's invariant phi <= Angle, its guards and its flow hold Angle, Min_Speed, Grace and Speed
// folded to constants in SI (half_pi: Angle = 90 deg).
void check_pull_model(const ir::Program& program, const ir::Node& pull, double half_pi) {
  // The invariant phi <= Angle and the guard phi >= Angle hold the folded constant.
  const int phi = 5, t_node = 6;
  std::vector<double> x(7, 0.0);
  REQUIRE(pull.invariant);
  REQUIRE(pull.events.size() == 2);
  REQUIRE(pull.events[0].guard);
  CHECK_FALSE(pull.events[0].fault);
  // FAULT EVENT Stalled WHEN phi < Min_Speed*(t_node - Grace), Min_Speed = 0.15 rad/s, Grace = 2 s
  REQUIRE(pull.events[1].guard);
  CHECK(pull.events[1].fault);
  CHECK(p_types_fault(program, pull) == std::vector<std::string>{"Stalled"});
  x[t_node] = 3.0;  // the bound is 0.15 rad
  x[phi] = 0.149;
  CHECK(test::eval(*pull.events[1].guard, x) == 1.0);
  x[phi] = 0.151;
  CHECK(test::eval(*pull.events[1].guard, x) == 0.0);
  x[t_node] = 0.0;
  x[phi] = half_pi - 1e-9;
  CHECK(test::eval(*pull.invariant, x) == 1.0);
  CHECK(test::eval(*pull.events[0].guard, x) == 0.0);
  x[phi] = half_pi + 1e-9;
  CHECK(test::eval(*pull.invariant, x) == 0.0);
  CHECK(test::eval(*pull.events[0].guard, x) == 1.0);
  // No parameter is left in the node's expressions: no Var other than the model's, and the
  // constants carry their SI value.
  bool found_constant = false;
  test::walk(*pull.invariant, [&](const ir::Expr& e) {
    if (e.op == ir::Op::Const) {
      found_constant = true;
      CHECK_THAT(e.value, Catch::Matchers::WithinRel(half_pi, 1e-12));
      CHECK(e.dim == ir::Dim::angle());
      CHECK(e.index == -1);
    }
  });
  CHECK(found_constant);
}

void check_pull_flow(const ir::Node& pull) {
  const int phi = 5;
  std::vector<double> x(7, 0.0);
  // phi' = Speed + w with Speed = 0.5 rad/s; entry phi := 0.
  REQUIRE(pull.flows.size() == 2);  // phi and the clock t_node
  CHECK(pull.flows[0].var == phi);
  // phi' = Speed + w, |w| <= 10 rad/s (the door's rate about the nominal Speed)
  REQUIRE(pull.inputs.size() == 1);
  CHECK(pull.inputs[0].range.lo == -10.0);
  CHECK(pull.inputs[0].range.hi == 10.0);
  CHECK(test::eval(pull.flows[0].rhs, x, {0.0}) == 0.5);
  CHECK_THAT(test::eval(pull.flows[0].rhs, x, {-0.2}), Catch::Matchers::WithinAbs(0.3, 1e-12));
  CHECK(pull.flows[0].rhs.dim == ir::Dim::angle() / ir::Dim::time());
  REQUIRE(pull.entry.size() == 2);  // phi := 0 and the clock's t_node := 0
  CHECK(test::eval(pull.entry[0].value, x) == 0.0);
}

void check_approach_model(const ir::Node& approach) {
  // Approach: a rate interval per axis about the nominal approach, ex' = -Min_Approach + wx
  // with wx in [-0.57, 0.93] m/s (no contraction; at Min_Approach = 0.18 m/s the rate set is
  // [-0.75, 0.75] m/s); the entry e0 = ex + ey + ez; End_Position uses Tolerance = 0.005 m; the
  // fault event Out_Of_Reach when one of ex, ey, ez > e0 - Min_Approach (t_node - Grace), Grace
  // = 1 s.
  REQUIRE(approach.flows.size() == 4);  // ex, ey, ez and the clock t_node (e0 has none)
  REQUIRE(approach.inputs.size() == 3);
  for (const auto& in : approach.inputs) {
    CHECK(in.range.lo == -0.57);
    CHECK(in.range.hi == 0.93);
    // the rate set's ends at the default (differences of O(1) numbers: absolute 1e-12)
    CHECK_THAT(in.range.lo - 0.18, Catch::Matchers::WithinAbs(-0.75, 1e-12));
    CHECK_THAT(in.range.hi - 0.18, Catch::Matchers::WithinAbs(0.75, 1e-12));
  }
  std::vector<double> xs = {0.1, 0.2, 0.3, 0, 0, 0, 0};
  // Folded constants evaluated in double, differences again.
  CHECK_THAT(test::eval(approach.flows[0].rhs, xs, {0.3, -0.2, 0.1}),
             Catch::Matchers::WithinAbs(0.3 - 0.18, 1e-12));
  CHECK_THAT(test::eval(approach.flows[1].rhs, xs, {0.3, -0.2, 0.1}),
             Catch::Matchers::WithinAbs(-0.2 - 0.18, 1e-12));
  CHECK_THAT(test::eval(approach.flows[2].rhs, xs, {0.3, -0.2, 0.1}),
             Catch::Matchers::WithinAbs(0.1 - 0.18, 1e-12));
  CHECK_THAT(test::eval(approach.flows[0].rhs, xs, {0.0, 0.0, 0.0}),
             Catch::Matchers::WithinAbs(-0.18, 1e-12));  // nominal
  CHECK(approach.flows[0].rhs.dim == ir::Dim::length() / ir::Dim::time());
  REQUIRE(approach.entry.size() == 2);  // e0 and the clock
  CHECK_THAT(test::eval(approach.entry[0].value, xs), Catch::Matchers::WithinRel(0.6, 1e-12));
  const auto& guard = *approach.events[0].guard;
  CHECK(test::eval(guard, {0.004, 0.004, 0.0049, 0, 0, 0, 0}) == 1.0);
  CHECK(test::eval(guard, {0.004, 0.006, 0.0, 0, 0, 0, 0}) == 0.0);
  REQUIRE(approach.events.size() == 2);
  CHECK(approach.events[1].fault);
  const auto& reach = *approach.events[1].guard;  // at t_node = 2 s the bound is e0 - 0.18 m
  CHECK(test::eval(reach, {0.31, 0.3, 0.31, 0.5, 0, 0, 2.0}) == 0.0);
  CHECK(test::eval(reach, {0.1, 0.33, 0.1, 0.5, 0, 0, 2.0}) == 1.0);
  CHECK(test::eval(reach, {0.58, 0.0, 0.0, 0.5, 0, 0, 0.5}) == 0.0);  // inside Grace: e0 + 0.09 m
}

}  // namespace

TEST_CASE("door: parameters folded in SI — Angle = 90 (deg) is pi/2 rad, Radius = 0.8 m",
          "[door]") {
  const auto r = compiler::compile_file(kDoor, opts());
  REQUIRE(r.program);
  const ir::Node& pull = r.program->nodes[2];
  const double half_pi = std::acos(-1.0) / 2;  // independent of the compiler's deg factor
  CHECK(param(pull, "Angle").number == Approx(half_pi).epsilon(1e-15));
  CHECK(param(pull, "Angle").dim == ir::Dim::angle());
  CHECK_FALSE(param(pull, "Angle").is_default);
  CHECK(param(pull, "Radius").number == 0.8);
  CHECK(param(pull, "Radius").dim == ir::Dim::length());
  CHECK(param(pull, "Speed").is_default);
  CHECK(param(pull, "Speed").number == 0.5);
  const ir::Node& approach = r.program->nodes[0];
  CHECK(param(approach, "Object").symbol == "Door_Handle");
  CHECK(param(approach, "Gain").number == 2.0);
  CHECK(param(approach, "Tolerance").number == 0.005);

  check_pull_model(*r.program, pull, half_pi);
  check_pull_flow(pull);
  check_approach_model(approach);
}

TEST_CASE("door: every IR object has a source location", "[door]") {
  const auto r = compiler::compile_file(kDoorVerified, opts());
  REQUIRE(r.program);
  const ir::Program& p = *r.program;
  CHECK(p.initial_loc.valid());
  CHECK(p.interface.loc.valid());
  for (const auto& c : p.interface.channels) CHECK(c.loc.valid());
  for (const auto& t : p.types) {
    CHECK(t.loc.valid());
    for (const auto& d : t.params) CHECK(d.loc.valid());
  }
  for (const auto& v : p.variables) CHECK(v.loc.valid());
  auto all_locs = [](const ir::Expr& e) {
    test::walk(e, [](const ir::Expr& x) { CHECK(x.loc.valid()); });
  };
  for (const auto& n : p.nodes) {
    CHECK(n.loc.valid());
    CHECK(n.name_loc.valid());
    for (const auto& prm : n.params) CHECK(prm.loc.valid());
    for (const auto& in : n.inputs) CHECK(in.loc.valid());
    for (const auto& f : n.flows) {
      CHECK(f.loc.valid());
      all_locs(f.rhs);
    }
    for (const auto& e : n.entry) {
      CHECK(e.loc.valid());
      all_locs(e.value);
    }
    if (n.invariant) all_locs(*n.invariant);
    for (const auto& e : n.events) {
      CHECK(e.loc.valid());
      if (e.guard) all_locs(*e.guard);
    }
    for (const auto& t : n.transitions) CHECK(t.loc.valid());
  }
  REQUIRE(p.verify);
  CHECK(p.verify->loc.valid());
  for (const auto& s : p.verify->safe) all_locs(s.predicate);
  // Positions are exact: "Pull" in "  NAME = Pull;" is line 21, columns 10..13 of the spec.
  const auto& nl = p.nodes[2].name_loc;
  CHECK(p.files[static_cast<std::size_t>(nl.file)] == kDoorVerified);
  CHECK(nl.line == 21);
  CHECK(nl.column == 10);
  CHECK(nl.end_line == 21);
  CHECK(nl.end_column == 13);
  // The guard of Ready is in the library: "phi >= Angle" in its EVENT line.
  const auto& gl = p.nodes[2].events[0].guard->loc;
  CHECK(p.files[static_cast<std::size_t>(gl.file)].find("Puma560_XR4000.mmca") !=
        std::string::npos);
  auto range =
      r.sources.range_from_line_col(gl.file, gl.line, gl.column, gl.end_line, gl.end_column);
  REQUIRE(range);
  CHECK(r.sources.text(*range) == "phi >= Angle");
}

TEST_CASE("door with VERIFY: initial set, horizon, SAFE, REACH and SWEEP in SI", "[door]") {
  const auto r = compiler::compile_file(kDoorVerified, opts());
  INFO(dsl::render_text(r.diagnostics, r.sources));
  REQUIRE(r.diagnostics.empty());
  REQUIRE(r.program);
  const auto& v = *r.program->verify;
  REQUIRE(v.init.size() == 4);
  CHECK(v.init[2].var == 2);                      // ez
  CHECK(v.init[2].range == ir::Range{0.0, 0.8});  // INIT ez IN [0, 0.8] (m)
  // Approach's ENTRY ex, ey, ez IN [0, Max_Error] with its Max_Error = 0.8 m folded in.
  const auto& ranges = r.program->nodes[0].entry_ranges;
  REQUIRE(ranges.size() == 3);
  for (int i = 0; i < 3; ++i) {
    CHECK(ranges[static_cast<std::size_t>(i)].var == i);
    CHECK(test::eval(ranges[static_cast<std::size_t>(i)].lo, {}, {}, 0) == 0.0);
    CHECK(test::eval(ranges[static_cast<std::size_t>(i)].hi, {}, {}, 0) == 0.8);
  }
  CHECK(r.program->variables.at(6).name == "retries");  // the Retry node's counter
  CHECK(v.init[3].var == 6);
  CHECK(v.init[3].range == ir::Range{0.0, 0.0});
  CHECK(*v.horizon_s == 75.0);
  REQUIRE(v.safe.size() == 1);
  CHECK(v.safe[0].label == "never pull before the grip");
  // NOT (Pull AND g < 1): false only in Pull (node 2) with g < 1.
  const auto& pred = v.safe[0].predicate;
  CHECK(test::eval(pred, {0, 0, 0, 0, 0.5, 0}, {}, 2) == 0.0);  // g is variable 4
  CHECK(test::eval(pred, {0, 0, 0, 0, 1.0, 0}, {}, 2) == 1.0);
  CHECK(test::eval(pred, {0, 0, 0, 0, 0.5, 0}, {}, 1) == 1.0);
  REQUIRE(v.reach.size() == 1);
  CHECK(v.reach[0].node == ir::kEndNode);
  CHECK(v.reach[0].within_s == 75.0);
  REQUIRE(v.sweeps.size() == 1);
  CHECK(v.sweeps[0].node == 2);
  CHECK(v.sweeps[0].param == "Speed");
  CHECK(v.sweeps[0].range == ir::Range{0.2, 1.0});
  CHECK(v.sweeps[0].steps == 9);
}

TEST_CASE("a bare number takes the parameter's declared unit, written units convert", "[units]") {
  const double pi = std::acos(-1.0);
  SECTION("degrees") {
    auto r = pull_with("Angle = 45;");
    REQUIRE(r.program);
    CHECK_THAT(param(r.program->nodes[0], "Angle").number,
               Catch::Matchers::WithinRel(pi / 4, 1e-12));
  }
  SECTION("radians written") {
    auto r = pull_with("Angle = 1.2 rad;");
    REQUIRE(r.program);
    CHECK_THAT(param(r.program->nodes[0], "Angle").number, Catch::Matchers::WithinRel(1.2, 1e-12));
  }
  SECTION("centimetres and millimetres to metres") {
    auto r = pull_with("Angle = 10; Radius = 80 cm;");
    REQUIRE(r.program);
    CHECK_THAT(param(r.program->nodes[0], "Radius").number, Catch::Matchers::WithinRel(0.8, 1e-12));
    auto r2 = pull_with("Angle = 10; Radius = 250 mm;");
    REQUIRE(r2.program);
    CHECK_THAT(param(r2.program->nodes[0], "Radius").number,
               Catch::Matchers::WithinRel(0.25, 1e-12));
  }
  SECTION("deg/s to rad/s, folded into the flow") {
    auto r = pull_with("Angle = 10; Speed = 30 deg/s;");
    REQUIRE(r.program);
    CHECK_THAT(param(r.program->nodes[0], "Speed").number,
               Catch::Matchers::WithinRel(pi / 6, 1e-12));
    CHECK_THAT(test::eval(r.program->nodes[0].flows[0].rhs, {0, 0}, {0}),
               Catch::Matchers::WithinRel(pi / 6, 1e-12));
  }
  SECTION("negative values and the range check after conversion") {
    auto r = pull_with("Angle = -1;");
    CHECK(codes(r) == "E0505 ");
    auto r2 = pull_with("Angle = 3.2 rad;");  // 183 deg > 180 deg
    CHECK(codes(r2) == "E0505 ");
    auto r3 = pull_with("Angle = 3.1 rad;");
    CHECK(r3.program);
  }
  SECTION("not convertible") {
    auto r = pull_with("Angle = 90 m;");
    CHECK(codes(r) == "E0506 ");
  }
}

TEST_CASE("units of the model: literals take their context's unit, dimensions propagate",
          "[units]") {
  const std::string lib =
      "INTERFACE Sim CHANNEL q[1] : rad RATE 1 Hz; END\n"
      "PRIMITIVE Cart\n"
      "  PARAM Mass : kg IN [0.1, 100] = 2;\n"
      "  PARAM Force : N = 4;\n"
      "  PARAM K : N/m = 8;\n"
      "  VAR x : m;  VAR v : m/s;\n"
      "  INPUT f : N IN [-1, 1];\n"
      "  FLOW x' = v;\n"
      "  FLOW v' = (Force - K*x + f) / Mass;\n"
      "  INVARIANT x <= 2 AND x >= -200 cm AND v*v <= 4 m^2/s^2;\n"
      "  EVENT Far WHEN sqrt(x^2) >= 1.5 m;\n"
      "  EVENT Turned WHEN atan2(v, 1 m/s) > 10 deg;\n"
      "END\n"
      "INTERFACE = Sim; INITNODE = C;\n"
      "BEGIN NAME = C; TYPE = Cart; Mass = 4; TRANSITION[Far] = End; TRANSITION[Turned] = End; "
      "END\n";
  auto r = compiler::compile_source("cart.mmca", lib, opts());
  INFO(dsl::render_text(r.diagnostics, r.sources));
  REQUIRE(r.diagnostics.empty());
  const ir::Node& n = r.program->nodes[0];
  // v' = (4 - 8 x + f) / 4 at x = 0.5, f = 1: (4 - 4 + 1) / 4 = 0.25 m/s^2.
  CHECK_THAT(test::eval(n.flows[1].rhs, {0.5, 0.0}, {1.0}),
             Catch::Matchers::WithinRel(0.25, 1e-12));
  CHECK(n.flows[1].rhs.dim == ir::Dim::length() / ir::Dim::time().pow(2));
  // INVARIANT: "x <= 2" takes m; -200 cm = -2 m.
  CHECK(test::eval(*n.invariant, {1.9, 1.0}) == 1.0);
  CHECK(test::eval(*n.invariant, {-2.1, 1.0}) == 0.0);
  CHECK(test::eval(*n.invariant, {0.0, 2.1}) == 0.0);
  CHECK(test::eval(*n.events[0].guard, {-1.6, 0}) == 1.0);
  // atan2(v, 1 m/s) > 10 deg: at v = 0.2 m/s, atan(0.2) = 11.3 deg.
  CHECK(test::eval(*n.events[1].guard, {0, 0.2}) == 1.0);
  CHECK(test::eval(*n.events[1].guard, {0, 0.15}) == 0.0);
}

TEST_CASE("parameter kinds: SYMBOL, INT, BOOL, lists", "[sema]") {
  const std::string spec =
      "INTERFACE Sim CHANNEL q[2] : [rad, m] RATE 50 Hz; END\n"
      "PRIMITIVE Kinds\n"
      "  PARAM Name : SYMBOL;  PARAM N : INT IN [1, 5] = 2;  PARAM On : BOOL = FALSE;\n"
      "  PARAM Path : m;\n"
      "  VAR t : s;  FLOW t' = 1;\n"
      "  EVENT Done WHEN On AND t >= N * 1 s;\n"
      "END\n"
      "INITNODE = K; INTERFACE = Sim;\n"
      "BEGIN NAME = K; TYPE = Kinds; Name = \"a b\"; N = 4; On = TRUE; Path = [1, 20 cm, 3 mm];"
      " TRANSITION[Done] = End; END\n";
  auto r = compiler::compile_source("kinds.mmca", spec, opts());
  INFO(dsl::render_text(r.diagnostics, r.sources));
  REQUIRE(r.program);
  const ir::Node& n = r.program->nodes[0];
  CHECK(param(n, "Name").symbol == "a b");
  CHECK(param(n, "N").number == 4);
  CHECK(param(n, "On").number == 1);
  CHECK(param(n, "Path").numbers == std::vector<double>{1.0, 0.2, 0.003});
  CHECK(test::eval(*n.events[0].guard, {3.9}) == 0.0);
  CHECK(test::eval(*n.events[0].guard, {4.0}) == 1.0);
  CHECK(r.program->interface.channels[0].units ==
        std::vector<ir::Dim>{ir::Dim::angle(), ir::Dim::length()});
}

TEST_CASE("warnings do not stop compilation, --werror-style promotion does", "[sema]") {
  auto path = test::source_dir() / "tests/compiler/golden/structure_warnings.mmca";
  auto r = compiler::compile_file(path.string(), opts());
  CHECK(r.program);
  CHECK_FALSE(r.has_errors());
  CHECK(dsl::count(r.diagnostics, dsl::Severity::Warning) == 4);
  dsl::promote_warnings(r.diagnostics);
  CHECK(r.has_errors());
}

TEST_CASE("an unreadable spec is diagnostic E0300, not an exception", "[sema]") {
  auto r = compiler::compile_file("/nonexistent/spec.mmca", opts());
  REQUIRE(r.diagnostics.size() == 1);
  CHECK(r.diagnostics[0].code == "E0300");
  CHECK(r.diagnostics[0].message.find("/nonexistent/spec.mmca") != std::string::npos);
  CHECK_FALSE(r.program);
}

TEST_CASE("diagnostics come sorted by position and carry the exact range", "[sema]") {
  auto r = pull_with("Angle = 200;\n  Radius = 9;");
  REQUIRE(r.diagnostics.size() == 2);
  const auto a = r.sources.resolve(r.diagnostics[0].range);
  const auto b = r.sources.resolve(r.diagnostics[1].range);
  CHECK(a.start.line == 6);
  CHECK(a.start.column == 9);  // "Angle = 200;" starts the line
  CHECK(a.end.column == 11);   // "200"
  CHECK(b.start.line == 7);
  CHECK(r.sources.text(r.diagnostics[1].range) == "9");
}

TEST_CASE("garbage input never throws and yields errors", "[sema]") {
  std::string junk;
  std::uint32_t s = 12345;
  for (int i = 0; i < 5000; ++i) {
    s = s * 1664525u + 1013904223u;
    junk += static_cast<char>(s >> 24);
  }
  compiler::CompileResult r;
  REQUIRE_NOTHROW(r = compiler::compile_source("junk.mmca", junk, opts()));
  CHECK(r.has_errors());
  CHECK_FALSE(r.program);
}
