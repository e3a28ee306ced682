// Phase 5 of the checker: the VERIFY block. INIT ranges and the HORIZON in the variables'
// SI units, SAFE predicates over model variables and node names, REACH targets and bounds,
// SWEEP axes over an initial value or a node's numeric parameter (inside its declared range).
#include "mmca/ir/limits.hpp"
#include "sema.hpp"

namespace mmca::compiler::detail {

namespace {

const ir::Unit kSeconds{ir::Dim::time(), 1.0};

}  // namespace

void Sema::check_verify(const ast::File& spec) {
  if (spec.verifies.empty()) return;
  for (std::size_t i = 1; i < spec.verifies.size(); ++i)
    report(DiagKind::DuplicateVerifyItem, spec.verifies[i].range, "a second VERIFY block")
        .note("the first is here", spec.verifies[0].range);
  const ast::Verify& v = spec.verifies[0];
  ir::Verify out;
  out.loc = loc_(v.range);
  const MapScope scope = verify_scope();
  var_names_.clear();
  for (const auto& var : program_.variables) var_names_.push_back(var.name);
  verify_inits(v, out);
  verify_horizon(v, out);
  verify_safes(v, scope, out);
  verify_reaches(v, out);
  verify_sweeps(v, out);
  program_.verify = std::move(out);
}

// The names a VERIFY expression may use: nodes, End, pi, and the model variables (which shadow).
MapScope Sema::verify_scope() const {
  MapScope scope;
  scope.description = "the VERIFY block (model variables, node names, End, pi)";
  for (std::size_t i = 0; i < program_.nodes.size(); ++i) {
    Symbol s;
    s.kind = Symbol::Kind::Node;
    s.index = static_cast<int>(i);
    scope.symbols.emplace(node_names_[i], s);
  }
  Symbol end;
  end.kind = Symbol::Kind::Node;
  end.index = ir::kEndNode;
  scope.symbols.emplace("End", end);
  scope.symbols.emplace("pi", pi_symbol());
  for (std::size_t i = 0; i < program_.variables.size(); ++i) {
    Symbol s;
    s.kind = Symbol::Kind::Var;
    s.index = static_cast<int>(i);
    s.dim = program_.variables[i].dim;
    scope.symbols.insert_or_assign(std::string_view(program_.variables[i].name), s);
  }
  return scope;
}

int Sema::verify_var(const ast::Ident& id) {
  auto it = var_index_.find(id.text);
  if (it != var_index_.end()) return it->second;
  report(DiagKind::UnknownVariable, id.range,
         "'" + str(id.text) + "' is no model variable of the automaton's nodes" +
             dsl::did_you_mean(id.text, var_names_));
  return -1;
}

void Sema::verify_inits(const ast::Verify& v, ir::Verify& out) {
  std::unordered_map<int, SourceRange> init_seen;
  for (const auto& it : v.inits) {
    const int var = verify_var(it.var);
    if (var < 0) continue;
    auto [sit, inserted] = init_seen.emplace(var, it.item_range);
    if (!inserted) {
      report(DiagKind::DuplicateVerifyItem, it.item_range,
             "a second INIT for '" + str(it.var.text) + "'")
          .note("the first is here", sit->second);
      continue;
    }
    const ir::Dim d = program_.variables[static_cast<std::size_t>(var)].dim;
    const ir::Unit unit{d, 1.0};
    const std::string name = dim_text(d);
    const std::string what = "INIT of '" + str(it.var.text) + "'";
    ir::InitRange ini;
    ini.var = var;
    ini.loc = loc_(it.item_range);
    if (it.value) {
      auto x = quantity_si(*it.value, unit, name, what);
      if (!x) continue;
      ini.range = {*x, *x};
    } else {
      auto r = range_si(*it.range, unit, name, what);
      if (!r) continue;
      ini.range = *r;
    }
    out.init.push_back(ini);
  }
}

void Sema::verify_horizon(const ast::Verify& v, ir::Verify& out) {
  for (std::size_t i = 0; i < v.horizons.size(); ++i) {
    if (i > 0) {
      report(DiagKind::DuplicateVerifyItem, v.horizons[i].range, "a second HORIZON")
          .note("the first is here", v.horizons[0].range);
      continue;
    }
    auto h = quantity_si(v.horizons[i].value, kSeconds, "s", "HORIZON");
    if (!h) continue;
    if (!(*h > 0.0)) {
      report(DiagKind::ValueOutOfRange, v.horizons[i].value.range, "the HORIZON must be positive");
      continue;
    }
    out.horizon_s = *h;
  }
}

void Sema::verify_safes(const ast::Verify& v, const MapScope& scope, ir::Verify& out) {
  for (const auto& s : v.safes) {
    Typed p = lower_expr(s.predicate, scope, ctx_);
    if (!require_predicate(p, s.predicate, "a SAFE property", ctx_)) continue;
    ir::SafeProperty sp;
    sp.label = dsl::valid_utf8(s.label.value_or(""));
    sp.predicate = std::move(p.e);
    sp.loc = loc_(s.range);
    out.safe.push_back(std::move(sp));
  }
}

void Sema::verify_reaches(const ast::Verify& v, ir::Verify& out) {
  for (const auto& r : v.reaches) {
    int node = ir::kEndNode;
    if (r.node.text != "End") {
      auto it = node_index_.find(r.node.text);
      if (it == node_index_.end()) {
        node_names_.emplace_back("End");
        report(DiagKind::UnknownTarget, r.node.range,
               "REACH names no node: '" + str(r.node.text) + "'" +
                   dsl::did_you_mean(r.node.text, node_names_));
        node_names_.pop_back();
        continue;
      }
      node = it->second;
    }
    auto w = quantity_si(r.within, kSeconds, "s", "REACH ... WITHIN");
    if (!w) continue;
    if (!(*w > 0.0)) {
      report(DiagKind::ValueOutOfRange, r.within.range, "the time bound must be positive");
      continue;
    }
    out.reach.push_back({node, *w, loc_(r.range)});
  }
}

void Sema::verify_sweeps(const ast::Verify& v, ir::Verify& out) {
  for (const auto& s : v.sweeps) {
    ir::SweepAxis ax;
    ax.loc = loc_(s.item_range);
    if (s.steps < 2 || s.steps > ir::kMaxSweepSteps) {
      report(DiagKind::InvalidSweep, s.steps_range,
             "a sweep axis takes 2 to " + std::to_string(ir::kMaxSweepSteps) + " STEPS, found " +
                 std::to_string(s.steps));
      continue;
    }
    ax.steps = static_cast<int>(s.steps);
    if (!s.second) {
      const int var = verify_var(s.first);
      if (var < 0) continue;
      const ir::Dim d = program_.variables[static_cast<std::size_t>(var)].dim;
      auto r =
          range_si(s.range, ir::Unit{d, 1.0}, dim_text(d), "SWEEP of '" + str(s.first.text) + "'");
      if (!r) continue;
      ax.var = var;
      ax.range = *r;
    } else if (!sweep_param_axis(s, ax)) {
      continue;
    }
    out.sweeps.push_back(std::move(ax));
  }
}

// SWEEP node.param IN range: a numeric parameter of the node, swept inside its declared range.
bool Sema::sweep_param_axis(const ast::SweepItem& s, ir::SweepAxis& ax) {
  auto it = node_index_.find(s.first.text);
  if (it == node_index_.end()) {
    report(DiagKind::UnknownTarget, s.first.range,
           "SWEEP names no node: '" + str(s.first.text) + "'" +
               dsl::did_you_mean(s.first.text, node_names_));
    return false;
  }
  const ir::Node& node = program_.nodes[static_cast<std::size_t>(it->second)];
  if (node.type_index < 0) return false;  // unknown type: reported
  const TypeInfo& t = types_[static_cast<std::size_t>(node.type_index)];
  auto pit = t.param_index.find(s.second->text);
  if (pit == t.param_index.end()) {
    report(DiagKind::InvalidSweep, s.second->range,
           "node '" + node.name + "' (a " + t.ir.name + ") has no parameter '" +
               str(s.second->text) + "'" + dsl::did_you_mean(s.second->text, t.param_names));
    return false;
  }
  const ParamInfo& p = t.params[static_cast<std::size_t>(pit->second)];
  if (p.ir.kind != ir::ParamKind::Quantity && p.ir.kind != ir::ParamKind::Int) {
    report(DiagKind::InvalidSweep, s.second->range,
           "parameter '" + p.ir.name + "' is not a number: it cannot be swept");
    return false;
  }
  if (!p.ok) return false;
  const ir::Unit unit = p.ir.kind == ir::ParamKind::Int ? ir::Unit{} : p.unit;
  auto r = range_si(s.range, unit, p.ir.kind == ir::ParamKind::Int ? "1" : p.unit_name,
                    "SWEEP of '" + node.name + "." + p.ir.name + "'");
  if (!r) return false;
  if (p.ir.range && (!in_range(r->lo, *p.ir.range) || !in_range(r->hi, *p.ir.range))) {
    report(DiagKind::ValueOutOfRange, s.range.range,
           "the sweep of '" + node.name + "." + p.ir.name + "' leaves its range " +
               shown_range(*p.ir.range, p))
        .note("the range is declared here", p.decl->range_of_decl);
    return false;
  }
  ax.node = it->second;
  ax.param = p.ir.name;
  ax.range = *r;
  return true;
}

}  // namespace mmca::compiler::detail
