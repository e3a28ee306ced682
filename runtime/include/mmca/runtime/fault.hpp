// Faults: conditions under which the engine performs the defined safe stop (the interface holds
// the arm and zeroes the base velocity), records the reason and ends the run.
#pragma once

#include <array>
#include <cstdint>
#include <string>

namespace mmca::runtime {

enum class FaultKind : std::uint8_t {
  None,
  PrimitiveThrew,    // enter/desired_state/jump threw an exception
  NonFiniteDesired,  // a NaN or infinity in an updated channel of the desired state
  InterfaceTimeout,  // the interface did not answer for too many consecutive cycles
  OverrunStreak,     // too many consecutive cycles finished after their next deadline
  InterfaceThrew,    // the interface threw while reading, writing or advancing
  MonitorViolation,  // a runtime monitor saw the state leave the node's verified invariant
  FaultEvent,        // a FAULT EVENT without a TRANSITION in the node was raised
  EntryRange,        // after enter(), a variable of an ENTRY x IN [lo, hi] lies outside it
};

const char* fault_kind_name(FaultKind kind);

struct Fault {
  FaultKind kind = FaultKind::None;
  int automaton = -1;
  int node = -1;  // node the automaton was in, -1 if none
  double t_s = 0.0;
  std::string message;  // human-readable reason (names the node and primitive type)
};

}  // namespace mmca::runtime
