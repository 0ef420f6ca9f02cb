#pragma once
// Output that a real-time loop can write without waiting for the reader (issue 10): a node's
// log lines, its flight-recorder dumps and the plant's CSV rows are copied into a ring
// allocated at start-up, and a thread of the sink's own writes them to the file descriptor.
// The loop never makes the write(2) itself, so a slow reader (the pipe digitus-launch drains
// at SCHED_OTHER behind busy processes, a file write that waits for the disk) holds up the
// writer thread only. Measured before the change: a 1 MiB flush of the plant's CSV took up to
// 1.1 ms in the plant's loop, and a 64 KiB dump fills a pipe exactly, so the loop then waits
// for the launcher to be scheduled and read (docs/realtime.md "Output from the loop").
//
// The writer thread runs at SCHED_OTHER whatever the node's policy (its CPU affinity stays the
// node's): output is not real time, and at a real-time priority a writer busy with a large
// backlog would hold a CPU from the SCHED_OTHER processes that read it.
//
// When the ring is full: a kDrop sink (the log) drops the whole write and counts it, and the
// next write that fits is preceded by one line saying how many were dropped; a kWait sink (a
// data file, whose rows must all arrive) waits for room. write() and printf() never allocate;
// a write is all or nothing, so lines of several threads never interleave.
#include <atomic>
#include <condition_variable>
#include <cstdarg>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>

#include <pthread.h>
#include <semaphore.h>

namespace digitus::node {

class LogSink {
 public:
  enum class WhenFull : std::uint8_t { kDrop, kWait };
  /// Longest line printf() formats; a longer one is cut and ends in "...\n".
  static constexpr std::size_t kMaxLine = 2048;

  struct Stats {
    std::uint64_t queued_bytes = 0;   ///< accepted by write()
    std::uint64_t written_bytes = 0;  ///< written to the descriptor by the writer thread
    std::uint64_t dropped_writes = 0, dropped_bytes = 0;  ///< kDrop: refused for want of room
    std::uint64_t waits = 0;                              ///< kWait: writes that waited for room
    std::uint64_t write_errors = 0;  ///< write(2) failures (the bytes are then discarded)
    std::uint64_t max_write_ns = 0;  ///< the writer thread's longest write(2): what a loop
                                     ///< writing itself would have waited
  };

  /// Allocates (and touches, so memory locking covers it) a ring of `capacity` bytes and
  /// starts the writer thread, named `name` (at most 15 characters are kept). `fd` stays the
  /// caller's: the sink never closes it. RunTimeError when the thread cannot be made.
  LogSink(int fd, std::size_t capacity, WhenFull when_full, std::string_view name);
  /// Writes what is queued (waiting at most 5 s for the reader) and ends the thread.
  ~LogSink();
  LogSink(const LogSink&) = delete;
  LogSink& operator=(const LogSink&) = delete;

  /// Queues `n` bytes as one piece. kDrop: false (and counted) when they do not fit now, or
  /// are larger than the ring. kWait: waits for room; false only for more than the ring.
  bool write(const char* data, std::size_t n) noexcept;
  bool write(std::string_view s) noexcept { return write(s.data(), s.size()); }
  /// printf into a stack buffer (kMaxLine), then write().
  bool printf(const char* fmt, ...) noexcept __attribute__((format(printf, 2, 3)));
  bool vprintf(const char* fmt, std::va_list ap) noexcept;
  /// Waits until everything queued before the call is written, at most `timeout_ms`; false
  /// when the reader did not take it in time. Not for the loop: at shutdown and in tests.
  bool flush(int timeout_ms = 5000) noexcept;

  [[nodiscard]] Stats stats() const noexcept;
  [[nodiscard]] int fd() const noexcept { return fd_; }
  [[nodiscard]] std::size_t capacity() const noexcept { return capacity_; }

 private:
  void drain_loop() noexcept;
  // Copies [data, data + n) into the ring at position pos (wrapping).
  void copy_in(std::uint64_t pos, const char* data, std::size_t n) noexcept;

  const int fd_;
  const std::size_t capacity_;
  const WhenFull when_full_;
  std::unique_ptr<char[]> ring_;
  // Positions are byte counts since the start: head_ written by producers (under mu_), tail_
  // by the writer thread; used = head_ - tail_.
  std::atomic<std::uint64_t> head_{0};
  std::atomic<std::uint64_t> tail_{0};
  pthread_mutex_t mu_;  // producers; priority inheritance: a preempted holder is boosted
  sem_t data_;          // posted by a producer after queueing, and to stop
  sem_t room_;          // posted by the writer thread after freeing room, for kWait producers
  std::atomic<int> room_waiters_{0};
  std::atomic<bool> sleeping_{false};  // the writer thread waits on data_
  std::atomic<bool> stop_{false};
  // Producer-side counts (under mu_), the writer thread's (its own), read by stats().
  std::atomic<std::uint64_t> queued_{0}, dropped_writes_{0}, dropped_bytes_{0}, waits_{0};
  std::atomic<std::uint64_t> written_{0}, write_errors_{0}, max_write_ns_{0};
  // Drops already announced (under mu_).
  std::uint64_t reported_drops_ = 0, reported_drop_bytes_ = 0;
  std::mutex flush_mu_;
  std::condition_variable flushed_;
  std::thread thread_;
};

/// The process's log, on stderr (1 MiB, kDrop, thread "digitus-log"): made on first use,
/// never destroyed (threads may log until the process ends); NodeCli::run makes it before the
/// node's body and flushes it before it returns. Not a node (a tool, a test) may use it too.
LogSink& log_sink();
/// log_sink().printf(...): one line (the format ends in "\n").
bool logf(const char* fmt, ...) noexcept __attribute__((format(printf, 1, 2)));

/// A stdio stream whose bytes go to `sink` (fopencookie; its own `buffer` bytes of stdio
/// buffering, so each sink write is one buffer): code that writes to a FILE* (the plant's CSV
/// rows) writes without a system call. fclose() flushes the stream into the sink; the sink
/// must outlive the stream. RunTimeError when the stream cannot be made.
std::FILE* open_sink_stream(LogSink& sink, std::size_t buffer);

}  // namespace digitus::node
