#include "tuning/parameter_space.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace asmc::tuning {
namespace {

std::string Name(const std::string& base, int ch) { return ch < 0 ? base : base + std::to_string(ch + 1); }

Problem CheckBound(const Bound& b, const std::string& name, ParamSign sign) {
  std::ostringstream os;
  const bool positive = sign == ParamSign::kPositive;
  const bool any = sign == ParamSign::kAny;
  auto admissible = [&](double v) { return any || (positive ? v > 0.0 : v >= 0.0); };
  const char* need = positive ? "> 0" : ">= 0";
  if (b.fixed) {
    if (!std::isfinite(b.value) || !admissible(b.value))
      os << "fixed value must be a finite number" << (any ? "" : std::string(" ") + need)
         << " (got " << b.value << ")";
    return {os.str().empty() ? "" : "variables." + name, os.str()};
  }
  if (!std::isfinite(b.lo) || !std::isfinite(b.hi)) {
    os << "bounds must be finite numbers";
  } else if (b.lo > b.hi) {
    os << "lower bound " << b.lo << " is above upper bound " << b.hi;
  } else if (!admissible(b.lo)) {
    os << "lower bound must be " << need << " (got " << b.lo << ")";
  }
  return {os.str().empty() ? "" : "variables." + name, os.str()};
}

double Lo(const Bound& b) { return b.fixed ? b.value : b.lo; }
double Hi(const Bound& b) { return b.fixed ? b.value : b.hi; }

}  // namespace

std::vector<SpaceParameter> SpaceParameters(const std::string& law, Switching switching) {
  std::vector<SpaceParameter> out;
  SpaceParameter lambda;
  lambda.name = "lambda", lambda.unit = "1/s", lambda.sign = ParamSign::kPositive;
  lambda.lo = 0.2, lambda.hi = 5.0, lambda.scale = ParamScale::kLog;
  out.push_back(lambda);
  bool found = false;
  Laws::ForEach([&](const auto* tag) {
    using L = std::remove_cv_t<std::remove_pointer_t<decltype(tag)>>;
    bool named = false;
    for (const char* n : L::kNames) named = named || law == n;
    if (!named) return;
    found = true;
    for (const auto& p : L::kParameters)
      if (UsesParameter(p, law))
        out.push_back({p.name, p.unit, p.sign, p.lo, p.hi, p.scale, p.order, p.other ? p.other : "",
                     p.other2 ? p.other2 : ""});
  });
  if (!found) throw std::invalid_argument("controller_type: must be one of " + LawNameList() + " (got '" + law + "')");
  if (switching != Switching::kSign) {
    SpaceParameter width = lambda;
    width.name = "width", width.unit = "m/s", width.lo = 0.005, width.hi = 0.5, width.per_channel = false;
    out.push_back(width);
  }
  return out;
}

Bound TuningSpace::At(const std::string& name, int channel) const {
  if (const auto it = bounds.find(name); it != bounds.end()) return it->second[channel < 0 ? 0 : channel];
  for (const SpaceParameter& p : SpaceParameters(type, switching))
    if (p.name == name) return Bound::Range(p.lo, p.hi);
  return Bound::Range(0.0, 0.0);
}

void TuningSpace::Set(const std::string& name, int channel, const Bound& bound) {
  std::array<Bound, 2> b = {At(name, 0), At(name, 1)};
  for (int i = 0; i < 2; ++i)
    if (channel < 0 || channel == i) b[static_cast<std::size_t>(i)] = bound;
  bounds[name] = b;
}

Problem TuningSpace::Validate() const {
  if (!IsLawName(type)) return {"controller_type", "must be one of " + LawNameList() + " (got '" + type + "')"};
  const std::vector<SpaceParameter> params = SpaceParameters(type, switching);
  for (const auto& [name, b] : bounds) {
    const std::string& key = name;  // a structured binding cannot be captured before C++20 in clang 14
    const bool known = std::any_of(params.begin(), params.end(), [&](const auto& p) { return p.name == key; });
    // The width of sign switching is never searched: its bounds may stay.
    if (!known && name != "width")
      return {"variables." + name, "law '" + type + "' has no such parameter"};
  }
  for (const SpaceParameter& p : params) {
    const int channels = p.per_channel ? 2 : 1;
    for (int i = 0; i < channels; ++i) {
      const std::string name = p.per_channel ? Name(p.name, i) : p.name;
      const Bound b = At(p.name, i);
      if (p.order != ParamOrder::kBetween)
        if (Problem m = CheckBound(b, name, p.sign)) return m;
      std::ostringstream os;
      if (p.order == ParamOrder::kAbove) {
        const Bound other = At(p.other, i);
        if (Hi(other) + gain_gap > Hi(b)) {
          os << "upper bound " << Hi(b) << " must be at least the " << p.other
             << " upper bound plus the gap (" << Hi(other) << " + " << gain_gap << ")";
          return {"variables." + name, os.str()};
        }
      }
      if (p.order == ParamOrder::kBetween && b.fixed) {
        const Bound lo = At(p.other, i), hi = At(p.other2, i);
        const double top = std::max(Lo(hi), Lo(lo) + gain_gap);
        if (!std::isfinite(b.value) || b.value < Hi(lo) || b.value > top) {
          os << "a fixed " << p.name << " must lie in [" << p.other << " upper bound, "
             << p.other2 << " lower bound] = [" << Hi(lo) << ", " << top << "] so the ordering holds (got "
             << b.value << ")";
          return {"variables." + name, os.str()};
        }
      }
    }
    if (shared.count(p.name)) {
      const Bound a = At(p.name, 0), c = At(p.name, 1);
      if (a.fixed != c.fixed || a.lo != c.lo || a.hi != c.hi || a.value != c.value)
        return {"variables." + p.name, "a shared " + p.name + " needs the same bounds on both channels"};
    }
  }
  if (!(std::isfinite(gain_gap) && gain_gap > 0.0)) {
    std::ostringstream os;
    os << "must be a finite number > 0 (got " << gain_gap << ")";
    return {"variables.gain_gap", os.str()};
  }
  return {};
}

ParameterMap::ParameterMap(const TuningSpace& space) : space_(space) {
  if (Problem msg = space.Validate()) throw std::invalid_argument(msg.Text());
  params_ = SpaceParameters(space.type, space.switching);
  for (std::size_t k = 0; k < params_.size(); ++k) {
    const SpaceParameter& p = params_[k];
    const bool fraction = p.order != ParamOrder::kNone;
    const bool one = !p.per_channel || space.shared.count(p.name) > 0;
    for (int i = 0; i < (one ? 1 : 2); ++i) {
      const Bound b = space.At(p.name, i);
      if (b.fixed) continue;
      const int channel = one ? -1 : i;
      const bool log = !fraction && p.scale == ParamScale::kLog && b.lo > 0.0;
      slots_.push_back({k, channel, log, fraction});
      const std::string name = p.per_channel && !one ? Name(p.name, i) : p.name;
      names_.push_back(fraction ? name + "_fraction" : name);
      lower_.push_back(fraction ? 0.0 : (log ? std::log(b.lo) : b.lo));
      upper_.push_back(fraction ? 1.0 : (log ? std::log(b.hi) : b.hi));
    }
  }
}

std::size_t ParameterMap::Index(const std::string& name) const {
  for (std::size_t k = 0; k < params_.size(); ++k)
    if (params_[k].name == name) return k;
  throw InternalError("ParameterMap: no parameter " + name);
}

double ParameterMap::Get(const ControllerConfig& c, std::size_t param, int channel) const {
  double v = 0.0;
  if (!ControllerParameter(c, params_[param].name, channel < 0 ? 0 : channel, &v))
    throw InternalError("ParameterMap: the config has no parameter " + params_[param].name);
  return v;
}

void ParameterMap::Set(ControllerConfig& c, std::size_t param, int channel, double v) const {
  for (int i = 0; i < 2; ++i)
    if (channel < 0 || channel == i) SetControllerParameter(c, params_[param].name, i, v);
}

ControllerConfig ParameterMap::Decode(const std::vector<double>& x, const ControllerConfig& base) const {
  if (x.size() != slots_.size()) throw InternalError("ParameterMap::Decode: decision vector of the wrong size");
  ControllerConfig c = base;
  c.type = space_.type;
  c.switching = space_.switching;
  // Fixed values first; free ones are written below.
  for (std::size_t k = 0; k < params_.size(); ++k)
    for (int i = 0; i < 2; ++i)
      if (space_.At(params_[k].name, i).fixed) Set(c, k, i, space_.At(params_[k].name, i).value);
  std::vector<std::array<double, 2>> fraction(params_.size(), {0.0, 0.0});
  for (std::size_t j = 0; j < slots_.size(); ++j) {
    const Slot& s = slots_[j];
    const double v = s.log ? std::exp(x[j]) : x[j];
    if (s.fraction) {
      for (int i = 0; i < 2; ++i)
        if (s.channel < 0 || s.channel == i) fraction[s.param][i] = std::clamp(v, 0.0, 1.0);
    } else {
      // exp(log(hi)) may land an ulp beyond hi: a derived value is clamped
      // to the range it was drawn from.
      const Bound b = space_.At(params_[s.param].name, s.channel < 0 ? 0 : s.channel);
      Set(c, s.param, s.channel, std::clamp(v, Lo(b), std::max(Lo(b), Hi(b))));
    }
  }
  // The orderings, in declaration order, from the values they depend on.
  for (std::size_t k = 0; k < params_.size(); ++k) {
    const SpaceParameter& p = params_[k];
    if (p.order == ParamOrder::kNone) continue;
    for (int i = 0; i < 2; ++i) {
      const Bound b = space_.At(p.name, i);
      if (b.fixed) continue;
      double v = 0.0;
      // lo + f (hi - lo) may round past hi at f = 1: clamped, so that the
      // set always satisfies the order it was decoded under.
      if (p.order == ParamOrder::kAbove) {
        const double lo = std::max(b.lo, Get(c, Index(p.other), i) + space_.gain_gap);
        v = std::clamp(lo + fraction[k][i] * (b.hi - lo), lo, std::max(lo, b.hi));
      } else {
        const double lo = Get(c, Index(p.other), i), hi = Get(c, Index(p.other2), i);
        v = std::clamp(lo + fraction[k][i] * (hi - lo), lo, std::max(lo, hi));
      }
      Set(c, k, i, v);
    }
  }
  // A decoded set is the tool's own: one that breaks its law's rules is a
  // defect of asmc, never the user's input.
  if (Problem m = c.Validate()) throw InternalError("decoded gain set breaks its law's rules: controller." + m.Text());
  return c;
}

std::vector<double> ParameterMap::Encode(const ControllerConfig& config) const {
  // The values of the law being tuned, whichever law the config runs.
  ControllerConfig c = config;
  c.type = space_.type;
  // The values as Decode would give them back, in declaration order (an
  // ordering refers to parameters declared before it): each within its
  // range and its ordering, so that a config outside the space (a k_min
  // above its range, say) keeps the values that depend on it.
  std::vector<std::array<double, 2>> held(params_.size(), {0.0, 0.0});
  for (std::size_t k = 0; k < params_.size(); ++k) {
    const SpaceParameter& p = params_[k];
    for (int i = 0; i < 2; ++i) {
      const Bound b = space_.At(p.name, i);
      double v = b.fixed ? b.value : Get(c, k, i);
      if (b.fixed) {
      } else if (p.order == ParamOrder::kAbove) {
        const double lo = std::max(b.lo, held[Index(p.other)][static_cast<std::size_t>(i)] + space_.gain_gap);
        v = std::clamp(v, lo, std::max(lo, b.hi));
      } else if (p.order == ParamOrder::kBetween) {
        const double lo = held[Index(p.other)][static_cast<std::size_t>(i)];
        const double hi = held[Index(p.other2)][static_cast<std::size_t>(i)];
        v = std::clamp(v, lo, std::max(lo, hi));
      } else {
        v = std::clamp(v, Lo(b), std::max(Lo(b), Hi(b)));
      }
      held[k][static_cast<std::size_t>(i)] = v;
    }
  }
  std::vector<double> x(slots_.size());
  for (std::size_t j = 0; j < slots_.size(); ++j) {
    const Slot& s = slots_[j];
    const SpaceParameter& p = params_[s.param];
    const int ch = s.channel < 0 ? 0 : s.channel;
    const auto at = static_cast<std::size_t>(ch);
    double v = held[s.param][at];
    if (p.order == ParamOrder::kAbove) {
      const Bound b = space_.At(p.name, ch);
      const double lo = std::max(b.lo, held[Index(p.other)][at] + space_.gain_gap);
      v = b.hi > lo ? (v - lo) / (b.hi - lo) : 0.0;
    } else if (p.order == ParamOrder::kBetween) {
      const double lo = held[Index(p.other)][at], hi = held[Index(p.other2)][at];
      v = hi > lo ? (v - lo) / (hi - lo) : 0.0;
    }
    if (s.log) v = std::log(std::max(v, 1e-300));
    x[j] = std::clamp(v, lower_[j], upper_[j]);
  }
  return x;
}

std::vector<VariableReport> ParameterMap::Report(const ControllerConfig& c) const {
  std::vector<VariableReport> out;
  for (std::size_t k = 0; k < params_.size(); ++k) {
    const SpaceParameter& p = params_[k];
    for (int i = 0; i < (p.per_channel ? 2 : 1); ++i) {
      Bound b = space_.At(p.name, i);
      const double v = Get(c, k, i);
      if (!b.fixed && p.order == ParamOrder::kAbove) b.lo = std::max(b.lo, Get(c, Index(p.other), i) + space_.gain_gap);
      if (!b.fixed && p.order == ParamOrder::kBetween)
        b = Bound::Range(Get(c, Index(p.other), i), Get(c, Index(p.other2), i));
      VariableReport r{p.per_channel ? Name(p.name, i) : p.name, p.unit, v, Lo(b), Hi(b), b.fixed, 0, {}, {}};
      if (p.order == ParamOrder::kBetween) r.order_low = p.other, r.order_high = p.other2;
      if (!b.fixed && r.hi > r.lo) {
        const bool use_log = p.scale == ParamScale::kLog && p.order == ParamOrder::kNone && r.lo > 0.0 && v > 0.0;
        const double u = use_log ? (std::log(v) - std::log(r.lo)) / (std::log(r.hi) - std::log(r.lo))
                                 : (v - r.lo) / (r.hi - r.lo);
        r.at_bound = u <= 0.01 ? -1 : (u >= 0.99 ? 1 : 0);
      }
      out.push_back(r);
    }
  }
  return out;
}

}  // namespace asmc::tuning
