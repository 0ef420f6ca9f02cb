#include "digitus/launch/incidents.hpp"

#include <algorithm>
#include <cstdio>
#include <limits>
#include <set>
#include <sstream>
#include <tuple>
#include <utility>

#include "digitus/common/error.hpp"
#include "digitus/node/flight_recorder.hpp"

namespace digitus::launch {

using nlohmann::json;

namespace {

struct HopTime {
  std::uint64_t t_ns = 0;
  std::uint32_t n = 0;
};

// One tick of one dump: what a process saw of that tick.
struct TickRecord {
  std::uint64_t tick = 0;
  std::map<std::string, HopTime> hops;  // by hop name (node::to_string)
  bool has_rusage = false;
  std::uint64_t nivcsw = 0, nvcsw = 0, minflt = 0, majflt = 0;
  double cpu_us = 0;
  std::uint64_t ru_ns = 0;  // when the rusage sample was taken: its window ends here
  bool has_late = false;
  std::int64_t late_ns = 0;
};

std::string cut(const std::string& s, std::size_t n) {
  return s.size() <= n ? s : s.substr(0, n) + "...";
}

}  // namespace

struct IncidentLog::Dump {
  std::string process, node;
  long pid = 0;
  std::uint64_t tick = 0, last_tick = 0, t_ns = 0, count = 0;
  std::vector<std::pair<std::string, std::uint64_t>> causes;
  std::vector<TickRecord> ticks;  // ascending tick
  bool truncated = false;
};

namespace {

// The dump object of a flight line (see node::FlightRecorder). Throws (json or DataError) on
// a missing or mistyped field; unknown fields are ignored, for newer recorders.
IncidentLog::Dump parse_dump(const json& j) {
  IncidentLog::Dump d;
  d.node = j.at("node").get<std::string>();
  d.pid = j.value("pid", 0L);
  const json& inc = j.at("incident");
  d.tick = inc.at("tick").get<std::uint64_t>();
  d.last_tick = inc.value("last_tick", d.tick);
  d.t_ns = inc.value("t_ns", std::uint64_t{0});
  d.count = inc.value("count", std::uint64_t{1});
  if (inc.contains("causes")) {
    for (const auto& c : inc.at("causes")) {
      d.causes.emplace_back(c.at("cause").get<std::string>(), c.at("count").get<std::uint64_t>());
    }
  }
  if (d.causes.empty()) d.causes.emplace_back(inc.value("cause", std::string("?")), d.count);
  d.truncated = j.value("truncated", false);
  const json& ticks = j.at("ticks");
  if (!ticks.is_array()) throw DataError("'ticks' is not an array");
  for (const auto& t : ticks) {
    TickRecord r;
    r.tick = t.at("tick").get<std::uint64_t>();
    for (const auto& [key, v] : t.items()) {
      node::Hop h;
      if (node::hop_from_string(key, h)) {
        auto& ht = r.hops[key];
        ht.t_ns = v.get<std::uint64_t>();
        if (ht.n == 0) ht.n = 1;
      } else if (key.size() > 2 && key.compare(key.size() - 2, 2, "_n") == 0 &&
                 node::hop_from_string(key.substr(0, key.size() - 2), h)) {
        r.hops[key.substr(0, key.size() - 2)].n = v.get<std::uint32_t>();
      }
    }
    if (t.contains("ru_ns")) {
      r.has_rusage = true;
      r.nivcsw = t.value("nivcsw", std::uint64_t{0});
      r.nvcsw = t.value("nvcsw", std::uint64_t{0});
      r.minflt = t.value("minflt", std::uint64_t{0});
      r.majflt = t.value("majflt", std::uint64_t{0});
      r.cpu_us = t.value("cpu_us", 0.0);
      r.ru_ns = t.at("ru_ns").get<std::uint64_t>();
    }
    if (t.contains("late_ns")) {
      r.has_late = true;
      r.late_ns = t.at("late_ns").get<std::int64_t>();
    }
    // A hop's count without its time (a "_n" key alone) is not a hop.
    for (auto it = r.hops.begin(); it != r.hops.end();) {
      it = it->second.t_ns == 0 && !t.contains(it->first) ? r.hops.erase(it) : std::next(it);
    }
    d.ticks.push_back(std::move(r));
  }
  std::sort(d.ticks.begin(), d.ticks.end(),
            [](const TickRecord& a, const TickRecord& b) { return a.tick < b.tick; });
  return d;
}

// One process (and recorder) within an incident: its ticks from all its dumps there.
struct Source {
  std::string label;
  std::map<std::uint64_t, const TickRecord*> ticks;  // a later dump's record wins
  std::set<std::string> hops;                        // every hop it marked in these dumps
  std::uint64_t lo = std::numeric_limits<std::uint64_t>::max(), hi = 0;  // ticks covered
};

struct Event {
  const Source* src;
  std::string hop;
  std::uint64_t tick, t_ns;
  std::uint32_t n;
};

// Position in the chain: the plant's timer wake starts a tick; unknown names come last.
int chain_pos(const std::string& hop) {
  node::Hop h;
  if (!node::hop_from_string(hop, h)) return 1000;
  return h == node::Hop::kTimerWake ? -1 : static_cast<int>(h);
}

// The hop a received hop waits for (nullptr for the others).
const char* writer_of(const std::string& hop) {
  using node::Hop;
  static const std::pair<Hop, Hop> kPairs[] = {{Hop::kEncoderReceived, Hop::kEncoderWritten},
                                               {Hop::kStateReceived, Hop::kStateWritten},
                                               {Hop::kWindowReceived, Hop::kWindowWritten},
                                               {Hop::kCommandReceived, Hop::kCommandWritten},
                                               {Hop::kActuationReceived, Hop::kActuationWritten}};
  for (const auto& [r, w] : kPairs) {
    if (hop == node::to_string(r)) return node::to_string(w);
  }
  return nullptr;
}

// The event the chain says ev[i] waited for, in a tick's time-sorted events: a received hop
// waits for its written hop (any process); any other hop for the previous hop of its own
// process. Without either (that hop was not recorded), the latest earlier event of an earlier
// chain position, whichever process. nullptr at the start of the chain.
const Event* chain_predecessor(const std::vector<Event>& ev, std::size_t i) {
  const Event& e = ev[i];
  const Event* best = nullptr;
  if (const char* w = writer_of(e.hop)) {
    for (std::size_t j = 0; j < ev.size(); ++j) {
      if (j != i && ev[j].hop == w && ev[j].t_ns <= e.t_ns) best = &ev[j];
    }
  } else {
    for (std::size_t j = 0; j < i; ++j) {
      if (ev[j].src == e.src) best = &ev[j];
    }
  }
  if (best) return best;
  for (std::size_t j = 0; j < i; ++j) {
    if (chain_pos(ev[j].hop) < chain_pos(e.hop)) best = &ev[j];
  }
  return best;
}

// The rusage of `s` over [a, b] ns: the sum of its samples whose windows (previous sample,
// this sample] overlap the interval; samples == 0 when no sample covers it.
struct Usage {
  int samples = 0;
  std::uint64_t nivcsw = 0, nvcsw = 0, minflt = 0, majflt = 0;
  double cpu_us = 0, window_us = 0;
};

Usage usage_over(const Source& s, std::uint64_t a, std::uint64_t b) {
  std::vector<const TickRecord*> ru;
  for (const auto& [k, r] : s.ticks) {
    if (r->has_rusage) ru.push_back(r);
  }
  std::sort(ru.begin(), ru.end(),
            [](const TickRecord* x, const TickRecord* y) { return x->ru_ns < y->ru_ns; });
  Usage u;
  std::uint64_t start = 0, end = 0;
  for (std::size_t i = 0; i < ru.size(); ++i) {
    const std::uint64_t cur = ru[i]->ru_ns;
    // The first sample's window starts before the dump: it covers anything before it.
    const std::uint64_t prev = i > 0 ? ru[i - 1]->ru_ns : 0;
    if (cur < a || prev >= b) continue;
    if (u.samples == 0) start = i > 0 ? prev : std::min(a, cur);
    end = cur;
    ++u.samples;
    u.nivcsw += ru[i]->nivcsw;
    u.nvcsw += ru[i]->nvcsw;
    u.minflt += ru[i]->minflt;
    u.majflt += ru[i]->majflt;
    u.cpu_us += ru[i]->cpu_us;
  }
  if (u.samples > 0) u.window_us = static_cast<double>(end - start) / 1000.0;
  return u;
}

std::string fmt_us(double us) {
  char b[64];
  if (us >= 1000.0)
    std::snprintf(b, sizeof b, "%.1f ms", us / 1000.0);
  else
    std::snprintf(b, sizeof b, "%.0f us", us);
  return b;
}

}  // namespace

IncidentLog::IncidentLog(IncidentOptions options) : options_(std::move(options)) {}
IncidentLog::~IncidentLog() = default;
IncidentLog::IncidentLog(IncidentLog&&) noexcept = default;
IncidentLog& IncidentLog::operator=(IncidentLog&&) noexcept = default;
std::size_t IncidentLog::dumps() const { return dumps_.size(); }

bool IncidentLog::add(const std::string& process, const std::string& line) {
  const std::string prefix = kFlightPrefix;
  auto bad = [&](const std::string& why) {
    ++malformed_;
    if (malformed_examples_.size() < options_.malformed_examples) {
      malformed_examples_.push_back(process + ": " + why + ": " + cut(line, 160));
    }
    return true;
  };
  if (line.rfind(prefix, 0) != 0) {
    // Another thread's output landed before the dump on the same line: it is ours, but broken.
    if (line.find(prefix + "{\"node\"") != std::string::npos) return bad("not at line start");
    return false;
  }
  const json j = json::parse(line.begin() + static_cast<std::ptrdiff_t>(prefix.size()), line.end(),
                             nullptr, false);
  if (j.is_discarded()) return bad("not JSON");
  if (!j.is_object()) return bad("not a JSON object");
  try {
    if (j.contains("suppressed") && !j.contains("incident")) {
      suppressed_[process] += j.at("suppressed").get<std::uint64_t>();
      return true;
    }
    Dump d = parse_dump(j);
    d.process = process;
    dumps_.push_back(std::move(d));
  } catch (const std::exception& e) {
    return bad(e.what());
  }
  return true;
}

json IncidentLog::incidents_report() const {
  // Labels: the process name, or process/node when one process dumped for several recorders.
  std::map<std::string, std::set<std::string>> names;
  for (const auto& d : dumps_) names[d.process].insert(d.node);
  auto label_of = [&](const Dump& d) {
    return names[d.process].size() > 1 ? d.process + "/" + d.node : d.process;
  };

  // Dumps in incident-tick order (arrival order on ties); a dump within join_ticks of the
  // cluster's latest incident tick joins it.
  // An incident after the stop request is the nodes' shutdown (a controller left without
  // states when the plant stopped first): counted apart, not reported as an incident.
  std::vector<std::size_t> order;
  std::size_t after_stop = 0;
  for (std::size_t i = 0; i < dumps_.size(); ++i) {
    if (options_.run_end_ns != 0 && dumps_[i].t_ns > options_.run_end_ns)
      ++after_stop;
    else
      order.push_back(i);
  }
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return dumps_[a].tick < dumps_[b].tick; });
  std::vector<std::vector<std::size_t>> clusters;
  for (std::size_t i : order) {
    if (!clusters.empty() &&
        dumps_[i].tick <= dumps_[clusters.back().back()].tick + options_.join_ticks) {
      clusters.back().push_back(i);
    } else {
      clusters.push_back({i});
    }
  }

  json incidents = json::array();
  for (const auto& cl : clusters) {
    const std::uint64_t first = dumps_[cl.front()].tick, last = dumps_[cl.back()].tick;
    // Sources: one per label, their ticks from every dump of the incident (arrival order, so
    // a later dump of the same recorder, which saw more of the tick, wins).
    std::map<std::string, Source> sources;
    std::vector<std::size_t> by_arrival = cl;
    std::sort(by_arrival.begin(), by_arrival.end());
    json jdumps = json::array(), causes = json::array();
    std::uint64_t t_ns = 0;
    for (std::size_t i : by_arrival) {
      const Dump& d = dumps_[i];
      Source& s = sources[label_of(d)];
      s.label = label_of(d);
      for (const auto& r : d.ticks) {
        s.ticks[r.tick] = &r;
        for (const auto& [h, ht] : r.hops) s.hops.insert(h);
        s.lo = std::min(s.lo, r.tick);
        s.hi = std::max(s.hi, r.tick);
      }
      json jc = json::array();
      for (const auto& [c, n] : d.causes) {
        jc.push_back({{"cause", c}, {"count", n}});
        causes.push_back({{"node", s.label}, {"cause", c}, {"count", n}});
      }
      jdumps.push_back({{"node", s.label},
                        {"recorder", d.node},
                        {"pid", d.pid},
                        {"tick", d.tick},
                        {"last_tick", d.last_tick},
                        {"count", d.count},
                        {"causes", jc},
                        {"ticks", d.ticks.size()},
                        {"truncated", d.truncated}});
      if (d.t_ns > 0 && (t_ns == 0 || d.t_ns < t_ns)) t_ns = d.t_ns;
    }

    // The timeline: every hop of every process in the ticks around the incident.
    const std::uint64_t lo = first > options_.context_ticks ? first - options_.context_ticks : 0;
    const std::uint64_t hi = std::min(last + options_.context_ticks, lo + 20);
    json timeline = json::array(), ticks = json::array(), missing_all = json::array();
    struct Gap {
      bool found = false;
      std::uint64_t tick = 0;
      double us = -1;
      Event from, to;
    } worst;
    for (std::uint64_t k = lo; k <= hi; ++k) {
      std::vector<Event> ev;
      json missing = json::array();
      bool covered = false;
      for (const auto& [label, s] : sources) {
        const auto it = s.ticks.find(k);
        if (k >= s.lo && k <= s.hi) covered = true;
        for (const auto& h : s.hops) {  // a hop it marked on other ticks, not on this one
          const bool has = it != s.ticks.end() && it->second->hops.count(h);
          if (!has && k >= s.lo && k <= s.hi) {
            missing.push_back({{"node", label}, {"hop", h}});
            missing_all.push_back({{"tick", k}, {"node", label}, {"hop", h}});
          }
        }
        if (it == s.ticks.end()) continue;
        for (const auto& [h, ht] : it->second->hops) ev.push_back({&s, h, k, ht.t_ns, ht.n});
      }
      if (ev.empty() && !covered) continue;
      std::sort(ev.begin(), ev.end(), [](const Event& a, const Event& b) {
        return std::make_tuple(a.t_ns, chain_pos(a.hop), a.src->label) <
               std::make_tuple(b.t_ns, chain_pos(b.hop), b.src->label);
      });
      json jt = {{"tick", k}, {"missing", missing}};
      if (!ev.empty()) {
        const std::uint64_t t0 = ev.front().t_ns;
        jt["t0_ns"] = t0;
        jt["span_us"] = static_cast<double>(ev.back().t_ns - t0) / 1000.0;
        Gap g;
        for (std::size_t i = 0; i < ev.size(); ++i) {
          json e = {{"node", ev[i].src->label},
                    {"hop", ev[i].hop},
                    {"tick", k},
                    {"t_us", static_cast<double>(ev[i].t_ns - t0) / 1000.0}};
          if (ev[i].n > 1) e["count"] = ev[i].n;
          timeline.push_back(e);
          if (const Event* p = chain_predecessor(ev, i)) {
            const double us = static_cast<double>(ev[i].t_ns - p->t_ns) / 1000.0;
            if (us > g.us) g = {true, k, us, *p, ev[i]};
          }
        }
        if (g.found) {
          jt["largest_gap"] = {{"from", {{"node", g.from.src->label}, {"hop", g.from.hop}}},
                               {"to", {{"node", g.to.src->label}, {"hop", g.to.hop}}},
                               {"us", g.us},
                               {"node", g.to.src->label}};
          if (g.us > worst.us) worst = g;
        } else {
          jt["largest_gap"] = nullptr;
        }
      } else {
        jt["largest_gap"] = nullptr;
      }
      ticks.push_back(jt);
    }

    // The verdict: the largest gap between a hop and its chain predecessor (chain_predecessor)
    // over the ticks shown, the process of the later hop (the one that took the interval: it
    // received late, or stepped, or wrote late), and whether it was off the CPU then.
    json verdict = nullptr;
    if (worst.found) {
      const Source& s = *worst.to.src;
      verdict = {{"tick", worst.tick},
                 {"from", {{"node", worst.from.src->label}, {"hop", worst.from.hop}}},
                 {"to", {{"node", s.label}, {"hop", worst.to.hop}}},
                 {"gap_us", worst.us},
                 {"node", s.label}};
      const Usage u = usage_over(s, worst.from.t_ns, worst.to.t_ns);
      bool off = false;
      std::string why;
      if (u.samples > 0) {
        verdict["rusage"] = {{"nivcsw", u.nivcsw},  {"nvcsw", u.nvcsw},
                             {"minflt", u.minflt},  {"majflt", u.majflt},
                             {"cpu_us", u.cpu_us},  {"window_us", u.window_us},
                             {"samples", u.samples}};
        if (u.nivcsw > 0) {
          off = true;
          why = "nivcsw " + std::to_string(u.nivcsw);
        }
      } else {
        verdict["rusage"] = nullptr;
      }
      // Its step in that tick: wall time far above the CPU the process had over it means it
      // was not running (preempted, or waiting on something) for most of the step.
      const auto it = s.ticks.find(worst.tick);
      verdict["step_wall_us"] = nullptr;
      if (it != s.ticks.end()) {
        const auto& hops = it->second->hops;
        const auto a = hops.find(node::to_string(node::Hop::kStepStart));
        const auto b = hops.find(node::to_string(node::Hop::kStepEnd));
        if (a != hops.end() && b != hops.end() && b->second.t_ns >= a->second.t_ns) {
          const double wall = static_cast<double>(b->second.t_ns - a->second.t_ns) / 1000.0;
          verdict["step_wall_us"] = wall;
          const Usage su = usage_over(s, a->second.t_ns, b->second.t_ns);
          if (su.samples > 0) {
            verdict["step_cpu_us"] = su.cpu_us;
            if (wall > options_.off_cpu_ratio * su.cpu_us + options_.off_cpu_slack_us) {
              off = true;
              char b2[96];
              std::snprintf(b2, sizeof b2, "step %.0f us wall, %.0f us CPU", wall, su.cpu_us);
              why += (why.empty() ? "" : ", ") + std::string(b2);
            }
          }
        }
        if (it->second->has_late) verdict["late_ns"] = it->second->late_ns;
      }
      if (u.samples > 0 && u.majflt > 0) {
        why += (why.empty() ? "" : ", ") + std::string("majflt ") + std::to_string(u.majflt);
      }
      verdict["off_cpu"] = u.samples > 0 || !verdict["step_wall_us"].is_null() ? json(off) : json();
      verdict["why"] = why;
    }

    json inc;
    inc["tick"] = first;
    inc["last_tick"] = last;
    inc["t_ns"] = t_ns;
    inc["t_s"] = options_.run_start_ns > 0 && t_ns > options_.run_start_ns
                     ? static_cast<double>(t_ns - options_.run_start_ns) / 1e9
                     : static_cast<double>(first) * options_.ts;
    inc["causes"] = causes;
    inc["dumps"] = jdumps;
    inc["timeline"] = timeline;
    inc["ticks"] = ticks;
    inc["missing"] = missing_all;
    inc["verdict"] = verdict;
    // The machine's stalls in the 100 ms before the incident was noticed: what no node could
    // have prevented (docs/realtime.md "Machine stalls").
    json ms = json::array();
    for (const auto& st : stalls_)
      if (st.woke_ns + 5'000'000ULL >= t_ns - std::min<std::uint64_t>(t_ns, 100'000'000ULL) &&
          st.due_ns <= t_ns + 5'000'000ULL)
        ms.push_back({{"cpu", st.cpu}, {"ms", st.ms()}, {"due_ns", st.due_ns}});
    inc["machine_stalls"] = ms;
    incidents.push_back(inc);
  }

  json suppressed = json::object();
  for (const auto& [p, n] : suppressed_) suppressed[p] = n;
  return {{"incidents", incidents},
          {"incident_count", incidents.size()},
          {"flight",
           {{"dumps", dumps_.size()},
            {"after_stop", after_stop},
            {"malformed", malformed_},
            {"malformed_examples", malformed_examples_},
            {"suppressed", suppressed}}}};
}

std::string format_incidents(const json& report) {
  if (!report.contains("incidents") || report["incidents"].empty()) return "";
  std::ostringstream out;
  out << "incidents (" << report["incidents"].size() << ")\n";
  for (const auto& inc : report["incidents"]) {
    char head[96];
    std::snprintf(head, sizeof head, "  incident at tick %llu (%.2f s): ",
                  static_cast<unsigned long long>(inc.value("tick", std::uint64_t{0})),
                  inc.value("t_s", 0.0));
    out << head;
    bool firstc = true;
    for (const auto& c : inc.value("causes", json::array())) {
      out << (firstc ? "" : ", ") << c.value("node", "?") << ' ' << c.value("cause", "?") << " x"
          << c.value("count", 0);
      firstc = false;
    }
    const json& v = inc.contains("verdict") ? inc["verdict"] : json();
    if (v.is_object()) {
      out << "; largest gap " << v["from"].value("hop", "?") << " -> " << v["to"].value("hop", "?")
          << ' ' << fmt_us(v.value("gap_us", 0.0)) << " in " << v.value("node", "?") << " (tick "
          << v.value("tick", std::uint64_t{0}) << ")";
      if (v["off_cpu"].is_boolean()) {
        out << (v["off_cpu"].get<bool>() ? ", off CPU" : ", on CPU");
      }
      const std::string why = v.value("why", "");
      if (!why.empty()) out << " (" << why << ")";
    }
    const json& stalls = inc.contains("machine_stalls") ? inc["machine_stalls"] : json::array();
    if (!stalls.empty()) {
      double worst = 0;
      std::string cpus;
      for (const auto& st : stalls) {
        worst = std::max(worst, st.value("ms", 0.0));
        const std::string c = std::to_string(st.value("cpu", 0));
        if (cpus.find(c) == std::string::npos) cpus += (cpus.empty() ? "" : ",") + c;
      }
      char b[96];
      std::snprintf(b, sizeof b, "; MACHINE STALL %.1f ms (cpu %s)", worst, cpus.c_str());
      out << b;
    }
    const json& miss = inc.contains("missing") ? inc["missing"] : json::array();
    if (!miss.empty()) {
      out << "; missing:";
      std::size_t shown = 0;
      for (const auto& m : miss) {
        if (shown++ == 4) {
          out << " ... (" << miss.size() << ")";
          break;
        }
        out << ' ' << m.value("node", "?") << ' ' << m.value("hop", "?") << '@'
            << m.value("tick", std::uint64_t{0});
      }
    }
    out << '\n';
  }
  const json& f = report.contains("flight") ? report["flight"] : json::object();
  if (f.value("malformed", 0) > 0) {
    out << "  (" << f["malformed"].get<std::size_t>()
        << " malformed flight lines: see the report's flight.malformed_examples)\n";
  }
  const json suppressed = f.value("suppressed", json::object());
  for (const auto& [p, n] : suppressed.items()) {
    out << "  (" << p << ": " << n.get<std::uint64_t>() << " incidents not dumped: dump cap)\n";
  }
  return out.str();
}

}  // namespace digitus::launch
