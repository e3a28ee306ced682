// The summary of a sweep: counts per class, the boundary between classes, worst cases.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

#include "mmca/simulation/sweep.hpp"

namespace mmca::simulation {

namespace {
constexpr std::size_t kMaxBoundary = 200;

std::vector<double> coords(const std::vector<Axis>& axes, const nlohmann::json& run) {
  std::vector<double> c;
  c.reserve(axes.size());
  for (const auto& a : axes) c.push_back(run["point"][a.name].get<double>());
  return c;
}

nlohmann::json boundary_pair(const std::vector<Axis>& axes, const nlohmann::json& a,
                             const nlohmann::json& b) {
  nlohmann::json mid = nlohmann::json::object();
  const auto ca = coords(axes, a), cb = coords(axes, b);
  for (std::size_t k = 0; k < axes.size(); ++k) mid[axes[k].name] = 0.5 * (ca[k] + cb[k]);
  return {{"between", {a["index"], b["index"]}},
          {"classes", {a["class"], b["class"]}},
          {"midpoint", mid}};
}

// Grid neighbours (one step along one axis) of different classes.
nlohmann::json grid_boundary(const std::vector<Axis>& axes, const nlohmann::json& runs) {
  nlohmann::json out = nlohmann::json::array();
  std::vector<std::size_t> stride(axes.size(), 1);
  for (std::size_t a = axes.size(); a-- > 1;)
    stride[a - 1] = stride[a] * static_cast<std::size_t>(axes[a].steps);
  for (std::size_t i = 0; i < runs.size() && out.size() < kMaxBoundary; ++i) {
    for (std::size_t a = 0; a < axes.size(); ++a) {
      const std::size_t pos = i / stride[a] % static_cast<std::size_t>(axes[a].steps);
      const std::size_t j = i + stride[a];
      if (pos + 1 >= static_cast<std::size_t>(axes[a].steps) || j >= runs.size()) continue;
      if (runs[i]["class"] != runs[j]["class"])
        out.push_back(boundary_pair(axes, runs[i], runs[j]));
    }
  }
  return out;
}

// Scattered points: each point's nearest neighbour (in coordinates scaled to the axes' spans)
// when it is of another class; each pair once.
nlohmann::json nearest_boundary(const std::vector<Axis>& axes, const nlohmann::json& runs) {
  nlohmann::json out = nlohmann::json::array();
  std::vector<std::vector<double>> c;
  for (const auto& r : runs) {
    auto x = coords(axes, r);
    for (std::size_t k = 0; k < axes.size(); ++k)
      x[k] = axes[k].hi > axes[k].lo ? (x[k] - axes[k].lo) / (axes[k].hi - axes[k].lo) : 0.0;
    c.push_back(std::move(x));
  }
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  for (std::size_t i = 0; i < c.size() && c.size() <= 20000; ++i) {
    std::size_t best = i;
    double bd = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < c.size(); ++j) {
      if (j == i) continue;
      double d = 0.0;
      for (std::size_t k = 0; k < axes.size(); ++k) d += (c[i][k] - c[j][k]) * (c[i][k] - c[j][k]);
      if (d < bd) {
        bd = d;
        best = j;
      }
    }
    if (best != i && runs[i]["class"] != runs[best]["class"])
      pairs.emplace_back(std::min(i, best), std::max(i, best));
  }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  for (const auto& [i, j] : pairs) {
    if (out.size() >= kMaxBoundary) break;
    out.push_back(boundary_pair(axes, runs[i], runs[j]));
  }
  return out;
}
}  // namespace

nlohmann::json summarize(const std::vector<Axis>& axes, Sampling method,
                         const nlohmann::json& runs) {
  nlohmann::json s;
  nlohmann::json counts = nlohmann::json::object();
  for (const char* c : kClasses) counts[c] = 0;
  for (const auto& r : runs)
    counts[r["class"].get<std::string>()] = counts[r["class"].get<std::string>()].get<int>() + 1;
  s["runs"] = runs.size();
  s["classes"] = counts;
  // How many runs took each path through the automaton (which nodes a sweep exercises).
  nlohmann::json paths = nlohmann::json::object();
  for (const auto& r : runs)
    if (r.contains("path"))
      paths[r["path"].get<std::string>()] = paths.value(r["path"].get<std::string>(), 0) + 1;
  s["paths"] = paths;
  s["boundary"] = axes.empty()               ? nlohmann::json::array()
                  : method == Sampling::Grid ? grid_boundary(axes, runs)
                                             : nearest_boundary(axes, runs);
  // Worst case per SAFE property: the lowest margin over all runs.
  nlohmann::json worst = nlohmann::json::array();
  const std::size_t nsafe = runs.empty() ? 0 : runs[0]["safe"].size();
  for (std::size_t m = 0; m < nsafe; ++m) {
    const nlohmann::json* best = nullptr;
    std::size_t violated = 0;
    for (const auto& r : runs) {
      const auto& sm = r["safe"][m];
      if (!sm["violated_at"].is_null()) ++violated;
      if (sm["worst_margin"].is_null()) continue;
      if (!best ||
          sm["worst_margin"].get<double>() < (*best)["safe"][m]["worst_margin"].get<double>())
        best = &r;
    }
    nlohmann::json w = {{"label", runs[0]["safe"][m]["label"]}, {"violating_runs", violated}};
    if (best) {
      w["worst_margin"] = (*best)["safe"][m]["worst_margin"];
      w["time"] = (*best)["safe"][m]["time"];
      w["index"] = (*best)["index"];
      w["point"] = (*best)["point"];
    }
    worst.push_back(w);
  }
  s["safe"] = worst;
  nlohmann::json reach = nlohmann::json::array();
  const std::size_t nreach = runs.empty() ? 0 : runs[0]["reach"].size();
  for (std::size_t m = 0; m < nreach; ++m) {
    std::size_t ok = 0;
    const nlohmann::json* miss = nullptr;
    for (const auto& r : runs) {
      if (r["reach"][m]["ok"].get<bool>())
        ++ok;
      else if (!miss)
        miss = &r;
    }
    nlohmann::json e = {{"node", runs[0]["reach"][m]["node"]},
                        {"within", runs[0]["reach"][m]["within"]},
                        {"reached_runs", ok},
                        {"missed_runs", runs.size() - ok}};
    e["first_miss"] = miss
                          ? nlohmann::json{{"index", (*miss)["index"]}, {"point", (*miss)["point"]}}
                          : nlohmann::json(nullptr);
    reach.push_back(e);
  }
  s["reach"] = reach;
  return s;
}

nlohmann::json sweep_document(const ir::Program& p, const std::string& file,
                              const std::vector<Axis>& axes, Sampling sampling, std::size_t samples,
                              std::uint64_t seed, const SweepOptions& o, nlohmann::json runs) {
  nlohmann::json ax = nlohmann::json::array();
  for (const auto& a : axes)
    ax.push_back({{"name", a.name},
                  {"kind", a.var >= 0 ? "variable" : "parameter"},
                  {"lo", a.lo},
                  {"hi", a.hi},
                  {"steps", a.steps}});
  const double horizon = o.sim.horizon_s                   ? *o.sim.horizon_s
                         : p.verify && p.verify->horizon_s ? *p.verify->horizon_s
                                                           : 10.0;
  nlohmann::json doc = {{"command", "sweep"},
                        {"file", file},
                        {"sampling", sampling_name(sampling)},
                        {"samples", samples},
                        {"seed", seed},
                        {"axes", ax},
                        {"options",
                         {{"integrator", method_name(o.sim.method)},
                          {"rtol", o.sim.rtol},
                          {"atol", o.sim.atol},
                          {"horizon", horizon}}}};
  doc["summary"] = summarize(axes, sampling, runs);
  doc["runs"] = std::move(runs);
  return doc;
}

// nlohmann's dump(1) writes an element of a top-level array at depth 2: its first line indented
// by 2, every further line by 2 more than in the element's own dump(1) (a JSON string holds no
// raw newline, so every "\n" of that text is a line break). An empty array is "[]".
std::string run_text(const nlohmann::json& record) {
  const std::string d = record.dump(1);
  std::string out;
  out.reserve(d.size() + d.size() / 8);
  std::size_t from = 0;
  for (std::size_t nl = d.find('\n'); nl != std::string::npos; nl = d.find('\n', from)) {
    out.append(d, from, nl + 1 - from);
    out += "  ";
    from = nl + 1;
  }
  out.append(d, from, std::string::npos);
  return out;
}

std::string dump_document(const nlohmann::json& doc, int jobs,
                          const std::vector<std::string>* texts) {
  const auto runs = doc.find("runs");
  constexpr std::size_t kChunk = 256;  // records per task
  if (!doc.is_object() || runs == doc.end() || !runs->is_array() || runs->empty() ||
      (texts == nullptr && (runs->size() < 2 * kChunk || jobs <= 1)))
    return doc.dump(1);
  if (texts != nullptr && texts->size() != runs->size())
    throw std::invalid_argument("dump_document: one text per run expected");
  nlohmann::json shell = nlohmann::json::object();
  for (auto it = doc.begin(); it != doc.end(); ++it)
    shell[it.key()] = it.key() == "runs" ? nlohmann::json::array() : it.value();
  std::string text = shell.dump(1);
  const std::string marker = "\n \"runs\": []";  // a top-level key: indented by exactly 1
  const auto at = text.find(marker);
  if (at == std::string::npos) return doc.dump(1);
  const std::size_t n = runs->size(), chunks = (n + kChunk - 1) / kChunk;
  std::vector<std::string> parts(chunks);
  parallel_for<int>(
      chunks, std::max(1, jobs), [] { return 0; },
      [&](int&, std::size_t c) {
        std::string& out = parts[c];
        for (std::size_t i = c * kChunk; i < std::min(n, (c + 1) * kChunk); ++i) {
          out += i == 0 ? "  " : ",\n  ";
          if (texts != nullptr && !(*texts)[i].empty())
            out += (*texts)[i];
          else
            out += run_text((*runs)[i]);
        }
      });
  std::string body = "\n \"runs\": [\n";
  std::size_t size = body.size() + 3;
  for (const auto& part : parts) size += part.size();
  body.reserve(size);
  for (const auto& part : parts) body += part;
  body += "\n ]";
  text.replace(at, marker.size(), body);
  return text;
}

}  // namespace mmca::simulation
