// digitus-gateway: the only writer of actuation (docs/gateway.md).
#include <optional>
#include <sstream>

#include "digitus/common/error.hpp"
#include "digitus/gateway/ability_hand_backend.hpp"
#include "digitus/gateway/gateway_node.hpp"

int main(int argc, char** argv) {
  using namespace digitus;
  node::NodeCli cli("digitus-gateway",
                    "Motor gateway: validates finger commands, goes SAFE on faults, the only "
                    "writer of plant/actuation; publishes FingerState and GatewayStatus.");
  std::string mode, fingers;
  std::optional<double> ts;
  cli.app().add_option("--mode", mode, "wall | lockstep (overrides the config)");
  cli.app().add_option("--ts", ts, "sample time in s (overrides the config)");
  cli.app().add_option("--fingers", fingers, "active fingers, comma separated (overrides the config)");
  std::optional<double> stall_credit;
  cli.app().add_option("--cpu-stall-credit-s", stall_credit,
                       "wall mode: up to this much more deadline for time a CPU did not run, "
                       "seen by a SCHED_FIFO 99 thread per CPU (0: none; overrides the config)");
  // The plant side (docs/hardware.md); the same keys as the config's backend / ability_hand.
  std::string backend, stuffing, address;
  std::optional<std::string> device;
  std::optional<int> baud, reply;
  cli.app().add_option("--backend", backend, "sim | ability-hand (overrides the config)");
  cli.app().add_option("--device", device, "ability-hand: serial device (or the emulator's pty)");
  cli.app().add_option("--baud", baud, "ability-hand: baud rate (default 460800)");
  cli.app().add_option("--address", address, "ability-hand: slave address (default 0x50)");
  cli.app().add_option("--reply", reply, "ability-hand: reply variant 1 | 2 | 3 (default 2)");
  cli.app().add_option("--stuffing", stuffing, "ability-hand: PPP byte stuffing on | off (default on)");
  auto configure = [&](const std::string& path, gateway::GatewayConfig& c,
                       gateway::GatewayNodeOptions& o) {
    gateway::load_gateway_config(path, c, o, backend);
    node::override_field("--device", device, o.hand.device,
                         [&] { gateway::validate_device(o.hand.device); });
    node::override_field("--baud", baud, o.hand.baud, [&] { gateway::validate_baud(o.hand.baud); });
    node::override_field("--reply", reply, o.hand.reply_variant,
                         [&] { gateway::validate_reply_variant(o.hand.reply_variant); });
    if (!address.empty()) {
      try {
        o.hand.address = gateway::parse_address(address);
      } catch (const ConfigError& e) {
        throw ConfigError("--address " + address + ": " + e.what());
      }
    }
    if (!stuffing.empty()) {
      try {
        o.hand.stuffing = gateway::parse_stuffing(stuffing);
      } catch (const ConfigError& e) {
        throw ConfigError("--stuffing " + stuffing + ": " + e.what());
      }
    }
    if (!mode.empty()) c.mode = gateway::parse_clock_mode(mode);
    node::override_field("--ts", ts, c.ts_s, [&] { c.validate(); });
    node::override_field("--cpu-stall-credit-s", stall_credit, c.cpu_stall_credit_s,
                         [&] { c.validate(); });
    if (!fingers.empty()) {
      c.active.fill(false);
      std::size_t pos = 0;
      while (pos <= fingers.size()) {
        const std::size_t end = std::min(fingers.find(',', pos), fingers.size());
        const std::string name = fingers.substr(pos, end - pos);
        bool found = false;
        for (std::size_t f = 0; f < gateway::kFingers; ++f)
          if (bus::finger_name(static_cast<std::uint8_t>(f)) == name) c.active[f] = found = true;
        if (!found)
          throw digitus::ConfigError("--fingers: unknown finger '" + name +
                            "'; allowed: thumb, index, middle, ring, little, thumb_abduction");
        pos = end + 1;
      }
    }
    c.validate();
    gateway::validate_node_options(c, o);
  };
  cli.set_config_printer([&](const std::string& path) {
    gateway::GatewayConfig c;
    gateway::GatewayNodeOptions o;
    configure(path, c, o);
    return gateway::to_yaml(c, o);
  });
  return cli.run(argc, argv, [&](const node::NodeContext& ctx) {
    gateway::GatewayConfig c;
    gateway::GatewayNodeOptions o;
    configure(ctx.config_path, c, o);
    bus::Participant p(ctx.participant_config(c.ts_s));
    gateway::GatewayNode g(p, c, o, nullptr, ctx.dispatch);
    std::ostringstream up;  // the ready line, on the node's log like every other line
    up << "[" << o.name << "] " << to_string(c.mode) << " mode, Ts " << c.ts_s << " s, on "
       << to_string(p.vendor()) << " domain " << p.domain_id() << ", plant "
       << to_string(o.backend);
    if (o.backend == gateway::BackendKind::kAbilityHand)
      up << " on " << o.hand.device << " at " << o.hand.baud << " baud, reply variant "
         << o.hand.reply_variant << ", stuffing " << (o.hand.stuffing ? "on" : "off");
    up << "\n";
    node::log_sink().write(up.str());
    return g.run(ctx.stop);
  });
}
