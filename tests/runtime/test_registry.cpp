// Binding: the registry checks a C++ primitive against its declared contract, and the engine
// checks the spec's interface against the interface it runs.
#include <catch2/catch.hpp>

#include "mmca/runtime/engine.hpp"
#include "primitives.hpp"
#include "programs.hpp"

using namespace mmca;
using namespace mmca::runtime;
using namespace mmca::runtime::test;

namespace {
std::string bind_error(const std::shared_ptr<ir::Program>& p, const PrimitiveRegistry& reg) {
  FakeInterface iface;
  Engine e(iface);
  try {
    e.add(p, {}, reg);
  } catch (const BindError& err) {
    return err.what();
  }
  return "";
}
}  // namespace

TEST_CASE("registry: events must match the declaration in order", "[registry]") {
  PrimitiveRegistry reg;
  reg.add(simple_spec<Pinger>("Pinger", {"Quit", "Ping"}, 0, 0.0));
  auto p = single_node_program("Pinger", {"Ping", "Quit"});
  p->types[0].loc = {0, 7, 3, 7, 20};
  const std::string msg = bind_error(p, reg);
  CHECK_THAT(msg, Catch::StartsWith("test.mmca:7:3: "));
  CHECK_THAT(msg, Catch::Contains("events differ: C++ implementation has (Quit, Ping), the "
                                  "declaration (Ping, Quit)"));
}

TEST_CASE("registry: parameters must match by name, kind and unit", "[registry]") {
  PrimitiveRegistry reg;
  reg.add(hold_spec());  // Value : rad
  SECTION("wrong unit") {
    auto p = single_node_program("Hold", {"Stop"}, {quantity_decl("Value", ir::Dim::length())},
                                 {quantity_value("Value", 1.0, ir::Dim::length())});
    CHECK_THAT(bind_error(p, reg),
               Catch::Contains("parameter 'Value' has unit m in the declaration but rad in C++"));
  }
  SECTION("not declared") {
    auto p = single_node_program("Hold", {"Stop"});
    CHECK_THAT(bind_error(p, reg), Catch::Contains("C++ parameter 'Value' is not declared"));
  }
  SECTION("declared but not read, wrong kind") {
    ir::ParamDecl sym;
    sym.name = "Object";
    sym.kind = ir::ParamKind::Symbol;
    ir::ParamDecl v = quantity_decl("Value", ir::Dim::angle());
    v.kind = ir::ParamKind::Int;
    auto p = single_node_program("Hold", {"Stop"}, {v, sym});
    const std::string msg = bind_error(p, reg);
    CHECK_THAT(msg, Catch::Contains("declared parameter 'Object' is not read"));
    CHECK_THAT(msg, Catch::Contains("parameter 'Value' is INT in the declaration but a quantity"));
  }
  SECTION("matching") {
    auto p = single_node_program("Hold", {"Stop"}, {quantity_decl("Value", ir::Dim::angle())},
                                 {quantity_value("Value", 1.0, ir::Dim::angle())});
    CHECK(bind_error(p, reg).empty());
  }
}

TEST_CASE("registry: duplicate and incomplete registrations are refused", "[registry]") {
  PrimitiveRegistry reg;
  reg.add(hold_spec());
  CHECK_THROWS_AS(reg.add(hold_spec()), std::invalid_argument);
  PrimitiveSpec nofactory{"X", {}, {}, nullptr};
  CHECK_THROWS_AS(reg.add(nofactory), std::invalid_argument);
  CHECK(reg.types() == std::vector<std::string>{"Hold"});
  CHECK(reg.find("Hold") != nullptr);
  CHECK(reg.find("Nope") == nullptr);
}

TEST_CASE("registry: interfaces by name and backend", "[registry]") {
  InterfaceRegistry reg;
  reg.add("Puma560_XR4000", "fake",
          [](const InterfaceOptions&) { return std::make_unique<FakeInterface>(); });
  CHECK(reg.has("Puma560_XR4000", "fake"));
  CHECK(reg.create("Puma560_XR4000", "fake")->info().backend == "fake");
  try {
    reg.create("Puma560_XR4000", "net");
    FAIL("expected BindError");
  } catch (const BindError& e) {
    CHECK_THAT(e.what(), Catch::Contains("registered: Puma560_XR4000/fake"));
  }
  CHECK_THROWS_AS(
      reg.add("Puma560_XR4000", "fake",
              [](const InterfaceOptions&) { return std::make_unique<FakeInterface>(); }),
      std::invalid_argument);
}

TEST_CASE("binding: the spec's interface must be the engine's", "[registry]") {
  PrimitiveRegistry none;
  SECTION("other name") {
    auto p = decay_program(1.0, 1.0, 0.1);
    p->interface.name = "Kuka_KMR";
    CHECK_THAT(bind_error(p, none), Catch::Contains("uses interface 'Kuka_KMR'"));
  }
  SECTION("channel size") {
    auto p = decay_program(1.0, 1.0, 0.1);
    p->interface.channels[0].size = 7;
    CHECK_THAT(bind_error(p, none),
               Catch::Contains("channel 'arm' has 7 elements in the spec but 6"));
  }
  SECTION("unknown channel") {
    auto p = decay_program(1.0, 1.0, 0.1);
    p->interface.channels[1].name = "gripper";
    CHECK_THAT(bind_error(p, none), Catch::Contains("channel 'gripper' is not a command channel"));
  }
  SECTION("unknown initial value") {
    auto p = decay_program(1.0, 1.0, 0.1);
    FakeInterface iface;
    Engine e(iface);
    AutomatonOptions o;
    o.initial_values["ez"] = 1.0;
    CHECK_THROWS_WITH(e.add(p, o, none), Catch::Contains("no model variable 'ez'"));
  }
}
