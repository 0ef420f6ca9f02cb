// digitus-emg-source: EMG frames onto the bus from a recording or the synthetic generator.
#include <cmath>
#include <string>

#include "digitus/common/error.hpp"
#include "digitus/common/exit_code.hpp"

#include "digitus/node/emg_source.hpp"
#include "digitus/node/runtime.hpp"

int main(int argc, char** argv) {
  using digitus::node::EmgSourceConfig;
  digitus::node::NodeCli cli("digitus-emg-source",
                             "Publishes EmgFrame at the recording's rate (docs/intent-nodes.md)");
  EmgSourceConfig flags;  // values of the flags; given flags override the --config file
  double duration_s = 0.0;
  bool once = false;
  auto& app = cli.app();
  app.add_option("--file", flags.file, "Recording to play (default: the synthetic generator)");
  app.add_option("--format", flags.format, "Recording format: uci|csv");
  app.add_option("--script", flags.script, "Synthetic gesture script label:seconds,...");
  app.add_option("--classes", flags.classes, "Synthetic classes (labels 1..N, 1 = rest)");
  app.add_option("--electrode-shift", flags.electrode_shift, "Synthetic electrode shift");
  app.add_option("--seed", flags.seed, "Synthetic generator seed")->check(digitus::non_negative());
  app.add_option("--channels", flags.channels, "EMG channels");
  app.add_option("--rate", flags.rate_hz, "Sample rate, Hz (0 = the recording's)");
  app.add_option("--frame-samples", flags.frame_samples, "Samples per EmgFrame (1..64)");
  app.add_option("--duration", duration_s, "Stop after S seconds (0 = never)");
  app.add_flag("--once", once, "Play the recording once instead of looping");
  auto effective = [&](const std::string& path) {
    EmgSourceConfig c = digitus::node::load_emg_source_config(path);
    if (app.count("--file")) c.file = flags.file;
    if (app.count("--format")) c.format = flags.format;
    if (app.count("--script")) c.script = flags.script;
    if (app.count("--classes")) c.classes = flags.classes;
    if (app.count("--electrode-shift")) c.electrode_shift = flags.electrode_shift;
    if (app.count("--seed")) c.seed = flags.seed;
    if (app.count("--channels")) c.channels = flags.channels;
    if (app.count("--rate")) c.rate_hz = flags.rate_hz;
    if (app.count("--frame-samples")) c.frame_samples = flags.frame_samples;
    if (once) c.loop = false;
    c.validate();
    if (!(duration_s >= 0.0) || !std::isfinite(duration_s))
      throw digitus::ConfigError("--duration " + std::to_string(duration_s) +
                                 ": must be a finite number of seconds >= 0 (0 = never stop)");
    return c;
  };
  cli.set_config_printer(
      [&](const std::string& path) { return digitus::node::to_yaml(effective(path)); });
  return cli.run(argc, argv, [&](const digitus::node::NodeContext& ctx) {
    const EmgSourceConfig cfg = effective(ctx.config_path);
    digitus::bus::Participant p(ctx.bus);
    digitus::node::EmgSource source(p, digitus::node::make_source_recording(cfg), cfg,
                                    ctx.dispatch);
    return source.run(ctx.stop, duration_s);
  });
}
