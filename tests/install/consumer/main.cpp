// A consumer of the installed MMCA: declares a primitive type of its own (Countdown: fires Done
// after `Cycles` control cycles), implements it in C++, registers it, compiles a spec that uses
// it on the robot library's Puma560_XR4000 interface and runs it on the simulator. Prints
// "end T" with the engine time at which End was reached; exit 1 on any failure.
#include <cstdio>
#include <memory>

#include "mmca/compiler/compiler.hpp"
#include "mmca/runtime/engine.hpp"
#include "mmca/sim/register.hpp"

namespace {

const char* kSpec = R"(
INTERFACE = Puma560_XR4000;
INITNODE = Wait;
PRIMITIVE Countdown
  PARAM Cycles : INT IN [1, 1000];
  EVENT Done;
END
BEGIN
  NAME = Wait;
  TYPE = Countdown;
  Cycles = 25;
  TRANSITION[Done] = End;
END
)";

class Countdown : public mmca::runtime::Primitive {
 public:
  explicit Countdown(int cycles) : cycles_(cycles) {}
  void enter(const mmca::runtime::Context&) override { seen_ = 0; }
  void desired_state(const mmca::runtime::Context&, mmca::runtime::State&) override {}
  int jump(const mmca::runtime::Context&) override {
    return ++seen_ >= cycles_ ? 0 : mmca::runtime::kNoEvent;
  }

 private:
  int cycles_;
  int seen_ = 0;
};

}  // namespace

int main() {
  using namespace mmca;
  compiler::Options options;
  options.robot_lib_dir = CONSUMER_ROBOT_LIB;
  options.use_mmca_path = false;
  compiler::CompileResult r = compiler::compile_source("consumer.mmca", kSpec, options);
  if (!r.program) {
    std::fprintf(stderr, "%s", dsl::render_text(r.diagnostics, r.sources).c_str());
    return 1;
  }
  runtime::PrimitiveRegistry primitives;
  runtime::InterfaceRegistry interfaces;
  sim::register_sim(primitives, interfaces);
  primitives.add({"Countdown",
                  {{"Cycles", ir::ParamKind::Int, {}}},
                  {"Done"},
                  [](const runtime::BindContext& b) {
                    return std::make_unique<Countdown>(static_cast<int>(b.param("Cycles").number));
                  }});
  try {
    auto iface = interfaces.create("Puma560_XR4000", "sim");
    runtime::Engine engine(*iface);
    engine.add(std::make_shared<const ir::Program>(std::move(*r.program)), {}, primitives);
    const runtime::RunResult run = engine.run_for(5.0);
    const runtime::AutomatonStatus st = engine.status(0);
    std::printf("stop %s node %s end %.6f\n", runtime::stop_reason_name(run.reason),
                st.node_name.c_str(), st.last_event_t_s);
    return run.reason == runtime::StopReason::AllEnded && st.ended ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "consumer: %s\n", e.what());
    return 1;
  }
}
