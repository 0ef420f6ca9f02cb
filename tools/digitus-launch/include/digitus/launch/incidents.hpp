#pragma once
// The launcher's side of the latency flight recorder (node::FlightRecorder, docs/launch.md
// "Incidents (flight recorder)"): every child line passes through IncidentLog::add; the
// "flight: {json}" dumps are parsed and kept, and incidents_report() joins the dumps of all
// processes into one timeline per incident: every hop of every process around the incident
// tick, sorted by time, the largest gap (which process and which hop took the time) and
// whether that process was off the CPU then.
//
// Not thread-safe: the supervisor feeds it from its run loop, the report is taken after run().
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "digitus/launch/stall_watch.hpp"

namespace digitus::launch {

/// Every flight recorder line starts with this.
inline constexpr const char* kFlightPrefix = "flight: ";

struct IncidentOptions {
  /// Dumps whose incident ticks lie within this many ticks of each other are one incident (the
  /// gateway notices a missing command a tick or two after the controller noticed it was late).
  std::uint64_t join_ticks = 5;
  /// The timeline covers the incident ticks -context .. +context.
  std::uint64_t context_ticks = 2;
  /// Sample time, for the incident's time in the summary when run_start_ns is not known.
  double ts = 0.01;
  /// CLOCK_MONOTONIC ns at the start of the run (node::now_ns()); 0 = unknown.
  std::uint64_t run_start_ns = 0;
  /// ... and at the stop request: later incidents are the shutdown, counted in
  /// flight.after_stop only (0 = none).
  std::uint64_t run_end_ns = 0;
  /// A step is off the CPU when its wall time > ratio * the CPU time of the process over it +
  /// slack (the rusage windows around it); nivcsw > 0 says so too.
  double off_cpu_ratio = 2.0;
  double off_cpu_slack_us = 200.0;
  /// Malformed lines quoted in the report (the rest only counted).
  std::size_t malformed_examples = 3;
};

class IncidentLog {
 public:
  explicit IncidentLog(IncidentOptions options = {});
  ~IncidentLog();
  IncidentLog(IncidentLog&&) noexcept;
  IncidentLog& operator=(IncidentLog&&) noexcept;

  /// One output line of process `process` (the manifest's node name). Returns true when it is a
  /// flight recorder line (parsed, or counted as malformed): the caller keeps it in the node's
  /// log but does not echo it to the terminal. Never throws on bad input.
  bool add(const std::string& process, const std::string& line);

  /// CLOCK_MONOTONIC ns at which the run started (for each incident's t_s).
  void set_run_start_ns(std::uint64_t ns) { options_.run_start_ns = ns; }
  /// The machine's stalls (StallWatch): an incident that overlaps one says so.
  void set_stalls(std::vector<Stall> stalls) { stalls_ = std::move(stalls); }
  /// CLOCK_MONOTONIC ns of the stop request (see IncidentOptions::run_end_ns).
  void set_run_end_ns(std::uint64_t ns) { options_.run_end_ns = ns; }

  /// Dumps parsed so far (suppressed-count lines not included).
  std::size_t dumps() const;
  /// Lines that looked like flight lines but did not parse as a dump.
  std::size_t malformed() const { return malformed_; }

  /// {"incidents": [...], "incident_count": n, "flight": {"dumps", "malformed",
  /// "malformed_examples", "suppressed"}} (fields in docs/launch.md).
  nlohmann::json incidents_report() const;

  struct Dump;  // one parsed flight line (public for the implementation's helpers)

 private:
  IncidentOptions options_;
  std::vector<Stall> stalls_;
  std::vector<Dump> dumps_;
  std::size_t malformed_ = 0;
  std::vector<std::string> malformed_examples_;
  std::map<std::string, std::uint64_t> suppressed_;  // process -> incidents not dumped
};

/// One line per incident of a report (the "incidents" of incidents_report()), e.g.
/// "incident at tick 827 (8.27 s): gateway deadline index x6; largest gap state_written ->
/// command_received 23.4 ms in controllers, off CPU (nivcsw 3)". Empty without incidents.
std::string format_incidents(const nlohmann::json& report);

}  // namespace digitus::launch
