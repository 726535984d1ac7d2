#include "core/controller.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "core/step_math.h"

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

/// Paper's ASMC (Plestan et al. 2010 gain law, eqs. 35-37); the arithmetic
/// is that of core/step_math.h.
class AsmcController final : public Controller {
 public:
  AsmcController(const ControllerConfig& cfg, const PlatformParams& nominal)
      : cfg_(cfg),
        model_(SlidingModeModel::Make(cfg, nominal)),
        projected_(cfg.type == ControllerType::kAsmcProjected) {}

  void Reset(ControllerState& state) const override {
    for (int i = 0; i < 2; ++i) {
      const double v = cfg_.k_init[i];
      state.mu[i] = projected_ ? Clamp(v, cfg_.k_min[i], cfg_.k_max[i]) : v;
    }
  }

  void Step(const double x[kStateSize], const ReferencePoint& ref, double Ts, ControllerState& state,
            ControlOutput& out) const override {
    ClampedGains(cfg_, state.mu, out.k);
    SlidingModeTorque(model_, x, ref, out.k, out.tau, out.e, out.s);
    AdaptGains(cfg_, projected_, out.s, Ts, state.mu);
  }

  bool AdaptsGains() const override { return true; }
  const ControllerConfig& config() const override { return cfg_; }
  double look_ahead() const override { return model_.d; }
  const SlidingModeModel& model() const override { return model_; }

 private:
  ControllerConfig cfg_;
  SlidingModeModel model_;
  bool projected_;
};

/// Classic sliding mode control with constant gains.
class SmcController final : public Controller {
 public:
  SmcController(const ControllerConfig& cfg, const PlatformParams& nominal)
      : cfg_(cfg), model_(SlidingModeModel::Make(cfg, nominal)) {}
  void Reset(ControllerState& state) const override {
    state.mu[0] = cfg_.k[0];
    state.mu[1] = cfg_.k[1];
  }
  void Step(const double x[kStateSize], const ReferencePoint& ref, double /*Ts*/, ControllerState& /*state*/,
            ControlOutput& out) const override {
    out.k[0] = cfg_.k[0];
    out.k[1] = cfg_.k[1];
    SlidingModeTorque(model_, x, ref, out.k, out.tau, out.e, out.s);
  }
  bool AdaptsGains() const override { return false; }
  const ControllerConfig& config() const override { return cfg_; }
  double look_ahead() const override { return model_.d; }
  const SlidingModeModel& model() const override { return model_; }

 private:
  ControllerConfig cfg_;
  SlidingModeModel model_;
};

}  // namespace

SlidingModeModel SlidingModeModel::Make(const ControllerConfig& cfg, const PlatformParams& nominal) {
  SlidingModeModel m;
  m.nominal = MakeWheelModel(nominal);
  m.r = nominal.r;
  m.c = nominal.c();
  m.d = nominal.d;
  m.lambda[0] = cfg.lambda[0];
  m.lambda[1] = cfg.lambda[1];
  m.switching = cfg.switching;
  m.width = cfg.width;
  m.inv_width = 1.0 / cfg.width;
  m.compensate = cfg.friction_compensation;
  return m;
}

std::unique_ptr<Controller> MakeController(const ControllerConfig& config, const PlatformParams& nominal) {
  if (std::string msg = config.Validate(); !msg.empty()) throw std::invalid_argument("controller." + msg);
  if (std::string msg = nominal.Validate(); !msg.empty()) throw std::invalid_argument("nominal." + msg);
  if (config.type == ControllerType::kSmc) return std::make_unique<SmcController>(config, nominal);
  return std::make_unique<AsmcController>(config, nominal);
}

}  // namespace asmc
