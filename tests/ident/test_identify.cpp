// The method comparison (identify_all), its JSON report and model file, on simulated data and
// on a real DC-motor recording that nobody here simulated.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>

#include "digitus/controller/carima.hpp"
#include "digitus/ident/identify.hpp"
#include "helpers.hpp"

using namespace digitus::ident;
using digitus::ident::test::diff_eq;
using digitus::ident::test::rbs;
using digitus::ident::test::white;

namespace {

// Type-1 plant: increments follow A dy = B u (poles 0.8, 0.5), position measured with noise.
Dataset finger_log(unsigned seed, Eigen::Index n) {
  const Eigen::VectorXd u = 20.0 * rbs(n, seed, 6);
  const Eigen::VectorXd dy = diff_eq({1.0, -1.3, 0.4}, {0.006, 0.004}, 1, u);
  Dataset d;
  d.ts = 0.01;
  d.u = u;
  d.y.resize(n);
  double p = 10.0;
  for (Eigen::Index k = 0; k < n; ++k) {
    d.y[k] = p;
    p += dy[k];
  }
  d.y += white(n, seed + 100, 0.01);
  d.name = "sim" + std::to_string(seed);
  return d;
}

}  // namespace

TEST_CASE("identify_all compares the methods on an integrating plant and writes the model",
          "[identify]") {
  const Dataset id = finger_log(1, 3000), val = finger_log(2, 1500);
  Options o;
  o.integrating = true;
  o.methods = {"arx", "iv", "oe", "pem", "n4sid"};
  const Report r = identify_all(id, val, o);
  REQUIRE(r.models.size() == 5);
  for (const auto& m : r.models) {
    INFO(m.method);
    CHECK(m.fit_val > 90.0);
    CHECK(m.fit_val_position > 90.0);
    // Increments model: DC gain 0.01 / (1 - 1.3 + 0.4) = 0.1 deg per sample per %.
    CHECK(m.dc_gain == Approx(0.1).epsilon(0.1));
  }
  const auto model = r.model();
  CHECK(model.integrating);
  CHECK(model.nk == 1);
  CHECK(model.source.at("method") == r.models[r.selected].method);
  // The model file the GPC loads round-trips.
  const std::string path = std::string(DIGITUS_BINARY_DIR) + "/test_ident_model.json";
  digitus::controller::save_model(model, path);
  const auto back = digitus::controller::load_model(path);
  CHECK(back.a.isApprox(model.a));
  CHECK(back.b.isApprox(model.b));
  CHECK(back.integrating);
  // Report JSON carries the keys of the issue.
  const auto j = to_json(r);
  for (const auto& m : j.at("models")) {
    for (const char* k : {"method", "A", "B", "nk", "fit_id", "fit_val", "fit_val_position",
                          "poles", "dc_gain", "residual_whiteness_ok"}) {
      CHECK(m.contains(k));
    }
  }
  const std::string t = table(r);
  CHECK(t.find("n4sid") != std::string::npos);
}

TEST_CASE("identify_all with order search uses the searched structure", "[identify][search]") {
  const Eigen::VectorXd u = rbs(3000, 5, 3), uv = rbs(1500, 6, 3);
  const std::vector<double> a{1.0, -1.3, 0.42}, b{0.8, 0.4};
  Eigen::VectorXd v = white(3000, 7, 0.05), vv = white(1500, 8, 0.05);
  Dataset id, val;
  id.u = u;
  id.y = diff_eq(a, b, 1, u, &v);
  val.u = uv;
  val.y = diff_eq(a, b, 1, uv, &vv);
  Options o;
  o.search = true;
  o.methods = {"arx"};
  const Report r = identify_all(id, val, o);
  REQUIRE(r.has_search);
  CHECK(r.search.best.na == 2);
  CHECK(r.models[0].estimate.a.size() == 3);
  CHECK(to_json(r).contains("order_search"));
}

TEST_CASE("options are validated with the field named", "[identify]") {
  Options o;
  o.methods = {"arx", "foo"};
  CHECK_THROWS_WITH(o.validate(), Catch::Matchers::Contains("foo"));
  o.methods = {"arx"};
  o.structure.nk = 0;
  CHECK_THROWS_WITH(o.validate(), Catch::Matchers::Contains("nk"));
}

TEST_CASE("real DC motor recording: all four methods identify the speed plant",
          "[identify][real]") {
  const std::string path = test::dcmotor_recording_or_skip();
  if (path.empty()) return;
  const Dataset all = read_csv(path);
  CHECK(all.ts == Approx(0.02).epsilon(1e-6));
  const auto [id, val] = split(all, 2.0 / 3.0);
  Options o;
  o.input_unit = "V";
  o.output_unit = "deg/s";
  o.structure = Structure{2, 2, 1};
  const Report r = identify_all(id, val, o);
  std::cout << table(r);
  REQUIRE(r.models.size() == 4);
  for (const auto& m : r.models) {
    INFO(m.method);
    // A DC motor's speed is a stable low-pass of the voltage: stable poles, positive gain,
    // and a model that explains most of the validation output.
    CHECK(digitus::controller::is_stable(m.estimate.a));
    CHECK(m.dc_gain > 0.0);
    CHECK(m.fit_val > 60.0);
  }
  CHECK_NOTHROW(r.model().validate(true));
}
