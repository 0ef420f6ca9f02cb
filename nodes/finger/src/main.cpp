// digitus-finger: the per-finger controller node (docs/finger-node.md).
#include <optional>
#include <sstream>

#include "digitus/common/error.hpp"
#include "digitus/finger/finger_node.hpp"

namespace {
struct Flags {
  std::string finger, fingers, model, controller;
  std::optional<double> ts, window_wait_s;
  bool lockstep = false;
};

digitus::finger::FingerNodeConfig effective(const Flags& fl, const std::string& config_path) {
  using namespace digitus;
  finger::FingerNodeConfig c = finger::finger_config_from_yaml(config_path);
  if (!fl.finger.empty() && !fl.fingers.empty())
    throw ConfigError("give --finger NAME or --fingers a,b, not both");
  if (!fl.finger.empty()) c.fingers = finger::parse_fingers(fl.finger);
  if (!fl.fingers.empty()) c.fingers = finger::parse_fingers(fl.fingers);
  if (!fl.controller.empty()) c.kind = controller::parse_controller_kind(fl.controller);
  if (fl.lockstep) c.lockstep = true;
  node::override_field("--ts", fl.ts, c.channel.ts, [&] { c.validate(); });
  node::override_field("--window-wait-s", fl.window_wait_s, c.window_wait_s,
                       [&] { c.validate(); });
  return c;
}
}  // namespace

int main(int argc, char** argv) {
  using namespace digitus;
  node::NodeCli cli("digitus-finger", "per-finger controller (GPC with preview, GPC, PID, PI)");
  Flags fl;
  cli.app().add_option("--finger", fl.finger, "the finger to control (thumb, index, ...)");
  cli.app().add_option("--fingers", fl.fingers, "several fingers: a,b,c or all");
  cli.app().add_option("--model", fl.model, "CARIMA model file (docs/model-file.md)");
  cli.app().add_option("--controller", fl.controller, "gpc_preview | gpc | pid | pi");
  cli.app().add_option("--ts", fl.ts,
                       "sample time in s (overrides the config's ts; default: the model's)");
  cli.app().add_option("--window-wait-s", fl.window_wait_s,
                       "wall mode: wait this long after a FingerState for the window of its tick "
                       "(overrides the config's window_wait_s; -1 = Ts/2, or 0 at Ts < 5 ms; 0 = "
                       "never wait: for a trajectory on another board, docs/deploy.md)");
  cli.app().add_flag("--lockstep", fl.lockstep,
                     "wait for the window of each tick (lockstep plant)");
  cli.set_config_printer(
      [&](const std::string& path) { return finger::to_yaml(effective(fl, path)); });
  return cli.run(argc, argv, [&](const node::NodeContext& ctx) {
    finger::FingerNodeConfig c = effective(fl, ctx.config_path);
    if (fl.model.empty()) throw ConfigError("--model MODEL.json is required");
    // Refused at start as on a reload: a model that fails validation or is unstable beyond
    // the finger's integrator (finger::model_refusal); the sample time is checked below.
    controller::CarimaModel model = controller::load_model(fl.model);
    if (const std::string why = finger::model_refusal(model, model.ts); !why.empty())
      throw ModelError(fl.model + ": " + why);
    // The model's sample time unless the config file or --ts sets it (then the node checks
    // they agree); said in the start line, never silently.
    const bool ts_given = fl.ts || node::load_yaml(ctx.config_path)["ts"].IsDefined();
    if (!ts_given) c.channel.ts = model.ts;
    bus::Participant p(ctx.participant_config(c.channel.ts));
    finger::FingerNode node(p, model, c, ctx.dispatch, fl.model);
    std::ostringstream up;  // the ready line, on the node's log like every other line
    up << "digitus-finger: " << node.config().node_name << " up (" << controller::to_string(c.kind)
       << ", ts " << c.channel.ts << " s"
       << (ts_given ? "" : " (the model's: set ts or --ts to the stack's)") << ", domain "
       << p.domain_id() << ", " << bus::to_string(p.vendor()) << ")\n";
    node::log_sink().write(up.str());
    return node.run(ctx.stop);
  });
}
