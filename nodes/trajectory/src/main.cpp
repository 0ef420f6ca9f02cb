// digitus-trajectory: set-point windows with lookahead for every finger (docs/trajectory-node.md).
#include <optional>
#include <sstream>

#include "digitus/common/error.hpp"
#include "digitus/trajectory_node/trajectory_node.hpp"

int main(int argc, char** argv) {
  using namespace digitus;
  node::NodeCli cli("digitus-trajectory", "grasp trajectories with lookahead, per finger");
  std::string library_path, script_path, setpoints_path, fingers;
  std::optional<double> status_period, ts;
  cli.app().add_option("--library", library_path, "grasp library YAML (default: embedded)");
  cli.app().add_option("--script", script_path, "scripted grasp sequence (.csv or .yaml)");
  cli.app().add_option("--setpoints", setpoints_path,
                       "replay a set-point file (time_s,<finger>...: piecewise linear) for the "
                       "fingers it names, instead of planning grasps for them");
  cli.app().add_option("--ts", ts, "sample time in s (overrides the config's ts)");
  cli.app().add_option("--fingers", fingers,
                       "publish windows for these fingers (a,b; default all)");
  cli.app().add_option("--status-period", status_period, "NodeStatus period, s");
  auto library = [&] {
    return library_path.empty() ? trajectory::GraspLibrary::defaults()
                                : trajectory::GraspLibrary::load_file(library_path);
  };
  auto generator_config = [&](const trajectory::GraspLibrary& lib, const std::string& path) {
    trajectory::GeneratorConfig g = path.empty() ? trajectory::make_generator_config(lib)
                                                 : trajectory::load_generator_config(path, lib);
    node::override_field("--ts", ts, g.ts, [&] { g.validate(); });
    g.validate();
    return g;
  };
  cli.set_config_printer([&](const std::string& path) {
    const auto lib = library();
    const auto g = generator_config(lib, path);
    std::ostringstream o;
    o << "ts: " << g.ts << "\nwindow: " << g.window << "\nmin_confidence: " << g.min_confidence
      << "\nscript_lookahead_s: " << g.script_lookahead_s << "\n";
    return o.str();
  });
  return cli.run(argc, argv, [&](const node::NodeContext& ctx) {
    const trajectory::GraspLibrary lib = library();
    const trajectory::GeneratorConfig g = generator_config(lib, ctx.config_path);
    std::vector<trajectory::ScriptEvent> script;
    if (!script_path.empty()) script = trajectory::load_script(script_path, lib);
    trajectory::SetpointProfile setpoints;
    if (!setpoints_path.empty()) setpoints = trajectory::load_setpoints(setpoints_path);
    trajectory_node::TrajectoryNodeConfig c;
    node::override_field("--status-period", status_period, c.status_period_s,
                         [&] { c.validate(); });
    if (!fingers.empty()) {
      c.fingers.clear();
      std::stringstream ss(fingers);
      std::string name;
      while (std::getline(ss, name, ',')) {
        const auto id = trajectory::finger_index(name);
        if (!id)
          throw ConfigError("--fingers: unknown finger '" + name +
                            "'; allowed: " + trajectory::finger_name_list());
        c.fingers.push_back(static_cast<std::uint8_t>(*id));
      }
    }
    bus::Participant p(ctx.participant_config(g.ts));
    trajectory_node::TrajectoryNode node(p, lib, g, std::move(script), c, std::move(setpoints),
                                        ctx.dispatch);
    std::ostringstream up;  // the ready line, on the node's log like every other line
    up << "digitus-trajectory: up (ts " << g.ts << " s, window " << g.window << ", "
       << (script_path.empty() ? "no script" : script_path)
       << (setpoints_path.empty() ? "" : ", set points " + setpoints_path) << ", domain "
       << p.domain_id() << ", " << bus::to_string(p.vendor()) << ")\n";
    node::log_sink().write(up.str());
    return node.run(ctx.stop);
  });
}
