// The page skeleton, its style and script, and the sections that read the spec and `verify`:
// summary, graph, findings, properties and the source listing. page_results.cpp has the
// sections of the other commands (reach, sweep, run/simulate time lines).
#include <sstream>

#include "mmca/ir/text.hpp"
#include "mmca/plot/plot.hpp"
#include "mmca/report/page.hpp"
#include "page_parts.hpp"

namespace mmca::report {

std::string esc(std::string_view s) {
  return ir::xml_escape(s);
}

std::string str(const nlohmann::json& j, const char* key, const std::string& fallback) {
  if (!j.is_object()) return fallback;
  auto it = j.find(key);
  if (it == j.end() || it->is_null()) return fallback;
  return it->is_string() ? it->get<std::string>() : it->dump();
}

std::string missing(const std::string& what, const std::string& how) {
  return "<p class=\"missing\"><b>Not computed:</b> " + esc(what) + " " + how + "</p>\n";
}

const nlohmann::json& array_of(const nlohmann::json& j, const char* key) {
  static const nlohmann::json empty = nlohmann::json::array();
  if (!j.is_object()) return empty;
  auto it = j.find(key);
  return it != j.end() && it->is_array() ? *it : empty;
}

const nlohmann::json& object_of(const nlohmann::json& j, const char* key) {
  static const nlohmann::json empty = nlohmann::json::object();
  if (!j.is_object()) return empty;
  auto it = j.find(key);
  return it != j.end() && it->is_object() ? *it : empty;
}

std::string code(const std::string& s) {
  return "<code>" + esc(s) + "</code>";
}

namespace {

const char* kStyle = R"css(
body{font-family:Helvetica,Arial,sans-serif;margin:0;color:#222;background:#fafafa}
header{background:#263238;color:#fff;padding:14px 24px}header h1{margin:0;font-size:20px}
header p{margin:4px 0 0;font-size:13px;color:#cfd8dc}
nav{padding:6px 24px;background:#eceff1;font-size:13px}nav a{margin-right:14px}
section{background:#fff;margin:14px 24px;padding:10px 18px;border:1px solid #ddd;border-radius:4px}
h2{font-size:17px;margin:8px 0}table{border-collapse:collapse;font-size:13px}
td,th{border:1px solid #ddd;padding:3px 8px;text-align:left;vertical-align:top}
th{background:#f2f2f2}.missing{color:#8a6d3b;background:#fcf8e3;padding:6px 10px;border-radius:3px}
.verdict{font-weight:bold;padding:1px 6px;border-radius:3px}
.passed,.safe,.reached,.stable{background:#dff0d8;color:#2e6b2e}
.failed,.unsafe,.unreached,.unstable,.error{background:#f2dede;color:#a33}
.not_checked,.unknown,.warning,.note{background:#fcf8e3;color:#8a6d3b}
pre{font-size:12px;background:#f7f7f7;padding:6px;overflow:auto}
.src .line{display:block}.src .line:target,.src .flagged{background:#fff3b0}
.src .ln{color:#999;display:inline-block;width:3em;text-align:right;margin-right:1em;
user-select:none}.finding{border-left:4px solid #ccc;padding:4px 10px;margin:8px 0}
.finding.error{border-color:#d9534f}.finding.warning{border-color:#f0ad4e}
.zoomable{cursor:grab;max-width:100%;height:auto}.figure{overflow:hidden}
.hint{font-size:12px;color:#777}
)css";

// Wheel zoom and drag pan on every figure (their viewBox), double click resets: a few lines
// instead of a library, so the page stays small and needs nothing from the network.
const char* kScript = R"js(
document.querySelectorAll('svg.zoomable').forEach(function(s){
  var vb=s.viewBox.baseVal; if(!vb||!vb.width) return;
  var home=[vb.x,vb.y,vb.width,vb.height], drag=null;
  function pt(e){var r=s.getBoundingClientRect();
    return [vb.x+(e.clientX-r.left)/r.width*vb.width, vb.y+(e.clientY-r.top)/r.height*vb.height];}
  s.addEventListener('wheel',function(e){e.preventDefault();var p=pt(e),k=e.deltaY<0?0.8:1.25;
    vb.x=p[0]-(p[0]-vb.x)*k; vb.y=p[1]-(p[1]-vb.y)*k; vb.width*=k; vb.height*=k;},{passive:false});
  s.addEventListener('mousedown',function(e){drag=pt(e);});
  window.addEventListener('mouseup',function(){drag=null;});
  s.addEventListener('mousemove',function(e){if(!drag)return;var p=pt(e);
    vb.x-=p[0]-drag[0]; vb.y-=p[1]-drag[1];});
  s.addEventListener('dblclick',function(){vb.x=home[0];vb.y=home[1];vb.width=home[2];vb.height=home[3];});
});
)js";

// Adds class="zoomable" to the root <svg ...> of an inline figure.
std::string zoomable(const std::string& svg) {
  const auto at = svg.find("<svg");
  if (at == std::string::npos) return svg;
  const auto cls = svg.find("class=\"", at);
  const auto end = svg.find('>', at);
  if (cls != std::string::npos && cls < end) {
    std::string out = svg;
    out.insert(cls + 7, "zoomable ");
    return out;
  }
  std::string out = svg;
  out.insert(at + 4, " class=\"zoomable\"");
  return out;
}

std::string section_summary(const PageInput& in) {
  std::ostringstream o;
  o << "<section id=\"summary\"><h2>Summary</h2><table>\n";
  o << "<tr><th>spec</th><td>" << esc(in.spec) << "</td></tr>\n";
  o << "<tr><th>nodes</th><td>" << in.nodes.size() << "</td></tr>\n";
  if (in.verify) {
    const auto& v = *in.verify;
    o << "<tr><th>verify gate</th><td><span class=\"verdict " << esc(str(v, "gate", "unknown"))
      << "\">" << esc(str(v, "gate", "unknown")) << "</span> (" << esc(str(v, "errors", "0"))
      << " errors, " << esc(str(v, "warnings", "0")) << " warnings)</td></tr>\n";
  }
  if (in.run) {
    o << "<tr><th>run</th><td>stopped: " << esc(str(*in.run, "stop_reason", "?"))
      << " at t=" << esc(str(*in.run, "end_time_s", "?")) << " s in "
      << esc(str(*in.run, "final_node", "?")) << "</td></tr>\n";
  }
  if (in.simulate) {
    o << "<tr><th>simulate</th><td>" << esc(str(*in.simulate, "result", "?")) << "</td></tr>\n";
  }
  o << "</table>\n";
  if (!in.notes.empty()) {
    o << "<ul class=\"hint\">";
    for (const auto& n : in.notes) o << "<li>" << esc(n) << "</li>";
    o << "</ul>\n";
  }
  o << "</section>\n";
  return o.str();
}

std::string section_graph(const PageInput& in) {
  std::ostringstream o;
  o << "<section id=\"graph\"><h2>Automaton</h2>\n";
  if (in.graph_svg.empty()) {
    o << missing("the graph.", esc(in.graph_error));
  } else {
    o << "<p class=\"hint\">Each node links to its source; wheel to zoom, drag to pan, double "
         "click to reset.</p>\n<div class=\"figure\">"
      << zoomable(in.graph_svg) << "</div>\n";
  }
  o << "</section>\n";
  return o.str();
}

// Lines [first, last] of a file with line numbers, the finding's columns underlined.
std::string excerpt(const PageInput& in, const std::string& path, int first, int last) {
  for (std::size_t f = 0; f < in.files.size(); ++f) {
    if (in.files[f].path != path) continue;
    std::istringstream text(in.files[f].text);
    std::string line, out;
    for (int n = 1; std::getline(text, line); ++n) {
      if (n < first || n > last) continue;
      out += "<span class=\"ln\">" + std::to_string(n) + "</span>" + esc(line) + "\n";
    }
    if (out.empty()) return "";
    return R"(<pre class="excerpt"><a href="#src-)" + std::to_string(f) + "-" +
           std::to_string(first) + "\">" + esc(path) + ":" + std::to_string(first) + "</a>\n" +
           out + "</pre>";
  }
  return "";
}

std::string witness_table(const nlohmann::json& w) {
  if (!w.is_object() || w.empty()) return "";
  std::string s = "<table class=\"witness\"><tr><th>variable</th><th>value</th></tr>";
  for (const auto& [k, v] : w.items())
    s += "<tr><td>" + esc(k) + "</td><td>" + esc(v.dump()) + "</td></tr>";
  return s + "</table>";
}

std::string section_findings(const PageInput& in) {
  std::ostringstream o;
  o << "<section id=\"findings\"><h2>Findings</h2>\n";
  if (!in.verify) {
    o << missing("the verify findings.",
                 "Run " + code("mmca verify " + in.spec + " --format json > verify.json") +
                     " and pass " + code("--from verify.json") + ".");
  } else {
    const auto& list = array_of(*in.verify, "findings");
    if (list.empty()) o << "<p>No findings.</p>\n";
    for (const auto& f : list) {
      const std::string sev = str(f, "severity", "note");
      o << "<div class=\"finding " << esc(sev) << "\" data-kind=\"" << esc(str(f, "kind", ""))
        << "\"><span class=\"verdict " << esc(sev) << "\">" << esc(sev) << "</span> <b>"
        << esc(str(f, "kind", "")) << "</b> " << esc(str(f, "message", "")) << "\n";
      const int line = f.value("line", 0);
      o << excerpt(in, str(f, "file", in.spec), line, std::max(line, f.value("end_line", line)));
      for (const auto& n : array_of(f, "notes")) {
        const int nl = n.value("line", 0);
        o << "<div class=\"note-line\">note: " << esc(str(n, "message", "")) << "</div>"
          << excerpt(in, str(n, "file", in.spec), nl, nl);
      }
      o << witness_table(object_of(f, "witness"));
      o << "</div>\n";
    }
    const auto& diags = array_of(*in.verify, "diagnostics");
    if (list.empty() && !diags.empty() && in.verify->value("errors", 0) > 0)
      o << "<p>The spec did not compile: " << diags.size() << " diagnostics.</p>\n";
  }
  o << "</section>\n";
  return o.str();
}

std::string section_source(const PageInput& in) {
  std::ostringstream o;
  o << "<section id=\"source\"><h2>Source</h2>\n";
  std::set<std::pair<std::string, int>> flagged;
  if (in.verify)
    for (const auto& f : array_of(*in.verify, "findings"))
      flagged.insert({str(f, "file", in.spec), f.value("line", 0)});
  for (std::size_t f = 0; f < in.files.size(); ++f) {
    o << "<h3>" << esc(in.files[f].path) << "</h3><pre class=\"src\">";
    std::istringstream text(in.files[f].text);
    std::string line;
    for (int n = 1; std::getline(text, line); ++n) {
      o << "<span class=\"line" << (flagged.count({in.files[f].path, n}) ? " flagged" : "")
        << "\" id=\"src-" << f << "-" << n << R"("><span class="ln">)" << n << "</span>"
        << esc(line) << "</span>";
    }
    o << "</pre>\n";
  }
  o << "</section>\n";
  return o.str();
}

}  // namespace

std::string render_page(const PageInput& in) {
  std::ostringstream o;
  o << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>" << esc(in.title)
    << " — MMCA report</title>\n<style>" << kStyle << "</style></head>\n<body>\n"
    << "<header><h1>" << esc(in.title) << "</h1><p>MMCA report, generated by " << esc(in.generator)
    << "</p></header>\n<nav><a href=\"#summary\">summary</a><a "
    << R"(href="#graph">automaton</a><a href="#findings">findings</a><a )"
    << R"(href="#properties">properties</a><a href="#reach">reach sets</a><a )"
    << R"(href="#sweep">stability map</a><a href="#timeline">time line</a><a )"
    << "href=\"#source\">source</a></nav>\n";
  o << section_summary(in) << section_graph(in) << section_findings(in) << section_properties(in)
    << section_reach(in) << section_sweep(in) << section_timeline(in) << section_source(in);
  o << "<script>" << kScript << "</script>\n</body></html>\n";
  return o.str();
}

std::string figure(const std::string& svg) {
  return "<div class=\"figure\">" + zoomable(svg) + "</div>\n";
}

}  // namespace mmca::report
