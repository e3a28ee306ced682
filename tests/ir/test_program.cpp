// Program lookups and the names used for printing.
#include <catch2/catch.hpp>

#include <algorithm>
#include <span>
#include <stdexcept>
#include <string>

#include "mmca/ir/ir.hpp"
#include "mmca/ir/program_names.hpp"

using namespace mmca::ir;

namespace {
Program two_nodes() {
  Program p;
  p.interface.channels = {{"arm", 6, {}, 100.0, {}}, {"platform", 3, {}, 10.0, {}}};
  p.variables = {{"ex", Dim::length(), std::nullopt, {}}, {"g", Dim::none(), Range{0, 1}, {}}};
  Node a;
  a.name = "Servo";
  a.inputs = {{"w", Dim::length() / Dim::time(), Range{-1, 1}, {}}};
  Node b;
  b.name = "Grasp";
  p.nodes = {a, b};
  return p;
}
}  // namespace

TEST_CASE("Interface::max_rate_hz is the fastest channel", "[program]") {
  Program p = two_nodes();
  CHECK(p.interface.max_rate_hz() == 100.0);
  p.interface.channels.clear();
  CHECK(p.interface.max_rate_hz() == 0.0);
}

TEST_CASE("find_node, find_variable, node_name", "[program]") {
  const Program p = two_nodes();
  CHECK(p.find_node("Servo") == 0);
  CHECK(p.find_node("Grasp") == 1);
  CHECK(p.find_node("End") == kEndNode);
  CHECK_FALSE(p.find_node("Pull"));
  CHECK(p.find_variable("g") == 1);
  CHECK_FALSE(p.find_variable("x"));
  CHECK(p.node_name(1) == "Grasp");
  CHECK(p.node_name(kEndNode) == "End");
  CHECK_THROWS_AS(p.node_name(2), std::out_of_range);
  CHECK_THROWS_AS(p.node_name(-2), std::out_of_range);
}

TEST_CASE("names() gives printable names that stay valid", "[program]") {
  Program p = two_nodes();
  const ExprNames n0 = p.names(0);
  REQUIRE(n0.variables.size() == 2);
  CHECK(n0.variables[0] == "ex");
  CHECK(n0.nodes[1] == "Grasp");
  REQUIRE(n0.inputs.size() == 1);
  CHECK(n0.inputs[0] == "w");
  CHECK(p.names().inputs.empty());
  CHECK(p.names(1).inputs.empty());
  const Expr e = make_op(Op::Add, {make_var(0, Dim::length()), make_input(0, {})});
  CHECK(to_string(e, p.names(0)) == "ex + w");
  // earlier spans stay valid across calls, and see a renamed variable
  p.variables[0].name = "ey";
  (void)p.names(1);
  CHECK(n0.variables[0] == "ey");
  CHECK(to_string(e, n0) == "ey + w");
  CHECK_THROWS_AS(p.names(2), std::out_of_range);
  // the cache is not part of the value
  Program q = p;
  CHECK(q == p);
  CHECK(q.names(0).variables[0] == "ey");
}

namespace {
bool same(std::span<const std::string> a, std::span<const std::string> b) {
  return std::equal(a.begin(), a.end(), b.begin(), b.end());
}
}  // namespace

// The snapshot a pass takes once: the same names, node by node, as the program's own fields
// (and as Program::names, the other route to them); a rename after it is not seen.
TEST_CASE("ProgramNames: every node's names in one walk", "[program]") {
  Program p = two_nodes();
  Node c;
  c.name = "Pull";
  c.inputs = {{"f", Dim::none(), Range{-1, 1}, {}}, {"tau", Dim::none(), Range{0, 2}, {}}};
  p.nodes.push_back(c);
  const ProgramNames names(p);
  CHECK(names.all().inputs.empty());
  for (int n = 0; n < static_cast<int>(p.nodes.size()); ++n) {
    INFO("node " << n);
    const ExprNames got = names.of(n);
    REQUIRE(got.variables.size() == p.variables.size());
    for (std::size_t v = 0; v < p.variables.size(); ++v)
      CHECK(got.variables[v] == p.variables[v].name);
    REQUIRE(got.nodes.size() == p.nodes.size());
    for (std::size_t m = 0; m < p.nodes.size(); ++m) CHECK(got.nodes[m] == p.nodes[m].name);
    const auto& inputs = p.nodes[static_cast<std::size_t>(n)].inputs;
    REQUIRE(got.inputs.size() == inputs.size());
    for (std::size_t i = 0; i < inputs.size(); ++i) CHECK(got.inputs[i] == inputs[i].name);
    const ExprNames other = p.names(n);
    CHECK(same(got.variables, other.variables));
    CHECK(same(got.inputs, other.inputs));
    CHECK(same(got.nodes, other.nodes));
  }
  const Expr e = make_op(Op::Add, {make_var(0, Dim::length()), make_input(1, {})});
  CHECK(to_string(e, names.of(2)) == "ex + tau");
  CHECK_THROWS_AS(names.of(3), std::out_of_range);
  CHECK_THROWS_AS(names.of(-2), std::out_of_range);
  CHECK(names.of(-1).inputs.empty());  // no node, as Program::names(-1)
  CHECK(same(names.of(-1).nodes, names.all().nodes));
  // a snapshot: the rename is in the program's names, not in the one taken before it
  p.variables[0].name = "ey";
  CHECK(to_string(e, names.of(2)) == "ex + tau");
  CHECK(to_string(e, p.names(2)) == "ey + tau");
}
