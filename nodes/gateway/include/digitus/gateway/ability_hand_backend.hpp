#pragma once
// The gateway's plant backend for a PSYONIC Ability Hand on its UART/RS485 API
// (docs/hardware.md): one voltage-mode (duty) command frame per tick Ts from its own I/O
// thread, the reply parsed into the gateway's EncoderSample (position) and FingerState
// (velocity from the rotor velocity and the gear ratio, current), the touch sensors and the
// over-limit bits into a HandReading. The safety rules stay in GatewayCore: this only moves
// the duties the core shaped (0 for SAFE, OFF and under the e-stop) and reports the link.
#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "digitus/gateway/ability_hand_codec.hpp"
#include "digitus/gateway/gateway_node.hpp"
#include "digitus/gateway/serial_port.hpp"
#include "digitus/node/runtime.hpp"

namespace digitus::gateway {

/// The link's settings (YAML `ability_hand:` and the flags --device, --baud, --address,
/// --reply, --stuffing; the same validators below for both).
struct AbilityHandOptions {
  std::string device;  ///< serial device (a pty for the emulator); required
  int baud = 460800;   ///< the hand's UART default
  int address = ahand::kDefaultAddress;
  int reply_variant = 2;  ///< 1: position+current+touch, 2: position+velocity+touch, 3: no touch
  bool stuffing = true;   ///< PPP framing (hand settings 46 and 47 enabled)
  double current_units_per_amp = ahand::kDefaultCurrentUnitsPerAmp;
  /// A reply is awaited this fraction of Ts after its command; later bytes are a late reply,
  /// discarded before the next command.
  double reply_timeout_ts = 0.8;
  /// The link is lost (every ACTIVE finger SAFE) when this many consecutive exchanges
  /// (rounded up) had no valid reply by their reply timeout, from the reply deadline of the
  /// last of them: on schedule (link_timeout_ts - 1 + reply_timeout_ts) Ts after the first
  /// reply that did not come, i.e. within 2 Ts (default). Counted in exchanges, not wall time:
  /// a tick the I/O thread starts late is not a reply the hand missed. One missing reply is a
  /// hold. The gateway sets it to its deadline_ts.
  double link_timeout_ts = 2.0;
  /// Throws ConfigError naming the field.
  void validate() const;
};
// One validator per field, used by the YAML loader and by the flags (node::override_field).
void validate_device(const std::string& device);
void validate_baud(int baud);
void validate_address(int address);
void validate_reply_variant(int variant);
/// "on" | "off" -> bool; ConfigError otherwise.
bool parse_stuffing(const std::string& s);
/// "0x50" / "80" -> 0..255; ConfigError otherwise.
int parse_address(const std::string& s);

/// The newest reply, converted to Digitus ids, signs and units (its touch sensors go out on
/// hand/touch through touch()).
struct HandReading {
  std::uint64_t tick = 0;
  std::uint64_t rx_ns = 0;
  std::array<double, kFingerCount> position_deg{};
  std::array<double, kFingerCount> velocity_deg_s{};  ///< joint: rotor / gear ratio (2, 3)
  std::array<double, kFingerCount> current_a{};       ///< (1, 3)
  bool has_velocity = false;
  bool has_current = false;
  bool has_touch = false;
  /// 30 raw 12-bit values in the wire's order (6 per finger: index, middle, ring, pinky, thumb)
  /// and their uncalibrated force estimates (ahand::touch_force_n).
  std::array<std::uint16_t, ahand::kTouchSensors> touch_raw{};
  std::array<double, ahand::kTouchSensors> touch_force_n{};
  /// Over-limit (collision, temperature): the command is not being followed; by Digitus id.
  std::array<bool, kFingerCount> over_limit{};
  std::uint8_t over_limit_bits = 0;  ///< as on the wire (bit 0 index .. bit 5 thumb rotator)
};

/// Link counters (any thread).
struct HandLinkStats {
  std::atomic<std::uint64_t> ticks{0};
  std::atomic<std::uint64_t> replies{0};          ///< valid replies
  std::atomic<std::uint64_t> bad_frames{0};       ///< checksum, length, header: dropped
  std::atomic<std::uint64_t> missing_replies{0};  ///< ticks without a valid reply (a hold)
  std::atomic<std::uint64_t> late_bytes{0};       ///< bytes of late replies, discarded
  std::atomic<std::uint64_t> dropped_bytes{0};    ///< out-of-sync bytes (resynchronisation)
  std::atomic<std::uint64_t> write_failures{0};
  std::atomic<std::uint64_t> disconnects{0};  ///< hang-ups / read errors (port reopened)
  std::atomic<std::uint64_t> link_losses{0};  ///< link_timeout_ticks missing replies in a row
  std::atomic<std::uint64_t> over_limit_replies{0};
  std::atomic<std::uint64_t> overruns{0};  ///< ticks started later than Ts/2
};

/// One exchange's timing, for the benchmark.
struct ExchangeTiming {
  bool ok = false;
  std::uint64_t round_trip_ns = 0;  ///< command written -> reply complete
  std::uint64_t busy_ns = 0;        ///< encode + write + parse (the backend's own time)
};

class AbilityHandBackend final : public PlantBackend {
 public:
  /// Opens the device (RunTimeError when it cannot; ConfigError for bad options). With
  /// `exec`, the samples wake that executor; start() runs the tick thread.
  AbilityHandBackend(const AbilityHandOptions& o, double ts_s, node::Executor* exec = nullptr);
  /// Stops the thread, sends 0 duty, then leaves API mode (header 0x7C).
  ~AbilityHandBackend() override;

  /// The I/O thread: one exchange every Ts (absolute deadlines).
  void start();
  void stop() noexcept;
  /// One exchange now, on the caller's thread (tests and the benchmark; not with start()).
  ExchangeTiming exchange_once() noexcept;

  bool take_encoder(bus::EncoderSample& out) noexcept override;
  bus::WriteStatus send(const bus::Actuation& a) noexcept override;
  std::uint64_t received() const noexcept override { return received_.load(); }
  std::uint64_t last_receive_ns() const noexcept override { return last_rx_ns_.load(); }
  bool link_ok(std::uint64_t now_ns) const noexcept override;
  void refine_states(std::array<bus::FingerState, kFingerCount>& s) const noexcept override;
  void describe(char* text, std::size_t n) const noexcept override;
  bool owns_clock() const noexcept override { return true; }
  bool provides_touch() const noexcept override { return o_.reply_variant != 3; }
  bool touch(bus::HandTouch& out) const noexcept override;

  /// Start (monotonic ns) of the last tick whose reply was valid.
  std::uint64_t last_valid_tick_ns() const noexcept { return last_reply_ns_.load(); }
  /// When the link was lost (the reply deadline of the link_timeout-th missing reply in a
  /// row, monotonic ns); 0 while it is not.
  std::uint64_t link_lost_at_ns() const noexcept { return lost_at_ns_.load(); }
  /// Consecutive missing replies that lose the link (link_timeout_ts rounded up).
  std::uint32_t link_timeout_ticks() const noexcept;
  /// No valid exchange for this long after the last valid tick's start (the I/O thread
  /// stalled, nothing counted) is a lost link too: the hand's own API watchdog (300 ms) has
  /// let go of it by then; at least (link_timeout_ticks + 1) Ts for a slow loop.
  std::uint64_t stalled_link_ns() const noexcept;
  static constexpr std::uint64_t kApiWatchdogNs = 300'000'000;
  /// The newest reading (false: none yet).
  bool latest(HandReading& out) const noexcept;
  const HandLinkStats& stats() const noexcept { return stats_; }
  /// The duties (Digitus ids, %) the next command frame carries.
  std::array<double, kFingerCount> commanded_duty() const noexcept;

 private:
  void loop() noexcept;
  bool read_reply(std::uint64_t deadline_ns, ahand::Reply& r) noexcept;
  void publish(const ahand::Reply& r, std::uint64_t rx_ns) noexcept;
  void note_missing(std::uint64_t reply_deadline_ns) noexcept;
  void wake() noexcept;
  void leave_api_mode() noexcept;

  AbilityHandOptions o_;
  double ts_s_;
  std::uint32_t epoch_;
  SerialPort port_;
  ahand::Unstuffer unstuffer_;
  std::array<std::uint8_t, 2 * ahand::kMaxReplyBytes> raw_{};  // idle-line framing
  std::size_t raw_len_ = 0;
  std::array<std::uint8_t, 256> rx_{};
  std::array<std::uint8_t, ahand::stuffed_capacity(ahand::kCommandBytes)> tx_{};

  mutable std::mutex mutex_;  // duties, newest reading: the I/O thread and the gateway loop
  std::array<double, kFingerCount> duty_{};
  HandReading reading_{};
  bus::EncoderSample sample_{};
  bool has_reading_ = false;
  bool sample_new_ = false;
  HandReading taken_{};  // the reading of the sample take_encoder() returned (refine_states)
  std::uint64_t tick_ = 0;

  std::atomic<std::uint64_t> received_{0};
  std::atomic<std::uint64_t> last_rx_ns_{0};
  std::atomic<std::uint64_t> last_reply_ns_{0};
  std::uint32_t missing_streak_ = 0;           // the I/O thread's (or exchange_once's caller's)
  std::atomic<std::uint64_t> lost_at_ns_{0};  // 0: the link is not lost
  std::atomic<bool> port_ok_{false};
  std::atomic<bool> running_{false};
  std::thread thread_;
  bus::Trigger* trigger_ = nullptr;
  bus::SampleCallback<bus::EncoderSample> listener_;
  std::uint64_t start_ns_ = 0;
  HandLinkStats stats_;
};

}  // namespace digitus::gateway
