// digitus-gateway: the only writer of actuation (docs/gateway.md).
#include <iostream>
#include <optional>

#include "digitus/common/error.hpp"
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
  auto configure = [&](const std::string& path, gateway::GatewayConfig& c,
                       gateway::GatewayNodeOptions& o) {
    gateway::load_gateway_config(path, c, o);
    if (!mode.empty()) c.mode = gateway::parse_clock_mode(mode);
    node::override_field("--ts", ts, c.ts_s, [&] { c.validate(); });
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
    std::cerr << "[" << o.name << "] " << to_string(c.mode) << " mode, Ts " << c.ts_s
              << " s, on " << to_string(p.vendor()) << " domain " << p.domain_id() << "\n";
    return g.run(ctx.stop);
  });
}
