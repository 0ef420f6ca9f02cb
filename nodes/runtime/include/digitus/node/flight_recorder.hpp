#pragma once
// A latency flight recorder (issue 10, part 4): every node keeps, in a ring sized at configure
// time, the last N ticks of the times at which it saw each hop of the control chain, its
// rusage deltas (context switches, page faults, CPU time) and its timer lateness. On an
// incident (a deadline miss, a SAFE transition, a late tick) it waits `after` more ticks and
// then writes that window, before and after the incident, as ONE line to its log:
//
//   flight: {"node":"gateway","pid":123,"incident":{...},"ticks":[{"tick":800,...},...]}
//
// digitus-launch joins the lines of all nodes into one timeline per incident (docs/launch.md,
// "Incidents (flight recorder)"). Times are absolute CLOCK_MONOTONIC ns (node::now_ns()), the
// same clock in every process of one machine, so hops of different processes compare.
//
// Per-cycle methods are noexcept and never allocate; the ring and the line buffer are
// allocated in the constructor. Not thread-safe: call every method from the node's loop
// thread (stamp a receive time in a DDS callback if you want it, and mark it from the loop).
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

#include "digitus/node/log_sink.hpp"

namespace digitus::node {

/// The hops of the control chain, in chain order. A tick k flows: the plant wakes
/// (kTimerWake) and writes EncoderSample k, the gateway turns it into FingerState k, the
/// trajectory writes the set-point window of tick k, the controller steps on both and writes
/// MotorCommand k, the gateway shapes it into Actuation k, the
/// plant applies it. Each process marks only its own events (what it received, stepped and
/// wrote; the join pairs X_received with the upstream X_written); step start/end are its own.
enum class Hop : std::uint8_t {
  kEncoderWritten,     ///< plant wrote EncoderSample k
  kEncoderReceived,    ///< gateway got EncoderSample k
  kStateWritten,       ///< gateway wrote FingerState k
  kStateReceived,      ///< controller got FingerState k
  kWindowWritten,      ///< trajectory wrote TrajectoryWindow k (from the plant's SimClock k)
  kWindowReceived,     ///< controller got TrajectoryWindow k (its step waits for it)
  kStepStart,          ///< this node's step for tick k began
  kStepEnd,            ///< this node's step for tick k ended
  kCommandWritten,     ///< controller wrote MotorCommand k
  kCommandReceived,    ///< gateway got MotorCommand k
  kActuationWritten,   ///< gateway wrote Actuation k
  kActuationReceived,  ///< plant got Actuation k
  kTimerWake,          ///< a periodic node woke on its timer for tick k (the plant's tick)
};
inline constexpr std::size_t kHopCount = 13;

/// snake_case name of a hop ("encoder_written", ...), the key in the dump; "unknown" if out of
/// range.
const char* to_string(Hop hop) noexcept;
/// The hop named `name` (as to_string gives it); false when there is none.
bool hop_from_string(std::string_view name, Hop& hop) noexcept;

/// The rusage of one tick: deltas since the previous sample (sample_rusage).
struct RusageDelta {
  std::uint64_t nivcsw = 0;  ///< involuntary context switches (preempted)
  std::uint64_t nvcsw = 0;   ///< voluntary context switches (blocked, slept)
  std::uint64_t minflt = 0;  ///< minor page faults
  std::uint64_t majflt = 0;  ///< major page faults (disk)
  std::uint64_t cpu_ns = 0;  ///< user + system CPU time of the whole process
};

struct FlightRecorderOptions {
  std::size_t capacity = 256;  ///< ticks kept in the ring (>= 2)
  std::size_t after = 32;      ///< ticks to wait after an incident before dumping (< capacity)
  /// Ticks before the incident in a dump (at most capacity - after - 1 are still in the ring
  /// when the dump is written). Keeps a dump line well below 64 KiB.
  std::size_t before = 64;
  /// The dump budget, a token bucket: up to max_dumps dumps in a row, and one more for every
  /// refill_ticks ticks since (0: never, max_dumps per run). Incidents with the budget used up
  /// are only counted. 1000 ticks is 1 s at 1 kHz: a storm writes at most one dump line
  /// (< 64 KiB) per second per node, and an incident late in a long run still gets its dump.
  std::size_t max_dumps = 20;
  std::uint64_t refill_ticks = 1000;
};

/// The recorder of one node process. Dumps on the node's log (a LogSink: the loop never waits
/// for the log's reader), one line each.
class FlightRecorder {
 public:
  /// Longest node name kept (NodeStatus.node's limit); longer names are cut.
  static constexpr std::size_t kMaxName = 31;
  /// Longest incident cause kept, e.g. "deadline index", "late 3.2ms".
  static constexpr std::size_t kMaxCause = 47;
  /// Distinct causes listed per dump; further ones count in the total only.
  static constexpr std::size_t kMaxCauses = 4;
  /// Size of the dump line buffer: a dump stops adding ticks before it would exceed this.
  static constexpr std::size_t kLineBytes = 64 * 1024;

  /// Configure time: allocates the ring and the line buffer. ConfigError when capacity < 2 or
  /// after >= capacity.
  explicit FlightRecorder(std::string_view node, std::size_t capacity = 256,
                          std::size_t after = 32);
  FlightRecorder(std::string_view node, const FlightRecorderOptions& options);

  /// Records that this process saw `hop` of tick `tick` at `t_ns`. A hop seen several times in
  /// a tick (six fingers' commands) keeps the last time and counts. The ring slot of a tick is
  /// tick % capacity; a slot holding an older tick is reset first, a mark for a tick up to 3
  /// rings older than the slot's (a very late sample) is dropped; one older still means the
  /// tick sequence restarted (a restarted plant) and takes the slot.
  void mark(std::uint64_t tick, Hop hop, std::uint64_t t_ns) noexcept;
  /// The timer lateness of tick `tick` (woke late_ns after it was due; negative = early).
  void lateness(std::uint64_t tick, std::int64_t late_ns) noexcept;
  /// getrusage(RUSAGE_SELF), one syscall: stores in tick `tick` the deltas since the previous
  /// call (the first call: since construction) and the time of the sample. Once per tick.
  void sample_rusage(std::uint64_t tick) noexcept;
  /// What sample_rusage stores, with the delta and sample time given (tests, other sources).
  void record_rusage(std::uint64_t tick, const RusageDelta& delta, std::uint64_t t_ns) noexcept;
  /// Arms a dump of the window around `tick`. Incidents within `after` ticks of an armed
  /// one merge into its dump (counted, distinct causes listed); one later than that is queued
  /// and armed once the first dump is written. With the dump budget used up (max_dumps,
  /// refill_ticks) or a dump armed and one queued, incidents are only counted (suppressed()).
  void incident(std::uint64_t tick, const char* cause, std::uint64_t t_ns) noexcept;
  /// Writes the armed dump once `after` ticks have passed since its incident. Call once per
  /// tick; without an armed incident it is a single comparison. A dump formats ~100 ticks
  /// (~100 us) and queues one line on `out` (nullptr: counted, not written).
  void poll(std::uint64_t current_tick, LogSink* out) noexcept;
  /// Writes the armed dump now (up to the newest tick seen), and a line counting suppressed
  /// incidents if any. Call at shutdown.
  void flush(LogSink* out) noexcept;

  bool armed() const noexcept { return armed_.on; }
  std::size_t dumps() const noexcept { return dumps_; }
  std::uint64_t suppressed() const noexcept { return suppressed_; }
  std::uint64_t dropped_marks() const noexcept { return dropped_; }
  const FlightRecorderOptions& options() const noexcept { return options_; }

 private:
  struct Slot {
    std::uint64_t tick = 0;
    bool used = false;
    std::uint64_t t_ns[kHopCount] = {};
    std::uint32_t count[kHopCount] = {};
    bool has_late = false;
    std::int64_t late_ns = 0;
    bool has_rusage = false;
    RusageDelta rusage;
    std::uint64_t rusage_t_ns = 0;
  };
  struct Cause {
    char text[kMaxCause + 1] = {};
    std::uint32_t count = 0;
  };
  // An incident waiting for its dump, with those merged into it.
  struct Pending {
    bool on = false;
    std::uint64_t tick = 0, last_tick = 0, t_ns = 0;
    std::uint32_t count = 0;
    Cause causes[kMaxCauses];
    std::size_t n_causes = 0;
    void start(std::uint64_t k, const char* cause, std::uint64_t t) noexcept;
    void merge(std::uint64_t k, const char* cause) noexcept;
  };

  Slot* slot_for(std::uint64_t tick) noexcept;
  void refill(std::uint64_t tick) noexcept;  // the dump budget at tick `tick`
  bool format_dump(const Pending& inc, std::uint64_t from, std::uint64_t to) noexcept;
  void dump(std::uint64_t to_tick, LogSink* out) noexcept;

  FlightRecorderOptions options_;
  char name_[kMaxName + 1] = {};
  long pid_ = 0;
  std::vector<Slot> ring_;
  std::vector<char> line_;
  std::size_t line_len_ = 0;
  bool have_newest_ = false;
  std::uint64_t newest_ = 0;
  std::uint64_t dropped_ = 0;
  // getrusage at the previous sample: the deltas are taken against it.
  RusageDelta prev_rusage_;
  Pending armed_;  // the incident whose dump comes next
  Pending next_;   // one that came after armed_'s window before that dump was written
  std::size_t dumps_ = 0;
  std::uint64_t suppressed_ = 0;
  // The dump budget: tokens left, and the tick from which the next refill counts.
  std::size_t tokens_ = 0;
  std::uint64_t refill_from_ = 0;
};

}  // namespace digitus::node
