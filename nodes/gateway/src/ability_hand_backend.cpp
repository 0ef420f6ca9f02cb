#include "digitus/gateway/ability_hand_backend.hpp"

#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>

#include "digitus/common/error.hpp"

namespace digitus::gateway {
namespace {
constexpr double kRadToDeg = 180.0 / M_PI;

void sleep_until_ns(std::uint64_t t) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t / 1'000'000'000ULL);
  ts.tv_nsec = static_cast<long>(t % 1'000'000'000ULL);
  while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}
std::uint32_t draw_epoch() noexcept {
  // A session id, not a number to compute with: the start time and pid mixed, never 0.
  std::uint64_t x = monotonic_ns() ^ (static_cast<std::uint64_t>(::getpid()) << 32);
  x ^= x >> 33;
  x *= 0xff51afd7ed558ccdULL;
  x ^= x >> 33;
  const auto e = static_cast<std::uint32_t>(x);
  return e != 0 ? e : 1U;
}
}  // namespace

void validate_device(const std::string& device) {
  if (device.empty())
    throw ConfigError(
        "ability_hand.device: required with backend ability-hand (the serial "
        "device, e.g. /dev/ttyUSB0, or the emulator's pty)");
}
void validate_baud(int baud) {
  if (!baud_supported(baud))
    throw ConfigError("ability_hand.baud: " + std::to_string(baud) +
                      " is not supported; allowed: " + supported_bauds() +
                      " (the hand: 460800 on UART, 921600/1000000 on RS485)");
}
void validate_address(int address) {
  if (address < 0 || address > 0xFF)
    throw ConfigError("ability_hand.address: " + std::to_string(address) +
                      " out of range; allowed: 0..255 (default 0x50)");
}
void validate_reply_variant(int variant) {
  if (variant < 1 || variant > 3)
    throw ConfigError("ability_hand.reply: " + std::to_string(variant) +
                      " out of range; allowed: 1 (position, current, touch), 2 (position, "
                      "velocity, touch), 3 (position, current, velocity)");
}
bool parse_stuffing(const std::string& s) {
  if (s == "on") return true;
  if (s == "off") return false;
  throw ConfigError("ability_hand.stuffing: '" + s + "'; allowed: on, off");
}
int parse_address(const std::string& s) {
  std::size_t used = 0;
  long v = -1;
  try {
    v = std::stol(s, &used, 0);
  } catch (const std::logic_error&) {
    used = 0;
  }
  if (used == 0 || used != s.size())
    throw ConfigError("ability_hand.address: '" + s + "' is not a number; e.g. 0x50");
  validate_address(static_cast<int>(v < -1 ? -1 : v > 0x1000 ? 0x1000 : v));
  return static_cast<int>(v);
}

void AbilityHandOptions::validate() const {
  validate_device(device);
  validate_baud(baud);
  validate_address(address);
  validate_reply_variant(reply_variant);
  if (!(current_units_per_amp > 0 && std::isfinite(current_units_per_amp)))
    throw ConfigError("ability_hand.current_units_per_amp: must be > 0");
  if (!(reply_timeout_ts > 0 && reply_timeout_ts < 1))
    throw ConfigError("ability_hand.reply_timeout_ts: allowed (0, 1) sample periods");
  if (!(link_timeout_ts >= 1 && link_timeout_ts <= 100))
    throw ConfigError("ability_hand.link_timeout_ts: allowed 1..100 sample periods");
}

AbilityHandBackend::AbilityHandBackend(const AbilityHandOptions& o, double ts_s,
                                       node::Executor* exec)
    : o_(o), ts_s_(ts_s), epoch_(draw_epoch()) {
  o_.validate();
  if (exec != nullptr) {
    // The executor's wake-up for an input: a trigger (thread dispatch) or a callback that
    // steps the gateway on the calling thread (listener dispatch).
    bus::ReaderOptions<bus::EncoderSample> w =
        exec->input(bus::ReaderOptions<bus::EncoderSample>{});
    trigger_ = w.trigger;
    listener_ = std::move(w.on_sample);
  }
  port_.open(o_.device, o_.baud);  // a missing device at start is a configuration error
  port_ok_.store(true);
  start_ns_ = monotonic_ns();
  last_reply_ns_.store(start_ns_);  // the link deadline runs from the start
}

AbilityHandBackend::~AbilityHandBackend() {
  stop();
  leave_api_mode();
}

void AbilityHandBackend::leave_api_mode() noexcept {
  if (!port_.is_open()) return;
  // 0 duty first (the worm-geared digits hold unpowered), then header 0x7C: the hand leaves
  // API mode at once instead of after its 300 ms watchdog.
  {
    std::lock_guard<std::mutex> g(mutex_);
    duty_.fill(0.0);
  }
  (void)exchange_once();
  std::array<std::uint8_t, ahand::kExitApiBytes> raw{};
  const std::size_t n = ahand::encode_exit_api(static_cast<std::uint8_t>(o_.address), raw.data());
  std::size_t k = n;
  const std::uint8_t* out = raw.data();
  if (o_.stuffing) {
    k = ahand::stuff(raw.data(), n, tx_.data());
    out = tx_.data();
  }
  (void)port_.write_all(out, k, monotonic_ns() + 50'000'000);
  (void)::tcdrain(port_.fd());
}

void AbilityHandBackend::start() {
  if (running_.exchange(true)) return;
  thread_ = std::thread([this] { loop(); });
}

void AbilityHandBackend::stop() noexcept {
  if (!running_.exchange(false)) return;
  if (thread_.joinable()) thread_.join();
}

void AbilityHandBackend::wake() noexcept {
  if (trigger_ != nullptr) {
    trigger_->notify();
  } else if (listener_) {
    bus::EncoderSample dummy;  // the listener ignores the payload: the backend holds it
    listener_(dummy, bus::SampleInfo{});
  }
}

void AbilityHandBackend::loop() noexcept {
  const auto period = static_cast<std::uint64_t>(std::llround(ts_s_ * 1e9));
  std::uint64_t next = monotonic_ns();
  while (running_.load(std::memory_order_acquire)) {
    sleep_until_ns(next);
    const std::uint64_t now = monotonic_ns();
    if (now > next + period / 2) ++stats_.overruns;
    if (!port_.is_open()) {
      // Reconnect attempt once per tick: a USB adapter re-plugged, the emulator back.
      if (port_.try_open(o_.device, o_.baud)) {
        port_ok_.store(true);
        unstuffer_.reset();
        raw_len_ = 0;
      } else {
        ++stats_.ticks;
        note_missing(now + static_cast<std::uint64_t>(o_.reply_timeout_ts * ts_s_ * 1e9));
        std::lock_guard<std::mutex> g(mutex_);
        ++tick_;  // the tick clock runs on: the controllers see a gap, not a restart
      }
    }
    if (port_.is_open()) (void)exchange_once();
    next += period;
    if (next < monotonic_ns()) next = monotonic_ns() + period;  // no burst after a stall
  }
}

ExchangeTiming AbilityHandBackend::exchange_once() noexcept {
  ExchangeTiming t;
  const std::uint64_t t0 = monotonic_ns();
  ++stats_.ticks;
  // Bytes still there belong to a reply that came after its timeout: discard them, so that a
  // late reply is never taken for the answer to this command.
  const std::size_t late = port_.drain();
  if (late > 0) stats_.late_bytes += late;
  unstuffer_.reset();
  raw_len_ = 0;
  std::array<double, kFingerCount> duty{};
  {
    std::lock_guard<std::mutex> g(mutex_);
    duty = duty_;
    ++tick_;
  }
  std::array<std::uint8_t, ahand::kCommandBytes> cmd{};
  const std::size_t n = ahand::encode_duty_command(static_cast<std::uint8_t>(o_.address),
                                                   o_.reply_variant, duty, cmd.data());
  const std::uint8_t* out = cmd.data();
  std::size_t k = n;
  if (o_.stuffing) {
    k = ahand::stuff(cmd.data(), n, tx_.data());
    out = tx_.data();
  }
  const auto timeout = static_cast<std::uint64_t>(o_.reply_timeout_ts * ts_s_ * 1e9);
  const std::uint64_t deadline = t0 + timeout;
  if (const IoStatus w = port_.write_all(out, k, deadline); w != IoStatus::kOk) {
    ++stats_.write_failures;
    note_missing(deadline);
    if (w == IoStatus::kClosed) {
      ++stats_.disconnects;
      port_.close();
      port_ok_.store(false);
    }
    return t;
  }
  const std::uint64_t t_written = monotonic_ns();
  ahand::Reply r;
  if (!read_reply(deadline, r)) {
    note_missing(deadline);  // a hold: the hand keeps the last duty, the gateway its state
    return t;
  }
  const std::uint64_t t_rx = monotonic_ns();
  // The link is good again before the sample is out, so the gateway never takes a sample
  // with a stale link verdict.
  missing_streak_ = 0;
  lost_at_ns_.store(0);
  last_reply_ns_.store(t0);
  publish(r, t_rx);
  t.ok = true;
  t.round_trip_ns = t_rx - t_written;
  t.busy_ns = (t_written - t0) + (monotonic_ns() - t_rx);
  return t;
}

bool AbilityHandBackend::read_reply(std::uint64_t deadline_ns, ahand::Reply& r) noexcept {
  const std::size_t want = ahand::reply_bytes(o_.reply_variant);
  for (;;) {
    std::size_t n = 0;
    const IoStatus st = port_.read_some(rx_.data(), rx_.size(), deadline_ns, n);
    if (st == IoStatus::kTimeout) return false;
    if (st == IoStatus::kClosed) {
      // Hang-up or unplugged: close, reopen from the tick loop; the link deadline decides SAFE.
      ++stats_.disconnects;
      port_.close();
      port_ok_.store(false);
      return false;
    }
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint8_t b = rx_[i];
      if (o_.stuffing) {
        const std::uint64_t before = unstuffer_.dropped_bytes();
        const bool frame = unstuffer_.push(b);
        stats_.dropped_bytes += unstuffer_.dropped_bytes() - before;
        if (!frame) continue;
        if (ahand::decode_reply(unstuffer_.frame(), unstuffer_.size(), o_.reply_variant, r) ==
            ahand::DecodeStatus::kOk)
          return true;
        ++stats_.bad_frames;  // dropped; the next flag resynchronises
        continue;
      }
      // Idle-line framing: the reply is the next `want` bytes; a bad one is dropped and the
      // reader slides by one byte to the next plausible header.
      if (raw_len_ < raw_.size()) raw_[raw_len_++] = b;
      while (raw_len_ >= want) {
        if (ahand::decode_reply(raw_.data(), want, o_.reply_variant, r) ==
            ahand::DecodeStatus::kOk) {
          raw_len_ = 0;
          return true;
        }
        ++stats_.bad_frames;
        std::size_t skip = 1;
        while (skip < raw_len_ && (raw_[skip] & 0x0F) != o_.reply_variant - 1) ++skip;
        stats_.dropped_bytes += skip;
        for (std::size_t j = skip; j < raw_len_; ++j) raw_[j - skip] = raw_[j];
        raw_len_ -= skip;
      }
    }
  }
}

void AbilityHandBackend::publish(const ahand::Reply& r, std::uint64_t rx_ns) noexcept {
  HandReading h;
  bus::EncoderSample s;
  s.stamp_ns = rx_ns;
  s.epoch = epoch_;
  h.rx_ns = rx_ns;
  h.has_velocity = r.has_velocity;
  h.has_current = r.has_current;
  h.has_touch = r.has_touch;
  h.over_limit_bits = r.over_limit;
  for (std::size_t w = 0; w < ahand::kDof; ++w) {
    const std::size_t f = ahand::kWireFinger[w];
    const int sign = ahand::kWireSign[w];
    // Counts = the hand's position unit with Digitus's sign (positive closes); the gateway's
    // calibration for this backend is 150/32767 deg per count.
    s.counts[f] = sign * static_cast<std::int32_t>(r.position[w]);
    h.position_deg[f] = s.counts[f] * ahand::kDegPerPositionUnit;
    h.current_a[f] = r.has_current ? sign * r.current[w] / o_.current_units_per_amp : 0.0;
    s.current_a[f] = h.current_a[f];
    // Joint speed = rotor speed / gear ratio (ICD: int16 / 4 rad/s at the rotor).
    h.velocity_deg_s[f] = r.has_velocity
                              ? sign * r.rotor_velocity[w] * ahand::kRotorRadPerSPerUnit /
                                    ahand::kWireGearRatio[w] * kRadToDeg
                              : 0.0;
    h.over_limit[f] = (r.over_limit >> w) & 1U;
  }
  if (r.has_touch)
    for (std::size_t i = 0; i < ahand::kTouchSensors; ++i) {
      h.touch_raw[i] = r.touch[i];
      h.touch_force_n[i] = ahand::touch_force_n(r.touch[i]);
    }
  if (r.over_limit != 0) ++stats_.over_limit_replies;
  {
    std::lock_guard<std::mutex> g(mutex_);
    s.tick = tick_;
    s.seq = tick_;
    h.tick = tick_;
    reading_ = h;
    sample_ = s;
    has_reading_ = true;
    sample_new_ = true;
  }
  ++stats_.replies;
  last_rx_ns_.store(rx_ns);
  received_.fetch_add(1);
  wake();
}

bool AbilityHandBackend::take_encoder(bus::EncoderSample& out) noexcept {
  std::lock_guard<std::mutex> g(mutex_);
  if (!sample_new_) return false;
  sample_new_ = false;
  out = sample_;
  taken_ = reading_;
  return true;
}

bus::WriteStatus AbilityHandBackend::send(const bus::Actuation& a) noexcept {
  std::lock_guard<std::mutex> g(mutex_);
  duty_ = a.duty_pct;  // the next tick's frame carries them (one frame per tick)
  return port_ok_.load() ? bus::WriteStatus::kOk : bus::WriteStatus::kError;
}

void AbilityHandBackend::note_missing(std::uint64_t reply_deadline_ns) noexcept {
  ++stats_.missing_replies;
  // Counted in exchanges, not in wall time: a tick this thread starts late (a loaded machine)
  // is not a tick the hand left unanswered. The link_timeout-th missing reply in a row loses
  // the link from its reply deadline on.
  if (++missing_streak_ == link_timeout_ticks() && lost_at_ns_.load() == 0) {
    lost_at_ns_.store(reply_deadline_ns);
    ++stats_.link_losses;
  }
}

std::uint32_t AbilityHandBackend::link_timeout_ticks() const noexcept {
  return static_cast<std::uint32_t>(std::ceil(o_.link_timeout_ts - 1e-9));
}

bool AbilityHandBackend::link_ok(std::uint64_t now_ns) const noexcept {
  if (!port_ok_.load()) return false;  // a hang-up: at once
  const std::uint64_t lost_at = lost_at_ns_.load();
  if (lost_at != 0 && now_ns >= lost_at) return false;
  // Backstop for a stalled I/O thread (no exchange at all): after the hand's own API
  // watchdog the hand is out of API mode, so the link is gone whatever was counted.
  return now_ns <= last_reply_ns_.load() + stalled_link_ns();
}

std::uint64_t AbilityHandBackend::stalled_link_ns() const noexcept {
  const auto ticks = static_cast<std::uint64_t>(
      static_cast<double>(link_timeout_ticks() + 1) * ts_s_ * 1e9);
  return std::max(kApiWatchdogNs, ticks);
}

void AbilityHandBackend::refine_states(
    std::array<bus::FingerState, kFingerCount>& s) const noexcept {
  std::lock_guard<std::mutex> g(mutex_);
  for (std::size_t f = 0; f < kFingerCount; ++f) {
    if (taken_.has_velocity) s[f].velocity_deg_s = taken_.velocity_deg_s[f];
    s[f].over_limit = taken_.over_limit[f];  // collision or temperature: not following
    // The core copied the sample's current already (0 when the variant has none).
  }
}

bool AbilityHandBackend::touch(bus::HandTouch& out) const noexcept {
  static_assert(bus::HandTouch::kSensors == ahand::kTouchSensors);
  std::lock_guard<std::mutex> g(mutex_);
  if (!taken_.has_touch) return false;
  out.raw = taken_.touch_raw;
  out.force_n = taken_.touch_force_n;
  return true;
}

void AbilityHandBackend::describe(char* text, std::size_t n) const noexcept {
  std::uint8_t ol = 0;
  {
    std::lock_guard<std::mutex> g(mutex_);
    ol = reading_.over_limit_bits;
  }
  std::snprintf(text, n, "hand %s bad %llu miss %llu ol 0x%02X", port_ok_.load() ? "up" : "down",
                static_cast<unsigned long long>(stats_.bad_frames.load()),
                static_cast<unsigned long long>(stats_.missing_replies.load()), ol);
}

bool AbilityHandBackend::latest(HandReading& out) const noexcept {
  std::lock_guard<std::mutex> g(mutex_);
  if (!has_reading_) return false;
  out = reading_;
  return true;
}

std::array<double, kFingerCount> AbilityHandBackend::commanded_duty() const noexcept {
  std::lock_guard<std::mutex> g(mutex_);
  return duty_;
}

}  // namespace digitus::gateway
