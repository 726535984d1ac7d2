// Equation-error residuals (Ceres autodiff; kept in one translation unit).

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <cmath>
#include <memory>

#include "identification/residuals.h"
#include "identification/wheel_step.h"

namespace asmc::ident::detail {

Packing::Packing(const std::array<double, kParamCount>& theta, const std::vector<int>& free)
    : fixed(theta), count(static_cast<int>(free.size())) {
  if (count > kParamCount) throw std::logic_error("more free parameters than parameters");
  for (int a = 0; a < count; ++a) index[static_cast<std::size_t>(a)] = free[static_cast<std::size_t>(a)];
  block = count <= kSmallBlock ? kSmallBlock : kParamCount;
}

std::array<double, kParamCount> Packing::Pack(const std::array<double, kParamCount>& theta) const {
  std::array<double, kParamCount> x{};
  for (int a = 0; a < count; ++a) x[static_cast<std::size_t>(a)] = theta[index[static_cast<std::size_t>(a)]];
  return x;
}

namespace {

struct EquationErrorResidual {
  const Packing* pack;
  double omega[2], omega_dot[2], tau[2];
  Parametrisation mode;
  double r, b, width, inv_scale;
  bool with_turn;

  template <typename T>
  ASMC_JET_FLATTEN bool operator()(const T* x, T* residual) const {
    T theta[kParamCount];
    pack->Unpack(x, theta);
    const WheelModel<T> m = ModelFromTheta(theta, mode, r, b, width, with_turn);
    const T w[2] = {T(omega[0]), T(omega[1])};
    T cor[2];
    CoriolisTorque(m, w, cor);
    // The skid-steer term, +on wheel 1 and -on wheel 2 (core/dynamics.h).
    for (int i = 0; i < 2; ++i) {
      const T inertial =
          i == 0 ? m.h11 * omega_dot[0] + m.h12 * omega_dot[1] : m.h12 * omega_dot[0] + m.h11 * omega_dot[1];
      residual[i] = inertial + cor[i] + FrictionTorque(m, i, w[i]) - tau[i];
    }
    if (with_turn) {
      const T turn = TurnResistance(m, std::get<SmoothCoulomb<T>>(m.friction), w[0] - w[1]);
      residual[0] = residual[0] + turn;
      residual[1] = residual[1] - turn;
    }
    for (int i = 0; i < 2; ++i) residual[i] = residual[i] * inv_scale;
    return true;
  }
};

/// The base quantities the equation error is linear in, in this order.
constexpr int kLinear = 10;
constexpr int kGram = kLinear + 1;  // and the torque

/// z(theta) = (H_sum, H_diff, m_c a, F_v1, F_v2, F_s1, F_s2, offset1, offset2, F_turn).
template <typename T>
void LinearQuantities(const T* theta, Parametrisation mode, double r, double b, T z[kLinear]) {
  if (mode == Parametrisation::kBase) {
    z[0] = theta[kHsum];
    z[1] = theta[kHdiff];
    z[2] = theta[kMca];
  } else {
    T h11, h12, mca;
    InertiaFromTheta(theta, mode, r, b, h11, h12, mca);
    z[0] = h11 + h12;
    z[1] = h11 - h12;
    z[2] = mca;
  }
  const int rest[] = {kFv1, kFv2, kFs1, kFs2, kOff1, kOff2, kFturn};
  for (int j = 0; j < 7; ++j) z[3 + j] = theta[rest[j]];
}

/// The two regressor rows of one sample, each followed by its torque:
/// row . (z, -1) is the per-sample residual (EquationErrorResidual).
void RegressorRows(const double omega[2], const double omega_dot[2], const double tau[2], double r, double b,
                   double width, bool with_turn, double row[2][kGram]) {
  const double c = r / (2.0 * b);
  const double v = r * (omega[0] + omega[1]) * 0.5;
  const double yaw = c * (omega[0] - omega[1]);
  const double sum = 0.5 * (omega_dot[0] + omega_dot[1]);
  const double turn = with_turn ? std::tanh((omega[0] - omega[1]) / width) : 0.0;
  for (int i = 0; i < 2; ++i) {
    double* g = row[i];
    for (int j = 0; j < kGram; ++j) g[j] = 0.0;
    g[0] = sum;                                                      // H_sum
    g[1] = (i == 0 ? 0.5 : -0.5) * (omega_dot[0] - omega_dot[1]);  // H_diff
    g[2] = yaw * ((i == 0 ? c : -c) * v - r * 0.5 * yaw);          // m_c a (Coriolis)
    g[3 + i] = omega[i];                                             // F_v,i
    g[5 + i] = std::tanh(omega[i] / width);                          // F_s,i
    g[7 + i] = 1.0;                                                  // offset_i
    g[9] = i == 0 ? turn : -turn;                                    // F_turn
    g[10] = tau[i];
  }
}

/// The compressed block: R (z(theta), -1), 11 residuals.
struct CompressedResidual {
  const Packing* pack;
  Eigen::Matrix<double, kGram, kGram, Eigen::RowMajor> R;
  Parametrisation mode;
  double r, b;

  template <typename T>
  bool operator()(const T* x, T* residual) const {
    T theta[kParamCount];
    pack->Unpack(x, theta);
    T z[kGram];
    LinearQuantities(theta, mode, r, b, z);
    z[kLinear] = T(-1.0);
    for (int k = 0; k < kGram; ++k) {
      T acc = T(0.0);
      for (int j = 0; j < kGram; ++j)
        if (R(k, j) != 0.0) acc = acc + R(k, j) * z[j];
      residual[k] = acc;
    }
    return true;
  }
};

template <typename Functor, int kResiduals>
ceres::CostFunction* Sized(Functor* f, int block, ceres::Ownership ownership = ceres::TAKE_OWNERSHIP) {
  if (block == Packing::kSmallBlock)
    return new ceres::AutoDiffCostFunction<Functor, kResiduals, Packing::kSmallBlock>(f, ownership);
  return new ceres::AutoDiffCostFunction<Functor, kResiduals, kParamCount>(f, ownership);
}

}  // namespace

void AddEquationErrorPerSample(ceres::Problem& problem, double* x, const Packing& pack,
                               const std::vector<WheelLog>& logs,
                               const std::vector<std::array<std::vector<double>, 2>>& omega_dot,
                               const IdentOptions& o, double scale, ResidualSet& set) {
  // One loss object for every block; the problem deletes it once.
  ceres::LossFunction* loss = nullptr;
  if (o.loss == Loss::kHuber) loss = new ceres::HuberLoss(o.loss_scale / scale);
  if (o.loss == Loss::kCauchy) loss = new ceres::CauchyLoss(o.loss_scale / scale);
  // The samples' functors in one array, in log order, rather than one heap
  // object each between Ceres' own blocks: a cost evaluation reads them in
  // order, and Ceres' residual blocks stay packed together.
  std::size_t samples = 0;
  for (const WheelLog& log : logs) samples += log.size();
  auto functors = std::make_shared<std::vector<EquationErrorResidual>>();
  functors->reserve(samples);
  for (std::size_t f = 0; f < logs.size(); ++f) {
    const WheelLog& log = logs[f];
    for (std::size_t k = 0; k < log.size(); ++k)
      functors->push_back(EquationErrorResidual{&pack,
                                                {log.omega[0][k], log.omega[1][k]},
                                                {omega_dot[f][0][k], omega_dot[f][1][k]},
                                                {log.tau[0][k], log.tau[1][k]},
                                                o.mode,
                                                o.r,
                                                o.b,
                                                o.coulomb_width,
                                                1.0 / scale,
                                                TurnInModel(o.params[kFturn])});
  }
  set.storage.push_back(functors);
  for (EquationErrorResidual& functor : *functors) {
    auto* cost = Sized<EquationErrorResidual, 2>(&functor, pack.block, ceres::DO_NOT_TAKE_OWNERSHIP);
    set.data.push_back(problem.AddResidualBlock(cost, loss, x));
    set.data_residuals += 2;
  }
}

void AddEquationError(ceres::Problem& problem, double* x, const Packing& pack, const std::vector<WheelLog>& logs,
                      const std::vector<std::array<std::vector<double>, 2>>& omega_dot, const IdentOptions& o,
                      double scale, ResidualSet& set) {
  if (o.loss != Loss::kNone) {
    AddEquationErrorPerSample(problem, x, pack, logs, omega_dot, o, scale, set);
    return;
  }
  // Gram matrix of the scaled regressors and torques, upper triangle.
  const bool with_turn = TurnInModel(o.params[kFturn]);
  const double inv = 1.0 / scale;
  double G[kGram][kGram] = {};
  long rows = 0;
  for (std::size_t f = 0; f < logs.size(); ++f) {
    const WheelLog& log = logs[f];
    for (std::size_t k = 0; k < log.size(); ++k) {
      const double w[2] = {log.omega[0][k], log.omega[1][k]};
      const double wd[2] = {omega_dot[f][0][k], omega_dot[f][1][k]};
      const double tau[2] = {log.tau[0][k], log.tau[1][k]};
      double row[2][kGram];
      RegressorRows(w, wd, tau, o.r, o.b, o.coulomb_width, with_turn, row);
      for (const double* g : row)
        for (int a = 0; a < kGram; ++a) {
          const double ga = g[a] * inv * inv;
          if (ga == 0.0) continue;
          for (int c = a; c < kGram; ++c) G[a][c] += ga * g[c];
        }
      rows += 2;
    }
  }
  // R with R^T R = G, from the eigen-decomposition of G equilibrated to a
  // unit diagonal (so small regressors keep their digits): G = D V L V^T D.
  Eigen::Matrix<double, kGram, kGram> S;
  Eigen::Matrix<double, kGram, 1> d;
  for (int a = 0; a < kGram; ++a) d[a] = G[a][a] > 0.0 ? std::sqrt(G[a][a]) : 1.0;
  for (int a = 0; a < kGram; ++a)
    for (int c = a; c < kGram; ++c) S(a, c) = S(c, a) = G[a][c] / (d[a] * d[c]);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, kGram, kGram>> eig(S);
  if (eig.info() != Eigen::Success) throw FitError("equation error: the regressors' Gram matrix is not finite");
  auto* residual = new CompressedResidual{&pack, {}, o.mode, o.r, o.b};
  for (int k = 0; k < kGram; ++k) {
    const double root = std::sqrt(std::max(0.0, eig.eigenvalues()[k]));
    for (int j = 0; j < kGram; ++j) residual->R(k, j) = root * eig.eigenvectors()(j, k) * d[j];
  }
  set.data.push_back(problem.AddResidualBlock(Sized<CompressedResidual, kGram>(residual, pack.block), nullptr, x));
  set.data_residuals += rows;
}

}  // namespace asmc::ident::detail
