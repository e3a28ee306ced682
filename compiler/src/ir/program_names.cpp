#include "mmca/ir/program_names.hpp"

#include <stdexcept>

namespace mmca::ir {

ProgramNames::ProgramNames(const Program& program) {
  variables_.reserve(program.variables.size());
  for (const Variable& v : program.variables) variables_.push_back(v.name);
  nodes_.reserve(program.nodes.size());
  inputs_.resize(program.nodes.size());
  for (std::size_t n = 0; n < program.nodes.size(); ++n) {
    const Node& node = program.nodes[n];
    nodes_.push_back(node.name);
    inputs_[n].reserve(node.inputs.size());
    for (const Input& in : node.inputs) inputs_[n].push_back(in.name);
  }
}

ExprNames ProgramNames::all() const& {
  ExprNames out;
  out.variables = variables_;
  out.nodes = nodes_;
  return out;
}

ExprNames ProgramNames::of(int node) const& {
  if (node == -1) return all();
  if (node < 0 || static_cast<std::size_t>(node) >= inputs_.size())
    throw std::out_of_range("ProgramNames::of: node index " + std::to_string(node) +
                            " out of range (program has " + std::to_string(inputs_.size()) +
                            " nodes)");
  ExprNames out = all();
  out.inputs = inputs_[static_cast<std::size_t>(node)];
  return out;
}

}  // namespace mmca::ir
