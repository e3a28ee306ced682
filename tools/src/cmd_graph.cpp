// mmca graph SPEC -o OUT.svg|OUT.dot: the automaton drawn as in the seed paper's Figure 5 — each
// node a box with its name, its type and the parameters the spec sets, the events on the edges,
// an arrow into the initial node and End as the terminal (a double circle). The .dot text is
// written here; SVG is laid out and rendered in-process with Graphviz (libgvc, layout "dot").
#include <graphviz/cgraph.h>
#include <graphviz/gvc.h>
#include <CLI/CLI.hpp>

#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>

#include "mmca/tools/command.hpp"
#include "mmca/tools/frontend_options.hpp"

namespace mmca::tools {
namespace {

// Text for a Graphviz HTML-like label.
std::string html(std::string_view s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// A quoted DOT ID.
std::string dot_id(std::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

// The source text of a parameter assignment ("Angle = 90"), collapsed to one line.
std::string assignment_text(const ir::ParamValue& p, const dsl::SourceManager& sources) {
  if (!p.loc.valid()) return p.name;
  auto r = sources.range_from_line_col(p.loc.file, p.loc.line, p.loc.column, p.loc.end_line,
                                       p.loc.end_column);
  if (!r) return p.name;
  std::string out;
  bool space = false;
  for (char c : sources.text(*r)) {
    if (c == ' ' || c == '\t' || c == '\n' || c == '\r') {
      space = true;
      continue;
    }
    if (space && !out.empty()) out += ' ';
    space = false;
    out += c;
  }
  return out;
}

std::string to_dot(const ir::Program& p, const dsl::SourceManager& sources,
                   const std::string& title) {
  std::ostringstream d;
  d << "digraph " << dot_id(title) << " {\n"
    << "  rankdir=LR;\n"
    << "  node [shape=box, style=rounded, fontname=\"Helvetica\", fontsize=11];\n"
    << "  edge [fontname=\"Helvetica\", fontsize=10];\n"
    << "  __start [shape=point, width=0.12, label=\"\"];\n";
  for (std::size_t i = 0; i < p.nodes.size(); ++i) {
    const ir::Node& n = p.nodes[i];
    d << "  n" << i << " [label=<<b>" << html(n.name) << "</b><br/><i>" << html(n.type) << "</i>";
    for (const auto& param : n.params)
      if (!param.is_default) d << "<br/>" << html(assignment_text(param, sources));
    d << ">];\n";
  }
  d << "  End [shape=doublecircle, label=\"End\", fontsize=10];\n";
  if (p.initial_node >= 0) d << "  __start -> n" << p.initial_node << ";\n";
  for (std::size_t i = 0; i < p.nodes.size(); ++i) {
    const ir::Node& n = p.nodes[i];
    for (const auto& t : n.transitions) {
      d << "  n" << i << " -> ";
      if (t.target == ir::kEndNode)
        d << "End";
      else
        d << "n" << t.target;
      d << " [label=" << dot_id(n.events[static_cast<std::size_t>(t.event)].name) << "];\n";
    }
  }
  d << "}\n";
  return d.str();
}

// Lays out and renders DOT text as SVG with libgvc.
std::string render_svg(const std::string& dot) {
  GVC_t* gvc = gvContext();
  if (!gvc) throw std::runtime_error("cannot initialize Graphviz");
  Agraph_t* g = agmemread(dot.c_str());
  if (!g) {
    gvFreeContext(gvc);
    throw std::runtime_error("Graphviz could not read the generated graph");
  }
  std::string svg;
  int rc = gvLayout(gvc, g, "dot");
  if (rc == 0) {
    char* data = nullptr;
    unsigned int length = 0;
    rc = gvRenderData(gvc, g, "svg", &data, &length);
    if (rc == 0 && data) svg.assign(data, length);
    gvFreeRenderData(data);
    gvFreeLayout(gvc, g);
  }
  agclose(g);
  gvFreeContext(gvc);
  if (rc != 0 || svg.empty())
    throw std::runtime_error(
        "Graphviz could not render SVG (is the 'dot' layout plugin installed?)");
  return svg;
}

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
      ->type_name("FILE");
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
    const std::string dot =
        to_dot(*result.program, result.sources, std::filesystem::path(front.spec).stem().string());
    try {
      if (opts->output.empty()) {
        if (front.format == OutputFormat::Text)
          std::cout << dot;
        else
          extra["dot"] = dot;
      } else {
        write_file_atomically(opts->output, ext == ".svg" ? render_svg(dot) : dot);
        extra["output"] = opts->output;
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
