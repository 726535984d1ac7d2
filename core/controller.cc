#include "core/controller.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "core/step_math.h"

namespace asmc {

const char* ToString(Switching s) { return NameOf(kSwitchingNames, s); }

bool ParseSwitching(const std::string& text, Switching* out) { return ParseNamed(kSwitchingNames, text, out); }

std::string SwitchingNameList() { return NameList(kSwitchingNames); }

LawVariant ControllerConfig::Active() const {
  LawVariant out;
  bool found = false;
  Laws::ForEach([&](const auto* tag) {
    using L = std::remove_cv_t<std::remove_pointer_t<decltype(tag)>>;
    for (std::size_t i = 0; i < L::kNames.size() && !found; ++i) {
      if (type != L::kNames[i]) continue;
      L law = std::get<L>(laws);
      law.SetVariant(static_cast<int>(i));
      out = law;
      found = true;
    }
  });
  if (!found) throw std::invalid_argument("type: must be one of " + LawNameList() + " (got '" + type + "')");
  return out;
}

Problem ControllerConfig::Validate() const {
  std::ostringstream os;
  if (!IsLawName(type)) return {"type", "must be one of " + LawNameList() + " (got '" + type + "')"};
  for (int i = 0; i < 2; ++i) {
    if (!(std::isfinite(lambda[i]) && lambda[i] > 0.0)) {
      os << "must be a finite number > 0 (got " << lambda[i] << ")";
      return {"lambda[" + std::to_string(i) + "]", os.str()};
    }
  }
  if (Problem p = VisitLaw(Active(), [](const auto& law) { return ValidateLaw(law); })) return p;
  if (switching != Switching::kSign && !(std::isfinite(width) && width > 0.0)) {
    os << "must be a finite number > 0 for switching '" << ToString(switching) << "' (got " << width << ")";
    return {"width", os.str()};
  }
  return {};
}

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

Controller::Controller(const ControllerConfig& config, const PlatformParams& nominal) : config_(config) {
  if (std::string msg = config.Validate(); !msg.empty()) throw std::invalid_argument("controller." + msg);
  if (std::string msg = nominal.Validate(); !msg.empty()) throw std::invalid_argument("nominal." + msg);
  law_ = config.Active();
  model_ = SlidingModeModel::Make(config, nominal);
}

void Controller::Reset(ControllerState& state) const {
  VisitLaw(law_, [&](const auto& law) {
    using L = std::remove_cvref_t<decltype(law)>;
    typename L::template State<double> st;
    law.Reset(st);
    state.law = st;
  });
}

// Flattened: the law's step is inlined into the dispatch, so that one step
// is one call, not two that each save and restore the callee-saved
// registers (7 % of a step's instructions). Only here: LawStep forced
// inline everywhere made the closed loop 5 % slower.
[[gnu::flatten]] void Controller::Step(const double x[kStateSize], const ReferencePoint& ref, double Ts,
                                       ControllerState& state, ControlOutput& out) const {
  VisitLaw(law_, [&](const auto& law) {
    using L = std::remove_cvref_t<decltype(law)>;
    auto* st = std::get_if<typename L::template State<double>>(&state.law);
    if (!st) throw InternalError("Controller::Step: the state belongs to another law (call Reset first)");
    double sp, cp;
    SinCos(x[kPhi], &sp, &cp);
    LawStep(model_, law, *st, x, sp, cp, ref, Ts, out.tau, out.e, out.s, out.k);
  });
}

bool Controller::AdaptsGains() const {
  return VisitLaw(law_, [](const auto& law) { return law.Adapts(); });
}

namespace {

/// Calls f(law, parameter) for the parameter `name` of the config's law.
template <typename Config, typename F>
bool WithLawParameter(Config& c, const std::string& name, F&& f) {
  bool found = false;
  Laws::ForEach([&](const auto* tag) {
    using L = std::remove_cv_t<std::remove_pointer_t<decltype(tag)>>;
    bool named = false;
    for (const char* n : L::kNames) named = named || c.type == n;
    if (!named || found) return;
    if (const LawParameter<L>* p = FindParameter<L>(name)) {
      f(std::get<L>(c.laws), *p);
      found = true;
    }
  });
  return found;
}

}  // namespace

bool ControllerParameter(const ControllerConfig& c, const std::string& name, int channel, double* out) {
  if (name == "lambda") return *out = c.lambda[channel], true;
  if (name == "width") return *out = c.width, true;
  return WithLawParameter(c, name, [&](const auto& law, const auto& p) { *out = (law.*p.value)[channel]; });
}

bool SetControllerParameter(ControllerConfig& c, const std::string& name, int channel, double value) {
  if (name == "lambda") return c.lambda[channel] = value, true;
  if (name == "width") return c.width = value, true;
  return WithLawParameter(c, name, [&](auto& law, const auto& p) { (law.*p.value)[channel] = value; });
}

std::unique_ptr<Controller> MakeController(const ControllerConfig& config, const PlatformParams& nominal) {
  return std::make_unique<Controller>(config, nominal);
}

}  // namespace asmc
