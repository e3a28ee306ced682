// Phase 1 of the checker: what the libraries may hold, the tables of declared interfaces and
// primitives, one unit per variable name, and the interface's channels.
#include <cmath>
#include <cstdint>

#include "mmca/ir/limits.hpp"
#include "sema.hpp"

namespace mmca::compiler::detail {

void Sema::check_library_items() {
  for (std::size_t i = 1; i < loaded_.files.size(); ++i) {
    const auto& f = loaded_.files[i].ast;
    const std::string name = sources_.name(f.file);
    auto bad = [&](SourceRange r, const char* what) {
      report(DiagKind::AutomatonInLibrary, r,
             std::string(what) + " in '" + name +
                 "', which is loaded as a library (only the spec may hold the automaton)");
    };
    for (const auto& h : f.interface_headers) bad(h.range, "an 'INTERFACE = ' header");
    for (const auto& h : f.initnode_headers) bad(h.range, "an 'INITNODE' header");
    for (const auto& n : f.nodes) bad(n.begin_range, "a node");
    for (const auto& v : f.verifies) bad(v.range, "a VERIFY block");
  }
}

void Sema::collect_declarations() {
  for (const auto& lf : loaded_.files) {
    for (const auto& d : lf.ast.interfaces) {
      auto [it, inserted] = interfaces_.emplace(d.name.text, &d);
      if (!inserted && !d.name.text.empty())
        report(DiagKind::DuplicateDeclaration, d.name.range,
               "interface '" + str(d.name.text) + "' is declared twice")
            .note("first declared here", it->second->name.range);
    }
    for (const auto& p : lf.ast.primitives) {
      if (p.name.text.empty()) continue;
      auto [it, inserted] = type_index_.emplace(p.name.text, static_cast<int>(types_.size()));
      if (!inserted) {
        report(DiagKind::DuplicateDeclaration, p.name.range,
               "primitive '" + str(p.name.text) + "' is declared twice")
            .note("first declared here",
                  types_[static_cast<std::size_t>(it->second)].decl->name.range);
        continue;
      }
      TypeInfo t;
      t.decl = &p;
      t.index = static_cast<int>(types_.size());
      t.checkable = !p.syntax_error;
      types_.push_back(std::move(t));
      type_names_.emplace_back(p.name.text);
    }
  }
}

// One variable per name across all types: every declaration must agree on the unit.
void Sema::check_var_units() {
  std::unordered_map<std::string_view, const VarInfo*> first;
  for (const auto& t : types_) {
    for (const auto& v : t.vars) {
      auto [it, inserted] = first.emplace(v.name, &v);
      if (inserted) continue;
      const VarInfo& f = *it->second;
      if (f.unit.dim != v.unit.dim || std::abs(f.unit.to_si - v.unit.to_si) > 1e-12 * f.unit.to_si)
        report(DiagKind::ConflictingVarUnits, v.declared,
               "variable '" + str(v.name) + "' is declared with unit " + dim_text(v.unit.dim) +
                   (f.unit.dim == v.unit.dim ? " (another scale)" : "") + " here and " +
                   dim_text(f.unit.dim) + " before (one variable, one unit)")
            .note("first declared here", f.declared);
    }
  }
}

void Sema::check_interface() {
  if (!loaded_.interface_header) return;
  auto it = interfaces_.find(loaded_.interface_header->name.text);
  if (it == interfaces_.end()) return;  // not found: reported by the loader
  const ast::InterfaceDecl& d = *it->second;
  program_.interface.name = str(d.name.text);
  program_.interface.loc = loc_(d.range);
  std::unordered_map<std::string_view, SourceRange> seen;
  for (const auto& c : d.channels) {
    auto [sit, inserted] = seen.emplace(c.name.text, c.name.range);
    if (!inserted) {
      report(DiagKind::DuplicateDeclaration, c.name.range,
             "channel '" + str(c.name.text) + "' is declared twice")
          .note("first declared here", sit->second);
      continue;
    }
    if (auto ch = check_channel(c)) program_.interface.channels.push_back(std::move(*ch));
  }
}

std::optional<ir::Channel> Sema::check_channel(const ast::Channel& c) {
  ir::Channel ch;
  ch.name = str(c.name.text);
  ch.loc = loc_(c.range);
  if (c.size < 1 || c.size > 1024) {
    report(DiagKind::ValueOutOfRange, c.size_range,
           "channel '" + ch.name + "' has " + std::to_string(c.size) +
               " elements; a channel has 1 to 1024");
    return std::nullopt;
  }
  ch.size = static_cast<int>(c.size);
  if (c.unit_list && static_cast<std::int64_t>(c.units.size()) != c.size) {
    report(DiagKind::UnitMismatch, c.range,
           "channel '" + ch.name + "' has " + std::to_string(c.size) + " elements but " +
               std::to_string(c.units.size()) + " units");
    return std::nullopt;
  }
  for (int i = 0; i < ch.size; ++i) {
    auto u = resolve_unit(c.units[c.unit_list ? static_cast<std::size_t>(i) : 0], diag_);
    if (!u) return std::nullopt;
    ch.units.push_back(u->dim);
  }
  auto rate = quantity_si(c.rate, ir::Unit{ir::Dim::none() / ir::Dim::time(), 1.0}, "Hz",
                          "rate of channel '" + ch.name + "'");
  if (!rate) return std::nullopt;
  if (!(*rate >= ir::kMinRateHz && *rate <= ir::kMaxRateHz)) {
    report(DiagKind::ValueOutOfRange, c.rate.range,
           "the rate of channel '" + ch.name + "' is " + format_number(*rate) +
               " Hz; the runtime runs rates from " + format_number(ir::kMinRateHz) + " to " +
               format_number(ir::kMaxRateHz) + " Hz");
    return std::nullopt;
  }
  ch.rate_hz = *rate;
  return ch;
}

}  // namespace mmca::compiler::detail
