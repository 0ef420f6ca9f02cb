// The Ability Hand codec against frames built by hand from the fact sheet
// (../shared/hardware/ability-hand-uart.md), never from the encoder under test: literal bytes
// (computed on paper / with a desk calculator), and replies assembled byte by byte below.
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include <catch2/catch.hpp>

#include "digitus/gateway/ability_hand_codec.hpp"

using namespace digitus::gateway::ahand;
using Bytes = std::vector<std::uint8_t>;

namespace {
// Little-endian int16 written by hand (not the codec's put_i16).
void le16(Bytes& b, int v) {
  const unsigned u = static_cast<unsigned>(v) & 0xFFFFU;
  b.push_back(static_cast<std::uint8_t>(u % 256));
  b.push_back(static_cast<std::uint8_t>(u / 256));
}
// The fact sheet's rule, computed independently: the 8-bit sum of the whole frame is 0.
void close_frame(Bytes& b) {
  int sum = 0;
  for (auto x : b) sum += x;
  b.push_back(static_cast<std::uint8_t>((256 - sum % 256) % 256));
}
}  // namespace

TEST_CASE("hand codec: a voltage command in wire order with the thumb rotator reversed") {
  // index 50 %, middle 0, ring -100 %, little 100 %, thumb 10 %, thumb_abduction 20 %:
  // 1773, 0, -3546, 3546, 355 (354.6 rounded), -709 (rotator reversed), header 0x41
  // (voltage, reply variant 2); checksum 0xE1 = -(sum) mod 256.
  const Bytes want = {0x50, 0x41, 0xED, 0x06, 0x00, 0x00, 0x26, 0xF2,
                      0xDA, 0x0D, 0x63, 0x01, 0x3B, 0xFD, 0xE1};
  std::array<double, 6> duty{};  // Digitus ids: thumb, index, middle, ring, little, abduction
  duty[0] = 10;
  duty[1] = 50;
  duty[2] = 0;
  duty[3] = -100;
  duty[4] = 100;
  duty[5] = 20;
  std::array<std::uint8_t, kCommandBytes> out{};
  REQUIRE(encode_duty_command(0x50, 2, duty, out.data()) == 15);
  CHECK(Bytes(out.begin(), out.end()) == want);
}

TEST_CASE("hand codec: duty scaling clamps at +-100 percent and maps NaN to 0") {
  CHECK(duty_to_wire(100) == 3546);
  CHECK(duty_to_wire(-100) == -3546);
  CHECK(duty_to_wire(250) == 3546);
  CHECK(duty_to_wire(-1e9) == -3546);
  CHECK(duty_to_wire(std::nan("")) == 0);
  CHECK(duty_to_wire(1) == 35);  // 35.46
  CHECK(header(Mode::kVoltage, 1) == 0x40);
  CHECK(header(Mode::kVoltage, 3) == 0x42);
  CHECK(header(Mode::kReadOnly, 2) == 0xA1);
}

TEST_CASE("hand codec: checksum and the exit-API frame") {
  const Bytes exit_frame = {0x50, 0x7C, 0x34};  // 0x50 + 0x7C = 0xCC, -0xCC = 0x34
  std::array<std::uint8_t, 3> out{};
  REQUIRE(encode_exit_api(0x50, out.data()) == 3);
  CHECK(Bytes(out.begin(), out.end()) == exit_frame);
  CHECK(checksum_ok(exit_frame.data(), 3));
  Bytes bad = exit_frame;
  bad[2] ^= 1;
  CHECK_FALSE(checksum_ok(bad.data(), 3));
}

TEST_CASE("hand codec: PPP stuffing escapes 0x7E and 0x7D, the unstuffer restores the frame") {
  // index value 0x7D7E (bytes 7E 7D little-endian), header 0x40, the rest 0; checksum 0x75.
  const Bytes stuffed = {0x7E, 0x50, 0x40, 0x7D, 0x5E, 0x7D, 0x5D, 0x00, 0x00, 0x00,
                         0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x75, 0x7E};
  std::array<std::int16_t, 6> v{};
  v[0] = 0x7D7E;
  std::array<std::uint8_t, kCommandBytes> raw{};
  REQUIRE(encode_command(0x50, 0x40, v, raw.data()) == 15);
  std::array<std::uint8_t, stuffed_capacity(kCommandBytes)> out{};
  const std::size_t n = stuff(raw.data(), raw.size(), out.data());
  CHECK(Bytes(out.begin(), out.begin() + static_cast<long>(n)) == stuffed);

  Unstuffer u;
  int frames = 0;
  for (auto b : stuffed)
    if (u.push(b)) {
      ++frames;
      REQUIRE(u.size() == 15);
      CHECK(u.frame()[2] == 0x7E);
      CHECK(u.frame()[3] == 0x7D);
      Command c;
      REQUIRE(decode_command(u.frame(), u.size(), 0x50, c) == DecodeStatus::kOk);
      CHECK(c.wire[0] == 0x7D7E);
      CHECK(c.values == 6);
    }
  CHECK(frames == 1);
}

TEST_CASE("hand codec: the unstuffer resynchronises on the flag after garbage and a broken frame") {
  Unstuffer u;
  // garbage before any flag, then an escape followed by a flag (broken), then a good frame
  const Bytes stream = {0x11, 0x22, 0x33, 0x7E, 0x01, 0x7D, 0x7E, 0x50, 0x7C, 0x34, 0x7E};
  std::vector<Bytes> frames;
  for (auto b : stream)
    if (u.push(b)) frames.emplace_back(u.frame(), u.frame() + u.size());
  REQUIRE(frames.size() == 1);
  CHECK(frames[0] == Bytes({0x50, 0x7C, 0x34}));
  CHECK(u.dropped_bytes() == 3 + 2);  // 3 before the first flag, 01 7D of the broken frame
}

TEST_CASE("hand codec: a truncated command frame with a valid checksum is a command") {
  Bytes b = {0x50, 0x40};
  le16(b, 100);  // index only
  close_frame(b);
  Command c;
  REQUIRE(decode_command(b.data(), b.size(), 0x50, c) == DecodeStatus::kOk);
  CHECK(c.values == 1);
  CHECK(c.wire[0] == 100);
  CHECK(decode_command(b.data(), b.size(), 0x51, c) == DecodeStatus::kWrongAddress);
  b[2] ^= 0x10;
  CHECK(decode_command(b.data(), b.size(), 0x50, c) == DecodeStatus::kBadChecksum);
}

TEST_CASE("hand codec: a variant 3 reply built by hand") {
  Bytes b = {0x42};
  const int pos[6] = {16384, 0, -1, 32767, 218, -6554};  // wire order
  const int cur[6] = {620, -621, 0, 1, 2, 3};
  const int vel[6] = {4, -8, 400, 0, 0, -12};
  for (int w = 0; w < 6; ++w) {
    le16(b, pos[w]);
    le16(b, cur[w]);
  }
  for (int w = 0; w < 6; ++w) le16(b, vel[w]);
  b.push_back(0x21);  // over-limit: index (bit 0) and thumb rotator (bit 5)
  close_frame(b);
  REQUIRE(b.size() == 39);
  Reply r;
  REQUIRE(decode_reply(b.data(), b.size(), 3, r) == DecodeStatus::kOk);
  for (int w = 0; w < 6; ++w) {
    CHECK(r.position[w] == pos[w]);
    CHECK(r.current[w] == cur[w]);
    CHECK(r.rotor_velocity[w] == vel[w]);
  }
  CHECK(r.over_limit == 0x21);
  CHECK(r.has_current);
  CHECK(r.has_velocity);
  CHECK_FALSE(r.has_touch);
  // Scaling: 16384 units = 16384 * 150 / 32767 deg = 75.0023 deg; 4 units = 1 rad/s at the rotor.
  CHECK(r.position[0] * kDegPerPositionUnit == Approx(75.00229).epsilon(1e-6));
  CHECK(r.rotor_velocity[0] * kRotorRadPerSPerUnit == Approx(1.0));
  // wrong variant, wrong length, wrong checksum
  CHECK(decode_reply(b.data(), b.size(), 2, r) == DecodeStatus::kBadLength);
  CHECK(decode_reply(b.data(), b.size() - 1, 3, r) == DecodeStatus::kBadLength);
  Bytes bad = b;
  bad[5] ^= 0x01;
  CHECK(decode_reply(bad.data(), bad.size(), 3, r) == DecodeStatus::kBadChecksum);
  Bytes other = b;  // header of variant 1 on a 39-byte frame: not a variant 3 reply
  other[0] = 0x40;
  other.pop_back();
  close_frame(other);
  CHECK(decode_reply(other.data(), other.size(), 3, r) == DecodeStatus::kBadHeader);
}

TEST_CASE("hand codec: variant 1 and 2 replies with touch packed as the ICD's byte table") {
  for (int variant : {1, 2}) {
    Bytes b = {static_cast<std::uint8_t>(0x40 + variant - 1)};
    for (int w = 0; w < 6; ++w) {
      le16(b, 1000 * (w + 1));
      le16(b, -100 * (w + 1));  // current (1) or rotor velocity (2)
    }
    // Sites 0 and 1 = 0xABC and 0x123: bytes AB, C1, 23 (bits 11-4 of site 0; bits 3-0 of
    // site 0 with bits 11-8 of site 1; bits 7-0 of site 1). Site 29 (last) = 0xFFF, site 28 = 0.
    b.insert(b.end(), {0xAB, 0xC1, 0x23});
    for (int i = 0; i < 13 * 3; ++i) b.push_back(0);
    b.insert(b.end(), {0x00, 0x0F, 0xFF});
    b.push_back(0x10);  // thumb flexor over limit (bit 4)
    close_frame(b);
    REQUIRE(b.size() == 72);
    Reply r;
    REQUIRE(decode_reply(b.data(), b.size(), variant, r) == DecodeStatus::kOk);
    CHECK(r.touch[0] == 0xABC);
    CHECK(r.touch[1] == 0x123);
    CHECK(r.touch[2] == 0);
    CHECK(r.touch[28] == 0);
    CHECK(r.touch[29] == 0xFFF);
    CHECK(r.over_limit == 0x10);
    CHECK(r.position[5] == 6000);
    if (variant == 1) {
      CHECK(r.current[5] == -600);
      CHECK(r.has_current);
      CHECK_FALSE(r.has_velocity);
    } else {
      CHECK(r.rotor_velocity[5] == -600);
      CHECK(r.has_velocity);
      CHECK_FALSE(r.has_current);
    }
    CHECK(r.has_touch);
  }
}

TEST_CASE("hand codec: the reply encoder (the emulator's) matches the hand-built layout") {
  Bytes b = {0x42};
  for (int w = 0; w < 6; ++w) {
    le16(b, -w);
    le16(b, w * 7);
  }
  for (int w = 0; w < 6; ++w) le16(b, w * 100);
  b.push_back(0x3F);
  close_frame(b);
  Reply r;
  r.header = 0x42;
  r.variant = 3;
  for (int w = 0; w < 6; ++w) {
    r.position[w] = static_cast<std::int16_t>(-w);
    r.current[w] = static_cast<std::int16_t>(w * 7);
    r.rotor_velocity[w] = static_cast<std::int16_t>(w * 100);
  }
  r.over_limit = 0x3F;
  std::array<std::uint8_t, kMaxReplyBytes> out{};
  REQUIRE(encode_reply(r, out.data()) == 39);
  CHECK(Bytes(out.begin(), out.begin() + 39) == b);
}

TEST_CASE("hand codec: the finger table maps every Digitus finger to one wire slot") {
  // wire order: index, middle, ring, pinky, thumb flexor, thumb rotator
  CHECK(wire_slot(1) == 0);
  CHECK(wire_slot(2) == 1);
  CHECK(wire_slot(3) == 2);
  CHECK(wire_slot(4) == 3);
  CHECK(wire_slot(0) == 4);
  CHECK(wire_slot(5) == 5);
  CHECK(kWireSign[5] == -1);
  for (int w = 0; w < 5; ++w) CHECK(kWireSign[w] == 1);
  CHECK(kWireGearRatio[0] == 649.0);
  CHECK(kWireGearRatio[5] == 162.45);
}

TEST_CASE("hand codec: touch force follows the fact sheet's formula") {
  // D = 2048: V = 1.65 V, R = 33000 / 1.65 + 10000 = 30000 ohm, F = 121591 / 30000 + 0.878894
  CHECK(touch_force_n(2048) == Approx(121591.0 / 30000.0 + 0.878894));
  CHECK(touch_force_n(0) == 0.0);
}
