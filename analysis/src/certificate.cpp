#include "mmca/analysis/certificate.hpp"

#include <sodium.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "mmca/ir/ir_json.hpp"

namespace mmca::analysis {

std::array<std::uint8_t, 32> ir_content_hash(const ir::Program& program) {
  nlohmann::json j = ir::to_json(program);
  if (j.contains("files") && j["files"].is_array()) {
    for (auto& f : j["files"])
      if (f.is_string()) f = std::filesystem::path(f.get<std::string>()).filename().string();
  }
  // nlohmann's objects are std::maps: dump() writes keys sorted, numbers in shortest round-trip
  // form, so equal programs give equal bytes.
  const std::string bytes = j.dump();
  std::array<std::uint8_t, 32> out{};
  static_assert(crypto_hash_sha256_BYTES == 32);
  crypto_hash_sha256(out.data(), reinterpret_cast<const unsigned char*>(bytes.data()),
                     bytes.size());
  return out;
}

std::string to_hex(const std::array<std::uint8_t, 32>& bytes) {
  static const char* digits = "0123456789abcdef";
  std::string s;
  for (std::uint8_t b : bytes) {
    s += digits[b >> 4];
    s += digits[b & 15];
  }
  return s;
}

std::array<std::uint8_t, 32> sha256_from_hex(const std::string& hex) {
  auto nibble = [&](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    throw CertificateError("ir_sha256: '" + hex + "' is not 64 hexadecimal digits");
  };
  if (hex.size() != 64) throw CertificateError("ir_sha256: expected 64 hexadecimal digits");
  std::array<std::uint8_t, 32> out{};
  for (std::size_t i = 0; i < 32; ++i)
    out[i] = static_cast<std::uint8_t>(nibble(hex[2 * i]) << 4 | nibble(hex[2 * i + 1]));
  return out;
}

namespace {

// The reach pass' "nodes" details (reach/report.hpp nodes_json), present only when its analysis
// was complete, as the certificate's bounds over the program's variables.
std::optional<Certificate::ReachBounds> reach_bounds_of(const ir::Program& program,
                                                        const VerifyReport& report) {
  for (const PassOutcome& p : report.passes) {
    const nlohmann::json& d = p.result.details;
    if (p.name != "reach" || !d.is_object() || !d.contains("nodes")) continue;
    Certificate::ReachBounds rb;
    rb.horizon_s = d.at("horizon_s").get<double>();
    rb.rate_hz = d.at("rate_hz").get<double>();
    for (const ir::Node& node : program.nodes) {
      const nlohmann::json& b = d.at("nodes").at(node.name).at("bounds");
      Certificate::NodeBounds nb{node.name, !b.empty(), {}};
      for (const ir::Variable& v : program.variables)
        if (b.contains(v.name))
          nb.bounds.emplace_back(v.name, b[v.name].get<std::array<double, 2>>());
      rb.nodes.push_back(std::move(nb));
    }
    return rb;
  }
  return std::nullopt;
}

}  // namespace

Certificate make_certificate(const ir::Program& program, const VerifyReport& report,
                             const std::string& tool_version, const std::string& spec) {
  if (gate_fails(report)) throw std::logic_error("make_certificate: the gate failed");
  Certificate c;
  c.ir_sha256 = to_hex(ir_content_hash(program));
  c.tool_version = tool_version;
  c.spec = std::filesystem::path(spec).filename().string();
  c.gate = "passed";
  for (const PassOutcome& p : report.passes) c.passes.push_back(p.name);
  for (const PropertyOutcome& p : report.properties)
    c.properties.push_back({p.text, property_status_name(p.status), p.decided_by});
  c.reach_bounds = reach_bounds_of(program, report);
  return c;
}

nlohmann::json certificate_to_json(const Certificate& c) {
  nlohmann::json props = nlohmann::json::array();
  for (const auto& p : c.properties)
    props.push_back({{"text", p.text}, {"status", p.status}, {"decided_by", p.decided_by}});
  nlohmann::json j = {{"format", "mmca-certificate"},
                      {"version", kCertificateVersion},
                      {"ir_sha256", c.ir_sha256},
                      {"tool", "mmca"},
                      {"tool_version", c.tool_version},
                      {"spec", c.spec},
                      {"gate", c.gate},
                      {"passes", c.passes},
                      {"properties", props}};
  if (c.reach_bounds) {
    nlohmann::json nodes = nlohmann::json::array();
    for (const auto& n : c.reach_bounds->nodes) {
      nlohmann::json b = nlohmann::json::object();
      for (const auto& [var, lohi] : n.bounds) b[var] = lohi;
      nodes.push_back({{"node", n.node}, {"reached", n.reached}, {"bounds", b}});
    }
    j["reach_bounds"] = {{"horizon_s", c.reach_bounds->horizon_s},
                         {"rate_hz", c.reach_bounds->rate_hz},
                         {"nodes", nodes}};
  }
  return j;
}

namespace {
std::string field(const nlohmann::json& j, const char* key) {
  if (!j.contains(key) || !j[key].is_string())
    throw CertificateError(std::string("missing or non-string field '") + key + "'");
  return j[key].get<std::string>();
}

double number(const nlohmann::json& j, const char* key) {
  if (!j.contains(key) || !j[key].is_number())
    throw CertificateError(std::string("missing or non-numeric field '") + key + "'");
  return j[key].get<double>();
}

Certificate::ReachBounds reach_bounds_from_json(const nlohmann::json& j) {
  if (!j.is_object()) throw CertificateError("'reach_bounds' is not an object");
  Certificate::ReachBounds rb;
  rb.horizon_s = number(j, "horizon_s");
  rb.rate_hz = number(j, "rate_hz");
  if (!(rb.horizon_s >= 0) || !(rb.rate_hz >= 0))
    throw CertificateError("'reach_bounds': horizon_s and rate_hz must be >= 0");
  if (!j.contains("nodes") || !j["nodes"].is_array())
    throw CertificateError("'reach_bounds': missing array 'nodes'");
  for (const auto& n : j["nodes"]) {
    if (!n.is_object() || !n.contains("reached") || !n["reached"].is_boolean() ||
        !n.contains("bounds") || !n["bounds"].is_object())
      throw CertificateError("'reach_bounds': a node needs 'node', 'reached' and 'bounds'");
    Certificate::NodeBounds nb{field(n, "node"), n["reached"].get<bool>(), {}};
    for (const auto& [var, lohi] : n["bounds"].items()) {
      if (!lohi.is_array() || lohi.size() != 2 || !lohi[0].is_number() || !lohi[1].is_number() ||
          !(lohi[0].get<double>() <= lohi[1].get<double>()))
        throw CertificateError("'reach_bounds' of node " + nb.node + ", variable " + var +
                               ": expected [lo, hi] with lo <= hi");
      nb.bounds.push_back({var, {lohi[0].get<double>(), lohi[1].get<double>()}});
    }
    rb.nodes.push_back(std::move(nb));
  }
  return rb;
}
}  // namespace

Certificate certificate_from_json(const nlohmann::json& j) {
  if (!j.is_object()) throw CertificateError("not a JSON object");
  if (field(j, "format") != "mmca-certificate")
    throw CertificateError("field 'format' is not \"mmca-certificate\"");
  if (!j.contains("version") || !j["version"].is_number_integer() ||
      j["version"].get<int>() != kCertificateVersion)
    throw CertificateError("unsupported certificate version (this mmca reads version " +
                           std::to_string(kCertificateVersion) + ")");
  Certificate c;
  c.ir_sha256 = field(j, "ir_sha256");
  (void)sha256_from_hex(c.ir_sha256);
  c.tool_version = field(j, "tool_version");
  c.spec = field(j, "spec");
  c.gate = field(j, "gate");
  if (!j.contains("passes") || !j["passes"].is_array())
    throw CertificateError("missing array 'passes'");
  for (const auto& p : j["passes"]) {
    if (!p.is_string()) throw CertificateError("'passes' holds a non-string");
    c.passes.push_back(p.get<std::string>());
  }
  if (!j.contains("properties") || !j["properties"].is_array())
    throw CertificateError("missing array 'properties'");
  for (const auto& p : j["properties"])
    c.properties.push_back({field(p, "text"), field(p, "status"), field(p, "decided_by")});
  if (j.contains("reach_bounds")) c.reach_bounds = reach_bounds_from_json(j["reach_bounds"]);
  return c;
}

Certificate read_certificate(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw CertificateError(path + ": cannot read the certificate");
  try {
    nlohmann::json j = nlohmann::json::parse(in);
    return certificate_from_json(j);
  } catch (const nlohmann::json::exception& e) {
    throw CertificateError(path + ": not JSON: " + e.what());
  } catch (const CertificateError& e) {
    throw CertificateError(path + ": " + e.what());
  }
}

std::string certificate_mismatch(const Certificate& c, const ir::Program& program) {
  if (c.gate != "passed") return "the certificate's gate is '" + c.gate + "', not passed";
  const std::string h = to_hex(ir_content_hash(program));
  if (c.ir_sha256 != h)
    return "the certificate is for IR " + c.ir_sha256.substr(0, 12) + "..., this IR is " +
           h.substr(0, 12) + "... (re-run mmca verify --certificate)";
  return "";
}

}  // namespace mmca::analysis
