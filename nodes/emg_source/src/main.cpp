// digitus-emg-source: EMG frames onto the bus from a recording or the synthetic generator.
#include "digitus/node/emg_source.hpp"
#include "digitus/node/runtime.hpp"

int main(int argc, char** argv) {
  using digitus::node::EmgSourceConfig;
  digitus::node::NodeCli cli("digitus-emg-source",
                             "Publishes EmgFrame at the recording's rate (docs/intent-nodes.md)");
  EmgSourceConfig cfg;
  double duration_s = 0.0;
  bool once = false;
  auto& app = cli.app();
  app.add_option("--file", cfg.file, "Recording to play (default: the synthetic generator)");
  app.add_option("--format", cfg.format, "Recording format: uci|csv");
  app.add_option("--script", cfg.script, "Synthetic gesture script label:seconds,...");
  app.add_option("--classes", cfg.classes, "Synthetic classes (labels 1..N, 1 = rest)");
  app.add_option("--electrode-shift", cfg.electrode_shift, "Synthetic electrode shift");
  app.add_option("--seed", cfg.seed, "Synthetic generator seed");
  app.add_option("--channels", cfg.channels, "EMG channels");
  app.add_option("--rate", cfg.rate_hz, "Sample rate, Hz (0 = the recording's)");
  app.add_option("--frame-samples", cfg.frame_samples, "Samples per EmgFrame (1..64)");
  app.add_option("--duration", duration_s, "Stop after S seconds (0 = never)");
  app.add_flag("--once", once, "Play the recording once instead of looping");
  return cli.run(argc, argv, [&](const digitus::node::NodeContext& ctx) {
    cfg.loop = !once;
    digitus::bus::Participant p(ctx.bus);
    digitus::node::EmgSource source(p, digitus::node::make_source_recording(cfg), cfg);
    return source.run(ctx.stop, duration_s);
  });
}
