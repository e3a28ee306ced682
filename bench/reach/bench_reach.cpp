// bench_reach [FLOWSTAR_SRC [WORK_DIR]]: one table, one run. Per model: mmca reach's CPU time,
// flowpipe segments, the width of the first variable's bound over the last segment, and the
// verdict; with FLOWSTAR_SRC, bench/reach/flowstar.sh builds Flow* and runs the same models
// (flowstar_*.cpp) and its line is printed next to mmca's.
#include <array>
#include <cstdio>
#include <ctime>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "mmca/analysis/reach/reach.hpp"
#include "mmca/compiler/compiler.hpp"

using namespace mmca;
using namespace mmca::analysis::reach;

namespace {

const std::string kHead =
    "INTERFACE Sim\n  CHANNEL s[1] : 1 RATE 100 Hz;\nEND\nINTERFACE = Sim;\nINITNODE = A;\n";

std::string girard5() {
  return kHead +
         "PRIMITIVE P\n  PARAM One : 1/s = 1;\n"
         "  VAR x1 : 1; VAR x2 : 1; VAR x3 : 1; VAR x4 : 1; VAR x5 : 1;\n"
         "  INPUT u1 : 1 IN [-0.01, 0.01]; INPUT u2 : 1 IN [-0.01, 0.01];\n"
         "  INPUT u3 : 1 IN [-0.01, 0.01]; INPUT u4 : 1 IN [-0.01, 0.01];\n"
         "  INPUT u5 : 1 IN [-0.01, 0.01];\n"
         "  FLOW x1' = One*(-x1 - 4*x2 + u1);  FLOW x2' = One*(4*x1 - x2 + u2);\n"
         "  FLOW x3' = One*(-3*x3 + x4 + u3);  FLOW x4' = One*(-x3 - 3*x4 + u4);\n"
         "  FLOW x5' = One*(-2*x5 + u5);\nEND\nBEGIN NAME = A; TYPE = P; END\nVERIFY\n"
         "  INIT x1 IN [0.9, 1.1]; INIT x2 IN [0.9, 1.1]; INIT x3 IN [0.9, 1.1];\n"
         "  INIT x4 IN [0.9, 1.1]; INIT x5 IN [0.9, 1.1]; HORIZON = 5 s;\nEND\n";
}

std::string linear20() {
  std::ostringstream o;
  o << kHead << "PRIMITIVE P\n  PARAM One : 1/s = 1;\n";
  for (int k = 1; k <= 10; ++k) o << "  VAR x" << k << " : 1; VAR y" << k << " : 1;\n";
  for (int k = 1; k <= 10; ++k)
    o << "  FLOW x" << k << "' = One*(-" << 0.1 * k << "*x" << k << " + " << k << "*y" << k
      << ");  FLOW y" << k << "' = One*(-" << k << "*x" << k << " - " << 0.1 * k << "*y" << k
      << ");\n";
  o << "END\nBEGIN NAME = A; TYPE = P; END\nVERIFY\n";
  for (int k = 1; k <= 10; ++k)
    o << "  INIT x" << k << " IN [0.9, 1.1]; INIT y" << k << " IN [0.9, 1.1];\n";
  o << "  HORIZON = 5 s;\nEND\n";
  return o.str();
}

std::string vanderpol() {
  return kHead +
         "PRIMITIVE Osc\n  PARAM One : 1/s = 1;\n  VAR x : 1;  VAR y : 1;\n"
         "  FLOW x' = One*y;  FLOW y' = One*((1 - x^2)*y - x);\nEND\n"
         "BEGIN NAME = A; TYPE = Osc; END\nVERIFY INIT x IN [1.25, 1.55]; INIT y IN [2.35, "
         "2.45]; HORIZON = 7 s; SAFE y < 2.75; END\n";
}

std::string ball() {
  return "INTERFACE Sim\n  CHANNEL s[1] : m RATE 1000 Hz;\nEND\nINTERFACE = Sim;\n"
         "INITNODE = Fall;\nPRIMITIVE Drop\n  VAR x : m;  VAR v : m/s;\n"
         "  FLOW x' = v;  FLOW v' = -9.81 m/s^2;\n  EVENT Bounce WHEN x <= 0 m AND v < 0 "
         "m/s;\nEND\n"
         "PRIMITIVE Ball\n  VAR x : m;  VAR v : m/s;\n  FLOW x' = v;  FLOW v' = -9.81 m/s^2;\n"
         "  ENTRY v = -0.75 * v;\n  EVENT Bounce WHEN x <= 0 m AND v < 0 m/s;\nEND\n"
         "BEGIN NAME = Fall; TYPE = Drop; TRANSITION[Bounce] = Up; END\n"
         "BEGIN NAME = Up; TYPE = Ball; TRANSITION[Bounce] = Up; END\n"
         "VERIFY INIT x IN [10, 10.2]; INIT v = 0; HORIZON = 4 s; SAFE v < 10.7; END\n";
}

struct Row {
  double seconds = 0;
  long segments = 0;
  double width = 0;
  std::string verdict;
};

Row run_mmca(const std::string& text, double step) {
  compiler::CompileResult c = compiler::compile_source("bench.mmca", text);
  if (!c.program) {
    std::fprintf(stderr, "bench_reach: a model does not compile\n");
    std::exit(2);
  }
  ReachSettings s;
  s.step_s = step;
  const std::clock_t t0 = std::clock();
  const ReachResult r = analyze(*c.program, s, true);
  Row row;
  row.seconds = double(std::clock() - t0) / CLOCKS_PER_SEC;
  row.segments = r.total_segments;
  // the last segment of the exploration that reached the horizon
  double t_last = -1;
  const auto n = static_cast<Eigen::Index>(c.program->variables.size());
  for (const Segment& seg : r.segments)
    if (seg.box.hi()[n] >= t_last) {
      t_last = seg.box.hi()[n];
      row.width = seg.box.hi()[0] - seg.box.lo()[0];
    }
  row.verdict = r.properties.empty() ? (r.complete ? "complete" : "incomplete")
                                     : verdict_name(r.properties[0].verdict);
  return row;
}

std::map<std::string, Row> run_flowstar(const std::string& src, const std::string& work) {
  std::map<std::string, Row> out;
  const std::string cmd =
      std::string(MMCA_SOURCE_DIR) + "/bench/reach/flowstar.sh '" + src + "' '" + work + "'";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return out;
  std::array<char, 512> buf{};
  while (std::fgets(buf.data(), buf.size(), p)) {
    char name[64], verdict[32];
    Row r;
    if (std::sscanf(buf.data(), "flowstar %63s %lf %ld %lf %31s", name, &r.seconds, &r.segments,
                    &r.width, verdict) == 5) {
      r.verdict = verdict;
      out[name] = r;
    }
  }
  pclose(p);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  struct Model {
    const char* name;
    std::string spec;
    double step;
  };
  const std::vector<Model> models = {{"ball", ball(), 0.0005},
                                     {"vanderpol", vanderpol(), 0.005},
                                     {"girard5", girard5(), 0.01},
                                     {"linear20", linear20(), 0.005}};
  std::map<std::string, Row> fs;
  if (argc > 1) fs = run_flowstar(argv[1], argc > 2 ? argv[2] : "/tmp/mmca-flowstar");
  std::printf("%-10s | %9s %8s %11s %-8s | %9s %8s %11s %-10s | %7s\n", "model", "mmca s",
              "segments", "width(x0)", "verdict", "Flow* s", "flowpipe", "width(x0)", "verdict",
              "speedup");
  for (const Model& m : models) {
    const Row r = run_mmca(m.spec, m.step);
    std::printf("%-10s | %9.3f %8ld %11.4g %-8s |", m.name, r.seconds, r.segments, r.width,
                r.verdict.c_str());
    const auto f = fs.find(m.name);
    if (f == fs.end())
      std::printf(" %9s %8s %11s %-10s | %7s\n", "-", "-", "-", "-", "-");
    else
      std::printf(" %9.3f %8ld %11.4g %-10s | %6.1fx\n", f->second.seconds, f->second.segments,
                  f->second.width, f->second.verdict.c_str(), f->second.seconds / r.seconds);
  }
  return 0;
}
