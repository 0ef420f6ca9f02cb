// Real EMG nobody here recorded: train on UCI series 1, test on series 2 (classes 1-6).
#include <catch2/catch.hpp>

#include <fstream>

#include "digitus/intent/evaluation.hpp"
#include "digitus/intent/training.hpp"

using namespace digitus::intent;

TEST_CASE("every classifier is far above chance across sessions of real EMG", "[real]") {
  const std::string dir = DIGITUS_SHARED_DATA;
  const std::string s1 = dir + "/uci_emg_gestures_subject_sample_series1.txt";
  const std::string s2 = dir + "/uci_emg_gestures_subject_sample_series2.txt";
  if (!std::ifstream(s1) || !std::ifstream(s2)) {
    WARN("SKIPPED: UCI EMG files not found in " << dir);
    return;
  }
  const std::vector<Recording> train = {read_uci_emg(s1)};
  const std::vector<Recording> test = {read_uci_emg(s2)};
  REQUIRE(distinct_labels(test[0]) == std::vector<int>{1, 2, 3, 4, 5, 6});
  TrainOptions opt;
  const auto scale = fit_channel_scale(train, 0);
  const FeatureExtractor fx(parse_feature_set(opt.feature_set), 8);
  const auto dtr = featurize(train, opt.window, fx, scale, 0);
  const auto dte = featurize(test, opt.window, fx, scale, 0);
  for (const auto& name : classifier_names()) {
    opt.classifier = name;
    const auto m = fit_model(dtr, opt, scale);
    const auto metrics = evaluate(dte.labels, m.predict_labels(dte.x), m.classes);
    INFO(name << ": accuracy " << metrics.accuracy << ", macro F1 " << metrics.macro_f1);
    CHECK(metrics.accuracy > 0.6);  // chance is 1/6
    if (name == "lda") CHECK(metrics.accuracy > 0.85);
  }
}
