#include "identification/evidence.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/parallel.h"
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

double SpreadScale(std::size_t n) {
  // t_{0.975, dof} for dof 1..30; beyond, the first terms of its expansion.
  static constexpr double kT[] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
                                  2.201,  2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
                                  2.080,  2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};
  if (n < 2) return 1.0;
  const std::size_t dof = n - 1;
  const double z = 1.959964;
  const double t = dof <= 30 ? kT[dof - 1] : z + (z * z * z + z) / (4.0 * static_cast<double>(dof));
  return t / z;
}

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

  // The folds: each training log left out in turn; a single log is cut into
  // kBlocks contiguous blocks, each left out in turn (a block jackknife).
  std::vector<WheelLog> parts = fit_logs;
  if (eo.leave_one_out && fit_logs.size() == 1 && fit_logs.front().size() >= kBlocks * 200) {
    const WheelLog& log = fit_logs.front();
    parts.clear();
    for (std::size_t k = 0; k < kBlocks; ++k)
      parts.push_back(log.Slice(k * log.size() / kBlocks, (k + 1) * log.size() / kBlocks));
    for (std::size_t k = 0; k < kBlocks; ++k) parts[k].name = log.name + " block " + std::to_string(k + 1);
    ev.blocks = true;
  }
  if (eo.leave_one_out && parts.size() >= 2) {
    ev.folds = static_cast<int>(parts.size());
    // Each refit starts where the full fit's starts ended: from its own
    // equation-error estimate and from every distinct minimum the full fit
    // found (those its space-filling starts reached included), so a fold can
    // reach the other minima, not only move the one the full data chose.
    IdentOptions fold_options = o;
    fold_options.extra_starts = 0;      // their minima are among the starts
    fold_options.nested_fixed.clear();  // its optimum is among the full fit's minima
    if (o.method != Method::kEquationError) {
      std::vector<std::array<double, kParamCount>> seen;
      for (const Minimum& m : r.minima) {
        if (m.failed) continue;
        const bool again = std::any_of(seen.begin(), seen.end(), [&](const auto& t) {
          for (int p : r.free)
            if (std::abs(t[p] - m.theta[p]) > 1e-3 * std::max(1.0, std::abs(t[p]))) return false;
          return true;
        });
        if (again) continue;
        seen.push_back(m.theta);
        fold_options.starts.push_back({"full-data minimum from " + m.start, m.theta, m.states});
      }
    }
    // The refits on every core, one Ceres thread each; each writes its
    // own slot, so the result does not depend on the thread count.
    fold_options.threads = 1;
    fold_options.start_threads = 1;
    // A refit serves the spread, whose own precision is far coarser than
    // the estimate's: it stops at a relative cost change of 1e-8 (the
    // estimates agree with fully converged refits to about 6 digits, at
    // 80 % of the time on the ten Husky runs).
    fold_options.function_tolerance = 1e-8;
    std::vector<std::array<double, kParamCount>> theta(parts.size());
    std::vector<std::string> failed(parts.size());
    ParallelFor(static_cast<int>(parts.size()), eo.threads, [&](int k) {
      std::vector<WheelLog> rest;
      for (std::size_t j = 0; j < parts.size(); ++j)
        if (j != static_cast<std::size_t>(k)) rest.push_back(parts[j]);
      // A full-data minimum is resumed whole: its segment start speeds
      // too, less the log left out (the blocks of one log are segmented
      // anew, so they start from the measured speeds).
      IdentOptions mine = fold_options;
      for (GivenStart& g : mine.starts) {
        if (ev.blocks || g.states.size() != parts.size()) {
          g.states.clear();
          continue;
        }
        g.states.erase(g.states.begin() + k);
      }
      try {
        theta[static_cast<std::size_t>(k)] = Identify(rest, mine).theta;
      } catch (const std::exception& e) {
        failed[static_cast<std::size_t>(k)] = e.what();
      }
    });
    for (std::size_t k = 0; k < parts.size(); ++k) {
      if (!failed[k].empty()) {
        ev.fold_notes.push_back("without " + parts[k].name + ": " + failed[k]);
        continue;
      }
      for (std::size_t a = 0; a < r.free.size(); ++a) ev.params[a].fold_estimates.push_back(theta[k][r.free[a]]);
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
    const double spread = p.spread_se * SpreadScale(n);
    p.used_se = std::max(p.local_se, spread);
    p.widened = spread > p.local_se;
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
  // A refit beyond the interval (1.96 standard errors, the spread's where
  // it is the wider): the refits disagree with the estimate further than
  // that interval admits, so the interval is widened to hold every refit;
  // the data's own disagreement is part of the uncertainty. A refit further
  // than kRefitTolerance of the value (the full fit chose a minimum the
  // others do not reach, say) leaves the parameter not determined.
  for (ParameterEvidence& p : ev.params) {
    const double value = r.theta[p.param], half = 1.96 * p.used_se;
    double furthest = 0.0;
    for (double f : p.fold_estimates) {
      furthest = std::max(furthest, std::abs(f - value));
      if (std::abs(f - value) > half) ++p.folds_outside;
    }
    if (p.folds_outside > 0) {
      p.used_se = furthest / 1.96;
      p.widened = true;
      p.held_refits = true;
    }
    p.refit_disagreement = std::abs(value) > 0.0 ? furthest / std::abs(value) : 0.0;
    if (p.refit_disagreement > kRefitTolerance) p.determined = false;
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
