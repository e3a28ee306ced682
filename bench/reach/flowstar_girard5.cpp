// Girard (2005), the 5-D example: x' = A x + u, u(t) in [-0.01, 0.01]^5, x0 in [0.9, 1.1]^5,
// T = 5 (the inputs as Flow*'s time-varying interval uncertainties).
#include "flowstar_common.h"

int main() {
  Variables vars;
  std::vector<int> id;
  for (const char* n : {"x1", "x2", "x3", "x4", "x5"}) id.push_back(vars.declareVar(n));
  ODE<Real> ode({"-x1 - 4*x2 + [-0.01,0.01]", "4*x1 - x2 + [-0.01,0.01]",
                 "-3*x3 + x4 + [-0.01,0.01]", "-x3 - 3*x4 + [-0.01,0.01]", "-2*x5 + [-0.01,0.01]"},
                vars);
  std::vector<Interval> box(vars.size(), Interval(0.9, 1.1));
  run_flowstar("girard5", ode, vars, box, 5.0, 0.01, 4, {});
}
