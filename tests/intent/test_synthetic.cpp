#include <catch2/catch.hpp>

#include "digitus/common/error.hpp"
#include "digitus/intent/features.hpp"
#include "digitus/intent/synthetic.hpp"

using namespace digitus::intent;

TEST_CASE("synthetic EMG is reproducible with a seed", "[synthetic]") {
  SyntheticEmgConfig cfg;
  cfg.seed = 4;
  SyntheticEmg a(cfg), b(cfg);
  const auto ra = a.recording({{2, 300}, {1, 100}});
  const auto rb = b.recording({{2, 300}, {1, 100}});
  CHECK(ra.samples == rb.samples);
  cfg.seed = 5;
  SyntheticEmg c(cfg);
  CHECK_FALSE(c.recording({{2, 300}, {1, 100}}).samples == ra.samples);
  CHECK(ra.labels[299] == 2);
  CHECK(ra.labels[300] == 1);
}

TEST_CASE("channel RMS follows the class pattern and rest is quiet", "[synthetic]") {
  SyntheticEmgConfig cfg;
  cfg.amplitude_variability = 0.0;
  cfg.noise_rms = 0.0;
  SyntheticEmg gen(cfg);
  for (int label = 1; label <= cfg.classes; ++label) {
    Eigen::MatrixXd x(20000, 8);
    gen.generate(label, x.rows(), x);
    const Eigen::VectorXd p = gen.pattern(label);
    for (int c = 0; c < 8; ++c) {
      // Unit-variance carrier times the pattern, times the (1 + 0.1 sin) tremor: RMS factor
      // sqrt(1 + 0.005).
      CHECK(rms(x.col(c)) == Approx(p[c] * std::sqrt(1.005)).epsilon(0.05));
    }
  }
  CHECK(gen.pattern(1).maxCoeff() < 0.1 * gen.pattern(2).maxCoeff());
}

TEST_CASE("an electrode shift of one channel rotates the patterns", "[synthetic]") {
  SyntheticEmgConfig a, b;
  b.electrode_shift = 1.0;
  const SyntheticEmg ga(a), gb(b);
  for (int label = 2; label <= a.classes; ++label) {
    const Eigen::VectorXd pa = ga.pattern(label), pb = gb.pattern(label);
    for (int c = 0; c < 8; ++c) CHECK(pb[(c + 1) % 8] == Approx(pa[c]));
  }
  SyntheticEmgConfig bad;
  bad.channels = 1;
  CHECK_THROWS_AS(SyntheticEmg(bad), digitus::ConfigError);
}
