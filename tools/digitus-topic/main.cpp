// digitus-topic: list, echo, hz and pub for the Digitus topics, on either vendor — what
// `ros2 topic` gives its users. JSON <-> struct goes through the bus's type registry.
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <mutex>
#include <thread>

#include <CLI/CLI.hpp>

#include "digitus/bus/cli.hpp"
#include "digitus/bus/json.hpp"
#include "digitus/bus/participant.hpp"
#include "digitus/common/error.hpp"
#include "digitus/common/exit_code.hpp"

namespace bus = digitus::bus;
using Clock = std::chrono::steady_clock;

namespace {
std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

bus::TypeId topic_or_throw(const std::string& name) {
  auto t = bus::find_topic(name);
  if (!t) {
    std::string names;
    for (const auto& row : bus::topic_table()) names += " " + std::string(row.name);
    throw digitus::ConfigError("unknown topic '" + name + "'; topics:" + names);
  }
  return *t;
}

// A listening tool must not impose a deadline or lease on the writers it inspects.
using bus::listen_qos;

Clock::duration seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

void cmd_list() {
  std::printf("%-18s %-32s %-6s %s\n", "topic", "type", "key", "default QoS");
  for (const auto& row : bus::topic_table()) {
    const char* key = !row.keyed ? "-" : (row.type == bus::TypeId::kNodeStatus ? "node" : "finger");
    std::printf("%-18s %-32s %-6s %s\n", std::string(row.name).c_str(),
                std::string(row.type_name).c_str(), key, bus::to_string(row.qos).c_str());
  }
}

int cmd_echo(bus::Participant& p, bus::TypeId t, int count, double timeout_s) {
  return bus::visit_type(t, [&](auto tag) {
    using T = decltype(tag);
    bus::Trigger trigger;
    bus::ReaderOptions<T> o;
    o.qos = listen_qos(t);
    o.queue_depth = 256;
    o.trigger = &trigger;
    bus::Reader<T> reader(p, o);
    int printed = 0;
    const auto end = timeout_s > 0 ? Clock::now() + seconds(timeout_s) : Clock::time_point::max();
    T m;
    while (!g_stop && (count <= 0 || printed < count)) {
      const bool any =
          trigger.wait_until(std::min(end, Clock::now() + std::chrono::milliseconds(200)),
                             [&] { return g_stop.load() || reader.take(m); });
      if (any && !g_stop) {
        std::cout << bus::to_json(m).dump() << std::endl;
        ++printed;
      }
      if (Clock::now() >= end) break;
    }
    if (count > 0 && printed < count) {
      std::fprintf(stderr, "digitus-topic: %d of %d samples before the timeout\n", printed, count);
      return 1;
    }
    return 0;
  });
}

int cmd_hz(bus::Participant& p, bus::TypeId t, double window_s, int windows, double timeout_s) {
  return bus::visit_type(t, [&](auto tag) {
    using T = decltype(tag);
    std::mutex mutex;
    std::uint64_t n = 0;
    double min_gap = 1e300, max_gap = 0, last = -1;
    bus::ReaderOptions<T> o;
    o.qos = listen_qos(t);
    o.on_sample = [&](const T&) {
      const double now = std::chrono::duration<double>(Clock::now().time_since_epoch()).count();
      std::lock_guard<std::mutex> lock(mutex);
      if (last >= 0) {
        min_gap = std::min(min_gap, now - last);
        max_gap = std::max(max_gap, now - last);
      }
      last = now;
      ++n;
    };
    bus::Reader<T> reader(p, o);
    int printed = 0;
    const auto end = timeout_s > 0 ? Clock::now() + seconds(timeout_s) : Clock::time_point::max();
    while (!g_stop && (windows <= 0 || printed < windows) && Clock::now() < end) {
      std::this_thread::sleep_for(seconds(window_s));
      std::lock_guard<std::mutex> lock(mutex);
      if (n < 2) {  // rate undefined: say so, every window
        std::printf("%s: %llu samples in %.1f s (no rate)\n",
                    std::string(bus::topic_info(t).name).c_str(),
                    static_cast<unsigned long long>(n), window_s);
        std::fflush(stdout);
        n = 0;
        continue;
      }
      std::printf("%s: %.1f Hz  (%llu samples in %.1f s, gap min %.2f ms max %.2f ms)\n",
                  std::string(bus::topic_info(t).name).c_str(), static_cast<double>(n) / window_s,
                  static_cast<unsigned long long>(n), window_s, min_gap * 1e3, max_gap * 1e3);
      std::fflush(stdout);
      n = 0;
      min_gap = 1e300;
      max_gap = 0;
      ++printed;
    }
    if (printed == 0 && !g_stop) {
      std::fprintf(stderr, "digitus-topic: no rate measured on %s before the timeout\n",
                   std::string(bus::topic_info(t).name).c_str());
      return 1;
    }
    return windows > 0 && printed < windows ? 1 : 0;
  });
}

int cmd_pub(bus::Participant& p, bus::TypeId t, const std::string& text, double rate, int count) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {  // syntax, and numbers like 1e999
    throw digitus::DataError(std::string("pub: the message is not valid JSON: ") + e.what());
  }
  return bus::visit_type(t, [&](auto tag) {
    using T = decltype(tag);
    T m = bus::from_json<T>(j);  // throws DataError naming the field
    bus::Writer<T> w(p);
    // Give discovery a moment so that a single sample is not sent into the void.
    const auto wait_end = Clock::now() + std::chrono::seconds(3);
    while (w.status().matched() == 0 && Clock::now() < wait_end && !g_stop)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    const bool stamp = !j.contains("stamp_ns"), seq = !j.contains("seq");
    const auto period = seconds(rate > 0 ? 1.0 / rate : 0.1);
    auto next = Clock::now();
    for (int i = 0; !g_stop && (count <= 0 || i < count); ++i) {
      if (seq) m.seq = static_cast<std::uint64_t>(i + 1);
      if (stamp)
        m.stamp_ns =
            static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                           std::chrono::system_clock::now().time_since_epoch())
                                           .count());
      const bus::WriteStatus s = w.write(m);
      if (s != bus::WriteStatus::kOk) {
        std::fprintf(stderr, "digitus-topic: write failed: %s\n", bus::to_string(s));
        return 1;
      }
      next += period;
      std::this_thread::sleep_until(next);
    }
    return 0;
  });
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"digitus-topic: inspect and publish Digitus topics (Fast DDS or Cyclone DDS)"};
  bus::BusCli bus_cli;
  bus::add_bus_options(app, bus_cli);
  app.require_subcommand(1);
  app.fallthrough();  // the bus flags work before or after the subcommand
  auto* list = app.add_subcommand("list", "the topic table: names, types, keys, default QoS");
  std::string topic, message;
  int count = 0, windows = 0;
  double timeout_s = 0, window_s = 1.0, rate = 10.0;
  auto* echo = app.add_subcommand("echo", "print every sample of TOPIC as JSON, one per line");
  echo->add_option("topic", topic, "topic name (see list)")->required();
  echo->add_option("--count", count, "exit after N samples (0: run until Ctrl-C)");
  echo->add_option("--timeout,--timeout-s", timeout_s, "give up after S seconds (0: never)")
      ->check(CLI::NonNegativeNumber);
  auto* hz = app.add_subcommand("hz", "print the receive rate of TOPIC");
  hz->add_option("topic", topic)->required();
  hz->add_option("--window-s", window_s, "averaging window")->check(CLI::PositiveNumber);
  hz->add_option("--count", windows, "exit after N windows (0: run until Ctrl-C)");
  hz->add_option("--timeout,--timeout-s", timeout_s, "give up after S seconds (0: never)")
      ->check(CLI::NonNegativeNumber);
  auto* pub = app.add_subcommand("pub", "publish a JSON message on TOPIC");
  pub->add_option("topic", topic)->required();
  pub->add_option("json", message,
                  "the message, e.g. '{\"finger\": 1, \"duty_pct\": 5}'; "
                  "missing fields are 0, seq and stamp_ns are filled in")
      ->required();
  pub->add_option("--rate", rate, "messages per second")->check(CLI::PositiveNumber);
  pub->add_option("--count", count, "number of messages (0: until Ctrl-C)");
  count = 1;
  if (const int rc = digitus::parse_command_line(app, argc, argv, "digitus-topic"); rc >= 0) return rc;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    if (list->parsed()) {
      cmd_list();
      return 0;
    }
    const bus::TypeId t = topic_or_throw(topic);
    bus::Participant p(bus_cli.finish("digitus-topic"));
    if (echo->parsed()) return cmd_echo(p, t, echo->count("--count") ? count : 0, timeout_s);
    if (hz->parsed()) return cmd_hz(p, t, window_s, windows, timeout_s);
    return cmd_pub(p, t, message, rate, count);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "digitus-topic: error: %s\n", e.what());
    return digitus::exit_code_of(e);
  }
}
