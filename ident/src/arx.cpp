// ARX by QR least squares, instrumental variables, and the arxstruc/selstruc order search.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "digitus/common/error.hpp"
#include "digitus/controller/poly.hpp"
#include "digitus/ident/evaluate.hpp"
#include "digitus/ident/methods.hpp"
#include "tsqr.hpp"

namespace digitus::ident {
namespace {

constexpr double kConditionWarn = 1e8;

void check_record(const Eigen::VectorXd& y, const Eigen::VectorXd& u, const Structure& s,
                  const char* who) {
  s.validate();
  if (y.size() != u.size()) {
    throw DataError(std::string(who) + ": y has " + std::to_string(y.size()) + " samples, u has " +
                    std::to_string(u.size()));
  }
  const Eigen::Index p = s.na + s.nb;
  const Eigen::Index t0 = std::max<Eigen::Index>(s.na, s.nk + s.nb - 1);
  if (y.size() - t0 < 2 * p + 1) {
    throw DataError(std::string(who) + ": " + std::to_string(y.size()) +
                    " samples are too few for na=" + std::to_string(s.na) +
                    " nb=" + std::to_string(s.nb) + " nk=" + std::to_string(s.nk));
  }
}

// Regressor of A y = z^-nk B u (Ljung eq. 4.12): rows t = t0..N-1,
// phi(t) = [-y(t-1) .. -y(t-na), u(t-nk) .. u(t-nk-nb+1)] built from signal `x` for the AR part.
Eigen::MatrixXd regressor(const Eigen::VectorXd& x, const Eigen::VectorXd& u, const Structure& s,
                          Eigen::Index t0) {
  const Eigen::Index n = x.size() - t0;
  Eigen::MatrixXd phi(n, s.na + s.nb);
  for (int i = 1; i <= s.na; ++i) phi.col(i - 1) = -x.segment(t0 - i, n);
  for (int j = 0; j < s.nb; ++j) phi.col(s.na + j) = u.segment(t0 - s.nk - j, n);
  return phi;
}

Estimate unpack(const Eigen::VectorXd& theta, const Structure& s) {
  Estimate e;
  e.a = Poly::Ones(s.na + 1);
  e.a.tail(s.na) = theta.head(s.na);
  e.b = theta.segment(s.na, s.nb);
  e.c = Poly::Ones(1);
  e.nk = s.nk;
  return e;
}

double condition_of_r(const Eigen::MatrixXd& r) {
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(r);
  const auto& sv = svd.singularValues();
  if (sv.size() == 0) return 1.0;
  const double smin = sv[sv.size() - 1];
  return smin > 0.0 ? sv[0] / smin : std::numeric_limits<double>::infinity();
}

std::string structure_text(const Structure& s) {
  return "na=" + std::to_string(s.na) + " nb=" + std::to_string(s.nb) + " nk=" + std::to_string(s.nk);
}

}  // namespace

void Structure::validate() const {
  if (na < 0 || na > 50) throw ConfigError("structure: na must be in 0..50, got " + std::to_string(na));
  if (nb < 1 || nb > 50) throw ConfigError("structure: nb must be in 1..50, got " + std::to_string(nb));
  if (nk < 0 || nk > 200) throw ConfigError("structure: nk must be in 0..200, got " + std::to_string(nk));
}

void OrderRange::validate() const {
  if (na_min < 0 || na_max < na_min) throw ConfigError("order range: need 0 <= na_min <= na_max");
  if (nb_min < 1 || nb_max < nb_min) throw ConfigError("order range: need 1 <= nb_min <= nb_max");
  if (nk_min < 0 || nk_max < nk_min) throw ConfigError("order range: need 0 <= nk_min <= nk_max");
  if ((na_max - na_min + 1) * (nb_max - nb_min + 1) * (nk_max - nk_min + 1) > 2000) {
    throw ConfigError("order range: more than 2000 structures; narrow the ranges");
  }
}

Criterion criterion_from_string(const std::string& s) {
  if (s == "aic") return Criterion::kAic;
  if (s == "mdl") return Criterion::kMdl;
  if (s == "val") return Criterion::kValidation;
  throw ConfigError("criterion must be aic, mdl or val, got '" + s + "'");
}

Estimate arx(const Eigen::VectorXd& y, const Eigen::VectorXd& u, const Structure& s) {
  check_record(y, u, s, "arx");
  const Eigen::Index t0 = std::max<Eigen::Index>(s.na, s.nk + s.nb - 1);
  const Eigen::Index n = y.size() - t0;
  const Eigen::Index p = s.na + s.nb;
  // Least squares on the Householder QR of [Phi | Y] (never the normal equations), computed
  // block-wise so the regressor is never stored: R = [R11 q; 0 rho], theta = R11^-1 q,
  // residual sum of squares rho^2 (Golub & Van Loan, section 5.3.3).
  const Eigen::MatrixXd rr = detail::tsqr_r(
      n, p + 1, [&](Eigen::Index first, Eigen::Index rows, auto& blk) {
        const Eigen::Index t = t0 + first;
        for (int i = 1; i <= s.na; ++i) blk.col(i - 1) = -y.segment(t - i, rows);
        for (int j = 0; j < s.nb; ++j) blk.col(s.na + j) = u.segment(t - s.nk - j, rows);
        blk.col(p) = y.segment(t, rows);
      });
  const Eigen::MatrixXd r = rr.topLeftCorner(p, p);
  const double cond = condition_of_r(r);
  Eigen::VectorXd theta;
  double rss = 0.0;
  if (!std::isfinite(cond) || cond > 1e15) {
    // Rank deficient (e.g. an input that does not excite the structure): minimum-norm answer.
    const Eigen::MatrixXd phi = regressor(y, u, s, t0);
    theta = phi.completeOrthogonalDecomposition().solve(y.tail(n));
    rss = (y.tail(n) - phi * theta).squaredNorm();
  } else {
    theta = r.triangularView<Eigen::Upper>().solve(rr.col(p).head(p));
    rss = rr(p, p) * rr(p, p);
  }
  Estimate out = unpack(theta, s);
  out.condition = cond;
  const double dof = static_cast<double>(std::max<Eigen::Index>(1, n - p));
  out.noise_variance = rss / dof;
  if (std::isfinite(cond) && cond <= 1e15) {
    const Eigen::MatrixXd rinv =
        r.triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(p, p));
    out.covariance = out.noise_variance * rinv * rinv.transpose();
  }
  if (!(cond <= kConditionWarn)) {
    std::ostringstream os;
    os << "arx " << structure_text(s) << ": regressor condition number " << cond
       << " > 1e8; the estimate is ill-conditioned (input not exciting enough, or the order is "
          "too high)";
    out.warnings.push_back(os.str());
  }
  return out;
}

Estimate iv(const Eigen::VectorXd& y, const Eigen::VectorXd& u, const Structure& s, int iterations) {
  check_record(y, u, s, "iv");
  if (iterations < 1) throw ConfigError("iv: iterations must be >= 1");
  Estimate cur = arx(y, u, s);
  const Eigen::Index t0 = std::max<Eigen::Index>(s.na, s.nk + s.nb - 1);
  const Eigen::Index n = y.size() - t0;
  const Eigen::Index p = s.na + s.nb;
  const double dn = static_cast<double>(n);
  // Regressor columns are shifted signals: products of two of them are segment dot products,
  // so the N x p regressor and instrument matrices are never formed (memory bound otherwise).
  struct Col {
    const Eigen::VectorXd* v;
    Eigen::Index lag;
    double sign;
  };
  auto columns = [&](const Eigen::VectorXd& x, const Eigen::VectorXd& uu) {
    std::vector<Col> c;
    for (int i = 1; i <= s.na; ++i) c.push_back({&x, i, -1.0});
    for (int j = 0; j < s.nb; ++j) c.push_back({&uu, s.nk + j, 1.0});
    return c;
  };
  auto seg = [&](const Col& c) { return c.v->segment(t0 - c.lag, n); };
  const Poly one = Poly::Ones(1);
  for (int it = 0; it < iterations; ++it) {
    if (s.na > 0 && !controller::is_stable(cur.a)) {
      cur.warnings.push_back("iv: the instrument model is unstable; stopped at iteration " +
                             std::to_string(it));
      break;
    }
    // Simplified refined IV (Young's SRIV; Ljung eq. 7.118 with prefilter L = 1/A): data and
    // instruments prefiltered by the current 1/A, instruments from the noise-free simulated
    // output x = B/A u. The prefilter lowers the variance of plain IV considerably.
    const Eigen::VectorXd x = controller::simulate(cur.a, cur.b, s.nk, u);
    const Eigen::VectorXd yf = controller::simulate(cur.a, one, 0, y);
    const Eigen::VectorXd uf = controller::simulate(cur.a, one, 0, u);
    const Eigen::VectorXd xf = controller::simulate(cur.a, one, 0, x);
    const auto pc = columns(yf, uf), zc = columns(xf, uf);
    Eigen::MatrixXd m(p, p), zz(p, p);
    Eigen::VectorXd rhs(p);
    for (Eigen::Index r = 0; r < p; ++r) {
      for (Eigen::Index c = 0; c < p; ++c) {
        m(r, c) = zc[r].sign * pc[c].sign * seg(zc[r]).dot(seg(pc[c])) / dn;
        zz(r, c) = zc[r].sign * zc[c].sign * seg(zc[r]).dot(seg(zc[c])) / dn;
      }
      rhs[r] = zc[r].sign * seg(zc[r]).dot(yf.segment(t0, n)) / dn;
    }
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(m);
    const Eigen::VectorXd theta = qr.solve(rhs);
    Estimate next = unpack(theta, s);
    next.warnings = cur.warnings;
    if (s.na > 0 && !controller::is_stable(next.a)) {
      cur.warnings.push_back("iv: iteration " + std::to_string(it + 1) +
                             " gave an unstable model; the previous estimate is kept");
      break;
    }
    next.condition = std::abs(qr.maxPivot() / qr.matrixR()(p - 1, p - 1));
    next.iterations = it + 1;
    // Equation error A y - z^-nk B u of the new estimate.
    const Eigen::VectorXd w = controller::simulate(one, next.a, 0, y) -
                              controller::simulate(one, next.b, s.nk, u);
    next.noise_variance =
        w.tail(n).squaredNorm() / static_cast<double>(std::max<Eigen::Index>(1, n - p));
    // Asymptotic IV covariance sigma^2 M^-1 (Z'Z/N) M^-T / N.
    const Eigen::MatrixXd minv = qr.inverse();
    next.covariance = next.noise_variance * minv * zz * minv.transpose() / dn;
    cur = next;
  }
  return cur;
}

OrderSearch arx_order_search(const Eigen::VectorXd& y, const Eigen::VectorXd& u,
                             const Eigen::VectorXd& yv, const Eigen::VectorXd& uv,
                             const OrderRange& range, Criterion criterion) {
  range.validate();
  OrderSearch out;
  out.criterion = criterion;
  // Score every structure on the same validation samples (skip the longest start-up).
  const Eigen::Index skip =
      std::max<Eigen::Index>(range.na_max, range.nk_max + range.nb_max - 1);
  if (yv.size() != uv.size() || yv.size() <= skip + 1) {
    throw DataError("order search: validation data too short or u/y sizes differ");
  }
  double best = std::numeric_limits<double>::infinity();
  for (int na = range.na_min; na <= range.na_max; ++na) {
    for (int nb = range.nb_min; nb <= range.nb_max; ++nb) {
      for (int nk = range.nk_min; nk <= range.nk_max; ++nk) {
        const Structure s{na, nb, nk};
        const Estimate e = arx(y, u, s);
        const Eigen::VectorXd pred = predict_one_step(e, yv, uv);
        const Eigen::Index nv = yv.size() - skip;
        const double v = (yv.tail(nv) - pred.tail(nv)).squaredNorm() / static_cast<double>(nv);
        const double d = na + nb;
        const double n_est =
            static_cast<double>(y.size() - std::max<Eigen::Index>(na, nk + nb - 1));
        OrderScore sc;
        sc.s = s;
        sc.loss = v;
        sc.aic = std::log(v * (1.0 + 2.0 * d / n_est));  // selstruc 'aic'
        sc.mdl = v * (1.0 + d * std::log(n_est) / n_est);  // selstruc 'mdl'
        out.scores.push_back(sc);
        const double score = criterion == Criterion::kAic   ? sc.aic
                             : criterion == Criterion::kMdl ? sc.mdl
                                                            : sc.loss;
        if (score < best) {
          best = score;
          out.best = s;
        }
      }
    }
  }
  return out;
}

}  // namespace digitus::ident
