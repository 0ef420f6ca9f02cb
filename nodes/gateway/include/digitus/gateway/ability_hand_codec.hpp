#pragma once
// The PSYONIC Ability Hand's UART/RS485 API, byte for byte: command frames, replies (variants
// 1-3), checksum, PPP/HDLC byte stuffing, scaling, the finger <-> wire-order table and the
// over-limit bits. Facts: ../shared/hardware/ability-hand-uart.md (the ICD, sections 3.1-3.5).
// Pure functions over caller-owned buffers: no allocation, no exceptions, no I/O
// (docs/hardware.md).
#include <array>
#include <cstddef>
#include <cstdint>

#include "digitus/common/fingers.hpp"

namespace digitus::gateway::ahand {

inline constexpr std::size_t kDof = 6;
inline constexpr std::uint8_t kDefaultAddress = 0x50;
inline constexpr std::uint8_t kFrameChar = 0x7E;   ///< PPP/HDLC flag: every stuffed frame's ends
inline constexpr std::uint8_t kEscapeChar = 0x7D;  ///< next byte is XOR 0x20
inline constexpr std::uint8_t kEscapeXor = 0x20;
inline constexpr std::uint8_t kHeaderExitApi = 0x7C;  ///< leaves API mode at once

/// Control mode, the high nibble of a command header (+ reply variant - 1 in the low one).
enum class Mode : std::uint8_t {
  kPosition = 0x10,
  kVelocity = 0x20,
  kTorque = 0x30,
  kVoltage = 0x40,  ///< duty: the paper's control signal
  kReadOnly = 0xA0  ///< replies without taking control
};

/// Voltage-mode scale: +-3546 is +-100 % duty (a fraction of the supply voltage).
inline constexpr std::int16_t kVoltageFullScale = 3546;
/// Position to/from the hand: int16 = deg * 32767 / 150.
inline constexpr double kDegPerPositionUnit = 150.0 / 32767.0;
/// Rotor velocity from the hand: int16 / 4 rad/s at the rotor.
inline constexpr double kRotorRadPerSPerUnit = 0.25;
/// Current from the hand: int16 / C A; C is read from the hand, 620.6 in PSYONIC's wrapper.
inline constexpr double kDefaultCurrentUnitsPerAmp = 620.6;

/// Bytes of one command frame before stuffing: address, header, 6 x int16, checksum.
inline constexpr std::size_t kCommandBytes = 15;
/// Bytes of the exit-API frame: address, 0x7C, checksum (a truncated frame: no motor values).
inline constexpr std::size_t kExitApiBytes = 3;
inline constexpr std::size_t kReplyBytesV12 = 72;  ///< variants 1 and 2 (with touch)
inline constexpr std::size_t kReplyBytesV3 = 39;   ///< variant 3 (no touch)
inline constexpr std::size_t kMaxReplyBytes = kReplyBytesV12;
inline constexpr std::size_t kTouchSensors = 30;  ///< 6 per finger: index .. thumb (not rotator)
inline constexpr std::size_t kTouchBytes = 45;    ///< 30 x 12 bit packed
/// Room for a stuffed frame of n bytes: both flags and every byte escaped.
constexpr std::size_t stuffed_capacity(std::size_t n) { return 2 * n + 2; }

/// Wire order of every 6-value payload: index, middle, ring, pinky, thumb flexor, thumb
/// rotator. kWireFinger[w] is the Digitus finger id (thumb 0 .. little 4, thumb_abduction 5)
/// of wire slot w; kWireSign[w] maps the hand's sign to Digitus's (positive closes): the thumb
/// rotator's is reversed on the hand (negative moves it away from its extended rest).
inline constexpr std::array<std::size_t, kDof> kWireFinger = {1, 2, 3, 4, 0, 5};
inline constexpr std::array<int, kDof> kWireSign = {1, 1, 1, 1, 1, -1};
/// Gear ratios per wire slot: 649:1 for the worm-geared digits, 162.45:1 the thumb rotator.
inline constexpr std::array<double, kDof> kWireGearRatio = {649.0, 649.0, 649.0,
                                                            649.0, 649.0, 162.45};
/// The wire slot of Digitus finger f.
constexpr std::size_t wire_slot(std::size_t finger) noexcept {
  for (std::size_t w = 0; w < kDof; ++w)
    if (kWireFinger[w] == finger) return w;
  return kDof;
}

/// Header byte of a command for mode and reply variant 1..3.
constexpr std::uint8_t header(Mode m, int variant) noexcept {
  return static_cast<std::uint8_t>(static_cast<std::uint8_t>(m) + (variant - 1));
}
/// Reply length of a variant (0 for an unknown one).
constexpr std::size_t reply_bytes(int variant) noexcept {
  return variant == 3 ? kReplyBytesV3 : (variant == 1 || variant == 2) ? kReplyBytesV12 : 0;
}

/// Two's-complement negation of the 8-bit sum of b[0..n): the sum of a whole frame is 0.
std::uint8_t checksum(const std::uint8_t* b, std::size_t n) noexcept;
/// True when the 8-bit sum of b[0..n) (the checksum included) is 0 and n > 0.
bool checksum_ok(const std::uint8_t* b, std::size_t n) noexcept;

/// Duty in % (Digitus sign) -> voltage-mode int16, clamped to +-100 % (NaN -> 0).
std::int16_t duty_to_wire(double duty_pct) noexcept;
/// Inverse of duty_to_wire (the emulator).
double wire_to_duty(std::int16_t v) noexcept;

/// Command frame [address][header][6 x int16 LE, wire order][checksum] into out (15 bytes).
std::size_t encode_command(std::uint8_t address, std::uint8_t header,
                           const std::array<std::int16_t, kDof>& wire_values,
                           std::uint8_t* out) noexcept;
/// Voltage-mode command from Digitus duties (index by finger id, %), mapped to wire order and
/// sign. Returns 15.
std::size_t encode_duty_command(std::uint8_t address, int variant,
                                const std::array<double, kFingerCount>& duty_pct,
                                std::uint8_t* out) noexcept;
/// [address][0x7C][checksum]. Returns 3.
std::size_t encode_exit_api(std::uint8_t address, std::uint8_t* out) noexcept;

/// PPP/HDLC stuffing: 0x7E, every 0x7E/0x7D as 0x7D (b ^ 0x20), 0x7E. out has
/// stuffed_capacity(n) bytes. Returns the bytes written.
std::size_t stuff(const std::uint8_t* in, std::size_t n, std::uint8_t* out) noexcept;

/// A command frame as the hand reads it (the emulator).
struct Command {
  std::uint8_t address = 0;
  std::uint8_t header = 0;
  std::size_t values = 0;  ///< motor values present (a frame may be truncated)
  std::array<std::int16_t, kDof> wire{};
};
enum class [[nodiscard]] DecodeStatus : std::uint8_t{
    kOk, kBadChecksum,
    kBadLength,    ///< not the length the header implies
    kBadHeader,    ///< not a reply of the expected variant / not a known command
    kWrongAddress  ///< a command for another slave
};
const char* to_string(DecodeStatus s) noexcept;
/// One unstuffed command frame (address, header, 0..6 int16, checksum).
DecodeStatus decode_command(const std::uint8_t* b, std::size_t n, std::uint8_t address,
                            Command& out) noexcept;

/// A reply as it arrives, in wire order and the hand's units and signs.
struct Reply {
  std::uint8_t header = 0;
  int variant = 0;
  std::array<std::int16_t, kDof> position{};         ///< int16 * 150 / 32767 deg
  std::array<std::int16_t, kDof> current{};          ///< variants 1, 3: int16 / C A
  std::array<std::int16_t, kDof> rotor_velocity{};   ///< variants 2, 3: int16 / 4 rad/s
  std::array<std::uint16_t, kTouchSensors> touch{};  ///< variants 1, 2: 12-bit ADC values
  std::uint8_t over_limit = 0;  ///< bit w set: wire slot w is not following its command
  bool has_current = false;
  bool has_velocity = false;
  bool has_touch = false;
};
/// One unstuffed reply of the given variant (its header's low nibble must say so, its high
/// nibble a known mode).
DecodeStatus decode_reply(const std::uint8_t* b, std::size_t n, int variant, Reply& out) noexcept;
/// The emulator's side: r (with r.variant and its fields) -> frame into out (reply_bytes).
std::size_t encode_reply(const Reply& r, std::uint8_t* out) noexcept;

/// Touch packing, 30 x 12 bit in 45 bytes. The ICD's byte table and its printed unpacking
/// routine disagree (the fact sheet's open point); this code follows the byte table: per pair
/// of sites (a, b) and bytes (b0, b1, b2): b0 = a bits 11-4, b1 = a bits 3-0 (high nibble) |
/// b bits 11-8 (low nibble), b2 = b bits 7-0. A real hand settles it (press one sensor).
void unpack_touch(const std::uint8_t* in, std::array<std::uint16_t, kTouchSensors>& out) noexcept;
void pack_touch(const std::array<std::uint16_t, kTouchSensors>& in, std::uint8_t* out) noexcept;
/// Uncalibrated force of a 12-bit reading (fact sheet): V = 3.3 D / 4096,
/// R = 33000 / V + 10000 ohm, F = 121591 / R + 0.878894 N; D = 0 (no reading): 0 N.
double touch_force_n(std::uint16_t d) noexcept;

/// Unstuffing reader for a byte stream: frames between 0x7E flags. Resynchronises on the flag:
/// bytes before the first flag, an escape followed by a flag, and a frame longer than the
/// buffer are dropped (counted). Fixed buffer, no allocation.
class Unstuffer {
 public:
  /// Feeds one byte; returns true when a complete non-empty frame ends with it (frame()).
  bool push(std::uint8_t byte) noexcept;
  [[nodiscard]] const std::uint8_t* frame() const noexcept { return buf_.data(); }
  [[nodiscard]] std::size_t size() const noexcept { return frame_len_; }
  /// Bytes dropped while out of sync or in an overlong / broken frame.
  [[nodiscard]] std::uint64_t dropped_bytes() const noexcept { return dropped_; }
  void reset() noexcept;

 private:
  std::array<std::uint8_t, 2 * kMaxReplyBytes> buf_{};
  std::size_t len_ = 0;
  std::size_t frame_len_ = 0;
  bool in_frame_ = false;
  bool escape_ = false;
  bool overflow_ = false;
  std::uint64_t dropped_ = 0;
};

}  // namespace digitus::gateway::ahand
