#include "digitus/ident/excitation.hpp"

#include <cmath>
#include <random>
#include <string>

#include "digitus/common/error.hpp"

namespace digitus::ident {
namespace {

// Feedback taps (1-based bit positions) of maximal-length Fibonacci LFSRs, x^n + ... + 1
// (the standard primitive-polynomial table, e.g. Xilinx XAPP052). Index = register length.
struct Taps {
  int n_taps;
  int t[4];
};
constexpr Taps kTaps[] = {
    {0, {0, 0, 0, 0}},     {0, {0, 0, 0, 0}},     {2, {2, 1, 0, 0}},     {2, {3, 2, 0, 0}},
    {2, {4, 3, 0, 0}},     {2, {5, 3, 0, 0}},     {2, {6, 5, 0, 0}},     {2, {7, 6, 0, 0}},
    {4, {8, 6, 5, 4}},     {2, {9, 5, 0, 0}},     {2, {10, 7, 0, 0}},    {2, {11, 9, 0, 0}},
    {4, {12, 6, 4, 1}},    {4, {13, 4, 3, 1}},    {4, {14, 5, 3, 1}},    {2, {15, 14, 0, 0}},
    {4, {16, 15, 13, 4}},  {2, {17, 14, 0, 0}},   {2, {18, 11, 0, 0}},   {4, {19, 6, 2, 1}},
    {2, {20, 17, 0, 0}},   {2, {21, 19, 0, 0}},   {2, {22, 21, 0, 0}},   {2, {23, 18, 0, 0}},
    {4, {24, 23, 22, 17}},
};
constexpr int kMaxRegister = 24;

}  // namespace

void PrbsOptions::validate() const {
  if (register_length < 2 || register_length > kMaxRegister) {
    throw ConfigError("prbs: register_length must be in 2.." + std::to_string(kMaxRegister) +
                      ", got " + std::to_string(register_length));
  }
  if (clock_period < 1) {
    throw ConfigError("prbs: clock_period must be >= 1 sample, got " +
                      std::to_string(clock_period));
  }
  if (!std::isfinite(low) || !std::isfinite(high) || low == high) {
    throw ConfigError("prbs: low and high must be finite and different");
  }
  const std::uint32_t mask = (1u << register_length) - 1u;
  if ((seed & mask) == 0u) {
    throw ConfigError("prbs: seed must have a non-zero bit among the lowest register_length bits");
  }
}

std::vector<double> prbs(const PrbsOptions& opt, int samples) {
  opt.validate();
  if (samples < 0) throw ConfigError("prbs: samples must be >= 0");
  const Taps& tp = kTaps[opt.register_length];
  const std::uint32_t mask = (1u << opt.register_length) - 1u;
  std::uint32_t state = opt.seed & mask;
  std::vector<double> out(static_cast<std::size_t>(samples));
  int held = 0;
  int bit = 0;
  for (int k = 0; k < samples; ++k) {
    if (held == 0) {
      bit = static_cast<int>(state & 1u);  // output the lowest bit, then shift
      std::uint32_t fb = 0;
      for (int i = 0; i < tp.n_taps; ++i) fb ^= (state >> (opt.register_length - tp.t[i])) & 1u;
      state = ((state >> 1) | (fb << (opt.register_length - 1))) & mask;
    }
    out[static_cast<std::size_t>(k)] = bit ? opt.high : opt.low;
    held = (held + 1) % opt.clock_period;
  }
  return out;
}

void MultilevelOptions::validate() const {
  if (levels.size() < 2) throw ConfigError("multilevel: levels needs at least two values");
  for (double v : levels) {
    if (!std::isfinite(v)) throw ConfigError("multilevel: levels must be finite");
  }
  if (clock_period < 1) {
    throw ConfigError("multilevel: clock_period must be >= 1 sample, got " +
                      std::to_string(clock_period));
  }
}

std::vector<double> multilevel(const MultilevelOptions& opt, int samples) {
  opt.validate();
  if (samples < 0) throw ConfigError("multilevel: samples must be >= 0");
  std::mt19937 rng(opt.seed);
  std::uniform_int_distribution<std::size_t> pick(0, opt.levels.size() - 1);
  std::vector<double> out(static_cast<std::size_t>(samples));
  double level = 0.0;
  for (int k = 0; k < samples; ++k) {
    if (k % opt.clock_period == 0) level = opt.levels[pick(rng)];
    out[static_cast<std::size_t>(k)] = level;
  }
  return out;
}

std::vector<double> level_grid(double lo, double hi, double step) {
  if (!(step > 0.0) || !(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) {
    throw ConfigError("level_grid: need finite lo < hi and step > 0");
  }
  std::vector<double> out;
  const int n = static_cast<int>(std::floor((hi - lo) / step + 1e-9));
  for (int i = 0; i <= n; ++i) out.push_back(lo + step * i);
  return out;
}

}  // namespace digitus::ident
