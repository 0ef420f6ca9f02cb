// digitus-bench-intent: median time of feature extraction + classification of one window
// (8 channels x 200 samples) per classifier, and of the push() that completes a window (the
// in-process part of "last EMG sample -> GraspIntent"); with --bus VENDOR also the latency
// from the last EMG sample of a window to the GraspIntent on the bus (two processes,
// bus_latency.hpp). Prints figures; asserts nothing.
#include <cstdio>
#include <fstream>
#include <iostream>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "bus_latency.hpp"
#include "digitus/bench/harness.hpp"
#include "digitus/common/error.hpp"
#include "digitus/common/exit_code.hpp"
#include "digitus/intent/pipeline.hpp"
#include "digitus/intent/synthetic.hpp"
#include "digitus/intent/training.hpp"

namespace di = digitus::intent;
namespace db = digitus::bench;

int main(int argc, char** argv) {
  CLI::App app{"Per-window cost of the intent classifiers"};
  std::string json_path, train_file, features = "htd";
  int batches = 2000;
  std::string bus_vendor;
  int bus_domain = 219;
  double bus_seconds = 3.0;
  app.add_option("--json", json_path, "Write the figures as JSON to this file ('-' = stdout)");
  app.add_option("--train", train_file, "Train on this UCI file instead of synthetic EMG");
  app.add_option("--features", features, "Feature set");
  app.add_option("--batches", batches, "Timed windows per classifier");
  app.add_option("--bus", bus_vendor,
                 "Also measure EMG -> GraspIntent on the bus with this vendor "
                 "(fastdds|cyclonedds; run inside unshare -n for isolation)");
  app.add_option("--domain", bus_domain, "DDS domain of the bus measurement");
  app.add_option("--bus-seconds", bus_seconds, "Measured seconds per classifier on the bus");
  if (const int rc = digitus::parse_command_line(app, argc, argv, "digitus-bench-intent"); rc >= 0) return rc;
  try {
    std::vector<di::Recording> train;
    if (!train_file.empty()) {
      train.push_back(di::read_uci_emg(train_file));
    } else {
      di::SyntheticEmgConfig cfg;
      cfg.seed = 1;
      di::SyntheticEmg gen(cfg);
      std::vector<std::pair<int, Eigen::Index>> script;
      for (int rep = 0; rep < 4; ++rep) {
        for (int label = 1; label <= cfg.classes; ++label) script.emplace_back(label, 1500);
      }
      train.push_back(gen.recording(script));
    }
    // A stream to classify: synthetic gestures (independent seed).
    di::SyntheticEmgConfig scfg;
    scfg.seed = 99;
    di::SyntheticEmg sgen(scfg);
    const di::Recording stream = sgen.recording({{2, 2000}, {4, 2000}, {6, 2000}});

    nlohmann::json out = {{"window", {{"length", 200}, {"increment", 50}, {"channels", 8}}},
                          {"features", features},
                          {"training", train_file.empty() ? "synthetic" : train_file},
                          {"classifiers", nlohmann::json::object()}};
    std::printf("%-11s %10s %10s %10s %10s %12s %6s\n", "classifier", "window_us", "p99_us",
                "hot_us", "feat_us", "push_win_us", "rows");
    for (const auto& name : di::classifier_names()) {
      di::TrainOptions opt;
      opt.classifier = name;
      opt.feature_set = features;
      di::IntentModel m = di::train_model(train, opt);
      const auto rows = m.provenance["training_windows"].get<long>();
      const nlohmann::json model_json = di::to_json(m);
      di::IntentPipeline p(std::move(m));
      const di::FeatureExtractor fx = p.model().make_extractor();

      // Feature extraction + classification of one raw window, cycling through the stream.
      const Eigen::Index n_windows = (stream.rows() - 200) / 50;
      di::Window w(200, 8);
      Eigen::Index k = 0;
      auto samples = db::time_per_call_ns(
          [&] {
            w = stream.samples.middleRows((k++ % n_windows) * 50, 200);
            db::do_not_optimize(p.classify_window(w));
          },
          batches, 1);
      // The copy of the window is not part of the figure: time it alone and subtract.
      auto copy = db::time_per_call_ns(
          [&] {
            w = stream.samples.middleRows((k++ % n_windows) * 50, 200);
            db::do_not_optimize(w(0, 0));
          },
          batches, 1);
      // The same window again and again (hot caches): the pure compute figure.
      auto hot =
          db::time_per_call_ns([&] { db::do_not_optimize(p.classify_window(w)); }, batches, 1);
      Eigen::VectorXd f(fx.size());
      auto feat = db::time_per_call_ns(
          [&] {
            fx.extract(w, f);
            db::do_not_optimize(f[0]);
          },
          batches, 1);
      const double copy_med = db::summarize(copy).median;
      for (double& s : samples) s -= copy_med;
      const auto win = db::summarize(samples);

      // push() of every sample; keep the calls that completed a window.
      std::vector<double> push_win;
      std::vector<Eigen::VectorXf> rowsf(static_cast<std::size_t>(stream.rows()));
      for (Eigen::Index t = 0; t < stream.rows(); ++t) {
        rowsf[static_cast<std::size_t>(t)] = stream.samples.row(t).transpose().cast<float>();
      }
      p.reset();
      di::Decision d;
      for (Eigen::Index t = 0; t < stream.rows(); ++t) {
        const auto t0 = std::chrono::steady_clock::now();
        const auto st = p.push(rowsf[static_cast<std::size_t>(t)].data(), 8, d);
        const auto t1 = std::chrono::steady_clock::now();
        if (st != di::PipelineStatus::kCollecting) {
          push_win.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
        }
      }
      const auto pw = db::summarize(push_win);
      nlohmann::json bus_json = nullptr;
      double bus_p50 = 0.0;
      if (!bus_vendor.empty()) {
        auto r = db::measure_bus_latency(model_json, stream, bus_vendor, bus_domain, bus_seconds);
        if (!r.latency_us.empty()) {
          const auto bs = db::summarize(r.latency_us);
          bus_json = db::to_json(bs);
          bus_json["vendor"] = bus_vendor;
          bus_p50 = bs.median;
        }
      }
      auto to_us = [](db::Summary s) {
        for (double* v : {&s.median, &s.p99, &s.p999, &s.mean, &s.min, &s.max}) *v /= 1000.0;
        return s;
      };
      const auto win_us = to_us(win);
      const auto feat_us = to_us(db::summarize(feat));
      out["classifiers"][name] = {
          {"window_us", win_us.median},    {"window", db::to_json(win_us)},
          {"features_us", feat_us.median}, {"push_completing_window_us", db::to_json(pw)},
          {"training_windows", rows},      {"bus_latency_us", bus_json}};
      std::printf("%-11s %10.2f %10.2f %10.2f %10.2f %12.2f %6ld", name.c_str(), win_us.median,
                  win_us.p99, to_us(db::summarize(hot)).median, feat_us.median, pw.median, rows);
      if (!bus_vendor.empty()) std::printf("  bus p50 %.0f us", bus_p50);
      std::printf("\n");
    }
    out["note"] =
        "window_us: median of channel scaling + features + standardisation + classification of "
        "one 8x200 window (the window copy is subtracted). push_completing_window_us: the push() "
        "call that completes a window (ring unroll + the same work + post-processing). "
        "bus_latency_us (with --bus V): receive time of the GraspIntent minus the write time of "
        "the EmgFrame holding the window's last sample, digitus::node::IntentNode in a second "
        "process, frames of 10 samples at 1 kHz; null without --bus.";
    if (json_path == "-") {
      std::cout << out.dump(2) << '\n';
    } else if (!json_path.empty()) {
      std::ofstream(json_path) << out.dump(2) << '\n';
    }
    return 0;
  } catch (const digitus::Error& e) {
    std::cerr << "digitus-bench-intent: error: " << e.what() << '\n';
    return 2;
  }
}
