#include "mmca/simulation/setup.hpp"

#include "mmca/simulation/simulator.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "mmca/ir/bounds.hpp"
#include "mmca/ir/cycle.hpp"

namespace mmca::simulation {

double parse_number(const std::string& s, const std::string& what) {
  const auto v = ir::parse_finite(s);
  if (!v) throw std::invalid_argument(what + ": '" + s + "' is not a finite number");
  return *v;
}

double cycle_for_rate(const ir::Program& program, double rate_hz) {
  if (rate_hz < 0.0) return runtime_period_s(program);
  if (rate_hz == 0.0) return 0.0;
  if (!(rate_hz >= 1e-3 && rate_hz <= 1e5))
    throw std::invalid_argument("--rate " + std::to_string(rate_hz) +
                                " Hz is outside [0.001, 100000] (0: continuous time)");
  return ir::cycle_period_s(rate_hz);
}

namespace {

const ir::ParamDecl* find_decl(const ir::Program& p, const ir::Node& n, const std::string& name) {
  if (n.type_index < 0 || n.type_index >= static_cast<int>(p.types.size())) return nullptr;
  for (const auto& d : p.types[static_cast<std::size_t>(n.type_index)].params)
    if (d.name == name) return &d;
  return nullptr;
}
}  // namespace

std::pair<std::string, double> parse_assignment(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw std::invalid_argument("'" + text + "': expected NAME=VALUE");
  const std::string name = text.substr(0, eq);
  return {name, parse_number(text.substr(eq + 1), name)};
}

void apply_inits(const ir::Program& p, std::vector<double>& x,
                 const std::vector<std::pair<std::string, double>>& settings) {
  for (const auto& [name, value] : settings) {
    const auto v = p.find_variable(name);
    if (!v) {
      std::string known;
      for (const auto& var : p.variables) known += (known.empty() ? "" : ", ") + var.name;
      throw std::invalid_argument("no model variable '" + name + "' (the variables are: " +
                                  (known.empty() ? std::string("none") : known) + ")");
    }
    x[static_cast<std::size_t>(*v)] = value;
  }
}

compiler::ParamOverride check_param(const ir::Program& p, const std::string& node_param,
                                    double value) {
  const auto dot = node_param.find('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == node_param.size())
    throw std::invalid_argument("'" + node_param + "': expected Node.Param");
  const std::string node = node_param.substr(0, dot);
  const std::string param = node_param.substr(dot + 1);
  const auto n = p.find_node(node);
  if (!n || *n < 0) throw std::invalid_argument("no node '" + node + "'");
  const auto& nd = p.nodes[static_cast<std::size_t>(*n)];
  const ir::ParamDecl* d = find_decl(p, nd, param);
  if (d == nullptr)
    throw std::invalid_argument("node '" + node + "' (type " + nd.type + ") has no parameter '" +
                                param + "'");
  if (d->kind == ir::ParamKind::Symbol)
    throw std::invalid_argument(node_param + " is a SYMBOL parameter, not a number");
  if (d->kind == ir::ParamKind::Int && std::nearbyint(value) != value)
    throw std::invalid_argument(node_param + " is an INT parameter: " + std::to_string(value));
  if (d->kind == ir::ParamKind::Bool && value != 0.0 && value != 1.0)
    throw std::invalid_argument(node_param + " is a BOOL parameter: 0 or 1");
  if (d->range && (value < d->range->lo || value > d->range->hi))
    throw std::invalid_argument(node_param + " = " + std::to_string(value) +
                                " is outside its declared range [" + std::to_string(d->range->lo) +
                                ", " + std::to_string(d->range->hi) + "] (SI)");
  return {node, param, value};
}

double param_value(const ir::Program& p, const std::string& node, const std::string& param) {
  const auto n = p.find_node(node);
  if (!n || *n < 0) throw std::invalid_argument("no node '" + node + "'");
  for (const auto& v : p.nodes[static_cast<std::size_t>(*n)].params)
    if (v.name == param) return v.number;
  throw std::invalid_argument("node '" + node + "' has no parameter '" + param + "'");
}

}  // namespace mmca::simulation
