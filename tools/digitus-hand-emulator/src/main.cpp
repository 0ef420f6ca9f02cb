// digitus-hand-emulator: an Ability Hand that speaks PSYONIC's UART API on a pseudo-terminal
// (its path is printed, and linked at --link) or on a serial device (docs/hardware.md).
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <thread>
#include <vector>

#include "digitus/common/error.hpp"
#include "digitus/common/exit_code.hpp"
#include "digitus/gateway/serial_port.hpp"
#include "digitus/hand_emulator/hand_emulator.hpp"
#include "digitus/plant_sim/params.hpp"

namespace {
std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

struct ScheduledFault {
  digitus::hand_emulator::Fault fault;
  int count = 1;
  double at_s = 0.0;
  double duration_s = 0.0;
};
// NAME[:COUNT|:DURATION_S]@T  e.g. drop:3@2.0, disconnect:0.5@4
ScheduledFault parse_schedule(const std::string& s) {
  using digitus::ConfigError;
  const auto at = s.find('@');
  if (at == std::string::npos)
    throw ConfigError("--fault '" + s +
                      "': expected NAME[:COUNT]@SECONDS (disconnect: NAME:SECONDS@SECONDS)");
  std::string head = s.substr(0, at);
  ScheduledFault f;
  try {
    f.at_s = std::stod(s.substr(at + 1));
    const auto colon = head.find(':');
    if (colon != std::string::npos) {
      const double v = std::stod(head.substr(colon + 1));
      head = head.substr(0, colon);
      f.count = static_cast<int>(v);
      f.duration_s = v;
    }
  } catch (const std::logic_error&) {
    throw ConfigError("--fault '" + s + "': not a number");
  }
  f.fault = digitus::hand_emulator::parse_fault(head);
  if (!(f.at_s >= 0) || f.count < 1 || !(f.duration_s >= 0))
    throw ConfigError("--fault '" + s + "': time >= 0, count >= 1 (disconnect: a duration > 0)");
  if (f.fault == digitus::hand_emulator::Fault::kDisconnect && f.duration_s <= 0)
    throw ConfigError("--fault '" + s + "': disconnect needs a duration, e.g. disconnect:0.5@3");
  return f;
}
}  // namespace

int main(int argc, char** argv) {
  using namespace digitus;
  CLI::App app(
      "digitus-hand-emulator: a PSYONIC Ability Hand (UART API, byte for byte) driven by "
      "plant_sim's hand with Ability Hand parameters, on a pty or a serial device");
  std::string device, link, hand_file, stuffing = "on", address_s = "0x50";
  int baud = 460800;
  double duration = 0.0;
  std::vector<std::string> faults;
  hand_emulator::EmulatorOptions o;
  app.add_option("--device", device, "serial device to serve (default: a new pseudo-terminal)");
  app.add_option("--link", link, "pty mode: also make this path a symlink to the pty");
  app.add_option("--baud", baud, "baud rate of --device")->capture_default_str();
  app.add_option("--address", address_s, "slave address")->capture_default_str();
  app.add_option("--stuffing", stuffing, "PPP byte stuffing: on | off")->capture_default_str();
  app.add_option("--hand", hand_file, "plant_sim hand YAML (default: the Ability Hand set)");
  app.add_option("--log", o.log_path,
                 "plant CSV log (t,finger,setpoint,position,duty,current,energy)");
  app.add_option("--duration", duration, "stop after this many seconds (0: until SIGINT/SIGTERM)");
  app.add_option("--fault", faults,
                 "inject NAME[:COUNT]@T (T s after start; disconnect: NAME:SECONDS@T); names: "
                 "bad-checksum, drop, late, garbage, split, disconnect, frozen, over-limit");
  app.add_option("--late", o.late_s, "delay of a late reply, s")->capture_default_str();
  app.add_option("--seed", o.seed, "seed of the garbage bytes and the plant noise");
  if (const int rc = parse_command_line(app, argc, argv, "digitus-hand-emulator"); rc >= 0)
    return rc;
  return run_main("digitus-hand-emulator", [&]() -> int {
    if (stuffing != "on" && stuffing != "off")
      throw ConfigError("--stuffing '" + stuffing + "': allowed: on, off");
    o.stuffing = stuffing == "on";
    std::size_t used = 0;
    unsigned long a = 0;
    try {
      a = std::stoul(address_s, &used, 0);
    } catch (const std::logic_error&) {
      used = 0;
    }
    if (used != address_s.size() || a > 0xFF)
      throw ConfigError("--address '" + address_s + "': a byte, e.g. 0x50");
    o.address = static_cast<std::uint8_t>(a);
    if (!(duration >= 0)) throw ConfigError("--duration must be >= 0");
    std::vector<ScheduledFault> schedule;
    for (const auto& f : faults) schedule.push_back(parse_schedule(f));
    const plant_sim::HandParams params = hand_file.empty() ? plant_sim::ability_hand_params()
                                                           : plant_sim::load_hand_params(hand_file);
    hand_emulator::HandEmulator emu(o, params);

    std::unique_ptr<gateway::PtyPair> pty;
    gateway::SerialPort port;
    int fd = -1;
    if (device.empty()) {
      pty = std::make_unique<gateway::PtyPair>();
      fd = pty->master();
      if (!link.empty()) {
        (void)::unlink(link.c_str());
        if (::symlink(pty->slave_path().c_str(), link.c_str()) != 0)
          throw RunTimeError("--link '" + link + "': cannot create the symlink");
      }
      std::printf("digitus-hand-emulator: pty %s%s%s, address 0x%02X, stuffing %s\n",
                  pty->slave_path().c_str(), link.empty() ? "" : " linked at ", link.c_str(),
                  o.address, o.stuffing ? "on" : "off");
    } else {
      port.open(device, baud);
      fd = port.fd();
      std::printf("digitus-hand-emulator: device %s at %d baud, address 0x%02X, stuffing %s\n",
                  device.c_str(), baud, o.address, o.stuffing ? "on" : "off");
    }
    std::fflush(stdout);
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
    int rc = 0;
    std::thread loop([&] { rc = emu.run(fd, g_stop); });
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<bool> done(schedule.size(), false);
    while (!g_stop.load()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      for (std::size_t i = 0; i < schedule.size(); ++i)
        if (!done[i] && t >= schedule[i].at_s) {
          done[i] = true;
          emu.inject(schedule[i].fault, schedule[i].count, schedule[i].duration_s);
          std::fprintf(stderr, "digitus-hand-emulator: fault %s at %.3f s\n",
                       hand_emulator::to_string(schedule[i].fault), t);
        }
      if (duration > 0 && t >= duration) g_stop.store(true);
    }
    loop.join();
    const auto& s = emu.stats();
    std::fprintf(stderr,
                 "digitus-hand-emulator: stopped: frames %llu, bad frames %llu, replies %llu, "
                 "faults %llu, exits %llu, watchdog exits %llu\n",
                 static_cast<unsigned long long>(s.frames.load()),
                 static_cast<unsigned long long>(s.bad_frames.load()),
                 static_cast<unsigned long long>(s.replies.load()),
                 static_cast<unsigned long long>(s.faults.load()),
                 static_cast<unsigned long long>(s.exits.load()),
                 static_cast<unsigned long long>(s.watchdog_exits.load()));
    if (!link.empty()) (void)::unlink(link.c_str());
    if (rc != 0) throw RunTimeError("the device failed (read error)");
    return 0;
  });
}
