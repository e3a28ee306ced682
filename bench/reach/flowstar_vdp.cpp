// Van der Pol, mu = 1: x0 in [1.25, 1.55], y0 in [2.35, 2.45], T = 7, safe y <= 2.75.
#include "flowstar_common.h"

int main() {
  Variables vars;
  const int x = vars.declareVar("x"), y = vars.declareVar("y"), t = vars.declareVar("t");
  ODE<Real> ode({"y", "(1 - x^2) * y - x", "1"}, vars);
  std::vector<Interval> box(vars.size());
  box[x] = Interval(1.25, 1.55);
  box[y] = Interval(2.35, 2.45);
  box[t] = Interval(0);
  run_flowstar("vanderpol", ode, vars, box, 7.0, 0.01, 5, {Constraint("y - 2.75", vars)});
}
