#include "digitus/node/log_sink.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <ctime>

#include <sched.h>
#include <sys/uio.h>
#include <unistd.h>

#include "digitus/common/error.hpp"
#include "digitus/node/runtime.hpp"

namespace digitus::node {
namespace {

// sem_timedwait takes CLOCK_REALTIME: now + ms.
timespec realtime_in(int ms) noexcept {
  timespec t{};
  ::clock_gettime(CLOCK_REALTIME, &t);
  t.tv_sec += ms / 1000;
  t.tv_nsec += static_cast<long>(ms % 1000) * 1'000'000L;
  if (t.tv_nsec >= 1'000'000'000L) {
    ++t.tv_sec;
    t.tv_nsec -= 1'000'000'000L;
  }
  return t;
}

}  // namespace

LogSink::LogSink(int fd, std::size_t capacity, WhenFull when_full, std::string_view name)
    : fd_(fd),
      capacity_(std::max<std::size_t>(capacity, 256)),
      when_full_(when_full),
      ring_(new char[capacity_]) {
  std::memset(ring_.get(), 0, capacity_);  // fault the pages in now, not in the loop
  pthread_mutexattr_t a;
  ::pthread_mutexattr_init(&a);
  ::pthread_mutexattr_setprotocol(&a, PTHREAD_PRIO_INHERIT);
  ::pthread_mutex_init(&mu_, &a);
  ::pthread_mutexattr_destroy(&a);
  ::sem_init(&data_, 0, 0);
  ::sem_init(&room_, 0, 0);
  char thread_name[16] = {};
  std::memcpy(thread_name, name.data(), std::min<std::size_t>(name.size(), 15));
  try {
    thread_ = std::thread([this, n = std::string(thread_name)] {
      ::pthread_setname_np(::pthread_self(), n.c_str());
      // Output is not real time: SCHED_OTHER at nice 0 whatever the creating thread had.
      sched_param sp{};
      sp.sched_priority = 0;
      (void)::pthread_setschedparam(::pthread_self(), SCHED_OTHER, &sp);
      drain_loop();
    });
  } catch (const std::system_error& e) {
    throw RunTimeError(std::string("log writer thread '") + thread_name +
                       "' cannot be started: " + e.what());
  }
}

LogSink::~LogSink() {
  (void)flush(5000);
  stop_.store(true, std::memory_order_release);
  ::sem_post(&data_);
  thread_.join();
  ::sem_destroy(&data_);
  ::sem_destroy(&room_);
  ::pthread_mutex_destroy(&mu_);
}

void LogSink::copy_in(std::uint64_t pos, const char* data, std::size_t n) noexcept {
  const std::size_t at = static_cast<std::size_t>(pos % capacity_);
  const std::size_t first = std::min(n, capacity_ - at);
  std::memcpy(ring_.get() + at, data, first);
  if (first < n) std::memcpy(ring_.get(), data + first, n - first);
}

bool LogSink::write(const char* data, std::size_t n) noexcept {
  if (n == 0) return true;
  ::pthread_mutex_lock(&mu_);  // the drop counts and their announcement change under it too
  if (n > capacity_) {
    dropped_writes_.fetch_add(1, std::memory_order_relaxed);
    dropped_bytes_.fetch_add(n, std::memory_order_relaxed);
    ::pthread_mutex_unlock(&mu_);
    return false;
  }
  for (bool counted_wait = false;;) {
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    const std::size_t used = static_cast<std::size_t>(head - tail_.load(std::memory_order_acquire));
    // The announcement of earlier drops goes first, when it fits with the write.
    char note[128];
    std::size_t note_n = 0;
    const std::uint64_t drops = dropped_writes_.load(std::memory_order_relaxed);
    const std::uint64_t drop_bytes = dropped_bytes_.load(std::memory_order_relaxed);
    if (drops > reported_drops_) {
      const int k =
          std::snprintf(note, sizeof note,
                        "log: %llu writes (%llu bytes) dropped: the log's reader did not keep up\n",
                        static_cast<unsigned long long>(drops - reported_drops_),
                        static_cast<unsigned long long>(drop_bytes - reported_drop_bytes_));
      note_n = k > 0 ? std::min(static_cast<std::size_t>(k), sizeof note - 1) : 0;
    }
    if (used + note_n + n <= capacity_) {
      if (note_n > 0) {
        copy_in(head, note, note_n);
        reported_drops_ = drops;
        reported_drop_bytes_ = drop_bytes;
      }
      copy_in(head + note_n, data, n);
      head_.store(head + note_n + n, std::memory_order_seq_cst);
      queued_.fetch_add(n, std::memory_order_relaxed);
      ::pthread_mutex_unlock(&mu_);
      // Wake the writer thread only when it sleeps (it says so, then looks at head_ again:
      // either it sees this write or this load sees it asleep; both seq_cst).
      if (sleeping_.load(std::memory_order_seq_cst)) ::sem_post(&data_);
      return true;
    }
    if (when_full_ == WhenFull::kDrop || stop_.load(std::memory_order_acquire)) {
      dropped_writes_.fetch_add(1, std::memory_order_relaxed);
      dropped_bytes_.fetch_add(n, std::memory_order_relaxed);
      ::pthread_mutex_unlock(&mu_);
      return false;
    }
    // kWait: room comes when the writer thread has written; wake it and wait for it.
    if (!counted_wait) {
      waits_.fetch_add(1, std::memory_order_relaxed);
      counted_wait = true;
    }
    room_waiters_.fetch_add(1, std::memory_order_acq_rel);
    ::pthread_mutex_unlock(&mu_);
    ::sem_post(&data_);
    const timespec until = realtime_in(50);
    while (::sem_timedwait(&room_, &until) != 0 && errno == EINTR) {
    }
    room_waiters_.fetch_sub(1, std::memory_order_acq_rel);
    ::pthread_mutex_lock(&mu_);
  }
}

bool LogSink::vprintf(const char* fmt, std::va_list ap) noexcept {
  char line[kMaxLine];
  const int k = std::vsnprintf(line, sizeof line, fmt, ap);
  if (k < 0) return false;
  std::size_t n = static_cast<std::size_t>(k);
  if (n >= sizeof line) {  // cut: say so, keep the line a line
    n = sizeof line - 1;
    std::memcpy(line + n - 4, "...\n", 4);
  }
  return write(line, n);
}

bool LogSink::printf(const char* fmt, ...) noexcept {
  std::va_list ap;
  va_start(ap, fmt);
  const bool ok = vprintf(fmt, ap);
  va_end(ap);
  return ok;
}

void LogSink::drain_loop() noexcept {
  for (;;) {
    const bool stopping = stop_.load(std::memory_order_acquire);
    const std::uint64_t head = head_.load(std::memory_order_acquire);
    std::uint64_t tail = tail_.load(std::memory_order_relaxed);
    if (head == tail) {
      if (stopping) return;
      sleeping_.store(true, std::memory_order_seq_cst);
      if (head_.load(std::memory_order_seq_cst) == tail && !stop_.load()) {
        const timespec until = realtime_in(200);
        while (::sem_timedwait(&data_, &until) != 0 && errno == EINTR) {
        }
      }
      sleeping_.store(false, std::memory_order_relaxed);
      continue;
    }
    // Everything queued, in one writev (two pieces where the ring wraps).
    const std::size_t at = static_cast<std::size_t>(tail % capacity_);
    const std::size_t n = static_cast<std::size_t>(head - tail);
    const std::size_t first = std::min(n, capacity_ - at);
    iovec v[2] = {{ring_.get() + at, first}, {ring_.get(), n - first}};
    const std::uint64_t t0 = now_ns();
    const ssize_t w = ::writev(fd_, v, n > first ? 2 : 1);
    const std::uint64_t took = now_ns() - t0;
    if (took > max_write_ns_.load(std::memory_order_relaxed))
      max_write_ns_.store(took, std::memory_order_relaxed);
    std::size_t done = 0;
    if (w > 0) {
      done = static_cast<std::size_t>(w);
      written_.fetch_add(done, std::memory_order_relaxed);
    } else if (w < 0 && errno == EINTR) {
      continue;
    } else {  // the descriptor is gone or broken: discard, count, go on
      write_errors_.fetch_add(1, std::memory_order_relaxed);
      done = n;
    }
    tail += done;
    tail_.store(tail, std::memory_order_release);
    if (room_waiters_.load(std::memory_order_acquire) > 0) ::sem_post(&room_);
    { std::lock_guard<std::mutex> g(flush_mu_); }
    flushed_.notify_all();
  }
}

bool LogSink::flush(int timeout_ms) noexcept {
  const std::uint64_t target = head_.load(std::memory_order_acquire);
  ::sem_post(&data_);
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  std::unique_lock<std::mutex> lk(flush_mu_);
  return flushed_.wait_until(lk, until,
                             [&] { return tail_.load(std::memory_order_acquire) >= target; });
}

LogSink::Stats LogSink::stats() const noexcept {
  Stats s;
  s.queued_bytes = queued_.load(std::memory_order_relaxed);
  s.written_bytes = written_.load(std::memory_order_relaxed);
  s.dropped_writes = dropped_writes_.load(std::memory_order_relaxed);
  s.dropped_bytes = dropped_bytes_.load(std::memory_order_relaxed);
  s.waits = waits_.load(std::memory_order_relaxed);
  s.write_errors = write_errors_.load(std::memory_order_relaxed);
  s.max_write_ns = max_write_ns_.load(std::memory_order_relaxed);
  return s;
}

LogSink& log_sink() {
  // Never destroyed: DDS threads may log while the process exits; exit() flushes it.
  static LogSink* sink = [] {
    auto* s =
        new LogSink(STDERR_FILENO, std::size_t{1} << 20, LogSink::WhenFull::kDrop, "digitus-log");
    std::atexit([] { (void)log_sink().flush(2000); });
    return s;
  }();
  return *sink;
}

bool logf(const char* fmt, ...) noexcept {
  std::va_list ap;
  va_start(ap, fmt);
  const bool ok = log_sink().vprintf(fmt, ap);
  va_end(ap);
  return ok;
}

namespace {
ssize_t sink_stream_write(void* cookie, const char* buf, std::size_t n) {
  // A kWait sink takes it all (or it is larger than the ring: then the stream reports an
  // error, as a full disk would).
  return static_cast<LogSink*>(cookie)->write(buf, n) ? static_cast<ssize_t>(n) : -1;
}
}  // namespace

std::FILE* open_sink_stream(LogSink& sink, std::size_t buffer) {
  cookie_io_functions_t io{};
  io.write = sink_stream_write;
  std::FILE* f = ::fopencookie(&sink, "w", io);
  if (f == nullptr) throw RunTimeError(std::string("fopencookie: ") + std::strerror(errno));
  if (buffer == 0)
    std::setvbuf(f, nullptr, _IONBF, 0);
  else
    std::setvbuf(f, nullptr, _IOFBF, buffer);
  return f;
}

}  // namespace digitus::node
