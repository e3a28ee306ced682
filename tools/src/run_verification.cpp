// Verified-only execution for `mmca run` (run_verification.hpp).
#include "mmca/tools/run_verification.hpp"

#include <cmath>
#include <iostream>
#include <memory>

#include "mmca/runtime/automaton.hpp"
#include "mmca/tools/run_summary.hpp"

namespace mmca::tools {

runtime::VerifiedBounds verified_bounds(const analysis::Certificate::ReachBounds& bounds,
                                        const ir::Program& program) {
  runtime::VerifiedBounds vb;
  vb.horizon_s = bounds.horizon_s;
  vb.rate_hz = bounds.rate_hz;
  vb.nodes.resize(program.nodes.size());
  std::vector<bool> seen(program.nodes.size(), false);
  for (const auto& nb : bounds.nodes) {
    const auto node = program.find_node(nb.node);
    if (!node || *node < 0)
      throw analysis::CertificateError("reach_bounds: the program has no node '" + nb.node + "'");
    auto& out = vb.nodes[static_cast<std::size_t>(*node)];
    seen[static_cast<std::size_t>(*node)] = true;
    out.reached = nb.reached;
    for (const auto& [name, lohi] : nb.bounds) {
      if (name == "t") continue;  // the global time: not a program variable
      const auto var = program.find_variable(name);
      if (!var)
        throw analysis::CertificateError("reach_bounds of node " + nb.node +
                                         ": the program has no variable '" + name + "'");
      out.bounds.push_back({*var, lohi[0], lohi[1]});
    }
  }
  for (std::size_t n = 0; n < seen.size(); ++n)
    if (!seen[n])
      throw analysis::CertificateError("reach_bounds: node '" + program.nodes[n].name +
                                       "' is missing");
  return vb;
}

namespace {

// The bounds go to the monitors only when they prove something about this run.
void adopt_bounds(const analysis::Certificate& c, const ir::Program& program, RunVerification& v,
                  runtime::SessionOptions& so) {
  if (!c.reach_bounds) {
    v.bounds_note = "the certificate has no reach bounds (no complete reach analysis)";
    return;
  }
  const double run_rate = runtime::Automaton::cycle_rate_hz(program, so.automaton);
  const double rate = c.reach_bounds->rate_hz;
  if (!(rate > 0) || std::fabs(rate - run_rate) > 1e-9 * run_rate) {
    v.bounds_note = "reach bounds not monitored: proved for " +
                    (rate > 0 ? format_fixed(rate, 3) + " Hz" : std::string("continuous time")) +
                    ", this run cycles at " + format_fixed(run_rate, 3) +
                    " Hz (re-run mmca verify --rate)";
    std::cerr << "mmca run: warning: " << v.bounds_note << "\n";
    return;
  }
  if (!so.engine.monitors) {
    v.bounds_note = "reach bounds not monitored: monitors are off (--invariant-monitors)";
    return;
  }
  so.automaton.verified_bounds =
      std::make_shared<const runtime::VerifiedBounds>(verified_bounds(*c.reach_bounds, program));
  v.bounds_monitored = true;
  v.bounds_horizon_s = c.reach_bounds->horizon_s;
}

}  // namespace

bool check_verification(const VerificationRequest& request, const ir::Program& program,
                        RunVerification& v, runtime::SessionOptions& so) {
  v.required = request.backend != "sim";
  v.ir_sha256 = analysis::to_hex(analysis::ir_content_hash(program));
  if (!request.certificate.empty()) {
    v.certificate = request.certificate;
    analysis::Certificate c;
    try {
      c = analysis::read_certificate(request.certificate);  // its messages name the path
    } catch (const analysis::CertificateError& e) {
      std::cerr << "mmca run: error: " << e.what() << "\n";
      return false;
    }
    try {
      if (const std::string why = analysis::certificate_mismatch(c, program); !why.empty())
        throw analysis::CertificateError(why);
      adopt_bounds(c, program, v, so);
    } catch (const analysis::CertificateError& e) {
      std::cerr << "mmca run: error: " << request.certificate << ": " << e.what() << "\n";
      return false;
    }
    // the network backend presents the hash in its handshake; the in-process sim has no use
    if (request.backend != "sim") so.interface_options["ir_sha256"] = v.ir_sha256;
    return true;
  }
  if (!v.required) return true;
  if (!request.allow_unverified) {
    std::cerr << "mmca run: error: backend " << request.backend
              << " runs only verified programs: give --certificate FILE (written by mmca verify "
                 "SPEC --certificate FILE), or --allow-unverified\n";
    return false;
  }
  v.unverified = true;
  std::cerr << "mmca run: warning: running an UNVERIFIED program on backend " << request.backend
            << " (--allow-unverified); recorded in the summary and the trace\n";
  return true;
}

}  // namespace mmca::tools
