#include "digitus/finger/finger_node.hpp"

#include <sys/stat.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <set>
#include <sstream>

#include "digitus/common/error.hpp"
#include "digitus/trajectory/window_align.hpp"

namespace digitus::finger {
namespace {

using Clock = bus::Trigger::Clock;

std::uint64_t seconds_to_ns(double s) { return static_cast<std::uint64_t>(std::llround(s * 1e9)); }

void require(bool ok, const std::string& field, const std::string& allowed) {
  if (!ok) throw ConfigError("finger node config: '" + field + "' must be " + allowed);
}

std::string where(const std::string& path, const YAML::Node& n, const std::string& key) {
  return path + ":" + std::to_string(n.Mark().line + 1) + ": key '" + key + "'";
}

}  // namespace

// ---------------------------------------------------------------- config

std::vector<std::uint8_t> parse_fingers(const std::string& list) {
  std::vector<std::uint8_t> out;
  if (list == "all") {
    for (std::uint8_t f = 0; f < bus::kFingerCount; ++f) out.push_back(f);
    return out;
  }
  std::stringstream ss(list);
  std::string name;
  while (std::getline(ss, name, ',')) {
    bool found = false;
    for (std::uint8_t f = 0; f < bus::kFingerCount; ++f) {
      if (bus::finger_name(f) == name) {
        if (std::find(out.begin(), out.end(), f) != out.end())
          throw ConfigError("finger '" + name + "' listed twice in '" + list + "'");
        out.push_back(f);
        found = true;
      }
    }
    if (!found)
      throw ConfigError("unknown finger '" + name +
                        "'; allowed: thumb, index, middle, ring, little, thumb_abduction, all");
  }
  if (out.empty()) throw ConfigError("no finger given (e.g. --finger index or --fingers a,b)");
  return out;
}

void FingerNodeConfig::validate() const {
  require(!fingers.empty(), "fingers", "a non-empty list of finger names");
  std::set<std::uint8_t> seen;
  for (auto f : fingers) {
    require(f < bus::kFingerCount, "fingers", "finger ids 0..5");
    require(seen.insert(f).second, "fingers", "distinct");
  }
  require(std::isfinite(channel.ts) && channel.ts > 0 && channel.ts <= 1.0, "ts", "in (0, 1] s");
  require(channel.preview >= 0 && channel.preview < static_cast<int>(bus::kMaxWindow), "preview",
          "in 0..63");
  require(channel.max_window_age >= 0, "max_window_age", ">= 0 ticks");
  require(channel.max_tick_gap >= 0, "max_tick_gap", ">= 0 ticks");
  require(std::isfinite(window_wait_s) && window_wait_s <= 1.0, "window_wait_s",
          "<= 1 s (< 0: ts/2, or 0 at ts < 5 ms)");
  require(std::isfinite(lockstep_wait_s) && lockstep_wait_s >= 0 && lockstep_wait_s <= 60,
          "lockstep_wait_s", "in 0..60 s");
  require(std::isfinite(state_timeout_s) && state_timeout_s <= 10.0, "state_timeout_s",
          "<= 10 s (< 0: 2 ts)");
  require(std::isfinite(status_period_s) && status_period_s > 0 && status_period_s <= 60,
          "status_period_s", "in (0, 60] s");
  require(
      controller.u_min < controller.u_max && controller.u_min >= -100 && controller.u_max <= 100,
      "u_min/u_max", "-100 <= u_min < u_max <= 100");
  require(node_name.size() <= 31, "node_name", "at most 31 characters");
  require(std::isfinite(model_poll_s) && model_poll_s >= 0 && model_poll_s <= 3600, "model_poll_s",
          "in 0..3600 s (0: never)");
  require(std::isfinite(stand_aside_s) && stand_aside_s >= 0 && stand_aside_s <= 60,
          "stand_aside_s", "in 0..60 s (0: never)");
}

double FingerNodeConfig::effective_window_wait() const {
  if (lockstep) return lockstep_wait_s;
  if (window_wait_s >= 0) return window_wait_s;
  return channel.ts >= kWindowWaitMinTs ? channel.ts / 2 : 0.0;
}

double FingerNodeConfig::effective_state_timeout() const {
  return state_timeout_s < 0 ? 2 * channel.ts : state_timeout_s;
}

FingerNodeConfig finger_config_from_yaml(const std::string& path) {
  FingerNodeConfig c;
  const YAML::Node root = node::load_yaml(path);
  node::yaml_check_node_keys(
      root,
      {"fingers", "controller", "ts", "preview", "max_window_age", "max_tick_gap", "window_wait_s",
       "lockstep", "lockstep_wait_s", "state_timeout_s", "status_period_s", "controller_id",
       "node_name", "u_min", "u_max", "gpc", "t_filter", "model_poll_s", "stand_aside_s"},
      path);
  if (const YAML::Node f = root["fingers"]) {  // a list of names, or "a,b" / "all"
    std::string list;
    if (f.IsSequence()) {
      for (const auto& e : f) {
        std::string name;
        try {
          name = e.as<std::string>();
        } catch (const YAML::Exception&) {
          throw ConfigError(where(path, e, "fingers") + ": not a finger name");
        }
        list += (list.empty() ? "" : ",") + name;
      }
    } else {
      node::yaml_get(root, "fingers", list, path);
    }
    c.fingers = parse_fingers(list);
  }
  std::string kind;
  node::yaml_get(root, "controller", kind, path);
  if (!kind.empty()) c.kind = controller::parse_controller_kind(kind);
  node::yaml_get(root, "ts", c.channel.ts, path);
  node::yaml_get(root, "preview", c.channel.preview, path);
  node::yaml_get(root, "max_window_age", c.channel.max_window_age, path);
  node::yaml_get(root, "max_tick_gap", c.channel.max_tick_gap, path);
  node::yaml_get(root, "window_wait_s", c.window_wait_s, path);
  node::yaml_get(root, "lockstep", c.lockstep, path);
  node::yaml_get(root, "lockstep_wait_s", c.lockstep_wait_s, path);
  node::yaml_get(root, "state_timeout_s", c.state_timeout_s, path);
  node::yaml_get(root, "status_period_s", c.status_period_s, path);
  node::yaml_get(root, "controller_id", c.controller_id, path);
  node::yaml_get(root, "node_name", c.node_name, path);
  node::yaml_get(root, "model_poll_s", c.model_poll_s, path);
  node::yaml_get(root, "stand_aside_s", c.stand_aside_s, path);
  node::yaml_get(root, "u_min", c.controller.u_min, path);
  node::yaml_get(root, "u_max", c.controller.u_max, path);
  if (const YAML::Node g = root["gpc"]) {
    node::yaml_check_keys(g, {"n1", "n2", "nu", "alpha", "lambda"}, path);
    auto& p = c.controller.gpc;
    node::yaml_get(g, "n1", p.n1, path);
    node::yaml_get(g, "n2", p.n2, path);
    node::yaml_get(g, "nu", p.nu, path);
    node::yaml_get(g, "alpha", p.alpha, path);
    node::yaml_get(g, "lambda", p.lambda, path);
  }
  node::yaml_get(root, "t_filter", c.controller.t_filter, path);
  return c;
}

std::string to_yaml(const FingerNodeConfig& c) {
  std::ostringstream o;
  o << "fingers: [";
  for (std::size_t i = 0; i < c.fingers.size(); ++i)
    o << (i ? ", " : "") << bus::finger_name(c.fingers[i]);
  o << "]\ncontroller: " << controller::to_string(c.kind) << "\nts: " << c.channel.ts
    << "\npreview: " << c.channel.preview << "\nmax_window_age: " << c.channel.max_window_age
    << "\nmax_tick_gap: " << c.channel.max_tick_gap << "\nwindow_wait_s: " << c.window_wait_s
    << "\nlockstep: " << (c.lockstep ? "true" : "false")
    << "\nlockstep_wait_s: " << c.lockstep_wait_s << "\nstate_timeout_s: " << c.state_timeout_s
    << "\nstatus_period_s: " << c.status_period_s << "\ncontroller_id: " << c.controller_id
    << "\nnode_name: \"" << c.node_name << "\"\nmodel_poll_s: " << c.model_poll_s
    << "\nstand_aside_s: " << c.stand_aside_s << "\nu_min: " << c.controller.u_min
    << "\nu_max: " << c.controller.u_max << "\ngpc: {n1: " << c.controller.gpc.n1
    << ", n2: " << c.controller.gpc.n2 << ", nu: " << c.controller.gpc.nu
    << ", alpha: " << c.controller.gpc.alpha << ", lambda: " << c.controller.gpc.lambda
    << "}\nt_filter: [";
  for (std::size_t i = 0; i < c.controller.t_filter.size(); ++i)
    o << (i ? ", " : "") << c.controller.t_filter[i];
  o << "]\n";
  return o.str();
}

// ---------------------------------------------------------------- node

FingerNode::FingerNode(bus::Participant& p, const controller::CarimaModel& model,
                       FingerNodeConfig config, node::Dispatch dispatch, std::string model_path)
    : config_(std::move(config)),
      command_writer_(p),
      model_(model),
      model_path_(std::move(model_path)) {
  config_.validate();
  if (std::fabs(model.ts - config_.channel.ts) > 1e-9 * config_.channel.ts)
    throw ConfigError("model sample time " + std::to_string(model.ts) +
                      " s differs from the node's ts " + std::to_string(config_.channel.ts) +
                      " s (set 'ts' in the config to the model's)");
  if (config_.node_name.empty() && config_.fingers.size() == bus::kFingerCount) {
    config_.node_name = "finger_all";
  } else if (config_.node_name.empty()) {
    std::string n = "finger";
    for (auto f : config_.fingers) n += "_" + std::string(bus::finger_name(f));
    config_.node_name = n.substr(0, 31);
  }
  slot_of_.fill(-1);
  channels_.reserve(config_.fingers.size());
  for (auto f : config_.fingers) {
    Slot s;
    s.ch = std::make_unique<FingerChannel>(
        f, controller::make_controller(config_.kind, model, config_.controller), config_.channel);
    slot_of_[f] = static_cast<int>(channels_.size());
    channels_.push_back(std::move(s));
  }
  node::ExecutorOptions eo;
  eo.name = config_.node_name;
  eo.status_period_s = config_.status_period_s;
  eo.max_sleep_s = std::min(config_.effective_state_timeout(), 0.05);
  eo.dispatch = dispatch;
  exec_ = std::make_unique<node::Executor>(p, eo);
  exec_->set_ready([this] { return any_ready(); });
  exec_->set_step([this](const node::StepContext& c) { return step(c); });
  exec_->set_next_wake([this] { return next_wake(); });
  exec_->set_status([this](bus::NodeStatus& st) { fill_status(st); });
  exec_->set_deadline_misses(&deadline_misses_);
  // DDS threads route samples by key into per-finger latest-value buffers; the executor wakes
  // (or, listener dispatch, steps) on every sample.
  bus::ReaderOptions<bus::FingerState> so;
  so.on_sample = [this](const bus::FingerState& m) {
    if (m.finger < bus::kFingerCount && slot_of_[m.finger] >= 0)
      state_in_[m.finger].publish(RxState{m, node::now_ns()});
  };
  state_reader_ = std::make_unique<bus::Reader<bus::FingerState>>(p, exec_->input(so));
  bus::ReaderOptions<bus::TrajectoryWindow> wo;
  wo.on_sample = [this](const bus::TrajectoryWindow& m) {
    if (m.finger < bus::kFingerCount && slot_of_[m.finger] >= 0)
      window_in_[m.finger].publish(RxWindow{m, node::now_ns()});
  };
  window_reader_ = std::make_unique<bus::Reader<bus::TrajectoryWindow>>(p, exec_->input(wo));
  // Another command owner of one of our fingers (digitus-commission): stand aside
  // (docs/finger-node.md "Standing aside"). Our own commands carry our controller_id.
  if (config_.stand_aside_s > 0) {
    bus::ReaderOptions<bus::MotorCommand> co;
    co.qos = bus::listen_qos(bus::TypeId::kMotorCommand);
    co.on_sample = [this](const bus::MotorCommand& m) {
      if (m.finger < bus::kFingerCount && slot_of_[m.finger] >= 0 &&
          m.controller_id != config_.controller_id)
        foreign_ns_[m.finger].store(node::now_ns(), std::memory_order_release);
    };
    command_reader_ = std::make_unique<bus::Reader<bus::MotorCommand>>(p, co);
  }
  // system/model requests: queued here (a DDS thread), answered by the model thread. At most
  // 16 wait; more are dropped and said so (a burst of requests is an operator's mistake).
  bus::ReaderOptions<bus::ModelCommand> mo;
  mo.on_sample = [this](const bus::ModelCommand& m) {
    if (!addressed_to(m, config_.node_name, config_.controller_id)) return;
    std::lock_guard<std::mutex> lock(request_mutex_);
    if (requests_.size() < 16) {
      requests_.push_back(m);
    } else {
      node::logf("%s: model request %llu dropped: 16 requests already waiting\n",
                 config_.node_name.c_str(), static_cast<unsigned long long>(m.request_id));
    }
  };
  model_command_reader_ = std::make_unique<bus::Reader<bus::ModelCommand>>(p, mo);
  // The running model's description; with its file, the file's stamp for the reload check.
  running_info_ = describe_model(model, fnv1a64(controller::to_json(model).dump()));
  if (!model_path_.empty()) {
    try {
      const LoadedModel lm = load_checked_model(model_path_, config_.channel.ts);
      running_info_ = lm.info;
    } catch (const std::exception&) {
      // The caller loaded `model` itself (its errors were reported there); keep its info.
    }
    struct stat st {};
    if (::stat(model_path_.c_str(), &st) == 0) {
      file_mtime_ns_ =
          static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1000000000LL + st.st_mtim.tv_nsec;
      file_size_ = static_cast<std::int64_t>(st.st_size);
    }
  }
  staged_.resize(channels_.size());
  set_note("model " + std::string(running_info_.method.data()) + " loaded at start");
}

FingerNode::~FingerNode() {
  state_reader_.reset();  // no callback into this object after here
  window_reader_.reset();
  command_reader_.reset();
  model_command_reader_.reset();
}

void FingerNode::set_note(const std::string& note) {
  std::lock_guard<std::mutex> lock(model_mutex_);
  const std::size_t n = std::min(note.size(), note_.size() - 1);
  std::memcpy(note_.data(), note.data(), n);
  note_[n] = '\0';
}

ModelInfo FingerNode::running_model() const {
  std::lock_guard<std::mutex> lock(model_mutex_);
  return running_info_;
}

bool FingerNode::take_back_staged() {
  // Free the controllers a swap handed back (here, off the control thread).
  std::lock_guard<std::mutex> lock(model_mutex_);
  if (staged_ready_.load(std::memory_order_acquire)) return false;  // not yet taken
  for (auto& c : staged_) c.reset();
  return true;
}

void FingerNode::stamp_file(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return;
  file_mtime_ns_ = static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1000000000LL + st.st_mtim.tv_nsec;
  file_size_ = static_cast<std::int64_t>(st.st_size);
}

FingerNode::Staging FingerNode::stage_model(const std::string& path, bool skip_unchanged,
                                            std::string& why) {
  LoadedModel lm;
  std::vector<std::unique_ptr<controller::FingerController>> designed;
  try {
    lm = load_checked_model(path, config_.channel.ts);
    if (skip_unchanged && lm.info.hash == running_model().hash) return Staging::kUnchanged;
    for (std::size_t i = 0; i < channels_.size(); ++i)
      designed.push_back(controller::make_controller(config_.kind, lm.model, config_.controller));
  } catch (const std::exception& e) {
    ++refusals_;
    const std::string what = e.what();
    // The errors start with the path ("PATH: why"): the note keeps the why.
    why = what.rfind(path + ": ", 0) == 0 ? what.substr(path.size() + 2) : what;
    set_note("refused: " + why);
    node::logf("%s: model reload refused, keeping the running model: %s\n",
               config_.node_name.c_str(), what.c_str());
    return Staging::kRefused;
  }
  {
    std::lock_guard<std::mutex> lock(model_mutex_);
    for (std::size_t i = 0; i < staged_.size(); ++i) staged_[i] = std::move(designed[i]);
    staged_info_ = lm.info;
    staged_ready_.store(true, std::memory_order_release);
  }
  model_ = lm.model;
  char h[24];
  std::snprintf(h, sizeof h, "%016llx", static_cast<unsigned long long>(lm.info.hash));
  why = "staged " + std::string(lm.info.method.data()) + " " + h;
  node::logf("%s: model reloaded from %s (%s, hash %s); swapping at the next step\n",
             config_.node_name.c_str(), path.c_str(), lm.info.method.data(), h);
  return Staging::kStaged;
}

bool FingerNode::poll_model(bool force) {
  if (model_path_.empty()) return false;
  if (!take_back_staged()) return false;
  struct stat st {};
  if (::stat(model_path_.c_str(), &st) != 0) {
    if (file_size_ != -2) {  // say it once
      file_size_ = -2;
      set_note("model file missing; running the old model");
      node::logf("%s: model file '%s' missing; keeping the running model\n",
                 config_.node_name.c_str(), model_path_.c_str());
    }
    return false;
  }
  const std::int64_t mtime =
      static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1000000000LL + st.st_mtim.tv_nsec;
  const auto size = static_cast<std::int64_t>(st.st_size);
  if (!force && mtime == file_mtime_ns_ && size == file_size_) return false;
  file_mtime_ns_ = mtime;
  file_size_ = size;
  std::string why;
  return stage_model(model_path_, !force, why) == Staging::kStaged;
}

FingerNode::RequestOutcome FingerNode::handle_model_request(const bus::ModelCommand& c) {
  if (!addressed_to(c, config_.node_name, config_.controller_id)) return RequestOutcome::kIgnored;
  {
    // A sender repeats a request until it sees the answer (the topic is volatile): a request
    // id answered already is not carried out again.
    std::lock_guard<std::mutex> lock(model_mutex_);
    if (c.request_id != 0 && c.request_id == answered_request_) return RequestOutcome::kIgnored;
  }
  if (!take_back_staged()) return RequestOutcome::kBusy;
  const std::string path(c.model_path.view());
  std::string why = model_request_refusal(c, config_.controller_id);
  Staging st = Staging::kRefused;
  if (why.empty()) {
    st = stage_model(path, false, why);  // asked for: reloaded even when equal
  } else {
    ++refusals_;
    set_note("refused request: " + why);
    node::logf("%s: model request %llu from '%s' refused: %s\n", config_.node_name.c_str(),
               static_cast<unsigned long long>(c.request_id), c.source.c_str(), why.c_str());
  }
  if (st == Staging::kStaged) {
    model_path_ = path;  // the node's model file from now on (watched as --model is)
    stamp_file(path);
    node::logf("%s: model request %llu from '%s' accepted: %s\n", config_.node_name.c_str(),
               static_cast<unsigned long long>(c.request_id), c.source.c_str(), path.c_str());
  }
  {
    std::lock_guard<std::mutex> lock(model_mutex_);
    answered_request_ = c.request_id;
    answer_result_ = st == Staging::kStaged ? bus::NodeStatus::kCommandAccepted
                                            : bus::NodeStatus::kCommandRefused;
    const std::size_t n = std::min(why.size(), answer_reason_.size() - 1);
    std::memcpy(answer_reason_.data(), why.data(), n);
    answer_reason_[n] = '\0';
  }
  return st == Staging::kStaged ? RequestOutcome::kAccepted : RequestOutcome::kRefused;
}

int FingerNode::poll_model_requests() {
  int answered = 0;
  for (;;) {
    bus::ModelCommand c;
    {
      std::lock_guard<std::mutex> lock(request_mutex_);
      if (requests_.empty()) return answered;
      c = requests_.front();
    }
    const RequestOutcome r = handle_model_request(c);
    if (r == RequestOutcome::kBusy) return answered;  // the loop has not taken the last one yet
    {
      std::lock_guard<std::mutex> lock(request_mutex_);
      requests_.pop_front();
    }
    if (r != RequestOutcome::kIgnored) ++answered;
  }
}

void FingerNode::swap_staged() noexcept {
  // At a step boundary: the new controllers in, the old ones out (freed by the model thread).
  if (!staged_ready_.load(std::memory_order_acquire)) return;
  std::unique_lock<std::mutex> lock(model_mutex_, std::try_to_lock);
  if (!lock.owns_lock()) return;  // the model thread holds it: next step
  for (std::size_t i = 0; i < channels_.size(); ++i) channels_[i].ch->swap_controller(staged_[i]);
  running_info_ = staged_info_;
  ++reloads_;
  std::snprintf(note_.data(), note_.size(), "reloaded %s %016llx", running_info_.method.data(),
                static_cast<unsigned long long>(running_info_.hash));
  staged_ready_.store(false, std::memory_order_release);
}

void FingerNode::collect() noexcept {
  const std::uint64_t now = node::now_ns();
  for (auto& s : channels_) {
    const std::uint8_t f = s.ch->finger();
    RxState in;
    const bus::FingerState& st = in.msg;
    const bool got = state_in_[f].take_new(in);
    if (got && s.have_epoch && st.epoch != s.epoch) {
      // The plant restarted: ticks from 0 again; a pending state of the old session is void.
      s.ch->new_epoch();
      s.have_pending = false;
      s.have_next = false;
      s.have_last_cmd = false;
      exec_->recorder().incident(st.tick, "plant restarted", now);
    }
    if (got) {
      s.epoch = st.epoch;
      s.have_epoch = true;
    }
    // The state of the tick last commanded, again: the gateway repeats a state only while
    // that tick's command has not reached it (a lockstep plant re-announcing its tick; the
    // first command lost, e.g. sent before the gateway's reader had matched our writer).
    // Answered with the same command, seq included: a controller never steps a tick twice.
    if (got && s.have_last_cmd && st.tick == s.last_cmd.tick && !s.have_pending)
      s.resend = true;
    const std::uint64_t newest = s.have_next ? s.next.tick : s.pending.tick;
    if (got && static_cast<std::int64_t>(st.tick) > s.ch->last_tick() &&
        (!s.have_pending || st.tick > newest)) {
      // Ticks this controller will never command, each a deadline miss (the gateway sees a
      // missing command): states overwritten in the hand-off before the loop took them
      // (skipped), and a state that waited for its window while two later ones came
      // (superseded). One later state does not supersede it: it ends the wait, the waiting
      // state is stepped with the newest window there is (ready()), and the later one waits
      // behind it. Before, that one later state dropped the waiting one: a miss for every
      // such pair (bunched states after a stall; security_stack_fastdds failed on one in CI,
      // the secured Fast DDS trajectory publishing its windows 3-4 ms after the clock).
      std::uint64_t lost = 0;
      bool superseded = false;
      if (!s.have_pending) {
        if (s.ch->last_tick() >= 0)
          lost = st.tick - static_cast<std::uint64_t>(s.ch->last_tick() + 1);
      } else {
        // The ticks between the waiting state and st; with a next kept among them, the
        // waiting one is lost instead of it: the same count.
        lost = st.tick - s.pending.tick - 1;
        superseded = s.have_next;
      }
      if (lost > 0) {
        deadline_misses_ += lost;
        const std::uint64_t first_lost = superseded ? s.pending.tick : st.tick - lost;
        char cause[48];
        std::snprintf(cause, sizeof cause, "%s %s x%llu", superseded ? "superseded" : "skipped",
                      bus::finger_name(f).data(), static_cast<unsigned long long>(lost));
        exec_->recorder().incident(first_lost, cause, now);
      }
      exec_->recorder().mark(st.tick, node::Hop::kStateReceived, in.rx_ns);
      if (!s.have_pending) {
        s.pending = st;
        s.pending_rx_ns = in.rx_ns;
        s.pending_since_ns = now;
        s.have_pending = true;
      } else {
        if (superseded) promote_next(s);
        s.next = st;
        s.next_rx_ns = in.rx_ns;
        s.next_since_ns = now;
        s.have_next = true;
      }
    }
    RxWindow w;
    if (window_in_[f].take_new(w)) {
      exec_->recorder().mark(w.msg.tick, node::Hop::kWindowReceived, w.rx_ns);
      s.window = w.msg;
      s.have_window = true;
    }
  }
}

bool FingerNode::ready(const Slot& s, std::uint64_t now) const noexcept {
  if (!s.have_pending) return false;
  if (s.have_next) return true;  // a later state came: the wait for this one's window is over
  if (s.have_window && s.window.tick >= s.pending.tick) return true;
  // In wall mode the wait is for a window on its way: while none has come yet, or the newest
  // is stale (the trajectory is not running), the step holds whatever it waits, so it steps
  // at once. Waiting Ts/2 every tick for windows that were not coming made the secured Fast
  // DDS stack late at start-up (docs/finger-node.md "Window wait").
  if (!config_.lockstep &&
      (!s.have_window || trajectory::window_stale(static_cast<std::int64_t>(s.window.tick),
                                                  static_cast<std::int64_t>(s.pending.tick),
                                                  config_.channel.max_window_age)))
    return true;
  return now - s.pending_since_ns >= seconds_to_ns(config_.effective_window_wait());
}

bool FingerNode::any_ready() noexcept {
  collect();
  const std::uint64_t now = node::now_ns();
  return std::any_of(channels_.begin(), channels_.end(),
                     [&](const Slot& s) { return s.resend || ready(s, now); });
}

std::uint64_t FingerNode::next_wake() const noexcept {
  // The end of a window wait, or the state timeout of a running channel.
  std::uint64_t w = 0;
  auto earliest = [&w](std::uint64_t t) { w = w == 0 ? t : std::min(w, t); };
  const std::uint64_t wait_ns = seconds_to_ns(config_.effective_window_wait());
  const std::uint64_t timeout = seconds_to_ns(config_.effective_state_timeout());
  for (const auto& s : channels_) {
    if (s.have_pending) earliest(s.pending_since_ns + wait_ns);
    if (!config_.lockstep && s.ch->last_tick() >= 0 && !s.have_pending)
      earliest(s.last_state_ns + timeout);
  }
  return w;
}

void FingerNode::promote_next(Slot& s) noexcept {
  s.have_pending = s.have_next;
  if (!s.have_next) return;
  s.have_next = false;
  s.pending = s.next;
  s.pending_rx_ns = s.next_rx_ns;
  s.pending_since_ns = s.next_since_ns;  // its wait for its window ran from its arrival
}

bool FingerNode::handle(Slot& s, std::uint64_t now) noexcept {
  const bus::FingerState state = s.pending;  // promote_next reuses the slot
  s.cmd_rx_ns = s.pending_rx_ns;
  promote_next(s);
  node::FlightRecorder& fr = exec_->recorder();
  const std::uint64_t k = state.tick;
  fr.mark(k, node::Hop::kStepStart, now);
  const std::uint64_t foreign = foreign_ns_[s.ch->finger()].load(std::memory_order_acquire);
  if (foreign != 0 && now < foreign + seconds_to_ns(config_.stand_aside_s)) {
    s.ch->stand_aside(k);  // another owner commands this finger: no command from us
    s.last_state_ns = now;
    return false;
  }
  const ChannelStep r = s.ch->on_state(state, s.have_window ? &s.window : nullptr);
  if (r.skipped) return false;
  if (r.hold == HoldReason::kInvalidWindow && s.have_window && !s.dt_reported &&
      std::fabs(s.window.dt - config_.channel.ts) > 1e-9 * config_.channel.ts) {
    // Once per channel: the stack runs at another rate than this controller (e.g. a model
    // identified at 1 ms in a 10 ms stack); every tick holds until that is fixed.
    s.dt_reported = true;
    node::logf(
        "%s: %s holds: trajectory windows come every %g s, this controller runs at "
        "ts %g s; set ts (or --ts) to the stack's and use a model of that rate\n",
        config_.node_name.c_str(), bus::finger_name(s.ch->finger()).data(), s.window.dt,
        config_.channel.ts);
  }
  bus::MotorCommand cmd;
  cmd.finger = s.ch->finger();
  cmd.tick = state.tick;
  cmd.seq = ++s.seq;
  cmd.duty_pct = r.duty;
  cmd.controller_id = config_.controller_id;
  cmd.stamp_ns = node::now_ns();
  fr.mark(k, node::Hop::kStepEnd, cmd.stamp_ns);
  // Batched: the commands of every channel stepped now leave together (sent()).
  if (command_writer_.write(cmd, bus::Writer<bus::MotorCommand>::Send::kBatch) !=
      bus::WriteStatus::kOk)
    ++write_errors_;
  s.unsent = true;
  s.last_cmd = cmd;
  s.have_last_cmd = true;
  last_tick_ = std::max<std::int64_t>(last_tick_, static_cast<std::int64_t>(k));
  return true;
}

void FingerNode::sent() noexcept {
  command_writer_.flush();
  const std::uint64_t done = node::now_ns();
  node::FlightRecorder& fr = exec_->recorder();
  for (auto& s : channels_) {
    if (!s.unsent) continue;
    s.unsent = false;
    fr.mark(s.last_cmd.tick, node::Hop::kCommandWritten, done);
    // A miss: the command went out a whole period or more after its state arrived.
    if (done - s.cmd_rx_ns > seconds_to_ns(config_.channel.ts)) {
      ++deadline_misses_;
      char cause[48];
      std::snprintf(cause, sizeof cause, "late %s %.1f ms", bus::finger_name(s.ch->finger()).data(),
                    static_cast<double>(done - s.cmd_rx_ns) * 1e-6);
      fr.incident(s.last_cmd.tick, cause, done);
    }
    s.last_state_ns = done;
  }
}

void FingerNode::check_timeouts(std::uint64_t now) noexcept {
  // Lockstep: the plant's clock waits for the slowest node, so time between ticks says nothing
  // about the plant's health; no state means no tick and nothing to command. (A tick gap still
  // restarts the law, FingerChannel.)
  if (config_.lockstep) return;
  const std::uint64_t timeout = seconds_to_ns(config_.effective_state_timeout());
  for (auto& s : channels_) {
    if (s.ch->last_tick() < 0 || s.have_pending) continue;  // not started / about to run
    if (s.ch->hold_reason() == HoldReason::kStandingAside) continue;  // another owner's
    if (now - s.last_state_ns < timeout) continue;
    // No fresh state: a miss, reported and recorded, but no command. A hold for the tick the
    // plant "should be at by now" was sent before; after a machine stall that skipped a plant
    // tick it reached the gateway first, was accepted as that tick's answer (one command per
    // tick), the real command was refused as a stale duplicate, and the law restarted from 0:
    // six fingers at 0 % for a tick and a ramp back (launch_hand-ability-cyclonedds, 2026-12-25,
    // max error 22.6 deg against 14 in other runs). The gateway watches every finger's deadline
    // with its stall credit and takes the finger SAFE if this channel really stopped answering.
    s.ch->on_state_timeout();
    ++deadline_misses_;
    char cause[48];
    std::snprintf(cause, sizeof cause, "no state %s", bus::finger_name(s.ch->finger()).data());
    exec_->recorder().incident(static_cast<std::uint64_t>(s.ch->last_tick()) + 1, cause, now);
    s.last_state_ns = now;  // re-arm: one miss per timeout period
  }
}

bool FingerNode::step(const node::StepContext& ctx) noexcept {
  swap_staged();
  collect();
  const std::uint64_t now = node::now_ns();
  int n = 0, resent = 0;
  for (auto& s : channels_) {
    if (!s.resend) continue;
    s.resend = false;
    if (command_writer_.write(s.last_cmd, bus::Writer<bus::MotorCommand>::Send::kBatch) !=
        bus::WriteStatus::kOk)
      ++write_errors_;
    ++resent;
  }
  resent_ += static_cast<std::uint64_t>(resent);
  for (auto& s : channels_)
    if (ready(s, now) && handle(s, now)) ++n;
  if (n > 0)
    sent();
  else if (resent > 0)
    command_writer_.flush();
  if (ctx.wake != node::Wake::kInput || n == 0) check_timeouts(node::now_ns());
  published_ = n + resent;
  if (n > 0) exec_->end_tick(static_cast<std::uint64_t>(last_tick_));
  return n + resent > 0;
}

int FingerNode::spin_once(Clock::time_point deadline) {
  const auto ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(deadline.time_since_epoch()).count();
  published_ = 0;
  (void)exec_->spin_once(static_cast<std::uint64_t>(ns));
  return published_;
}

void FingerNode::fill_status(bus::NodeStatus& st) {
  bool all_running = true, none_started = true;
  char text[256];
  std::size_t len = 0;
  text[0] = '\0';
  for (const auto& s : channels_) {
    const HoldReason r = s.ch->hold_reason();
    all_running = all_running && r == HoldReason::kNone;
    none_started = none_started && r == HoldReason::kNotStarted;
    const int w = std::snprintf(
        text + len, sizeof(text) - len, "%s%s: %s", len ? "; " : "",
        bus::finger_name(s.ch->finger()).data(),
        r == HoldReason::kNone ? "running" : ("hold, " + std::string(to_string(r))).c_str());
    if (w < 0) break;
    len = std::min(sizeof(text) - 1, len + static_cast<std::size_t>(w));
  }
  st.mode = all_running ? bus::NodeStatus::kRunning
                        : (none_started ? bus::NodeStatus::kInit : bus::NodeStatus::kDegraded);
  (void)st.text.assign(std::string_view(text, std::min<std::size_t>(len, 127)));
  std::lock_guard<std::mutex> lock(model_mutex_);
  st.model_hash = running_info_.hash;
  (void)st.model_date.assign(running_info_.date.data());
  (void)st.model_method.assign(running_info_.method.data());
  st.model_fit_val = running_info_.fit_val;
  st.model_fit_val_position = running_info_.fit_val_position;
  st.model_reloads = reloads_.load();
  st.model_refusals = refusals_.load();
  (void)st.model_note.assign(note_.data());
  st.command_request_id = answered_request_;
  st.command_result = answer_result_;
  (void)st.command_reason.assign(answer_reason_.data());
}

bus::NodeStatus FingerNode::make_status() { return exec_->make_status(); }

void FingerNode::publish_status() { exec_->publish_status(); }

int FingerNode::run(const node::StopFlag& stop) {
  // Log the status text when it changes (status rate, not per cycle).
  exec_->set_status([this](bus::NodeStatus& st) {
    fill_status(st);
    if (last_logged_ != st.text.view()) {
      last_logged_ = std::string(st.text.view());
      node::logf("%s: %s\n", config_.node_name.c_str(), last_logged_.c_str());
    }
  });
  std::atomic<bool> model_stop{false};
  std::thread model_thread;
  // The non-real-time part of the reload: the file check every model_poll_s (with a model
  // file), the bus's requests every 20 ms.
  model_thread = std::thread([this, &model_stop] {
    const bool watch = config_.model_poll_s > 0;  // a file a request installs is watched too
    const auto period = std::chrono::duration<double>(watch ? config_.model_poll_s : 1.0);
    auto next = std::chrono::steady_clock::now() + period;
    while (!model_stop.load()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      (void)poll_model_requests();
      if (std::chrono::steady_clock::now() < next) continue;
      next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
      if (watch) (void)poll_model();
    }
  });
  (void)exec_->run(stop);
  model_stop.store(true);
  if (model_thread.joinable()) model_thread.join();
  const bus::NodeStatus st = make_status();
  node::logf(
      "%s: stopped; step median %.1f us, p99 %.1f us, max %.1f us over %llu commands, "
      "deadline misses %llu, commands sent again %llu; %s\n",
      config_.node_name.c_str(), st.step_median_us, st.step_p99_us, st.step_max_us,
      static_cast<unsigned long long>(exec_->step_stats().summary().count),
      static_cast<unsigned long long>(deadline_misses_), static_cast<unsigned long long>(resent_),
      st.text.c_str());
  return 0;
}

}  // namespace digitus::finger
