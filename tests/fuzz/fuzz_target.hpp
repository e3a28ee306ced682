// The front-end fuzz target shared by the libFuzzer executable and the replay driver: compile
// one input as a spec (against the robot library, so INTERFACE lookups resolve) and render its
// diagnostics in every format. Any crash, sanitizer report, escaping exception or hang is a bug.
#pragma once

#include <cstddef>
#include <cstdint>

namespace mmca::fuzz {
void run_one(const std::uint8_t* data, std::size_t size);
}
