// The rules every program obeys, whether the compiler built it or the IR reader read it: one
// validator for both (a hand-edited IR cannot do what a spec cannot). The compiler's own checks
// report these with source locations first; here they are the last line for the reader.
#pragma once

#include <string>
#include <vector>

#include "mmca/ir/ir.hpp"

namespace mmca::ir {

struct ValidationProblem {
  std::string pointer;  // JSON pointer (RFC 6901) of the offending value, e.g. "/nodes/2/flows/1"
  std::string message;
};

/// Every broken rule (docs/ir.md "Validity"): rates within the representable range, ranges with
/// lo <= hi, channels and parameter names unique, a node's events its type's events, at most one
/// flow, entry and transition per variable or event, guards and invariants conditions and
/// flows numbers, in_node only in VERIFY, expression depth within kMaxExprDepth, a positive
/// horizon and REACH bound, SWEEP steps in range. Empty: the program is valid.
std::vector<ValidationProblem> validate(const Program& program);

}  // namespace mmca::ir
