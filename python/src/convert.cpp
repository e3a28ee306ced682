// JSON to Python, and the Diagnostic class.
#include "convert.hpp"

#include <pybind11/stl.h>

namespace mmca::python {

py::object to_python(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null:
    case nlohmann::json::value_t::discarded:
      return py::none();
    case nlohmann::json::value_t::boolean:
      return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer:
      return py::int_(j.get<std::int64_t>());
    case nlohmann::json::value_t::number_unsigned:
      return py::int_(j.get<std::uint64_t>());
    case nlohmann::json::value_t::number_float:
      return py::float_(j.get<double>());
    case nlohmann::json::value_t::string:
      return py::str(j.get_ref<const std::string&>());
    case nlohmann::json::value_t::binary:
      return py::bytes(std::string(j.get_binary().begin(), j.get_binary().end()));
    case nlohmann::json::value_t::array: {
      py::list list;
      for (const auto& item : j) list.append(to_python(item));
      return list;
    }
    case nlohmann::json::value_t::object: {
      py::dict dict;
      for (const auto& [key, value] : j.items()) dict[py::str(key)] = to_python(value);
      return dict;
    }
  }
  return py::none();
}

std::vector<Diagnostic> convert(const std::vector<dsl::Diagnostic>& diagnostics,
                                const dsl::SourceManager& sources) {
  std::vector<Diagnostic> out;
  out.reserve(diagnostics.size());
  dsl::TextOptions text;
  text.summary = false;
  for (const dsl::Diagnostic& d : diagnostics) {
    // The JSON renderer resolves locations exactly as the CLI's --format json does.
    const nlohmann::json j = dsl::to_json(d, sources);
    Diagnostic p;
    p.severity = j.value("severity", "");
    p.code = j.value("code", "");
    p.message = j.value("message", "");
    p.file = j.value("file", "");
    p.line = j.value("line", 0);
    p.column = j.value("column", 0);
    p.end_line = j.value("end_line", 0);
    p.end_column = j.value("end_column", 0);
    for (const auto& n : j.value("notes", nlohmann::json::array())) {
      p.notes.push_back({n.value("message", ""), n.value("file", ""), n.value("line", 0),
                         n.value("column", 0), n.value("end_line", 0), n.value("end_column", 0)});
    }
    if (j.contains("extra")) p.extra = j["extra"];
    p.text = dsl::render_text(std::span<const dsl::Diagnostic>(&d, 1), sources, text);
    out.push_back(std::move(p));
  }
  return out;
}

void bind_diagnostics(py::module_& m) {
  py::class_<Note>(m, "Note", "A note of a diagnostic: a message and, usually, a location.")
      .def_readonly("message", &Note::message)
      .def_readonly("file", &Note::file)
      .def_readonly("line", &Note::line)
      .def_readonly("column", &Note::column)
      .def_readonly("end_line", &Note::end_line)
      .def_readonly("end_column", &Note::end_column)
      .def("__repr__", [](const Note& n) {
        return "<mmca.Note " + n.file + ":" + std::to_string(n.line) + ":" +
               std::to_string(n.column) + ": " + n.message + ">";
      });
  py::class_<Diagnostic>(m, "Diagnostic",
                         "A diagnostic of the compiler (or a finding of an analysis): the same "
                         "severity, code, message and location as the CLI's --format json.")
      .def_readonly("severity", &Diagnostic::severity)
      .def_readonly("code", &Diagnostic::code)
      .def_readonly("message", &Diagnostic::message)
      .def_readonly("file", &Diagnostic::file)
      .def_readonly("line", &Diagnostic::line)
      .def_readonly("column", &Diagnostic::column)
      .def_readonly("end_line", &Diagnostic::end_line)
      .def_readonly("end_column", &Diagnostic::end_column)
      .def_readonly("notes", &Diagnostic::notes)
      .def_property_readonly("extra", [](const Diagnostic& d) { return to_python(d.extra); })
      .def_property_readonly("is_error", [](const Diagnostic& d) { return d.severity == "error"; })
      .def("__str__", [](const Diagnostic& d) { return d.text; })
      .def("__repr__", [](const Diagnostic& d) {
        return "<mmca.Diagnostic " + d.file + ":" + std::to_string(d.line) + ":" +
               std::to_string(d.column) + ": " + d.severity + ": " + d.message + " [" + d.code +
               "]>";
      });
}

}  // namespace mmca::python
