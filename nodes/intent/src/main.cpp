// digitus-intent: one grasp classifier on the bus (EXCLUSIVE ownership at --strength).
#include <fstream>
#include <string>

#include "digitus/common/error.hpp"
#include "digitus/intent/grasp_map.hpp"
#include "digitus/intent/model_file.hpp"
#include "digitus/node/intent_node.hpp"
#include "digitus/node/runtime.hpp"

#ifndef DIGITUS_DEFAULT_GRASP_MAP
#define DIGITUS_DEFAULT_GRASP_MAP ""
#endif

int main(int argc, char** argv) {
  using digitus::node::IntentNodeConfig;
  digitus::node::NodeCli cli("digitus-intent",
                             "Classifies EMG windows and publishes GraspIntent with exclusive "
                             "ownership (docs/intent-nodes.md)");
  IntentNodeConfig flags;  // values of the flags; given flags override the --config file
  auto& app = cli.app();
  app.add_option("--model", flags.model_path, "Intent model file (digitus-train --model)");
  app.add_option("--classifier", flags.classifier,
                 "Classifier the model must hold (lda|svm|svm_linear|rf|mlp|knn)");
  app.add_option("--strength", flags.strength, "Ownership strength (the strongest live one wins)");
  app.add_option("--source", flags.source, "Name in GraspIntent.source (default intent-CLF-sS)");
  app.add_option("--grasp-map", flags.grasp_map_path,
                 "Gesture -> grasp YAML (default: intent/config/gesture_grasp_map.yaml)");
  app.add_option("--reject-below", flags.pipeline.reject_below, "Confidence rejection threshold");
  app.add_option("--vote", flags.pipeline.vote_window, "Majority vote over the last n decisions");
  auto effective = [&](const std::string& path) {
    IntentNodeConfig c = digitus::node::load_intent_node_config(path);
    if (app.count("--model")) c.model_path = flags.model_path;
    if (app.count("--classifier")) c.classifier = flags.classifier;
    if (app.count("--strength")) c.strength = flags.strength;
    if (app.count("--source")) c.source = flags.source;
    if (app.count("--grasp-map")) c.grasp_map_path = flags.grasp_map_path;
    if (app.count("--reject-below")) c.pipeline.reject_below = flags.pipeline.reject_below;
    if (app.count("--vote")) c.pipeline.vote_window = flags.pipeline.vote_window;
    c.validate();
    return c;
  };
  cli.set_config_printer(
      [&](const std::string& path) { return digitus::node::to_yaml(effective(path)); });
  return cli.run(argc, argv, [&](const digitus::node::NodeContext& ctx) {
    IntentNodeConfig cfg = effective(ctx.config_path);
    if (cfg.model_path.empty())
      throw digitus::ConfigError("no model: give --model FILE (or 'model:' in --config)");
    auto model = digitus::intent::load_intent_model(cfg.model_path);
    // An explicit grasp map must exist; the built-in default falls back to the UCI table.
    std::string map_file = cfg.grasp_map_path;
    if (map_file.empty() && std::ifstream(DIGITUS_DEFAULT_GRASP_MAP).good())
      map_file = DIGITUS_DEFAULT_GRASP_MAP;
    auto map = map_file.empty() ? digitus::intent::GraspMap::uci_default()
                                : digitus::intent::GraspMap::load(map_file);
    digitus::bus::Participant p(ctx.bus);
    digitus::node::IntentNode node(p, std::move(model), std::move(map), cfg, ctx.dispatch);
    return node.run(ctx.stop);
  });
}
