#include <catch2/catch.hpp>

#include <cstdio>
#include <fstream>

#include "digitus/common/error.hpp"
#include "digitus/intent/model_file.hpp"
#include "synthetic_data.hpp"

using namespace digitus::intent;
using Catch::Matchers::Contains;

namespace {
IntentModel small_model() {
  TrainOptions opt;
  opt.classifier = "lda";
  return train_model({testing::synthetic_recording(3, 1, 600)}, opt);
}
}  // namespace

TEST_CASE("model file records window, features, channels, normalisation, classes", "[model]") {
  const auto m = small_model();
  const auto j = to_json(m);
  CHECK(j["format"] == "digitus.intent");
  CHECK(j["version"] == 1);
  CHECK(j["channels"] == 8);
  CHECK(j["window"]["length"] == 200);
  CHECK(j["window"]["increment"] == 50);
  CHECK(j["features"]["set"] == "htd");
  CHECK(j["features"]["names"].size() == 32);
  CHECK(j["normalisation"]["channel_scale"].size() == 8);
  CHECK(j["classes"] == std::vector<int>{1, 2, 3, 4, 5, 6});
  const auto back = intent_model_from_json(j, "x.json");
  CHECK(to_json(back).dump() == j.dump());
}

TEST_CASE("a model for other features, channels or window is refused", "[model]") {
  const auto m = small_model();
  CHECK_THROWS_WITH(m.check_compatible("tdar", 8), Contains("htd") && Contains("tdar"));
  CHECK_THROWS_WITH(m.check_compatible("htd", 6), Contains("8 channels"));
  WindowConfig w;
  w.length = 100;
  CHECK_THROWS_WITH(m.check_compatible("htd", 8, &w), Contains("200/50"));
  CHECK_NOTHROW(m.check_compatible("htd", 8));
}

TEST_CASE("corrupt model files give errors naming the file and field", "[model]") {
  auto j = to_json(small_model());
  SECTION("version") {
    j["version"] = 2;
    CHECK_THROWS_WITH(intent_model_from_json(j, "m.json"),
                      Contains("m.json") && Contains("version 2"));
  }
  SECTION("feature set changed under the weights") {
    j["features"]["set"] = "tdar";
    CHECK_THROWS_AS(intent_model_from_json(j, "m.json"), digitus::ModelError);
  }
  SECTION("missing classifier") {
    j.erase("classifier");
    CHECK_THROWS_WITH(intent_model_from_json(j, "m.json"), Contains("\"classifier\""));
  }
  SECTION("wrong type") {
    j["channels"] = "eight";
    CHECK_THROWS_WITH(intent_model_from_json(j, "m.json"), Contains("m.json"));
  }
  SECTION("not JSON on disk") {
    const std::string path = "test_intent_bad_model.json";
    std::ofstream(path) << "{ not json";
    CHECK_THROWS_AS(load_intent_model(path), digitus::FileError);
    std::remove(path.c_str());
  }
}
