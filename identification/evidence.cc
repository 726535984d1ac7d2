#include "identification/evidence.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "identification/prediction.h"

namespace asmc::ident {
namespace {

double PooledFit(const std::vector<WheelLog>& logs, const std::array<double, kParamCount>& theta,
                 const IdentOptions& o, int substeps, int horizon) {
  PredictionScore pooled;
  for (const WheelLog& log : logs) {
    // Up to about 2000 starts per log: the scan repeats this for every
    // parameter and scale.
    const int stride = std::max<int>(1, static_cast<int>(log.size() / 2000));
    pooled.Add(PredictAhead(log, theta, o.mode, o.r, o.b, o.coulomb_width, substeps, {horizon}, stride).front());
  }
  return pooled.FitPercent();
}

}  // namespace

Evidence AssessEvidence(const std::vector<WheelLog>& fit_logs, const std::vector<WheelLog>& scored,
                        const IdentOptions& o, const IdentResult& r, int substeps, int horizon,
                        const EvidenceOptions& eo) {
  Evidence ev;
  ev.horizon = horizon;
  ev.threshold_points = eo.threshold_points;
  ev.scales = eo.scales;
  ev.params.resize(r.free.size());
  for (std::size_t a = 0; a < r.free.size(); ++a) {
    ev.params[a].param = r.free[a];
    ev.params[a].local_se = r.has_covariance ? r.std_error[a] : 0.0;
  }

  if (eo.leave_one_out && fit_logs.size() >= 2) {
    ev.folds = static_cast<int>(fit_logs.size());
    // Each refit starts output error from the full-data estimate, so the
    // spread says how that minimum moves with the data.
    IdentOptions fold_options = o;
    fold_options.extra_starts = 0;
    if (o.method != Method::kEquationError) {
      fold_options.method = Method::kOutputError;
      for (int p : r.free)
        fold_options.params[p].value = std::clamp(r.theta[p], o.params[p].lo, o.params[p].hi);
    }
    for (std::size_t k = 0; k < fit_logs.size(); ++k) {
      std::vector<WheelLog> rest;
      for (std::size_t j = 0; j < fit_logs.size(); ++j)
        if (j != k) rest.push_back(fit_logs[j]);
      try {
        const IdentResult f = Identify(rest, fold_options);
        for (std::size_t a = 0; a < r.free.size(); ++a) ev.params[a].fold_estimates.push_back(f.theta[r.free[a]]);
      } catch (const std::exception& e) {
        ev.fold_notes.push_back("without " + fit_logs[k].name + ": " + e.what());
      }
    }
  }
  for (ParameterEvidence& p : ev.params) {
    const std::size_t n = p.fold_estimates.size();
    if (n >= 2) {
      double mean = 0.0;
      for (double v : p.fold_estimates) mean += v / static_cast<double>(n);
      double ss = 0.0;
      for (double v : p.fold_estimates) ss += (v - mean) * (v - mean);
      p.spread_se = std::sqrt(static_cast<double>(n - 1) / static_cast<double>(n) * ss);
    }
    p.used_se = std::max(p.local_se, p.spread_se);
    p.widened = p.spread_se > p.local_se;
  }

  if (horizon > 0 && !scored.empty()) {
    ev.base_fit = PooledFit(scored, r.theta, o, substeps, horizon);
    if (!std::isfinite(ev.base_fit)) {
      // The estimate's own predictions diverge: no parameter is borne out.
      ev.diverged = true;
      for (ParameterEvidence& p : ev.params) {
        p.fit_change = std::numeric_limits<double>::quiet_NaN();
        p.determined = false;
      }
      return ev;
    }
    for (ParameterEvidence& p : ev.params) {
      const double value = r.theta[p.param];
      const double start = o.params[p.param].value;
      const double base = std::abs(value) > 1e-12 ? value : start;
      if (!(std::abs(base) > 1e-12)) {  // 0, and no scale to try: not assessed
        p.fit_change = std::numeric_limits<double>::quiet_NaN();
        continue;
      }
      p.fit_change = 0.0;
      for (int s = 0; s < 2; ++s) {
        std::array<double, kParamCount> theta = r.theta;
        theta[p.param] = eo.scales[s] * base;
        // Stiffer models need more steps to stay stable when simulated.
        const int steps =
            std::max(substeps, StableSubsteps(theta, o.mode, o.r, o.b, o.coulomb_width, scored.front().dt));
        p.scaled_fit[s] = PooledFit(scored, theta, o, steps, horizon);
        const double change = std::isfinite(p.scaled_fit[s]) ? std::abs(p.scaled_fit[s] - ev.base_fit)
                                                             : std::numeric_limits<double>::infinity();
        p.fit_change = std::max(p.fit_change, change);
      }
      p.determined = p.fit_change >= eo.threshold_points;
    }
  }
  return ev;
}

void UseWiderErrors(const Evidence& ev, IdentResult& r) {
  if (!r.has_covariance) return;
  for (std::size_t a = 0; a < ev.params.size() && a < r.std_error.size(); ++a) {
    const ParameterEvidence& p = ev.params[a];
    if (!p.widened || !(p.local_se > 0.0)) continue;
    const double f = p.used_se / p.local_se;
    r.std_error[a] = p.used_se;
    const auto i = static_cast<Eigen::Index>(a);
    r.covariance.row(i) *= f;
    r.covariance.col(i) *= f;
  }
}

}  // namespace asmc::ident
