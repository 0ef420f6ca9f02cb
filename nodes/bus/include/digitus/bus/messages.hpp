#pragma once
// The project's own plain message structs, one per topic type of idl/digitus.idl. Nodes use
// only these; the vendor adapters convert them to and from the generated types. Every struct
// is trivially copyable and fixed-size (bounded sequences are an array plus a length), so the
// bus hands them between threads without allocating.
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <cstring>
#include <string_view>

#include "digitus/common/fingers.hpp"

namespace digitus::bus {

/// Finger ids, the key of the per-finger topics (ARCHITECTURE.md section 2).
enum class Finger : std::uint8_t {
  kThumb = 0,
  kIndex = 1,
  kMiddle = 2,
  kRing = 3,
  kLittle = 4,
  kThumbAbduction = 5
};
using digitus::kFingerCount;  // digitus/common/fingers.hpp
inline constexpr std::size_t kMaxWindow = 64;
inline constexpr std::size_t kMaxEmgChannels = 8;
inline constexpr std::size_t kMaxEmgSamples = 64;
inline constexpr std::size_t kMaxEmgValues = kMaxEmgChannels * kMaxEmgSamples;
/// Verdicts the gateway counts (GatewayStatus::verdicts): accepted, accepted_safe,
/// unknown_finger, not_finite, out_of_range, stale, future, out_of_sequence, wrong_owner,
/// no_state.
inline constexpr std::size_t kGatewayVerdicts = 10;
inline constexpr std::array<const char*, kGatewayVerdicts> kGatewayVerdictNames = {
    "accepted", "accepted_safe", "unknown_finger", "not_finite",      "out_of_range",
    "stale",    "future",        "out_of_sequence", "wrong_owner", "no_state"};

/// Name of a finger ("thumb", ..., "thumb_abduction"); "?" when out of range.
using digitus::finger_name;

/// A bounded sequence: capacity N fixed at compile time, length `size`. A length above N is
/// representable on purpose, so that writing it is a reported error, never a truncation.
template <class T, std::size_t N>
struct Bounded {
  static constexpr std::size_t kCapacity = N;
  std::array<T, N> data{};
  std::uint32_t size = 0;

  /// Appends a value; false (and unchanged) when full.
  [[nodiscard]] bool push_back(const T& v) {
    if (size >= N) return false;
    data[size++] = v;
    return true;
  }
  [[nodiscard]] bool valid() const { return size <= N; }
  const T* begin() const { return data.data(); }
  const T* end() const { return data.data() + (size <= N ? size : N); }
  T& operator[](std::size_t i) { return data[i]; }
  const T& operator[](std::size_t i) const { return data[i]; }
};

/// A bounded string of at most N characters (IDL string<N>), always NUL-terminated.
template <std::size_t N>
struct FixedString {
  static constexpr std::size_t kCapacity = N;
  std::array<char, N + 1> chars{};

  /// Sets the text; false (and unchanged) when longer than N.
  [[nodiscard]] bool assign(std::string_view s) {
    if (s.size() > N) return false;
    std::memcpy(chars.data(), s.data(), s.size());
    chars[s.size()] = '\0';
    return true;
  }
  std::string_view view() const { return std::string_view(chars.data()); }
  const char* c_str() const { return chars.data(); }
};

/// emg/frames: a block of EMG samples, channel-major: data[c * samples + s].
struct EmgFrame {
  std::uint64_t stamp_ns = 0;
  std::uint64_t seq = 0;
  std::uint16_t channels = 0;
  std::uint16_t samples = 0;
  float sample_rate_hz = 0.0F;
  Bounded<float, kMaxEmgValues> data;
};

/// intent/grasp: the classified grasp (written with exclusive ownership).
struct GraspIntent {
  std::uint64_t stamp_ns = 0;
  std::uint64_t seq = 0;
  std::uint16_t grasp_id = 0;
  FixedString<31> grasp_name;
  float confidence = 0.0F;
  float strength = 0.0F;
  FixedString<31> source;
};

/// trajectory/window (key finger): set points in degrees for ticks tick, tick+1, ...
struct TrajectoryWindow {
  std::uint8_t finger = 0;
  std::uint64_t stamp_ns = 0;
  std::uint64_t seq = 0;
  std::uint64_t tick = 0;
  double dt = 0.0;
  Bounded<double, kMaxWindow> setpoints_deg;
};

/// finger/command (key finger): the duty a finger controller computed for `tick`.
struct MotorCommand {
  std::uint8_t finger = 0;
  std::uint64_t stamp_ns = 0;
  std::uint64_t seq = 0;
  std::uint64_t tick = 0;
  double duty_pct = 0.0;
  std::uint32_t controller_id = 0;
};

/// finger/state (key finger): measured state at `tick`.
struct FingerState {
  std::uint8_t finger = 0;
  std::uint64_t stamp_ns = 0;
  std::uint64_t seq = 0;
  std::uint64_t tick = 0;
  std::uint32_t epoch = 0;  ///< the plant session (EncoderSample::epoch) `tick` counts in
  double position_deg = 0.0;
  double velocity_deg_s = 0.0;
  double current_a = 0.0;
  /// The duty the plant held over [tick - 1, tick) for this finger, as the gateway sent it
  /// (after its clamp, rate limit, joint guard or SAFE): controllers continue from it.
  /// NaN: not reported (a source that does not know it); controllers then keep their own.
  double applied_duty_pct = std::numeric_limits<double>::quiet_NaN();
};

/// plant/actuation: the gateway's validated duty per finger.
struct Actuation {
  static constexpr std::uint32_t kFlagSafeState = 1U << 0;
  static constexpr std::uint32_t kFlagLockstep = 1U << 1;
  std::uint64_t stamp_ns = 0;
  std::uint64_t seq = 0;
  std::uint64_t tick = 0;
  std::uint32_t epoch = 0;  ///< the plant session it answers; a plant applies only its own
  std::array<double, kFingerCount> duty_pct{};
  std::uint32_t flags = 0;
};

/// plant/encoder: raw encoder counts and motor current per finger.
struct EncoderSample {
  std::uint64_t stamp_ns = 0;
  std::uint64_t seq = 0;
  std::uint64_t tick = 0;
  /// The plant's session id, drawn at its start (never 0): ticks count from 0 in each
  /// session, so a new epoch tells the gateway and the controllers that the plant restarted.
  std::uint32_t epoch = 0;
  std::array<std::int32_t, kFingerCount> counts{};
  std::array<double, kFingerCount> current_a{};
};

/// sim/clock: the lockstep plant's clock.
struct SimClock {
  std::uint64_t stamp_ns = 0;
  std::uint64_t seq = 0;
  std::uint64_t tick = 0;
  std::uint32_t epoch = 0;  ///< as EncoderSample::epoch
  double sim_time_s = 0.0;
};

/// system/status (key node): a node's health.
struct NodeStatus {
  enum Mode : std::uint8_t { kInit = 0, kRunning = 1, kDegraded = 2, kFault = 3, kStopped = 4 };
  FixedString<31> node;
  std::uint64_t stamp_ns = 0;
  std::uint64_t seq = 0;
  std::uint8_t mode = kInit;
  double step_median_us = 0.0;
  double step_p99_us = 0.0;
  double step_max_us = 0.0;
  std::uint64_t deadline_misses = 0;
  FixedString<127> text;
};

/// system/gateway: per-finger mode (0 off, 1 active, 2 safe) and fault counters.
struct GatewayStatus {
  std::uint64_t stamp_ns = 0;
  std::uint64_t seq = 0;
  std::array<std::uint8_t, kFingerCount> mode{};
  std::uint64_t stale_commands = 0;
  std::uint64_t invalid_commands = 0;
  std::uint64_t deadline_misses = 0;
  std::uint64_t liveliness_losses = 0;
  std::uint64_t clamped_commands = 0;
  std::array<std::uint64_t, kFingerCount> safe_transitions{};  ///< per finger, exact
  std::array<std::uint64_t, kFingerCount> rejected{};          ///< per finger
  /// Commands of all fingers by verdict, indexed by gateway::Verdict (kGatewayVerdicts).
  std::array<std::uint64_t, kGatewayVerdicts> verdicts{};
};

/// system/estop: latches every node into its safe state while engaged.
struct EmergencyStop {
  std::uint64_t stamp_ns = 0;
  std::uint64_t seq = 0;
  bool engaged = false;
  FixedString<31> source;
  FixedString<127> reason;
};

// ---- one list of every message's fields -------------------------------------------------
// Each message's fields, in idl/digitus.idl's order and with its names. The vendor adapters'
// conversions and the JSON codec expand these lists, so a field is declared three times in
// all: the IDL, the struct above, and here (a compile error names any that disagree).
#define DIGITUS_FIELDS_EmgFrame(F) F(stamp_ns) F(seq) F(channels) F(samples) F(sample_rate_hz) F(data)
#define DIGITUS_FIELDS_GraspIntent(F) \
  F(stamp_ns) F(seq) F(grasp_id) F(grasp_name) F(confidence) F(strength) F(source)
#define DIGITUS_FIELDS_TrajectoryWindow(F) F(finger) F(stamp_ns) F(seq) F(tick) F(dt) F(setpoints_deg)
#define DIGITUS_FIELDS_MotorCommand(F) \
  F(finger) F(stamp_ns) F(seq) F(tick) F(duty_pct) F(controller_id)
#define DIGITUS_FIELDS_FingerState(F)                                                    \
  F(finger) F(stamp_ns) F(seq) F(tick) F(epoch) F(position_deg) F(velocity_deg_s) F(current_a) \
      F(applied_duty_pct)
#define DIGITUS_FIELDS_Actuation(F) F(stamp_ns) F(seq) F(tick) F(epoch) F(duty_pct) F(flags)
#define DIGITUS_FIELDS_EncoderSample(F) F(stamp_ns) F(seq) F(tick) F(epoch) F(counts) F(current_a)
#define DIGITUS_FIELDS_SimClock(F) F(stamp_ns) F(seq) F(tick) F(epoch) F(sim_time_s)
#define DIGITUS_FIELDS_NodeStatus(F)                                                      \
  F(node) F(stamp_ns) F(seq) F(mode) F(step_median_us) F(step_p99_us) F(step_max_us) \
      F(deadline_misses) F(text)
#define DIGITUS_FIELDS_GatewayStatus(F)                                                  \
  F(stamp_ns) F(seq) F(mode) F(stale_commands) F(invalid_commands) F(deadline_misses) \
      F(liveliness_losses) F(clamped_commands) F(safe_transitions) F(rejected) F(verdicts)
#define DIGITUS_FIELDS_EmergencyStop(F) F(stamp_ns) F(seq) F(engaged) F(source) F(reason)
/// Every message type, for code generated per type (X(T) for each).
#define DIGITUS_MESSAGE_TYPES(X)                                                          \
  X(EmgFrame) X(GraspIntent) X(TrajectoryWindow) X(MotorCommand) X(FingerState) X(Actuation) \
      X(EncoderSample) X(SimClock) X(NodeStatus) X(GatewayStatus) X(EmergencyStop)

/// Calls f(name, field) for each field of m, in IDL order (m may be const).
#define DIGITUS_VISIT_FIELD_(n) f(#n, m.n);
#define DIGITUS_DEFINE_VISIT_(T)                \
  template <class F>                            \
  void visit_fields(T& m, F&& f) {              \
    DIGITUS_FIELDS_##T(DIGITUS_VISIT_FIELD_)    \
  }                                             \
  template <class F>                            \
  void visit_fields(const T& m, F&& f) {        \
    DIGITUS_FIELDS_##T(DIGITUS_VISIT_FIELD_)    \
  }
DIGITUS_MESSAGE_TYPES(DIGITUS_DEFINE_VISIT_)
#undef DIGITUS_DEFINE_VISIT_
#undef DIGITUS_VISIT_FIELD_

}  // namespace digitus::bus
