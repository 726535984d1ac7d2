// Equation-error residuals (Ceres autodiff; kept in one translation unit).

#include <ceres/ceres.h>

#include "identification/residuals.h"

namespace asmc::ident::detail {
namespace {

struct EquationErrorResidual {
  double omega[2], omega_dot[2], tau[2];
  Parametrisation mode;
  double r, b, width, inv_scale;
  bool with_turn;

  template <typename T>
  bool operator()(const T* theta, T* residual) const {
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

}  // namespace

void AddEquationError(ceres::Problem& problem, double* theta, const std::vector<WheelLog>& logs,
                      const std::vector<std::array<std::vector<double>, 2>>& omega_dot, const IdentOptions& o,
                      double scale, ResidualSet& set) {
  // One loss object for every block; the problem deletes it once.
  ceres::LossFunction* loss = nullptr;
  if (o.loss == Loss::kHuber) loss = new ceres::HuberLoss(o.loss_scale / scale);
  if (o.loss == Loss::kCauchy) loss = new ceres::CauchyLoss(o.loss_scale / scale);
  for (std::size_t f = 0; f < logs.size(); ++f) {
    const WheelLog& log = logs[f];
    for (std::size_t k = 0; k < log.size(); ++k) {
      auto* cost = new ceres::AutoDiffCostFunction<EquationErrorResidual, 2, kThetaSize>(
          new EquationErrorResidual{{log.omega[0][k], log.omega[1][k]},
                                    {omega_dot[f][0][k], omega_dot[f][1][k]},
                                    {log.tau[0][k], log.tau[1][k]},
                                    o.mode,
                                    o.r,
                                    o.b,
                                    o.coulomb_width,
                                    1.0 / scale,
                                    TurnInModel(o.params[kFturn])});
      set.data.push_back(problem.AddResidualBlock(cost, loss, theta));
      set.data_residuals += 2;
    }
  }
}

}  // namespace asmc::ident::detail
