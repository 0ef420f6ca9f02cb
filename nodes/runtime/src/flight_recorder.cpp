#include "digitus/node/flight_recorder.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <string>

#include "digitus/common/error.hpp"
#include "digitus/node/runtime.hpp"

namespace digitus::node {
namespace {

constexpr const char* kHopNames[kHopCount] = {
    "encoder_written",   "encoder_received",   "state_written",   "state_received",
    "window_written",    "window_received",    "step_start",      "step_end",
    "command_written",   "command_received",   "actuation_written", "actuation_received",
    "timer_wake",
};

// Copies `src` into `dst` (size n, NUL-terminated), replacing what JSON would need escaped
// (quote, backslash, control characters) so the dump can print it verbatim.
void copy_json_safe(char* dst, std::size_t n, std::string_view src) noexcept {
  std::size_t i = 0;
  for (; i + 1 < n && i < src.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(src[i]);
    dst[i] = (c < 0x20 || c == '"' || c == '\\' || c >= 0x7f) ? '_' : static_cast<char>(c);
  }
  dst[i] = '\0';
}

std::uint64_t tv_ns(const timeval& tv) {
  return static_cast<std::uint64_t>(tv.tv_sec) * 1000000000ull +
         static_cast<std::uint64_t>(tv.tv_usec) * 1000ull;
}

RusageDelta read_rusage() noexcept {
  rusage ru{};
  RusageDelta r;
  if (::getrusage(RUSAGE_SELF, &ru) != 0) return r;
  r.nivcsw = static_cast<std::uint64_t>(ru.ru_nivcsw);
  r.nvcsw = static_cast<std::uint64_t>(ru.ru_nvcsw);
  r.minflt = static_cast<std::uint64_t>(ru.ru_minflt);
  r.majflt = static_cast<std::uint64_t>(ru.ru_majflt);
  r.cpu_ns = tv_ns(ru.ru_utime) + tv_ns(ru.ru_stime);
  return r;
}

std::uint64_t sub0(std::uint64_t a, std::uint64_t b) { return a > b ? a - b : 0; }

// Appends to a fixed buffer with snprintf; once something does not fit, `full` is set and the
// text is cut at the last mark() so that what is written stays well-formed.
struct LineWriter {
  char* buf;
  std::size_t cap;
  std::size_t pos = 0;
  bool full = false;

  __attribute__((format(printf, 2, 3))) void put(const char* fmt, ...) noexcept {
    if (full) return;
    va_list ap;
    va_start(ap, fmt);
    const int n = std::vsnprintf(buf + pos, cap - pos, fmt, ap);
    va_end(ap);
    if (n < 0 || static_cast<std::size_t>(n) >= cap - pos) {
      full = true;
      buf[pos] = '\0';
      return;
    }
    pos += static_cast<std::size_t>(n);
  }
};

}  // namespace

const char* to_string(Hop hop) noexcept {
  const auto i = static_cast<std::size_t>(hop);
  return i < kHopCount ? kHopNames[i] : "unknown";
}

bool hop_from_string(std::string_view name, Hop& hop) noexcept {
  for (std::size_t i = 0; i < kHopCount; ++i) {
    if (name == kHopNames[i]) {
      hop = static_cast<Hop>(i);
      return true;
    }
  }
  return false;
}

FlightRecorder::FlightRecorder(std::string_view node, std::size_t capacity, std::size_t after)
    : FlightRecorder(node, [&] {
        FlightRecorderOptions o;
        o.capacity = capacity;
        o.after = after;
        return o;
      }()) {}

FlightRecorder::FlightRecorder(std::string_view node, const FlightRecorderOptions& options)
    : options_(options) {
  if (options_.capacity < 2) {
    throw ConfigError("flight recorder: capacity " + std::to_string(options_.capacity) +
                      " ticks, wanted >= 2");
  }
  if (options_.after >= options_.capacity) {
    throw ConfigError("flight recorder: after " + std::to_string(options_.after) +
                      " ticks, wanted < capacity (" + std::to_string(options_.capacity) + ")");
  }
  // At dump time (incident + after) the ring still holds capacity - after - 1 older ticks.
  options_.before = std::min(options_.before, options_.capacity - options_.after - 1);
  copy_json_safe(name_, sizeof name_, node);
  pid_ = static_cast<long>(::getpid());
  ring_.resize(options_.capacity);
  line_.resize(kLineBytes);
  prev_rusage_ = read_rusage();
  tokens_ = options_.max_dumps;
}

FlightRecorder::Slot* FlightRecorder::slot_for(std::uint64_t tick) noexcept {
  Slot& s = ring_[tick % ring_.size()];
  if (s.used && s.tick == tick) return &s;
  // The slot holds tick + m * capacity. m <= 3: this tick left the ring (a very late sample):
  // dropped. Further back: the tick sequence restarted (e.g. the plant was restarted and
  // counts from 0 again), and the new ticks take over the slots.
  if (s.used && s.tick > tick && s.tick - tick <= 3 * static_cast<std::uint64_t>(ring_.size())) {
    ++dropped_;
    return nullptr;
  }
  s = Slot{};
  s.used = true;
  s.tick = tick;
  if (!have_newest_ || tick > newest_) {
    newest_ = tick;
    have_newest_ = true;
  }
  return &s;
}

void FlightRecorder::mark(std::uint64_t tick, Hop hop, std::uint64_t t_ns) noexcept {
  const auto h = static_cast<std::size_t>(hop);
  if (h >= kHopCount) return;
  Slot* s = slot_for(tick);
  if (!s) return;
  s->t_ns[h] = t_ns;
  if (s->count[h] != UINT32_MAX) ++s->count[h];
}

void FlightRecorder::lateness(std::uint64_t tick, std::int64_t late_ns) noexcept {
  Slot* s = slot_for(tick);
  if (!s) return;
  s->has_late = true;
  s->late_ns = late_ns;
}

void FlightRecorder::sample_rusage(std::uint64_t tick) noexcept {
  const RusageDelta now = read_rusage();
  RusageDelta d;
  d.nivcsw = sub0(now.nivcsw, prev_rusage_.nivcsw);
  d.nvcsw = sub0(now.nvcsw, prev_rusage_.nvcsw);
  d.minflt = sub0(now.minflt, prev_rusage_.minflt);
  d.majflt = sub0(now.majflt, prev_rusage_.majflt);
  d.cpu_ns = sub0(now.cpu_ns, prev_rusage_.cpu_ns);
  prev_rusage_ = now;
  record_rusage(tick, d, now_ns());
}

void FlightRecorder::record_rusage(std::uint64_t tick, const RusageDelta& delta,
                                   std::uint64_t t_ns) noexcept {
  Slot* s = slot_for(tick);
  if (!s) return;
  if (s->has_rusage) {  // two samples in one tick: the tick's figure is their sum
    s->rusage.nivcsw += delta.nivcsw;
    s->rusage.nvcsw += delta.nvcsw;
    s->rusage.minflt += delta.minflt;
    s->rusage.majflt += delta.majflt;
    s->rusage.cpu_ns += delta.cpu_ns;
  } else {
    s->rusage = delta;
  }
  s->has_rusage = true;
  s->rusage_t_ns = t_ns;
}

void FlightRecorder::Pending::start(std::uint64_t k, const char* cause, std::uint64_t t) noexcept {
  on = true;
  tick = last_tick = k;
  t_ns = t;
  count = 1;
  std::memcpy(causes[0].text, cause, sizeof causes[0].text);
  causes[0].count = 1;
  n_causes = 1;
}

void FlightRecorder::Pending::merge(std::uint64_t k, const char* cause) noexcept {
  ++count;
  tick = std::min(tick, k);
  last_tick = std::max(last_tick, k);
  for (std::size_t i = 0; i < n_causes; ++i) {
    if (std::strcmp(causes[i].text, cause) == 0) {
      ++causes[i].count;
      return;
    }
  }
  if (n_causes < kMaxCauses) {
    std::memcpy(causes[n_causes].text, cause, sizeof causes[n_causes].text);
    causes[n_causes].count = 1;
    ++n_causes;
  }
}

void FlightRecorder::refill(std::uint64_t tick) noexcept {
  // A full bucket does not save up (the first incident finds it full: the count starts
  // there); ticks that went backwards (a restarted plant counts from 0 again) restart it.
  if (options_.refill_ticks == 0 || tokens_ >= options_.max_dumps || tick < refill_from_) {
    refill_from_ = tick;
    return;
  }
  const std::uint64_t n = (tick - refill_from_) / options_.refill_ticks;
  if (n == 0) return;
  const std::uint64_t room = options_.max_dumps - tokens_;
  tokens_ += static_cast<std::size_t>(std::min(n, room));
  refill_from_ += n * options_.refill_ticks;
}

void FlightRecorder::incident(std::uint64_t tick, const char* cause, std::uint64_t t_ns) noexcept {
  char text[kMaxCause + 1];
  copy_json_safe(text, sizeof text, cause ? std::string_view(cause) : std::string_view("?"));
  // Within `after` ticks of a pending incident: the same dump shows it.
  for (Pending* p : {&armed_, &next_}) {
    if (p->on && tick <= p->tick + options_.after && tick + options_.after >= p->tick) {
      p->merge(tick, text);
      return;
    }
  }
  refill(tick);
  if (tokens_ == 0 || next_.on) {
    ++suppressed_;  // a storm: the dump budget (or the queue) is used up
    return;
  }
  --tokens_;
  (armed_.on ? next_ : armed_).start(tick, text, t_ns);
}

void FlightRecorder::poll(std::uint64_t current_tick, LogSink* out) noexcept {
  if (!armed_.on || current_tick < armed_.tick + options_.after) return;
  dump(std::min(current_tick, armed_.tick + options_.after), out);
}

void FlightRecorder::flush(LogSink* out) noexcept {
  while (armed_.on) {
    const std::uint64_t to = have_newest_ ? newest_ : armed_.tick;
    dump(std::min(std::max(to, armed_.tick), armed_.tick + options_.after), out);
  }
  if (suppressed_ > 0 && out) {
    out->printf("flight: {\"node\":\"%s\",\"pid\":%ld,\"suppressed\":%llu}\n", name_, pid_,
                static_cast<unsigned long long>(suppressed_));
  }
}

// Formats the dump of `inc` over ticks [from, to] into line_ (length line_len_). Returns false
// when the ticks did not all fit; the line is then cut after the last tick that did and says
// "truncated":true, still one valid JSON object.
bool FlightRecorder::format_dump(const Pending& inc, std::uint64_t from,
                                 std::uint64_t to) noexcept {
  // The closing "]}\n" and the truncated flag always fit: the ticks get the rest.
  constexpr std::size_t kTail = 32;
  LineWriter w{line_.data(), line_.size() - kTail};
  w.put(
      "flight: {\"node\":\"%s\",\"pid\":%ld,\"incident\":{\"tick\":%llu,\"last_tick\":%llu,"
      "\"cause\":\"%s\",\"t_ns\":%llu,\"count\":%u,\"causes\":[",
      name_, pid_, static_cast<unsigned long long>(inc.tick),
      static_cast<unsigned long long>(inc.last_tick), inc.causes[0].text,
      static_cast<unsigned long long>(inc.t_ns), inc.count);
  for (std::size_t i = 0; i < inc.n_causes; ++i) {
    w.put("%s{\"cause\":\"%s\",\"count\":%u}", i ? "," : "", inc.causes[i].text,
          inc.causes[i].count);
  }
  w.put("],\"dump\":%zu,\"before\":%zu,\"after\":%zu},\"ticks\":[", dumps_, options_.before,
        options_.after);
  bool first = true;
  bool fits = true;
  for (std::uint64_t k = from; k <= to; ++k) {
    const Slot& s = ring_[k % ring_.size()];
    if (!s.used || s.tick != k) continue;  // nothing seen that tick, or already overwritten
    const std::size_t rollback = w.pos;
    w.put("%s{\"tick\":%llu", first ? "" : ",", static_cast<unsigned long long>(k));
    for (std::size_t h = 0; h < kHopCount; ++h) {
      if (s.count[h] == 0) continue;
      w.put(",\"%s\":%llu", kHopNames[h], static_cast<unsigned long long>(s.t_ns[h]));
      if (s.count[h] > 1) w.put(",\"%s_n\":%u", kHopNames[h], s.count[h]);
    }
    if (s.has_rusage) {
      // cpu_us with one decimal from integers: no floating-point formatting on this path.
      const std::uint64_t tenths = s.rusage.cpu_ns / 100;
      w.put(
          ",\"nivcsw\":%llu,\"nvcsw\":%llu,\"minflt\":%llu,\"majflt\":%llu,\"cpu_us\":%llu.%llu,"
          "\"ru_ns\":%llu",
          static_cast<unsigned long long>(s.rusage.nivcsw),
          static_cast<unsigned long long>(s.rusage.nvcsw),
          static_cast<unsigned long long>(s.rusage.minflt),
          static_cast<unsigned long long>(s.rusage.majflt),
          static_cast<unsigned long long>(tenths / 10),
          static_cast<unsigned long long>(tenths % 10),
          static_cast<unsigned long long>(s.rusage_t_ns));
    }
    if (s.has_late) w.put(",\"late_ns\":%lld", static_cast<long long>(s.late_ns));
    w.put("}");
    if (w.full) {  // this tick did not fit: cut it off
      w.pos = rollback;
      w.buf[w.pos] = '\0';
      fits = false;
      break;
    }
    first = false;
  }
  w.cap = line_.size();  // the tail has its own reserved room
  w.full = false;
  w.put("]%s}\n", fits ? "" : ",\"truncated\":true");
  line_len_ = w.pos;
  return fits;
}

void FlightRecorder::dump(std::uint64_t to_tick, LogSink* out) noexcept {
  const Pending inc = armed_;
  armed_ = next_;  // the queued incident (if any) is next
  next_.on = false;
  ++dumps_;
  if (!out) return;
  // A line longer than the buffer loses ticks from its start, not around the incident: when
  // the ticks do not fit, the window starts later (halfway to the incident) and is formatted
  // again. Rare (a dump of ~100 ticks with every hop is ~90 KB), so the repeat costs little.
  std::uint64_t from = inc.tick > options_.before ? inc.tick - options_.before : 0;
  for (;;) {
    const bool fits = format_dump(inc, from, to_tick);
    if (fits || from >= inc.tick) break;
    from += (inc.tick - from + 1) / 2;
  }
  // One piece: another thread's line cannot land inside it. Queued, not written: the loop
  // does not wait for the log's reader (log_sink.hpp).
  (void)out->write(line_.data(), line_len_);
}

}  // namespace digitus::node
