#pragma once
// Hand-off buffers between a DDS thread (producer) and the node's loop (consumer), and the
// Trigger a loop sleeps on. See docs/bus.md "Threading model".
#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

namespace digitus::bus {

/// The producers' short lock, with backoff: a few spins, then yields (another thread of the
/// same priority runs), then 50 us sleeps, so that under SCHED_FIFO a spinning producer never
/// keeps the CPU from a holder of lower priority pinned to the same core (which plain
/// spinning would, forever).
class ProducerLock {
 public:
  void lock() noexcept {
    for (unsigned n = 0; flag_.test_and_set(std::memory_order_acquire); ++n) {
      if (n < 64) continue;
      if (n < 128) {
        std::this_thread::yield();
      } else {
        std::this_thread::sleep_for(std::chrono::microseconds(50));
      }
    }
  }
  void unlock() noexcept { flag_.clear(std::memory_order_release); }

 private:
  std::atomic_flag flag_ = ATOMIC_FLAG_INIT;
};

/// Latest-value triple buffer: the producer never waits for the consumer and the consumer
/// never waits for the producer; the consumer always sees a whole sample. Concurrent
/// producers serialise on a short ProducerLock (vendors may deliver from several threads).
template <class T>
class LatestValue {
 public:
  void publish(const T& v) noexcept {
    producer_busy_.lock();
    buf_[back_] = v;
    const std::uint8_t old =
        middle_.exchange(static_cast<std::uint8_t>(back_ | kFresh), std::memory_order_acq_rel);
    back_ = static_cast<std::uint8_t>(old & kIndexMask);
    producer_busy_.unlock();
  }
  /// Copies the newest sample if one arrived since the last call; consumer thread only.
  [[nodiscard]] bool take_new(T& out) noexcept {
    if ((middle_.load(std::memory_order_acquire) & kFresh) == 0) return false;
    front_ =
        static_cast<std::uint8_t>(middle_.exchange(front_, std::memory_order_acq_rel) & kIndexMask);
    has_value_ = true;
    out = buf_[front_];
    return true;
  }
  /// Copies the newest sample ever received (new or not); false before the first one.
  [[nodiscard]] bool latest(T& out) noexcept {
    if (take_new(out)) return true;
    if (!has_value_) return false;
    out = buf_[front_];
    return true;
  }

 private:
  static constexpr std::uint8_t kFresh = 0x4;
  static constexpr std::uint8_t kIndexMask = 0x3;
  std::array<T, 3> buf_{};
  std::atomic<std::uint8_t> middle_{1};
  std::uint8_t back_ = 0;   // producer's
  std::uint8_t front_ = 2;  // consumer's
  bool has_value_ = false;
  ProducerLock producer_busy_;
};

/// Bounded single-consumer FIFO, capacity fixed at construction (configure time). A full
/// queue drops the new sample and counts it.
template <class T>
class SampleQueue {
 public:
  explicit SampleQueue(std::size_t capacity) : slots_(capacity + 1) {}
  std::size_t capacity() const { return slots_.size() - 1; }
  bool push(const T& v) noexcept {
    producer_busy_.lock();
    const std::size_t head = head_.load(std::memory_order_relaxed);
    const std::size_t next = (head + 1) % slots_.size();
    bool ok = false;
    if (next != tail_.load(std::memory_order_acquire)) {
      slots_[head] = v;
      head_.store(next, std::memory_order_release);
      ok = true;
    } else {
      dropped_.fetch_add(1, std::memory_order_relaxed);
    }
    producer_busy_.unlock();
    return ok;
  }
  [[nodiscard]] bool pop(T& out) noexcept {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return false;
    out = slots_[tail];
    tail_.store((tail + 1) % slots_.size(), std::memory_order_release);
    return true;
  }
  std::uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }

 private:
  std::vector<T> slots_;
  std::atomic<std::size_t> head_{0};
  std::atomic<std::size_t> tail_{0};
  std::atomic<std::uint64_t> dropped_{0};
  ProducerLock producer_busy_;
};

/// What a node's loop sleeps on: readers attached to a Trigger notify it on every sample, the
/// loop waits until its predicate holds ("state and window for tick k") or a deadline passes.
/// No polling: the loop sleeps in the kernel until a sample or the deadline.
class Trigger {
 public:
  using Clock = std::chrono::steady_clock;
  void notify() noexcept {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ++generation_;
    }
    cv_.notify_all();
  }
  /// Waits until pred() is true (checked at once and after every notification) or the
  /// deadline passes; returns pred()'s last value. pred runs on the waiting thread, outside the
  /// trigger's mutex: a predicate may take locks that a notifier holds while it notifies (the
  /// executor's step mutex, a fake bus's delivery lock) without a lock-order inversion. The
  /// generation is read before pred, so a notification between pred and the wait is not lost.
  template <class Pred>
  [[nodiscard]] bool wait_until(Clock::time_point deadline, Pred pred) {
    for (;;) {
      std::uint64_t seen = 0;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        seen = generation_;
      }
      if (pred()) return true;
      std::unique_lock<std::mutex> lock(mutex_);
      if (!cv_.wait_until(lock, deadline, [&] { return generation_ != seen; })) {
        lock.unlock();
        return pred();
      }
    }
  }
  template <class Pred>
  [[nodiscard]] bool wait_for(Clock::duration timeout, Pred pred) {
    return wait_until(Clock::now() + timeout, pred);
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  std::uint64_t generation_ = 0;
};

}  // namespace digitus::bus
