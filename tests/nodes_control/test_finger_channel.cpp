// FingerChannel: alignment, safe holds and their reasons, bumpless restart. The reference is a
// second controller of the same design driven by hand with windows aligned in the test.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "digitus/finger/finger_channel.hpp"

using namespace digitus;
using finger::ChannelConfig;
using finger::FingerChannel;
using finger::HoldReason;

namespace {
constexpr double kTs = 0.01;

controller::CarimaModel model() { return controller::zoh_integrator_lag(3.0, 0.03, kTs); }

std::unique_ptr<controller::FingerController> make(controller::ControllerKind k) {
  return controller::make_controller(k, model());
}

bus::FingerState state(std::uint64_t tick, double y) {
  bus::FingerState s;
  s.finger = 1;
  s.tick = tick;
  s.position_deg = y;
  return s;
}

// A window for tick k0 whose set point for tick j is f(j).
template <class F>
bus::TrajectoryWindow window(std::uint64_t k0, int n, F f) {
  bus::TrajectoryWindow w;
  w.finger = 1;
  w.tick = k0;
  w.dt = kTs;
  for (int i = 0; i < n; ++i) (void)w.setpoints_deg.push_back(f(static_cast<double>(k0 + i)));
  return w;
}
double ramp(double j) { return std::min(100.0, 0.5 * j); }
}  // namespace

TEST_CASE("a window of the current tick drives the controller as the offline loop does",
          "[finger_channel]") {
  FingerChannel ch(1, make(controller::ControllerKind::kGpcPreview), ChannelConfig{});
  auto ref = make(controller::ControllerKind::kGpcPreview);
  ref->reset(5.0, 0.0);  // the offline loop's start: reset at the measured position, duty 0
  double y = 5.0;
  for (std::uint64_t k = 0; k < 50; ++k) {
    const auto w = window(k, 21, ramp);
    const auto r = ch.on_state(state(k, y), &w);
    std::vector<double> wr(21);
    for (int i = 0; i < 21; ++i) wr[i] = ramp(static_cast<double>(k + i));
    double u_ref = 0;
    (void)ref->step(y, wr.data(), 21, u_ref);
    REQUIRE(r.hold == HoldReason::kNone);
    REQUIRE(r.restarted == (k == 0));
    REQUIRE(r.duty == Approx(u_ref).margin(1e-12));
    y += 0.01 * u_ref;  // any plausible measured trajectory will do
  }
  CHECK(ch.counters().restarts == 1);
}

TEST_CASE("an older window is shifted by its age and its last value held past the end",
          "[finger_channel]") {
  ChannelConfig cfg;
  cfg.max_window_age = 5;
  FingerChannel ch(1, make(controller::ControllerKind::kGpcPreview), cfg);
  auto ref = make(controller::ControllerKind::kGpcPreview);
  // Window computed for tick 7, used at tick 10: age 3; it holds 21 values (ticks 7..27), the
  // controller wants ticks 10..30, so 28, 29, 30 repeat the value for tick 27.
  const auto w = window(7, 21, ramp);
  const auto r = ch.on_state(state(10, 2.0), &w);
  REQUIRE(r.hold == HoldReason::kNone);
  CHECK(r.align.age == 3);
  CHECK(r.align.has(trajectory::AlignFlag::kHeldPastEnd));
  std::vector<double> wr(21);
  for (int i = 0; i < 21; ++i) wr[i] = ramp(static_cast<double>(std::min(10 + i, 27)));
  ref->reset(2.0, 0.0);
  double u_ref = 0;
  (void)ref->step(2.0, wr.data(), 21, u_ref);
  CHECK(r.duty == Approx(u_ref).margin(1e-12));
  CHECK(ch.counters().held_past_end == 1);
}

TEST_CASE("no window, a stale or invalid window, or a bad state: safe hold with the reason",
          "[finger_channel]") {
  ChannelConfig cfg;
  cfg.max_window_age = 5;
  FingerChannel ch(1, make(controller::ControllerKind::kPid), cfg);
  CHECK(ch.hold_reason() == HoldReason::kNotStarted);

  auto r = ch.on_state(state(1, 10.0), nullptr);
  CHECK(r.hold == HoldReason::kNoWindow);
  CHECK(r.duty == 0.0);

  const auto old = window(0, 21, [](double) { return 50.0; });
  r = ch.on_state(state(6, 10.0), &old);  // age 6 > 5
  CHECK(r.hold == HoldReason::kStaleWindow);
  CHECK(r.duty == 0.0);
  CHECK(ch.hold_reason() == HoldReason::kStaleWindow);

  auto bad = window(7, 21, [](double) { return 50.0; });
  bad.setpoints_deg[3] = std::numeric_limits<double>::quiet_NaN();
  r = ch.on_state(state(7, 10.0), &bad);
  CHECK(r.hold == HoldReason::kInvalidWindow);

  auto wrong_dt = window(8, 21, [](double) { return 50.0; });
  wrong_dt.dt = 0.001;
  CHECK(ch.on_state(state(8, 10.0), &wrong_dt).hold == HoldReason::kInvalidWindow);

  const auto good = window(9, 21, [](double) { return 50.0; });
  r = ch.on_state(state(9, std::numeric_limits<double>::infinity()), &good);
  CHECK(r.hold == HoldReason::kInvalidState);

  r = ch.on_state(state(10, 10.0), &good);  // age 1: fine, the law runs (PID: closes)
  CHECK(r.hold == HoldReason::kNone);
  CHECK(r.duty > 0.0);
  CHECK(ch.counters().holds == 5);
  // A duplicate tick publishes nothing.
  CHECK(ch.on_state(state(10, 10.0), &good).skipped);
}

TEST_CASE("after a hold, or a gap of ticks, the controller restarts bumplessly from y and 0",
          "[finger_channel]") {
  for (auto kind : {controller::ControllerKind::kGpcPreview, controller::ControllerKind::kGpc,
                    controller::ControllerKind::kPid, controller::ControllerKind::kPi}) {
    ChannelConfig cfg;
    cfg.max_tick_gap = 2;
    FingerChannel ch(1, make(kind), cfg);
    double y = 0.0;
    std::uint64_t k = 0;
    for (; k < 30; ++k) {  // run on a ramp so the controller has a history
      const auto w = window(k, 21, ramp);
      const auto r = ch.on_state(state(k, y), &w);
      y += 0.02 * r.duty;
    }
    auto check_restart_matches_fresh = [&](std::uint64_t tick) {
      const auto w = window(tick, 21, ramp);
      const auto r = ch.on_state(state(tick, y), &w);
      REQUIRE(r.restarted);
      auto fresh = make(kind);
      fresh->reset(y, 0.0);
      std::vector<double> wr(21);
      for (int i = 0; i < 21; ++i) wr[i] = ramp(static_cast<double>(tick + i));
      double u_ref = 0;
      (void)fresh->step(y, wr.data(), 21, u_ref);
      CHECK(r.duty == Approx(u_ref).margin(1e-12));
    };
    // 1) a hold (no window), then the window is back
    CHECK(ch.on_state(state(k++, y), nullptr).hold == HoldReason::kNoWindow);
    check_restart_matches_fresh(k++);
    // 2) a gap of 5 ticks (> max_tick_gap) without any hold
    k += 5;
    check_restart_matches_fresh(k++);
    // 3) a gap within max_tick_gap does not restart
    k += 2;
    const auto w = window(k, 21, ramp);
    CHECK_FALSE(ch.on_state(state(k, y), &w).restarted);
  }
}

TEST_CASE("a restart starts from the duty the plant holds, as the gateway reports it",
          "[finger_channel]") {
  // After a gap the gateway rode through (the finger stayed ACTIVE), the plant still holds the
  // last duty: the law starts from it, not from 0, so u does not drop for a tick.
  for (auto kind : {controller::ControllerKind::kGpcPreview, controller::ControllerKind::kPid}) {
    INFO(controller::to_string(kind));
    FingerChannel ch(1, make(kind), ChannelConfig{});
    double y = 0.0;
    std::uint64_t k = 0;
    for (; k < 30; ++k) {
      const auto w = window(k, 21, ramp);
      y += 0.02 * ch.on_state(state(k, y), &w).duty;
    }
    k += 5;  // more than max_tick_gap (2) ticks skipped: a restart
    auto s = state(k, y);
    s.applied_duty_pct = 37.5;
    const auto w = window(k, 21, ramp);
    const auto r = ch.on_state(s, &w);
    REQUIRE(r.restarted);
    auto fresh = make(kind);
    fresh->reset(y, 37.5);
    std::vector<double> wr(21);
    for (int i = 0; i < 21; ++i) wr[i] = ramp(static_cast<double>(k + i));
    double u_ref = 0;
    (void)fresh->step(y, wr.data(), 21, u_ref);
    CHECK(r.duty == Approx(u_ref).margin(1e-12));
    auto from_zero = make(kind);  // the old rule, so that the check can tell them apart
    from_zero->reset(y, 0.0);
    double u_zero = 0;
    (void)from_zero->step(y, wr.data(), 21, u_zero);
    CHECK(std::abs(u_ref - u_zero) > 1.0);
  }
}

TEST_CASE("a state timeout is reported, and a state within max_tick_gap continues the law",
          "[finger_channel]") {
  // A machine stall that delays the plant's states past the timeout and skips a tick: the
  // channel says so (kNoState, counted) but neither commands nor restarts; the next state
  // steps the same law as a channel that never timed out (bit for bit).
  ChannelConfig cfg;
  cfg.max_tick_gap = 2;
  FingerChannel timed_out(1, make(controller::ControllerKind::kGpcPreview), cfg);
  FingerChannel steady(1, make(controller::ControllerKind::kGpcPreview), cfg);
  double y = 0.0;
  std::uint64_t k = 0;
  for (; k < 30; ++k) {
    const auto w = window(k, 21, ramp);
    const auto a = timed_out.on_state(state(k, y), &w);
    REQUIRE(steady.on_state(state(k, y), &w).duty == a.duty);
    y += 0.02 * a.duty;
  }
  timed_out.on_state_timeout();
  CHECK(timed_out.hold_reason() == HoldReason::kNoState);
  CHECK(timed_out.counters().state_timeouts == 1);
  CHECK(timed_out.counters().holds == 0);
  ++k;  // tick 30 skipped by the plant
  const auto w = window(k, 21, ramp);
  const auto a = timed_out.on_state(state(k, y), &w);
  const auto b = steady.on_state(state(k, y), &w);
  CHECK_FALSE(a.restarted);
  CHECK(a.hold == HoldReason::kNone);
  CHECK(timed_out.hold_reason() == HoldReason::kNone);
  CHECK(a.duty == b.duty);
  CHECK(a.duty > 1.0);  // the ramp's duty, not a restart from 0
  CHECK(timed_out.counters().restarts == steady.counters().restarts);
}

TEST_CASE("the duty the gateway applied is fed back - an unchanged one changes nothing",
          "[finger_channel]") {
  FingerChannel ch(1, make(controller::ControllerKind::kGpcPreview), ChannelConfig{});
  auto plain = make(controller::ControllerKind::kGpcPreview);     // never told
  auto informed = make(controller::ControllerKind::kGpcPreview);  // told by hand, as the doc says
  plain->reset(5.0, 0.0);
  informed->reset(5.0, 0.0);
  double y = 5.0, last = 0.0, u_plain = 0.0, u_informed = 0.0;
  int corrected = 0;
  for (std::uint64_t k = 0; k < 60; ++k) {
    const auto w = window(k, 21, ramp);
    std::vector<double> wr(21);
    for (int i = 0; i < 21; ++i) wr[i] = ramp(static_cast<double>(k + i));
    auto s = state(k, y);
    // From tick 21 to 30 the gateway rate-limits us to half of each command; else as sent.
    const bool limited = k >= 21 && k <= 30;
    s.applied_duty_pct = limited ? 0.5 * last : last;
    if (k > 0 && limited) informed->set_applied_input(s.applied_duty_pct);
    const auto r = ch.on_state(s, &w);
    (void)plain->step(y, wr.data(), 21, u_plain);
    (void)informed->step(y, wr.data(), 21, u_informed);
    REQUIRE(r.hold == HoldReason::kNone);
    REQUIRE(r.duty == u_informed);            // bit for bit: the same calls in the same order
    if (k < 21) REQUIRE(r.duty == u_plain);  // nothing changed before the first correction
    corrected += limited ? 1 : 0;
    last = r.duty;
    y += 0.02 * r.duty;  // a crude integrating plant, enough to move the finger
  }
  CHECK(ch.counters().applied_corrections == static_cast<std::uint64_t>(corrected));
  CHECK(u_plain != u_informed);  // the feedback made a difference the test can see
}

TEST_CASE("a diverged law is reported - its last output held - and the channel runs on",
          "[finger_channel]") {
  for (const auto kind : {controller::ControllerKind::kGpcPreview, controller::ControllerKind::kPid}) {
    INFO(controller::to_string(kind));
    FingerChannel ch(1, make(kind), ChannelConfig{});
    std::uint64_t k = 0;
    double last = 0;
    for (; k < 20; ++k) {
      const auto w = window(k, 21, ramp);
      const auto r = ch.on_state(state(k, 5.0), &w);
      REQUIRE(r.hold == HoldReason::kNone);
      last = r.duty;
    }
    int diverged = 0;
    for (int i = 0; i < 6; ++i, ++k) {  // measurements at the edge of double
      const auto w = window(k, 21, [](double) { return -1.7e308; });
      const auto r = ch.on_state(state(k, i % 2 == 0 ? 1.7e308 : -1.7e308), &w);
      CHECK(std::isfinite(r.duty));
      if (r.hold == HoldReason::kDiverged) {
        ++diverged;
        CHECK(r.step == controller::StepStatus::kDiverged);
        CHECK(r.duty == last);
        CHECK(ch.hold_reason() == HoldReason::kDiverged);
      }
      last = r.duty;
    }
    CHECK(diverged >= 1);
    CHECK(ch.counters().diverged == static_cast<std::uint64_t>(diverged));
    for (int i = 0; i < 20; ++i, ++k) {
      const auto w = window(k, 21, ramp);
      const auto r = ch.on_state(state(k, 5.0), &w);
      CHECK(std::isfinite(r.duty));
      if (i >= 2) CHECK(r.hold == HoldReason::kNone);
    }
  }
}

TEST_CASE("a new plant epoch: ticks from 0 again are followed, the law restarts bumplessly",
          "[finger_channel]") {
  FingerChannel ch(1, make(controller::ControllerKind::kGpcPreview), ChannelConfig{});
  for (std::uint64_t k = 0; k < 30; ++k) {
    const auto w = window(k, 21, ramp);
    REQUIRE(ch.on_state(state(k, 5.0), &w).hold == HoldReason::kNone);
  }
  const auto w0 = window(0, 21, ramp);
  CHECK(ch.on_state(state(0, 5.0), &w0).skipped);  // same session: tick 0 is old
  ch.new_epoch();
  const auto r = ch.on_state(state(0, 5.0), &w0);
  CHECK_FALSE(r.skipped);
  CHECK(r.restarted);
  CHECK(r.hold == HoldReason::kNone);
  CHECK(ch.counters().epochs == 1);
}
