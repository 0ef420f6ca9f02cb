// digitus-intent: one grasp classifier on the bus (EXCLUSIVE ownership at --strength).
#include <fstream>

#include "digitus/intent/grasp_map.hpp"
#include "digitus/intent/model_file.hpp"
#include "digitus/node/intent_node.hpp"
#include "digitus/node/runtime.hpp"

#ifndef DIGITUS_DEFAULT_GRASP_MAP
#define DIGITUS_DEFAULT_GRASP_MAP ""
#endif

int main(int argc, char** argv) {
  digitus::node::NodeCli cli("digitus-intent",
                             "Classifies EMG windows and publishes GraspIntent with exclusive "
                             "ownership (docs/intent-nodes.md)");
  digitus::node::IntentNodeConfig cfg;
  std::string model_path, map_path;
  auto& app = cli.app();
  app.add_option("--model", model_path, "Intent model file (digitus-train --model)")->required();
  app.add_option("--classifier", cfg.classifier,
                 "Classifier the model must hold (lda|svm|svm_linear|rf|mlp|knn)");
  app.add_option("--strength", cfg.strength, "Ownership strength (the strongest live one wins)");
  app.add_option("--source", cfg.source, "Name in GraspIntent.source (default intent-CLF-sS)");
  app.add_option("--grasp-map", map_path,
                 "Gesture -> grasp YAML (default: intent/config/gesture_grasp_map.yaml)");
  app.add_option("--reject-below", cfg.pipeline.reject_below, "Confidence rejection threshold");
  app.add_option("--vote", cfg.pipeline.vote_window, "Majority vote over the last n decisions");
  return cli.run(argc, argv, [&](const digitus::node::NodeContext& ctx) {
    auto model = digitus::intent::load_intent_model(model_path);
    // An explicit --grasp-map must exist; the built-in default falls back to the UCI table.
    std::string map_file = map_path;
    if (map_file.empty() && std::ifstream(DIGITUS_DEFAULT_GRASP_MAP).good())
      map_file = DIGITUS_DEFAULT_GRASP_MAP;
    auto map = map_file.empty() ? digitus::intent::GraspMap::uci_default()
                                : digitus::intent::GraspMap::load(map_file);
    digitus::bus::Participant p(ctx.bus);
    digitus::node::IntentNode node(p, std::move(model), std::move(map), cfg);
    return node.run(ctx.stop);
  });
}
