#include "digitus/plant_sim/hand.hpp"

#include <utility>

namespace digitus::plant_sim {
namespace {
template <std::size_t... I>
std::array<Finger, kNumFingers> make_fingers(const HandParams& h, std::uint64_t seed,
                                             std::index_sequence<I...>) {
  return {Finger(h.finger(I), h.posture, seed + I)...};
}
}  // namespace

FingerParams HandParams::finger(std::size_t i) const {
  FingerParams f = fingers.at(i);
  f.battery_v = battery_v;
  f.supply_resistance_ohm = supply_resistance_ohm;
  f.step_s = step_s;
  return f;
}

Hand::Hand(const HandParams& params, std::uint64_t seed)
    : params_((params.validate(), params)),
      posture_(params.posture),
      fingers_(make_fingers(params, seed, std::make_index_sequence<kNumFingers>{})) {}

void Hand::reset(const std::array<double, kNumFingers>& angles_deg) {
  for (std::size_t i = 0; i < kNumFingers; ++i) {
    fingers_[i].reset(angles_deg[i]);
  }
}

StepStatus Hand::step(const std::array<double, kNumFingers>& duty_pct, double dt_s) noexcept {
  StepStatus out = StepStatus::kOk;
  for (std::size_t i = 0; i < kNumFingers; ++i) {
    const StepStatus s = fingers_[i].step(duty_pct[i], dt_s);
    if (out == StepStatus::kOk) {
      out = s;
    }
  }
  return out;
}

void Hand::set_posture(Posture p) noexcept {
  posture_ = p;
  for (auto& f : fingers_) {
    f.set_posture(p);
  }
}

void Hand::set_load_torque(std::size_t id, double nm) noexcept {
  if (id < kNumFingers) {
    fingers_[id].set_load_torque(nm);
  }
}

std::array<double, kNumFingers> Hand::measured_deg() const noexcept {
  std::array<double, kNumFingers> out{};
  for (std::size_t i = 0; i < kNumFingers; ++i) {
    out[i] = fingers_[i].measured_deg();
  }
  return out;
}

std::array<std::int64_t, kNumFingers> Hand::encoder_counts() const noexcept {
  std::array<std::int64_t, kNumFingers> out{};
  for (std::size_t i = 0; i < kNumFingers; ++i) {
    out[i] = fingers_[i].encoder_counts();
  }
  return out;
}

std::array<double, kNumFingers> Hand::current_a() const noexcept {
  std::array<double, kNumFingers> out{};
  for (std::size_t i = 0; i < kNumFingers; ++i) {
    out[i] = fingers_[i].current_a();
  }
  return out;
}

double Hand::energy_j() const noexcept {
  double e = 0.0;
  for (const auto& f : fingers_) {
    e += f.energy_j();
  }
  return e;
}

}  // namespace digitus::plant_sim
