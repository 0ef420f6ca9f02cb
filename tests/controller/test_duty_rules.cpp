// The motor path's duty rules (controller/duty_rules.hpp), against hand-worked cases.
#include <catch2/catch.hpp>

#include "digitus/controller/duty_rules.hpp"

using digitus::controller::DutyLimits;
using digitus::controller::shape_duty;

TEST_CASE("duty rules: clamp, then rate limit, then joint guard", "[duty_rules]") {
  DutyLimits l;
  l.duty_limit_pct = 80.0;
  l.rate_limit_pct_per_tick = 30.0;
  l.min_deg = 0.0;
  l.max_deg = 90.0;
  // Inside every limit: unchanged, bit for bit.
  auto s = shape_duty(l, 12.5, 0.0, 45.0);
  CHECK(s.duty == 12.5);
  CHECK_FALSE((s.clamped || s.rate_limited || s.joint_guarded));
  // 95 -> clamp 80 -> from 60 the change 20 is allowed.
  s = shape_duty(l, 95.0, 60.0, 45.0);
  CHECK(s.duty == 80.0);
  CHECK((s.clamped && !s.rate_limited));
  // -100 -> clamp -80 -> from 10 at most -30 per tick: -20.
  s = shape_duty(l, -100.0, 10.0, 45.0);
  CHECK(s.duty == -20.0);
  CHECK((s.clamped && s.rate_limited));
  // At the upper stop, a closing duty is zeroed, an opening one passes.
  s = shape_duty(l, 5.0, 0.0, 90.0);
  CHECK(s.duty == 0.0);
  CHECK(s.joint_guarded);
  CHECK(shape_duty(l, -5.0, 0.0, 90.0).duty == -5.0);
  // At (or past) the lower stop, an opening duty is zeroed; without the guard it passes.
  CHECK(shape_duty(l, -5.0, 0.0, -1.44).duty == 0.0);
  l.joint_guard = false;
  CHECK(shape_duty(l, -5.0, 0.0, -1.44).duty == -5.0);
}
