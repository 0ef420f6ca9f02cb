#include "digitus/trajectory_node/trajectory_node.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <set>

#include "digitus/common/error.hpp"

namespace digitus::trajectory_node {

using Clock = bus::Trigger::Clock;

void TrajectoryNodeConfig::validate() const {
  if (fingers.empty()) throw ConfigError("trajectory node: 'fingers' must not be empty");
  std::set<std::uint8_t> seen;
  for (auto f : fingers)
    if (f >= bus::kFingerCount || !seen.insert(f).second)
      throw ConfigError("trajectory node: 'fingers' must be distinct ids 0..5");
  if (!(status_period_s > 0 && status_period_s <= 60))
    throw ConfigError("trajectory node: 'status_period_s' must be in (0, 60] s");
  if (node_name.empty() || node_name.size() > 31)
    throw ConfigError("trajectory node: 'node_name' must have 1..31 characters");
}

TrajectoryNode::TrajectoryNode(bus::Participant& p, const trajectory::GraspLibrary& library,
                               const trajectory::GeneratorConfig& generator,
                               std::vector<trajectory::ScriptEvent> script,
                               TrajectoryNodeConfig config, trajectory::SetpointProfile setpoints,
                               node::Dispatch dispatch)
    : config_(std::move(config)),
      initial_generator_(library, generator, std::move(script), std::move(setpoints)),
      generator_(initial_generator_),
      window_writer_(p) {
  config_.validate();
  node::ExecutorOptions eo;
  eo.name = config_.node_name;
  eo.status_period_s = config_.status_period_s;
  eo.dispatch = dispatch;
  exec_ = std::make_unique<node::Executor>(p, eo);
  exec_->set_ready([this] { return ready(); });
  exec_->set_step([this](const node::StepContext&) { return step(); });
  exec_->set_status([this](bus::NodeStatus& st) { fill_status(st); });
  exec_->set_deadline_misses(&skipped_ticks_);
  clock_reader_ = std::make_unique<bus::Reader<bus::SimClock>>(
      p, exec_->input(bus::ReaderOptions<bus::SimClock>{}));
  intent_reader_ = std::make_unique<bus::Reader<bus::GraspIntent>>(p);
  bus::ReaderOptions<bus::FingerState> so;
  so.on_sample = [this](const bus::FingerState& m) {
    if (m.finger < bus::kFingerCount) state_in_[m.finger].publish(m);
  };
  state_reader_ = std::make_unique<bus::Reader<bus::FingerState>>(p, so);
}

TrajectoryNode::~TrajectoryNode() {
  clock_reader_.reset();
  intent_reader_.reset();
  state_reader_.reset();
}

bool TrajectoryNode::ready() noexcept {
  bus::SimClock clk;
  if (clock_reader_->take_new(clk)) {
    if (have_epoch_ && clk.epoch != epoch_) {
      // The plant restarted: its ticks count from 0 again, and so does the timeline (a fresh
      // copy of the generator; allocates, once per restart, off the per-tick path).
      ++epoch_changes_;
      last_tick_ = -1;
      have_clock_ = false;
      generator_.emplace(initial_generator_);
      node::logf("[%s] the plant restarted (session %u -> %u): timeline from tick 0\n",
                 config_.node_name.c_str(), static_cast<unsigned>(epoch_),
                 static_cast<unsigned>(clk.epoch));
    }
    epoch_ = clk.epoch;
    have_epoch_ = true;
    if (static_cast<std::int64_t>(clk.tick) > last_tick_) {
      clock_ = clk;
      have_clock_ = true;
    }
  }
  return have_clock_;
}

int TrajectoryNode::spin_once(Clock::time_point deadline) {
  const auto ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(deadline.time_since_epoch()).count();
  published_ = 0;
  (void)exec_->spin_once(static_cast<std::uint64_t>(ns));
  return published_;
}

bool TrajectoryNode::step() noexcept {
  published_ = 0;
  if (!ready()) return false;
  have_clock_ = false;
  const auto k = static_cast<std::int64_t>(clock_.tick);
  if (last_tick_ >= 0 && k > last_tick_ + 1) {
    // Clock ticks that came while this node was late (keep last 1): their windows never go
    // out. An incident, so the flight recorder dumps this node's side of it.
    const auto n = static_cast<std::uint64_t>(k - last_tick_ - 1);
    skipped_ticks_ += n;
    char cause[48];
    std::snprintf(cause, sizeof cause, "skipped clock x%llu", static_cast<unsigned long long>(n));
    exec_->recorder().incident(static_cast<std::uint64_t>(last_tick_ + 1), cause, node::now_ns());
  }
  last_tick_ = k;
  // Inputs first (latest values), then the tick: the generator replans from measured angles.
  bus::GraspIntent intent;
  if (intent_reader_->take_new(intent)) {
    ++intents_;
    generator_->on_intent(static_cast<int>(intent.grasp_id), static_cast<double>(intent.confidence));
  }
  for (std::size_t f = 0; f < bus::kFingerCount; ++f) {
    bus::FingerState st;
    if (state_in_[f].take_new(st) && std::isfinite(st.position_deg))
      generator_->on_state(f, st.position_deg);
  }
  last_status_ = generator_->tick(k, out_);
  if (last_status_ == trajectory::TickStatus::kUnknownGrasp ||
      last_status_ == trajectory::TickStatus::kIntentIgnored)
    ++bad_intents_;
  int n = 0;
  bus::TrajectoryWindow w;
  for (auto f : config_.fingers) {
    w.finger = f;
    w.tick = static_cast<std::uint64_t>(k);
    w.dt = out_.dt;
    w.seq = ++seq_;
    w.setpoints_deg.size = static_cast<std::uint32_t>(std::min<int>(out_.n, bus::kMaxWindow));
    std::copy_n(out_.w[f].begin(), w.setpoints_deg.size, w.setpoints_deg.data.begin());
    w.stamp_ns = node::now_ns();
    // One message per reader for all fingers' windows of the tick (flushed below).
    if (window_writer_.write(w, bus::Writer<bus::TrajectoryWindow>::Send::kBatch) ==
        bus::WriteStatus::kOk)
      ++n;
    else
      ++write_errors_;
  }
  window_writer_.flush();
  exec_->recorder().mark(static_cast<std::uint64_t>(k), node::Hop::kWindowWritten, node::now_ns());
  exec_->end_tick(static_cast<std::uint64_t>(k));  // rusage, and a dump that is due
  published_ = n;
  return true;
}

void TrajectoryNode::fill_status(bus::NodeStatus& st) noexcept {
  st.mode = last_tick_ < 0
                ? bus::NodeStatus::kInit
                : (write_errors_ > 0 ? bus::NodeStatus::kDegraded : bus::NodeStatus::kRunning);
  char text[128];
  std::snprintf(text, sizeof(text), "tick %lld, intents %llu (rejected %llu), script %s, last %s",
                static_cast<long long>(last_tick_), static_cast<unsigned long long>(intents_),
                static_cast<unsigned long long>(bad_intents_),
                generator_->script_finished() ? "done" : "running",
                trajectory::to_string(last_status_).data());
  (void)st.text.assign(std::string_view(text, std::min<std::size_t>(std::strlen(text), 127)));
}

bus::NodeStatus TrajectoryNode::make_status() { return exec_->make_status(); }

void TrajectoryNode::publish_status() { exec_->publish_status(); }

int TrajectoryNode::run(const node::StopFlag& stop) {
  (void)exec_->run(stop);
  const bus::NodeStatus st = make_status();
  node::logf("%s: stopped; step median %.1f us, p99 %.1f us, max %.1f us; %s\n",
             config_.node_name.c_str(), st.step_median_us, st.step_p99_us, st.step_max_us,
             st.text.c_str());
  return 0;
}

}  // namespace digitus::trajectory_node
