// IR JSON: lossless round trip of a fully populated Program, and precise errors for bad documents.
#include <catch2/catch.hpp>

#include <cfloat>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include <nlohmann/json.hpp>

#include "mmca/ir/ir_json.hpp"
#include "random_expr.hpp"

using namespace mmca::ir;
using nlohmann::json;

namespace {

SourceLoc L(int file, int line, int col, int len = 3) {
  return {file, line, col, line, col + len};
}

Expr var(int i, Dim d, SourceLoc loc) {
  return make_var(i, d, loc);
}

// The pieces of full_program(): every field of every IR type set to a non-default value.
void full_interface(Program& p) {
  const Dim m = Dim::length();
  p.files = {"examples/door_opening/door.mmca", "robots/lib/Puma560_XR4000.mmca"};
  p.interface.name = "Puma560_XR4000";
  p.interface.loc = L(1, 1, 1, 24);
  p.interface.channels = {{"arm", 6, std::vector<Dim>(6, Dim::angle()), 100.0, L(1, 2, 3)},
                          {"platform", 3, {m, m, Dim::angle()}, 10.0, L(1, 3, 3)}};
}

std::vector<PrimitiveType> full_types() {
  const Dim m = Dim::length();
  const Dim per_s = Dim::none() / Dim::time();
  PrimitiveType servo;
  servo.name = "Visual_Servo";
  servo.params = {{"Object", ParamKind::Symbol, Dim::none(), std::nullopt, false, L(1, 7, 9)},
                  {"Gain", ParamKind::Quantity, per_s, Range{0.1, 20}, true, L(1, 8, 9)},
                  {"Tolerance", ParamKind::Quantity, m, Range{0.0001, 0.1}, true, L(1, 9, 9)},
                  {"Count", ParamKind::Int, Dim::none(), Range{1, 5}, true, L(1, 10, 9)},
                  {"Flag", ParamKind::Bool, Dim::none(), std::nullopt, true, L(1, 11, 9)}};
  servo.events = {"End_Position", "Lost"};
  servo.fault_events = {"Lost"};  // FAULT EVENT Lost
  servo.has_model = true;
  servo.loc = L(1, 6, 1);
  PrimitiveType grasp;
  grasp.name = "Grasp_Object";
  grasp.events = {"Got_Grip"};
  grasp.loc = L(1, 20, 1);
  return {servo, grasp};
}

// The Servo node's model: flows, entry resets and ranges, invariant, guards.
void servo_model(Node& a) {
  const Dim m = Dim::length();
  const Dim per_s = Dim::none() / Dim::time();
  // FLOW ex' = -2*ex + w
  Expr rhs =
      make_op(Op::Add,
              {make_op(Op::Mul, {make_const(-2.0, per_s, L(1, 14, 15)), var(0, m, L(1, 14, 20))},
                       L(1, 14, 15, 8)),
               make_input(0, m / Dim::time(), L(1, 14, 25, 1))},
              L(1, 14, 15, 11));
  a.flows = {{0, rhs, L(1, 14, 3)},
             {1, make_const(1.0 / 3.0, m / Dim::time(), L(1, 15, 3)), L(1, 15, 3)}};
  a.entry = {{2, make_const(0.0, Dim::none(), L(1, 23, 13)), L(1, 23, 3)}};
  // ENTRY x IN [0, 2*ex]: a range reset (a bound reading the pre-state)
  a.entry_ranges = {{1, make_const(0.0, m, L(1, 22, 15)),
                     make_op(Op::Mul, {make_const(2.0), var(0, m, L(1, 22, 20))}, L(1, 22, 18)),
                     L(1, 22, 3)}};
  a.invariant = make_op(Op::Le, {var(2, Dim::none(), L(1, 24, 13)), make_const(1.0)}, L(1, 24, 13));
  Expr guard = make_op(
      Op::And,
      {make_op(Op::Le, {make_op(Op::Abs, {var(0, m, L(1, 16, 30))}), make_const(0.005, m)}),
       make_op(Op::Not, {make_op(Op::Gt, {make_op(Op::Atan2, {var(1, m, {}), var(0, m, {})}),
                                          make_const(M_PI)})})},
      L(1, 16, 25, 40));
  guard.args[0].args[0].loc = L(1, 16, 26, 7);
  a.events = {{"End_Position", guard, L(1, 16, 3)}, {"Lost", std::nullopt, L(1, 17, 3), true}};
}

Node servo_node() {
  const Dim m = Dim::length();
  const Dim per_s = Dim::none() / Dim::time();
  Node a;
  a.name = "Servo";
  a.type = "Visual_Servo";
  a.type_index = 0;
  a.params = {{"Object", ParamKind::Symbol, 0, {}, "Door_Handle", Dim::none(), false, L(0, 5, 3)},
              {"Gain", ParamKind::Quantity, 2.0, {}, "", per_s, true, L(1, 8, 9)},
              {"Tolerance",
               ParamKind::Quantity,
               0.005,
               {0.1, -0.0, 1e-300, DBL_MAX, 4.9e-324},
               "",
               m,
               false,
               L(0, 6, 3)},
              {"Count", ParamKind::Int, 3, {}, "", Dim::none(), false, L(0, 7, 3)},
              {"Flag", ParamKind::Bool, 1, {}, "", Dim::none(), true, L(1, 11, 9)}};
  a.inputs = {{"w", m / Dim::time(), Range{-0.002, 0.002}, L(1, 13, 9)}};
  servo_model(a);
  a.transitions = {{0, 1, L(0, 8, 3)}, {1, kEndNode, L(0, 9, 3)}};
  a.loc = {0, 3, 1, 10, 3};
  a.name_loc = L(0, 4, 10, 5);
  return a;
}

Node grasp_node() {
  Node b;
  b.name = "Grasp";
  b.type = "Grasp_Object";
  b.type_index = 1;
  b.events = {
      {"Got_Grip", make_op(Op::Ge, {var(2, Dim::none(), {}), make_const(1.0)}), L(1, 25, 3)}};
  b.transitions = {{0, kEndNode, L(0, 14, 3)}};
  b.loc = {0, 12, 1, 16, 3};
  b.name_loc = L(0, 13, 10, 5);
  return b;
}

Verify full_verify() {
  Verify v;
  v.init = {{0, Range{-0.3, 0.3}, L(0, 20, 3)}, {2, Range{0, 0}, L(0, 21, 3)}};
  v.horizon_s = 30.0;
  Expr in_grasp;
  in_grasp.op = Op::InNode;
  in_grasp.index = 1;
  in_grasp.boolean = true;
  in_grasp.loc = L(0, 23, 40, 5);
  Expr in_end = in_grasp;
  in_end.index = kEndNode;
  v.safe = {
      {"never pull before the grip",
       make_op(Op::Not,
               {make_op(Op::And, {in_grasp, make_op(Op::Lt, {var(2, {}, {}), make_const(1)})})}),
       L(0, 23, 3)},
      {"", make_op(Op::Or, {in_end, make_bool(true, L(0, 24, 9))}), L(0, 24, 3)}};
  v.reach = {{kEndNode, 30.0, L(0, 25, 3)}, {1, 12.5, L(0, 26, 3)}};
  v.sweeps = {{-1, 0, "Gain", Range{0.2, 1.0}, 9, L(0, 27, 3)},
              {1, -1, "", Range{-0.1, 0.1}, 5, L(0, 28, 3)}};
  v.loc = {0, 19, 1, 29, 3};
  return v;
}

// Every field of every IR type set to a non-default value.
Program full_program() {
  const Dim m = Dim::length();
  Program p;
  full_interface(p);
  p.types = full_types();
  p.variables = {{"ex", m, Range{-1, 1}, L(1, 12, 7)},
                 {"ey", m, std::nullopt, L(1, 12, 18)},
                 {"g", Dim::none(), Range{0, 1}, L(1, 22, 7)}};
  p.nodes = {servo_node(), grasp_node()};
  p.initial_node = 0;
  p.initial_loc = L(0, 2, 12, 5);
  p.verify = full_verify();
  return p;
}

// Runs `mutate` on the JSON of the full program and expects an IrFormatError mentioning `needle`.
std::string error_of(const json& doc) {
  try {
    (void)program_from_json(doc);
  } catch (const IrFormatError& e) {
    return e.what();
  }
  return "<no error>";
}
template <class F>
std::string error_after(F mutate) {
  json doc = to_json(full_program());
  mutate(doc);
  return error_of(doc);
}

}  // namespace

TEST_CASE("a fully populated Program round-trips through JSON text unchanged", "[json]") {
  const Program p = full_program();
  const std::string text = to_json(p).dump(2);
  const Program back = program_from_json(json::parse(text));
  CHECK(back == p);
  // and the text is a fixed point
  CHECK(to_json(back).dump(2) == text);
  // every field matters to operator== (sanity of the oracle): a changed location is seen
  Program changed = back;
  changed.nodes[0].events[0].guard->args[0].args[0].loc.column += 1;
  CHECK_FALSE(changed == p);
}

TEST_CASE("the JSON document uses readable names beside indices", "[json]") {
  const json doc = to_json(full_program());
  CHECK(doc["schema_version"] == kSchemaVersion);
  CHECK(doc["nodes"][0]["transitions"][0]["target"] == 1);
  CHECK(doc["nodes"][0]["transitions"][0]["target_name"] == "Grasp");
  CHECK(doc["nodes"][0]["transitions"][1]["target_name"] == "End");
  CHECK(doc["nodes"][0]["transitions"][1]["event_name"] == "Lost");
  CHECK(doc["nodes"][0]["flows"][0]["var_name"] == "ex");
  const json& mul = doc["nodes"][0]["flows"][0]["rhs"]["args"][0];
  CHECK(mul["op"] == "*");
  CHECK(mul["args"][1]["op"] == "var");
  CHECK(mul["args"][1]["name"] == "ex");
  CHECK(mul["args"][1]["dim"] == "m");
  CHECK(doc["nodes"][0]["flows"][0]["rhs"]["args"][1]["name"] == "w");
  CHECK(doc["verify"]["safe"][0]["predicate"]["args"][0]["args"][0]["name"] == "Grasp");
  CHECK(doc["nodes"][1]["invariant"].is_null());
}

TEST_CASE("random expressions with locations and dimensions round-trip exactly", "[json]") {
  test::ExprGen gen(99, {});
  for (int i = 0; i < 1000; ++i) {
    Expr e = gen.any();
    // scatter locations, dimensions and awkward doubles over the tree
    std::function<void(Expr&)> decorate = [&](Expr& n) {
      if (gen.pick(0, 2) == 0)
        n.loc = {gen.pick(-1, 3), gen.pick(1, 500), gen.pick(1, 80), gen.pick(1, 500),
                 gen.pick(1, 80)};
      if (gen.pick(0, 3) == 0)
        n.dim = Dim{{static_cast<std::int8_t>(gen.pick(-3, 3)), 0,
                     static_cast<std::int8_t>(gen.pick(-2, 2)), 0}};
      if (n.op == Op::Const && gen.pick(0, 4) == 0) {
        const double specials[] = {-0.0, 5e-324, DBL_MAX, -DBL_MAX, DBL_MIN, 0.1, 1.0 / 3.0, 1e300};
        n.value = specials[gen.pick(0, 7)];
      }
      for (auto& a : n.args) decorate(a);
    };
    decorate(e);
    const std::string text = to_json(e).dump();
    const Expr back = expr_from_json(json::parse(text));
    // equal, with bit-exact constants including the sign of zero
    std::function<bool(const Expr&, const Expr&)> bits = [&](const Expr& a, const Expr& b) {
      if (std::signbit(a.value) != std::signbit(b.value)) return false;
      for (std::size_t k = 0; k < a.args.size(); ++k)
        if (!bits(a.args[k], b.args[k])) return false;
      return true;
    };
    const bool ok = back == e && bits(e, back);
    if (!ok) {
      INFO(text);
      REQUIRE(ok);
    }
  }
}

TEST_CASE("write_ir_file / read_ir_file round-trip and leave no temporary behind", "[json]") {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(MMCA_BINARY_DIR) / "tests_ir_tmp";
  fs::create_directories(dir);
  const fs::path file = dir / "door.ir.json";
  const Program p = full_program();
  write_ir_file(p, file.string());
  CHECK(read_ir_file(file.string()) == p);
  int entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    (void)e;
    ++entries;
  }
  CHECK(entries == 1);

  // A program the writer refuses (non-finite number) leaves the old file intact.
  Program bad = p;
  bad.nodes[0].params[1].number = std::numeric_limits<double>::quiet_NaN();
  try {
    write_ir_file(bad, file.string());
    FAIL("writer accepted NaN");
  } catch (const IrFormatError& e) {
    CHECK_THAT(e.what(), Catch::Contains("/nodes/0/params/1/number"));
    CHECK_THAT(e.what(), Catch::Contains("nan"));
  }
  CHECK(read_ir_file(file.string()) == p);

  CHECK_THROWS_AS(read_ir_file((dir / "missing.ir.json").string()), std::runtime_error);
  CHECK_THROWS_AS(write_ir_file(p, (dir / "no_such_dir" / "x.ir.json").string()),
                  std::runtime_error);
  { std::ofstream(dir / "garbage.ir.json") << "{ \"schema_version\": 1, "; }
  try {
    (void)read_ir_file((dir / "garbage.ir.json").string());
    FAIL("garbage accepted");
  } catch (const IrFormatError& e) {
    CHECK_THAT(e.what(), Catch::Contains("garbage.ir.json") && Catch::Contains("not valid JSON"));
  }
  fs::remove_all(dir);
}

TEST_CASE("schema_version: missing, wrong type or unsupported is a clear error", "[json]") {
  CHECK_THAT(
      error_after([](json& d) { d.erase("schema_version"); }),
      Catch::Contains("missing 'schema_version'") && Catch::Contains("supports schema_version 2"));
  CHECK_THAT(error_after([](json& d) { d["schema_version"] = 7; }),
             Catch::Contains("/schema_version: unsupported schema_version 7"));
  CHECK_THAT(error_after([](json& d) { d["schema_version"] = "1"; }),
             Catch::Contains("/schema_version: expected an integer, found a string"));
  CHECK_THAT(error_of(json::array()), Catch::Contains("an IR document is a JSON object"));
}

TEST_CASE("fault events: written only when present and read back", "[json][fault_event]") {
  const json doc = to_json(full_program());
  CHECK(doc["schema_version"] == 2);
  CHECK(doc["types"][0]["fault_events"] == json::array({"Lost"}));
  CHECK_FALSE(doc["types"][1].contains("fault_events"));  // none: the key is omitted
  CHECK(doc["nodes"][0]["events"][1]["fault"] == true);
  CHECK_FALSE(doc["nodes"][0]["events"][0].contains("fault"));
  const Program back = program_from_json(doc);
  CHECK(back.types[0].is_fault_event(1));
  CHECK_FALSE(back.types[0].is_fault_event(0));
  CHECK_FALSE(back.types[0].is_fault_event(7));  // out of range: not a fault event
  CHECK(back.nodes[0].events[1].fault);
  // a version-1 document is not read (its operators are binary; recompile the spec)
  json v1 = doc;
  v1["schema_version"] = 1;
  CHECK_THROWS_WITH(program_from_json(v1), Catch::Contains("unsupported schema_version 1") &&
                                               Catch::Contains("supports schema_version 2"));
}

TEST_CASE("fault events: bad flags are rejected at their pointer", "[json][fault_event]") {
  CHECK_THAT(error_after([](json& d) { d["types"][0]["fault_events"] = {"Gone"}; }),
             Catch::Contains("/types/0/fault_events/0") &&
                 Catch::Contains("'Gone' is not one of the type's events"));
  CHECK_THAT(error_after([](json& d) {
               d["types"][0]["fault_events"] = {"Lost", "Lost"};
             }),
             Catch::Contains("/types/0/fault_events/1"));
  CHECK_THAT(error_after([](json& d) {
               d["types"][0]["fault_events"] = {"Lost", "End_Position"};
             }),
             Catch::Contains("/types/0/fault_events/1"));  // out of the declaration order
  CHECK_THAT(error_after([](json& d) { d["types"][0]["fault_events"] = 3; }),
             Catch::Contains("/types/0/fault_events"));
  CHECK_THAT(error_after([](json& d) { d["nodes"][0]["events"][0]["fault"] = true; }),
             Catch::Contains("/nodes/0/events/0/fault") &&
                 Catch::Contains("differs from its type's fault_events"));
  CHECK_THAT(error_after([](json& d) { d["nodes"][0]["events"][1].erase("fault"); }),
             Catch::Contains("/nodes/0/events/1/fault"));
  CHECK_THAT(error_after([](json& d) { d["nodes"][0]["events"][1]["fault"] = "yes"; }),
             Catch::Contains("/nodes/0/events/1/fault"));
}

TEST_CASE("range resets: the first entries, lo and hi, one form per reset", "[json][entry_range]") {
  const json doc = to_json(full_program());
  const json& entry = doc["nodes"][0]["entry"];
  REQUIRE(entry.size() == 2);
  CHECK(entry[0].contains("lo"));  // the range reset first (applied first)
  CHECK(entry[0].contains("hi"));
  CHECK_FALSE(entry[0].contains("value"));
  CHECK(entry[1].contains("value"));
  CHECK(program_from_json(doc).nodes[0].entry_ranges == full_program().nodes[0].entry_ranges);
  CHECK_THAT(error_after([](json& d) {
               d["nodes"][0]["entry"][0]["value"] = d["nodes"][0]["entry"][0]["lo"];
             }),
             Catch::Contains("/nodes/0/entry/0") && Catch::Contains("unknown key 'value'"));
  CHECK_THAT(error_after([](json& d) { d["nodes"][0]["entry"][0].erase("hi"); }),
             Catch::Contains("/nodes/0/entry/0") && Catch::Contains("'hi'"));
  CHECK_THAT(error_after([](json& d) {
               d["nodes"][0]["entry"][1]["var"] = 1;
               d["nodes"][0]["entry"][1].erase("var_name");
             }),
             Catch::Contains("/nodes/0/entry/1") && Catch::Contains("a second entry reset"));
  // a bound is a number, not a condition
  CHECK_THAT(
      error_after([](json& d) { d["nodes"][0]["entry"][0]["hi"] = to_json(make_bool(true)); }),
      Catch::Contains("/nodes/0/entry/0/hi"));
}

TEST_CASE("malformed documents name the JSON pointer of the offending value", "[json]") {
  struct Case {
    const char* what;
    std::function<void(json&)> mutate;
    const char* expect;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<Case> cases = {
      {"missing key", [](json& d) { d["nodes"][0]["flows"][0].erase("rhs"); },
       "/nodes/0/flows/0: missing required key 'rhs'"},
      {"missing top key", [](json& d) { d.erase("variables"); },
       "missing required key 'variables'"},
      {"wrong type", [](json& d) { d["interface"]["channels"][1]["size"] = "3"; },
       "/interface/channels/1/size: expected an integer, found a string"},
      {"float for int", [](json& d) { d["nodes"][0]["transitions"][0]["target"] = 1.5; },
       "/nodes/0/transitions/0/target: expected an integer, found a floating-point number"},
      {"unknown op", [](json& d) { d["nodes"][0]["flows"][0]["rhs"]["args"][0]["op"] = "foo"; },
       "/nodes/0/flows/0/rhs/args/0/op: unknown operator 'foo'"},
      {"NaN", [nan](json& d) { d["nodes"][0]["flows"][1]["rhs"]["value"] = nan; },
       "/nodes/0/flows/1/rhs/value: non-finite number"},
      {"infinity", [](json& d) { d["variables"][0]["range"]["hi"] = INFINITY; },
       "/variables/0/range/hi: non-finite number"},
      {"unknown key", [](json& d) { d["nodes"][1]["events"][0]["gaurd"] = nullptr; },
       "/nodes/1/events/0/gaurd: unknown key 'gaurd'"},
      {"bad dim", [](json& d) { d["variables"][1]["dim"] = "furlong"; },
       "/variables/1/dim: invalid dimension 'furlong'"},
      {"bad kind", [](json& d) { d["types"][0]["params"][0]["kind"] = "string"; },
       "/types/0/params/0/kind: unknown parameter kind 'string'"},
      {"arity", [](json& d) { d["nodes"][0]["flows"][0]["rhs"]["args"].erase(1); },
       "/nodes/0/flows/0/rhs/args: operator '+' takes at least 2 arguments, found 1"},
      {"var index",
       [](json& d) { d["nodes"][0]["flows"][0]["rhs"]["args"][0]["args"][1]["index"] = 3; },
       "/nodes/0/flows/0/rhs/args/0/args/1/index: variable index 3 out of range (there are 3 "
       "variables)"},
      {"input outside node",
       [](json& d) {
         d["verify"]["safe"][1]["predicate"]["args"][1] = {{"op", "input"}, {"index", 0}};
       },
       "/verify/safe/1/predicate/args/1/op: an input cannot appear here"},
      {"name mismatch", [](json& d) { d["nodes"][0]["transitions"][0]["target_name"] = "Pull"; },
       "/nodes/0/transitions/0/target_name: name 'Pull' does not match the index, which refers to "
       "'Grasp'"},
      {"expr name mismatch",
       [](json& d) { d["nodes"][0]["flows"][0]["rhs"]["args"][1]["name"] = "v"; },
       "/nodes/0/flows/0/rhs/args/1/name: name 'v' does not match"},
      {"target index", [](json& d) { d["nodes"][1]["transitions"][0]["target"] = 2; },
       "/nodes/1/transitions/0/target: node index 2 out of range"},
      {"event index", [](json& d) { d["nodes"][1]["transitions"][0]["event"] = 1; },
       "/nodes/1/transitions/0/event: event index 1 out of range (there is 1 event)"},
      {"type index", [](json& d) { d["nodes"][1]["type_index"] = 0; },
       "/nodes/1/type: type 'Grasp_Object' does not match type_index 0"},
      {"file index", [](json& d) { d["nodes"][0]["loc"]["file"] = 2; },
       "/nodes/0/loc/file: file index 2 out of range"},
      {"loc field", [](json& d) { d["nodes"][0]["loc"].erase("end_column"); },
       "/nodes/0/loc: missing required key 'end_column'"},
      {"null expr", [](json& d) { d["nodes"][0]["entry"][1]["value"] = nullptr; },
       "/nodes/0/entry/1/value: expected an object, found null"},
      {"files entry", [](json& d) { d["files"][1] = 5; }, "/files/1: expected a string"},
      {"args on leaf", [](json& d) { d["nodes"][0]["flows"][1]["rhs"]["args"] = json::array({1}); },
       "/nodes/0/flows/1/rhs/args: operator 'const' takes 0 arguments, found 1"},
      {"const without value", [](json& d) { d["nodes"][0]["flows"][1]["rhs"].erase("value"); },
       "/nodes/0/flows/1/rhs: missing required key 'value'"},
      {"huge int", [](json& d) { d["initial_node"] = 1LL << 40; },
       "/initial_node: integer 1099511627776 out of range"},
      {"horizon type", [](json& d) { d["verify"]["horizon_s"] = "30 s"; },
       "/verify/horizon_s: expected a number, found a string"},
      {"sweep var name", [](json& d) { d["verify"]["sweeps"][0]["var_name"] = "ex"; },
       "/verify/sweeps/0/var_name: var_name given but var is -1"},
  };
  for (const auto& c : cases) {
    INFO(c.what);
    const std::string msg = error_after(c.mutate);
    CHECK_THAT(msg, Catch::Contains(c.expect));
  }
}

TEST_CASE("number edge cases in JSON text", "[json]") {
  json doc = to_json(full_program());
  std::string text = doc.dump();
  // 1e400 overflows a double: nlohmann's parser refuses it; read_ir_file reports it as a format
  // error (never as infinity)
  const std::string needle = "\"within_s\":12.5";
  REQUIRE(text.find(needle) != std::string::npos);
  text.replace(text.find(needle), needle.size(), "\"within_s\":1e400");
  const std::string path = std::string(MMCA_BINARY_DIR) + "/tests_ir_overflow.ir.json";
  { std::ofstream(path) << text; }
  try {
    (void)read_ir_file(path);
    FAIL("1e400 accepted");
  } catch (const IrFormatError& e) {
    CHECK_THAT(e.what(), Catch::Contains("tests_ir_overflow.ir.json") && Catch::Contains("1e400"));
  }
  std::filesystem::remove(path);

  // deep nesting is refused, not a stack overflow
  json deep = {{"op", "const"}, {"value", 1}};
  for (int i = 0; i < 5000; ++i) {
    json next = {{"op", "neg"}, {"args", json::array()}};
    next["args"].push_back(std::move(deep));
    deep = std::move(next);
  }
  try {
    (void)expr_from_json(deep, "/x");
    FAIL("deep expression accepted");
  } catch (const IrFormatError& e) {
    CHECK_THAT(e.what(), Catch::Contains("nested deeper than"));
  }
}

TEST_CASE("a default-constructed Program round-trips", "[json]") {
  const Program p;
  CHECK(program_from_json(json::parse(to_json(p).dump())) == p);
}

TEST_CASE("is_ir_path names compiled programs by their suffix only", "[ir][json]") {
  CHECK(mmca::ir::is_ir_path("door.ir.json"));
  CHECK(mmca::ir::is_ir_path("out/door.ir.json"));
  CHECK_FALSE(mmca::ir::is_ir_path(".ir.json"));  // a suffix with no name before it
  CHECK_FALSE(mmca::ir::is_ir_path("door.json"));
  CHECK_FALSE(mmca::ir::is_ir_path("door.ir.json.bak"));
  CHECK_FALSE(mmca::ir::is_ir_path("door.mmca"));
  CHECK_FALSE(mmca::ir::is_ir_path(""));
}
