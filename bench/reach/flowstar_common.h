// Shared by the Flow* model programs of bench/reach (built by flowstar.sh against Flow*'s
// flowstar-toolbox): run one ODE reachability and print
//   flowstar <model> <seconds> <flowpipes> <width of x0's final bound> <verdict>
#include <cstdio>
#include <ctime>
#include <string>
#include <vector>

#include "Continuous.h"

using namespace flowstar;

inline void run_flowstar(const char* name, ODE<Real>& ode, Variables& vars,
                         const std::vector<Interval>& box, double horizon, double step,
                         unsigned order, const std::vector<Constraint>& safe) {
  Computational_Setting setting(vars);
  setting.setFixedStepsize(step, order);
  setting.printOff();
  Flowpipe initial(box);
  Result_of_Reachability result;
  Symbolic_Remainder sr(initial, 100);
  const std::clock_t begin = std::clock();
  ode.reach(result, initial, horizon, setting, safe, sr);
  const double seconds = double(std::clock() - begin) / CLOCKS_PER_SEC;
  std::vector<Interval> end;
  result.fp_end_of_time.intEval(end, setting.tm_setting.order, setting.tm_setting.cutoff_threshold);
  const char* verdict = !result.isCompleted() ? "incomplete"
                        : result.isSafe()     ? "safe"
                        : result.isUnsafe()   ? "unsafe"
                                              : "unknown";
  std::printf("flowstar %s %.6f %zu %.6g %s\n", name, seconds, result.flowpipes.size(),
              end.empty() ? -1.0 : end[0].width(), verdict);
}
