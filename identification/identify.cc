#include "identification/identify.h"

#include "core/parallel.h"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "identification/residuals.h"

namespace asmc::ident {

const char* ToString(Method m) { return NameOf(kMethodNames, m); }

const char* ToString(Loss l) { return NameOf(kLossNames, l); }

WheelLog WheelLog::Slice(std::size_t begin, std::size_t end) const {
  WheelLog s;
  s.name = name;
  s.dt = dt;
  end = std::min(end, size());
  s.t.assign(t.begin() + static_cast<long>(begin), t.begin() + static_cast<long>(end));
  for (int i = 0; i < 2; ++i) {
    s.omega[i].assign(omega[i].begin() + static_cast<long>(begin), omega[i].begin() + static_cast<long>(end));
    s.tau[i].assign(tau[i].begin() + static_cast<long>(begin), tau[i].begin() + static_cast<long>(end));
  }
  return s;
}

std::string IdentOptions::Validate() const {
  std::ostringstream os;
  if (!(r > 0.0 && std::isfinite(r)))
    os << "r: must be a finite number > 0 (got " << r << ")";
  else if (!(b > 0.0 && std::isfinite(b)))
    os << "b: must be a finite number > 0 (got " << b << ")";
  else if (!(coulomb_width > 0.0 && std::isfinite(coulomb_width)))
    os << "coulomb_width: must be a finite number > 0 (got " << coulomb_width << ")";
  else if (!(segment_length > 0.0 && std::isfinite(segment_length)))
    os << "segment_length: must be a finite number > 0 (got " << segment_length << ")";
  else if (substeps < 0 || substeps > 1000)
    os << "substeps: must be a whole number in [1, 1000], or 0 for automatic (got " << substeps << ")";
  else if (!(continuity_weight >= 0.0 && std::isfinite(continuity_weight)))
    os << "continuity_weight: must be a finite number >= 0 (got " << continuity_weight << ")";
  else if (method == Method::kPredictionError && (prediction_horizon < 1 || prediction_horizon > 100000))
    os << "prediction_horizon: must be a whole number of samples in [1, 100000] (got " << prediction_horizon << ")";
  else if (extra_starts < 0 || extra_starts > 1000)
    os << "starts: must be a whole number of extra starts in [0, 1000] (got " << extra_starts << ")";
  else if (std::any_of(nested_fixed.begin(), nested_fixed.end(),
                       [this](int p) { return p < 0 || p >= kParamCount || params[p].fixed; }))
    os << "nested_fixed: each must be a free parameter";
  else if (!(minima_cost_tolerance >= 0.0 && std::isfinite(minima_cost_tolerance)))
    os << "minima_cost_tolerance: must be a finite number >= 0 (got " << minima_cost_tolerance << ")";
  else if (loss != Loss::kNone && !(loss_scale > 0.0 && std::isfinite(loss_scale)))
    os << "loss_scale: must be a finite number > 0 (got " << loss_scale << ")";
  else if (!(rank_tolerance > 0.0 && rank_tolerance < 1.0))
    os << "rank_tolerance: must be in (0, 1) (got " << rank_tolerance << ")";
  else if (max_iterations < 1)
    os << "max_iterations: must be at least 1 (got " << max_iterations << ")";
  else if (std::string m = differentiator.Validate(); !m.empty())
    os << "differentiator." << m;
  if (!os.str().empty()) return os.str();
  for (int p = 0; p < kParamCount; ++p) {
    const ParamSpec& s = params[p];
    if (!std::isfinite(s.value))
      os << kParamNames[p] << ": the value must be finite";
    else if (s.lo > s.hi)
      os << kParamNames[p] << ": lower bound " << s.lo << " is above upper bound " << s.hi;
    else if (s.value < s.lo || s.value > s.hi)
      os << kParamNames[p] << ": " << (s.fixed ? "fixed" : "start") << " value " << s.value
         << " is outside its bounds [" << s.lo << ", " << s.hi << "]";
    else if (s.has_prior && !(s.prior_sd > 0.0 && std::isfinite(s.prior_sd) && std::isfinite(s.prior_mean)))
      os << kParamNames[p] << ": a prior needs a finite mean and a standard deviation > 0";
    if (!os.str().empty()) return os.str();
  }
  return {};
}

std::array<ParamSpec, kParamCount> DefaultParams(const PlatformParams& start, Parametrisation mode) {
  std::array<ParamSpec, kParamCount> p;
  const auto theta = ThetaOf(start);
  for (int i = 0; i < kParamCount; ++i) {
    p[i].value = theta[i];
    p[i].fixed = true;
  }
  auto free = [&](int i, double lo) {
    p[i].fixed = false;
    p[i].lo = lo;
  };
  if (mode == Parametrisation::kBase) {
    free(kHsum, 1e-9);  // H positive definite
    free(kHdiff, 1e-9);
  } else {
    free(kMc, 1e-9);
    free(kIzzc, 1e-9);
  }
  for (int i : {kFv1, kFv2, kFs1, kFs2}) free(i, 0.0);
  for (int i : {kMc, kIzzc, kIyy, kMw, kIzzw}) p[i].lo = 1e-9;
  p[kFturn].lo = 0.0;  // fixed unless --free F_turn: it dissipates, so it is never negative
  return p;
}

namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// One assembled least-squares problem and what is needed to analyse it.
/// Ceres solves for `x`, the free parameters packed (detail::Packing);
/// `theta` is the whole vector, updated from `x` after each solve.
struct Fit {
  detail::Packing pack;  // before the problem: its residuals point here
  std::array<double, kParamCount> x{};
  detail::ResidualSet set;  // before the problem too: it holds the residuals' functors
  ceres::Problem problem;
  std::array<double, kParamCount> theta{};
  std::deque<std::array<double, 2>> states;
  std::vector<int> free;
  double scale = 1.0;
  bool has_priors = false;
  ceres::Solver::Summary summary;  ///< of the last pass of Solve
  int iterations = 0;               ///< over all passes
  /// A block entry that rose from `from` to `to` while the solve spent its
  /// iterations (BoundWatch::Runaways).
  struct Runaway {
    int entry;
    double from, to;
  };
  std::vector<Runaway> runaway;
  void Unpack() { pack.Unpack(x.data(), theta.data()); }
  /// The segment start speeds, one list per log.
  SegmentStates LogStates() const {
    SegmentStates out;
    std::size_t k = 0;
    for (std::size_t n : set.log_states) {
      out.emplace_back(states.begin() + static_cast<long>(k), states.begin() + static_cast<long>(k + n));
      k += n;
    }
    return out;
  }
};

/// Prior (x_a - mean) / sd on block entry a, in units of its standard deviation.
class PriorCost final : public ceres::CostFunction {
 public:
  PriorCost(int entry, int block, double mean, double sd) : entry_(entry), block_(block), mean_(mean), sd_(sd) {
    set_num_residuals(1);
    mutable_parameter_block_sizes()->push_back(block);
  }
  bool Evaluate(double const* const* params, double* residual, double** jacobians) const override {
    residual[0] = (params[0][entry_] - mean_) / sd_;
    if (jacobians && jacobians[0]) {
      std::fill(jacobians[0], jacobians[0] + block_, 0.0);
      jacobians[0][entry_] = 1.0 / sd_;
    }
    return true;
  }

 private:
  int entry_, block_;
  double mean_, sd_;
};

std::vector<int> FreeParams(const IdentOptions& o) {
  std::vector<int> free;
  for (int p = 0; p < kParamCount; ++p)
    if (UsedBy(o.mode, p) && !o.params[p].fixed) free.push_back(p);
  return free;
}

std::unique_ptr<Fit> Assemble(Method method, const std::vector<WheelLog>& logs,
                              const std::vector<std::array<std::vector<double>, 2>>& omega_dot,
                              const IdentOptions& o, const std::array<double, kParamCount>& start,
                              double scale, bool with_priors, const SegmentStates* states = nullptr) {
  auto fit = std::make_unique<Fit>();
  fit->theta = start;
  fit->scale = scale;
  fit->free = FreeParams(o);
  fit->pack = detail::Packing(start, fit->free);
  fit->x = fit->pack.Pack(start);
  double* x = fit->x.data();
  if (method == Method::kEquationError)
    detail::AddEquationError(fit->problem, x, fit->pack, logs, omega_dot, o, scale, fit->set);
  else
    detail::AddOutputError(fit->problem, x, fit->pack, logs, o, scale, fit->states, fit->set, states);
  const int nf = fit->pack.count;
  if (with_priors) {
    for (int a = 0; a < nf; ++a) {
      const ParamSpec& s = o.params[fit->free[static_cast<std::size_t>(a)]];
      if (!s.has_prior) continue;
      fit->set.other.push_back(fit->problem.AddResidualBlock(
          new PriorCost(a, fit->pack.block, s.prior_mean, s.prior_sd), nullptr, x));
      fit->has_priors = true;
    }
  }
  std::vector<int> padding;
  for (int a = nf; a < fit->pack.block; ++a) padding.push_back(a);
  if (!padding.empty()) fit->problem.SetManifold(x, new ceres::SubsetManifold(fit->pack.block, padding));
  for (int a = 0; a < nf; ++a) {
    const ParamSpec& s = o.params[fit->free[static_cast<std::size_t>(a)]];
    if (std::isfinite(s.lo)) fit->problem.SetParameterLowerBound(x, a, s.lo);
    if (std::isfinite(s.hi)) fit->problem.SetParameterUpperBound(x, a, s.hi);
  }
  return fit;
}

/// Ceres keeps a bound by projecting each step back into the box, while
/// its trust-region model promises the decrease of the step it computed.
/// Near a minimum with an entry on its bound every step then gains about a
/// tenth of its promise, the region shrinks by 0.7 an iteration, and the
/// solve crawls on for tens of Jacobians that change nothing. This callback
/// ends a pass once the same entries have sat on their bounds for
/// kSettled successful iterations; Solve then holds them there.
class BoundWatch final : public ceres::IterationCallback {
 public:
  static constexpr int kSettled = 3;
  BoundWatch(const double* x, const std::vector<std::pair<double, double>>& box, const std::vector<bool>& held)
      : x_(x), box_(box), held_(held) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& it) override {
    if (!it.step_is_successful) return ceres::SOLVER_CONTINUE;
    trail_.push_back({it.cost, std::vector<double>(x_, x_ + box_.size())});
    if (!may_stop_) return ceres::SOLVER_CONTINUE;
    const std::vector<int> now = OnBound();
    settled_ = !now.empty() && now == last_ ? settled_ + 1 : (now.empty() ? 0 : 1);
    last_ = now;
    if (settled_ < kSettled) return ceres::SOLVER_CONTINUE;
    stopped_ = true;
    return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
  }
  /// The entries not yet held that sit on a bound.
  std::vector<int> OnBound() const {
    std::vector<int> on;
    for (std::size_t a = 0; a < box_.size(); ++a) {
      if (held_[a]) continue;
      const auto [lo, hi] = box_[a];
      if (AtBound(x_[a], lo) || AtBound(x_[a], hi)) on.push_back(static_cast<int>(a));
    }
    return on;
  }
  bool stopped() const { return stopped_; }
  void NeverStop() { may_stop_ = false; }
  /// The entries that rose tenfold or more over the pass while its second
  /// half changed the cost by under 1e-6 of itself: a pass that spent its
  /// iterations sliding a parameter towards infinity.
  std::vector<Fit::Runaway> Runaways() const {
    std::vector<Fit::Runaway> out;
    if (trail_.size() < 10) return out;
    const auto& [first_cost, first] = trail_.front();
    const double mid_cost = trail_[trail_.size() / 2].first;
    const auto& [end_cost, end] = trail_.back();
    if (!(std::abs(mid_cost - end_cost) <= 1e-6 * std::abs(end_cost))) return out;
    for (std::size_t a = 0; a < end.size(); ++a)
      if (!held_[a] && std::abs(end[a]) >= 10.0 * std::abs(first[a]) && std::abs(end[a]) > 0.0)
        out.push_back({static_cast<int>(a), first[a], end[a]});
    return out;
  }
  static bool AtBound(double v, double bound) {
    return std::isfinite(bound) && std::abs(v - bound) <= 1e-12 * std::max(1.0, std::abs(bound));
  }

 private:
  const double* x_;
  const std::vector<std::pair<double, double>>& box_;
  const std::vector<bool>& held_;
  std::vector<int> last_;
  int settled_ = 0;
  bool stopped_ = false;
  bool may_stop_ = true;
  std::vector<std::pair<double, std::vector<double>>> trail_;  ///< cost and entries, per successful iteration
};

/// Holds the padding of the packed block and the entries `held` constant.
void HoldEntries(Fit& fit, const std::vector<bool>& held) {
  double* x = fit.x.data();
  std::vector<int> constant;
  for (std::size_t a = 0; a < held.size(); ++a)
    if (held[a]) constant.push_back(static_cast<int>(a));
  for (int a = fit.pack.count; a < fit.pack.block; ++a) constant.push_back(a);
  if (static_cast<int>(constant.size()) == fit.pack.block) {
    fit.problem.SetParameterBlockConstant(x);
    return;
  }
  fit.problem.SetParameterBlockVariable(x);
  fit.problem.SetManifold(x, constant.empty() ? nullptr : new ceres::SubsetManifold(fit.pack.block, constant));
}

/// An active-set solve: passes of Ceres, each ended by BoundWatch once
/// entries settle on their bounds; those are held there and the rest solved
/// on. At the end of a pass that converges, an entry held whose gradient
/// points into the box (the cost falls moving off the bound) is released
/// and the solve goes on, so what is returned is a minimum of the bounded
/// problem. The last of kPasses is a plain Ceres solve with nothing held.
void Solve(Fit& fit, Method method, const IdentOptions& o) {
  ceres::Solver::Options so;
  so.max_num_iterations = o.max_iterations;
  so.linear_solver_type =
      method == Method::kEquationError ? ceres::DENSE_NORMAL_CHOLESKY : ceres::SPARSE_NORMAL_CHOLESKY;
  so.function_tolerance = o.function_tolerance;
  so.gradient_tolerance = 1e-14;
  so.parameter_tolerance = 1e-13;
  so.num_threads = o.threads > 0 ? o.threads : HardwareThreads();  // 0: all cores
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  so.update_state_every_iteration = true;  // BoundWatch reads the entries
  const int nf = fit.pack.count;
  std::vector<std::pair<double, double>> box(static_cast<std::size_t>(nf));
  for (int a = 0; a < nf; ++a) {
    const ParamSpec& s = o.params[fit.free[static_cast<std::size_t>(a)]];
    box[static_cast<std::size_t>(a)] = {s.lo, s.hi};
  }
  std::vector<bool> held(static_cast<std::size_t>(nf), false);
  const std::vector<bool> none = held;
  constexpr int kPasses = 4;
  fit.iterations = 0;
  for (int pass = 0; pass < kPasses; ++pass) {
    const bool last = pass + 1 == kPasses;
    if (last) held = none;
    HoldEntries(fit, held);
    BoundWatch watch(fit.x.data(), box, held);
    if (last) watch.NeverStop();
    so.callbacks.assign(1, &watch);
    so.max_num_iterations = std::max(1, o.max_iterations - fit.iterations);  // the budget is the whole solve's
    ceres::Solve(so, &fit.problem, &fit.summary);
    fit.iterations += static_cast<int>(fit.summary.iterations.size()) - 1;
    if (fit.summary.termination_type == ceres::NO_CONVERGENCE) {  // the whole budget spent
      fit.runaway = watch.Runaways();
      break;
    }
    if (fit.summary.termination_type == ceres::FAILURE || !std::isfinite(fit.summary.final_cost) || last) break;
    if (watch.stopped()) {
      for (int a : watch.OnBound()) held[static_cast<std::size_t>(a)] = true;
      continue;
    }
    if (held == none) break;
    // Converged with entries held: keep those the gradient presses onto
    // their bounds (a fall of the cost by more than 1e-12 of it, moving
    // 1e-6 of the bound's scale into the box, releases one).
    HoldEntries(fit, none);
    ceres::Problem::EvaluateOptions eo;
    eo.parameter_blocks.push_back(fit.x.data());
    double cost = 0.0;
    std::vector<double> gradient;
    if (!fit.problem.Evaluate(eo, &cost, nullptr, &gradient, nullptr)) break;
    bool released = false;
    for (int a = 0; a < nf; ++a) {
      const auto i = static_cast<std::size_t>(a);
      if (!held[i]) continue;
      const auto [lo, hi] = box[i];
      const double inward = BoundWatch::AtBound(fit.x[i], lo) ? 1.0 : -1.0;
      const double step = 1e-6 * std::max(1.0, std::abs(inward > 0 ? lo : hi));
      if (-inward * gradient[i] * step > 1e-12 * std::max(cost, 1e-300)) {
        held[i] = false;
        released = true;
      }
    }
    if (!released) break;
  }
  HoldEntries(fit, none);
  fit.Unpack();
  if (fit.summary.termination_type == ceres::FAILURE || !std::isfinite(fit.summary.final_cost)) {
    throw FitError(
        std::string(method == Method::kEquationError ? "equation error" : "output error") +
        " failed: " + fit.summary.message +
        (method == Method::kOutputError
             ? " (the simulated speeds diverge from the start values: bound H_sum and H_diff away from 0, "
               "raise --substeps, or widen --coulomb-width)"
             : ""));
  }
}

/// Sum of squares of the data residuals, in the data's own units.
double DataSquares(Fit& fit) {
  ceres::Problem::EvaluateOptions eo;
  eo.residual_blocks = fit.set.data;
  double cost = 0.0;
  if (!fit.problem.Evaluate(eo, &cost, nullptr, nullptr, nullptr) || !std::isfinite(cost))
    throw FitError("the residuals are not finite at the solution");
  return 2.0 * cost * fit.scale * fit.scale;
}

int Nuisance(const Fit& fit) { return static_cast<int>(2 * fit.states.size()); }

/// Reduced information matrix of the free parameters (nuisance segment
/// states eliminated by a Schur complement), from J^T J of the whole problem
/// (priors and continuity terms included). Its inverse is the covariance.
Eigen::MatrixXd ReducedInformation(Fit& fit) {
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks.push_back(fit.x.data());
  for (auto& s : fit.states) eo.parameter_blocks.push_back(s.data());
  ceres::CRSMatrix crs;
  double cost = 0.0;
  if (!fit.problem.Evaluate(eo, &cost, nullptr, nullptr, &crs))
    throw FitError("the Jacobian could not be evaluated at the solution");
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(crs.values.size());
  for (int row = 0; row < crs.num_rows; ++row)
    for (int k = crs.rows[row]; k < crs.rows[row + 1]; ++k)
      trip.emplace_back(row, crs.cols[k], crs.values[k]);
  Eigen::SparseMatrix<double> J(crs.num_rows, crs.num_cols);
  J.setFromTriplets(trip.begin(), trip.end());
  const Eigen::SparseMatrix<double> M = (J.transpose() * J).pruned();
  // A model that diverges on the data (a fixed value that makes it
  // unstable) gives an information matrix that is not finite: the data's
  // fault, said as such, not a singular solve.
  for (int k = 0; k < M.nonZeros(); ++k)
    if (!std::isfinite(M.valuePtr()[k]))
      throw FitError(
          "the fitted model diverges on the data (its sensitivities are not finite): check the values given to "
          "--fix, --bound and --prior");
  const int nf = static_cast<int>(fit.free.size());
  const int ns = crs.num_cols - nf;
  Eigen::MatrixXd A = Eigen::MatrixXd(M.topLeftCorner(nf, nf));
  if (ns > 0) {
    const Eigen::SparseMatrix<double> C = M.bottomRightCorner(ns, ns);
    const Eigen::MatrixXd B = Eigen::MatrixXd(M.topRightCorner(nf, ns));
    // Each segment's start speeds enter its first residuals directly, so C
    // is positive definite for any model whose simulation stays finite; one
    // that diverges (an unstable fixed value) saturates them away.
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(C);
    if (ldlt.info() != Eigen::Success)
      throw FitError(
          "the fitted model diverges on the data (its segment start speeds no longer affect the residuals): "
          "check the values given to --fix, --bound and --prior");
    const Eigen::MatrixXd X = ldlt.solve(Eigen::MatrixXd(B.transpose()));
    A -= B * X;
  }
  return A;
}

struct Identifiability {
  std::vector<double> singular_values;
  double condition = 0.0;
  bool deficient = false;
  std::vector<std::string> problems;  ///< one phrase per unidentifiable direction
};

Identifiability Analyse(const Eigen::MatrixXd& info, const std::vector<int>& free, double tol) {
  Identifiability id;
  const int n = static_cast<int>(free.size());
  Eigen::VectorXd d(n);
  std::vector<int> live;
  for (int j = 0; j < n; ++j) {
    d[j] = std::sqrt(std::max(0.0, info(j, j)));
    if (d[j] > 0.0) live.push_back(j);
  }
  double top = 0.0;
  for (int j = 0; j < n; ++j) top = std::max(top, d[j]);
  for (int j = 0; j < n; ++j) {
    if (d[j] <= tol * top || d[j] == 0.0) {
      id.deficient = true;
      id.problems.push_back(std::string(kParamNames[free[j]]) + " has no effect on the data");
    }
  }
  // Normalise columns so singular values compare directions, not units.
  Eigen::MatrixXd Sn(live.size(), live.size());
  for (std::size_t a = 0; a < live.size(); ++a)
    for (std::size_t b = 0; b < live.size(); ++b)
      Sn(a, b) = info(live[a], live[b]) / (d[live[a]] * d[live[b]]);
  if (!live.empty()) {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(Sn);
    const Eigen::VectorXd lam = eig.eigenvalues();  // ascending
    const double lmax = std::max(lam.maxCoeff(), 1e-300);
    for (int k = static_cast<int>(lam.size()) - 1; k >= 0; --k)
      id.singular_values.push_back(std::sqrt(std::max(0.0, lam[k])));
    for (int k = 0; k < lam.size(); ++k) {
      if (std::sqrt(std::max(0.0, lam[k]) / lmax) >= tol) break;
      id.deficient = true;
      const Eigen::VectorXd v = eig.eigenvectors().col(k);
      const double vmax = v.cwiseAbs().maxCoeff();
      std::string names;
      int count = 0;
      for (std::size_t a = 0; a < live.size(); ++a) {
        if (std::abs(v[static_cast<long>(a)]) < 0.1 * vmax) continue;
        names += (names.empty() ? "" : ", ") + std::string(kParamNames[free[live[a]]]);
        ++count;
      }
      id.problems.push_back(count == 1
                                ? names + " has no effect on the data"
                                : names + " cannot be told apart (the data fix only a combination of them)");
    }
    const double smin = id.singular_values.back();
    id.condition = smin > 0.0 ? id.singular_values.front() / smin : std::numeric_limits<double>::infinity();
  }
  return id;
}

std::string Join(const std::vector<std::string>& v, const std::string& sep) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? sep : "") + v[i];
  return s;
}

/// Solves one method: unscaled pass, then (with priors) a pass with the data
/// scaled by its estimated noise so priors weigh in the right units.
std::unique_ptr<Fit> FitMethod(Method method, const std::vector<WheelLog>& logs,
                               const std::vector<std::array<std::vector<double>, 2>>& omega_dot,
                               const IdentOptions& o, const std::array<double, kParamCount>& start,
                               double* sigma, const SegmentStates* states = nullptr) {
  auto fit = Assemble(method, logs, omega_dot, o, start, 1.0, false, states);
  Solve(*fit, method, o);
  const long dof =
      std::max(1L, fit->set.data_residuals - static_cast<long>(fit->free.size()) - Nuisance(*fit));
  *sigma = std::sqrt(DataSquares(*fit) / static_cast<double>(dof));
  bool any_prior = false;
  for (int p : fit->free) any_prior = any_prior || o.params[p].has_prior;
  if (!any_prior) return fit;
  const double scale = *sigma > 0.0 ? *sigma : 1.0;
  auto scaled = Assemble(method, logs, omega_dot, o, fit->theta, scale, true);
  // Keep the segment starts of the first pass.
  for (std::size_t k = 0; k < scaled->states.size() && k < fit->states.size(); ++k)
    scaled->states[k] = fit->states[k];
  Solve(*scaled, method, o);
  *sigma = std::sqrt(DataSquares(*scaled) / static_cast<double>(dof));
  return scaled;
}

void CheckInputs(const std::vector<WheelLog>& logs, const IdentOptions& o, std::size_t free) {
  if (logs.empty()) throw std::invalid_argument("no log to identify from");
  if (free == 0) throw std::invalid_argument("every parameter is fixed: nothing to identify");
  long samples = 0;
  for (const WheelLog& log : logs) {
    if (!(log.dt > 0.0)) throw std::invalid_argument(log.name + ": sample period must be > 0");
    if (static_cast<int>(log.size()) < o.differentiator.window)
      throw std::invalid_argument(log.name + ": " + std::to_string(log.size()) +
                                  " samples, fewer than the differentiator window " +
                                  std::to_string(o.differentiator.window));
    samples += static_cast<long>(log.size());
    if (o.method != Method::kEquationError) detail::SegmentSamples(log, o);  // throws when too short
  }
  if (2 * samples <= static_cast<long>(free))
    throw std::invalid_argument("fewer samples (" + std::to_string(samples) + ") than parameters (" +
                                std::to_string(free) + ")");
  // What no fit can use, found in one pass before any fit: the model is
  // driven by torque alone, so with none its scale is not determined; and
  // speeds that never change carry no dynamics.
  bool torque = false, moves = false;
  for (const WheelLog& log : logs)
    for (int i = 0; i < 2; ++i) {
      for (double v : log.tau[i]) torque = torque || v != 0.0;
      for (double v : log.omega[i]) moves = moves || v != log.omega[i].front();
    }
  if (!torque)
    throw NotExcitedError(
        "the torque columns tau1 and tau2 are zero throughout: the log carries no excitation (with no torque the "
        "model's scale is not determined); record a run with varying torque");
  if (!moves)
    throw NotExcitedError(
        "the speed columns omega1 and omega2 are constant throughout: the log carries no excitation; record a "
        "run in which the wheel speeds change");
}

using Derivatives = std::vector<std::array<std::vector<double>, 2>>;

Derivatives WheelAccelerations(const std::vector<WheelLog>& logs, const IdentOptions& o) {
  Derivatives omega_dot(logs.size());
  for (std::size_t f = 0; f < logs.size(); ++f)
    for (int i = 0; i < 2; ++i)
      omega_dot[f][i] = SmoothDerivative(logs[f].omega[i], logs[f].dt, o.differentiator);
  return omega_dot;
}

/// The base-parametrisation problem that says whether the data excite the
/// inertias at all: in the physical parametrisation, H's entries are free
/// exactly when some physical inertia is.
IdentOptions BaseProblem(const IdentOptions& o, const std::array<double, kParamCount>& start,
                         std::array<double, kParamCount>& base_start) {
  IdentOptions base = o;
  base.mode = Parametrisation::kBase;
  base.loss = Loss::kNone;
  auto any_free = [&](std::initializer_list<int> ps) {
    for (int p : ps)
      if (!o.params[p].fixed) return true;
    return false;
  };
  base_start = start;
  if (o.mode == Parametrisation::kPhysical) {
    const WheelModel<double> m =
        ModelFromTheta(start.data(), Parametrisation::kPhysical, o.r, o.b, o.coulomb_width);
    base_start[kHsum] = m.h11 + m.h12;
    base_start[kHdiff] = m.h11 - m.h12;
    base_start[kMca] = m.mca;
    const bool inertia = any_free({kMc, kIzzc, kIyy, kMw, kIzzw});
    base.params[kHsum].fixed = !inertia;
    base.params[kHdiff].fixed = !inertia;
    base.params[kMca].fixed = !any_free({kA});
    base.params[kHsum].lo = base.params[kHdiff].lo = 1e-9;
    base.params[kMca].lo = -std::numeric_limits<double>::infinity();
    base.params[kHsum].hi = base.params[kHdiff].hi = base.params[kMca].hi =
        std::numeric_limits<double>::infinity();
  }
  for (int p : {kHsum, kHdiff, kMca}) base.params[p].value = base_start[p];
  return base;
}

/// Excitation: can the data determine the base parameters at all? Throws
/// NotExcitedError naming the directions it cannot. In the base
/// parametrisation this fit is also the equation-error estimate (returned,
/// with its time in `result`); otherwise nothing is returned.
std::unique_ptr<Fit> CheckExcitation(const std::vector<WheelLog>& logs, const Derivatives& omega_dot,
                                     const IdentOptions& o, const std::array<double, kParamCount>& start,
                                     IdentResult& result) {
  std::array<double, kParamCount> base_start{};
  const IdentOptions base = BaseProblem(o, start, base_start);
  const auto t0 = Clock::now();
  double sigma = 0.0;
  auto ee = FitMethod(Method::kEquationError, logs, omega_dot, base, base_start, &sigma);
  const Identifiability id = Analyse(ReducedInformation(*ee), ee->free, o.rank_tolerance);
  if (id.deficient)
    throw NotExcitedError("the input does not excite every parameter: " + Join(id.problems, "; ") +
                          " (a constant torque, or too little speed variation?)");
  if (o.mode != Parametrisation::kBase) return nullptr;
  result.ee_theta = ee->theta;
  result.ee_time_s = Seconds(t0);
  result.ee_sigma = sigma;
  return ee;
}

/// Output error starts from the equation-error estimate (kBoth), except
/// where that sits at a bound (attenuation by a noisy derivative drives
/// inertias to 0): there the given start is better.
std::array<double, kParamCount> OutputErrorStart(const IdentOptions& o, const IdentResult& result,
                                                 const std::array<double, kParamCount>& start) {
  const bool after_ee = o.method == Method::kBoth || o.method == Method::kPredictionError;
  std::array<double, kParamCount> oe_start = after_ee ? result.ee_theta : start;
  for (int p : result.free) {
    const ParamSpec& s = o.params[p];
    const bool at_bound = oe_start[p] <= s.lo + 1e-12 * std::max(1.0, std::abs(s.lo)) ||
                          oe_start[p] >= s.hi - 1e-12 * std::max(1.0, std::abs(s.hi));
    if (after_ee && at_bound && s.value > s.lo && s.value < s.hi) oe_start[p] = s.value;
  }
  return oe_start;
}

/// The k-th point of a Halton sequence over the free parameters: inside
/// the bounds, log-uniform over 0.3x..3x of the start value (of the
/// equation-error value where the start is 0) where the bounds are wider.
std::array<double, kParamCount> SpaceFillingStart(const IdentOptions& o, const IdentResult& result,
                                                  const std::array<double, kParamCount>& start, int k) {
  static constexpr int kPrimes[] = {2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47};
  std::array<double, kParamCount> x = start;
  for (std::size_t a = 0; a < result.free.size(); ++a) {
    const int p = result.free[a];
    const ParamSpec& s = o.params[p];
    double u = 0.0, f = 1.0 / kPrimes[a % 15];
    for (int i = k + 1; i > 0; i /= kPrimes[a % 15], f /= kPrimes[a % 15]) u += f * (i % kPrimes[a % 15]);
    double base = std::abs(start[p]) > 0.0 ? std::abs(start[p]) : std::abs(result.ee_theta[p]);
    if (!(base > 0.0)) base = 1.0;
    const double lo = std::max(s.lo, 0.3 * base), hi = std::min(s.hi, 3.0 * base);
    if (!(lo < hi)) continue;
    x[p] = lo > 0.0 ? lo * std::pow(hi / lo, u) : lo + u * (hi - lo);
  }
  return x;
}


/// The requested method in the requested parametrisation; fills the
/// estimate, its fit statistics and timings into `result`.
std::unique_ptr<Fit> FitRequested(const std::vector<WheelLog>& logs, const Derivatives& omega_dot,
                                  const IdentOptions& o, const std::array<double, kParamCount>& start,
                                  std::unique_ptr<Fit> ee, IdentResult& result) {
  const auto t0 = Clock::now();
  if (!ee) {
    double ee_sigma = 0.0;
    ee = FitMethod(Method::kEquationError, logs, omega_dot, o, start, &ee_sigma);
    result.ee_theta = ee->theta;
    result.ee_time_s = Seconds(t0);
    result.ee_sigma = ee_sigma;
  }
  std::unique_ptr<Fit> fit;
  if (o.method == Method::kEquationError) {
    fit = std::move(ee);
    result.sigma = result.ee_sigma;
    result.solve_time_s = result.ee_time_s;
  } else {
    const auto t1 = Clock::now();
    IdentOptions oe = o;
    oe.substeps = std::max(1, o.substeps);  // the minimum; stiffer models get more (StableSubsteps)
    fit = FitMethod(Method::kOutputError, logs, omega_dot, oe, OutputErrorStart(o, result, start),
                    &result.sigma);
    result.minima.push_back({o.method == Method::kOutputError ? "given values" : "equation error",
                             fit->summary.final_cost, fit->theta, false, 0.0, fit->LogStates()});
    // Parameters that some start slid towards infinity, with how many
    // starts did and the furthest one got.
    struct Slide {
      int starts = 0;
      double to = 0.0;
      std::string start;
    };
    std::map<int, Slide> slides;
    auto note_slides = [&slides](const Fit& f, const std::string& start) {
      for (const Fit::Runaway& w : f.runaway) {
        Slide& s = slides[f.free[static_cast<std::size_t>(w.entry)]];
        ++s.starts;
        if (std::abs(w.to) > std::abs(s.to)) {
          s.to = w.to;
          s.start = start;
        }
      }
    };
    note_slides(*fit, result.minima.back().start);
    // The other starts, on up to start_threads cores: each fit fills its
    // own slot, then they are taken in order (a minimum is listed, and kept
    // when it is the lowest so far), so the result is the same for any
    // thread count.
    std::vector<GivenStart> others;
    for (int k = 0; k < o.extra_starts; ++k)
      others.push_back({"space-filling " + std::to_string(k + 1), SpaceFillingStart(o, result, start, k), {}});
    for (const GivenStart& given : o.starts) {
      GivenStart x{given.name, start, given.states};
      for (int p : result.free) x.theta[p] = std::clamp(given.theta[p], o.params[p].lo, o.params[p].hi);
      others.push_back(std::move(x));
    }
    std::vector<std::unique_ptr<Fit>> fits(others.size());
    std::vector<double> sigmas(others.size(), 0.0);
    std::vector<std::string> errors(others.size());
    ParallelFor(static_cast<int>(others.size()), o.start_threads, [&](int k) {
      const auto i = static_cast<std::size_t>(k);
      try {
        fits[i] = FitMethod(Method::kOutputError, logs, omega_dot, oe, others[i].theta, &sigmas[i], &others[i].states);
      } catch (const std::exception& e) {
        errors[i] = e.what();
      }
    });
    for (std::size_t i = 0; i < others.size(); ++i) {
      if (!fits[i]) {
        Minimum failed;
        failed.start = others[i].name + ": " + errors[i];
        failed.failed = true;
        result.minima.push_back(failed);
        continue;
      }
      result.minima.push_back(
          {others[i].name, fits[i]->summary.final_cost, fits[i]->theta, false, 0.0, fits[i]->LogStates()});
      note_slides(*fits[i], others[i].name);
      if (fits[i]->summary.final_cost < fit->summary.final_cost) {
        fit = std::move(fits[i]);
        result.sigma = sigmas[i];
      }
    }
    for (const auto& [p, slide] : slides) {
      char text[512];
      std::snprintf(text, sizeof text,
                    "%s grows without bound: in %d of %zu output-error starts the fit spent its %d iterations while "
                    "%s rose tenfold or more (to %.3g, from the %s start), the cost changing by under 1e-6 of "
                    "itself over the second half; the data push it towards infinity. Bound it (--bound %s=LO:HI, or parameters.%s.max "
                    "in the config) or fix it.",
                    kParamNames[p], slide.starts, others.size() + 1, o.max_iterations, kParamNames[p], slide.to,
                    slide.start.c_str(), kParamNames[p], kParamNames[p]);
      result.notes.push_back(text);
    }
    std::stable_sort(result.minima.begin(), result.minima.end(), [](const Minimum& a, const Minimum& b) {
      return !a.failed && (b.failed || a.cost < b.cost);
    });
    double dt = 0.0;
    for (const auto& log : logs) dt = std::max(dt, log.dt);
    result.substeps =
        std::max(oe.substeps, StableSubsteps(fit->theta, o.mode, o.r, o.b, o.coulomb_width, dt));
    result.solve_time_s = Seconds(t1);
  }
  result.theta = fit->theta;
  result.data_residuals = fit->set.data_residuals;
  result.residual_rms =
      std::sqrt(DataSquares(*fit) / static_cast<double>(std::max(1L, fit->set.data_residuals)));
  result.iterations = fit->iterations;
  result.solver_report = fit->summary.BriefReport();
  return fit;
}

/// The covariance of the free parameters, the inverse of the reduced
/// information (the parameter block of the inverse of the whole problem's
/// J^T J), scaled by the residual variance when the data were unscaled;
/// false when the information is numerically singular (reciprocal
/// condition number below 1e-14 after scaling to a unit diagonal).
bool ComputeCovariance(const Eigen::MatrixXd& info, Fit& fit, IdentResult& result) {
  const long nf = info.rows();
  Eigen::VectorXd d(nf);
  for (long a = 0; a < nf; ++a) {
    if (!(info(a, a) > 0.0) || !std::isfinite(info(a, a))) return false;
    d[a] = std::sqrt(info(a, a));
  }
  const Eigen::MatrixXd S = d.cwiseInverse().asDiagonal() * info * d.cwiseInverse().asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(S);
  if (eig.info() != Eigen::Success) return false;
  const Eigen::VectorXd lam = eig.eigenvalues();
  if (!(lam.minCoeff() > 1e-14 * lam.maxCoeff())) return false;
  const Eigen::MatrixXd V = d.cwiseInverse().asDiagonal() * eig.eigenvectors();
  const Eigen::MatrixXd c = V * lam.cwiseInverse().asDiagonal() * V.transpose();
  result.covariance = c;
  // Without priors the residuals were unscaled: the information is that of unit variance.
  if (!fit.has_priors) result.covariance *= result.sigma * result.sigma;
  result.has_covariance = true;
  result.std_error.resize(static_cast<std::size_t>(nf));
  result.correlation = Eigen::MatrixXd::Identity(nf, nf);
  for (int a = 0; a < nf; ++a)
    result.std_error[static_cast<std::size_t>(a)] = std::sqrt(std::max(0.0, result.covariance(a, a)));
  for (int a = 0; a < nf; ++a)
    for (int b = 0; b < nf; ++b) {
      const double den =
          result.std_error[static_cast<std::size_t>(a)] * result.std_error[static_cast<std::size_t>(b)];
      result.correlation(a, b) = den > 0.0 ? result.covariance(a, b) / den : (a == b ? 1.0 : 0.0);
    }
  return true;
}

/// What the intervals do not say: estimates at a bound, poorly determined
/// ones, strongly correlated pairs.
void CovarianceNotes(const IdentOptions& o, IdentResult& result) {
  const int nf = static_cast<int>(result.free.size());
  for (int a = 0; a < nf; ++a) {
    const int p = result.free[static_cast<std::size_t>(a)];
    const ParamSpec& spec = o.params[p];
    const double v = result.theta[p];
    const double se = result.std_error[static_cast<std::size_t>(a)];
    if ((std::isfinite(spec.lo) && v <= spec.lo + 1e-9 * std::max(1.0, std::abs(spec.lo))) ||
        (std::isfinite(spec.hi) && v >= spec.hi - 1e-9 * std::max(1.0, std::abs(spec.hi)))) {
      std::ostringstream os;
      os << kParamNames[p] << " sits at its bound " << v
         << ": the data pull it further, and its standard error and interval ignore the bound.";
      result.notes.push_back(os.str());
    }
    if (std::abs(v) > 0.0 && se > 0.5 * std::abs(v)) {
      std::ostringstream os;
      os.precision(3);
      os << kParamNames[p] << " is poorly determined (standard error " << 100.0 * se / std::abs(v)
         << " % of its value).";
      result.notes.push_back(os.str());
    }
    for (int b = a + 1; b < nf; ++b) {
      if (std::abs(result.correlation(a, b)) > 0.95) {
        std::ostringstream os;
        os.precision(3);
        os << kParamNames[p] << " and " << kParamNames[result.free[static_cast<std::size_t>(b)]]
           << " are strongly correlated (" << result.correlation(a, b)
           << "): the data mostly fix a combination.";
        result.notes.push_back(os.str());
      }
    }
  }
}

}  // namespace

void CompareMinima(const IdentOptions& o, IdentResult& result) {
  if (result.minima.empty()) return;
  const Minimum& best = result.minima.front();
  std::vector<const Minimum*> distinct;
  for (Minimum& m : result.minima) {
    if (m.failed) continue;
    bool seen = false;
    for (const Minimum* d : distinct) {
      bool same = true;
      for (int p : result.free)
        same = same && std::abs(m.theta[p] - d->theta[p]) <= 1e-3 * std::max(1e-9, std::abs(d->theta[p]));
      seen = seen || same;
    }
    if (!seen) distinct.push_back(&m);
    if (result.has_covariance)
      for (std::size_t a = 0; a < result.free.size(); ++a) {
        const int p = result.free[a];
        const double se = result.std_error[a];
        if (se > 0.0) m.max_se_distance = std::max(m.max_se_distance, std::abs(m.theta[p] - best.theta[p]) / se);
      }
  }
  result.distinct_minima = static_cast<int>(distinct.size());
  for (const Minimum& m : result.minima) {
    if (m.failed || &m == &best || m.cost > best.cost * (1.0 + o.minima_cost_tolerance)) continue;
    if (m.max_se_distance > 2.0) {
      char text[256];
      std::snprintf(text, sizeof text,
                    "Output error from the %s start stops at a cost within %.3g %% of the best (%.6g against "
                    "%.6g) yet %.3g standard errors away: the data do not pick between these minima, so the "
                    "intervals understate the uncertainty.",
                    m.start.c_str(), 100.0 * (m.cost / best.cost - 1.0), m.cost, best.cost, m.max_se_distance);
      result.notes.push_back(text);
    }
  }
}

IdentResult Identify(const std::vector<WheelLog>& logs, const IdentOptions& given) {
  if (std::string m = given.Validate(); !m.empty()) throw std::invalid_argument(m);
  // The nested model first: its optimum is one more start of this fit.
  IdentOptions o = given;
  double nested_cost = std::numeric_limits<double>::quiet_NaN();
  std::string nested_note;
  if (!given.nested_fixed.empty() && given.method != Method::kEquationError) {
    IdentOptions inner = given;
    inner.nested_fixed.clear();
    std::string names;
    for (int p : given.nested_fixed) {
      inner.params[p].fixed = true;
      names += (names.empty() ? "" : ", ") + std::string(kParamNames[p]);
    }
    try {
      const IdentResult nested = Identify(logs, inner);
      if (!nested.minima.empty() && !nested.minima.front().failed) nested_cost = nested.minima.front().cost;
      const SegmentStates states = nested.minima.empty() ? SegmentStates{} : nested.minima.front().states;
      o.starts.push_back({"the optimum with " + names + " fixed", nested.theta, states});
    } catch (const std::exception& e) {
      nested_note = "The model with " + names + " fixed could not be fitted first (" + e.what() +
                    "); the larger model starts without its optimum.";
    }
  }
  IdentResult result;
  result.method = o.method;
  result.mode = o.mode;
  result.free = FreeParams(o);
  CheckInputs(logs, o, result.free.size());
  std::array<double, kParamCount> start{};
  for (int p = 0; p < kParamCount; ++p) start[p] = o.params[p].value;
  const Derivatives omega_dot = WheelAccelerations(logs, o);

  std::unique_ptr<Fit> ee = CheckExcitation(logs, omega_dot, o, start, result);
  std::unique_ptr<Fit> fit = FitRequested(logs, omega_dot, o, start, std::move(ee), result);
  result.nested_cost = nested_cost;
  if (!nested_note.empty()) result.notes.push_back(nested_note);

  // Identifiability of the requested parametrisation, then the covariance.
  const Eigen::MatrixXd info = ReducedInformation(*fit);
  const Identifiability id = Analyse(info, fit->free, o.rank_tolerance);
  result.singular_values = id.singular_values;
  result.condition_number = id.condition;
  result.rank_deficient = id.deficient;
  for (const auto& p : id.problems) result.notes.push_back(p + ".");
  if (id.deficient) {
    result.notes.push_back(
        "The problem is rank deficient: the values above are one of many that fit equally well, and no "
        "covariance is given. Fix some of these parameters or give them priors (wheel signals determine only "
        "the entries of H among the inertias).");
    return result;
  }
  if (!ComputeCovariance(info, *fit, result)) {
    result.notes.push_back("The covariance is numerically singular; no standard errors.");
    CompareMinima(o, result);
    return result;
  }
  CovarianceNotes(o, result);
  CompareMinima(o, result);
  return result;
}

}  // namespace asmc::ident
