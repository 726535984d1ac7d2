#include "core/controller.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace asmc {

const char* ToString(Switching s) {
  switch (s) {
    case Switching::kSign:
      return "sign";
    case Switching::kSat:
      return "sat";
    case Switching::kTanh:
      return "tanh";
  }
  return "?";
}

const char* ToString(ControllerType t) {
  switch (t) {
    case ControllerType::kAsmc:
      return "asmc";
    case ControllerType::kAsmcProjected:
      return "asmc-projected";
    case ControllerType::kSmc:
      return "smc";
  }
  return "?";
}

bool ParseSwitching(const std::string& text, Switching* out) {
  for (Switching s : {Switching::kSign, Switching::kSat, Switching::kTanh}) {
    if (text == ToString(s)) {
      *out = s;
      return true;
    }
  }
  return false;
}

bool ParseControllerType(const std::string& text, ControllerType* out) {
  for (ControllerType t : {ControllerType::kAsmc, ControllerType::kAsmcProjected, ControllerType::kSmc}) {
    if (text == ToString(t)) {
      *out = t;
      return true;
    }
  }
  return false;
}

std::string ControllerConfig::Validate() const {
  std::ostringstream os;
  auto bad = [&os](const char* key, int i, const char* allowed, double v) {
    os << key << "[" << i << "]: " << allowed << " (got " << v << ")";
    return os.str();
  };
  for (int i = 0; i < 2; ++i) {
    if (!(std::isfinite(lambda[i]) && lambda[i] > 0.0))
      return bad("lambda", i, "must be a finite number > 0", lambda[i]);
    if (type == ControllerType::kSmc) {
      if (!(std::isfinite(k[i]) && k[i] >= 0.0)) return bad("k", i, "must be a finite number >= 0", k[i]);
      continue;
    }
    if (!(std::isfinite(gamma[i]) && gamma[i] >= 0.0))
      return bad("gamma", i, "must be a finite number >= 0", gamma[i]);
    if (!(std::isfinite(epsilon[i]) && epsilon[i] > 0.0))
      return bad("epsilon", i, "must be a finite number > 0", epsilon[i]);
    if (!(std::isfinite(k_min[i]) && k_min[i] >= 0.0))
      return bad("k_min", i, "must be a finite number >= 0", k_min[i]);
    if (!(std::isfinite(k_max[i]) && k_max[i] >= 0.0))
      return bad("k_max", i, "must be a finite number >= 0", k_max[i]);
    if (k_min[i] > k_max[i]) {
      os << "k_min[" << i << "]: must not exceed k_max[" << i << "] (got k_min " << k_min[i] << " > k_max "
         << k_max[i] << ")";
      return os.str();
    }
    if (!std::isfinite(k_init[i])) return bad("k_init", i, "must be a finite number", k_init[i]);
  }
  if (switching != Switching::kSign && !(std::isfinite(width) && width > 0.0)) {
    os << "width: must be a finite number > 0 for switching '" << ToString(switching) << "' (got " << width
       << ")";
    return os.str();
  }
  return {};
}

namespace {

/// The part every sliding mode controller here shares: errors, s, and the
/// map from the outer-loop acceleration u0 + us to torques (eqs. 26-31).
class FeedbackLinearization {
 public:
  FeedbackLinearization(const ControllerConfig& cfg, const PlatformParams& nominal)
      : cfg_(cfg),
        model_(MakeWheelModel(nominal)),
        r_(nominal.r),
        c_(nominal.c()),
        d_(nominal.d),
        compensate_(cfg.friction_compensation) {}

  /// Computes e, s (into out) and returns in out.tau the torque for us = -k sw(s).
  void Compute(const double x[kStateSize], const ReferencePoint& ref, const double k[2],
               ControlOutput& out) const {
    const double cp = std::cos(x[kPhi]);
    const double sp = std::sin(x[kPhi]);
    const double omega[2] = {x[kOmega1], x[kOmega2]};
    const OutputJacobian J = MakeOutputJacobian(r_, c_, d_, cp, sp);
    double jdw[2];
    OutputJacobianRate(r_, c_, d_, cp, sp, omega, jdw);

    const double y[2] = {x[kX] + d_ * cp, x[kY] + d_ * sp};
    double u[2];
    for (int i = 0; i < 2; ++i) {
      const double jw = i == 0 ? J.j11 * omega[0] + J.j12 * omega[1] : J.j21 * omega[0] + J.j22 * omega[1];
      const double e = y[i] - ref.p[i];
      const double e_dot = jw - ref.v[i];
      const double s = e_dot + cfg_.lambda[i] * e;
      out.e[i] = e;
      out.s[i] = s;
      out.k[i] = k[i];
      // u0 = -J_dot omega + y_d_ddot - Lambda e_dot (eq. 31), us = -k sw(s) (eq. 35).
      u[i] = -jdw[i] + ref.a[i] - cfg_.lambda[i] * e_dot -
             k[i] * SwitchingFunction(cfg_.switching, cfg_.width, s);
    }
    // tau = H0 J^-1 u + C0(omega) + tau_f_hat(omega) (eq. 29).
    const double inv_det = 1.0 / J.Det();
    const double a0 = (J.j22 * u[0] - J.j12 * u[1]) * inv_det;
    const double a1 = (-J.j21 * u[0] + J.j11 * u[1]) * inv_det;
    double cor[2];
    CoriolisTorque(model_, omega, cor);
    out.tau[0] = model_.h11 * a0 + model_.h12 * a1 + cor[0];
    out.tau[1] = model_.h12 * a0 + model_.h11 * a1 + cor[1];
    if (compensate_) {
      out.tau[0] += FrictionTorque(model_, 0, omega[0]);
      out.tau[1] += FrictionTorque(model_, 1, omega[1]);
    }
  }

  const ControllerConfig& config() const { return cfg_; }
  double look_ahead() const { return d_; }

 private:
  ControllerConfig cfg_;
  WheelModel<double> model_;
  double r_, c_, d_;
  bool compensate_;
};

/// Paper's ASMC (Plestan et al. 2010 gain law, eqs. 35-37).
class AsmcController final : public Controller {
 public:
  AsmcController(const ControllerConfig& cfg, const PlatformParams& nominal)
      : fl_(cfg, nominal), projected_(cfg.type == ControllerType::kAsmcProjected) {}

  void Reset(ControllerState& state) const override {
    const ControllerConfig& c = fl_.config();
    for (int i = 0; i < 2; ++i)
      state.mu[i] = projected_ ? Clamp(c.k_init[i], c.k_min[i], c.k_max[i]) : c.k_init[i];
  }

  void Step(const double x[kStateSize], const ReferencePoint& ref, double Ts, ControllerState& state,
            ControlOutput& out) const override {
    const ControllerConfig& c = fl_.config();
    const double k[2] = {Clamp(state.mu[0], c.k_min[0], c.k_max[0]),
                         Clamp(state.mu[1], c.k_min[1], c.k_max[1])};
    fl_.Compute(x, ref, k, out);
    for (int i = 0; i < 2; ++i) {
      // mu_dot = gamma |s| sign(|s| - epsilon) (eq. 36), one Euler step.
      const double as = std::abs(out.s[i]);
      const double dir = as > c.epsilon[i] ? 1.0 : (as < c.epsilon[i] ? -1.0 : 0.0);
      double mu = state.mu[i] + Ts * c.gamma[i] * as * dir;
      if (projected_) mu = Clamp(mu, c.k_min[i], c.k_max[i]);
      state.mu[i] = mu;
    }
  }

  bool AdaptsGains() const override { return true; }
  const ControllerConfig& config() const override { return fl_.config(); }
  double look_ahead() const override { return fl_.look_ahead(); }

 private:
  static double Clamp(double v, double lo, double hi) { return v < lo ? lo : (v > hi ? hi : v); }
  FeedbackLinearization fl_;
  bool projected_;
};

/// Classic sliding mode control with constant gains.
class SmcController final : public Controller {
 public:
  SmcController(const ControllerConfig& cfg, const PlatformParams& nominal) : fl_(cfg, nominal) {}
  void Reset(ControllerState& state) const override {
    state.mu[0] = fl_.config().k[0];
    state.mu[1] = fl_.config().k[1];
  }
  void Step(const double x[kStateSize], const ReferencePoint& ref, double /*Ts*/, ControllerState& /*state*/,
            ControlOutput& out) const override {
    fl_.Compute(x, ref, fl_.config().k.data(), out);
  }
  bool AdaptsGains() const override { return false; }
  const ControllerConfig& config() const override { return fl_.config(); }
  double look_ahead() const override { return fl_.look_ahead(); }

 private:
  FeedbackLinearization fl_;
};

}  // namespace

std::unique_ptr<Controller> MakeController(const ControllerConfig& config, const PlatformParams& nominal) {
  if (std::string msg = config.Validate(); !msg.empty()) throw std::invalid_argument("controller." + msg);
  if (std::string msg = nominal.Validate(); !msg.empty()) throw std::invalid_argument("nominal." + msg);
  if (config.type == ControllerType::kSmc) return std::make_unique<SmcController>(config, nominal);
  return std::make_unique<AsmcController>(config, nominal);
}

}  // namespace asmc
