// mmca graph SPEC -o OUT.svg|OUT.dot: the automaton drawn as in the seed paper's Figure 5 — each
// node a box with its name, its type and the parameters the spec sets, the events on the edges,
// an arrow into the initial node, End as the terminal (a double circle) and, when a node has an
// unmapped fault event, the fault stop as a second terminal (a red octagon). The drawing is
// mmca::report's (report/include/mmca/report/graph.hpp), shared with `mmca report` and the live
// view; SVG is laid out and rendered in-process with Graphviz (libgvc, layout "dot").
#include <CLI/CLI.hpp>

#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>

#include "mmca/ir/structure.hpp"
#include "mmca/report/graph.hpp"
#include "mmca/tools/command.hpp"
#include "mmca/tools/frontend_options.hpp"
#include "mmca/tools/option_checks.hpp"

namespace mmca::tools {
namespace {

struct GraphOptions {
  FrontendOptions front;
  std::string output;
};

CommandAction setup(CLI::App& app) {
  auto opts = std::make_shared<GraphOptions>();
  add_frontend_options(app, opts->front);
  app.add_option("-o,--output", opts->output,
                 "the drawing: .svg (rendered with Graphviz) or .dot/.gv (Graphviz text); "
                 "without -o the .dot text goes to stdout")
      ->type_name("FILE")
      ->check(non_empty_path());
  app.footer("Exit status: 0 drawn, 1 errors in the spec, 2 usage or I/O error.");
  return [opts] {
    const FrontendOptions& front = opts->front;
    const std::string ext = std::filesystem::path(opts->output).extension().string();
    if (!opts->output.empty() && ext != ".svg" && ext != ".dot" && ext != ".gv") {
      std::cerr << "mmca graph: error: cannot tell the format of '" << opts->output
                << "': use a .svg, .dot or .gv file\n";
      return static_cast<int>(kExitUsage);
    }
    if (!spec_readable(front, "graph")) return static_cast<int>(kExitUsage);
    const compiler::CompileResult result = compile_spec(front);
    nlohmann::json extra = nlohmann::json::object();
    if (!result.program) {
      print_diagnostics(front, "graph", result.diagnostics, result.sources, extra);
      return diagnostics_exit_code(result.diagnostics);
    }
    // The fault stops the drawing has (edges to the "fault stop" terminal), as data.
    extra["fault_stops"] = nlohmann::json::array();
    for (const ir::UnmappedEvent& u : ir::compute_structure(*result.program).fault_stops)
      extra["fault_stops"].push_back(
          {{"node", result.program->nodes[static_cast<std::size_t>(u.node)].name},
           {"event", ir::event_name(*result.program, u.node, u.event)},
           {"message", ir::fault_stop_message(*result.program, u)}});
    const std::string dot = report::to_dot(*result.program, result.sources,
                                           std::filesystem::path(front.spec).stem().string());
    try {
      if (opts->output.empty()) {
        if (front.format == OutputFormat::Text)
          std::cout << dot;
        else
          extra["dot"] = dot;
      } else {
        report::RenderInfo layout;
        write_file_atomically(opts->output, ext == ".svg" ? report::render_svg(dot, &layout) : dot);
        extra["output"] = opts->output;
        if (ext == ".svg") extra["layout"] = layout.engine;
        if (!layout.note.empty()) std::cerr << "mmca graph: note: " << layout.note << "\n";
      }
    } catch (const std::exception& e) {
      print_diagnostics(front, "graph", result.diagnostics, result.sources, extra);
      std::cerr << "mmca graph: error: " << e.what() << "\n";
      return static_cast<int>(kExitUsage);
    }
    print_diagnostics(front, "graph", result.diagnostics, result.sources, extra);
    if (front.format == OutputFormat::Text && !opts->output.empty())
      std::cout << "wrote " << opts->output << "\n";
    return diagnostics_exit_code(result.diagnostics);
  };
}

const bool registered = register_command(
    {"graph", "Draw the automaton (-o spec.svg | spec.dot) as in the paper's Figure 5", setup});

}  // namespace
}  // namespace mmca::tools
