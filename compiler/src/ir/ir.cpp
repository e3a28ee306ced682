// Lookups on the IR program.
#include "mmca/ir/ir.hpp"

#include <algorithm>
#include <array>
#include <stdexcept>

namespace mmca::ir {

namespace {
struct ParamKindRow {
  ParamKind kind;
  const char* name;     // the IR's
  const char* keyword;  // the language's
};
constexpr std::array<ParamKindRow, 4> kParamKinds{{
    {ParamKind::Quantity, "quantity", "a quantity"},
    {ParamKind::Symbol, "symbol", "SYMBOL"},
    {ParamKind::Int, "int", "INT"},
    {ParamKind::Bool, "bool", "BOOL"},
}};
const ParamKindRow& param_kind_row(ParamKind kind) {
  return kParamKinds[static_cast<std::size_t>(kind)];
}
}  // namespace

const char* param_kind_name(ParamKind kind) {
  return param_kind_row(kind).name;
}
const char* param_kind_keyword(ParamKind kind) {
  return param_kind_row(kind).keyword;
}
std::optional<ParamKind> param_kind_from_name(std::string_view name) {
  for (const auto& row : kParamKinds)
    if (name == row.name) return row.kind;
  return std::nullopt;
}

bool PrimitiveType::is_fault_event(int e) const {
  if (e < 0 || static_cast<std::size_t>(e) >= events.size()) return false;
  const std::string& event = events[static_cast<std::size_t>(e)];
  return std::find(fault_events.begin(), fault_events.end(), event) != fault_events.end();
}

double Interface::max_rate_hz() const {
  double rate = 0.0;
  for (const auto& c : channels) rate = std::max(rate, c.rate_hz);
  return rate;
}

std::optional<int> Program::find_node(const std::string& name) const {
  if (name == "End") return kEndNode;
  for (std::size_t i = 0; i < nodes.size(); ++i)
    if (nodes[i].name == name) return static_cast<int>(i);
  return std::nullopt;
}

std::optional<int> Program::find_variable(const std::string& name) const {
  for (std::size_t i = 0; i < variables.size(); ++i)
    if (variables[i].name == name) return static_cast<int>(i);
  return std::nullopt;
}

const std::string& Program::node_name(int index) const {
  static const std::string kEnd = "End";
  if (index == kEndNode) return kEnd;
  if (index < 0 || static_cast<std::size_t>(index) >= nodes.size())
    throw std::out_of_range("Program::node_name: node index " + std::to_string(index) +
                            " out of range (program has " + std::to_string(nodes.size()) +
                            " nodes)");
  return nodes[static_cast<std::size_t>(index)].name;
}

namespace {
// Makes `cache` hold `want` element by element. Assigning in place keeps the vector's buffer, so
// spans handed out earlier stay valid unless the number of names changed.
template <class Range, class Get>
void sync(std::vector<std::string>& cache, const Range& items, Get get) {
  if (cache.size() != items.size()) cache.resize(items.size());
  for (std::size_t i = 0; i < items.size(); ++i) {
    const std::string& want = get(items[i]);
    if (cache[i] != want) cache[i] = want;
  }
}
}  // namespace

ExprNames Program::names(int node) const {
  if (node != -1 && (node < 0 || static_cast<std::size_t>(node) >= nodes.size()))
    throw std::out_of_range("Program::names: node index " + std::to_string(node) +
                            " out of range (program has " + std::to_string(nodes.size()) +
                            " nodes)");
  std::lock_guard lock(name_cache_.mutex);
  auto& c = name_cache_;
  sync(c.variables, variables, [](const Variable& v) -> const std::string& { return v.name; });
  sync(c.nodes, nodes, [](const Node& n) -> const std::string& { return n.name; });
  if (c.inputs.size() < nodes.size()) c.inputs.resize(nodes.size());
  ExprNames out;
  out.variables = c.variables;
  out.nodes = c.nodes;
  if (node >= 0) {
    auto& in = c.inputs[static_cast<std::size_t>(node)];
    sync(in, nodes[static_cast<std::size_t>(node)].inputs,
         [](const Input& i) -> const std::string& { return i.name; });
    out.inputs = in;
  }
  return out;
}

}  // namespace mmca::ir
