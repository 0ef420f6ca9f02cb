// Benchmark of the identification methods (issue 3 targets: ARX(2,2,1) on 100,000 samples
// under 10 ms, OE and PEM on 10,000 under 200 ms, N4SID order 2 on 10,000 under 10 ms with
// its defaults: MOESP weighting and the automatic horizon, issue 12). Also Box–Jenkins, the
// other weightings and a given horizon.
// Prints figures; never asserts on them.
#include <malloc.h>

#include <iostream>
#include <random>

#include <CLI/CLI.hpp>

#include "digitus/bench/harness.hpp"
#include "digitus/controller/poly.hpp"
#include "digitus/ident/methods.hpp"
#include "digitus/common/exit_code.hpp"

namespace {

using digitus::ident::Estimate;
using digitus::ident::Structure;

struct Data {
  Eigen::VectorXd u, y;
};

// Known ARMAX plant A y = B u + C e, poles 0.8 and 0.5 (a finger's increments), seeded PRBS-like
// input and noise.
Data make_data(Eigen::Index n, unsigned seed) {
  std::mt19937 g(seed);
  std::bernoulli_distribution bit(0.5);
  std::normal_distribution<double> nd(0.0, 0.05);
  Data d;
  d.u.resize(n);
  double level = 20.0;
  for (Eigen::Index k = 0; k < n; ++k) {
    if (k % 5 == 0) level = bit(g) ? 20.0 : -20.0;
    d.u[k] = level;
  }
  digitus::controller::Poly a(3), b(2);
  a << 1.0, -1.3, 0.4;
  b << 0.006, 0.004;
  d.y = digitus::controller::simulate(a, b, 1, d.u);
  double e_prev = 0.0;
  for (Eigen::Index k = 0; k < n; ++k) {
    const double e = nd(g);
    d.y[k] += e + 0.3 * e_prev;
    e_prev = e;
  }
  return d;
}

template <class F>
digitus::bench::Summary time_ms(F&& fn, int reps) {
  fn();  // warm-up (allocations, caches)
  auto ns = digitus::bench::time_per_call_ns(fn, reps, 1);
  for (double& v : ns) v *= 1e-6;
  return digitus::bench::summarize(ns);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"digitus-bench-ident: median run times of the identification methods"};
  bool json = false;
  int reps = 21;
  double scale = 1.0;
  app.add_flag("--json", json, "print the figures as JSON");
  app.add_option("--reps", reps, "repetitions per method (median over them)")
      ->check(CLI::Range(1, 10000));
  app.add_option("--scale", scale, "scale the data sizes (e.g. 0.01 for a smoke run)")
      ->check(CLI::Range(0.001, 10.0));
  bool tune_malloc = false;
  app.add_flag("--tune-malloc", tune_malloc,
               "keep freed memory in the process (glibc M_TRIM_THRESHOLD / M_MMAP_THRESHOLD): "
               "removes the page-fault cost of the methods' large temporaries, which dominates "
               "on virtual machines with expensive page faults");
  if (const int rc = digitus::parse_command_line(app, argc, argv, "digitus-bench-ident"); rc >= 0) return rc;
  if (tune_malloc) {
    mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024);
    mallopt(M_TRIM_THRESHOLD, 512 * 1024 * 1024);
  }

  const auto n_arx = static_cast<Eigen::Index>(100000 * scale);
  const auto n_10k = static_cast<Eigen::Index>(10000 * scale);
  const Data big = make_data(std::max<Eigen::Index>(n_arx, 200), 1);
  const Data small = make_data(std::max<Eigen::Index>(n_10k, 200), 2);
  const Structure s{2, 2, 1};
  digitus::ident::N4sidOptions no;  // the defaults: MOESP, automatic horizon
  no.order = 2;
  digitus::ident::N4sidOptions no_n4sid = no, no_cva = no, no_given = no;
  no_n4sid.weighting = digitus::ident::SubspaceWeighting::kN4sid;
  no_cva.weighting = digitus::ident::SubspaceWeighting::kCva;
  no_given.horizon = 4;

  Estimate sink;
  const auto arx = time_ms([&] { sink = digitus::ident::arx(big.y, big.u, s); }, reps);
  digitus::bench::do_not_optimize(sink.a[1]);
  const auto oe = time_ms([&] { sink = digitus::ident::oe(small.y, small.u, s); }, reps);
  const int oe_iter = sink.iterations;
  const auto pem =
      time_ms([&] { sink = digitus::ident::pem_armax(small.y, small.u, s, 1); }, reps);
  const int pem_iter = sink.iterations;
  const auto n4 = time_ms([&] { sink = digitus::ident::n4sid(small.y, small.u, 1, no); }, reps);
  const int n4_horizon = sink.subspace.horizon;
  const auto n4_n4sid =
      time_ms([&] { sink = digitus::ident::n4sid(small.y, small.u, 1, no_n4sid); }, reps);
  const auto n4_cva =
      time_ms([&] { sink = digitus::ident::n4sid(small.y, small.u, 1, no_cva); }, reps);
  const auto n4_given =
      time_ms([&] { sink = digitus::ident::n4sid(small.y, small.u, 1, no_given); }, reps);
  const auto bj =
      time_ms([&] { sink = digitus::ident::box_jenkins(small.y, small.u, s, 1, 1); }, reps);
  const int bj_iter = sink.iterations;
  const auto iv = time_ms([&] { sink = digitus::ident::iv(small.y, small.u, s); }, reps);
  digitus::bench::do_not_optimize(sink.a[1]);

  nlohmann::json out;
  out["arx_100k_ms"] = arx.median;
  out["oe_10k_ms"] = oe.median;
  out["pem_10k_ms"] = pem.median;
  out["n4sid_10k_ms"] = n4.median;
  out["iv_10k_ms"] = iv.median;
  out["bj_10k_ms"] = bj.median;
  out["n4sid_n4sid_10k_ms"] = n4_n4sid.median;
  out["n4sid_cva_10k_ms"] = n4_cva.median;
  out["n4sid_horizon_given_10k_ms"] = n4_given.median;
  out["n4sid_horizon_chosen"] = n4_horizon;
  out["samples"] = {{"arx", big.y.size()}, {"oe_pem_n4sid_iv", small.y.size()}};
  out["repetitions"] = reps;
  out["malloc_tuned"] = tune_malloc;
  out["iterations"] = {{"oe", oe_iter}, {"pem", pem_iter}, {"bj", bj_iter}};
  out["details_ms"] = {{"arx", digitus::bench::to_json(arx)},
                       {"oe", digitus::bench::to_json(oe)},
                       {"pem", digitus::bench::to_json(pem)},
                       {"n4sid", digitus::bench::to_json(n4)},
                       {"iv", digitus::bench::to_json(iv)},
                       {"bj", digitus::bench::to_json(bj)},
                       {"n4sid_n4sid", digitus::bench::to_json(n4_n4sid)},
                       {"n4sid_cva", digitus::bench::to_json(n4_cva)},
                       {"n4sid_horizon_given", digitus::bench::to_json(n4_given)}};
  out["targets_ms"] = {{"arx_100k_ms", 10}, {"oe_10k_ms", 200}, {"pem_10k_ms", 200},
                       {"n4sid_10k_ms", 10}};
  if (json) {
    std::cout << out.dump(2) << "\n";
  } else {
    std::cout << "ARX(2,2,1) " << big.y.size() << " samples: median " << arx.median << " ms\n"
              << "OE(2,2,1)  " << small.y.size() << " samples: median " << oe.median << " ms ("
              << oe_iter << " iterations)\n"
              << "PEM ARMAX(2,2,1,1): median " << pem.median << " ms (" << pem_iter
              << " iterations)\n"
              << "N4SID order 2 (MOESP, automatic horizon: " << n4_horizon << "): median "
              << n4.median << " ms (p99 " << n4.p99 << ")\n"
              << "N4SID order 2, N4SID weighting: median " << n4_n4sid.median << " ms\n"
              << "N4SID order 2, CVA weighting: median " << n4_cva.median << " ms\n"
              << "N4SID order 2, MOESP, horizon 4 given: median " << n4_given.median << " ms\n"
              << "BJ(2,2,1,1,1): median " << bj.median << " ms (" << bj_iter << " iterations)\n"
              << "IV (SRIV, 3 iterations): median " << iv.median << " ms\n";
  }
  return 0;
}
