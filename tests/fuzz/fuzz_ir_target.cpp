// The IR reader as a fuzz target (run_one of fuzz_target.hpp: the libFuzzer entry and the replay
// driver serve it unchanged). Any bytes: the reader accepts them or throws IrFormatError, never
// anything else. An accepted program must round-trip (to_json, then read again, equal), its
// structure must compute, and every expression must compile and evaluate at the zero state
// without a crash: what the reader accepts, the analyses and the runtime can use.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fuzz_target.hpp"
#include "mmca/ir/expr.hpp"
#include "mmca/ir/ir_json.hpp"
#include "mmca/ir/structure.hpp"

namespace mmca::fuzz {

namespace {
void evaluate(const ir::Expr& e, const std::vector<double>& x, const std::vector<double>& u) {
  const ir::CompiledExpr c(e);
  if (c.num_vars() > static_cast<int>(x.size()) || c.num_inputs() > static_cast<int>(u.size()))
    return;  // a node's inputs are fewer than the largest index: the binder refuses that
  (void)c.eval({x, u, 0});
}

void use(const ir::Program& p) {
  (void)ir::compute_structure(p);
  const std::vector<double> x(p.variables.size(), 0.0);
  for (const auto& n : p.nodes) {
    const std::vector<double> u(n.inputs.size(), 0.0);
    for (const auto& f : n.flows) evaluate(f.rhs, x, u);
    for (const auto& r : n.entry) evaluate(r.value, x, u);
    for (const auto& r : n.entry_ranges) {
      evaluate(r.lo, x, u);
      evaluate(r.hi, x, u);
    }
    if (n.invariant) evaluate(*n.invariant, x, u);
    for (const auto& ev : n.events)
      if (ev.guard) evaluate(*ev.guard, x, u);
  }
}
}  // namespace

void run_one(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  ir::Program p;
  try {
    p = ir::read_ir_text(text, "fuzz.ir.json");
  } catch (const ir::IrFormatError&) {
    return;  // refused with a message: fine
  }
  const ir::Program again = ir::program_from_json(ir::to_json(p));
  if (!(again == p)) __builtin_trap();  // the writer and the reader disagree
  use(p);
}

}  // namespace mmca::fuzz
