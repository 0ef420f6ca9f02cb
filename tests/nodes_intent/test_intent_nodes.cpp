// Node logic of digitus-emg-source and digitus-intent over the in-process fake bus.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>

#include "fake_bus.hpp"
#include "digitus/common/error.hpp"
#include "digitus/intent/synthetic.hpp"
#include "digitus/intent/training.hpp"
#include "digitus/node/emg_source.hpp"
#include "digitus/node/intent_node.hpp"

namespace bus = digitus::bus;
namespace di = digitus::intent;
using digitus::node::EmgSource;
using digitus::node::EmgSourceConfig;
using digitus::node::FrameStatus;
using digitus::node::IntentNode;
using digitus::node::IntentNodeConfig;

namespace {
bus::ParticipantConfig fake(int domain) { return digitus::test::fake_bus_config(domain); }

// A recording whose values encode (row, channel): v = row * 10 + channel.
di::Recording ramp_recording(int rows, int channels) {
  di::Recording r;
  r.source = "ramp";
  r.time_ms = Eigen::VectorXd::LinSpaced(rows, 0.0, rows - 1.0);
  r.samples.resize(rows, channels);
  r.labels = Eigen::VectorXi::Constant(rows, 2);
  for (int i = 0; i < rows; ++i)
    for (int c = 0; c < channels; ++c) r.samples(i, c) = i * 10.0 + c;
  return r;
}

di::IntentModel synthetic_lda() {
  di::SyntheticEmgConfig s;
  s.seed = 7;
  di::SyntheticEmg gen(s);
  std::vector<std::pair<int, Eigen::Index>> script;
  for (int rep = 0; rep < 2; ++rep)
    for (int label = 1; label <= 6; ++label) script.emplace_back(label, 1500);
  di::TrainOptions opt;
  opt.classifier = "lda";
  return di::train_model({gen.recording(script)}, opt);
}
}  // namespace

TEST_CASE("gesture script: parsed into samples, bad entries named", "[nodes_intent]") {
  const auto s = digitus::node::parse_gesture_script("1:0.5,3:2", 1000.0, 6);
  REQUIRE(s.size() == 2);
  CHECK(s[0] == std::make_pair(1, Eigen::Index{500}));
  CHECK(s[1] == std::make_pair(3, Eigen::Index{2000}));
  CHECK_THROWS_WITH(digitus::node::parse_gesture_script("1:0.5,9:1", 1000.0, 6),
                    Catch::Contains("entry 2 '9:1'") && Catch::Contains("1..6"));
  CHECK_THROWS_WITH(digitus::node::parse_gesture_script("1-2", 1000.0, 6),
                    Catch::Contains("label:seconds"));
  CHECK_THROWS_WITH(digitus::node::parse_gesture_script("2:x", 1000.0, 6),
                    Catch::Contains("entry 1"));
  CHECK_THROWS_WITH(digitus::node::parse_gesture_script("2:-1", 1000.0, 6),
                    Catch::Contains("> 0 s"));
}

TEST_CASE("emg source: frames are channel-major copies of the recording rows", "[nodes_intent]") {
  bus::Participant p(fake(190));
  EmgSourceConfig cfg;
  cfg.frame_samples = 4;
  cfg.loop = true;
  EmgSource src(p, ramp_recording(10, 3), cfg);
  CHECK(src.rate_hz() == Approx(1000.0));  // 1 ms time stamps
  bus::EmgFrame f;
  // 10 rows in frames of 4, looping: rows 0-3, 4-7, 8,9,0,1.
  const int expect_rows[3][4] = {{0, 1, 2, 3}, {4, 5, 6, 7}, {8, 9, 0, 1}};
  for (int k = 0; k < 3; ++k) {
    REQUIRE(src.next_frame(f, 1000u + k));
    CHECK(f.seq == static_cast<std::uint64_t>(k + 1));
    CHECK(f.stamp_ns == 1000u + k);
    CHECK(f.channels == 3);
    CHECK(f.samples == 4);
    CHECK(f.data.size == 12);
    for (int s = 0; s < 4; ++s)
      for (int c = 0; c < 3; ++c)
        CHECK(f.data[static_cast<std::size_t>(c * 4 + s)] ==
              static_cast<float>(expect_rows[k][s] * 10 + c));
  }
}

TEST_CASE("emg source: NodeStatus names the node, the frame and the label", "[nodes_intent]") {
  bus::Participant p(fake(192));
  EmgSourceConfig cfg;
  cfg.frame_samples = 4;
  EmgSource src(p, ramp_recording(10, 3), cfg);
  CHECK(src.make_status().mode == bus::NodeStatus::kInit);  // nothing sent yet
  bus::EmgFrame f;
  REQUIRE(src.next_frame(f, 1));
  REQUIRE(src.next_frame(f, 2));
  const bus::NodeStatus st = src.make_status();
  CHECK(st.node.view() == "emg_source");
  CHECK(st.mode == bus::NodeStatus::kRunning);
  CHECK_THAT(std::string(st.text.view()), Catch::StartsWith("frame 2, label "));
  CHECK(st.deadline_misses == 0);
}

TEST_CASE("emg source: a non-looping recording ends with a short, compact frame",
          "[nodes_intent]") {
  bus::Participant p(fake(191));
  EmgSourceConfig cfg;
  cfg.frame_samples = 4;
  cfg.loop = false;
  EmgSource src(p, ramp_recording(6, 2), cfg);
  bus::EmgFrame f;
  REQUIRE(src.next_frame(f, 1));
  REQUIRE(src.next_frame(f, 2));
  CHECK(f.samples == 2);
  CHECK(f.data.size == 4);
  // rows 4, 5: channel 0 then channel 1
  CHECK(f.data[0] == 40.0F);
  CHECK(f.data[1] == 50.0F);
  CHECK(f.data[2] == 41.0F);
  CHECK(f.data[3] == 51.0F);
  CHECK_FALSE(src.next_frame(f, 3));
}

TEST_CASE("emg source: bad settings are refused with the field", "[nodes_intent]") {
  EmgSourceConfig cfg;
  cfg.frame_samples = 65;
  CHECK_THROWS_WITH(cfg.validate(), Catch::Contains("frame_samples") && Catch::Contains("1..64"));
  cfg = {};
  cfg.channels = 9;
  CHECK_THROWS_WITH(cfg.validate(), Catch::Contains("channels"));
  cfg = {};
  cfg.file = "x";
  cfg.format = "wav";
  CHECK_THROWS_WITH(cfg.validate(), Catch::Contains("uci, csv"));
}

TEST_CASE("intent node: one GraspIntent per window, grasp from the map, stamp of the last sample",
          "[nodes_intent]") {
  bus::Participant p(fake(192));
  bus::ReaderOptions<bus::GraspIntent> ro;
  ro.queue_depth = 256;
  bus::Reader<bus::GraspIntent> intents(p, ro);
  IntentNodeConfig cfg;
  cfg.classifier = "lda";
  cfg.strength = 20;
  IntentNode node(p, synthetic_lda(), di::GraspMap::uci_default(), cfg);
  CHECK(node.source() == "intent-lda-s20");

  // 1.2 s of "fist" (label 2, grasp power) from another seed, as the source would send it.
  di::SyntheticEmgConfig s;
  s.seed = 99;
  di::SyntheticEmg gen(s);
  const auto rec = gen.recording({{2, 1200}});
  EmgSourceConfig sc;
  sc.frame_samples = 7;  // does not divide the 50-sample increment: stamps need the offset
  sc.loop = false;
  bus::Participant q(fake(192));
  EmgSource src(q, rec, sc);
  bus::EmgFrame f;
  std::vector<std::uint64_t> frame_stamp;
  while (src.next_frame(f, 1'000'000'000ULL + 7'000'000ULL * frame_stamp.size())) {
    frame_stamp.push_back(f.stamp_ns);
    REQUIRE(node.on_frame(f) == FrameStatus::kOk);
  }
  // Windows of 200 samples every 50: floor((1200 - 200) / 50) + 1 = 21.
  const int windows = (1200 - 200) / 50 + 1;
  CHECK(node.counters().windows == static_cast<std::uint64_t>(windows));
  bus::GraspIntent g;
  int n = 0, power = 0;
  while (intents.take(g)) {
    // Window n ends at sample 199 + 50 n; that sample sits in frame i / 7 at position i % 7,
    // and the frame stamp is its last sample's time (1 ms per sample at 1 kHz). The last
    // frame is short: 1200 = 171 * 7 + 3.
    const int i = 199 + 50 * n;
    const int frame_len = std::min(7, 1200 - 7 * (i / 7));
    const std::uint64_t expect = frame_stamp[static_cast<std::size_t>(i / 7)] -
                                 static_cast<std::uint64_t>(frame_len - 1 - i % 7) * 1'000'000ULL;
    CHECK(g.stamp_ns == expect);
    CHECK(g.seq == static_cast<std::uint64_t>(n + 1));
    CHECK(g.source.view() == "intent-lda-s20");
    CHECK(g.strength == 20.0F);
    CHECK(g.confidence >= 0.0F);
    CHECK(g.confidence <= 1.0F);
    if (g.grasp_id == static_cast<int>(di::Grasp::kPower)) {
      ++power;
      CHECK(g.grasp_name.view() == "power");
    }
    ++n;
  }
  CHECK(n == windows);
  CHECK(power >= windows * 9 / 10);  // separable synthetic data: nearly every window right
}

TEST_CASE(
    "intent node: a GraspIntent every window increment, also for a held or rejected "
    "decision: the topic table's deadline holds for the writer",
    "[nodes_intent]") {
  // The writer offers the table's QoS (deadline, lease, exclusive) at its strength, and a
  // reader with the table's QoS matches it.
  const bus::Qos table = bus::topic_info(bus::TypeId::kGraspIntent).qos;
  const bus::Qos offered = digitus::node::grasp_writer_qos(20);
  CHECK(offered.ownership_strength == 20);
  CHECK(offered.deadline_ns == table.deadline_ns);
  CHECK(offered.lease_ns == table.lease_ns);
  CHECK(std::string(bus::incompatible_policy(offered, table)).empty());

  // Three gestures (decisions change twice, hold in between), frames of 10 samples stamped
  // 10 ms apart (1 kHz). First pass without rejection: the confidences of every window.
  di::SyntheticEmgConfig s;
  s.seed = 5;
  di::SyntheticEmg gen(s);
  const auto rec = gen.recording({{2, 700}, {1, 700}, {4, 700}});
  auto play = [&](IntentNodeConfig cfg, int domain, std::vector<bus::GraspIntent>& out) {
    bus::Participant p(fake(domain));
    bus::ReaderOptions<bus::GraspIntent> ro;
    ro.queue_depth = 256;
    bus::Reader<bus::GraspIntent> intents(p, ro);
    IntentNode node(p, synthetic_lda(), di::GraspMap::uci_default(), cfg);
    EmgSourceConfig sc;
    sc.frame_samples = 10;
    sc.loop = false;
    EmgSource src(p, rec, sc);
    bus::EmgFrame f;
    std::uint64_t t = 1'000'000'000ULL;
    while (src.next_frame(f, t)) {
      REQUIRE(node.on_frame(f) == FrameStatus::kOk);
      t += 10'000'000ULL;
    }
    bus::GraspIntent g;
    while (intents.take(g)) out.push_back(g);
    return node.counters();
  };
  std::vector<bus::GraspIntent> all;
  const auto c0 = play(IntentNodeConfig{}, 195, all);
  const int windows = (2100 - 200) / 50 + 1;
  REQUIRE(all.size() == static_cast<std::size_t>(windows));
  std::vector<float> conf;
  for (const auto& g : all) conf.push_back(g.confidence);
  std::sort(conf.begin(), conf.end());
  REQUIRE(conf.front() < conf.back());  // else no threshold rejects some windows and not all
  CHECK(c0.rejected == 0);

  // Second pass: reject the windows below the median confidence (but not the first one).
  IntentNodeConfig cfg;
  cfg.pipeline.reject_below = std::min<double>(conf[conf.size() / 2], all.front().confidence);
  if (!(cfg.pipeline.reject_below > conf.front())) cfg.pipeline.reject_below = conf.back();
  std::vector<bus::GraspIntent> held;
  const auto c1 = play(cfg, 196, held);
  INFO("reject_below " << cfg.pipeline.reject_below << ", rejected " << c1.rejected);
  REQUIRE(c1.rejected > 0);
  REQUIRE(held.size() >= 2);
  // Every window after the first decision published: stamps exactly one increment apart,
  // well inside the offered deadline.
  CHECK(held.size() == static_cast<std::size_t>(windows) -
                           (held.front().stamp_ns - all.front().stamp_ns) / 50'000'000ULL);
  for (std::size_t i = 1; i < held.size(); ++i) {
    INFO("intent " << i);
    CHECK(held[i].stamp_ns - held[i - 1].stamp_ns == 50'000'000ULL);
  }
  CHECK(3 * 50 * bus::kMs <= table.deadline_ns);
}

TEST_CASE("intent node: bad frames are dropped and counted, nothing published", "[nodes_intent]") {
  bus::Participant p(fake(193));
  bus::ReaderOptions<bus::GraspIntent> ro;
  ro.queue_depth = 64;
  bus::Reader<bus::GraspIntent> intents(p, ro);
  IntentNode node(p, synthetic_lda(), di::GraspMap::uci_default(), IntentNodeConfig{});
  bus::EmgFrame f;
  f.seq = 1;
  f.channels = 7;  // the model has 8
  f.samples = 2;
  f.sample_rate_hz = 1000.0F;
  f.data.size = 14;
  CHECK(node.on_frame(f) == FrameStatus::kBadFrame);
  f.seq = 2;
  f.channels = 8;
  f.data.size = 15;  // not channels x samples
  CHECK(node.on_frame(f) == FrameStatus::kBadFrame);
  f.seq = 3;
  f.data.size = 16;
  f.data[3] = std::numeric_limits<float>::quiet_NaN();
  CHECK(node.on_frame(f) == FrameStatus::kBadSamples);
  CHECK(node.counters().bad_frames == 2);
  CHECK(node.counters().bad_samples == 1);
  bus::GraspIntent g;
  CHECK_FALSE(intents.take(g));
}

TEST_CASE("intent node: a model of another classifier is refused", "[nodes_intent]") {
  bus::Participant p(fake(194));
  IntentNodeConfig cfg;
  cfg.classifier = "svm";
  CHECK_THROWS_WITH(IntentNode(p, synthetic_lda(), di::GraspMap::uci_default(), cfg),
                    Catch::Contains("--classifier svm") && Catch::Contains("'lda'"));
  cfg.classifier = "";
  cfg.strength = -1;
  CHECK_THROWS_WITH(IntentNode(p, synthetic_lda(), di::GraspMap::uci_default(), cfg),
                    Catch::Contains("strength"));
}

TEST_CASE("node configs: YAML fields read, unknown fields and wrong types named",
          "[nodes_intent]") {
  const std::string dir = DIGITUS_BINARY_DIR;
  const std::string good = dir + "/nodes_intent_cfg_good.yaml";
  { std::ofstream(good) << "strength: 33\nsource: backup\nreject_below: 0.6\nvote_window: 3\n"; }
  const auto c = digitus::node::load_intent_node_config(good);
  CHECK(c.strength == 33);
  CHECK(c.source == "backup");
  CHECK(c.pipeline.reject_below == 0.6);
  CHECK(c.pipeline.vote_window == 3);
  CHECK(digitus::node::load_intent_node_config("").strength == IntentNodeConfig{}.strength);
  const std::string bad = dir + "/nodes_intent_cfg_bad.yaml";
  { std::ofstream(bad) << "strength: 3\nstrenght: 4\n"; }
  CHECK_THROWS_WITH(digitus::node::load_intent_node_config(bad),
                    Catch::Contains(":2: unknown field 'strenght'") && Catch::Contains("allowed"));
  const std::string wrong = dir + "/nodes_intent_cfg_wrong.yaml";
  { std::ofstream(wrong) << "frame_samples: ten\n"; }
  CHECK_THROWS_WITH(digitus::node::load_emg_source_config(wrong),
                    Catch::Contains(":1: field 'frame_samples'"));
  const auto e = digitus::node::load_emg_source_config("");
  CHECK(digitus::node::to_yaml(e).find("frame_samples: 10") != std::string::npos);
}
