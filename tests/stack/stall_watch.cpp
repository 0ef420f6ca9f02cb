// digitus-stack-stall-watch: the launcher's machine-stall watch (digitus/launch/stall_watch.hpp)
// for the stack tests of run_stack.sh, which start their processes without the launcher.
//
//   watch --ts S --out FILE   watch until SIGTERM/SIGINT, then write FILE: the line
//                             "conclusive 0|1", then one line "cpu due_ns woke_ns" per stall
//   explain --stalls FILE --t0-ns N --ts S
//                             read "gap K" and "safe K" lines (plant ticks on the grid
//                             N + K Ts, CLOCK_MONOTONIC) from stdin and print, for each, whether
//                             a stall explains it (launch::miss_in_stall, launch::safe_in_stall:
//                             the launcher's own rules), then "unexplained U of T"
//
// A gap is a plant tick applied at zero duty because no fresh command came (the plant accepts
// the command of its tick or of the one before): the command of the state of tick K-1 or K was
// late, so either explains it. A SAFE the gateway logs at its tick K was decided before the
// state of K+1 was written. Stalls of a watch that was not SCHED_FIFO 99 explain nothing.
#include <csignal>
#include <cstdint>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "digitus/common/error.hpp"
#include "digitus/common/exit_code.hpp"
#include "digitus/launch/stall_watch.hpp"

namespace {

using digitus::ConfigError;
using digitus::launch::Stall;

int watch(double ts, const std::string& out) {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGINT);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);  // before the watch threads exist: they inherit it
  std::ofstream file(out);
  if (!file) throw digitus::FileError("cannot write the stall list '" + out + "'");
  digitus::launch::StallWatch w(digitus::launch::StallWatchOptions::for_sample_time(ts));
  w.start();
  std::cout << "[stall-watch] watching (" << (w.conclusive() ? "SCHED_FIFO 99" : "not permitted")
            << ")" << std::endl;
  int sig = 0;
  sigwait(&set, &sig);
  w.stop();
  file << "conclusive " << (w.conclusive() ? 1 : 0) << '\n';
  for (const Stall& s : w.stalls()) file << s.cpu << ' ' << s.due_ns << ' ' << s.woke_ns << '\n';
  file.flush();
  if (!file) throw digitus::FileError("writing the stall list '" + out + "' failed");
  return 0;
}

std::vector<Stall> read_stalls(const std::string& path, bool& conclusive) {
  std::ifstream in(path);
  if (!in) throw digitus::FileError("cannot read the stall list '" + path + "'");
  std::string line, word;
  int flag = -1;
  if (!std::getline(in, line) || !(std::istringstream(line) >> word >> flag) ||
      word != "conclusive" || (flag != 0 && flag != 1))
    throw ConfigError(path + ":1: wanted 'conclusive 0' or 'conclusive 1', got '" + line + "'");
  conclusive = flag == 1;
  std::vector<Stall> stalls;
  for (int n = 2; std::getline(in, line); ++n) {
    Stall s;
    std::istringstream is(line);
    std::string rest;
    if (!(is >> s.cpu >> s.due_ns >> s.woke_ns) || (is >> rest) || s.woke_ns < s.due_ns ||
        (!stalls.empty() && s.due_ns < stalls.back().due_ns))
      throw ConfigError(path + ":" + std::to_string(n) +
                        ": wanted 'cpu due_ns woke_ns' (woke >= due, ordered by due), got '" +
                        line + "'");
    stalls.push_back(s);
  }
  return stalls;
}

int explain(const std::string& path, std::uint64_t t0_ns, double ts) {
  if (!(ts > 0 && ts <= 1)) throw ConfigError("--ts " + std::to_string(ts) + ": wanted 0 < Ts <= 1 s");
  bool conclusive = false;
  const std::vector<Stall> stalls = read_stalls(path, conclusive);
  const std::vector<Stall> none;
  const std::vector<Stall>& use = conclusive ? stalls : none;
  if (!conclusive)
    std::cout << "the stall watch was not SCHED_FIFO 99: its stalls explain nothing\n";
  const auto ts_ns = static_cast<std::uint64_t>(ts * 1e9 + 0.5);
  const auto at = [&](std::uint64_t k) { return t0_ns + k * ts_ns; };
  std::string line, kind;
  std::uint64_t total = 0, unexplained = 0;
  for (int n = 1; std::getline(std::cin, line); ++n) {
    std::istringstream is(line);
    long long k = -1;
    std::string rest;
    if (!(is >> kind >> k) || (is >> rest) || k < 1 || (kind != "gap" && kind != "safe"))
      throw ConfigError("stdin:" + std::to_string(n) + ": wanted 'gap K' or 'safe K' (K >= 1), got '" +
                        line + "'");
    const auto t = static_cast<std::uint64_t>(k);
    const bool ok =
        kind == "gap"
            ? digitus::launch::miss_in_stall(use, at(t - 1), ts_ns) ||
                  digitus::launch::miss_in_stall(use, at(t), ts_ns)
            : digitus::launch::safe_in_stall(use, at(t + 1), ts_ns);
    ++total;
    if (!ok) ++unexplained;
    std::cout << kind << ' ' << k << ": " << (ok ? "explained by a machine stall" : "NOT explained")
              << '\n';
  }
  std::cout << "machine stalls: " << stalls.size() << "; unexplained " << unexplained << " of "
            << total << '\n';
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("digitus-stack-stall-watch: machine stalls for the stack tests");
  app.require_subcommand(1);
  double ts = 0.01;
  std::string out, stalls_path;
  std::uint64_t t0_ns = 0;
  auto* w = app.add_subcommand("watch", "watch until SIGTERM, then write the stall list");
  w->add_option("--ts", ts, "sample time of the run in s")->required();
  w->add_option("--out", out, "stall list to write")->required();
  auto* e = app.add_subcommand("explain", "which gaps and SAFE ticks on stdin a stall explains");
  e->add_option("--stalls", stalls_path, "stall list written by watch")->required();
  e->add_option("--t0-ns", t0_ns, "CLOCK_MONOTONIC ns of tick 0 (the plant's log)")->required();
  e->add_option("--ts", ts, "sample time of the run in s")->required();
  if (const int rc = digitus::parse_command_line(app, argc, argv, "digitus-stack-stall-watch");
      rc >= 0)
    return rc;
  try {
    return w->parsed() ? watch(ts, out) : explain(stalls_path, t0_ns, ts);
  } catch (const std::exception& ex) {
    std::cerr << "digitus-stack-stall-watch: error: " << ex.what() << '\n';
    return 2;
  }
}
