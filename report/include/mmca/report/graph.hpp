// The automaton drawn as in the seed paper's Figure 5: each node a box with its name, its type
// and the parameters the spec sets, the events on the edges, an arrow into the initial node and
// End as the terminal (a double circle). Shared by `mmca graph`, `mmca report` and the live view.
#pragma once

#include <string>

#include "mmca/dsl/source_manager.hpp"
#include "mmca/ir/ir.hpp"

namespace mmca::report {

struct GraphStyle {
  // Give every node the SVG id "node-<name>" (End: "node-End") and, with links, a link to
  // "#src-<file>-<line>" (the node's BEGIN line in a page's source listing).
  bool ids = false;
  bool links = false;
};

/// Graphviz DOT text of the automaton.
std::string to_dot(const ir::Program& program, const dsl::SourceManager& sources,
                   const std::string& title, const GraphStyle& style = {});

/// The layout render_svg chose, and why (empty for the layered "dot" layout).
struct RenderInfo {
  std::string engine = "dot";
  std::string note;  // e.g. "300 nodes, 900 edges: laid out with sfdp (straight edges)"
};

/// Graphs up to these sizes get dot's layered layout; its crossing minimisation grows far
/// faster than the graph (60 nodes with 180 random back edges: seconds; 300 nodes: minutes).
inline constexpr int kLayeredMaxNodes = 40;
inline constexpr int kLayeredMaxEdges = 100;
/// Above this many nodes no SVG is drawn (sfdp at 3,000 nodes: ~8 s and a 6 MB picture).
inline constexpr int kSvgMaxNodes = 2000;

/// Lays out DOT text and renders it as SVG with libgvc: layout "dot" within the layered
/// limits, else "sfdp" with straight edges (near-linear time); `info` says which. Throws
/// std::runtime_error when Graphviz cannot read or render it, or the graph is above
/// kSvgMaxNodes.
std::string render_svg(const std::string& dot, RenderInfo* info = nullptr);

/// The <svg> element of an SVG document (the XML prolog, DOCTYPE and comments before it
/// dropped), for inlining into HTML.
std::string svg_element(const std::string& svg_document);

}  // namespace mmca::report
