// The self-contained HTML page of `mmca report`: the automaton graph (nodes linked to their
// source), the `verify` findings with source excerpts and witnesses, the properties with their
// verdicts, the reach-set projections, the sweep's stability map and the run's time line (a
// node Gantt bar and the state/joint plots). Every section whose result is missing says so and
// how to get it. No external request: styles, the script and every picture are inline.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace mmca::report {

/// A trace CSV as `mmca run --trace` writes it: a header, then one row per cycle with a node
/// name in the column "node" and numbers elsewhere.
struct Trace {
  std::vector<std::string> columns;           // without "node"
  std::vector<std::string> node;              // per row
  std::vector<std::vector<double>> values;    // per row, columns.size() numbers
  int column(const std::string& name) const;  // -1 when absent
};

/// Parses trace CSV text. Throws std::runtime_error("line N: ...") on malformed input.
Trace parse_trace_csv(const std::string& text);

struct SourceFile {
  std::string path;
  std::string text;
};

struct PageInput {
  std::string title;               // usually the spec's file name
  std::string spec;                // the spec path as given
  std::vector<SourceFile> files;   // indexed like ir SourceLoc::file; files[0] is the spec
  std::vector<std::string> nodes;  // node names in declaration order
  std::vector<int> node_lines;     // the BEGIN line of each node in files[node_files[i]]
  std::vector<int> node_files;
  std::string graph_svg;    // the <svg> element (report::GraphStyle ids + links)
  std::string graph_error;  // why there is no graph
  // The other commands' JSON documents, by their "command" key. Absent: not computed.
  std::optional<nlohmann::json> verify, run, reach, simulate, sweep;
  std::optional<Trace> trace;
  std::vector<std::string> notes;  // what was read or computed, and from where
  std::string generator;           // "mmca 0.1.0"
};

std::string render_page(const PageInput& input);

}  // namespace mmca::report
