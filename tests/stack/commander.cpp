// digitus-stack-commander: a stand-in finger controller for the stack tests. On every
// FingerState{k} of its fingers it answers MotorCommand{k} at once: a square wave of +-duty
// (period 50 ticks), or with --rogue a burst per tick: one valid command (duty 3) followed by
// NaN, out-of-range, stale, future, out-of-sequence and duplicate-tick commands (duty 77 or
// worse). Logs "sent <finger> <tick>" for every valid command (line-buffered). A repeated
// state of the tick it answered last gets the same command again ("sent again ..."; not with
// --rogue).
#include <array>
#include <cstdio>
#include <limits>
#include <mutex>
#include <sstream>
#include <thread>

#include "digitus/common/error.hpp"
#include "digitus/node/runtime.hpp"

using namespace digitus;

int main(int argc, char** argv) {
  node::NodeCli cli("digitus-stack-commander", "test helper: answers FingerState with MotorCommand");
  std::string fingers = "index";
  double duty = 5.0;
  unsigned id = 1;
  bool rogue = false;
  cli.app().add_option("--fingers", fingers, "fingers to command, comma separated");
  cli.app().add_option("--duty", duty, "square-wave amplitude in %");
  cli.app().add_option("--id", id, "controller_id");
  cli.app().add_flag("--rogue", rogue, "send invalid commands around one valid one per tick");
  return cli.run(argc, argv, [&](const node::NodeContext& ctx) {
    std::array<bool, bus::kFingerCount> mine{};
    std::stringstream ss(fingers);
    std::string name;
    while (std::getline(ss, name, ',')) {
      bool found = false;
      for (std::uint8_t f = 0; f < bus::kFingerCount; ++f)
        if (bus::finger_name(f) == name) mine[f] = found = true;
      if (!found) throw ConfigError("--fingers: unknown finger '" + name + "'");
    }
    std::setvbuf(stdout, nullptr, _IOLBF, 0);
    bus::Participant p(ctx.bus);
    bus::Writer<bus::MotorCommand> out(p);
    std::array<std::uint64_t, bus::kFingerCount> seq{};
    std::array<std::uint64_t, bus::kFingerCount> last_tick{};
    std::array<bool, bus::kFingerCount> answered{};
    std::array<bus::MotorCommand, bus::kFingerCount> last{};  // the last valid command sent
    std::mutex m;
    bus::ReaderOptions<bus::FingerState> ro;
    ro.on_sample = [&](const bus::FingerState& s) {
      if (s.finger >= bus::kFingerCount || !mine[s.finger]) return;
      std::lock_guard<std::mutex> lock(m);
      if (answered[s.finger] && s.tick < last_tick[s.finger]) return;  // an old tick
      if (answered[s.finger] && s.tick == last_tick[s.finger]) {
        // The gateway repeats a state while that tick's command has not reached it: the same
        // command again, as digitus-finger does (FingerNode::collect).
        if (rogue) return;
        (void)out.write(last[s.finger]);
        std::printf("sent again %s %llu\n", bus::finger_name(s.finger).data(),
                    static_cast<unsigned long long>(s.tick));
        return;
      }
      answered[s.finger] = true;
      last_tick[s.finger] = s.tick;
      bus::MotorCommand c;
      c.finger = s.finger;
      c.controller_id = id;
      c.stamp_ns = node::now_ns();
      c.tick = s.tick;
      auto send = [&](double d, std::uint64_t tick, std::uint64_t sq) {
        c.duty_pct = d;
        c.tick = tick;
        c.seq = sq;
        (void)out.write(c);
        last[s.finger] = c;
      };
      std::uint64_t& q = seq[s.finger];
      if (!rogue) {
        send((s.tick / 25) % 2 == 0 ? duty : -duty, s.tick, ++q);
      } else {
        const std::uint64_t valid_seq = ++q;
        send(3.0, s.tick, valid_seq);
        send(std::numeric_limits<double>::quiet_NaN(), s.tick, ++q);
        send(150.0, s.tick, ++q);
        send(77.0, s.tick >= 3 ? s.tick - 3 : s.tick + 100, ++q);  // stale
        send(77.0, s.tick + 5, ++q);                               // future
        send(77.0, s.tick, valid_seq);                             // out of sequence
        send(77.0, s.tick, ++q);                                   // second for the tick
      }
      std::printf("sent %s %llu\n", bus::finger_name(s.finger).data(),
                  static_cast<unsigned long long>(s.tick));
    };
    bus::Reader<bus::FingerState> in(p, ro);
    std::printf("READY\n");
    while (!ctx.stop.load()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    return 0;
  });
}
