// Registries of primitive types and interfaces, looked up by name when a program is bound.
//
// PrimitiveRegistry holds C++ primitive types (PrimitiveSpec); check_contract() compares one
// with the type's declaration in the IR: the same events in the same order (the integer jump()
// returns), and the same parameters with the same kinds and dimensions. InterfaceRegistry holds
// interface factories by (name, backend). Both are plain objects; global_primitives() and
// global_interfaces() are the process-wide instances the `mmca` driver fills.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "mmca/ir/ir.hpp"
#include "mmca/runtime/interface.hpp"
#include "mmca/runtime/primitive.hpp"

namespace mmca::runtime {

/// A program cannot be bound: unknown type, contract mismatch, interface mismatch, bad
/// parameter. The message starts with the source location when one is known
/// ("door.mmca:12:3: ...").
class BindError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// "file:line:col: " for a valid location of `program`, else "".
std::string location_prefix(const ir::Program& program, const ir::SourceLoc& loc);

class PrimitiveRegistry {
 public:
  /// Throws std::invalid_argument for an empty name, a missing factory or a duplicate type.
  void add(PrimitiveSpec spec);
  const PrimitiveSpec* find(const std::string& type) const;
  std::vector<std::string> types() const;

 private:
  std::map<std::string, PrimitiveSpec> specs_;
};

/// Differences between a C++ spec and the declared contract, one sentence each; empty if they
/// agree.
std::vector<std::string> check_contract(const PrimitiveSpec& spec, const ir::PrimitiveType& type);

class InterfaceRegistry {
 public:
  using Factory = std::function<std::unique_ptr<Interface>(const InterfaceOptions&)>;
  void add(const std::string& name, const std::string& backend, Factory factory);
  bool has(const std::string& name, const std::string& backend) const;
  /// Throws BindError listing the registered (name, backend) pairs when there is no match.
  std::unique_ptr<Interface> create(const std::string& name, const std::string& backend,
                                    const InterfaceOptions& options = {}) const;
  std::vector<std::pair<std::string, std::string>> entries() const;

 private:
  std::map<std::pair<std::string, std::string>, Factory> factories_;
};

PrimitiveRegistry& global_primitives();
InterfaceRegistry& global_interfaces();

}  // namespace mmca::runtime
