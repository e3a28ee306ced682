// Small specs with analytic solutions, shared by the simulation tests.
#pragma once

#include <stdexcept>
#include <string>

#include "mmca/compiler/compiler.hpp"

namespace mmca::simulation::test {

inline const char* kHeader = R"(
INTERFACE Sim
  CHANNEL s[1] : m RATE 100 Hz;
END
INTERFACE = Sim;
)";

/// Bouncing ball: h' = v, v' = -G; at h = 0 the ball re-enters Fall with v := -E v.
/// From rest at h0: t1 = sqrt(2 h0 / G), each flight E times the one before. `init_h`: the
/// INIT of h when not the point h0 (e.g. "IN [0.8, 1.2]").
inline std::string ball_spec(double h0, double horizon, double e = 0.75,
                             const std::string& init_h = "") {
  return std::string(kHeader) + R"(
INITNODE = Fall;
PRIMITIVE Ball
  PARAM G : m/s^2 = 9.81;
  PARAM E : 1 = )" +
         std::to_string(e) + R"(;
  VAR h : m;
  VAR v : m/s;
  FLOW h' = v;
  FLOW v' = -G;
  ENTRY v = -E * v;
  EVENT Bounce WHEN h <= 0;
END
BEGIN
  NAME = Fall;
  TYPE = Ball;
  TRANSITION[Bounce] = Fall;
END
VERIFY
  INIT h )" +
         (init_h.empty() ? "= " + std::to_string(h0) + " m" : init_h) + R"(;
  INIT v = 0;
  HORIZON = )" +
         std::to_string(horizon) + R"( s;
  SAFE "above the floor": h >= -0.001 m;
END
)";
}

/// x' = -K x from x0 = 2, K = 1.5 1/s; Done at x <= 0.1 (t = ln(20) / 1.5). `k_range`: a
/// declared range of K (" IN [lo, hi]"); `verify`: more VERIFY lines (SAFE, REACH, SWEEP).
inline std::string decay_spec(const std::string& k_range = "", const std::string& verify = "") {
  return std::string(kHeader) + R"(
INITNODE = Decay;
PRIMITIVE Relax
  PARAM K : 1/s)" +
         k_range +
         R"( = 1.5;
  VAR x : m;
  FLOW x' = -K * x;
  EVENT Done WHEN x <= 0.1;
END
BEGIN
  NAME = Decay;
  TYPE = Relax;
  TRANSITION[Done] = End;
END
VERIFY
  INIT x = 2;
  HORIZON = 10 s;
)" + verify +
         R"(
END
)";
}

/// Two-node thermostat: heating T' = K (Th - T) until T >= 22, cooling T' = -K (T - Tc) until
/// T <= 18. Period = (ln((Th-18)/(Th-22)) + ln((22-Tc)/(18-Tc))) / K.
inline std::string thermostat_spec() {
  return std::string(kHeader) + R"(
INITNODE = Heat;
PRIMITIVE Heater
  PARAM K : 1/s = 0.2;
  VAR T : 1;
  FLOW T' = K * (30 - T);
  EVENT Hot WHEN T >= 22;
END
PRIMITIVE Cooler
  PARAM K : 1/s = 0.2;
  VAR T : 1;
  FLOW T' = -K * (T - 10);
  EVENT Cold WHEN T <= 18;
END
BEGIN
  NAME = Heat;
  TYPE = Heater;
  TRANSITION[Hot] = Cool;
END
BEGIN
  NAME = Cool;
  TYPE = Cooler;
  TRANSITION[Cold] = Heat;
END
VERIFY
  INIT T = 18;
  HORIZON = 60 s;
END
)";
}

inline ir::Program compile(const std::string& text, const compiler::Options& options = {}) {
  auto r = compiler::compile_source("test.mmca", text, options);
  if (!r.program) {
    std::string msg = "test spec does not compile:";
    for (const auto& d : r.diagnostics) msg += "\n  " + d.message;
    throw std::runtime_error(msg);
  }
  return std::move(*r.program);
}

}  // namespace mmca::simulation::test
