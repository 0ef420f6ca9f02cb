// digitus-plant: the simulated six-DoF hand on the bus (docs/plant-node.md).
#include <optional>
#include <sstream>

#include "digitus/common/error.hpp"
#include "digitus/common/exit_code.hpp"
#include "digitus/plant/plant_node.hpp"

int main(int argc, char** argv) {
  using namespace digitus;
  node::NodeCli cli("digitus-plant",
                    "Simulated six-DoF hand: publishes sim/clock and plant/encoder every tick, "
                    "applies plant/actuation (zero-order hold), wall or lockstep clock, CSV log.");
  std::string mode, log, hand;
  double initial = 0.0;
  std::optional<double> ts, duration;
  std::optional<std::uint64_t> ticks, seed;
  bool has_initial = false;
  cli.app().add_option("--mode", mode, "wall | lockstep (overrides the config)");
  cli.app().add_option("--ts", ts, "sample time in s");
  cli.app().add_option("--ticks", ticks, "stop after N ticks (0: no limit)")
      ->check(non_negative());
  cli.app().add_option("--duration", duration, "stop after S seconds of simulated time");
  cli.app().add_option("--log", log, "CSV log: t,finger,setpoint,position,duty,current,energy");
  cli.app().add_option("--hand", hand, "plant_sim hand parameters YAML");
  cli.app().add_option("--seed", seed, "noise seed (finger i uses seed + i)")
      ->check(non_negative());
  auto* init_opt = cli.app().add_option("--initial-deg", initial, "initial angle of every finger");
  auto configure = [&](const std::string& path) {
    plant::PlantConfig c = plant::load_plant_config(path);
    if (!mode.empty()) {
      if (mode != "wall" && mode != "lockstep")
        throw ConfigError("--mode '" + mode + "' unknown; allowed: wall, lockstep");
      c.mode = mode == "wall" ? plant::ClockMode::kWall : plant::ClockMode::kLockstep;
    }
    const auto check = [&] { c.validate(); };
    node::override_field("--ts", ts, c.ts_s, check);
    node::override_field("--ticks", ticks, c.ticks, check);
    node::override_field("--duration", duration, c.duration_s, check);
    if (!log.empty()) c.log_path = log;
    if (!hand.empty()) c.hand_file = hand;
    node::override_field("--seed", seed, c.seed, check);
    has_initial = init_opt->count() > 0;
    if (has_initial) c.initial_deg.fill(initial);
    c.validate();
    return c;
  };
  cli.set_config_printer([&](const std::string& path) { return plant::to_yaml(configure(path)); });
  return cli.run(argc, argv, [&](const node::NodeContext& ctx) {
    const plant::PlantConfig c = configure(ctx.config_path);
    bus::Participant p(ctx.participant_config(c.ts_s));
    plant::PlantNode node(p, c, ctx.dispatch);
    std::ostringstream up;  // the ready line, on the node's log like every other line
    up << "[" << c.name << "] " << (c.mode == plant::ClockMode::kWall ? "wall" : "lockstep")
       << " mode, Ts " << c.ts_s << " s, on " << to_string(p.vendor()) << " domain "
       << p.domain_id() << "\n";
    node::log_sink().write(up.str());
    return node.run(ctx.stop);
  });
}
