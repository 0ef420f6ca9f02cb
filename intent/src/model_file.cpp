#include "digitus/intent/model_file.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "digitus/common/error.hpp"

namespace digitus::intent {
namespace {

constexpr const char* kFormat = "digitus.intent";
constexpr int kVersion = 1;

Eigen::VectorXd vec_from_json(const nlohmann::json& j, Eigen::Index n, const std::string& where) {
  return matrix_from_json(j, n, 1, where);
}

}  // namespace

void IntentModel::validate() const {
  try {
    window.validate();
    feature_params.validate();
  } catch (const ConfigError& e) {
    throw ModelError(std::string("intent model: ") + e.what());
  }
  const FeatureExtractor fx = make_extractor();
  const Eigen::Index p = fx.size();
  if (feature_mean.size() != p || feature_std.size() != p) {
    throw ModelError("intent model: feature standardisation has " +
                     std::to_string(feature_mean.size()) + " entries, the feature set \"" +
                     feature_set + "\" on " + std::to_string(window.channels) + " channels has " +
                     std::to_string(p));
  }
  if ((feature_std.array() <= 0.0).any()) {
    throw ModelError("intent model: feature_std must be > 0 everywhere");
  }
  if (channel_scale.scale.size() != 0 && channel_scale.scale.size() != window.channels) {
    throw ModelError("intent model: channel_scale has " +
                     std::to_string(channel_scale.scale.size()) + " entries, expected " +
                     std::to_string(window.channels));
  }
  if (classes.size() < 2) throw ModelError("intent model: needs at least 2 classes");
  if (!classifier) throw ModelError("intent model: no classifier");
  if (classifier->n_classes() != static_cast<int>(classes.size()) ||
      classifier->n_features() != p) {
    throw ModelError("intent model: the classifier expects " +
                     std::to_string(classifier->n_features()) + " features and " +
                     std::to_string(classifier->n_classes()) + " classes; the model has " +
                     std::to_string(p) + " and " + std::to_string(classes.size()));
  }
}

void IntentModel::check_compatible(const std::string& fs, int channels,
                                   const WindowConfig* w) const {
  if (fs != feature_set) {
    throw ModelError("model was trained for feature set \"" + feature_set + "\", not \"" + fs +
                     "\"");
  }
  if (channels != window.channels) {
    throw ModelError("model was trained for " + std::to_string(window.channels) +
                     " channels, the data has " + std::to_string(channels));
  }
  if (w && (w->length != window.length || w->increment != window.increment)) {
    throw ModelError("model was trained for windows of " + std::to_string(window.length) + "/" +
                     std::to_string(window.increment) + " samples, asked for " +
                     std::to_string(w->length) + "/" + std::to_string(w->increment));
  }
}

FeatureExtractor IntentModel::make_extractor() const {
  try {
    return FeatureExtractor(parse_feature_set(feature_set), window.channels, feature_params);
  } catch (const ConfigError& e) {
    throw ModelError(std::string("intent model: ") + e.what());
  }
}

void IntentModel::standardise(Eigen::Ref<Eigen::MatrixXd> raw_rows) const noexcept {
  for (Eigen::Index r = 0; r < raw_rows.rows(); ++r) {
    raw_rows.row(r) =
        (raw_rows.row(r) - feature_mean.transpose()).cwiseQuotient(feature_std.transpose());
  }
}

Eigen::VectorXi IntentModel::predict_labels(const Eigen::MatrixXd& raw) const {
  Eigen::MatrixXd z = raw;
  standardise(z);
  Eigen::VectorXd scores(static_cast<Eigen::Index>(classes.size()));
  Eigen::VectorXi out(raw.rows());
  for (Eigen::Index r = 0; r < z.rows(); ++r) {
    out[r] = classes[static_cast<std::size_t>(classifier->predict(z.row(r).transpose(), scores))];
  }
  return out;
}

nlohmann::json to_json(const IntentModel& m) {
  m.validate();
  const auto fx = m.make_extractor();
  nlohmann::json j;
  j["format"] = kFormat;
  j["version"] = kVersion;
  j["channels"] = m.window.channels;
  j["window"] = {{"length", m.window.length},
                 {"increment", m.window.increment},
                 {"sample_rate_hz", m.window.sample_rate_hz}};
  j["features"] = {
      {"set", m.feature_set}, {"params", to_json(m.feature_params)}, {"names", fx.names()}};
  j["normalisation"] = {{"channel_scale", matrix_to_json(m.channel_scale.scale)},
                        {"feature_mean", matrix_to_json(m.feature_mean)},
                        {"feature_std", matrix_to_json(m.feature_std)}};
  j["classes"] = m.classes;
  j["classifier"] = m.classifier->to_json();
  j["provenance"] = m.provenance;
  return j;
}

IntentModel intent_model_from_json(const nlohmann::json& j, const std::string& where) {
  try {
    if (!j.is_object()) throw ModelError(where + ": not a JSON object");
    if (j.value("format", std::string()) != kFormat) {
      throw ModelError(where + ": field \"format\" must be \"" + kFormat + "\"");
    }
    const int version = require(j, "version", where).get<int>();
    if (version != kVersion) {
      throw ModelError(where + ": model file version " + std::to_string(version) +
                       " is not supported (this build reads version " + std::to_string(kVersion) +
                       ")");
    }
    IntentModel m;
    m.window.channels = require(j, "channels", where).get<int>();
    const auto& w = require(j, "window", where);
    m.window.length = require(w, "length", where + ": window").get<int>();
    m.window.increment = require(w, "increment", where + ": window").get<int>();
    m.window.sample_rate_hz = require(w, "sample_rate_hz", where + ": window").get<double>();
    const auto& f = require(j, "features", where);
    m.feature_set = require(f, "set", where + ": features").get<std::string>();
    m.feature_params = feature_params_from_json(require(f, "params", where + ": features"), where);
    const auto fx = m.make_extractor();
    const auto& nrm = require(j, "normalisation", where);
    const auto& cs = require(nrm, "channel_scale", where + ": normalisation");
    if (!cs.empty()) {
      m.channel_scale.scale = vec_from_json(cs, m.window.channels, where + ": channel_scale");
    }
    m.feature_mean =
        vec_from_json(require(nrm, "feature_mean", where), fx.size(), where + ": feature_mean");
    m.feature_std =
        vec_from_json(require(nrm, "feature_std", where), fx.size(), where + ": feature_std");
    m.classes = require(j, "classes", where).get<std::vector<int>>();
    const auto& cj = require(j, "classifier", where);
    const auto type = require(cj, "type", where + ": classifier").get<std::string>();
    try {
      m.classifier = make_classifier(type);
    } catch (const ConfigError& e) {
      throw ModelError(where + ": classifier: " + e.what());
    }
    m.classifier->from_json(cj, where + ": classifier");
    if (j.contains("provenance")) m.provenance = j.at("provenance");
    m.validate();
    return m;
  } catch (const nlohmann::json::exception& e) {
    throw ModelError(where + ": malformed model file: " + e.what());
  } catch (const ModelError& e) {
    const std::string msg = e.what();
    if (msg.rfind(where, 0) == 0) throw;
    throw ModelError(where + ": " + msg);
  }
}

IntentModel load_intent_model(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw FileError("cannot open intent model file \"" + path + "\"");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const nlohmann::json::exception& e) {
    throw FileError("intent model file \"" + path + "\" is not valid JSON: " + e.what());
  }
  return intent_model_from_json(j, path);
}

void save_intent_model(const IntentModel& m, const std::string& path) {
  const auto j = to_json(m);
  std::ofstream out(path);
  if (!out) throw FileError("cannot write intent model file \"" + path + "\"");
  out << j.dump(1) << '\n';
  if (!out) throw FileError("error while writing intent model file \"" + path + "\"");
}

}  // namespace digitus::intent
