// libFuzzer entry point for the front end (built with -DMMCA_FUZZ=ON and clang, preset `fuzz`):
//   build-fuzz/bin/fuzz_frontend tests/fuzz/corpus -dict=tests/fuzz/mmca.dict -max_total_time=60
#include "fuzz_target.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  mmca::fuzz::run_one(data, size);
  return 0;
}
