// Output-error residuals by multiple shooting (Ceres autodiff; one
// translation unit), and the plain free-run simulation used to validate.

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <vector>

#include "identification/residuals.h"
#include "identification/wheel_step.h"

namespace asmc::ident {

namespace detail {
namespace {

inline double Scalar(double v) { return v; }
template <typename J>
double Scalar(const J& j) {
  return j.a;
}

/// Simulates one segment from its free initial speeds and compares every
/// sample; with `kContinuity` also the speed at the next segment's start.
template <bool kContinuity>
struct SegmentResidual {
  const Packing* pack;
  const WheelLog* log;
  std::size_t begin, count;
  Parametrisation mode;
  double r, b, width;
  int substeps;
  double inv_scale, continuity_weight;
  Loss loss;
  double delta;  ///< loss scale in scaled residual units
  bool with_turn;

  /// r * sqrt(rho(r^2) / r^2): sum of squares of these equals sum of rho.
  template <typename T>
  T Robust(const T& res) const {
    if (loss == Loss::kNone) return res;
    const T s = res * res;
    const double d2 = delta * delta;
    if (loss == Loss::kHuber) {
      if (s <= T(d2)) return res;
      using std::sqrt;
      return res * sqrt((T(2.0 * delta) * sqrt(s) - T(d2)) / s);
    }
    if (s < T(1e-12 * d2)) return res;
    using std::log;
    using std::sqrt;
    return res * sqrt(T(d2) * log(T(1.0) + s / T(d2)) / s);
  }

  /// Integrates with at least `substeps` RK4 steps per sample, more when
  /// the current parameters make the wheel model stiffer (so the explicit
  /// integration stays stable wherever the solver goes).
  template <typename T>
  bool Simulate(const T* x, const T* w0, T* residual, T w[2]) const {
    T theta[kParamCount];
    pack->Unpack(x, theta);
    const WheelModel<T> m = ModelFromTheta(theta, mode, r, b, width, with_turn);
    std::array<double, kParamCount> value;
    for (int i = 0; i < kParamCount; ++i) value[static_cast<std::size_t>(i)] = Scalar(theta[i]);
    const int steps_per_sample = std::max(substeps, StableSubsteps(value, mode, r, b, width, log->dt));
    w[0] = w0[0];
    w[1] = w0[1];
    const double h = log->dt / steps_per_sample;
    const std::size_t steps = kContinuity ? count : count - 1;
    for (std::size_t j = 0; j < count; ++j) {
      const std::size_t k = begin + j;
      for (int i = 0; i < 2; ++i) residual[2 * j + i] = Robust((w[i] - log->omega[i][k]) * inv_scale);
      if (j < steps) {
        const T tau[2] = {T(log->tau[0][k]), T(log->tau[1][k])};
        for (int s = 0; s < steps_per_sample; ++s) WheelRk4(m, w, tau, h);
      }
    }
    return true;
  }

  /// False (a step Ceres rejects) when the simulation blows up.
  template <typename T>
  static bool Finite(const T* residual, std::size_t n) {
    using std::isfinite;
    for (std::size_t k = 0; k < n; ++k)
      if (!isfinite(residual[k])) return false;
    return true;
  }

  template <typename T>
  bool operator()(const T* x, const T* w0, T* residual) const {
    T w[2];
    Simulate(x, w0, residual, w);
    return Finite(residual, 2 * count);
  }

  template <typename T>
  bool operator()(const T* x, const T* w0, const T* w_next, T* residual) const {
    T w[2];
    Simulate(x, w0, residual, w);
    for (int i = 0; i < 2; ++i)
      residual[2 * count + i] = T(continuity_weight * inv_scale) * (w[i] - w_next[i]);
    return Finite(residual, 2 * count + 2);
  }
};

template <bool kContinuity>
SegmentResidual<kContinuity> MakeSegment(const Packing& pack, const WheelLog& log, std::size_t begin,
                                         std::size_t count, const IdentOptions& o, double scale) {
  return {&pack,
          &log,
          begin,
          count,
          o.mode,
          o.r,
          o.b,
          o.coulomb_width,
          o.substeps,
          1.0 / scale,
          o.continuity_weight,
          o.loss,
          o.loss_scale / scale,
          TurnInModel(o.params[kFturn])};
}

/// k-step prediction error: a segment started from the measured speeds at
/// its first sample (not a free shooting node), compared at the h samples
/// after it, so the cost is the 1..h-step-ahead prediction error.
struct PredictionResidual {
  SegmentResidual<false> segment;
  template <typename T>
  bool operator()(const T* x, T* residual) const {
    const T w0[2] = {T(segment.log->omega[0][segment.begin]), T(segment.log->omega[1][segment.begin])};
    T w[2];
    segment.Simulate(x, w0, residual, w);
    return SegmentResidual<false>::Finite(residual, 2 * segment.count);
  }
};

ceres::CostFunction* PredictionCost(const Packing& pack, const WheelLog& log, std::size_t begin, std::size_t count,
                                    const IdentOptions& o, double scale, int residuals) {
  auto* f = new PredictionResidual{MakeSegment<false>(pack, log, begin, count, o, scale)};
  if (pack.block == Packing::kSmallBlock)
    return new ceres::AutoDiffCostFunction<PredictionResidual, ceres::DYNAMIC, Packing::kSmallBlock>(f, residuals);
  return new ceres::AutoDiffCostFunction<PredictionResidual, ceres::DYNAMIC, kParamCount>(f, residuals);
}

/// A segment tied to the next one's start speeds, differentiated by hand
/// around Jets of L + 2 lanes: the first L entries of the block (those the
/// fit frees; the padding past them is held) and the segment's own start
/// speeds. Ceres' AutoDiffCostFunction would carry lanes for the padding
/// and for the next start speeds through the whole simulation, though the
/// padding never moves and the next speeds enter only the last two
/// residuals, linearly: with the six default parameters, 12 lanes where 8
/// carry information. The next start's Jacobian is written directly.
template <int B, int L>
class LinkedSegmentCost final : public ceres::CostFunction {
 public:
  LinkedSegmentCost(const SegmentResidual<true>& f, int residuals) : f_(f) {
    static_assert(L <= B, "lanes for the block's entries only");
    set_num_residuals(residuals);
    *mutable_parameter_block_sizes() = {B, 2, 2};
  }

  bool Evaluate(double const* const* p, double* residual, double** jacobians) const override {
    if (!jacobians) return f_(p[0], p[1], p[2], residual);
    using J = ceres::Jet<double, L + 2>;
    J x[kParamCount], w0[2], w[2];  // past B unused: Unpack reads the `count` entries it frees
    for (int a = 0; a < B; ++a) x[a] = a < L ? J(p[0][a], a) : J(p[0][a]);
    for (int i = 0; i < 2; ++i) w0[i] = J(p[1][i], L + i);
    const std::size_t n = 2 * f_.count, m = n + 2;
    std::vector<J> out(m);
    f_.Simulate(x, w0, out.data(), w);
    const double link = f_.continuity_weight * f_.inv_scale;
    for (int i = 0; i < 2; ++i) out[n + i] = link * (w[i] - p[2][i]);
    for (std::size_t k = 0; k < m; ++k) residual[k] = out[k].a;
    if (double* d = jacobians[0])
      for (std::size_t k = 0; k < m; ++k)
        for (int a = 0; a < B; ++a) d[k * B + a] = a < L ? out[k].v[a] : 0.0;
    if (double* d = jacobians[1])
      for (std::size_t k = 0; k < m; ++k)
        for (int i = 0; i < 2; ++i) d[k * 2 + i] = out[k].v[L + i];
    if (double* d = jacobians[2]) {
      std::fill(d, d + 2 * m, 0.0);
      for (int i = 0; i < 2; ++i) d[(n + i) * 2 + i] = -link;
    }
    return SegmentResidual<true>::Finite(residual, m);
  }

 private:
  SegmentResidual<true> f_;
};

/// The linked segment's cost, with lanes for the entries the fit frees:
/// 4, 6 or 8 of the small block, all 16 of the large one.
ceres::CostFunction* LinkedCost(const Packing& pack, const SegmentResidual<true>& f, int residuals) {
  if (pack.block != Packing::kSmallBlock) return new LinkedSegmentCost<kParamCount, kParamCount>(f, residuals);
  if (pack.count <= 4) return new LinkedSegmentCost<Packing::kSmallBlock, 4>(f, residuals);
  if (pack.count <= 6) return new LinkedSegmentCost<Packing::kSmallBlock, 6>(f, residuals);
  return new LinkedSegmentCost<Packing::kSmallBlock, Packing::kSmallBlock>(f, residuals);
}

/// The segment's cost function, its parameter block sized to the packing.
template <bool kContinuity>
ceres::CostFunction* SegmentCost(const Packing& pack, const WheelLog& log, std::size_t begin, std::size_t count,
                                 const IdentOptions& o, double scale, int residuals) {
  if constexpr (kContinuity) {
    return LinkedCost(pack, MakeSegment<true>(pack, log, begin, count, o, scale), residuals);
  } else {
    auto* f = new SegmentResidual<false>(MakeSegment<false>(pack, log, begin, count, o, scale));
    if (pack.block == Packing::kSmallBlock)
      return new ceres::AutoDiffCostFunction<SegmentResidual<false>, ceres::DYNAMIC, Packing::kSmallBlock, 2>(
          f, residuals);
    return new ceres::AutoDiffCostFunction<SegmentResidual<false>, ceres::DYNAMIC, kParamCount, 2>(f, residuals);
  }
}

}  // namespace

}  // namespace detail

int StableSubsteps(const std::array<double, kParamCount>& theta, Parametrisation mode, double r, double b,
                   double coulomb_width, double dt) {
  const WheelModel<double> m = ModelFromTheta(theta.data(), mode, r, b, coulomb_width);
  const double h_min = std::min(m.h11 + m.h12, m.h11 - m.h12);  // eigenvalues of H
  double slope = 0.0;
  for (int i = 0; i < 2; ++i) slope = std::max(slope, std::abs(m.fv[i]) + std::abs(m.fs[i]) / coulomb_width);
  if (!(h_min > 0.0)) return 500;
  const double lambda = slope / h_min;
  return static_cast<int>(std::clamp(std::ceil(dt * lambda / 2.0), 1.0, 500.0));
}

namespace detail {

int SegmentSamples(const WheelLog& log, const IdentOptions& o) {
  if (o.method == Method::kPredictionError) return o.prediction_horizon;  // k-step prediction: any horizon
  const long samples = std::lround(o.segment_length / log.dt);
  if (samples < kMinSegmentSamples) {
    char m[256];
    std::snprintf(m, sizeof m,
                  "the output-error segment of %.4g s is %ld samples at dt %.4g s; a shooting segment needs at "
                  "least %d samples (--segment or segment_length %.4g s or more)",
                  o.segment_length, samples, log.dt, kMinSegmentSamples, kMinSegmentSamples * log.dt);
    throw std::invalid_argument(m);
  }
  return static_cast<int>(samples);
}

void AddOutputError(ceres::Problem& problem, double* x, const Packing& pack, const std::vector<WheelLog>& logs,
                    const IdentOptions& o, double scale, std::deque<std::array<double, 2>>& states,
                    ResidualSet& set, const SegmentStates* given) {
  for (std::size_t f = 0; f < logs.size(); ++f) {
    const WheelLog& log = logs[f];
    const std::size_t n = log.size();
    const auto seg = static_cast<std::size_t>(SegmentSamples(log, o));
    std::vector<std::size_t> starts;
    for (std::size_t s = 0; s < n; s += seg) starts.push_back(s);
    // A short tail joins the segment before it.
    if (starts.size() > 1 && n - starts.back() < seg / 2) starts.pop_back();
    if (o.method == Method::kPredictionError) {
      // A segment runs from its start through the next one's (1..h samples
      // ahead); its first residual, at the measured start, is 0 and not
      // counted as data.
      for (std::size_t j = 0; j < starts.size(); ++j) {
        const std::size_t begin = starts[j], last = j + 1 < starts.size() ? starts[j + 1] : n - 1;
        const std::size_t count = last - begin + 1;
        set.data.push_back(problem.AddResidualBlock(
            PredictionCost(pack, log, begin, count, o, scale, static_cast<int>(2 * count)), nullptr, x));
        set.data_residuals += static_cast<long>(2 * (count - 1));
      }
      continue;
    }
    const std::size_t first_state = states.size();
    const bool resumed = given && f < given->size() && (*given)[f].size() == starts.size();
    for (std::size_t j = 0; j < starts.size(); ++j)
      states.push_back(resumed ? (*given)[f][j]
                               : std::array<double, 2>{log.omega[0][starts[j]], log.omega[1][starts[j]]});
    set.log_states.push_back(starts.size());
    for (std::size_t j = 0; j < starts.size(); ++j) {
      const std::size_t begin = starts[j];
      const std::size_t end = j + 1 < starts.size() ? starts[j + 1] : n;
      const bool link = j + 1 < starts.size() && o.continuity_weight > 0.0;
      double* w0 = states[first_state + j].data();
      const int residuals = static_cast<int>(2 * (end - begin) + (link ? 2 : 0));
      if (link)
        set.data.push_back(problem.AddResidualBlock(
            SegmentCost<true>(pack, log, begin, end - begin, o, scale, residuals), nullptr, x, w0,
            states[first_state + j + 1].data()));
      else
        set.data.push_back(problem.AddResidualBlock(
            SegmentCost<false>(pack, log, begin, end - begin, o, scale, residuals), nullptr, x, w0));
      set.data_residuals += static_cast<long>(2 * (end - begin));
    }
  }
}

}  // namespace detail

FitReport SimulateFit(const WheelLog& log, const std::array<double, kParamCount>& theta, Parametrisation mode,
                      double r, double b, double coulomb_width, int substeps, double horizon) {
  FitReport fit;
  const WheelModel<double> m = ModelFromTheta(theta.data(), mode, r, b, coulomb_width);
  const std::size_t n = log.size();
  double w[2] = {log.omega[0].empty() ? 0.0 : log.omega[0][0], log.omega[1].empty() ? 0.0 : log.omega[1][0]};
  const double h = log.dt / substeps;
  for (int i = 0; i < 2; ++i) fit.simulated[i].resize(n);
  double scale = 1.0;
  for (int i = 0; i < 2; ++i)
    for (double v : log.omega[i]) scale = std::max(scale, std::abs(v));
  const std::size_t restart =
      horizon > 0.0 ? std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(horizon / log.dt)))
                    : n + 1;
  for (std::size_t k = 0; k < n; ++k) {
    if (k > 0 && k % restart == 0 && !fit.diverged)
      for (int i = 0; i < 2; ++i) w[i] = log.omega[i][k];
    for (int i = 0; i < 2; ++i) fit.simulated[i][k] = w[i];
    const double tau[2] = {log.tau[0][k], log.tau[1][k]};
    if (!fit.diverged) {
      for (int s = 0; s < substeps; ++s) WheelRk4(m, w, tau, h);
      // A model whose free run leaves every measured speed far behind has diverged.
      if (!std::isfinite(w[0]) || !std::isfinite(w[1]) ||
          std::max(std::abs(w[0]), std::abs(w[1])) > 1e3 * scale) {
        fit.diverged = true;
        w[0] = w[1] = 0.0;
      }
    }
  }
  for (int i = 0; i < 2; ++i) {
    double mean = 0.0;
    for (double v : log.omega[i]) mean += v / static_cast<double>(n);
    if (horizon > 0.0) {
      double perr = 0.0, pvar = 0.0, held = log.omega[i].empty() ? 0.0 : log.omega[i][0];
      for (std::size_t k = 0; k < n; ++k) {
        if (k % restart == 0) held = log.omega[i][k];
        perr += std::pow(log.omega[i][k] - held, 2);
        pvar += std::pow(log.omega[i][k] - mean, 2);
      }
      fit.persistence_fit_percent[i] = pvar > 0.0 ? 100.0 * (1.0 - std::sqrt(perr / pvar)) : 0.0;
    }
    double err = 0.0, var = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      err += std::pow(log.omega[i][k] - fit.simulated[i][k], 2);
      var += std::pow(log.omega[i][k] - mean, 2);
    }
    fit.rms_error[i] = n ? std::sqrt(err / static_cast<double>(n)) : 0.0;
    fit.nrmse[i] = var > 0.0 ? std::sqrt(err / var) : (err > 0.0 ? 1.0 : 0.0);
    fit.fit_percent[i] = 100.0 * (1.0 - fit.nrmse[i]);
    if (fit.diverged) {
      fit.nrmse[i] = std::numeric_limits<double>::infinity();
      fit.fit_percent[i] = -std::numeric_limits<double>::infinity();
      fit.rms_error[i] = std::numeric_limits<double>::infinity();
    }
  }
  return fit;
}

}  // namespace asmc::ident
