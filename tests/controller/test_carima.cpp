#include <catch2/catch.hpp>

#include <cstdio>
#include <fstream>

#include "digitus/common/error.hpp"
#include "digitus/controller/carima.hpp"

using namespace digitus::controller;
using Catch::Matchers::Contains;

namespace {
CarimaModel paper_like() {
  CarimaModel m;
  m.a = (Poly(2) << 1, -0.6).finished();
  m.b = (Poly(2) << 0.2, 0.1).finished();
  m.nk = 1;
  m.ts = 0.01;
  m.integrating = true;
  return m;
}
}  // namespace

TEST_CASE("position_a restores the integrator", "[carima]") {
  const auto m = paper_like();
  const Poly ap = m.position_a();
  REQUIRE(ap.size() == 3);  // the paper's "3 coefficients for A"
  CHECK(ap[0] == 1.0);
  CHECK(ap[1] == Approx(-1.6));
  CHECK(ap[2] == Approx(0.6));
  CHECK(m.dc_gain() == Approx(0.3 / 0.4));
}

TEST_CASE("model file round trip keeps every field", "[carima][file]") {
  auto m = paper_like();
  m.c = (Poly(2) << 1, -0.8).finished();
  m.source = {{"method", "arx"}};
  const std::string path = "test_carima_roundtrip.json";
  save_model(m, path);
  const auto back = load_model(path);
  std::remove(path.c_str());
  CHECK(back.a.isApprox(m.a));
  CHECK(back.b.isApprox(m.b));
  CHECK(back.c.isApprox(m.c));
  CHECK(back.nk == m.nk);
  CHECK(back.ts == m.ts);
  CHECK(back.integrating);
  CHECK(back.source["method"] == "arx");
}

TEST_CASE("invalid models give errors naming the field", "[carima]") {
  auto j = to_json(paper_like());
  SECTION("non-positive ts") {
    j["ts"] = 0.0;
    CHECK_THROWS_WITH(carima_from_json(j, "f.json"), Contains("f.json") && Contains("ts"));
  }
  SECTION("non-monic A") {
    j["A"] = {2.0, 0.5};
    CHECK_THROWS_WITH(carima_from_json(j), Contains("A[0] must be 1"));
  }
  SECTION("missing B") {
    j.erase("B");
    CHECK_THROWS_WITH(carima_from_json(j), Contains("missing field \"B\""));
  }
  SECTION("nk below one") {
    j["nk"] = 0;
    CHECK_THROWS_WITH(carima_from_json(j), Contains("\"nk\"") && Contains("must be 1..200"));
  }
  SECTION("nk above the bound (the GPC sizes its history from it)") {
    j["nk"] = 2000000000;
    CHECK_THROWS_WITH(carima_from_json(j), Contains("\"nk\"") && Contains("1..200"));
  }
  SECTION("a polynomial longer than the bound") {
    j["B"] = std::vector<double>(33, 0.1);
    CHECK_THROWS_WITH(carima_from_json(j), Contains("\"B\"") && Contains("1..32"));
  }
  SECTION("an unknown key (a misspelled 'integrating') is refused, naming the allowed ones") {
    j["integratng"] = true;
    CHECK_THROWS_WITH(carima_from_json(j, "m.json"),
                      Contains("m.json") && Contains("unknown field \"integratng\"") &&
                          Contains("integrating"));
  }
  SECTION("a unit that is not a string") {
    j["input_unit"] = 5;
    CHECK_THROWS_WITH(carima_from_json(j), Contains("input_unit"));
  }
  SECTION("wrong format tag") {
    j["format"] = "other";
    CHECK_THROWS_WITH(carima_from_json(j), Contains("format"));
  }
  SECTION("non-number coefficient") {
    j["B"] = {0.1, "x"};
    CHECK_THROWS_WITH(carima_from_json(j), Contains("B[1] is not a number"));
  }
}

TEST_CASE("stability is required only when asked", "[carima]") {
  auto m = paper_like();
  m.a = (Poly(2) << 1, -1.2).finished();  // pole at 1.2
  CHECK_NOTHROW(m.validate(false));
  CHECK_THROWS_AS(m.validate(true), digitus::ModelError);
  CHECK_THROWS_WITH(m.validate(true), Contains("outside the unit circle"));
}

TEST_CASE("missing and broken model files are FileErrors", "[carima][file]") {
  CHECK_THROWS_AS(load_model("/nonexistent/model.json"), digitus::FileError);
  const std::string path = "test_carima_broken.json";
  { std::ofstream(path) << "{ not json"; }
  CHECK_THROWS_WITH(load_model(path), Contains(path) && Contains("not valid JSON"));
  std::remove(path.c_str());
}
