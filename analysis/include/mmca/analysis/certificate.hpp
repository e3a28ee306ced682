// The verification certificate (`mmca verify SPEC --certificate cert.json`): written only when
// the gate passes, it names the IR's content hash, the tool version, the passes and the VERIFY
// properties with their verdicts. `mmca run` on a non-sim backend and `mmca hw-server
// --require-certificate` accept a program only with a certificate whose hash matches its IR.
//
// The content hash is SHA-256 (libsodium) of the IR's JSON (ir_json.hpp) serialized compactly
// with sorted keys, with the `files` list reduced to file names: the same spec compiled in
// another checkout has the same hash; any change to the automaton, a parameter, a contract or a
// source line changes it.
//
// When the gate's reach pass was complete (no branch cut before the horizon), the certificate
// also carries its per-node state bounds (`reach_bounds`), which the runtime monitors check on
// the running robot (runtime/monitor.hpp, docs/hardware.md).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mmca/analysis/verify.hpp"
#include "mmca/ir/ir.hpp"

namespace mmca::analysis {

class CertificateError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr int kCertificateVersion = 1;

/// SHA-256 of the IR's canonical content, 32 bytes.
std::array<std::uint8_t, 32> ir_content_hash(const ir::Program& program);
std::string to_hex(const std::array<std::uint8_t, 32>& bytes);
/// Throws CertificateError unless `hex` is 64 hexadecimal digits.
std::array<std::uint8_t, 32> sha256_from_hex(const std::string& hex);

struct Certificate {
  std::string ir_sha256;  // hex
  std::string tool_version;
  std::string spec;  // the spec's file name, for people
  std::string gate;  // "passed" (a certificate is only written then)
  std::vector<std::string> passes;
  struct Property {
    std::string text;
    std::string status;
    std::string decided_by;
  };
  std::vector<Property> properties;
  /// The reach pass' bounds, per node (absent: no complete reach analysis in the gate).
  struct NodeBounds {
    std::string node;
    bool reached = false;
    std::vector<std::pair<std::string, std::array<double, 2>>> bounds;  // variable, [lo, hi]
  };
  struct ReachBounds {
    double horizon_s = 0, rate_hz = 0;
    std::vector<NodeBounds> nodes;
  };
  std::optional<ReachBounds> reach_bounds;
};

/// The certificate of a passed gate (throws std::logic_error when gate_fails(report)).
Certificate make_certificate(const ir::Program& program, const VerifyReport& report,
                             const std::string& tool_version, const std::string& spec);
nlohmann::json certificate_to_json(const Certificate& c);
/// Throws CertificateError naming the field that is missing or wrong.
Certificate certificate_from_json(const nlohmann::json& j);
/// Reads and parses; throws CertificateError with the path.
Certificate read_certificate(const std::string& path);
/// Empty when `c` certifies `program` (passed gate, matching hash), else the reason.
std::string certificate_mismatch(const Certificate& c, const ir::Program& program);

}  // namespace mmca::analysis
