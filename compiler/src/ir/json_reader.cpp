// The reading primitives of the IR's JSON reader (json_reader.hpp).
#include "json_reader.hpp"

#include <cmath>
#include <cstdint>
#include <limits>

namespace mmca::ir::json_detail {

double get_double(const json& j, const std::string& ptr) {
  if (!j.is_number()) fail(ptr, std::string("expected a number, found ") + type_name(j));
  const double v = j.get<double>();
  if (!std::isfinite(v)) fail(ptr, "non-finite number (the IR holds finite numbers only)");
  return v;
}

int get_int(const json& j, const std::string& ptr) {
  if (!j.is_number_integer()) fail(ptr, std::string("expected an integer, found ") + type_name(j));
  if (j.is_number_unsigned()) {
    const auto v = j.get<std::uint64_t>();
    if (v > static_cast<std::uint64_t>(std::numeric_limits<int>::max()))
      fail(ptr, "integer " + std::to_string(v) + " out of range");
    return static_cast<int>(v);
  }
  const auto v = j.get<std::int64_t>();
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
    fail(ptr, "integer " + std::to_string(v) + " out of range");
  return static_cast<int>(v);
}

bool get_bool(const json& j, const std::string& ptr) {
  if (!j.is_boolean()) fail(ptr, std::string("expected a boolean, found ") + type_name(j));
  return j.get<bool>();
}

std::string get_string(const json& j, const std::string& ptr) {
  if (!j.is_string()) fail(ptr, std::string("expected a string, found ") + type_name(j));
  return j.get<std::string>();
}

const json& get_array(const json& j, const std::string& ptr) {
  if (!j.is_array()) fail(ptr, std::string("expected an array, found ") + type_name(j));
  return j;
}

Dim get_dim(const json& j, const std::string& ptr) {
  const std::string s = get_string(j, ptr);
  auto d = parse_dim(s);
  if (!d) fail(ptr, "invalid dimension '" + s + R"(' (expected e.g. "m", "rad/s", "1"))");
  return *d;
}

SourceLoc get_loc(const json* j, const std::string& ptr, const ExprContext& ctx) {
  if (!j) return SourceLoc{};
  Obj o(*j, ptr, {"file", "line", "column", "end_line", "end_column"});
  SourceLoc loc;
  loc.file = o.get<int>("file");
  loc.line = o.get<int>("line");
  loc.column = o.get<int>("column");
  loc.end_line = o.get<int>("end_line");
  loc.end_column = o.get<int>("end_column");
  if (loc.file < -1 || (ctx.num_files >= 0 && loc.file >= ctx.num_files))
    fail(o.at("file"), "file index " + std::to_string(loc.file) + " out of range (the files " +
                           "table has " + std::to_string(std::max(ctx.num_files, 0)) + " entries)");
  return loc;
}

Range get_range(const json& j, const std::string& ptr) {
  Obj o(j, ptr, {"lo", "hi"});
  Range r;
  r.lo = o.get<double>("lo");
  r.hi = o.get<double>("hi");
  return r;
}

std::optional<Range> get_opt_range(const json& j, const std::string& ptr) {
  if (j.is_null()) return std::nullopt;
  return get_range(j, ptr);
}

ParamKind get_kind(const json& j, const std::string& ptr) {
  const std::string s = get_string(j, ptr);
  if (const auto kind = param_kind_from_name(s)) return *kind;
  fail(ptr, "unknown parameter kind '" + s + "' (expected quantity, symbol, int or bool)");
}

template <>
double read_value<double>(const json& j, const std::string& ptr) {
  return get_double(j, ptr);
}
template <>
int read_value<int>(const json& j, const std::string& ptr) {
  return get_int(j, ptr);
}
template <>
bool read_value<bool>(const json& j, const std::string& ptr) {
  return get_bool(j, ptr);
}
template <>
std::string read_value<std::string>(const json& j, const std::string& ptr) {
  return get_string(j, ptr);
}
template <>
Dim read_value<Dim>(const json& j, const std::string& ptr) {
  return get_dim(j, ptr);
}
template <>
ParamKind read_value<ParamKind>(const json& j, const std::string& ptr) {
  return get_kind(j, ptr);
}
template <>
Range read_value<Range>(const json& j, const std::string& ptr) {
  return get_range(j, ptr);
}
template <>
std::optional<Range> read_value<std::optional<Range>>(const json& j, const std::string& ptr) {
  return get_opt_range(j, ptr);
}

SourceLoc Obj::loc(const char* key, const ExprContext& ctx) const {
  return get_loc(opt(key), at(key), ctx);
}

// index must lie in [lo, size); `what` names the table.
void check_index(int index, int lo, std::size_t size, const std::string& ptr, const char* what) {
  if (index < lo || (index >= 0 && static_cast<std::size_t>(index) >= size))
    fail(ptr, std::string(what) + " index " + std::to_string(index) + " out of range (there " +
                  (size == 1 ? "is 1 " : "are " + std::to_string(size) + " ") + what +
                  (size == 1 ? "" : "s") + ")");
}

// A readability name beside an index: optional, but when present it must agree.
void check_name(const json* name, const std::string& ptr, const std::string& expected) {
  if (!name) return;
  const std::string got = get_string(*name, ptr);
  if (got != expected)
    fail(ptr, "name '" + got + "' does not match the index, which refers to '" + expected + "'");
}

}  // namespace mmca::ir::json_detail
