// mmca.Program and the front end and analysis calls: compile, check, load_ir, verify.
#include <pybind11/stl.h>

#include <optional>

#include "convert.hpp"
#include "mmca/analysis/verify.hpp"
#include "mmca/compiler/compiler.hpp"
#include "mmca/ir/ir_json.hpp"
#include "mmca/simulation/verify_pass.hpp"

namespace mmca::python {
namespace {

py::object range_or_none(const std::optional<ir::Range>& r) {
  if (!r) return py::none();
  return py::make_tuple(r->lo, r->hi);
}

// A parameter's value as Python: float (SI), int, bool, str (a symbol) or a list of floats.
py::object param_value(const ir::ParamValue& v) {
  if (!v.numbers.empty()) return py::cast(v.numbers);
  switch (v.kind) {
    case ir::ParamKind::Symbol:
      return py::str(v.symbol);
    case ir::ParamKind::Int:
      return py::int_(static_cast<long long>(v.number));
    case ir::ParamKind::Bool:
      return py::bool_(v.number != 0.0);
    case ir::ParamKind::Quantity:
      break;
  }
  return py::float_(v.number);
}

struct CompileOptions {
  std::vector<std::string> lib;
  std::string robot_lib;
  bool use_mmca_path = true;
  bool werror = false;
};

compiler::Options compiler_options(const CompileOptions& o) {
  compiler::Options options;
  options.lib_dirs = o.lib;
  options.robot_lib_dir = o.robot_lib;
  options.use_mmca_path = o.use_mmca_path;
  return options;
}

// Compiles a file (`text` unset) or in-memory text; returns the program (None on errors) and
// every diagnostic. The GIL is released while the compiler runs.
py::tuple compile(const std::string& name, const std::optional<std::string>& text,
                  const CompileOptions& o) {
  compiler::CompileResult result;
  {
    py::gil_scoped_release release;
    result = text ? compiler::compile_source(name, *text, compiler_options(o))
                  : compiler::compile_file(name, compiler_options(o));
    if (o.werror) dsl::promote_warnings(result.diagnostics);
  }
  auto sources = std::make_shared<dsl::SourceManager>(std::move(result.sources));
  std::vector<Diagnostic> diagnostics = convert(result.diagnostics, *sources);
  if (!result.program || dsl::has_errors(result.diagnostics))
    return py::make_tuple(py::none(), diagnostics);
  Program p;
  p.ir = std::make_shared<const ir::Program>(std::move(*result.program));
  p.sources = std::move(sources);
  p.diagnostics = diagnostics;
  p.name = name;
  if (!text) p.spec_options = compiler_options(o);
  return py::make_tuple(py::cast(std::move(p)), diagnostics);
}

Program load_ir(const std::string& path) {
  Program p;
  p.ir = std::make_shared<const ir::Program>(ir::read_ir_file(path));  // IrFormatError: ValueError
  p.sources = std::make_shared<dsl::SourceManager>();
  p.name = path;
  return p;
}

// The verify gate on a program: the dict of `mmca verify --format json` without the compiler's
// diagnostics (findings, properties, passes, gate).
py::dict verify(const Program& p, std::optional<double> rate_hz) {
  analysis::AnalysisOptions options;
  if (rate_hz) {
    if (!(*rate_hz > 0.0)) throw py::value_error("verify: rate must be positive (Hz)");
    options.rate_hz = rate_hz;
  }
  analysis::VerifyReport report;
  nlohmann::json json;  // findings, properties, passes: `mmca verify --format json`'s members
  {
    py::gil_scoped_release release;
    auto all_passes = analysis::default_passes();  // as `mmca verify`: then the spec's SWEEP
    if (p.spec_options)
      all_passes.push_back(simulation::make_sweep_pass({p.name, *p.spec_options}));
    report = analysis::run_verify(*p.ir, options, all_passes);
    json = analysis::report_to_json(report, analysis::LocationMap(*p.ir, *p.sources));
  }
  py::dict out;
  out["findings"] = to_python(json["findings"]);
  out["properties"] = to_python(json["properties"]);
  out["passes"] = to_python(json["passes"]);
  out["gate"] = analysis::gate_fails(report) ? "failed" : "passed";
  return out;
}

py::list channels(const ir::Interface& iface) {
  py::list out;
  for (const auto& c : iface.channels) {
    std::vector<std::string> units;
    for (const auto& d : c.units) units.push_back(ir::to_string(d));
    py::dict d;
    d["name"] = c.name;
    d["size"] = c.size;
    d["units"] = units;
    d["rate_hz"] = c.rate_hz;
    out.append(d);
  }
  return out;
}

void bind_ir_types(py::module_& m) {
  py::class_<ir::ParamDecl>(m, "ParamDecl", "A declared PARAM of a primitive type (SI).")
      .def_readonly("name", &ir::ParamDecl::name)
      .def_property_readonly("kind",
                             [](const ir::ParamDecl& d) { return ir::param_kind_name(d.kind); })
      .def_property_readonly("unit", [](const ir::ParamDecl& d) { return ir::to_string(d.dim); })
      .def_property_readonly("range", [](const ir::ParamDecl& d) { return range_or_none(d.range); })
      .def_readonly("has_default", &ir::ParamDecl::has_default)
      .def("__repr__", [](const ir::ParamDecl& d) { return "<mmca.ParamDecl " + d.name + ">"; });
  py::class_<ir::PrimitiveType>(m, "PrimitiveType", "The contract of a primitive type.")
      .def_readonly("name", &ir::PrimitiveType::name)
      .def_readonly("params", &ir::PrimitiveType::params)
      .def_readonly("events", &ir::PrimitiveType::events)
      .def_readonly("fault_events", &ir::PrimitiveType::fault_events)
      .def_readonly("has_model", &ir::PrimitiveType::has_model)
      .def("__repr__",
           [](const ir::PrimitiveType& t) { return "<mmca.PrimitiveType " + t.name + ">"; });
  py::class_<ir::Variable>(m, "Variable", "A continuous state variable (VAR), SI.")
      .def_readonly("name", &ir::Variable::name)
      .def_property_readonly("unit", [](const ir::Variable& v) { return ir::to_string(v.dim); })
      .def_property_readonly("range", [](const ir::Variable& v) { return range_or_none(v.range); })
      .def("__repr__", [](const ir::Variable& v) { return "<mmca.Variable " + v.name + ">"; });
}

void bind_node(py::module_& m, py::class_<Program>& program) {
  // A node is handed out with the program it belongs to (transition targets are names).
  struct NodeRef {
    std::shared_ptr<const ir::Program> ir;
    int index;
    const ir::Node& node() const { return ir->nodes[static_cast<std::size_t>(index)]; }
  };
  py::class_<NodeRef>(m, "Node", "A node of the automaton: its type, parameters, transitions.")
      .def_property_readonly("name", [](const NodeRef& n) { return n.node().name; })
      .def_property_readonly("type", [](const NodeRef& n) { return n.node().type; })
      .def_property_readonly("params",
                             [](const NodeRef& n) {
                               py::dict d;
                               for (const auto& v : n.node().params)
                                 d[py::str(v.name)] = param_value(v);
                               return d;
                             })
      .def_property_readonly("events",
                             [](const NodeRef& n) {
                               std::vector<std::string> names;
                               for (const auto& e : n.node().events) names.push_back(e.name);
                               return names;
                             })
      .def_property_readonly(
          "transitions",
          [](const NodeRef& n) {
            py::dict d;  // event -> target node ("End" for the terminal)
            for (const auto& t : n.node().transitions)
              d[py::str(n.node().events[static_cast<std::size_t>(t.event)].name)] =
                  n.ir->node_name(t.target);
            return d;
          })
      .def_property_readonly("line", [](const NodeRef& n) { return n.node().loc.line; })
      .def("__repr__", [](const NodeRef& n) {
        return "<mmca.Node " + n.node().name + ": " + n.node().type + ">";
      });
  program.def_property_readonly("nodes", [](const Program& p) {
    py::list out;
    for (std::size_t i = 0; i < p.ir->nodes.size(); ++i)
      out.append(py::cast(NodeRef{p.ir, static_cast<int>(i)}));
    return out;
  });
}

}  // namespace

void bind_program(py::module_& m) {
  bind_ir_types(m);
  py::class_<Program> program(m, "Program", "A compiled spec: the IR of docs/ir.md.");
  program.def_readonly("name", &Program::name)
      .def_readonly("diagnostics", &Program::diagnostics, "the compiler's warnings")
      .def_property_readonly("interface", [](const Program& p) { return p.ir->interface.name; })
      .def_property_readonly("channels", [](const Program& p) { return channels(p.ir->interface); })
      .def_property_readonly("types", [](const Program& p) { return p.ir->types; })
      .def_property_readonly("variables", [](const Program& p) { return p.ir->variables; })
      .def_property_readonly("initial_node",
                             [](const Program& p) { return p.ir->node_name(p.ir->initial_node); })
      .def_property_readonly("files", [](const Program& p) { return p.ir->files; })
      .def(
          "to_dict", [](const Program& p) { return to_python(ir::to_json(*p.ir)); },
          "the IR as the JSON document of docs/ir.md")
      .def(
          "write",
          [](const Program& p, const std::string& path) { ir::write_ir_file(*p.ir, path); },
          py::arg("path"), "writes the IR (.ir.json) atomically")
      .def("__repr__", [](const Program& p) {
        return "<mmca.Program " + p.name + ": " + std::to_string(p.ir->nodes.size()) + " nodes, " +
               std::to_string(p.ir->variables.size()) + " variables, " +
               std::to_string(p.ir->types.size()) + " types>";
      });
  bind_node(m, program);

  py::class_<CompileOptions>(m, "_CompileOptions")
      .def(py::init<>())
      .def_readwrite("lib", &CompileOptions::lib)
      .def_readwrite("robot_lib", &CompileOptions::robot_lib)
      .def_readwrite("use_mmca_path", &CompileOptions::use_mmca_path)
      .def_readwrite("werror", &CompileOptions::werror);
  m.def("_compile", &compile, py::arg("name"), py::arg("text"), py::arg("options"));
  m.def("load_ir", &load_ir, py::arg("path"), "reads a compiled program (.ir.json)");
  m.def("_verify", &verify, py::arg("program"), py::arg("rate") = py::none());
  m.def("default_robot_lib_dir", &compiler::default_robot_lib_dir,
        "the robot library next to the running executable (the Python module passes its own)");
}

}  // namespace mmca::python
