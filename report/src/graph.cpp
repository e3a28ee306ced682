// DOT text of an automaton and its rendering with libgvc (moved here from `mmca graph` so the
// report and the live view draw the same figure).
#include "mmca/report/graph.hpp"

#include <graphviz/cgraph.h>
#include <graphviz/gvc.h>

#include <sstream>
#include <stdexcept>

#include "mmca/ir/structure.hpp"
#include "mmca/ir/text.hpp"

namespace mmca::report {
namespace {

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

std::string node_attrs(const ir::Node& n, const GraphStyle& style) {
  std::string a;
  if (style.ids) a += ", id=" + dot_id("node-" + n.name);
  if (style.links && n.loc.valid()) {
    const std::string href =
        "#src-" + std::to_string(n.loc.file) + "-" + std::to_string(n.loc.line);
    a += ", href=" + dot_id(href) +
         ", tooltip=" + dot_id(n.name + " (source line " + std::to_string(n.loc.line) + ")");
  }
  return a;
}

}  // namespace

std::string to_dot(const ir::Program& p, const dsl::SourceManager& sources,
                   const std::string& title, const GraphStyle& style) {
  std::ostringstream d;
  d << "digraph " << dot_id(title) << " {\n"
    << "  rankdir=LR;\n"
    << "  node [shape=box, style=rounded, fontname=\"Helvetica\", fontsize=11];\n"
    << "  edge [fontname=\"Helvetica\", fontsize=10];\n"
    << "  __start [shape=point, width=0.12, label=\"\"];\n";
  for (std::size_t i = 0; i < p.nodes.size(); ++i) {
    const ir::Node& n = p.nodes[i];
    d << "  n" << i << " [label=<<b>" << ir::xml_escape(n.name) << "</b><br/><i>"
      << ir::xml_escape(n.type) << "</i>";
    for (const auto& param : n.params)
      if (!param.is_default) d << "<br/>" << ir::xml_escape(assignment_text(param, sources));
    d << ">" << node_attrs(n, style) << "];\n";
  }
  d << "  End [shape=doublecircle, label=\"End\", fontsize=10"
    << (style.ids ? ", id=\"node-End\"" : "") << "];\n";
  // The fault stop (language.md 5.6): a terminal that is not End, drawn apart from it (a red
  // octagon, dashed red edges labelled with the fault event), only when a node has one.
  const ir::Structure structure = ir::compute_structure(p);
  if (!structure.fault_stops.empty())
    d << "  Fault [shape=octagon, label=\"fault\\nstop\", fontsize=10, color=\"#c0392b\", "
         "fontcolor=\"#c0392b\""
      << (style.ids ? ", id=\"node-Fault\"" : "") << "];\n";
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
  for (const ir::UnmappedEvent& u : structure.fault_stops)
    d << "  n" << u.node << " -> Fault [label=" << dot_id(ir::event_name(p, u.node, u.event))
      << R"(, style=dashed, color="#c0392b", fontcolor="#c0392b", tooltip=)"
      << dot_id(ir::fault_stop_message(p, u)) << "];\n";
  d << "}\n";
  return d.str();
}

namespace {
// The layout for a graph of this size (RenderInfo), with the graph attributes it needs.
RenderInfo choose_layout(Agraph_t* g) {
  const int nodes = agnnodes(g), edges = agnedges(g);
  RenderInfo info;
  if (nodes <= kLayeredMaxNodes && edges <= kLayeredMaxEdges) return info;
  info.engine = "sfdp";
  info.note = std::to_string(nodes) + " nodes, " + std::to_string(edges) +
              " edges: laid out with sfdp (straight edges) instead of dot's layers, which are "
              "drawn up to " +
              std::to_string(kLayeredMaxNodes) + " nodes and " + std::to_string(kLayeredMaxEdges) +
              " edges";
  agsafeset(g, const_cast<char*>("splines"), const_cast<char*>("false"), const_cast<char*>(""));
  agsafeset(g, const_cast<char*>("overlap"), const_cast<char*>("false"), const_cast<char*>(""));
  return info;
}
}  // namespace

std::string render_svg(const std::string& dot, RenderInfo* info_out) {
  GVC_t* gvc = gvContext();
  if (!gvc) throw std::runtime_error("cannot initialize Graphviz");
  Agraph_t* g = agmemread(dot.c_str());
  if (!g) {
    gvFreeContext(gvc);
    throw std::runtime_error("Graphviz could not read the generated graph");
  }
  if (const int nodes = agnnodes(g); nodes > kSvgMaxNodes) {
    agclose(g);
    gvFreeContext(gvc);
    throw std::runtime_error("the graph has " + std::to_string(nodes) + " nodes: no SVG above " +
                             std::to_string(kSvgMaxNodes) +
                             " (write .dot and lay it out with sfdp)");
  }
  const RenderInfo info = choose_layout(g);
  if (info_out) *info_out = info;
  std::string svg;
  int rc = gvLayout(gvc, g, info.engine.c_str());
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
    throw std::runtime_error("Graphviz could not render SVG (is the '" + info.engine +
                             "' layout plugin installed?)");
  return svg;
}

std::string svg_element(const std::string& svg_document) {
  const auto start = svg_document.find("<svg");
  return start == std::string::npos ? svg_document : svg_document.substr(start);
}

}  // namespace mmca::report
