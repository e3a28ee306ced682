#include "mmca/runtime/registry.hpp"

#include <sstream>

namespace mmca::runtime {

std::string location_prefix(const ir::Program& program, const ir::SourceLoc& loc) {
  if (!loc.valid()) return "";
  std::string file = loc.file < static_cast<int>(program.files.size())
                         ? program.files[static_cast<std::size_t>(loc.file)]
                         : "<unknown>";
  return file + ":" + std::to_string(loc.line) + ":" + std::to_string(loc.column) + ": ";
}

const ir::ParamValue& BindContext::param(std::string_view name) const {
  const ir::Node& n = ir_node();
  for (const auto& p : n.params) {
    if (p.name == name) return p;
  }
  throw BindError(location_prefix(program, n.loc) + "node '" + n.name + "' has no parameter '" +
                  std::string(name) + "'");
}

std::string BindContext::option(const std::string& key, const std::string& fallback) const {
  if (options == nullptr) return fallback;
  auto it = options->find(key);
  return it == options->end() ? fallback : it->second;
}

void PrimitiveRegistry::add(PrimitiveSpec spec) {
  if (spec.type.empty()) throw std::invalid_argument("PrimitiveRegistry: empty type name");
  if (!spec.make)
    throw std::invalid_argument("PrimitiveRegistry: type '" + spec.type + "' has no factory");
  if (specs_.count(spec.type) != 0) {
    throw std::invalid_argument("PrimitiveRegistry: type '" + spec.type + "' registered twice");
  }
  std::string key = spec.type;
  specs_.emplace(std::move(key), std::move(spec));
}

const PrimitiveSpec* PrimitiveRegistry::find(const std::string& type) const {
  auto it = specs_.find(type);
  return it == specs_.end() ? nullptr : &it->second;
}

std::vector<std::string> PrimitiveRegistry::types() const {
  std::vector<std::string> out;
  for (const auto& [name, spec] : specs_) out.push_back(name);
  return out;
}

namespace {

std::string join(const std::vector<std::string>& v) {
  std::string s = "(";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
  return s + ")";
}
}  // namespace

std::vector<std::string> check_contract(const PrimitiveSpec& spec, const ir::PrimitiveType& type) {
  std::vector<std::string> problems;
  if (spec.events != type.events) {
    problems.push_back("events differ: C++ implementation has " + join(spec.events) +
                       ", the declaration " + join(type.events) +
                       " (order matters: it is the integer jump() returns)");
  }
  for (const auto& decl : type.params) {
    const ParamSpec* impl = nullptr;
    for (const auto& p : spec.params) {
      if (p.name == decl.name) impl = &p;
    }
    if (impl == nullptr) {
      problems.push_back("declared parameter '" + decl.name +
                         "' is not read by the C++ implementation");
      continue;
    }
    if (impl->kind != decl.kind) {
      problems.push_back("parameter '" + decl.name + "' is " + ir::param_kind_keyword(decl.kind) +
                         " in the declaration but " + ir::param_kind_keyword(impl->kind) +
                         " in C++");
    } else if (decl.kind == ir::ParamKind::Quantity && impl->dim != decl.dim) {
      problems.push_back("parameter '" + decl.name + "' has unit " + ir::to_string(decl.dim) +
                         " in the declaration but " + ir::to_string(impl->dim) + " in C++");
    }
  }
  for (const auto& p : spec.params) {
    bool declared = false;
    for (const auto& decl : type.params) declared = declared || decl.name == p.name;
    if (!declared) problems.push_back("C++ parameter '" + p.name + "' is not declared");
  }
  return problems;
}

void InterfaceRegistry::add(const std::string& name, const std::string& backend, Factory factory) {
  if (name.empty() || backend.empty() || !factory) {
    throw std::invalid_argument("InterfaceRegistry: name, backend and factory are required");
  }
  if (!factories_.emplace(std::make_pair(name, backend), std::move(factory)).second) {
    throw std::invalid_argument("InterfaceRegistry: interface '" + name + "' backend '" + backend +
                                "' registered twice");
  }
}

bool InterfaceRegistry::has(const std::string& name, const std::string& backend) const {
  return factories_.count({name, backend}) != 0;
}

std::unique_ptr<Interface> InterfaceRegistry::create(const std::string& name,
                                                     const std::string& backend,
                                                     const InterfaceOptions& options) const {
  auto it = factories_.find({name, backend});
  if (it == factories_.end()) {
    std::ostringstream msg;
    msg << "no interface '" << name << "' with backend '" << backend << "'; registered:";
    if (factories_.empty()) msg << " none";
    for (const auto& [key, f] : factories_) msg << " " << key.first << "/" << key.second;
    throw BindError(msg.str());
  }
  return it->second(options);
}

std::vector<std::pair<std::string, std::string>> InterfaceRegistry::entries() const {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& [key, f] : factories_) out.push_back(key);
  return out;
}

PrimitiveRegistry& global_primitives() {
  static PrimitiveRegistry registry;
  return registry;
}

InterfaceRegistry& global_interfaces() {
  static InterfaceRegistry registry;
  return registry;
}

}  // namespace mmca::runtime
