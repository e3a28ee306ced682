#include "mmca/runtime/monitor.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "mmca/ir/program_names.hpp"

namespace mmca::runtime {
namespace {

void flatten_and(const ir::Expr& e, std::vector<const ir::Expr*>& out) {
  if (e.op == ir::Op::And) {
    for (const auto& a : e.args) flatten_and(a, out);
  } else {
    out.push_back(&e);
  }
}

bool is_comparison(ir::Op op) {
  return op == ir::Op::Lt || op == ir::Op::Le || op == ir::Op::Gt || op == ir::Op::Ge ||
         op == ir::Op::Eq || op == ir::Op::Ne;
}

bool uses_input(const ir::Expr& e) {
  if (e.op == ir::Op::Input || e.op == ir::Op::InNode) return true;
  for (const auto& a : e.args)
    if (uses_input(a)) return true;
  return false;
}

}  // namespace

Monitor::Monitor(const ir::Program& program, std::span<const ChannelSpec> sensors,
                 const VerifiedBounds* bounds) {
  x_.assign(program.variables.size(), 0.0);
  for (const auto& v : program.variables) var_names_.push_back(v.name);
  if (bounds != nullptr) {
    if (bounds->nodes.size() != program.nodes.size())
      throw std::invalid_argument("verified bounds: " + std::to_string(bounds->nodes.size()) +
                                  " nodes, the program has " +
                                  std::to_string(program.nodes.size()));
    if (!(bounds->horizon_s >= 0.0) || !std::isfinite(bounds->horizon_s))
      throw std::invalid_argument("verified bounds: the horizon is not a finite time >= 0");
    for (const auto& n : bounds->nodes) {
      for (const auto& b : n.bounds) {
        if (b.var < 0 || b.var >= static_cast<int>(program.variables.size()))
          throw std::invalid_argument("verified bounds: variable index out of range");
        if (!(b.lo <= b.hi) || !std::isfinite(b.lo) || !std::isfinite(b.hi))
          throw std::invalid_argument("verified bounds of " + var_names_[b.var] +
                                      ": not a finite interval lo <= hi");
        ++bounded_;
      }
    }
    bounds_ = *bounds;
    has_bounds_ = true;
  }
  // `<channel>_<i>` binds a VAR to a measured element.
  for (std::size_t v = 0; v < program.variables.size(); ++v) {
    const std::string& name = program.variables[v].name;
    for (std::size_t c = 0; c < sensors.size(); ++c) {
      const std::string prefix = sensors[c].name + "_";
      if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
      const std::string idx = name.substr(prefix.size());
      if (idx.find_first_not_of("0123456789") != std::string::npos || idx.size() > 2) continue;
      const int i = std::stoi(idx);
      if (i >= sensors[c].size) continue;
      bindings_.push_back({static_cast<int>(v), static_cast<int>(c), i});
      std::string label = name + " <- ";
      label.append(sensors[c].name).append("[").append(idx).append("]");
      binding_names_.push_back(std::move(label));
    }
  }
  nodes_.resize(program.nodes.size());
  const ir::ProgramNames all_names(program);
  for (std::size_t n = 0; n < program.nodes.size(); ++n) {
    const ir::Node& node = program.nodes[n];
    node_names_.push_back(node.name);
    if (!node.invariant) continue;
    const ir::ExprNames names = all_names.of(static_cast<int>(n));
    std::vector<const ir::Expr*> atoms;
    flatten_and(*node.invariant, atoms);
    for (const ir::Expr* a : atoms) {
      if (uses_input(*a)) {
        ++skipped_;
        continue;
      }
      Atom atom;
      atom.holds = ir::CompiledExpr(*a);
      atom.text = ir::to_string(*a, names);
      if (is_comparison(a->op) && a->args.size() == 2) {
        atom.comparison = true;
        atom.lhs = ir::CompiledExpr(a->args[0]);
        atom.rhs = ir::CompiledExpr(a->args[1]);
        atom.lhs_text = ir::to_string(a->args[0], names);
      }
      nodes_[n].push_back(std::move(atom));
      ++monitored_;
    }
  }
}

bool Monitor::check(int node, std::span<const double> model_state, const State& measured,
                    std::span<char> message, double elapsed_s) const {
  if (node < 0 || static_cast<std::size_t>(node) >= nodes_.size()) return true;
  const auto& atoms = nodes_[static_cast<std::size_t>(node)];
  const bool bounds_apply = has_bounds_ && elapsed_s <= bounds_.horizon_s;
  if (atoms.empty() && !bounds_apply) return true;
  for (std::size_t v = 0; v < x_.size() && v < model_state.size(); ++v) x_[v] = model_state[v];
  for (const Binding& b : bindings_) x_[b.var] = measured.at(b.channel, b.element);
  const ir::EvalPoint at{x_, {}, node};
  for (const Atom& a : atoms) {
    if (a.holds.holds(at)) continue;
    if (!message.empty()) {
      if (a.comparison) {
        std::snprintf(message.data(), message.size(),
                      "monitor: node %s left its invariant `%s`: %s = %.9g, bound %.9g",
                      node_names_[static_cast<std::size_t>(node)].c_str(), a.text.c_str(),
                      a.lhs_text.c_str(), a.lhs.eval(at), a.rhs.eval(at));
      } else {
        std::snprintf(message.data(), message.size(), "monitor: node %s left its invariant `%s`",
                      node_names_[static_cast<std::size_t>(node)].c_str(), a.text.c_str());
      }
    }
    return false;
  }
  return !bounds_apply || check_bounds(node, elapsed_s, message);
}

bool Monitor::check_bounds(int node, double elapsed_s, std::span<char> message) const {
  const VerifiedBounds::NodeBounds& nb = bounds_.nodes[static_cast<std::size_t>(node)];
  const char* name = node_names_[static_cast<std::size_t>(node)].c_str();
  if (!nb.reached) {
    if (!message.empty())
      std::snprintf(message.data(), message.size(),
                    "monitor: node %s at t = %.9g s, which reachability proved unreachable "
                    "before %.9g s",
                    name, elapsed_s, bounds_.horizon_s);
    return false;
  }
  for (const VerifiedBounds::Bound& b : nb.bounds) {
    const double x = x_[static_cast<std::size_t>(b.var)];
    const double lo = b.lo - kBoundSlack * (1.0 + std::fabs(b.lo));
    const double hi = b.hi + kBoundSlack * (1.0 + std::fabs(b.hi));
    if (x >= lo && x <= hi) continue;  // NaN fails both
    if (!message.empty())
      std::snprintf(message.data(), message.size(),
                    "monitor: node %s left its verified bounds at t = %.9g s: %s = %.9g, "
                    "bound [%.9g, %.9g]",
                    name, elapsed_s, var_names_[static_cast<std::size_t>(b.var)].c_str(), x, b.lo,
                    b.hi);
    return false;
  }
  return true;
}

}  // namespace mmca::runtime
