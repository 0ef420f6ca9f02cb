#pragma once
// digitus-plant: the six-DoF simulated hand of plant_sim/ as a bus participant. It owns the
// stack's one tick counter: every tick it publishes SimClock{k} and EncoderSample{k}, then
// holds the latest validated Actuation over [k, k+1) (zero-order hold). docs/plant-node.md.
#include <array>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>

#include "digitus/bus/participant.hpp"
#include "digitus/node/executor.hpp"
#include "digitus/node/runtime.hpp"
#include "digitus/plant_sim/hand.hpp"

namespace digitus::plant {

inline constexpr std::size_t kFingers = plant_sim::kNumFingers;

enum class ClockMode : std::uint8_t { kWall, kLockstep };

/// Plant node settings; in-class defaults are the embedded defaults.
struct PlantConfig {
  ClockMode mode = ClockMode::kWall;
  double ts_s = 0.01;
  std::uint64_t ticks = 0;   ///< stop after this many steps (0: no limit)
  double duration_s = 0.0;   ///< stop after this much simulated time (0: no limit)
  std::string hand_file;     ///< plant_sim HandParams YAML ("" = defaults)
  std::uint64_t seed = 1;
  std::array<double, kFingers> initial_deg{};
  std::array<bool, kFingers> logged{true, true, true, true, true, true};  ///< CSV rows
  std::string log_path;      ///< CSV log ("" = none)
  int hold_ticks = 2;        ///< wall: no valid Actuation for this many ticks -> duty 0
  double status_period_s = 0.1;
  double lockstep_announce_s = 0.2;  ///< lockstep: re-announce tick k while waiting
  double startup_wait_s = 10.0;      ///< lockstep: wait this long for a gateway reader
  std::string name = "plant";

  /// Throws ConfigError naming the field and the allowed range.
  void validate() const;
};

/// YAML file -> config (ConfigError naming file, line and key). Empty path: defaults.
PlantConfig load_plant_config(const std::string& path);
std::string to_yaml(const PlantConfig& c);

/// The bus-free part: the hand, the tick, the actuation rules and the CSV row. Per-cycle
/// methods never throw and never allocate.
class PlantCore {
 public:
  /// hand params validated by plant_sim (ConfigError). epoch: this session's id, carried in
  /// every EncoderSample and SimClock; 0 = draw a random non-zero one.
  PlantCore(const PlantConfig& config, const plant_sim::HandParams& hand,
            std::uint32_t epoch = 0);

  /// EncoderSample and SimClock of the current tick k.
  void sample(bus::EncoderSample& enc, bus::SimClock& clock, std::uint64_t now_ns) const noexcept;
  /// Offers an Actuation; returns true when it is accepted for the coming step: tick k, or
  /// (wall) k-1, of this session (epoch). Older ticks and other sessions' actuations are
  /// stale: ignored and counted. Non-finite duties -> 0.
  [[nodiscard]] bool offer(const bus::Actuation& a) noexcept { return offer_at(a, 0.0); }
  /// Wall mode: the Actuation arrived at fraction `frac` (0..1) of the current tick and takes
  /// effect from then on; the hand holds the previous duties until then (ARCHITECTURE.md
  /// section 3: in wall mode u(k) takes effect when it arrives). Up to 8 switches per tick.
  [[nodiscard]] bool offer_at(const bus::Actuation& a, double frac) noexcept;
  /// Steps the hand over [k, k+1) with the held duties; k -> k+1. Writes one CSV row per
  /// logged finger for tick k first (when log is not null).
  void step(std::FILE* log) noexcept;
  /// Set point of finger f for tick k, from the newest trajectory window (NaN if unknown).
  void set_window(const bus::TrajectoryWindow& w) noexcept;

  [[nodiscard]] std::uint64_t tick() const noexcept { return tick_; }
  [[nodiscard]] std::uint32_t epoch() const noexcept { return epoch_; }
  [[nodiscard]] const std::array<double, kFingers>& duty() const noexcept { return duty_; }
  [[nodiscard]] bool has_actuation_for_tick() const noexcept { return have_k_; }
  [[nodiscard]] std::uint64_t stale() const noexcept { return stale_; }
  [[nodiscard]] std::uint64_t holds_expired() const noexcept { return holds_expired_; }
  [[nodiscard]] const plant_sim::Hand& hand() const noexcept { return hand_; }
  /// CSV header line (without newline).
  static const char* csv_header() noexcept;

 private:
  PlantConfig config_;
  plant_sim::Hand hand_;
  std::uint32_t epoch_;
  std::uint64_t tick_ = 0;
  std::array<double, kFingers> duty_{};
  bool have_k_ = false;
  bool has_applied_ = false;
  std::uint64_t applied_tick_ = 0;
  std::uint64_t stale_ = 0;
  std::uint64_t holds_expired_ = 0;
  struct Switch {
    double frac = 0.0;                     ///< until this fraction of the tick ...
    std::array<double, kFingers> duty{};  ///< ... these duties were held
  };
  std::array<Switch, 8> switches_{};
  std::size_t n_switches_ = 0;
  std::array<bus::TrajectoryWindow, kFingers> windows_{};
  std::array<bool, kFingers> has_window_{};
};

/// The node: PlantCore on the bus, wall or lockstep clock.
class PlantNode {
 public:
  PlantNode(bus::Participant& p, const PlantConfig& config,
            node::Dispatch dispatch = node::Dispatch::kThread);
  ~PlantNode();
  /// Runs until stop, --ticks or --duration; returns 0.
  int run(const node::StopFlag& stop);
  const PlantCore& core() const { return core_; }

 private:
  void publish_tick(std::uint64_t now_ns) noexcept;
  void drain_windows() noexcept;
  void fill_status(bus::NodeStatus& n) noexcept;
  bool done() const noexcept;
  bool ready() noexcept;
  bool step(const node::StepContext& ctx) noexcept;
  void finish_tick() noexcept;
  void note_actuation(const bus::Actuation& a) noexcept;

  PlantConfig config_;
  PlantCore core_;
  node::Executor exec_;  // before the inputs
  bus::Reader<bus::Actuation> actuation_;
  bus::Reader<bus::TrajectoryWindow> windows_;
  bus::Writer<bus::EncoderSample> encoder_;
  bus::Writer<bus::SimClock> clock_;
  // The CSV log: rows go through stdio into a ring that a writer thread empties into the
  // file (node::LogSink, kWait: no row is lost), so the loop never waits for the disk.
  int log_fd_ = -1;
  std::unique_ptr<node::LogSink> log_sink_;
  std::FILE* log_ = nullptr;
  std::uint64_t seq_ = 0;
  std::uint64_t tick_start_ns_ = 0;    // wall: when the current tick was published
  std::uint64_t last_publish_ns_ = 0;
  bool started_ = false;
  bus::Actuation pending_{};  // taken by ready(), offered by step()
  bool have_pending_ = false;
  std::uint64_t skipped_ticks_ = 0;  // wall: ticks run but not published (a late timer)
};

}  // namespace digitus::plant
