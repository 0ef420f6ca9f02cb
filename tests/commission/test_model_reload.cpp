// digitus-finger's model reload (docs/finger-node.md "Model reload") and standing aside for
// another command owner, over the in-process fake bus: a good model is swapped in bumplessly
// at a step boundary; a bad or unstable one is refused and the old law keeps running.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "digitus/finger/finger_node.hpp"
#include "digitus/finger/model_reload.hpp"

using namespace digitus;
using Clock = bus::Trigger::Clock;

namespace {
constexpr double kTs = 0.01;
int g_domain = 225;  // fake domains of this file (in-process fake vendor)

bus::ParticipantConfig fake_config() {
  bus::ParticipantConfig c;
  c.vendor = bus::Vendor::kFake;
  c.domain_id = g_domain++;
  return c;
}

std::string temp_path(const std::string& name) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("digitus-reload-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

void write_file(const std::string& path, const std::string& text) {
  // Write beside and rename: the node never reads half a file (as digitus-commission's
  // save_model does not guarantee, the test does it the safe way a user should).
  const std::string tmp = path + ".tmp";
  std::ofstream(tmp) << text;
  std::filesystem::rename(tmp, path);
}

struct Harness {
  bus::Participant p{fake_config()};
  bus::Writer<bus::FingerState> state{p};
  bus::Writer<bus::TrajectoryWindow> window{p};
  bus::Writer<bus::MotorCommand> other{p};
  bus::Reader<bus::MotorCommand> commands{p, [] {
                                            bus::ReaderOptions<bus::MotorCommand> o;
                                            o.queue_depth = 256;
                                            return o;
                                          }()};
  // One tick of finger 1 at position y, set point ramp; returns our commands of that tick.
  std::vector<bus::MotorCommand> tick(finger::FingerNode& node, std::uint64_t k, double y,
                                      double applied) {
    bus::TrajectoryWindow w;
    w.finger = 1;
    w.tick = k;
    w.dt = kTs;
    for (int i = 0; i < 21; ++i)
      (void)w.setpoints_deg.push_back(10.0 + 0.5 * static_cast<double>(k + i));
    REQUIRE(window.write(w) == bus::WriteStatus::kOk);
    bus::FingerState s;
    s.finger = 1;
    s.tick = k;
    s.position_deg = y;
    s.applied_duty_pct = applied;
    REQUIRE(state.write(s) == bus::WriteStatus::kOk);
    (void)node.spin_once(Clock::now() + std::chrono::milliseconds(100));
    std::vector<bus::MotorCommand> out;
    bus::MotorCommand c;
    while (commands.take(c))
      if (c.controller_id == 1) out.push_back(c);
    return out;
  }
};

finger::FingerNodeConfig config() {
  finger::FingerNodeConfig c;
  c.fingers = {1};
  c.channel.ts = kTs;
  c.kind = controller::ControllerKind::kGpcPreview;
  return c;
}

std::string model_text(const controller::CarimaModel& m) { return controller::to_json(m).dump(2); }

void window_of(std::uint64_t k, std::vector<double>& w) {
  for (int i = 0; i < 21; ++i)
    w[static_cast<std::size_t>(i)] = 10.0 + 0.5 * static_cast<double>(k + i);
}

// One tick through the node, and the reference law `ref` (an independent instance of the
// model the node should run) stepped on the same window: the node's command must equal it.
// Returns that duty.
template <class Law>
double step_like(Harness& h, finger::FingerNode& node, std::uint64_t k, double y, double applied,
                 Law& ref) {
  const auto c = h.tick(node, k, y, applied);
  REQUIRE(c.size() == 1);
  std::vector<double> w(21);
  window_of(k, w);
  double u = 0;
  (void)ref.step(y, w.data(), 21, u);
  REQUIRE(c[0].duty_pct == Approx(u).margin(1e-12));
  return c[0].duty_pct;
}
}  // namespace

TEST_CASE("FNV-1a 64 matches its published test vectors", "[reload]") {
  CHECK(finger::fnv1a64("") == 0xcbf29ce484222325ULL);
  CHECK(finger::fnv1a64("a") == 0xaf63dc4c8601ec8cULL);
  CHECK(finger::fnv1a64("foobar") == 0x85944171f73967e8ULL);
}

TEST_CASE("a model unstable beyond the integrator is refused, with the pole", "[reload]") {
  controller::CarimaModel m = controller::zoh_integrator_lag(3.0, 0.03, kTs);  // A = 1 - p z^-1
  CHECK(finger::model_refusal(m, kTs).empty());
  CHECK(finger::model_refusal(m, 0.001).find("sample time") != std::string::npos);
  m.a = controller::Poly(2);
  m.a << 1.0, -1.2;  // increments with a pole at 1.2: unstable beyond the integrator
  CHECK(finger::model_refusal(m, kTs).find("unstable beyond the integrator") != std::string::npos);
  // A position model (not integrating) may carry one pole at 1: (1 - z^-1)(1 - 0.7 z^-1).
  controller::CarimaModel pos = controller::zoh_integrator_lag(3.0, 0.03, kTs);
  pos.integrating = false;
  pos.a = controller::Poly(3);
  pos.a << 1.0, -1.7, 0.7;
  CHECK(finger::model_refusal(pos, kTs).empty());
  pos.a << 1.0, -2.0, 1.0;  // a double integrator
  CHECK_FALSE(finger::model_refusal(pos, kTs).empty());
}

TEST_CASE("a changed model file is designed off the loop and swapped in bumplessly", "[reload]") {
  Harness h;
  const auto a = controller::zoh_integrator_lag(3.0, 0.03, kTs);
  auto b = controller::zoh_integrator_lag(1.5, 0.05, kTs);
  b.source = {{"method", "oe"},
              {"fit_val", 42.5},
              {"fit_val_position", 93.25},
              {"commissioned", {{"date", "2026-12-18T10:00:00Z"}}}};
  const std::string path = temp_path("good.json");
  write_file(path, model_text(a));
  finger::FingerNode node(h.p, a, config(), node::Dispatch::kThread, path);
  const auto hash_a = node.running_model().hash;
  CHECK(hash_a == finger::fnv1a64(model_text(a)));
  CHECK_FALSE(node.poll_model());  // unchanged

  // The reference laws, stepped by hand with the same inputs.
  auto ref_a = controller::make_controller(controller::ControllerKind::kGpcPreview, a);
  auto ref_b = controller::make_controller(controller::ControllerKind::kGpcPreview, b);
  std::vector<double> w(21);
  double y = 12.0, u_last = 0.0;
  ref_a->reset(y, 0.0);
  for (std::uint64_t k = 0; k < 10; ++k) {
    u_last = step_like(h, node, k, y, k == 0 ? std::nan("") : u_last, *ref_a);
    y += 0.3;
  }
  const std::string text_b = model_text(b);
  write_file(path, text_b);
  REQUIRE(node.poll_model());
  // The swap happens at the next step: the new law starts from (y, the applied duty).
  const auto c = h.tick(node, 10, y, u_last);
  REQUIRE(c.size() == 1);
  ref_b->reset(y, u_last);
  window_of(10, w);
  double u_b = 0;
  (void)ref_b->step(y, w.data(), 21, u_b);
  CHECK(c[0].duty_pct == Approx(u_b).margin(1e-12));
  // Bumpless: the first command of the new law is near the last one of the old law (a fresh
  // start from duty 0 would drop the command by the whole duty).
  CHECK(std::abs(c[0].duty_pct - u_last) < std::abs(u_last) / 2 + 1.0);
  const bus::NodeStatus st = node.make_status();
  CHECK(st.model_hash == finger::fnv1a64(text_b));
  CHECK(std::string(st.model_method.view()) == "oe");
  CHECK(st.model_fit_val == 42.5);
  CHECK(st.model_fit_val_position == 93.25);
  CHECK(std::string(st.model_date.view()) == "2026-12-18T10:00:00Z");
  CHECK(st.model_reloads == 1);
  CHECK(st.model_refusals == 0);
  CHECK(std::string(st.model_note.view()).find("reloaded") != std::string::npos);
}

TEST_CASE("a bad or unstable model file is refused and the old law keeps running", "[reload]") {
  Harness h;
  const auto a = controller::zoh_integrator_lag(3.0, 0.03, kTs);
  const std::string path = temp_path("bad.json");
  write_file(path, model_text(a));
  finger::FingerNode node(h.p, a, config(), node::Dispatch::kThread, path);
  auto ref_a = controller::make_controller(controller::ControllerKind::kGpcPreview, a);
  std::vector<double> w(21);
  const double y = 20.0;
  ref_a->reset(y, 0.0);
  std::uint64_t k = 0;
  double u_last = 0;
  const auto step_and_check = [&] {
    u_last = step_like(h, node, k, y, k == 0 ? std::nan("") : u_last, *ref_a);
    ++k;
  };
  step_and_check();
  write_file(path, "{\"format\": \"digitus.carima\", \"version\": 1, \"ts\": 0.01");  // truncated
  CHECK_FALSE(node.poll_model());
  step_and_check();
  auto unstable = a;
  unstable.a = controller::Poly(2);
  unstable.a << 1.0, -1.05;
  write_file(path, model_text(unstable));
  CHECK_FALSE(node.poll_model());
  step_and_check();
  auto other_rate = a;
  other_rate.ts = 0.001;
  write_file(path, model_text(other_rate));
  CHECK_FALSE(node.poll_model());
  step_and_check();
  const bus::NodeStatus st = node.make_status();
  CHECK(st.model_refusals == 3);
  CHECK(st.model_reloads == 0);
  CHECK(st.model_hash == finger::fnv1a64(model_text(a)));
  CHECK(std::string(st.model_note.view()).find("refused") != std::string::npos);
}

TEST_CASE("another owner's commands for a finger make its channel stand aside", "[reload]") {
  Harness h;
  const auto a = controller::zoh_integrator_lag(3.0, 0.03, kTs);
  auto cfg = config();
  cfg.stand_aside_s = 0.2;
  finger::FingerNode node(h.p, a, cfg);
  REQUIRE(h.tick(node, 0, 5.0, std::nan("")).size() == 1);
  bus::MotorCommand foreign;
  foreign.finger = 1;
  foreign.tick = 1;
  foreign.seq = 1;
  foreign.controller_id = 0xC0;
  REQUIRE(h.other.write(foreign) == bus::WriteStatus::kOk);
  CHECK(h.tick(node, 1, 5.0, 0.0).empty());  // aside: nothing from us
  CHECK(std::string(node.make_status().text.view()).find("standing aside") != std::string::npos);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the other owner went quiet
  const auto c = h.tick(node, 2, 5.0, 0.0);
  REQUIRE(c.size() == 1);  // back, restarted bumplessly from duty 0
  CHECK(node.channel(0).counters().aside == 1);
}

namespace {
bus::ModelCommand request(std::uint64_t id, const std::string& node, std::uint32_t controller_id,
                          const std::string& path) {
  bus::ModelCommand c;
  c.request_id = id;
  REQUIRE(c.node.assign(node));
  c.controller_id = controller_id;
  REQUIRE(c.model_path.assign(path));
  REQUIRE(c.source.assign("test"));
  return c;
}
}  // namespace

TEST_CASE("a system/model request is checked before its file is read", "[reload][request]") {
  const std::string good = temp_path("request-good.json");
  write_file(good, model_text(controller::zoh_integrator_lag(3.0, 0.03, kTs)));
  // Addressed by node name, or (no name) by a non-zero controller id; anything else is another
  // node's request (no answer from us).
  CHECK(finger::addressed_to(request(1, "finger_index", 0, good), "finger_index", 1));
  CHECK(finger::addressed_to(request(1, "", 1, good), "finger_index", 1));
  CHECK_FALSE(finger::addressed_to(request(1, "finger_middle", 1, good), "finger_index", 1));
  CHECK_FALSE(finger::addressed_to(request(1, "", 2, good), "finger_index", 1));
  CHECK_FALSE(finger::addressed_to(request(1, "", 0, good), "finger_index", 1));  // nobody
  // Addressed to us: refused with the reason, or accepted for loading ("").
  CHECK(finger::model_request_refusal(request(1, "finger_index", 0, good), 1).empty());
  CHECK(finger::model_request_refusal(request(1, "", 1, good), 1).empty());
  CHECK(finger::model_request_refusal(request(1, "finger_index", 7, good), 1) ==
        "controller_id 7 is not this node's (1)");
  CHECK(finger::model_request_refusal(request(1, "", 1, ""), 1) == "no model_path in the request");
  CHECK(finger::model_request_refusal(request(1, "", 1, "model.json"), 1).find("not absolute") !=
        std::string::npos);
  CHECK(finger::model_request_refusal(request(1, "", 1, good + ".missing"), 1)
            .find("does not exist") != std::string::npos);
  CHECK(finger::model_request_refusal(
            request(1, "", 1, std::filesystem::path(good).parent_path().string()), 1)
            .find("not a regular file") != std::string::npos);
}

TEST_CASE(
    "a bus command reloads a good model bumplessly and refuses a bad one, answering in "
    "NodeStatus",
    "[reload][request]") {
  Harness h;
  bus::Writer<bus::ModelCommand> sender(h.p);
  const auto a = controller::zoh_integrator_lag(3.0, 0.03, kTs);
  auto b = controller::zoh_integrator_lag(1.5, 0.05, kTs);
  b.source = {{"method", "arx"}};
  const std::string path_a = temp_path("cmd-a.json"), path_b = temp_path("cmd-b.json"),
                    path_bad = temp_path("cmd-unstable.json");
  write_file(path_a, model_text(a));
  write_file(path_b, model_text(b));
  auto unstable = a;
  unstable.a = controller::Poly(2);
  unstable.a << 1.0, -1.05;  // increments with a pole at 1.05
  write_file(path_bad, model_text(unstable));
  auto cfg = config();
  cfg.node_name = "finger_index";
  finger::FingerNode node(h.p, a, cfg, node::Dispatch::kThread, path_a);
  // Delivers one request and lets the node answer it (what run()'s model thread does).
  const auto deliver = [&](const bus::ModelCommand& c) {
    REQUIRE(sender.write(c) == bus::WriteStatus::kOk);
    int answered = 0;
    for (int i = 0; i < 100 && answered == 0; ++i) {
      answered = node.poll_model_requests();
      if (answered == 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return answered;
  };

  auto ref_a = controller::make_controller(controller::ControllerKind::kGpcPreview, a);
  auto ref_b = controller::make_controller(controller::ControllerKind::kGpcPreview, b);
  std::vector<double> w(21);
  double y = 12.0, u_last = 0.0;
  ref_a->reset(y, 0.0);
  std::uint64_t k = 0;
  for (; k < 10; ++k) {
    u_last = step_like(h, node, k, y, k == 0 ? std::nan("") : u_last, *ref_a);
    y += 0.3;
  }
  // Another node's request: not answered; ours, by controller id: accepted, model b staged.
  CHECK(deliver(request(41, "finger_middle", 0, path_b)) == 0);
  CHECK(node.make_status().command_request_id == 0);
  REQUIRE(deliver(request(42, "", 1, path_b)) == 1);
  bus::NodeStatus st = node.make_status();
  CHECK(st.command_request_id == 42);
  CHECK(st.command_result == bus::NodeStatus::kCommandAccepted);
  // Bumpless: the next step runs law b from (y, the applied duty), as a fresh design of b
  // reset there computes it.
  {
    const auto c = h.tick(node, k, y, u_last);
    REQUIRE(c.size() == 1);
    ref_b->reset(y, u_last);
    window_of(k, w);
    double u_b = 0;
    (void)ref_b->step(y, w.data(), 21, u_b);
    CHECK(c[0].duty_pct == Approx(u_b).margin(1e-12));
    CHECK(std::abs(c[0].duty_pct - u_last) < std::abs(u_last) / 2 + 1.0);
    u_last = c[0].duty_pct;
    ++k;
    y += 0.3;
  }
  st = node.make_status();
  CHECK(st.model_hash == finger::fnv1a64(model_text(b)));
  CHECK(std::string(st.model_method.view()) == "arx");
  CHECK(st.model_reloads == 1);
  // The repeated request (a sender repeating until it sees the answer) is not carried out again.
  CHECK(deliver(request(42, "", 1, path_b)) == 0);
  // Unstable: refused with the reason; law b keeps running.
  REQUIRE(deliver(request(43, "finger_index", 0, path_bad)) == 1);
  st = node.make_status();
  CHECK(st.command_request_id == 43);
  CHECK(st.command_result == bus::NodeStatus::kCommandRefused);
  CHECK(std::string(st.command_reason.view()).find("unstable beyond the integrator") !=
        std::string::npos);
  CHECK(st.model_hash == finger::fnv1a64(model_text(b)));
  // A path that does not exist: refused before reading.
  REQUIRE(deliver(request(44, "finger_index", 0, path_bad + ".missing")) == 1);
  st = node.make_status();
  CHECK(st.command_result == bus::NodeStatus::kCommandRefused);
  CHECK(std::string(st.command_reason.view()).find("does not exist") != std::string::npos);
  CHECK(st.model_refusals == 2);
  CHECK(st.model_reloads == 1);
  const auto c = h.tick(node, k, y, u_last);
  REQUIRE(c.size() == 1);
  window_of(k, w);
  double u_b = 0;
  (void)ref_b->step(y, w.data(), 21, u_b);
  CHECK(c[0].duty_pct == Approx(u_b).margin(1e-12));
}
