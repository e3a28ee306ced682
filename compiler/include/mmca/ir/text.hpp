// Text helpers every output format shares (the SVG pictures, the HTML report, the JUnit XML,
// Graphviz HTML-like labels): one escaping, so a name with '<' or '&' is safe everywhere.
#pragma once

#include <string>
#include <string_view>

namespace mmca::ir {

/// Escapes text for XML/HTML content and attribute values: & < > " ' become entities, and the
/// control characters XML 1.0 forbids (all below 0x20 but tab, newline, carriage return)
/// become spaces.
std::string xml_escape(std::string_view text);

}  // namespace mmca::ir
