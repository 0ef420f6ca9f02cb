// The in-process fake: same API, no network. Samples are delivered synchronously on the
// writer's thread to every compatible reader of the same domain and topic. It models matching
// and the request-offered QoS check (with the same events as the vendors); it does not model
// deadline, liveliness, loss or durability.
#include <algorithm>
#include <map>
#include <mutex>
#include <vector>

#include "backends.hpp"
#include "digitus/common/error.hpp"

namespace digitus::bus::detail {
namespace {

struct FakeEndpoint {
  EndpointSpec spec;
  SampleSink* sink = nullptr;  // readers only
  std::size_t id = 0;
};

struct FakeDomain {
  std::vector<FakeEndpoint> writers, readers;
};

class FakeBus {
 public:
  static FakeBus& instance() {
    static FakeBus bus;
    return bus;
  }
  std::recursive_mutex mutex;
  std::map<int, FakeDomain> domains;
  std::size_t next_id = 1;
};

void check_type(const FakeDomain& d, const EndpointSpec& spec) {
  auto clash = [&](const FakeEndpoint& e) {
    return e.spec.topic == spec.topic && e.spec.type != spec.type;
  };
  if (std::any_of(d.writers.begin(), d.writers.end(), clash) ||
      std::any_of(d.readers.begin(), d.readers.end(), clash))
    throw ConfigError("topic '" + spec.topic + "' already exists with another type");
}

void count_matched(StatusCounters* s, const std::string& topic, bool writer, int current) {
  StatusEvent e;
  e.kind = writer ? StatusKind::kPublicationMatched : StatusKind::kSubscriptionMatched;
  e.change = 1;
  e.current = current;
  s->record(e, topic.c_str(), writer);
}

int matched_count(const FakeDomain& d, const FakeEndpoint& self, bool self_is_writer) {
  int n = 0;
  for (const auto& o : self_is_writer ? d.readers : d.writers) {
    if (o.spec.topic != self.spec.topic) continue;
    const Qos& w = self_is_writer ? self.spec.qos : o.spec.qos;
    const Qos& r = self_is_writer ? o.spec.qos : self.spec.qos;
    if (*incompatible_policy(w, r) == '\0') ++n;
  }
  return n;
}

// Pairs a new endpoint with the existing ones: matched or incompatible events on both sides.
void pair(FakeDomain& d, const FakeEndpoint& added, bool added_is_writer) {
  for (const auto& o : added_is_writer ? d.readers : d.writers) {
    if (o.spec.topic != added.spec.topic) continue;
    const FakeEndpoint& w = added_is_writer ? added : o;
    const FakeEndpoint& r = added_is_writer ? o : added;
    const char* policy = incompatible_policy(w.spec.qos, r.spec.qos);
    if (*policy != '\0') {
      StatusEvent e;
      e.change = 1;
      e.policy = policy;
      e.kind = StatusKind::kOfferedIncompatibleQos;
      w.spec.status->record(e, w.spec.topic.c_str(), true);
      e.kind = StatusKind::kRequestedIncompatibleQos;
      r.spec.status->record(e, r.spec.topic.c_str(), false);
      continue;
    }
    count_matched(w.spec.status, w.spec.topic, true, matched_count(d, w, true));
    count_matched(r.spec.status, r.spec.topic, false, matched_count(d, r, false));
  }
}

class FakeWriter final : public WriterBackend {
 public:
  FakeWriter(int domain, std::size_t id, EndpointSpec spec)
      : domain_(domain), id_(id), spec_(std::move(spec)) {}
  ~FakeWriter() override {
    auto& bus = FakeBus::instance();
    std::lock_guard<std::recursive_mutex> lock(bus.mutex);
    auto& ws = bus.domains[domain_].writers;
    ws.erase(std::remove_if(ws.begin(), ws.end(), [&](auto& e) { return e.id == id_; }), ws.end());
  }
  WriteStatus write(const void* msg, bool /*now: the fake bus delivers at once*/) noexcept override {
    auto& bus = FakeBus::instance();
    std::lock_guard<std::recursive_mutex> lock(bus.mutex);
    for (const auto& r : bus.domains[domain_].readers) {
      if (r.spec.topic == spec_.topic && *incompatible_policy(spec_.qos, r.spec.qos) == '\0')
        r.sink->deliver(msg, SampleInfo{id_ + 1, 0});  // writer ids from 1
    }
    return WriteStatus::kOk;
  }
  WriteStatus assert_liveliness() noexcept override { return WriteStatus::kOk; }

 private:
  int domain_;
  std::size_t id_;
  EndpointSpec spec_;
};

class FakeReader final : public ReaderBackend {
 public:
  FakeReader(int domain, std::size_t id) : domain_(domain), id_(id) {}
  ~FakeReader() override {
    auto& bus = FakeBus::instance();
    std::lock_guard<std::recursive_mutex> lock(bus.mutex);
    auto& rs = bus.domains[domain_].readers;
    rs.erase(std::remove_if(rs.begin(), rs.end(), [&](auto& e) { return e.id == id_; }), rs.end());
  }

 private:
  int domain_;
  std::size_t id_;
};

class FakeParticipant final : public ParticipantBackend {
 public:
  explicit FakeParticipant(int domain) : domain_(domain) {}
  std::unique_ptr<WriterBackend> create_writer(const EndpointSpec& spec) override {
    auto& bus = FakeBus::instance();
    std::lock_guard<std::recursive_mutex> lock(bus.mutex);
    FakeDomain& d = bus.domains[domain_];
    check_type(d, spec);
    FakeEndpoint e{spec, nullptr, bus.next_id++};
    d.writers.push_back(e);
    pair(d, e, true);
    return std::make_unique<FakeWriter>(domain_, e.id, spec);
  }
  std::unique_ptr<ReaderBackend> create_reader(const EndpointSpec& spec,
                                               SampleSink* sink) override {
    auto& bus = FakeBus::instance();
    std::lock_guard<std::recursive_mutex> lock(bus.mutex);
    FakeDomain& d = bus.domains[domain_];
    check_type(d, spec);
    FakeEndpoint e{spec, sink, bus.next_id++};
    d.readers.push_back(e);
    pair(d, e, false);
    return std::make_unique<FakeReader>(domain_, e.id);
  }

 private:
  int domain_;
};

}  // namespace

std::unique_ptr<ParticipantBackend> make_fake_backend(const ParticipantConfig& config) {
  return std::make_unique<FakeParticipant>(config.domain_id);
}

}  // namespace digitus::bus::detail
