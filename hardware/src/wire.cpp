// Byte-exact little-endian (de)serialization of the protocol messages: every field is written
// explicitly, so the layout does not depend on the compiler's struct padding or the host's byte
// order, and every read is bounds-checked by the length test done before it.
#include "mmca/hardware/wire.hpp"

#include <bit>
#include <cmath>
#include <cstring>

namespace mmca::hardware::wire {
namespace {

// Payload sizes, field by field (see docs/hardware.md).
constexpr std::size_t kHelloBytes = 8 + 4 + 1 + 3 + 32 + kLongNameBytes;
constexpr std::size_t kChannelBytes = kNameBytes + 4 + 8;
constexpr std::size_t kWelcomeBytes =
    4 + 4 + 8 + 2 * kLongNameBytes + 4 + 2 * kMaxChannels * kChannelBytes + kMaxProbes * kNameBytes;
constexpr std::size_t kAckBytes = 1 + 3 + 4 + kTextBytes;
constexpr std::size_t kValuesBytes = kMaxChannels * kMaxChannelSize * 8;
constexpr std::size_t kCycleBytes = 8 + 8 + 4 + 4 + kValuesBytes;
constexpr std::size_t kSampleBytes =
    8 + 1 + 1 + 2 + 4 + kMaxChannels * 8 + kValuesBytes + kMaxProbes * 8 + 8;

class Writer {
 public:
  explicit Writer(std::span<std::uint8_t> out) : out_(out) {}
  void u8(std::uint8_t v) { out_[pos_++] = v; }
  void u16(std::uint16_t v) { le(v, 2); }
  void u32(std::uint32_t v) { le(v, 4); }
  void u64(std::uint64_t v) { le(v, 8); }
  void i64(std::int64_t v) { le(static_cast<std::uint64_t>(v), 8); }
  void f64(double v) { le(std::bit_cast<std::uint64_t>(v), 8); }
  void zeros(std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) out_[pos_++] = 0;
  }
  template <std::size_t N>
  void chars(const std::array<char, N>& a) {
    for (char c : a) out_[pos_++] = static_cast<std::uint8_t>(c);
  }
  void values(const Values& v) {
    for (const auto& row : v)
      for (double x : row) f64(x);
  }
  std::size_t pos() const { return pos_; }

 private:
  void le(std::uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) out_[pos_++] = static_cast<std::uint8_t>(v >> (8 * i));
  }
  std::span<std::uint8_t> out_;
  std::size_t pos_ = 0;
};

class Reader {
 public:
  explicit Reader(std::span<const std::uint8_t> in) : in_(in) {}
  std::uint8_t u8() { return in_[pos_++]; }
  std::uint16_t u16() { return static_cast<std::uint16_t>(le(2)); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(le(4)); }
  std::uint64_t u64() { return le(8); }
  std::int64_t i64() { return static_cast<std::int64_t>(le(8)); }
  double f64() { return std::bit_cast<double>(le(8)); }
  void skip(std::size_t n) { pos_ += n; }
  template <std::size_t N>
  void chars(std::array<char, N>& a) {
    for (char& c : a) c = static_cast<char>(in_[pos_++]);
  }
  void values(Values& v) {
    for (auto& row : v)
      for (double& x : row) x = f64();
  }

 private:
  std::uint64_t le(int bytes) {
    std::uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) v |= static_cast<std::uint64_t>(in_[pos_++]) << (8 * i);
    return v;
  }
  std::span<const std::uint8_t> in_;
  std::size_t pos_ = 0;
};

void put_header(Writer& w, const Header& h) {
  w.u32(h.magic);
  w.u16(h.version);
  w.u8(static_cast<std::uint8_t>(h.type));
  w.u8(h.flags);
  w.u32(h.session);
  w.u32(h.payload_bytes);
  w.u64(h.seq);
}

// A name field is valid when it is NUL-terminated and printable before the NUL.
template <std::size_t N>
bool valid_name(const std::array<char, N>& a) {
  const std::size_t n = name_length(a);
  if (n == N) return false;
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = static_cast<unsigned char>(a[i]);
    if (c < 0x20 || c > 0x7e) return false;
  }
  return true;
}

bool finite(double v) {
  return std::isfinite(v);
}

bool valid_state(std::uint8_t s) {
  return s <= static_cast<std::uint8_t>(SessionState::Held);
}

DecodeError read_hello(Reader& r, Hello& p) {
  p.rate_hz = r.f64();
  p.watchdog_cycles = r.u32();
  p.has_certificate = r.u8();
  r.skip(3);
  for (auto& b : p.ir_sha256) b = r.u8();
  r.chars(p.interface);
  if (!finite(p.rate_hz)) return DecodeError::NonFinite;
  if (!(p.rate_hz > 0.0) || p.has_certificate > 1 || !valid_name(p.interface))
    return DecodeError::BadField;
  return DecodeError::Ok;
}

DecodeError read_channels(Reader& r, std::array<Channel, kMaxChannels>& cs, int count) {
  DecodeError e = DecodeError::Ok;
  for (int i = 0; i < kMaxChannels; ++i) {
    Channel& c = cs[static_cast<std::size_t>(i)];
    r.chars(c.name);
    c.size = r.u32();
    c.rate_hz = r.f64();
    if (e != DecodeError::Ok || i >= count) continue;
    if (!finite(c.rate_hz))
      e = DecodeError::NonFinite;
    else if (!valid_name(c.name) || name_length(c.name) == 0 || c.size < 1 ||
             c.size > static_cast<std::uint32_t>(kMaxChannelSize) || c.rate_hz < 0.0)
      e = DecodeError::BadField;
  }
  return e;
}

DecodeError read_welcome(Reader& r, Welcome& p) {
  p.session = r.u32();
  p.watchdog_cycles = r.u32();
  p.max_rate_hz = r.f64();
  r.chars(p.interface);
  r.chars(p.driver);
  p.n_command = r.u8();
  p.n_sensors = r.u8();
  p.n_probes = r.u8();
  r.skip(1);
  if (p.n_command > kMaxChannels || p.n_sensors > kMaxChannels || p.n_probes > kMaxProbes)
    return DecodeError::BadField;
  const DecodeError ec = read_channels(r, p.command, p.n_command);
  const DecodeError es = read_channels(r, p.sensors, p.n_sensors);
  for (auto& n : p.probes) r.chars(n);
  if (ec != DecodeError::Ok) return ec;
  if (es != DecodeError::Ok) return es;
  if (!finite(p.max_rate_hz)) return DecodeError::NonFinite;
  if (p.max_rate_hz < 0.0 || !valid_name(p.interface) || !valid_name(p.driver))
    return DecodeError::BadField;
  for (int i = 0; i < p.n_probes; ++i)
    if (!valid_name(p.probes[static_cast<std::size_t>(i)])) return DecodeError::BadField;
  return DecodeError::Ok;
}

DecodeError read_ack(Reader& r, Ack& p) {
  const std::uint8_t s = r.u8();
  r.skip(3);
  p.code = r.u32();
  r.chars(p.text);
  if (!valid_state(s) || !valid_name(p.text)) return DecodeError::BadField;
  p.state = static_cast<SessionState>(s);
  return DecodeError::Ok;
}

bool mask_ok(std::uint32_t mask) {
  return (mask >> kMaxChannels) == 0;
}

// Values of the channels named by `mask` must be finite (the others are not looked at).
bool values_finite(const Values& v, std::uint32_t mask) {
  for (int c = 0; c < kMaxChannels; ++c) {
    if ((mask >> c & 1u) == 0) continue;
    for (double x : v[static_cast<std::size_t>(c)])
      if (!finite(x)) return false;
  }
  return true;
}

DecodeError read_cycle(Reader& r, Cycle& p) {
  p.t_ns = r.i64();
  p.t_cmd_ns = r.i64();
  p.cmd_mask = r.u32();
  const std::uint32_t pad = r.u32();
  r.values(p.values);
  if (pad != 0 || !mask_ok(p.cmd_mask) || p.t_ns < 0 || p.t_cmd_ns < 0 || p.t_cmd_ns > p.t_ns)
    return DecodeError::BadField;
  if (!values_finite(p.values, p.cmd_mask)) return DecodeError::NonFinite;
  return DecodeError::Ok;
}

DecodeError read_sample(Reader& r, Sample& p) {
  p.t_ns = r.i64();
  const std::uint8_t s = r.u8();
  p.answered = r.u8();
  r.skip(2);
  p.updated_mask = r.u32();
  for (double& x : p.stamps) x = r.f64();
  r.values(p.values);
  for (double& x : p.probes) x = r.f64();
  p.dropped = r.u64();
  if (!valid_state(s) || p.answered > 1 || !mask_ok(p.updated_mask) || p.t_ns < 0)
    return DecodeError::BadField;
  p.state = static_cast<SessionState>(s);
  // Channel values are checked against the layout by the client (it knows the sizes); the
  // engine's NaN check covers the rest. Stamps of updated channels must be finite.
  for (int c = 0; c < kMaxChannels; ++c)
    if ((p.updated_mask >> c & 1u) != 0 && !finite(p.stamps[static_cast<std::size_t>(c)]))
      return DecodeError::NonFinite;
  return DecodeError::Ok;
}

}  // namespace

std::size_t payload_bytes(Type type) {
  switch (type) {
    case Type::Hello:
      return kHelloBytes;
    case Type::Welcome:
      return kWelcomeBytes;
    case Type::Ack:
    case Type::Error:
      return kAckBytes;
    case Type::Cycle:
      return kCycleBytes;
    case Type::Sample:
      return kSampleBytes;
    case Type::Activate:
    case Type::Deactivate:
    case Type::Hold:
      return 0;
  }
  return 0;
}

std::size_t max_message_bytes() {
  std::size_t m = 0;
  for (Type t : {Type::Hello, Type::Welcome, Type::Ack, Type::Cycle, Type::Sample})
    m = std::max(m, payload_bytes(t));
  return kHeaderBytes + m;
}

const char* decode_error_name(DecodeError e) {
  switch (e) {
    case DecodeError::Ok:
      return "ok";
    case DecodeError::TooShort:
      return "too_short";
    case DecodeError::Oversized:
      return "oversized";
    case DecodeError::BadMagic:
      return "bad_magic";
    case DecodeError::BadVersion:
      return "bad_version";
    case DecodeError::UnknownType:
      return "unknown_type";
    case DecodeError::BadLength:
      return "bad_length";
    case DecodeError::BadField:
      return "bad_field";
    case DecodeError::NonFinite:
      return "non_finite";
  }
  return "?";
}

DecodeError decode_header(std::span<const std::uint8_t> bytes, Header& h) {
  if (bytes.size() > max_message_bytes()) return DecodeError::Oversized;
  if (bytes.size() < kHeaderBytes) return DecodeError::TooShort;
  Reader r(bytes);
  h.magic = r.u32();
  h.version = r.u16();
  const std::uint8_t type = r.u8();
  h.flags = r.u8();
  h.session = r.u32();
  h.payload_bytes = r.u32();
  h.seq = r.u64();
  if (h.magic != kMagic) return DecodeError::BadMagic;
  if (h.version != kVersion) return DecodeError::BadVersion;
  if (type < static_cast<std::uint8_t>(Type::Hello) ||
      type > static_cast<std::uint8_t>(Type::Error))
    return DecodeError::UnknownType;
  h.type = static_cast<Type>(type);
  if (h.flags != 0) return DecodeError::BadField;
  if (h.payload_bytes != payload_bytes(h.type) || bytes.size() != kHeaderBytes + h.payload_bytes)
    return DecodeError::BadLength;
  return DecodeError::Ok;
}

DecodeError decode(std::span<const std::uint8_t> bytes, Message& out) {
  const DecodeError he = decode_header(bytes, out.header);
  if (he != DecodeError::Ok) return he;
  Reader r(bytes.subspan(kHeaderBytes));
  switch (out.header.type) {
    case Type::Hello:
      return read_hello(r, out.hello);
    case Type::Welcome:
      return read_welcome(r, out.welcome);
    case Type::Ack:
    case Type::Error:
      return read_ack(r, out.ack);
    case Type::Cycle:
      return read_cycle(r, out.cycle);
    case Type::Sample:
      return read_sample(r, out.sample);
    case Type::Activate:
    case Type::Deactivate:
    case Type::Hold:
      return DecodeError::Ok;
  }
  return DecodeError::UnknownType;
}

namespace {
Writer start(Header& h, Type type, std::span<std::uint8_t> out) {
  h.type = type;
  h.payload_bytes = static_cast<std::uint32_t>(payload_bytes(type));
  Writer w(out);
  put_header(w, h);
  return w;
}
}  // namespace

std::size_t encode(Header h, const Hello& p, std::span<std::uint8_t> out) {
  Writer w = start(h, Type::Hello, out);
  w.f64(p.rate_hz);
  w.u32(p.watchdog_cycles);
  w.u8(p.has_certificate);
  w.zeros(3);
  for (auto b : p.ir_sha256) w.u8(b);
  w.chars(p.interface);
  return w.pos();
}

std::size_t encode(Header h, const Welcome& p, std::span<std::uint8_t> out) {
  Writer w = start(h, Type::Welcome, out);
  w.u32(p.session);
  w.u32(p.watchdog_cycles);
  w.f64(p.max_rate_hz);
  w.chars(p.interface);
  w.chars(p.driver);
  w.u8(p.n_command);
  w.u8(p.n_sensors);
  w.u8(p.n_probes);
  w.zeros(1);
  for (const auto* cs : {&p.command, &p.sensors}) {
    for (const Channel& c : *cs) {
      w.chars(c.name);
      w.u32(c.size);
      w.f64(c.rate_hz);
    }
  }
  for (const auto& n : p.probes) w.chars(n);
  return w.pos();
}

std::size_t encode(Header h, const Ack& p, std::span<std::uint8_t> out) {
  Writer w = start(h, h.type == Type::Error ? Type::Error : Type::Ack, out);
  w.u8(static_cast<std::uint8_t>(p.state));
  w.zeros(3);
  w.u32(p.code);
  w.chars(p.text);
  return w.pos();
}

std::size_t encode(Header h, const Cycle& p, std::span<std::uint8_t> out) {
  Writer w = start(h, Type::Cycle, out);
  w.i64(p.t_ns);
  w.i64(p.t_cmd_ns);
  w.u32(p.cmd_mask);
  w.u32(0);
  w.values(p.values);
  return w.pos();
}

std::size_t encode(Header h, const Sample& p, std::span<std::uint8_t> out) {
  Writer w = start(h, Type::Sample, out);
  w.i64(p.t_ns);
  w.u8(static_cast<std::uint8_t>(p.state));
  w.u8(p.answered);
  w.zeros(2);
  w.u32(p.updated_mask);
  for (double x : p.stamps) w.f64(x);
  w.values(p.values);
  for (double x : p.probes) w.f64(x);
  w.u64(p.dropped);
  return w.pos();
}

std::size_t encode_empty(Header h, std::span<std::uint8_t> out) {
  Writer w = start(h, h.type, out);
  return w.pos();
}

}  // namespace mmca::hardware::wire
