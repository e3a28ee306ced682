#include "fuzz_target.hpp"

#include <string>

#include "mmca/compiler/compiler.hpp"
#include "mmca/dsl/diagnostics.hpp"
#include "mmca/ir/ir_json.hpp"

namespace mmca::fuzz {

void run_one(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  compiler::Options options;
  options.use_mmca_path = false;  // the environment plays no part
  compiler::CompileResult result = compiler::compile_source("fuzz.mmca", text, options);
  // Every renderer over whatever came out (ranges anywhere in the buffers, notes, extra).
  const std::string rendered = dsl::render_text(result.diagnostics, result.sources);
  const std::string json = dsl::render_json(result.diagnostics, result.sources).dump();
  const std::string sarif =
      dsl::render_sarif(result.diagnostics, result.sources, dsl::SarifTool{}).dump();
  if (result.program) {
    const std::string ir = ir::to_json(*result.program).dump();
    (void)ir;
  }
  (void)rendered;
  (void)json;
  (void)sarif;
}

}  // namespace mmca::fuzz
