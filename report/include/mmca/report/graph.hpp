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

/// Lays out DOT text and renders it as SVG with libgvc (layout "dot"). Throws
/// std::runtime_error when Graphviz cannot read or render it.
std::string render_svg(const std::string& dot);

/// The <svg> element of an SVG document (the XML prolog, DOCTYPE and comments before it
/// dropped), for inlining into HTML.
std::string svg_element(const std::string& svg_document);

}  // namespace mmca::report
