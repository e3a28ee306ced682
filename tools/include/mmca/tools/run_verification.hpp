// Verified-only execution for `mmca run` (docs/hardware.md): every backend but sim needs a
// certificate (mmca verify --certificate) whose IR hash is the program's, unless
// --allow-unverified, which is said loudly and recorded. A certificate that carries the reach
// pass' bounds hands them to the runtime monitors when the run cycles at the rate the analysis
// assumed (bounds proved for another rate, or for continuous time, prove nothing about this run).
#pragma once

#include <string>

#include "mmca/analysis/certificate.hpp"
#include "mmca/ir/ir.hpp"
#include "mmca/runtime/monitor.hpp"
#include "mmca/runtime/session.hpp"
#include "mmca/tools/run_summary.hpp"

namespace mmca::tools {

struct VerificationRequest {
  std::string backend;      // --backend
  std::string certificate;  // --certificate (empty: none)
  bool allow_unverified = false;
};

/// Checks the certificate policy; on success fills `v` and, with a certificate, `so` (the IR
/// hash for the server's handshake, the verified bounds for the monitors). False after the
/// error message on stderr.
bool check_verification(const VerificationRequest& request, const ir::Program& program,
                        RunVerification& v, runtime::SessionOptions& so);

/// The certificate's bounds over `program`'s node and variable indices. Throws
/// analysis::CertificateError naming a node or variable the program lacks.
runtime::VerifiedBounds verified_bounds(const analysis::Certificate::ReachBounds& bounds,
                                        const ir::Program& program);

}  // namespace mmca::tools
