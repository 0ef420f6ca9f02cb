// The per-window path allocates nothing after construction: count malloc calls while
// streaming samples through IntentPipeline for every classifier.
#include <catch2/catch.hpp>

#include <atomic>
#include <cstdlib>
#include <new>

#include "digitus/intent/pipeline.hpp"
#include "synthetic_data.hpp"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocs{0};
}  // namespace

// glibc: every allocation (operator new and Eigen's aligned_malloc alike) ends in malloc.
extern "C" void* __libc_malloc(std::size_t n);
extern "C" void* malloc(std::size_t n) {
  if (g_counting) ++g_allocs;
  return __libc_malloc(n);
}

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
    g_allocs = 0;
    g_counting = true;
    for (Eigen::Index t = 0; t < rows.cols(); ++t) {
      decisions += p.push(rows.col(t).data(), 8, d) == PipelineStatus::kDecision;
    }
    const int c = p.classify_window(w);
    g_counting = false;
    INFO(name);
    CHECK(g_allocs == 0);
    // The counter works: an Eigen allocation inside the region is seen.
    g_counting = true;
    Eigen::VectorXd probe(64);
    g_counting = false;
    CHECK(g_allocs == 1);
    g_allocs = 0;
    probe.setZero();
    CHECK(decisions > 0);
    CHECK(c >= 0);
  }
}
