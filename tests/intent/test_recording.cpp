#include <catch2/catch.hpp>

#include <cstdio>
#include <fstream>

#include "digitus/common/error.hpp"
#include "digitus/intent/recording.hpp"

using namespace digitus::intent;
using Catch::Matchers::Contains;

namespace {
const char* kHeader =
    "time\tchannel1\tchannel2\tchannel3\tchannel4\tchannel5\tchannel6\tchannel7\tchannel8\tclass\n";
std::string write(const std::string& name, const std::string& body) {
  std::ofstream(name) << body;
  return name;
}
}  // namespace

TEST_CASE("UCI files are read with time, eight channels and class", "[recording]") {
  const auto p = write("test_rec_ok.txt", std::string(kHeader) +
                                              "1\t1e-05\t-2e-05\t0\t0\t0\t0\t0\t0\t0\n"
                                              "2\t3e-05\t0\t0\t0\t0\t0\t0\t1e-05\t1\n"
                                              "4\t3e-05\t0\t0\t0\t0\t0\t0\t1e-05\t1\n");
  const auto r = read_uci_emg(p);
  std::remove(p.c_str());
  REQUIRE(r.rows() == 3);
  CHECK(r.channels() == 8);
  CHECK(r.samples(0, 1) == Approx(-2e-5));
  CHECK(r.samples(1, 7) == Approx(1e-5));
  CHECK(r.labels[1] == 1);
  CHECK(distinct_labels(r) == std::vector<int>{1});
  const auto t = timing_stats(r);
  CHECK(t.max_dt_ms == 2.0);
}

TEST_CASE("bad UCI input gives errors with file and line", "[recording]") {
  SECTION("truncated line") {
    const auto p = write("test_rec_trunc.txt", std::string(kHeader) + "1\t0\t0\t0\n");
    CHECK_THROWS_WITH(read_uci_emg(p), Contains("test_rec_trunc.txt:2") && Contains("truncated"));
    std::remove(p.c_str());
  }
  SECTION("NaN") {
    const auto p =
        write("test_rec_nan.txt", std::string(kHeader) + "1\t0\tnan\t0\t0\t0\t0\t0\t0\t1\n");
    CHECK_THROWS_WITH(read_uci_emg(p), Contains(":2") && Contains("channel2"));
    std::remove(p.c_str());
  }
  SECTION("unknown class label") {
    const auto p =
        write("test_rec_label.txt", std::string(kHeader) + "1\t0\t0\t0\t0\t0\t0\t0\t0\t9\n");
    CHECK_THROWS_WITH(read_uci_emg(p), Contains("class label 9"));
    std::remove(p.c_str());
  }
  SECTION("wrong channel count") {
    const auto p = write("test_rec_ch.txt", "time\tchannel1\tchannel2\tclass\n1\t0\t0\t1\n");
    CHECK_THROWS_WITH(read_uci_emg(p), Contains("header has 4 columns"));
    std::remove(p.c_str());
  }
  SECTION("missing file") { CHECK_THROWS_AS(read_uci_emg("no/such/file.txt"), digitus::FileError); }
}

TEST_CASE("CSV round trip", "[recording]") {
  Recording r;
  r.samples = Eigen::MatrixXd::Random(5, 3);
  r.labels = Eigen::VectorXi::Constant(5, 2);
  r.time_ms = Eigen::VectorXd::LinSpaced(5, 0, 4);
  write_emg_csv(r, "test_rec.csv");
  const auto back = read_emg_csv("test_rec.csv", 3);
  std::remove("test_rec.csv");
  CHECK(back.samples.isApprox(r.samples, 1e-15));
  CHECK(back.labels == r.labels);
  CHECK_THROWS_AS(read_recording("x", "edf"), digitus::ConfigError);
}
