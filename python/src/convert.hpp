// Conversions shared by the module's files: JSON documents (the CLI's --format json shapes) to
// Python objects, diagnostics to the Diagnostic class, and the Program the module hands out.
#pragma once

#include <pybind11/pybind11.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mmca/compiler/compiler.hpp"
#include "mmca/dsl/diagnostics.hpp"
#include "mmca/dsl/source_manager.hpp"
#include "mmca/ir/ir.hpp"

namespace mmca::python {

namespace py = pybind11;

/// A JSON value as the Python object json.loads would give (dict, list, str, float, int, bool,
/// None).
py::object to_python(const nlohmann::json& j);

/// A diagnostic's note, resolved to lines and columns (1-based, end inclusive, as the CLI).
struct Note {
  std::string message, file;
  int line = 0, column = 0, end_line = 0, end_column = 0;
};

/// A diagnostic with the same code, message and location as `mmca check --format json`.
struct Diagnostic {
  std::string severity, code, message, file;
  int line = 0, column = 0, end_line = 0, end_column = 0;
  std::vector<Note> notes;
  nlohmann::json extra;
  std::string text;  // as the CLI prints it (file:line:col: severity: message [code], caret)
};

std::vector<Diagnostic> convert(const std::vector<dsl::Diagnostic>& diagnostics,
                                const dsl::SourceManager& sources);

/// A compiled program with the files it was compiled from (for locations of findings) and the
/// warnings the compiler gave.
struct Program {
  std::shared_ptr<const ir::Program> ir;
  std::shared_ptr<dsl::SourceManager> sources;
  std::vector<Diagnostic> diagnostics;
  std::string name;  // the spec's file name, or the name given to in-memory text
  /// Compiled from the file `name` with these options: verify simulates its SWEEP as
  /// `mmca verify` does (the sweep compiles the spec once more, with parameter slots).
  std::optional<compiler::Options> spec_options;
};

void bind_diagnostics(py::module_& m);
void bind_program(py::module_& m);
void bind_robot(py::module_& m);
void bind_run(py::module_& m);
void bind_analyses(py::module_& m);

}  // namespace mmca::python
