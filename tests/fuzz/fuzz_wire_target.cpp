// The hardware protocol's decoder as a fuzz target (run_one of fuzz_target.hpp, so the libFuzzer
// entry fuzz_frontend.cpp and the replay driver replay_main.cpp serve it unchanged): decode any
// bytes; a message that decodes must re-encode to a message that decodes again to the same
// header and type. Any crash, sanitizer report or broken round trip is a bug.
#include <cstdlib>
#include <vector>

#include "fuzz_target.hpp"
#include "mmca/hardware/wire.hpp"

namespace mmca::fuzz {

void run_one(const std::uint8_t* data, std::size_t size) {
  namespace w = mmca::hardware::wire;
  static w::Message m, again;
  static std::vector<std::uint8_t> out(w::max_message_bytes());
  if (w::decode({data, size}, m) != w::DecodeError::Ok) return;
  std::size_t n = 0;
  switch (m.header.type) {
    case w::Type::Hello:
      n = w::encode(m.header, m.hello, out);
      break;
    case w::Type::Welcome:
      n = w::encode(m.header, m.welcome, out);
      break;
    case w::Type::Ack:
    case w::Type::Error:
      n = w::encode(m.header, m.ack, out);
      break;
    case w::Type::Cycle:
      n = w::encode(m.header, m.cycle, out);
      break;
    case w::Type::Sample:
      n = w::encode(m.header, m.sample, out);
      break;
    default:
      n = w::encode_empty(m.header, out);
  }
  if (n != size || w::decode({out.data(), n}, again) != w::DecodeError::Ok ||
      again.header.type != m.header.type || again.header.seq != m.header.seq)
    std::abort();
}

}  // namespace mmca::fuzz
