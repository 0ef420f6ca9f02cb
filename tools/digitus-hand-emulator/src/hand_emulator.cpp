#include "digitus/hand_emulator/hand_emulator.hpp"

#include <poll.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <ctime>
#include <limits>

#include "digitus/common/error.hpp"
#include "digitus/gateway/serial_port.hpp"

namespace digitus::hand_emulator {
namespace {
constexpr const char* kFaultNames[] = {"bad-checksum", "drop",       "late",   "garbage",
                                       "split",        "disconnect", "frozen", "over-limit"};
std::int16_t sat16(double v) noexcept {
  if (!std::isfinite(v)) return 0;
  const double r = std::round(v);
  return static_cast<std::int16_t>(r > 32767.0 ? 32767.0 : r < -32768.0 ? -32768.0 : r);
}
void sleep_s(double s) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(s);
  ts.tv_nsec = static_cast<long>((s - static_cast<double>(ts.tv_sec)) * 1e9);
  while (::nanosleep(&ts, &ts) != 0 && errno == EINTR) {
  }
}
}  // namespace

const char* to_string(Fault f) noexcept {
  const auto i = static_cast<std::size_t>(f);
  return i < static_cast<std::size_t>(Fault::kCount) ? kFaultNames[i] : "?";
}

Fault parse_fault(const std::string& name) {
  for (std::size_t i = 0; i < static_cast<std::size_t>(Fault::kCount); ++i)
    if (name == kFaultNames[i]) return static_cast<Fault>(i);
  throw ConfigError("fault '" + name +
                    "' is unknown; allowed: bad-checksum, drop, late, garbage, split, disconnect, "
                    "frozen, over-limit");
}

HandEmulator::HandEmulator(EmulatorOptions o, const plant_sim::HandParams& hand)
    : o_(std::move(o)), hand_(hand, o_.seed), rng_(o_.seed * 0x9E3779B97F4A7C15ULL + 1) {
  if (!o_.log_path.empty()) {
    log_ = std::fopen(o_.log_path.c_str(), "w");
    if (log_ == nullptr)
      throw FileError("hand emulator: cannot write the log '" + o_.log_path + "'");
    std::fprintf(log_, "t,finger,setpoint,position,duty,current,energy\n");
  }
}

HandEmulator::~HandEmulator() {
  if (log_ != nullptr) std::fclose(log_);
}

void HandEmulator::inject(Fault f, int count, double duration_s) {
  std::lock_guard<std::mutex> g(mutex_);
  if (f == Fault::kDisconnect) {
    dead_until_ns_ = gateway::monotonic_ns() + static_cast<std::uint64_t>(duration_s * 1e9);
    return;
  }
  pending_[static_cast<std::size_t>(f)] += count;
}

void HandEmulator::set_touch(const std::array<std::uint16_t, ah::kTouchSensors>& t) {
  std::lock_guard<std::mutex> g(mutex_);
  touch_ = t;
}

std::array<double, kFingerCount> HandEmulator::position_deg() const {
  std::lock_guard<std::mutex> g(mutex_);
  return hand_.measured_deg();
}

std::array<double, kFingerCount> HandEmulator::duty_pct() const {
  std::lock_guard<std::mutex> g(mutex_);
  return duty_;
}

bool HandEmulator::take_fault(Fault f) noexcept {
  int& n = pending_[static_cast<std::size_t>(f)];
  if (n <= 0) return false;
  --n;
  return true;
}

void HandEmulator::advance(std::uint64_t now_ns) noexcept {
  if (last_ns_ == 0) last_ns_ = now_ns;
  if (stats_.api_mode.load() &&
      now_ns > last_valid_ns_ + static_cast<std::uint64_t>(o_.watchdog_s * 1e9)) {
    // The hand's own watchdog: out of API mode, motors unpowered (the worm gears hold).
    stats_.api_mode.store(false);
    ++stats_.watchdog_exits;
    duty_.fill(0.0);
  }
  double dt = static_cast<double>(now_ns - last_ns_) * 1e-9;
  last_ns_ = now_ns;
  while (dt > 1e-6) {  // zero-order hold of the duty since the last call, in <= 50 ms pieces
    const double h = dt > 0.05 ? 0.05 : dt;
    (void)hand_.step(duty_, h);
    dt -= h;
  }
}

void HandEmulator::send(int fd, const std::uint8_t* b, std::size_t n) noexcept {
  std::size_t done = 0;
  const std::uint64_t deadline = gateway::monotonic_ns() + 50'000'000;
  while (done < n && gateway::monotonic_ns() < deadline) {
    const ssize_t w = ::write(fd, b + done, n - done);
    if (w > 0) {
      done += static_cast<std::size_t>(w);
    } else if (w < 0 && errno != EAGAIN && errno != EINTR) {
      return;
    } else {
      pollfd p{fd, POLLOUT, 0};
      (void)::poll(&p, 1, 5);
    }
  }
}

void HandEmulator::log_row(double t) noexcept {
  if (log_ == nullptr) return;
  const auto deg = hand_.measured_deg();
  const auto cur = hand_.current_a();
  for (std::size_t f = 0; f < kFingerCount; ++f)
    std::fprintf(log_, "%.6f,%s,,%.6f,%.6f,%.6f,%.6f\n", t, kFingerNames[f].data(), deg[f],
                 duty_[f], cur[f], hand_.finger(f).energy_j());
}

void HandEmulator::reply(int fd, std::uint64_t now_ns) noexcept {
  if (take_fault(Fault::kDropReply)) {
    ++stats_.faults;
    return;
  }
  ah::Reply r;
  if (have_frozen_ && take_fault(Fault::kFrozen)) {
    r = frozen_;
    ++stats_.faults;
  } else {
    const auto deg = hand_.measured_deg();
    const auto cur = hand_.current_a();
    for (std::size_t w = 0; w < ah::kDof; ++w) {
      const std::size_t f = ah::kWireFinger[w];
      const double s = ah::kWireSign[w];
      const plant_sim::Finger& fi = hand_.finger(f);
      r.position[w] = sat16(s * deg[f] / ah::kDegPerPositionUnit);
      r.current[w] = sat16(s * cur[f] * o_.current_units_per_amp);
      // Rotor speed = shaft speed x gear ratio, in units of 1/4 rad/s.
      const double rotor = fi.velocity_deg_s() * M_PI / 180.0 * fi.params().gear_ratio;
      r.rotor_velocity[w] = sat16(s * rotor / ah::kRotorRadPerSPerUnit);
    }
    r.touch = touch_;
    frozen_ = r;
    have_frozen_ = true;
  }
  r.variant = variant_;
  r.header = static_cast<std::uint8_t>(0x40 + variant_ - 1);
  if (take_fault(Fault::kOverLimit)) {
    r.over_limit = o_.over_limit_mask;
    ++stats_.faults;
  }
  std::array<std::uint8_t, ah::kMaxReplyBytes> raw{};
  const std::size_t n = ah::encode_reply(r, raw.data());
  if (take_fault(Fault::kBadChecksum)) {
    raw[n - 1] = static_cast<std::uint8_t>(raw[n - 1] ^ 0x5A);
    ++stats_.faults;
  }
  std::array<std::uint8_t, ah::stuffed_capacity(ah::kMaxReplyBytes) + 64> out{};
  std::size_t k = 0;
  if (take_fault(Fault::kGarbage)) {
    ++stats_.faults;
    for (std::size_t i = 0; i < o_.garbage_bytes && i < 64; ++i) {
      rng_ = rng_ * 6364136223846793005ULL + 1442695040888963407ULL;  // LCG, seeded
      std::uint8_t b = static_cast<std::uint8_t>(rng_ >> 56);
      if (i == 1) b = ah::kFrameChar;  // a stray flag and escape: the reader must resync
      if (i == 3) b = ah::kEscapeChar;
      out[k++] = b;
    }
  }
  if (o_.stuffing) {
    k += ah::stuff(raw.data(), n, out.data() + k);
  } else {
    for (std::size_t i = 0; i < n; ++i) out[k++] = raw[i];
  }
  ++stats_.replies;
  if (take_fault(Fault::kLateReply)) {
    ++stats_.faults;
    late_len_ = k;
    for (std::size_t i = 0; i < k; ++i) late_buf_[i] = out[i];
    late_due_ns_ = now_ns + static_cast<std::uint64_t>(o_.late_s * 1e9);
    return;
  }
  if (take_fault(Fault::kSplitFrame)) {
    ++stats_.faults;
    const std::size_t half = k / 2;
    send(fd, out.data(), half);
    sleep_s(o_.split_pause_s);
    send(fd, out.data() + half, k - half);
    return;
  }
  send(fd, out.data(), k);
}

void HandEmulator::on_frame(int fd, const std::uint8_t* b, std::size_t n,
                            std::uint64_t now_ns) noexcept {
  ah::Command c;
  if (ah::decode_command(b, n, o_.address, c) != ah::DecodeStatus::kOk) {
    ++stats_.bad_frames;  // the hand ignores it: no reply
    return;
  }
  ++stats_.frames;
  if (c.header == ah::kHeaderExitApi) {
    ++stats_.exits;
    stats_.api_mode.store(false);
    duty_.fill(0.0);
    return;
  }
  stats_.api_mode.store(true);
  last_valid_ns_ = now_ns;
  variant_ = (c.header & 0x0F) + 1;
  const std::uint8_t mode = static_cast<std::uint8_t>(c.header & 0xF0);
  if (mode == static_cast<std::uint8_t>(ah::Mode::kVoltage)) {
    for (std::size_t w = 0; w < c.values; ++w)
      duty_[ah::kWireFinger[w]] = ah::kWireSign[w] * ah::wire_to_duty(c.wire[w]);
  } else if (mode != static_cast<std::uint8_t>(ah::Mode::kReadOnly)) {
    duty_.fill(0.0);  // position/velocity/torque loops of the hand are not emulated
  }
  log_row(static_cast<double>(now_ns - start_ns_) * 1e-9);
  reply(fd, now_ns);
}

int HandEmulator::run(int fd, const std::atomic<bool>& stop) {
  ah::Unstuffer u;
  std::array<std::uint8_t, 64> raw{};  // idle-line framing (no stuffing)
  std::size_t raw_len = 0;
  std::uint64_t raw_last_ns = 0;
  std::array<std::uint8_t, 512> in{};
  start_ns_ = gateway::monotonic_ns();
  const auto idle_gap = static_cast<std::uint64_t>(o_.idle_gap_s * 1e9);
  while (!stop.load(std::memory_order_acquire)) {
    pollfd p{fd, POLLIN, 0};
    const int pr = ::poll(&p, 1, 1);  // 1 ms: the watchdog, late replies and idle gaps
    ssize_t r = 0;
    if (pr > 0 && (p.revents & POLLIN) != 0) r = ::read(fd, in.data(), in.size());
    if (r < 0 && errno != EAGAIN && errno != EINTR && errno != EIO) return 1;
    const std::uint64_t now = gateway::monotonic_ns();
    std::lock_guard<std::mutex> g(mutex_);
    advance(now);
    if (now < dead_until_ns_) {  // a cut line: nothing arrives, nothing leaves
      u.reset();
      raw_len = 0;
      late_len_ = 0;
      continue;
    }
    for (ssize_t i = 0; i < r; ++i) {
      const std::uint8_t byte = in[static_cast<std::size_t>(i)];
      if (o_.stuffing) {
        if (u.push(byte)) on_frame(fd, u.frame(), u.size(), now);
      } else if (raw_len < raw.size()) {
        raw[raw_len++] = byte;
        raw_last_ns = now;
      }
    }
    // Idle-line framing: a full-length command at once, a truncated one after an idle gap.
    while (!o_.stuffing && raw_len >= ah::kCommandBytes) {
      on_frame(fd, raw.data(), ah::kCommandBytes, now);
      for (std::size_t j = ah::kCommandBytes; j < raw_len; ++j) raw[j - ah::kCommandBytes] = raw[j];
      raw_len -= ah::kCommandBytes;
    }
    if (!o_.stuffing && raw_len > 0 && now >= raw_last_ns + idle_gap) {
      on_frame(fd, raw.data(), raw_len, now);
      raw_len = 0;
    }
    if (late_len_ > 0 && now >= late_due_ns_) {
      send(fd, late_buf_.data(), late_len_);
      late_len_ = 0;
    }
  }
  return 0;
}

}  // namespace digitus::hand_emulator
