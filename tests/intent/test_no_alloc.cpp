// The per-window path allocates nothing after construction: count malloc calls while
// streaming samples through IntentPipeline for every classifier.
#include <catch2/catch.hpp>

#include "alloc_counter.hpp"

#include "digitus/intent/pipeline.hpp"
#include "synthetic_data.hpp"


using namespace digitus::intent;

TEST_CASE("push() and classify_window() never allocate", "[pipeline][alloc]") {
  const Recording train = testing::synthetic_recording(41, 1, 800);
  const Recording stream = testing::synthetic_recording(42, 1, 400);
  for (const auto& name : classifier_names()) {
    TrainOptions opt;
    opt.classifier = name;
    PipelineConfig pc;
    pc.vote_window = 3;
    pc.reject_below = 0.3;
    IntentPipeline p(train_model({train}, opt), pc, GraspMap::uci_default());
    Eigen::MatrixXd rows = stream.samples.transpose();  // contiguous samples
    Window w = stream.samples.topRows(200);
    Decision d;
    int decisions = 0;
    const long before = digitus::testing::allocations();
    for (Eigen::Index t = 0; t < rows.cols(); ++t) {
      decisions += p.push(rows.col(t).data(), 8, d) == PipelineStatus::kDecision;
    }
    const int c = p.classify_window(w);
    const long after = digitus::testing::allocations();
    // The counter works: one allocation is seen.
    digitus::testing::allocate_once();
    const long probed = digitus::testing::allocations() - after;
    INFO(name);
    CHECK(decisions > 0);
    CHECK(c >= 0);
    if (!digitus::testing::allocation_counting_available()) {
      WARN("allocation counting is off under AddressSanitizer: only the pipeline runs");
      continue;
    }
    CHECK(after - before == 0);
    CHECK(probed == 1);
  }
}
