// Compact run records for rank 0 (mmca sweep under mpirun). Rank 0 used to parse every other
// rank's records from JSON text and dump them again: with two ranks, a third of a 60000-run
// sweep's records went through text twice on one process while the other waited. A rank now
// sends, per record, the text rank 0 splices into the document unchanged (run_text, made by the
// worker that ran it) and, in binary, the few fields the summary and the stability map read. The
// binary is this process's own layout (every rank is the same executable on the same machine
// type): fixed-size fields copied with memcpy, strings and texts with a 64-bit length before them.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <iterator>
#include <stdexcept>
#include <string>

#include "mmca/simulation/sweep.hpp"

namespace mmca::simulation {

namespace {
template <typename T>
void put(std::string& out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  out.append(b, sizeof(T));
}

void put_string(std::string& out, const std::string& s) {
  put<std::uint64_t>(out, s.size());
  out += s;
}

class Reader {
 public:
  explicit Reader(const std::string& bytes) : p_(bytes.data()), end_(p_ + bytes.size()) {}
  bool done() const { return p_ == end_; }
  template <typename T>
  T get() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, p_, sizeof(T));
    p_ += sizeof(T);
    return v;
  }
  std::string get_string() {
    const auto n = get<std::uint64_t>();
    need(n);
    std::string s(p_, n);
    p_ += n;
    return s;
  }

 private:
  void need(std::uint64_t n) const {
    if (n > static_cast<std::uint64_t>(end_ - p_))
      throw std::runtime_error("decode_runs: the records end in the middle of a field");
  }
  const char* p_;
  const char* end_;
};

std::uint8_t class_id(const std::string& cls) {
  const auto it = std::find(std::begin(kClasses), std::end(kClasses), cls);
  if (it == std::end(kClasses)) throw std::logic_error("encode_run: unknown class '" + cls + "'");
  return static_cast<std::uint8_t>(it - std::begin(kClasses));
}
}  // namespace

// index | point[axes] | class | path |
// nsafe × (margin or NaN for null, time, violated, the violation's time or 0) | nreach × ok | text
void encode_run(const std::vector<Axis>& axes, const nlohmann::json& record, std::string& out) {
  put<std::uint64_t>(out, record["index"].get<std::uint64_t>());
  for (const auto& a : axes) put<double>(out, record["point"][a.name].get<double>());
  put<std::uint8_t>(out, class_id(record["class"].get<std::string>()));
  put_string(out, record["path"].get<std::string>());
  const auto& safe = record["safe"];
  put<std::uint64_t>(out, safe.size());
  for (const auto& s : safe) {
    // num(): a margin that is not finite is null in the record
    put<double>(out, s["worst_margin"].is_null() ? std::nan("") : s["worst_margin"].get<double>());
    put<double>(out, s["time"].get<double>());
    const auto& at = s["violated_at"];
    put<std::uint8_t>(out, at.is_null() ? 0 : 1);
    put<double>(out, at.is_null() ? 0.0 : at.get<double>());
  }
  const auto& reach = record["reach"];
  put<std::uint64_t>(out, reach.size());
  for (const auto& r : reach) put<std::uint8_t>(out, r["ok"].get<bool>() ? 1 : 0);
  put_string(out, run_text(record));
}

void decode_runs(const std::vector<Axis>& axes, const std::string& bytes,
                 std::vector<DecodedRun>& out) {
  Reader in(bytes);
  while (!in.done()) {
    DecodedRun d;
    nlohmann::json& f = d.fields;
    f["index"] = in.get<std::uint64_t>();
    nlohmann::json point = nlohmann::json::object();
    for (const auto& a : axes) point[a.name] = in.get<double>();
    f["point"] = std::move(point);
    const auto cls = in.get<std::uint8_t>();
    if (cls >= std::size(kClasses)) throw std::runtime_error("decode_runs: a class out of range");
    f["class"] = kClasses[cls];
    f["path"] = in.get_string();
    nlohmann::json safe = nlohmann::json::array();
    for (auto n = in.get<std::uint64_t>(); n > 0; --n) {
      const auto margin = in.get<double>();
      const auto time = in.get<double>();
      const bool violated = in.get<std::uint8_t>() != 0;
      const auto at = in.get<double>();
      safe.push_back(
          {{"worst_margin", std::isnan(margin) ? nlohmann::json(nullptr) : nlohmann::json(margin)},
           {"time", time},
           {"violated_at", violated ? nlohmann::json(at) : nlohmann::json(nullptr)}});
    }
    f["safe"] = std::move(safe);
    nlohmann::json reach = nlohmann::json::array();
    for (auto n = in.get<std::uint64_t>(); n > 0; --n)
      reach.push_back({{"ok", in.get<std::uint8_t>() != 0}});
    f["reach"] = std::move(reach);
    d.text = in.get_string();
    out.push_back(std::move(d));
  }
}

}  // namespace mmca::simulation
