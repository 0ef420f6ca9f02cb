#include "digitus/ident/identify.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "digitus/common/error.hpp"

namespace digitus::ident {
namespace {

const std::vector<std::string> kMethods = {"arx", "iv", "oe", "pem", "bj", "n4sid"};

struct Prepared {
  Dataset d;                 // the signal identified (increments when integrating), detrended
  Eigen::VectorXd position;  // integrating: raw position
  double y_mean = 0.0;       // removed by detrend
};

Prepared prepare(const Dataset& raw, const Options& opt) {
  raw.validate(20);
  if ((raw.u.array() == raw.u[0]).all()) {
    std::ostringstream os;
    os << (raw.name.empty() ? std::string("data set") : raw.name) << ": the input u is constant ("
       << raw.u[0] << " in all " << raw.u.size()
       << " rows); identification needs an input that excites the plant, e.g. a PRBS "
          "(docs/identification.md)";
    throw DataError(os.str());
  }
  Prepared p;
  p.d = raw;
  if (opt.integrating) {
    p.position = raw.y;
    p.d = difference(raw);
  }
  if (opt.lowpass_hz > 0.0) p.d = lowpass(p.d, opt.lowpass_hz);
  if (opt.detrend) {
    p.y_mean = p.d.y.mean();
    p.d = detrend(p.d);
  }
  return p;
}

nlohmann::json complex_list(const std::vector<std::complex<double>>& v) {
  nlohmann::json j = nlohmann::json::array();
  for (const auto& z : v) j.push_back({z.real(), z.imag()});
  return j;
}

std::vector<double> vec(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

// Fit of a model whose simulation diverges (unstable A) is -inf, never NaN.
double safe_fit(const Eigen::VectorXd& y, const Eigen::VectorXd& yhat) {
  if (!yhat.allFinite()) return -std::numeric_limits<double>::infinity();
  const double f = fit_percent(y, yhat);
  return std::isfinite(f) ? f : -std::numeric_limits<double>::infinity();
}

nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

// Quotient of p by the monic q when q divides p (long division; the remainder is dropped).
Poly deconv(const Poly& p, const Poly& q) {
  if (p.size() < q.size()) return Poly::Ones(1);
  Poly r = p;
  Poly out(p.size() - q.size() + 1);
  for (Eigen::Index k = 0; k < out.size(); ++k) {
    out[k] = r[k];
    r.segment(k, q.size()) -= out[k] * q;
  }
  return out;
}

std::string complex_text(const std::vector<std::complex<double>>& v) {
  std::ostringstream os;
  os << std::setprecision(4);
  for (std::size_t k = 0; k < v.size(); ++k) {
    if (k) os << ", ";
    os << v[k].real();
    if (std::abs(v[k].imag()) > 1e-9) os << (v[k].imag() >= 0 ? "+" : "") << v[k].imag() << "j";
  }
  return os.str();
}

}  // namespace

void Options::validate() const {
  if (methods.empty()) throw ConfigError("options: methods is empty (allowed: arx iv oe pem bj n4sid)");
  for (const auto& m : methods) {
    if (std::find(kMethods.begin(), kMethods.end(), m) == kMethods.end()) {
      throw ConfigError("options: unknown method '" + m + "' (allowed: arx iv oe pem bj n4sid, all)");
    }
  }
  structure.validate();
  if (structure.nk < 1) {
    throw ConfigError("options: nk must be >= 1 for a model the GPC can load (samples before b0 "
                      "acts; the paper's finger is nk = 1)");
  }
  if (search) {
    range.validate();
    if (range.nk_min < 1) throw ConfigError("options: order range nk_min must be >= 1");
  }
  if (nc < 0 || nc > 20) throw ConfigError("options: nc must be in 0..20");
  if (nd < 0 || nd > 20) throw ConfigError("options: nd must be in 0..20");
  if (n4sid_order < -1 || n4sid_order > 20) {
    throw ConfigError("options: n4sid_order must be -1 (automatic), 0 (na) or 1..20");
  }
  if (n4sid_horizon < 0 || n4sid_horizon > 500 || n4sid_horizon == 1) {
    throw ConfigError("options: n4sid_horizon must be 0 (automatic) or 2..500 block rows, got " +
                      std::to_string(n4sid_horizon));
  }
  if (lowpass_hz < 0.0) throw ConfigError("options: lowpass_hz must be >= 0 (0 = off)");
  if (max_lag < 1) throw ConfigError("options: max_lag must be >= 1");
  if (select != "best" &&
      std::find(methods.begin(), methods.end(), select) == methods.end()) {
    throw ConfigError("options: select '" + select + "' must be 'best' or one of the methods run");
  }
}

Report identify_all(const Dataset& id, const Dataset& val, const Options& opt) {
  opt.validate();
  const Prepared pi = prepare(id, opt);
  const Prepared pv = prepare(val, opt);
  if (std::abs(pi.d.ts - pv.d.ts) > 1e-3 * pi.d.ts) {
    throw DataError("identification data (" + id.name + ") has ts = " + std::to_string(pi.d.ts) +
                    " s but validation data (" + val.name + ") has ts = " +
                    std::to_string(pv.d.ts) + " s");
  }
  Report rep;
  rep.options = opt;
  rep.ts = pi.d.ts;
  rep.id_name = id.name;
  rep.val_name = val.name;
  rep.y_val = pv.d.y;
  if (opt.integrating) rep.y_val_position = pv.position;

  Structure s = opt.structure;
  if (opt.search) {
    rep.search = arx_order_search(pi.d.y, pi.d.u, pv.d.y, pv.d.u, opt.range, opt.criterion);
    rep.has_search = true;
    s = rep.search.best;
  }
  for (const auto& name : opt.methods) {
    MethodReport mr;
    mr.method = name;
    if (name == "arx") {
      mr.estimate = arx(pi.d.y, pi.d.u, s);
    } else if (name == "iv") {
      mr.estimate = iv(pi.d.y, pi.d.u, s);
    } else if (name == "oe") {
      mr.estimate = oe(pi.d.y, pi.d.u, s);
    } else if (name == "pem") {
      mr.estimate = pem_armax(pi.d.y, pi.d.u, s, opt.nc);
    } else if (name == "bj") {
      mr.estimate = box_jenkins(pi.d.y, pi.d.u, s, opt.nc, opt.nd);
    } else {
      N4sidOptions no;
      no.order = opt.n4sid_order > 0 ? opt.n4sid_order : opt.n4sid_order < 0 ? 0 : std::max(1, s.na);
      no.horizon = opt.n4sid_horizon;
      no.weighting = opt.n4sid_weighting;
      no.feedthrough = opt.n4sid_feedthrough;
      mr.estimate = n4sid(pi.d.y, pi.d.u, opt.n4sid_feedthrough ? s.nk - 1 : s.nk, no);
    }
    const Estimate& e = mr.estimate;
    const Eigen::VectorXd sim_id = simulate(e, pi.d.u);
    mr.sim_val = simulate(e, pv.d.u);
    mr.fit_id = safe_fit(pi.d.y, sim_id);
    mr.fit_val = safe_fit(pv.d.y, mr.sim_val);
    const Eigen::VectorXd pred = predict_one_step(e, pv.d.y, pv.d.u);
    mr.fit_val_one_step = safe_fit(pv.d.y, pred);
    mr.residuals = analyse_residuals(pv.d.y - pred, pv.d.u, opt.max_lag);
    if (opt.x0_estimate) {
      mr.fit_id_x0 = safe_fit(pi.d.y, simulate_estimated_x0(e, pi.d.y, pi.d.u));
      mr.fit_val_x0 = safe_fit(pv.d.y, simulate_estimated_x0(e, pv.d.y, pv.d.u));
    }
    if (opt.integrating) {
      // Restore the integrator (paper 4.1.2): position = y0 + sum of simulated increments
      // (plus the mean increment removed by detrending).
      const Eigen::VectorXd inc_id = sim_id.array() + pi.y_mean;
      const Eigen::VectorXd inc_val = mr.sim_val.array() + pv.y_mean;
      mr.fit_id_position = safe_fit(pi.position, integrate(inc_id, pi.position[0]));
      mr.sim_val_position = integrate(inc_val, pv.position[0]);
      mr.fit_val_position = safe_fit(pv.position, mr.sim_val_position);
    }
    mr.poles = poles(e);
    mr.zeros = zeros(e);
    const double a1 = e.a.sum();
    mr.dc_gain = a1 != 0.0 ? e.b.sum() / a1 : std::numeric_limits<double>::infinity();
    rep.models.push_back(std::move(mr));
  }
  if (opt.select == "best") {
    // A model with nk = 0 (N4SID with feedthrough) cannot drive the GPC: chosen only when
    // nothing else was estimated.
    const auto loadable = [](const MethodReport& m) { return m.estimate.nk >= 1; };
    for (std::size_t k = 0; k < rep.models.size(); ++k) {
      if (loadable(rep.models[k])) {
        rep.selected = k;
        break;
      }
    }
    for (std::size_t k = rep.selected + 1; k < rep.models.size(); ++k) {
      if (!loadable(rep.models[k])) continue;
      // The control loop acts on positions: for an integrating plant the best model is the one
      // whose simulated position fits the validation data best (the increment fit rewards
      // models that only follow the quantization noise, paper fig. 5 compares positions).
      const auto score = [&](const MethodReport& m) {
        return opt.integrating ? m.fit_val_position : m.fit_val;
      };
      if (score(rep.models[k]) > score(rep.models[rep.selected])) rep.selected = k;
    }
  } else {
    for (std::size_t k = 0; k < rep.models.size(); ++k) {
      if (rep.models[k].method == opt.select) rep.selected = k;
    }
  }
  return rep;
}

controller::CarimaModel Report::model() const { return model(selected); }

controller::CarimaModel Report::model(std::size_t i) const {
  if (i >= models.size()) throw ModelError("report: no model row " + std::to_string(i));
  const MethodReport& r = models[i];
  if (r.estimate.nk < 1) {
    throw ModelError("report: the " + r.method + " model has nk = " +
                     std::to_string(r.estimate.nk) +
                     " (feedthrough: b0 acts on u(t)); the GPC needs nk >= 1, select another "
                     "method or identify without --feedthrough");
  }
  controller::CarimaModel m;
  m.a = r.estimate.a;
  m.b = r.estimate.b;
  m.c = controller::Poly::Ones(1);  // the GPC's C/T filter is a design choice (paper: C = 1)
  m.nk = r.estimate.nk;
  m.ts = ts;
  m.integrating = options.integrating;
  m.input_unit = options.input_unit;
  m.output_unit = options.output_unit;
  m.source = {{"tool", "digitus-ident"},
              {"method", r.method},
              {"fit_id", num(r.fit_id)},
              {"fit_val", num(r.fit_val)},
              {"identification_data", id_name},
              {"validation_data", val_name},
              {"noise_C", vec(r.estimate.c)}};
  if (r.estimate.d.size() > 1) m.source["noise_D"] = vec(r.estimate.d);
  if (options.integrating) m.source["fit_val_position"] = num(r.fit_val_position);
  m.validate(false);
  return m;
}

nlohmann::json to_json(const Report& r) {
  nlohmann::json models = nlohmann::json::array();
  for (const auto& m : r.models) {
    const Estimate& e = m.estimate;
    nlohmann::json j;
    j["method"] = m.method;
    j["A"] = vec(e.a);
    j["B"] = vec(e.b);
    j["C"] = vec(e.c);
    j["nk"] = e.nk;
    j["fit_id"] = num(m.fit_id);
    j["fit_val"] = num(m.fit_val);
    j["fit_val_one_step"] = num(m.fit_val_one_step);
    if (r.options.x0_estimate) {
      j["fit_id_x0"] = num(m.fit_id_x0);
      j["fit_val_x0"] = num(m.fit_val_x0);
    }
    if (e.d.size() > 1) j["D"] = vec(e.d);
    if (m.method == "bj") {
      j["bj"] = {{"B", vec(e.b)}, {"F", vec(e.a)}, {"C", vec(deconv(e.c, e.a))},
                 {"D", vec(e.d)}};
    }
    if (m.method == "n4sid") {
      const SubspaceInfo& si = e.subspace;
      nlohmann::json scores = nlohmann::json::array();
      for (const auto& [i, rms] : si.horizon_scores) scores.push_back({{"horizon", i}, {"rms", num(rms)}});
      j["n4sid"] = {{"weighting", si.weighting},
                    {"order", si.order},
                    {"order_choice", si.order_choice},
                    {"order_singular_values", si.order_singular_values},
                    {"horizon", si.horizon},
                    {"horizon_choice", si.horizon_choice},
                    {"horizon_scores", scores},
                    {"feedthrough", si.feedthrough},
                    {"stabilised", si.stabilised},
                    {"max_pole_modulus_before", num(si.max_pole_modulus_before)}};
    }
    if (r.options.integrating) {
      j["fit_id_position"] = num(m.fit_id_position);
      j["fit_val_position"] = num(m.fit_val_position);
    }
    j["poles"] = complex_list(m.poles);
    j["zeros"] = complex_list(m.zeros);
    j["dc_gain"] = num(m.dc_gain);
    j["residual_whiteness_ok"] = m.residuals.whiteness_ok;
    j["residual_independence_ok"] = m.residuals.independence_ok;
    j["residual_bound"] = m.residuals.bound;
    j["residual_autocorr"] = vec(m.residuals.autocorr);
    j["noise_variance"] = e.noise_variance;
    j["condition"] = num(e.condition);
    j["iterations"] = e.iterations;
    if (e.covariance.size() > 0) j["std_errors"] = vec(e.covariance.diagonal().cwiseSqrt());
    if (!e.singular_values.empty()) j["singular_values"] = e.singular_values;
    j["warnings"] = e.warnings;
    models.push_back(j);
  }
  nlohmann::json out;
  out["models"] = models;
  out["selected"] = r.models.empty() ? "" : r.models[r.selected].method;
  out["ts"] = r.ts;
  out["integrating"] = r.options.integrating;
  out["identification_data"] = r.id_name;
  out["validation_data"] = r.val_name;
  if (r.has_search) {
    nlohmann::json rows = nlohmann::json::array();
    for (const auto& sc : r.search.scores) {
      rows.push_back({{"na", sc.s.na}, {"nb", sc.s.nb}, {"nk", sc.s.nk}, {"loss", sc.loss},
                      {"aic", sc.aic}, {"mdl", sc.mdl}});
    }
    out["order_search"] = {{"best", {{"na", r.search.best.na}, {"nb", r.search.best.nb},
                                     {"nk", r.search.best.nk}}},
                           {"criterion", r.search.criterion == Criterion::kAic   ? "aic"
                                         : r.search.criterion == Criterion::kMdl ? "mdl"
                                                                                 : "val"},
                           {"scores", rows}};
  }
  return out;
}

std::string table(const Report& r) {
  std::ostringstream os;
  const bool integ = r.options.integrating;
  os << "Percentage of agreement between measured and identified models (fit %, NRMSE)\n";
  os << std::left << std::setw(8) << "method" << std::right << std::setw(10) << "id data"
     << std::setw(12) << "validation" << std::setw(10) << "1-step";
  const bool x0 = r.options.x0_estimate;
  if (x0) os << std::setw(11) << "val (x0)";
  if (integ) os << std::setw(12) << "val (pos)";
  os << std::setw(12) << "DC gain" << std::setw(7) << "white" << "  poles\n";
  os << std::fixed;
  for (std::size_t k = 0; k < r.models.size(); ++k) {
    const auto& m = r.models[k];
    os << std::left << std::setw(8) << (m.method + (k == r.selected ? "*" : "")) << std::right
       << std::setprecision(2) << std::setw(9) << m.fit_id << "%" << std::setw(11) << m.fit_val
       << "%" << std::setw(9) << m.fit_val_one_step << "%";
    if (x0) os << std::setw(10) << m.fit_val_x0 << "%";
    if (integ) os << std::setw(11) << m.fit_val_position << "%";
    os << std::setprecision(4) << std::setw(12) << m.dc_gain << std::setw(7)
       << (m.residuals.whiteness_ok ? "yes" : "no") << "  " << complex_text(m.poles) << "\n";
  }
  os << "(* = selected; fits on " << (integ ? "output increments" : "the output")
     << " from a zero initial state" << (x0 ? ", val (x0) from the best initial state" : "")
     << "; validation = " << r.val_name << ")\n";
  for (const auto& m : r.models) {
    if (m.method != "n4sid") continue;
    const SubspaceInfo& si = m.estimate.subspace;
    os << "n4sid: order " << si.order << " (" << si.order_choice << "), horizon " << si.horizon
       << " block rows (" << si.horizon_choice << "), weighting " << si.weighting
       << (si.feedthrough ? ", D estimated (nk = " + std::to_string(m.estimate.nk) + ")" : "")
       << "\n";
    if (si.stabilised) {
      os << "n4sid: the subspace A was unstable (largest pole modulus " << std::setprecision(4)
         << si.max_pole_modulus_before
         << "); stabilised by A = Gamma^+ [Gamma_down; 0] (Maciejowski 1995)\n";
    }
  }
  return os.str();
}

}  // namespace digitus::ident
