// The streaming pipeline against the offline path (featurize + predict_labels) on the same
// windows, its timing of decisions, post-processing and bad input.
#include <catch2/catch.hpp>

#include <algorithm>

#include "digitus/common/error.hpp"
#include "digitus/intent/pipeline.hpp"
#include "synthetic_data.hpp"

using namespace digitus::intent;

namespace {
// One sample of a recording as a contiguous array (Recording::samples is column-major).
Eigen::VectorXd row(const Recording& r, Eigen::Index t) { return r.samples.row(t).transpose(); }
IntentModel model(const std::string& clf = "lda") {
  TrainOptions opt;
  opt.classifier = clf;
  return train_model({testing::synthetic_recording(31)}, opt);
}
}  // namespace

TEST_CASE("pipeline decisions equal the offline classification of the same windows", "[pipeline]") {
  IntentModel m = model();
  // One long segment of one label: the offline windows are exactly the streaming ones.
  SyntheticEmgConfig cfg;
  cfg.seed = 77;
  SyntheticEmg gen(cfg);
  const Recording rec = gen.recording({{3, 700}, {5, 700}});
  const FeatureExtractor fx = m.make_extractor();
  Recording whole = rec;
  whole.labels.setConstant(9);  // one segment, so featurize windows the stream as the pipeline
  const FeatureData offline = featurize({whole}, m.window, fx, m.channel_scale, 0);
  const Eigen::VectorXi expect = m.predict_labels(offline.x);

  IntentPipeline p(std::move(m));
  std::vector<std::uint64_t> at;
  std::vector<int> labels;
  for (Eigen::Index t = 0; t < rec.rows(); ++t) {
    const Eigen::VectorXf s = rec.samples.row(t).transpose().cast<float>();
    Decision d;
    const auto st = p.push(s.data(), 8, d);
    if (st == PipelineStatus::kDecision) {
      at.push_back(d.sample);
      labels.push_back(d.label);
    } else {
      REQUIRE(st == PipelineStatus::kCollecting);
    }
  }
  REQUIRE(at.size() == static_cast<std::size_t>(expect.size()));
  CHECK(at.front() == 199);
  CHECK(at[1] == 249);
  int agree = 0;
  for (std::size_t i = 0; i < labels.size(); ++i)
    agree += labels[i] == expect[static_cast<Eigen::Index>(i)];
  // float input vs double offline: allow a boundary window to differ.
  CHECK(agree >= static_cast<int>(labels.size()) - 1);
}

TEST_CASE("pipeline maps labels to grasps and rejects low confidence", "[pipeline]") {
  SyntheticEmgConfig cfg;
  cfg.seed = 5;
  SyntheticEmg gen(cfg);
  const Recording rec = gen.recording({{2, 600}});
  SECTION("grasp map") {
    IntentPipeline p(model(), {}, GraspMap::uci_default());
    Decision d;
    int decisions = 0;
    for (Eigen::Index t = 0; t < rec.rows(); ++t) {
      if (p.push(row(rec, t).data(), 8, d) == PipelineStatus::kDecision) {
        ++decisions;
        CHECK(d.label == 2);
        CHECK(d.grasp == static_cast<int>(Grasp::kPower));
      }
    }
    CHECK(decisions == 9);
  }
  SECTION("rejection") {
    // An ambiguous mixture of two gestures. Pass 1 (no rejection) records each window's
    // confidence; pass 2 rejects below the midpoint: exactly the windows under it become
    // "no change" and repeat the previous decision.
    SyntheticEmg g3(cfg);
    const Recording other = g3.recording({{3, 600}});
    auto mix = [&](Eigen::Index t) -> Eigen::VectorXd {
      return 0.5 * (row(rec, t) + row(other, t));
    };
    std::vector<double> conf;
    {
      IntentPipeline p(model("rf"));
      Decision d;
      for (Eigen::Index t = 0; t < rec.rows(); ++t) {
        if (p.push(mix(t).data(), 8, d) == PipelineStatus::kDecision) conf.push_back(d.confidence);
      }
    }
    REQUIRE(conf.size() == 9);
    const auto [lo, hi] = std::minmax_element(conf.begin(), conf.end());
    REQUIRE(*lo < *hi);
    PipelineConfig pc;
    pc.reject_below = 0.5 * (*lo + *hi);
    IntentPipeline p(model("rf"), pc);
    Decision d;
    std::size_t w = 0;
    int last_label = -1;
    for (Eigen::Index t = 0; t < rec.rows(); ++t) {
      const auto st = p.push(mix(t).data(), 8, d);
      if (st == PipelineStatus::kCollecting && (t + 1) < 200) continue;
      if (st == PipelineStatus::kCollecting && (t + 1 - 200) % 50 != 0) continue;
      REQUIRE(w < conf.size());
      const bool accept = conf[w++] >= pc.reject_below;
      if (accept) {
        CHECK(st == PipelineStatus::kDecision);
        last_label = d.label;
      } else if (last_label < 0) {
        CHECK(st == PipelineStatus::kCollecting);  // nothing to repeat yet
      } else {
        CHECK(st == PipelineStatus::kNoChange);
        CHECK(d.label == last_label);
      }
    }
    CHECK(w == 9);
  }
}

TEST_CASE("onset detection reports rest without classifying", "[pipeline]") {
  PipelineConfig pc;
  pc.onset_on = 0.5;  // normalised MAV: rest is ~0.1 of the training RMS, activity ~1
  pc.onset_off = 0.3;
  IntentPipeline p(model(), pc, GraspMap::uci_default());
  SyntheticEmgConfig cfg;
  cfg.seed = 8;
  SyntheticEmg gen(cfg);
  const Recording rec = gen.recording({{1, 400}, {4, 600}});
  Decision d;
  bool saw_rest = false, saw_active = false;
  for (Eigen::Index t = 0; t < rec.rows(); ++t) {
    if (p.push(row(rec, t).data(), 8, d) != PipelineStatus::kDecision) continue;
    if (t < 400) {
      CHECK(d.at_rest);
      CHECK(d.grasp == static_cast<int>(Grasp::kOpen));
      saw_rest = true;
    } else if (t >= 650) {
      CHECK_FALSE(d.at_rest);
      CHECK(d.label == 4);
      saw_active = true;
    }
  }
  CHECK((saw_rest && saw_active));
}

TEST_CASE("bad samples are dropped with a status, never thrown", "[pipeline]") {
  IntentPipeline p(model());
  Decision d;
  const double nan_sample[8] = {0, 0, 0, std::nan(""), 0, 0, 0, 0};
  CHECK(p.push(nan_sample, 8, d) == PipelineStatus::kBadSample);
  const double short_sample[4] = {0, 0, 0, 0};
  CHECK(p.push(short_sample, 4, d) == PipelineStatus::kBadSample);
  PipelineConfig bad;
  bad.vote_window = 0;
  CHECK_THROWS_AS(IntentPipeline(model(), bad), digitus::ConfigError);
}

TEST_CASE("pipeline vote equals a brute-force majority over the raw decisions", "[pipeline]") {
  SyntheticEmgConfig cfg;
  cfg.seed = 13;
  SyntheticEmg gen(cfg);
  const Recording rec = gen.recording({{2, 500}, {4, 500}, {5, 500}, {2, 500}});
  auto run = [&](int vote) {
    PipelineConfig pc;
    pc.vote_window = vote;
    IntentPipeline p(model("knn"), pc);
    std::vector<int> out;
    Decision d;
    for (Eigen::Index t = 0; t < rec.rows(); ++t) {
      if (p.push(row(rec, t).data(), 8, d) == PipelineStatus::kDecision) out.push_back(d.label);
    }
    return out;
  };
  const auto raw = run(1), voted = run(3);
  REQUIRE(raw.size() == voted.size());
  for (std::size_t i = 0; i < raw.size(); ++i) {
    // Majority of raw[i-2..i]; ties go to the most recent.
    const std::size_t b = i >= 2 ? i - 2 : 0;
    int best = raw[i], best_n = 0;
    for (std::size_t j = i + 1; j-- > b;) {
      const int n = static_cast<int>(std::count(raw.begin() + static_cast<long>(b),
                                                raw.begin() + static_cast<long>(i) + 1, raw[j]));
      if (n > best_n) {
        best = raw[j];
        best_n = n;
      }
    }
    CHECK(voted[i] == best);
  }
  // The voted stream changes class later than the raw one, never earlier.
  CHECK(std::find(voted.begin(), voted.end(), 4) - voted.begin() >
        std::find(raw.begin(), raw.end(), 4) - raw.begin());
}
