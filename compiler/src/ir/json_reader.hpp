// The reading primitives of the IR's JSON reader (internal to mmca::ir): typed values that
// name the JSON pointer of what they refuse, and an object whose keys are checked.
#pragma once

#include <cstddef>
#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "json_pointer.hpp"
#include "mmca/ir/ir.hpp"
#include "mmca/ir/units.hpp"

namespace mmca::ir::json_detail {

// What the expressions of one place may refer to; null members mean "not checked".
struct ExprContext {
  const std::vector<std::string>* variables = nullptr;
  const std::vector<std::string>* inputs = nullptr;  // null with check_inputs: no inputs allowed
  const std::vector<std::string>* nodes = nullptr;
  bool check_inputs = false;
  int num_files = -1;  // -1: file indices not checked
};

// The value of a JSON node as T (a failure names `ptr`): specialized below for double, int, bool,
// std::string, Dim, ParamKind, Range and std::optional<Range>.
template <class T>
T read_value(const json& j, const std::string& ptr);

// An object whose keys are checked against the allowed set.
class Obj {
 public:
  Obj(const json& j, std::string ptr, std::initializer_list<const char*> allowed)
      : j_(j), ptr_(std::move(ptr)) {
    if (!j.is_object()) fail(ptr_, std::string("expected an object, found ") + type_name(j));
    for (const auto& item : j.items()) {
      bool known = false;
      for (const char* a : allowed) known = known || item.key() == a;
      if (!known) fail(child(ptr_, item.key()), "unknown key '" + item.key() + "'");
    }
  }
  const json& req(const char* key) const {
    auto it = j_.find(key);
    if (it == j_.end()) fail(ptr_, std::string("missing required key '") + key + "'");
    return *it;
  }
  const json* opt(const char* key) const {
    auto it = j_.find(key);
    return it == j_.end() ? nullptr : &*it;
  }
  std::string at(const char* key) const { return child(ptr_, key); }
  const std::string& ptr() const { return ptr_; }
  /// The required key's value as T (read_value).
  template <class T>
  T get(const char* key) const {
    return read_value<T>(req(key), at(key));
  }
  /// The optional source location under `key` (empty when absent).
  SourceLoc loc(const char* key, const ExprContext& ctx) const;

 private:
  const json& j_;
  std::string ptr_;
};

// One typed value; a failure names `ptr`.
double get_double(const json& j, const std::string& ptr);
int get_int(const json& j, const std::string& ptr);
bool get_bool(const json& j, const std::string& ptr);
std::string get_string(const json& j, const std::string& ptr);
const json& get_array(const json& j, const std::string& ptr);
Dim get_dim(const json& j, const std::string& ptr);
SourceLoc get_loc(const json* j, const std::string& ptr, const ExprContext& ctx);
Range get_range(const json& j, const std::string& ptr);
std::optional<Range> get_opt_range(const json& j, const std::string& ptr);
ParamKind get_kind(const json& j, const std::string& ptr);

template <>
double read_value<double>(const json& j, const std::string& ptr);
template <>
int read_value<int>(const json& j, const std::string& ptr);
template <>
bool read_value<bool>(const json& j, const std::string& ptr);
template <>
std::string read_value<std::string>(const json& j, const std::string& ptr);
template <>
Dim read_value<Dim>(const json& j, const std::string& ptr);
template <>
ParamKind read_value<ParamKind>(const json& j, const std::string& ptr);
template <>
Range read_value<Range>(const json& j, const std::string& ptr);
template <>
std::optional<Range> read_value<std::optional<Range>>(const json& j, const std::string& ptr);

// index must lie in [lo, size); `what` names the table.
void check_index(int index, int lo, std::size_t size, const std::string& ptr, const char* what);
// A readability name beside an index: optional, but when present it must agree.
void check_name(const json* name, const std::string& ptr, const std::string& expected);

}  // namespace mmca::ir::json_detail
