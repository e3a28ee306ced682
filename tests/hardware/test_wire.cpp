// The wire format against its documented byte layout (docs/hardware.md), computed here by hand,
// and the decoder's rejection of every kind of bad message.
#include <catch2/catch.hpp>

#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <vector>

#include "mmca/hardware/wire.hpp"

using namespace mmca::hardware::wire;

namespace {
std::vector<std::uint8_t> buffer() {
  return std::vector<std::uint8_t>(max_message_bytes() + 64);
}

std::uint64_t le_at(const std::vector<std::uint8_t>& b, std::size_t off, int n) {
  std::uint64_t v = 0;
  for (int i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(b[off + i]) << (8 * i);
  return v;
}

std::span<const std::uint8_t> view(const std::vector<std::uint8_t>& b, std::size_t n) {
  return {b.data(), n};
}

Cycle sample_cycle() {
  Cycle c;
  c.t_ns = 30'000'000;
  c.t_cmd_ns = 20'000'000;
  c.cmd_mask = 0b11;
  for (int ch = 0; ch < 2; ++ch)
    for (int i = 0; i < 6; ++i) c.values[ch][i] = 0.1 * (ch * 6 + i) - 0.25;
  return c;
}
}  // namespace

TEST_CASE("wire: payload sizes are those of the documented field table", "[wire]") {
  // Hello: rate f64, watchdog u32, has_cert u8, 3 pad, sha256 32, interface 32.
  CHECK(payload_bytes(Type::Hello) == 8 + 4 + 1 + 3 + 32 + 32);
  // Welcome: session, watchdog, max rate, two names of 32, 4 counts/pad, 16 channels of
  // (16 + 4 + 8), 24 probe names of 16.
  CHECK(payload_bytes(Type::Welcome) == 4 + 4 + 8 + 64 + 4 + 16 * 28 + 24 * 16);
  CHECK(payload_bytes(Type::Ack) == 72);
  CHECK(payload_bytes(Type::Error) == 72);
  CHECK(payload_bytes(Type::Cycle) == 8 + 8 + 4 + 4 + 8 * 16 * 8);
  CHECK(payload_bytes(Type::Sample) == 8 + 4 + 4 + 8 * 8 + 8 * 16 * 8 + 24 * 8 + 8);
  CHECK(payload_bytes(Type::Activate) == 0);
  CHECK(max_message_bytes() == 24 + payload_bytes(Type::Sample));
}

TEST_CASE("wire: a Cycle's bytes sit at the documented offsets, little-endian", "[wire]") {
  auto b = buffer();
  Header h;
  h.session = 0xA1B2C3D4u;
  h.seq = 0x0102030405060708ull;
  const Cycle c = sample_cycle();
  const std::size_t n = encode(h, c, b);
  REQUIRE(n == 24 + 1048);
  CHECK(std::memcmp(b.data(), "MMCA", 4) == 0);
  CHECK(le_at(b, 4, 2) == 1);  // version
  CHECK(b[6] == 5);            // Cycle
  CHECK(b[7] == 0);            // flags
  CHECK(le_at(b, 8, 4) == 0xA1B2C3D4u);
  CHECK(le_at(b, 12, 4) == 1048);
  CHECK(le_at(b, 16, 8) == 0x0102030405060708ull);
  CHECK(le_at(b, 24, 8) == 30'000'000u);
  CHECK(le_at(b, 32, 8) == 20'000'000u);
  CHECK(le_at(b, 40, 4) == 0b11);
  // values[1][4] at 48 + (1*16 + 4) * 8, as the IEEE-754 bits of the double.
  CHECK(le_at(b, 48 + 20 * 8, 8) == std::bit_cast<std::uint64_t>(c.values[1][4]));

  Message m;
  REQUIRE(decode(view(b, n), m) == DecodeError::Ok);
  CHECK(m.header.type == Type::Cycle);
  CHECK(m.header.seq == h.seq);
  CHECK(m.cycle.values == c.values);
  CHECK(m.cycle.cmd_mask == c.cmd_mask);
}

TEST_CASE("wire: Welcome and Sample round-trip field by field", "[wire]") {
  auto b = buffer();
  Welcome w;
  w.session = 7;
  w.watchdog_cycles = 20;
  w.max_rate_hz = 1000.0;
  set_name(w.interface, "Puma560_XR4000");
  set_name(w.driver, "sim");
  w.n_command = 2;
  w.n_sensors = 1;
  w.n_probes = 1;
  set_name(w.command[0].name, "arm");
  w.command[0].size = 6;
  set_name(w.command[1].name, "platform");
  w.command[1].size = 3;
  w.command[1].rate_hz = 10.0;
  set_name(w.sensors[0].name, "arm");
  w.sensors[0].size = 6;
  set_name(w.probes[0], "ee_x");
  Message m;
  REQUIRE(decode(view(b, encode({}, w, b)), m) == DecodeError::Ok);
  CHECK(std::string(m.welcome.interface.data()) == "Puma560_XR4000");
  CHECK(std::string(m.welcome.command[1].name.data()) == "platform");
  CHECK(m.welcome.command[1].rate_hz == 10.0);
  CHECK(std::string(m.welcome.probes[0].data()) == "ee_x");

  Sample s;
  s.t_ns = 5;
  s.state = SessionState::Held;
  s.answered = 1;
  s.updated_mask = 0b101;
  s.stamps[2] = 0.25;
  s.values[2][1] = -3.5;
  s.probes[23] = 42.0;
  s.dropped = 9;
  REQUIRE(decode(view(b, encode({}, s, b)), m) == DecodeError::Ok);
  CHECK(m.sample.state == SessionState::Held);
  CHECK(m.sample.values[2][1] == -3.5);
  CHECK(m.sample.probes[23] == 42.0);
  CHECK(m.sample.dropped == 9);
}

TEST_CASE("wire: malformed messages are rejected with their reason", "[wire]") {
  auto b = buffer();
  const std::size_t n = encode({}, sample_cycle(), b);
  Message m;
  SECTION("short, long and empty") {
    CHECK(decode(view(b, 0), m) == DecodeError::TooShort);
    CHECK(decode(view(b, 23), m) == DecodeError::TooShort);
    CHECK(decode(view(b, n - 1), m) == DecodeError::BadLength);
    CHECK(decode(view(b, n + 1), m) == DecodeError::BadLength);
    std::vector<std::uint8_t> big(max_message_bytes() + 1, 0);
    CHECK(decode(big, m) == DecodeError::Oversized);
  }
  SECTION("header fields") {
    auto c = b;
    c[0] ^= 1;
    CHECK(decode(view(c, n), m) == DecodeError::BadMagic);
    c = b;
    c[4] = 2;
    CHECK(decode(view(c, n), m) == DecodeError::BadVersion);
    c = b;
    c[6] = 0;
    CHECK(decode(view(c, n), m) == DecodeError::UnknownType);
    c[6] = 10;
    CHECK(decode(view(c, n), m) == DecodeError::UnknownType);
    c = b;
    c[6] = static_cast<std::uint8_t>(Type::Sample);  // right length field for another type
    CHECK(decode(view(c, n), m) == DecodeError::BadLength);
    c = b;
    c[7] = 1;
    CHECK(decode(view(c, n), m) == DecodeError::BadField);
  }
  SECTION("payload fields") {
    Cycle c = sample_cycle();
    c.values[1][0] = std::numeric_limits<double>::quiet_NaN();
    CHECK(decode(view(b, encode({}, c, b)), m) == DecodeError::NonFinite);
    c = sample_cycle();
    c.values[5][0] = std::numeric_limits<double>::infinity();  // channel not in the mask
    CHECK(decode(view(b, encode({}, c, b)), m) == DecodeError::Ok);
    c.cmd_mask = 1u << 8;
    CHECK(decode(view(b, encode({}, c, b)), m) == DecodeError::BadField);
    c = sample_cycle();
    c.t_cmd_ns = c.t_ns + 1;  // a command from the future
    CHECK(decode(view(b, encode({}, c, b)), m) == DecodeError::BadField);
    Hello h;
    h.rate_hz = 0.0;
    CHECK(decode(view(b, encode({}, h, b)), m) == DecodeError::BadField);
    h.rate_hz = 100.0;
    h.interface.fill('x');  // no terminating NUL
    CHECK(decode(view(b, encode({}, h, b)), m) == DecodeError::BadField);
  }
}

TEST_CASE("wire: every single-bit flip of magic, version, type, flags or length is caught",
          "[wire]") {
  auto b = buffer();
  const std::size_t n = encode({}, sample_cycle(), b);
  Message m;
  for (std::size_t byte : {0, 1, 2, 3, 4, 5, 6, 7, 12, 13, 14, 15}) {
    for (int bit = 0; bit < 8; ++bit) {
      auto c = b;
      c[byte] ^= static_cast<std::uint8_t>(1u << bit);
      INFO("byte " << byte << " bit " << bit);
      CHECK(decode(view(c, n), m) != DecodeError::Ok);
    }
  }
  // The mask's high bits (channels 8..31 do not exist).
  for (int bit = 8; bit < 32; ++bit) {
    auto c = b;
    c[40 + bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
    CHECK(decode(view(c, n), m) == DecodeError::BadField);
  }
}

TEST_CASE("wire: the fuzz corpus, written byte by byte with Python's struct, decodes", "[wire]") {
  // tests/fuzz/corpus_wire/*.bin were packed from the documented table by another program: an
  // independent check of the layout (and valid seeds for the fuzzer).
  const std::string dir = std::string(MMCA_SOURCE_DIR) + "/tests/fuzz/corpus_wire/";
  auto load = [&](const char* f) {
    std::ifstream in(dir + f, std::ios::binary);
    return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), {});
  };
  Message m;
  for (const char* f : {"hello.bin", "welcome.bin", "ack.bin", "cycle.bin", "sample.bin",
                        "activate.bin", "deactivate.bin", "hold.bin", "error.bin"}) {
    INFO(f);
    const auto b = load(f);
    REQUIRE_FALSE(b.empty());
    CHECK(decode(b, m) == DecodeError::Ok);
  }
  REQUIRE(decode(load("welcome.bin"), m) == DecodeError::Ok);
  CHECK(m.welcome.session == 7);
  CHECK(m.welcome.n_sensors == 3);
  CHECK(std::string(m.welcome.sensors[2].name.data()) == "base_cmd");
  CHECK(m.welcome.command[1].rate_hz == 10.0);
  REQUIRE(decode(load("cycle.bin"), m) == DecodeError::Ok);
  CHECK(m.cycle.values[1][2] == 0.1 * 18);  // value i = 0.1 i, row-major 16 per channel
  CHECK(m.cycle.cmd_mask == 3);
  REQUIRE(decode(load("sample.bin"), m) == DecodeError::Ok);
  CHECK(m.sample.stamps[3] == 0.01 * 3);
  CHECK(m.sample.updated_mask == 7);
}
