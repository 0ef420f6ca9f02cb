#pragma once
// The typed bus API: Participant, Writer<T>, Reader<T>. Three backends sit behind it (Fast DDS,
// Cyclone DDS, an in-process fake for unit tests), chosen at run time by Participant's vendor;
// node code never branches on the vendor and never sees a vendor header.
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>

#include "digitus/bus/handoff.hpp"
#include "digitus/bus/messages.hpp"
#include "digitus/bus/qos.hpp"
#include "digitus/bus/status.hpp"
#include "digitus/bus/topics.hpp"

namespace digitus::bus {

enum class Vendor : std::uint8_t { kFastDds, kCycloneDds, kFake };

/// "fastdds" | "cyclonedds" | "fake"; throws ConfigError listing the allowed names.
Vendor parse_vendor(std::string_view name);
const char* to_string(Vendor v);
/// True when the vendor's adapter is compiled in (DIGITUS_WITH_FASTDDS/_CYCLONEDDS).
bool vendor_available(Vendor v);
/// The first compiled-in vendor: cyclonedds, else fastdds.
Vendor default_vendor();

inline constexpr int kMaxDomainId = 232;
/// Highest domain id DDS Security documents may name (Cyclone 0.10's parser stops at 230).
inline constexpr int kMaxSecureDomainId = 230;
/// Fast DDS's participant announcement (SPDP) period: the built-in settings, the shipped XML
/// profiles (deploy/dds/fastdds-*.xml) and the board profiles digitus-launch writes. Fast DDS
/// 2.9's own 3 s made a late joiner wait up to 3 s for its first sample (fastdds_backend.cpp).
inline constexpr std::int64_t kFastDdsAnnouncementPeriodNs = 250 * kMs;

/// How to join the bus. Defaults are loopback-only: nothing leaves the host unless a profile
/// file says so.
struct ParticipantConfig {
  Vendor vendor = default_vendor();
  int domain_id = 0;  ///< 0..232
  /// Vendor profile file (Fast DDS XML with a participant profile "digitus_participant", or a
  /// Cyclone XML config). "" = built-in loopback-only settings. "{vendor}" in the path is
  /// replaced by the vendor name, so one flag serves both vendors.
  std::string profile;
  std::string name = "digitus";     ///< participant name (shows in discovery)
  int max_local_participants = 32;  ///< loopback discovery range (DDS-NOTES.md)
  /// The run's sample time: control streams' default deadline and lease follow it
  /// (topic_qos). Nodes set it from their ts; (0, 1] s.
  double sample_time_s = 0.01;
  /// DDS Security (docs/security.md): this participant's credential directory, one node's
  /// output of tools/digitus-pki (identity_ca.pem, cert.pem, key.pem, permissions_ca.pem,
  /// governance.p7s, permissions.p7s). "" = no security. Missing files throw FileError; a
  /// vendor that refuses the credentials (expired, not signed by the CA) throws RunTimeError:
  /// a participant never falls back to running insecure.
  std::string security;

  /// Applies DIGITUS_DDS, DIGITUS_DDS_DOMAIN, DIGITUS_DDS_PROFILE, DIGITUS_DDS_SECURITY when set.
  void apply_environment();
  /// Throws ConfigError / FileError naming the bad field.
  void validate() const;
  /// `profile` with "{vendor}" substituted.
  std::string resolved_profile() const;
};

/// The credential files of ParticipantConfig::security, as absolute paths.
struct SecurityFiles {
  std::string identity_ca, identity_cert, private_key, permissions_ca, governance, permissions;
  std::string identity_crl;  ///< "" when the directory has no identity_crl.pem
};
/// Paths of the six files in `dir` (made absolute), and of its optional identity_crl.pem (a
/// revocation list of the identity CA); throws FileError naming a missing one.
SecurityFiles security_files(const std::string& dir);

/// Result of a write. Never thrown: writes are on the per-cycle path.
enum class WriteStatus : std::uint8_t {
  kOk,
  kTooLong,  ///< a bounded sequence or string holds more than its bound: nothing was sent
  kTimeout,  ///< reliable writer blocked past max_blocking
  kError     ///< vendor error
};
const char* to_string(WriteStatus s);

/// What a reader knows about one sample besides its content.
struct SampleInfo {
  /// The writer that sent it: an id that is the same in StatusEvent::writer when that
  /// writer's liveliness changes (the vendor's publication handle, folded to 64 bits); 0 =
  /// unknown.
  std::uint64_t writer = 0;
  std::uint64_t rx_ns = 0;  ///< when it was delivered (steady_clock ns, node::now_ns's clock)
};

/// A reader's per-sample callback: callable as f(msg) or f(msg, info).
template <class T>
class SampleCallback {
 public:
  SampleCallback() = default;
  template <class F, std::enable_if_t<std::is_invocable_v<F&, const T&, const SampleInfo&>, int> = 0>
  SampleCallback(F f) : fn_(std::move(f)) {}  // NOLINT(google-explicit-constructor)
  template <class F, std::enable_if_t<std::is_invocable_v<F&, const T&> &&
                                          !std::is_invocable_v<F&, const T&, const SampleInfo&>,
                                      int> = 0>
  SampleCallback(F f)  // NOLINT(google-explicit-constructor)
      : fn_([f = std::move(f)](const T& m, const SampleInfo&) mutable { f(m); }) {}
  explicit operator bool() const { return static_cast<bool>(fn_); }
  void operator()(const T& m, const SampleInfo& i) const { fn_(m, i); }

 private:
  std::function<void(const T&, const SampleInfo&)> fn_;
};

namespace detail {
/// Receives converted samples on a DDS thread.
class SampleSink {
 public:
  virtual ~SampleSink() = default;
  /// info.writer from the vendor; the sink stamps info.rx_ns.
  virtual void deliver(const void* msg, SampleInfo info) noexcept = 0;
};
/// What a backend needs to create an endpoint.
struct EndpointSpec {
  TypeId type;
  std::string topic;
  Qos qos;
  StatusCounters* status;
};
class WriterBackend {
 public:
  virtual ~WriterBackend() = default;
  /// msg points to the plain struct of spec.type. now = false: the sample may wait in the
  /// writer until flush() (Writer::Send::kBatch).
  virtual WriteStatus write(const void* msg, bool now) noexcept = 0;
  /// Sends what write(msg, false) left waiting; a no-op where the vendor sends at once.
  virtual void flush() noexcept {}
  virtual WriteStatus assert_liveliness() noexcept = 0;
};
class ReaderBackend {
 public:
  virtual ~ReaderBackend() = default;
};
class ParticipantBackend {
 public:
  virtual ~ParticipantBackend() = default;
  virtual std::unique_ptr<WriterBackend> create_writer(const EndpointSpec& spec) = 0;
  virtual std::unique_ptr<ReaderBackend> create_reader(const EndpointSpec& spec,
                                                       SampleSink* sink) = 0;
};
}  // namespace detail

/// A member of one DDS domain. Throws ConfigError / FileError on bad configuration.
class Participant {
 public:
  explicit Participant(ParticipantConfig config);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  Vendor vendor() const { return config_.vendor; }
  int domain_id() const { return config_.domain_id; }
  const ParticipantConfig& config() const { return config_; }
  detail::ParticipantBackend& backend() { return *impl_; }

 private:
  ParticipantConfig config_;
  std::unique_ptr<detail::ParticipantBackend> impl_;
};

/// Options of a writer. Empty fields take the topic table's defaults.
struct WriterOptions {
  std::optional<Qos> qos;
  std::string topic;         ///< override the topic name (tests, benchmarks)
  StatusCallback on_status;  ///< runs on a DDS thread
};

/// Typed writer. One thread writes; write() does not allocate after the first sample.
template <class T>
class Writer {
 public:
  explicit Writer(Participant& p, WriterOptions options = {}) : status_(new StatusCounters) {
    const TopicInfo& info = topic_info(TypeOf<T>::kId);
    Qos qos = options.qos.value_or(topic_qos(TypeOf<T>::kId, p.config().sample_time_s));
    std::string topic = options.topic.empty() ? std::string(info.name) : options.topic;
    qos.validate("writer of '" + topic + "'");
    status_->set_callback(std::move(options.on_status));
    impl_ = p.backend().create_writer({TypeOf<T>::kId, topic, qos, status_.get()});
  }
  /// kNow: the sample goes out at once. kBatch: it waits, with this writer's other batched
  /// samples, until flush(), and then all of them leave as one message per reader: one
  /// send and one wake-up of each reader for a node's whole step (six fingers' windows,
  /// states or commands). Cyclone DDS batches (its WriteBatch mode, with dds_write_flush);
  /// Fast DDS 2.9 and the fake bus have no batching and send each sample at once.
  enum class Send { kNow, kBatch };
  /// Sends msg. kTooLong (nothing sent) when a bounded field exceeds its bound.
  [[nodiscard]] WriteStatus write(const T& msg, Send send = Send::kNow) noexcept {
    if (!within_bounds(msg)) return WriteStatus::kTooLong;
    return impl_->write(&msg, send == Send::kNow);
  }
  /// Sends every sample written with Send::kBatch since the last flush.
  void flush() noexcept { impl_->flush(); }
  /// Asserts liveliness without writing (manual liveliness kinds; a write also asserts it).
  [[nodiscard]] WriteStatus assert_liveliness() noexcept { return impl_->assert_liveliness(); }
  const StatusCounters& status() const { return *status_; }

 private:
  std::unique_ptr<StatusCounters> status_;
  std::unique_ptr<detail::WriterBackend> impl_;
};

/// Options of a reader.
template <class T>
struct ReaderOptions {
  std::optional<Qos> qos;
  std::string topic;
  /// 0: latest-value only. N > 0: also keep the last N samples for take().
  std::size_t queue_depth = 0;
  /// Called on the DDS thread for every sample, before the hand-off (lowest latency path:
  /// e.g. a reply written from here), as f(msg) or f(msg, info). Must not block.
  SampleCallback<T> on_sample;
  Trigger* trigger = nullptr;  ///< notified after every sample
  StatusCallback on_status;    ///< runs on a DDS thread
};

/// Typed reader. The DDS thread converts each sample and hands it over (latest value, and a
/// bounded queue when asked); the consumer side (latest/take_new/take) never blocks.
template <class T>
class Reader {
 public:
  explicit Reader(Participant& p, ReaderOptions<T> options = {})
      : state_(new State(options.queue_depth)) {
    const TopicInfo& info = topic_info(TypeOf<T>::kId);
    Qos qos = options.qos.value_or(topic_qos(TypeOf<T>::kId, p.config().sample_time_s));
    std::string topic = options.topic.empty() ? std::string(info.name) : options.topic;
    qos.validate("reader of '" + topic + "'");
    state_->on_sample = std::move(options.on_sample);
    state_->trigger = options.trigger;
    state_->status.set_callback(std::move(options.on_status));
    impl_ = p.backend().create_reader({TypeOf<T>::kId, topic, qos, &state_->status}, state_.get());
  }
  ~Reader() { impl_.reset(); }  // stop deliveries before the state goes
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;
  Reader(Reader&&) noexcept = default;

  /// Newest sample if one arrived since the last take_new/latest.
  [[nodiscard]] bool take_new(T& out) noexcept { return state_->latest.take_new(out); }
  /// Newest sample ever received.
  [[nodiscard]] bool latest(T& out) noexcept { return state_->latest.latest(out); }
  /// Oldest queued sample (queue_depth > 0).
  [[nodiscard]] bool take(T& out) noexcept { return state_->queue && state_->queue->pop(out); }
  std::uint64_t received() const { return state_->received.load(std::memory_order_acquire); }
  /// When the newest sample was delivered (steady_clock ns, node::now_ns's clock; 0 = none).
  std::uint64_t last_receive_ns() const { return state_->rx_ns.load(std::memory_order_acquire); }
  std::uint64_t dropped() const { return state_->queue ? state_->queue->dropped() : 0; }
  const StatusCounters& status() const { return state_->status; }

 private:
  struct State final : detail::SampleSink {
    explicit State(std::size_t depth)
        : queue(depth > 0 ? std::make_unique<SampleQueue<T>>(depth) : nullptr) {}
    void deliver(const void* msg, SampleInfo info) noexcept override {
      const T& m = *static_cast<const T*>(msg);
      info.rx_ns = static_cast<std::uint64_t>(
          std::chrono::duration_cast<std::chrono::nanoseconds>(
              std::chrono::steady_clock::now().time_since_epoch())
              .count());
      rx_ns.store(info.rx_ns, std::memory_order_release);
      if (on_sample) on_sample(m, info);
      latest.publish(m);
      if (queue) (void)queue->push(m);
      // Counted once it can be taken: a consumer that sees received() change finds the sample
      // (counting first let a loop wake, find nothing, and miss the notification after it).
      received.fetch_add(1, std::memory_order_release);
      if (trigger) trigger->notify();
    }
    LatestValue<T> latest;
    std::unique_ptr<SampleQueue<T>> queue;
    SampleCallback<T> on_sample;
    Trigger* trigger = nullptr;
    StatusCounters status;
    std::atomic<std::uint64_t> received{0};
    std::atomic<std::uint64_t> rx_ns{0};
  };
  std::unique_ptr<State> state_;
  std::unique_ptr<detail::ReaderBackend> impl_;
};

}  // namespace digitus::bus
