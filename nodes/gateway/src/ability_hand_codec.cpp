#include "digitus/gateway/ability_hand_codec.hpp"

#include <cmath>

namespace digitus::gateway::ahand {
namespace {
void put_i16(std::uint8_t* p, std::int16_t v) noexcept {
  const auto u = static_cast<std::uint16_t>(v);
  p[0] = static_cast<std::uint8_t>(u & 0xFF);  // little-endian (ICD 3.2)
  p[1] = static_cast<std::uint8_t>(u >> 8);
}
std::int16_t get_i16(const std::uint8_t* p) noexcept {
  return static_cast<std::int16_t>(static_cast<std::uint16_t>(p[0] | (p[1] << 8)));
}
bool known_mode(std::uint8_t hi) noexcept {
  return hi == 0x10 || hi == 0x20 || hi == 0x30 || hi == 0x40 || hi == 0xA0;
}
}  // namespace

std::uint8_t checksum(const std::uint8_t* b, std::size_t n) noexcept {
  unsigned sum = 0;
  for (std::size_t i = 0; i < n; ++i) sum += b[i];
  return static_cast<std::uint8_t>((0x100 - (sum & 0xFF)) & 0xFF);
}

bool checksum_ok(const std::uint8_t* b, std::size_t n) noexcept {
  if (n == 0) return false;
  unsigned sum = 0;
  for (std::size_t i = 0; i < n; ++i) sum += b[i];
  return (sum & 0xFF) == 0;
}

std::int16_t duty_to_wire(double duty_pct) noexcept {
  if (!std::isfinite(duty_pct)) return 0;
  const double d = duty_pct > 100.0 ? 100.0 : duty_pct < -100.0 ? -100.0 : duty_pct;
  return static_cast<std::int16_t>(std::lround(d * kVoltageFullScale / 100.0));
}

double wire_to_duty(std::int16_t v) noexcept {
  const double d = static_cast<double>(v) * 100.0 / kVoltageFullScale;
  return d > 100.0 ? 100.0 : d < -100.0 ? -100.0 : d;
}

std::size_t encode_command(std::uint8_t address, std::uint8_t hdr,
                           const std::array<std::int16_t, kDof>& wire_values,
                           std::uint8_t* out) noexcept {
  out[0] = address;
  out[1] = hdr;
  for (std::size_t w = 0; w < kDof; ++w) put_i16(out + 2 + 2 * w, wire_values[w]);
  out[kCommandBytes - 1] = checksum(out, kCommandBytes - 1);
  return kCommandBytes;
}

std::size_t encode_duty_command(std::uint8_t address, int variant,
                                const std::array<double, kFingerCount>& duty_pct,
                                std::uint8_t* out) noexcept {
  std::array<std::int16_t, kDof> wire{};
  for (std::size_t w = 0; w < kDof; ++w)
    wire[w] = duty_to_wire(kWireSign[w] * duty_pct[kWireFinger[w]]);
  return encode_command(address, header(Mode::kVoltage, variant), wire, out);
}

std::size_t encode_exit_api(std::uint8_t address, std::uint8_t* out) noexcept {
  out[0] = address;
  out[1] = kHeaderExitApi;
  out[2] = checksum(out, 2);
  return kExitApiBytes;
}

std::size_t stuff(const std::uint8_t* in, std::size_t n, std::uint8_t* out) noexcept {
  std::size_t k = 0;
  out[k++] = kFrameChar;
  for (std::size_t i = 0; i < n; ++i) {
    if (in[i] == kFrameChar || in[i] == kEscapeChar) {
      out[k++] = kEscapeChar;
      out[k++] = static_cast<std::uint8_t>(in[i] ^ kEscapeXor);
    } else {
      out[k++] = in[i];
    }
  }
  out[k++] = kFrameChar;
  return k;
}

const char* to_string(DecodeStatus s) noexcept {
  switch (s) {
    case DecodeStatus::kOk:
      return "ok";
    case DecodeStatus::kBadChecksum:
      return "bad checksum";
    case DecodeStatus::kBadLength:
      return "bad length";
    case DecodeStatus::kBadHeader:
      return "bad header";
    case DecodeStatus::kWrongAddress:
      return "wrong address";
  }
  return "?";
}

DecodeStatus decode_command(const std::uint8_t* b, std::size_t n, std::uint8_t address,
                            Command& out) noexcept {
  // address, header, 2 bytes per value (0..6), checksum
  if (n < 3 || n > kCommandBytes || (n - 3) % 2 != 0) return DecodeStatus::kBadLength;
  if (!checksum_ok(b, n)) return DecodeStatus::kBadChecksum;
  if (b[0] != address) return DecodeStatus::kWrongAddress;
  const std::uint8_t hi = static_cast<std::uint8_t>(b[1] & 0xF0);
  const std::uint8_t lo = static_cast<std::uint8_t>(b[1] & 0x0F);
  if (b[1] != kHeaderExitApi && !(known_mode(hi) && lo <= 2)) return DecodeStatus::kBadHeader;
  out.address = b[0];
  out.header = b[1];
  out.values = (n - 3) / 2;
  out.wire.fill(0);
  for (std::size_t w = 0; w < out.values; ++w) out.wire[w] = get_i16(b + 2 + 2 * w);
  return DecodeStatus::kOk;
}

void unpack_touch(const std::uint8_t* in, std::array<std::uint16_t, kTouchSensors>& out) noexcept {
  for (std::size_t p = 0; p < kTouchSensors / 2; ++p) {
    const std::uint8_t* b = in + 3 * p;
    out[2 * p] = static_cast<std::uint16_t>((b[0] << 4) | (b[1] >> 4));
    out[2 * p + 1] = static_cast<std::uint16_t>(((b[1] & 0x0F) << 8) | b[2]);
  }
}

void pack_touch(const std::array<std::uint16_t, kTouchSensors>& in, std::uint8_t* out) noexcept {
  for (std::size_t p = 0; p < kTouchSensors / 2; ++p) {
    const unsigned a = in[2 * p] & 0x0FFFU;
    const unsigned c = in[2 * p + 1] & 0x0FFFU;
    out[3 * p] = static_cast<std::uint8_t>(a >> 4);
    out[3 * p + 1] = static_cast<std::uint8_t>(((a & 0x0FU) << 4) | (c >> 8));
    out[3 * p + 2] = static_cast<std::uint8_t>(c & 0xFFU);
  }
}

double touch_force_n(std::uint16_t d) noexcept {
  if (d == 0) return 0.0;  // R would be infinite: no contact
  const double v = 3.3 * static_cast<double>(d) / 4096.0;
  const double r = 33000.0 / v + 10000.0;
  return 121591.0 / r + 0.878894;
}

DecodeStatus decode_reply(const std::uint8_t* b, std::size_t n, int variant, Reply& out) noexcept {
  const std::size_t want = reply_bytes(variant);
  if (want == 0 || n != want) return DecodeStatus::kBadLength;
  if (!checksum_ok(b, n)) return DecodeStatus::kBadChecksum;
  const std::uint8_t hi = static_cast<std::uint8_t>(b[0] & 0xF0);
  if (!known_mode(hi) || (b[0] & 0x0F) != variant - 1) return DecodeStatus::kBadHeader;
  out.header = b[0];
  out.variant = variant;
  out.has_current = variant != 2;
  out.has_velocity = variant != 1;
  out.has_touch = variant != 3;
  // header, then per DoF int16 position + int16 current (1, 3) or rotor velocity (2)
  for (std::size_t w = 0; w < kDof; ++w) {
    out.position[w] = get_i16(b + 1 + 4 * w);
    const std::int16_t second = get_i16(b + 3 + 4 * w);
    out.current[w] = variant == 2 ? 0 : second;
    out.rotor_velocity[w] = variant == 2 ? second : 0;
  }
  const std::size_t tail = 1 + 4 * kDof;  // 25
  if (variant == 3) {
    for (std::size_t w = 0; w < kDof; ++w) out.rotor_velocity[w] = get_i16(b + tail + 2 * w);
    out.touch.fill(0);
    out.over_limit = b[tail + 2 * kDof];
  } else {
    unpack_touch(b + tail, out.touch);
    out.over_limit = b[tail + kTouchBytes];
  }
  return DecodeStatus::kOk;
}

std::size_t encode_reply(const Reply& r, std::uint8_t* out) noexcept {
  const std::size_t n = reply_bytes(r.variant);
  if (n == 0) return 0;
  out[0] = r.header;
  for (std::size_t w = 0; w < kDof; ++w) {
    put_i16(out + 1 + 4 * w, r.position[w]);
    put_i16(out + 3 + 4 * w, r.variant == 2 ? r.rotor_velocity[w] : r.current[w]);
  }
  const std::size_t tail = 1 + 4 * kDof;
  if (r.variant == 3) {
    for (std::size_t w = 0; w < kDof; ++w) put_i16(out + tail + 2 * w, r.rotor_velocity[w]);
    out[tail + 2 * kDof] = r.over_limit;
  } else {
    pack_touch(r.touch, out + tail);
    out[tail + kTouchBytes] = r.over_limit;
  }
  out[n - 1] = checksum(out, n - 1);
  return n;
}

void Unstuffer::reset() noexcept {
  len_ = 0;
  frame_len_ = 0;
  in_frame_ = false;
  escape_ = false;
  overflow_ = false;
}

bool Unstuffer::push(std::uint8_t byte) noexcept {
  if (byte == kFrameChar) {
    // A flag ends the frame in progress and may open the next (shared flags are allowed).
    const bool broken = escape_ || overflow_;
    const bool complete = in_frame_ && len_ > 0 && !broken;
    if (in_frame_ && escape_) dropped_ += len_ + 1;  // its content, the escape included
    frame_len_ = complete ? len_ : 0;
    in_frame_ = true;
    escape_ = false;
    overflow_ = false;
    len_ = 0;
    return complete;
  }
  if (!in_frame_) {
    ++dropped_;  // out of sync: wait for a flag
    return false;
  }
  if (overflow_) {
    ++dropped_;
    return false;
  }
  if (escape_) {
    escape_ = false;
    byte = static_cast<std::uint8_t>(byte ^ kEscapeXor);
  } else if (byte == kEscapeChar) {
    escape_ = true;
    return false;
  }
  if (len_ >= buf_.size()) {
    overflow_ = true;  // the rest is counted byte by byte above
    dropped_ += len_ + 1;
    len_ = 0;
    return false;
  }
  buf_[len_++] = byte;
  return false;
}

}  // namespace digitus::gateway::ahand
