// JSON form of the IR: lossless round trip, versioned (docs/ir.md documents every key).
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

#include <nlohmann/json_fwd.hpp>

#include "mmca/ir/ir.hpp"

namespace mmca::ir {

/// Thrown when a document is not a valid IR: names the JSON pointer of the offending value,
/// e.g. "/nodes/2/flows/0/rhs: unknown operator 'foo'" or "unsupported schema_version 7".
class IrFormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

nlohmann::json to_json(const Program& program);
Program program_from_json(const nlohmann::json& document);  // throws IrFormatError

nlohmann::json to_json(const Expr& e);
Expr expr_from_json(const nlohmann::json& j, const std::string& pointer = "");

/// Reads / writes a file. write_ir_file goes through ir::write_output_file (output_file.hpp):
/// a failure never leaves a half-written IR behind, a device or FIFO is written in place. Both
/// throw std::runtime_error on I/O (ir::OutputError when writing).
Program read_ir_file(const std::string& path);
/// The same reader over text in memory (`name` prefixes the errors): JSON with duplicate keys
/// refused, the shape checks, then ir::validate. Throws IrFormatError.
Program read_ir_text(const std::string& text, const std::string& name);
void write_ir_file(const Program& program, const std::string& path);

/// Whether a path names a compiled program (ends in ".ir.json", with a name before it): the
/// commands read such a file as IR instead of compiling it as a spec.
bool is_ir_path(std::string_view path);

}  // namespace mmca::ir
