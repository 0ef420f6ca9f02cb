#pragma once
// A small timing harness shared by the benchmark programs: sample, summarise (median and
// tail percentiles), print as JSON. Benchmarks report figures; they never assert on them.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <vector>

#include <nlohmann/json.hpp>

namespace digitus::bench {

struct Summary {
  std::size_t n = 0;
  double median = 0, p99 = 0, p999 = 0, mean = 0, min = 0, max = 0;
};

/// Nearest-rank percentile (q in [0, 1]) of sorted samples.
inline double percentile_sorted(const std::vector<double>& s, double q) {
  if (s.empty()) return 0.0;
  const auto idx = static_cast<std::size_t>(std::ceil(q * static_cast<double>(s.size())));
  return s[std::min(s.size() - 1, idx == 0 ? 0 : idx - 1)];
}

inline Summary summarize(std::vector<double> samples) {
  Summary out;
  if (samples.empty()) return out;
  std::sort(samples.begin(), samples.end());
  out.n = samples.size();
  out.median = percentile_sorted(samples, 0.5);
  out.p99 = percentile_sorted(samples, 0.99);
  out.p999 = percentile_sorted(samples, 0.999);
  out.min = samples.front();
  out.max = samples.back();
  double sum = 0;
  for (double v : samples) sum += v;
  out.mean = sum / static_cast<double>(samples.size());
  return out;
}

inline nlohmann::json to_json(const Summary& s) {
  return {{"median", s.median}, {"p99", s.p99}, {"p999", s.p999}, {"mean", s.mean},
          {"min", s.min},       {"max", s.max}, {"n", s.n}};
}

/// Keeps the optimiser from discarding a computed value.
template <class T>
inline void do_not_optimize(const T& value) {
  asm volatile("" : : "r,m"(value) : "memory");
}

/// Runs fn() `batches` x `per_batch` times and returns the mean time per call of each batch in
/// nanoseconds. Batching amortises the clock read (~20 ns) for sub-microsecond functions;
/// per_batch = 1 gives per-call samples (use it for tails of slower functions).
template <class F>
std::vector<double> time_per_call_ns(F&& fn, int batches, int per_batch) {
  using clock = std::chrono::steady_clock;
  std::vector<double> out;
  out.reserve(static_cast<std::size_t>(batches));
  for (int b = 0; b < batches; ++b) {
    const auto t0 = clock::now();
    for (int i = 0; i < per_batch; ++i) fn();
    const auto t1 = clock::now();
    out.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / per_batch);
  }
  return out;
}

}  // namespace digitus::bench
