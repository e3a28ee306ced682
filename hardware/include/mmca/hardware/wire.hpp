// The hardware protocol's wire format: versioned, fixed-layout, little-endian messages between
// the engine's network backend (client) and `mmca hw-server` (docs/hardware.md has the table).
//
// Every message is a 24-byte header followed by the payload of its type, whose size is fixed by
// the type: a message whose length, magic, version, type or fields do not check out is rejected
// by decode() with the reason, and the server drops and counts it (it never executes it). This
// file depends on nothing but the standard library, so the fuzz target can compile it alone.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace mmca::hardware::wire {

inline constexpr std::uint32_t kMagic = 0x41434D4Du;  // "MMCA" in little-endian byte order
inline constexpr std::uint16_t kVersion = 1;
inline constexpr int kMaxChannels = 8;      // = runtime::kMaxChannels
inline constexpr int kMaxChannelSize = 16;  // = runtime::kMaxChannelSize
inline constexpr int kMaxProbes = 24;
inline constexpr int kNameBytes = 16;  // channel and probe names, NUL-padded
inline constexpr int kLongNameBytes = 32;
inline constexpr int kTextBytes = 64;
inline constexpr std::size_t kHeaderBytes = 24;

enum class Type : std::uint8_t {
  Hello = 1,       // C->S: open a session (protocol version in the header)
  Welcome = 2,     // S->C: the session id and the driver's channel layout
  Activate = 3,    // C->S: (re-)activate the driver; required after a hold
  Ack = 4,         // S->C: reply to Activate, Deactivate, Hold
  Cycle = 5,       // C->S: the last command (if any) and a request for the sample at t
  Sample = 6,      // S->C: the measured state at t (or the reason there is none)
  Deactivate = 7,  // C->S: end the session (the driver is deactivated)
  Hold = 8,        // C->S: the client's safe stop: hold the robot now
  Error = 9,       // S->C: a refused request (version, session, certificate, busy, ...)
};

/// The server's state of a session, in Ack and Sample.
enum class SessionState : std::uint8_t { Inactive = 0, Active = 1, Held = 2 };

struct Header {
  std::uint32_t magic = kMagic;
  std::uint16_t version = kVersion;
  Type type = Type::Hello;
  std::uint8_t flags = 0;  // must be 0 in version 1
  std::uint32_t session = 0;
  std::uint32_t payload_bytes = 0;
  std::uint64_t seq = 0;  // client: strictly increasing per session; server: echoes the request
};

using Name = std::array<char, kNameBytes>;
using LongName = std::array<char, kLongNameBytes>;
using Text = std::array<char, kTextBytes>;
using Values = std::array<std::array<double, kMaxChannelSize>, kMaxChannels>;

struct Hello {
  double rate_hz = 0.0;               // the client's control rate (> 0): the watchdog's cycle
  std::uint32_t watchdog_cycles = 0;  // 0: the server's setting
  std::uint8_t has_certificate = 0;
  std::array<std::uint8_t, 32> ir_sha256{};  // the certificate's IR hash (has_certificate)
  LongName interface {};                     // the interface the client's program names
};

struct Channel {
  Name name{};
  std::uint32_t size = 0;
  double rate_hz = 0.0;
};

struct Welcome {
  std::uint32_t session = 0;
  std::uint32_t watchdog_cycles = 0;
  double max_rate_hz = 0.0;  // the driver's rate limit (0: none)
  LongName interface {};
  LongName driver{};
  std::uint8_t n_command = 0, n_sensors = 0, n_probes = 0;
  std::array<Channel, kMaxChannels> command{};
  std::array<Channel, kMaxChannels> sensors{};
  std::array<Name, kMaxProbes> probes{};
};

struct Ack {
  SessionState state = SessionState::Inactive;
  std::uint32_t code = 0;  // Error: an ErrorCode
  Text text{};             // NUL-padded reason
};

enum class ErrorCode : std::uint32_t {
  None = 0,
  VersionMismatch = 1,
  NoSession = 2,
  Busy = 3,
  CertificateRequired = 4,
  CertificateUnknown = 5,
  InterfaceMismatch = 6,
  RateTooHigh = 7,
  BadCommand = 8,
  DriverFailed = 9,
};

struct Cycle {
  std::int64_t t_ns = 0;       // sample wanted at this engine time
  std::int64_t t_cmd_ns = 0;   // engine time of the command (cmd_mask != 0)
  std::uint32_t cmd_mask = 0;  // bit c: command channel c was updated
  Values values{};             // the command, channel by channel
};

struct Sample {
  std::int64_t t_ns = 0;
  SessionState state = SessionState::Inactive;  // Active: the sample is valid
  std::uint8_t answered = 0;                    // the driver's read() returned true
  std::uint32_t updated_mask = 0;
  std::array<double, kMaxChannels> stamps{};
  Values values{};
  std::array<double, kMaxProbes> probes{};
  std::uint64_t dropped = 0;  // messages the server dropped in this session so far
};

/// Payload sizes (bytes), fixed per type.
std::size_t payload_bytes(Type type);
/// Largest message of the protocol (header + largest payload); larger ones are oversized.
std::size_t max_message_bytes();

enum class DecodeError : std::uint8_t {
  Ok,
  TooShort,   // shorter than the header
  Oversized,  // longer than max_message_bytes()
  BadMagic,
  BadVersion,  // the header's version is not kVersion (only Hello gets an answer)
  UnknownType,
  BadLength,  // payload_bytes or the message length disagrees with the type
  BadField,   // flags, counts, sizes, masks or names out of range
  NonFinite,  // a NaN or infinity where a number is required
};
const char* decode_error_name(DecodeError e);

/// A decoded message: the header and the payload of header.type (the other members untouched).
struct Message {
  Header header;
  Hello hello;
  Welcome welcome;
  Ack ack;
  Cycle cycle;
  Sample sample;
};

/// Decodes and validates `bytes`. Never allocates, never reads past the span.
DecodeError decode(std::span<const std::uint8_t> bytes, Message& out);
/// Header only (for the version of a Hello whose payload cannot be trusted).
DecodeError decode_header(std::span<const std::uint8_t> bytes, Header& out);

// Encoders: write header + payload into `out` (at least max_message_bytes() long) and return the
// number of bytes. header.type and header.payload_bytes are set by the encoder.
std::size_t encode(Header h, const Hello& p, std::span<std::uint8_t> out);
std::size_t encode(Header h, const Welcome& p, std::span<std::uint8_t> out);
std::size_t encode(Header h, const Ack& p, std::span<std::uint8_t> out);  // Ack or Error: h.type
std::size_t encode(Header h, const Cycle& p, std::span<std::uint8_t> out);
std::size_t encode(Header h, const Sample& p, std::span<std::uint8_t> out);
/// Activate, Deactivate, Hold: no payload.
std::size_t encode_empty(Header h, std::span<std::uint8_t> out);

/// Copies `s` NUL-padded into a fixed name field (truncated to fit with a final NUL).
template <std::size_t N>
void set_name(std::array<char, N>& field, const char* s) {
  field.fill('\0');
  for (std::size_t i = 0; i + 1 < N && s[i] != '\0'; ++i) field[i] = s[i];
}
/// Length of a NUL-padded field (N when unterminated: decode rejects that).
template <std::size_t N>
std::size_t name_length(const std::array<char, N>& field) {
  std::size_t n = 0;
  while (n < N && field[n] != '\0') ++n;
  return n;
}

}  // namespace mmca::hardware::wire
