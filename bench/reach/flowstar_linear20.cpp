// A 20-D linear system: 10 damped rotations x' = -a x + b y, y' = -b x - a y (a = 0.1 k,
// b = k), x0 in [0.9, 1.1]^20, T = 5.
#include "flowstar_common.h"

int main() {
  Variables vars;
  std::vector<std::string> f;
  for (int k = 1; k <= 10; ++k) {
    vars.declareVar("x" + std::to_string(k));
    vars.declareVar("y" + std::to_string(k));
  }
  for (int k = 1; k <= 10; ++k) {
    const std::string a = std::to_string(0.1 * k), b = std::to_string(k);
    const std::string x = "x" + std::to_string(k), y = "y" + std::to_string(k);
    f.push_back("-" + a + "*" + x + " + " + b + "*" + y);
    f.push_back("-" + b + "*" + x + " - " + a + "*" + y);
  }
  ODE<Real> ode(f, vars);
  std::vector<Interval> box(vars.size(), Interval(0.9, 1.1));
  run_flowstar("linear20", ode, vars, box, 5.0, 0.01, 4, {});
}
