// digitus-train: recordings -> windows -> features -> classifiers -> model files + report.
//   digitus-train --train A.txt --test B.txt --format uci --classifier all --model m.json
//                 --json report.json
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "digitus/common/error.hpp"
#include "digitus/common/exit_code.hpp"
#include "digitus/intent/evaluation.hpp"
#include "digitus/intent/synthetic.hpp"
#include "digitus/intent/training.hpp"

namespace di = digitus::intent;

namespace {

struct Args {
  std::vector<std::string> train, test;
  std::string format = "uci", classifier = "lda", features = "htd", model, json, load;
  int kfold = 0, window = 200, increment = 50, channels = 8;
  double rate = 1000.0;
  std::uint64_t seed = 1;
  bool no_channel_norm = false;
  std::string make_synthetic;
  int synthetic_classes = 6, synthetic_reps = 2;
  double electrode_shift = 0.0;
};

// Writes a synthetic recording (CSV): every class `reps` times, 2 s each, rest first.
int make_synthetic(const Args& a) {
  di::SyntheticEmgConfig cfg;
  cfg.channels = a.channels;
  cfg.classes = a.synthetic_classes;
  cfg.electrode_shift = a.electrode_shift;
  cfg.seed = a.seed;
  cfg.sample_rate_hz = a.rate;
  di::SyntheticEmg gen(cfg);
  std::vector<std::pair<int, Eigen::Index>> script;
  const auto seg = static_cast<Eigen::Index>(2.0 * a.rate);
  for (int r = 0; r < a.synthetic_reps; ++r) {
    for (int label = 1; label <= cfg.classes; ++label) script.emplace_back(label, seg);
  }
  di::write_emg_csv(gen.recording(script), a.make_synthetic);
  std::fprintf(stderr, "wrote %s: %d classes x %d repetitions x %ld samples\n",
               a.make_synthetic.c_str(), cfg.classes, a.synthetic_reps, static_cast<long>(seg));
  return 0;
}

std::vector<di::Recording> read_all(const std::vector<std::string>& files, const Args& a) {
  std::vector<di::Recording> out;
  for (const auto& f : files) {
    out.push_back(di::read_recording(f, a.format, a.channels));
    const auto t = di::timing_stats(out.back());
    std::fprintf(stderr,
                 "read %s: %ld rows, dt median %.3g ms (min %.3g, max %.3g, %ld irregular)\n",
                 f.c_str(), static_cast<long>(out.back().rows()), t.median_dt_ms, t.min_dt_ms,
                 t.max_dt_ms, static_cast<long>(t.irregular_rows));
  }
  return out;
}

std::string model_path(const std::string& base, const std::string& name, bool several) {
  if (!several || base.empty()) return base;
  const auto dot = base.rfind('.');
  if (dot == std::string::npos || base.find('/', dot) != std::string::npos)
    return base + "." + name;
  return base.substr(0, dot) + "." + name + base.substr(dot);
}

// Every test label must be one the model knows.
void check_labels(const di::FeatureData& d, const std::vector<int>& classes,
                  const std::vector<std::string>& files) {
  for (Eigen::Index i = 0; i < d.labels.size(); ++i) {
    if (std::find(classes.begin(), classes.end(), d.labels[i]) == classes.end()) {
      std::string known;
      for (int c : classes) known += (known.empty() ? "" : ", ") + std::to_string(c);
      throw digitus::DataError("test data (" + (files.empty() ? std::string("?") : files.front()) +
                               (files.size() > 1 ? ", ..." : "") + ") has class label " +
                               std::to_string(d.labels[i]) +
                               ", which the model was not trained on (classes: " + known + ")");
    }
  }
}

nlohmann::json evaluate_model(const di::IntentModel& m, const di::FeatureData& test,
                              const std::string& name) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  const Eigen::VectorXi pred = m.predict_labels(test.x);
  const auto t1 = clock::now();
  const auto metrics = di::evaluate(test.labels, pred, m.classes);
  std::cout << "\n"
            << name << ": accuracy " << metrics.accuracy << ", macro F1 " << metrics.macro_f1
            << " (" << test.x.rows() << " test windows)\n"
            << di::confusion_text(metrics);
  nlohmann::json conf = nlohmann::json::array();
  for (Eigen::Index r = 0; r < metrics.confusion.rows(); ++r) {
    std::vector<int> row(metrics.confusion.cols());
    for (Eigen::Index c = 0; c < metrics.confusion.cols(); ++c) row[c] = metrics.confusion(r, c);
    conf.push_back(row);
  }
  return {
      {"accuracy", metrics.accuracy},
      {"macro_f1", metrics.macro_f1},
      {"confusion", conf},
      {"classes", metrics.classes},
      {"test_windows", test.x.rows()},
      {"predict_us", test.x.rows() ? std::chrono::duration<double, std::micro>(t1 - t0).count() /
                                         static_cast<double>(test.x.rows())
                                   : 0.0}};
}

int run(const Args& a) {
  if (!a.make_synthetic.empty()) return make_synthetic(a);
  di::TrainOptions opt;
  opt.window = {a.window, a.increment, a.channels, a.rate};
  opt.feature_set = a.features;
  opt.normalise_channels = !a.no_channel_norm;
  opt.seed = a.seed;
  opt.window.validate();
  (void)di::parse_feature_set(a.features);  // a bad name fails before any file is read
  nlohmann::json report = {{"features", a.features},
                           {"window", {{"length", a.window}, {"increment", a.increment}}},
                           {"format", a.format},
                           {"classifiers", nlohmann::json::object()}};

  if (!a.load.empty()) {  // evaluate an existing model
    const di::IntentModel m = di::load_intent_model(a.load);
    m.check_compatible(a.features, a.channels, &opt.window);
    const auto test = read_all(a.test, a);
    const auto fx = m.make_extractor();
    const auto d = di::featurize(test, m.window, fx, m.channel_scale, opt.drop_label);
    check_labels(d, m.classes, a.test);
    report["classifiers"][m.classifier->type()] = evaluate_model(m, d, m.classifier->type());
  } else {
    if (a.train.empty()) throw digitus::ConfigError("--train is required (or --load MODEL)");
    if (a.classifier != "all") (void)di::make_classifier(a.classifier);  // before any file
    const auto train = read_all(a.train, a);
    const auto test = read_all(a.test, a);
    const auto scale =
        opt.normalise_channels ? di::fit_channel_scale(train, opt.drop_label) : di::ChannelScale{};
    const di::FeatureExtractor fx(di::parse_feature_set(a.features), a.channels,
                                  opt.feature_params);
    const auto dtrain = di::featurize(train, opt.window, fx, scale, opt.drop_label);
    const auto dtest = di::featurize(test, opt.window, fx, scale, opt.drop_label);
    std::fprintf(stderr, "%ld training windows, %ld test windows, %d features\n",
                 static_cast<long>(dtrain.x.rows()), static_cast<long>(dtest.x.rows()), fx.size());
    std::vector<std::string> names;
    if (a.classifier == "all") {
      names = di::classifier_names();
    } else {
      names = {a.classifier};
      (void)di::make_classifier(a.classifier);  // validates the name
    }
    for (const auto& name : names) {
      opt.classifier = name;
      const auto t0 = std::chrono::steady_clock::now();
      di::IntentModel m = di::fit_model(dtrain, opt, scale);
      const auto t1 = std::chrono::steady_clock::now();
      m.provenance["train_files"] = a.train;
      m.provenance["format"] = a.format;
      nlohmann::json r = nlohmann::json::object();
      if (dtest.x.rows() > 0) {
        check_labels(dtest, m.classes, a.test);
        r = evaluate_model(m, dtest, name);
      } else {
        r["classes"] = m.classes;
      }
      r["train_ms"] = std::chrono::duration<double, std::milli>(t1 - t0).count();
      r["train_windows"] = dtrain.x.rows();
      if (a.kfold > 0) {
        r["kfold"] = a.kfold;
        r["cv_accuracy"] = di::cross_validate(dtrain, opt, scale, a.kfold);
        std::cout << name << ": " << a.kfold << "-fold CV accuracy " << r["cv_accuracy"] << "\n";
      }
      const std::string path = model_path(a.model, name, names.size() > 1);
      if (!path.empty()) {
        di::save_intent_model(m, path);
        r["model"] = path;
      }
      report["classifiers"][name] = r;
    }
    if (names.size() > 1 && dtest.x.rows() > 0) {
      std::cout << "\nclassifier  accuracy  macro_f1  train_ms  predict_us\n";
      for (const auto& name : names) {
        const auto& r = report["classifiers"][name];
        std::printf("%-10s  %8.4f  %8.4f  %8.1f  %10.2f\n", name.c_str(),
                    r["accuracy"].get<double>(), r["macro_f1"].get<double>(),
                    r["train_ms"].get<double>(), r["predict_us"].get<double>());
      }
    }
  }
  if (!a.json.empty()) {
    std::ofstream out(a.json);
    if (!out) throw digitus::FileError("cannot write report \"" + a.json + "\"");
    out << report.dump(2) << '\n';
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Train and evaluate EMG grasp classifiers (LDA, SVM, RF, MLP, k-NN)"};
  Args a;
  app.add_option("--train", a.train, "Training recordings")->expected(1, -1);
  app.add_option("--test", a.test, "Test recordings (evaluated, never trained on)")
      ->expected(1, -1);
  app.add_option("--format", a.format, "Recording format")->check(CLI::IsMember({"uci", "csv"}));
  app.add_option("--classifier", a.classifier, "lda|svm|svm_linear|rf|mlp|knn|all");
  app.add_option("--kfold", a.kfold, "k-fold cross-validation on the training windows (0 = off)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--features", a.features, "Feature set: htd, tdar, all or a comma list");
  app.add_option("--window", a.window, "Window length, samples");
  app.add_option("--increment", a.increment, "Window increment, samples");
  app.add_option("--channels", a.channels, "EMG channels in the files");
  app.add_option("--rate", a.rate, "Nominal sample rate, Hz (recorded in the model)");
  app.add_option("--seed", a.seed, "Seed of the randomised classifiers and k-fold split");
  app.add_flag("--no-channel-norm", a.no_channel_norm, "Skip the per-channel 1/RMS scaling");
  app.add_option("--model", a.model,
                 "Model file to write (with --classifier all: one file per classifier, "
                 "OUT.<name>.json)");
  app.add_option("--load", a.load, "Evaluate this model file on --test instead of training");
  app.add_option("--json", a.json, "Report file (JSON)");
  app.add_option("--make-synthetic", a.make_synthetic,
                 "Write a synthetic recording (CSV, labels 1..N, 1 = rest) and exit");
  app.add_option("--synthetic-classes", a.synthetic_classes, "Classes of --make-synthetic");
  app.add_option("--synthetic-reps", a.synthetic_reps, "Repetitions of each class (2 s each)");
  app.add_option("--electrode-shift", a.electrode_shift,
                 "Rotate the synthetic patterns by this many channel spacings");
  if (const int rc = digitus::parse_command_line(app, argc, argv, "digitus-train"); rc >= 0) return rc;
  try {
    return run(a);
  } catch (const std::exception& e) {
    std::cerr << "digitus-train: error: " << e.what() << "\n";
    return digitus::exit_code_of(e);
  }
}
