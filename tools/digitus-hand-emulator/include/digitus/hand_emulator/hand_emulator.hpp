#pragma once
// An Ability Hand that speaks PSYONIC's UART API byte for byte (ability_hand_codec.hpp) over a
// file descriptor (a pty master or a serial device), driven by plant_sim's six-DoF hand with
// the Ability Hand parameters, with faults that can be injected (docs/hardware.md).
// Behaviour of the real hand it reproduces: one reply per valid command frame, API mode entered
// on the first valid frame and left 300 ms after the last one (duty 0: the worm-geared digits
// hold) or at once on header 0x7C, replies stuffed when stuffing is on.
#include <array>
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <mutex>
#include <string>

#include "digitus/gateway/ability_hand_codec.hpp"
#include "digitus/plant_sim/hand.hpp"

namespace digitus::hand_emulator {

namespace ah = gateway::ahand;

/// Injectable faults; each applies to the next `count` replies (kDisconnect: for a duration).
enum class Fault : std::uint8_t {
  kBadChecksum,  ///< the reply's checksum byte is wrong
  kDropReply,    ///< no reply at all
  kLateReply,    ///< the reply leaves late_s after the command
  kGarbage,      ///< garbage bytes (with flag and escape characters) before the reply
  kSplitFrame,   ///< the reply in two writes, split_pause_s apart
  kDisconnect,   ///< the line is dead for duration_s: nothing read, nothing sent
  kFrozen,       ///< the reply repeats the values of the last one before the fault
  kOverLimit,    ///< over-limit bits (mask) set in the reply
  kCount
};
const char* to_string(Fault f) noexcept;
/// "bad-checksum" | "drop" | "late" | "garbage" | "split" | "disconnect" | "frozen" |
/// "over-limit"; throws ConfigError listing them.
Fault parse_fault(const std::string& name);

struct EmulatorOptions {
  std::uint8_t address = ah::kDefaultAddress;
  bool stuffing = true;     ///< PPP framing of commands and replies (settings 46/47)
  double watchdog_s = 0.3;  ///< API mode left this long after the last valid frame
  double current_units_per_amp = ah::kDefaultCurrentUnitsPerAmp;
  double idle_gap_s = 0.0005;           ///< without stuffing: a frame ends after this idle time
  double late_s = 0.015;                ///< kLateReply delay
  double split_pause_s = 0.002;         ///< kSplitFrame pause between the halves
  std::size_t garbage_bytes = 7;        ///< kGarbage
  std::uint8_t over_limit_mask = 0x21;  ///< kOverLimit (wire bits)
  std::string log_path;  ///< plant CSV (t,finger,setpoint,position,duty,current,energy), "" none
  std::uint64_t seed = 1;
};

/// Counters (read from any thread).
struct EmulatorStats {
  std::atomic<std::uint64_t> frames{0};      ///< valid command frames
  std::atomic<std::uint64_t> bad_frames{0};  ///< checksum / length / header / address
  std::atomic<std::uint64_t> replies{0};
  std::atomic<std::uint64_t> faults{0};  ///< replies a fault changed or suppressed
  std::atomic<std::uint64_t> exits{0};   ///< 0x7C frames
  std::atomic<std::uint64_t> watchdog_exits{0};
  std::atomic<bool> api_mode{false};
};

class HandEmulator {
 public:
  /// Throws ConfigError for invalid hand parameters.
  explicit HandEmulator(EmulatorOptions o,
                        const plant_sim::HandParams& hand = plant_sim::ability_hand_params());
  ~HandEmulator();
  HandEmulator(const HandEmulator&) = delete;
  HandEmulator& operator=(const HandEmulator&) = delete;

  /// Serves fd (not owned, non-blocking) until stop: reads commands, advances the physics on
  /// the wall clock, replies. Returns 0.
  int run(int fd, const std::atomic<bool>& stop);

  /// The next `count` replies get fault f (kDisconnect: the line is dead for duration_s).
  void inject(Fault f, int count = 1, double duration_s = 0.0);
  /// Touch readings the replies carry (12-bit), in the wire's sensor order.
  void set_touch(const std::array<std::uint16_t, ah::kTouchSensors>& t);
  /// Finger angles now (Digitus ids and signs, deg) and the duty being applied.
  std::array<double, kFingerCount> position_deg() const;
  std::array<double, kFingerCount> duty_pct() const;
  const EmulatorStats& stats() const noexcept { return stats_; }

 private:
  void advance(std::uint64_t now_ns) noexcept;
  void on_frame(int fd, const std::uint8_t* b, std::size_t n, std::uint64_t now_ns) noexcept;
  void reply(int fd, std::uint64_t now_ns) noexcept;
  void send(int fd, const std::uint8_t* b, std::size_t n) noexcept;
  void log_row(double t) noexcept;
  bool take_fault(Fault f) noexcept;

  EmulatorOptions o_;
  mutable std::mutex mutex_;  // hand, duties, faults: the loop and the test thread
  plant_sim::Hand hand_;
  std::array<double, kFingerCount> duty_{};
  std::array<int, static_cast<std::size_t>(Fault::kCount)> pending_{};
  std::uint64_t dead_until_ns_ = 0;
  std::array<std::uint16_t, ah::kTouchSensors> touch_{};
  ah::Reply frozen_{};
  bool have_frozen_ = false;
  int variant_ = 2;
  std::uint64_t last_ns_ = 0;
  std::uint64_t start_ns_ = 0;
  std::uint64_t last_valid_ns_ = 0;
  std::uint64_t late_due_ns_ = 0;  // a late reply waiting
  std::array<std::uint8_t, ah::stuffed_capacity(ah::kMaxReplyBytes) + 64> late_buf_{};
  std::size_t late_len_ = 0;
  std::uint64_t rng_;
  std::FILE* log_ = nullptr;
  EmulatorStats stats_;
};

}  // namespace digitus::hand_emulator
