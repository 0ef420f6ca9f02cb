#pragma once
// Excitation signals for identification experiments (paper section 4.1.1: PRBS at +-20 % duty,
// deterministic steps every 10 %). Design-time code: these allocate and may throw ConfigError.
#include <cstdint>
#include <vector>

namespace digitus::ident {

/// Maximum-length pseudo-random binary sequence from a Fibonacci LFSR.
struct PrbsOptions {
  int register_length = 10;  ///< n in 2..24; period 2^n - 1 clock periods
  int clock_period = 1;      ///< samples each bit is held (>= 1)
  double low = -20.0;        ///< level for bit 0 (duty %)
  double high = 20.0;        ///< level for bit 1
  std::uint32_t seed = 1;    ///< initial register state (non-zero after masking to n bits)
  void validate() const;     ///< throws ConfigError naming the field
};

/// `samples` values of the PRBS; the sequence repeats every (2^n - 1) * clock_period samples.
std::vector<double> prbs(const PrbsOptions& opt, int samples);

/// Random binary / multilevel signal: every `clock_period` samples a level drawn uniformly from
/// `levels` with a seeded std::mt19937 (two levels: random binary signal).
struct MultilevelOptions {
  std::vector<double> levels = {-20.0, 20.0};
  int clock_period = 1;
  std::uint32_t seed = 1;
  void validate() const;
};
std::vector<double> multilevel(const MultilevelOptions& opt, int samples);

/// Levels lo, lo + step, ..., hi (inclusive up to rounding): {-20,-10,0,10,20} for the paper.
std::vector<double> level_grid(double lo, double hi, double step);

}  // namespace digitus::ident
