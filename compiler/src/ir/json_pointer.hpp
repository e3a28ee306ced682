// Internal to the IR's JSON writer and reader (ir_json.cpp, ir_json_read.cpp): JSON pointers
// (RFC 6901) and the reader's error.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "mmca/ir/ir_json.hpp"

namespace mmca::ir::json_detail {

using nlohmann::json;

inline std::string escape_token(const std::string& key) {
  std::string out;
  for (char c : key) {
    if (c == '~')
      out += "~0";
    else if (c == '/')
      out += "~1";
    else
      out += c;
  }
  return out;
}
inline std::string child(const std::string& ptr, const std::string& key) {
  return ptr + "/" + escape_token(key);
}
inline std::string child(const std::string& ptr, std::size_t index) {
  return ptr + "/" + std::to_string(index);
}

[[noreturn]] inline void fail(const std::string& ptr, const std::string& message) {
  throw IrFormatError((ptr.empty() ? std::string("(document root)") : ptr) + ": " + message);
}

inline const char* type_name(const json& j) {
  if (j.is_number_float()) return "a floating-point number";
  if (j.is_number()) return "an integer";
  switch (j.type()) {
    case json::value_t::null:
      return "null";
    case json::value_t::object:
      return "an object";
    case json::value_t::array:
      return "an array";
    case json::value_t::string:
      return "a string";
    case json::value_t::boolean:
      return "a boolean";
    default:
      return "an unsupported value";
  }
}

}  // namespace mmca::ir::json_detail
