#include "tuning/parameter_space.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace asmc::tuning {
namespace {

std::string Name(const char* base, int ch) {
  return ch < 0 ? base : std::string(base) + std::to_string(ch + 1);
}

std::string CheckBound(const Bound& b, const std::string& name, bool positive) {
  std::ostringstream os;
  if (b.fixed) {
    if (!std::isfinite(b.value) || (positive ? b.value <= 0.0 : b.value < 0.0))
      os << "variables." << name << ": fixed value must be a finite number " << (positive ? "> 0" : ">= 0")
         << " (got " << b.value << ")";
    return os.str();
  }
  if (!std::isfinite(b.lo) || !std::isfinite(b.hi)) {
    os << "variables." << name << ": bounds must be finite numbers";
  } else if (b.lo > b.hi) {
    os << "variables." << name << ": lower bound " << b.lo << " is above upper bound " << b.hi;
  } else if (positive ? b.lo <= 0.0 : b.lo < 0.0) {
    os << "variables." << name << ": lower bound must be " << (positive ? "> 0" : ">= 0") << " (got " << b.lo
       << ")";
  }
  return os.str();
}

double Lo(const Bound& b) { return b.fixed ? b.value : b.lo; }
double Hi(const Bound& b) { return b.fixed ? b.value : b.hi; }

}  // namespace

std::string TuningSpace::Validate() const {
  for (int i = 0; i < 2; ++i) {
    if (auto m = CheckBound(lambda[i], Name("lambda", i), true); !m.empty()) return m;
    if (auto m = CheckBound(gamma[i], Name("gamma", i), false); !m.empty()) return m;
    if (auto m = CheckBound(epsilon[i], Name("epsilon", i), true); !m.empty()) return m;
    if (auto m = CheckBound(k_min[i], Name("k_min", i), false); !m.empty()) return m;
    if (auto m = CheckBound(k_max[i], Name("k_max", i), false); !m.empty()) return m;
    std::ostringstream os;
    if (Hi(k_min[i]) + gain_gap > Hi(k_max[i])) {
      os << "variables." << Name("k_max", i) << ": upper bound " << Hi(k_max[i])
         << " must be at least the k_min upper bound plus the gap (" << Hi(k_min[i]) << " + " << gain_gap
         << ")";
      return os.str();
    }
    if (k_init[i].fixed) {
      const double v = k_init[i].value;
      if (!std::isfinite(v) || v < Hi(k_min[i]) || v > std::max(Lo(k_max[i]), Lo(k_min[i]) + gain_gap)) {
        os << "variables." << Name("k_init", i)
           << ": a fixed k_init must lie in [k_min upper bound, k_max lower bound] = [" << Hi(k_min[i])
           << ", " << std::max(Lo(k_max[i]), Lo(k_min[i]) + gain_gap) << "] so the ordering holds (got " << v
           << ")";
        return os.str();
      }
    }
  }
  if (!(std::isfinite(gain_gap) && gain_gap > 0.0)) {
    std::ostringstream os;
    os << "variables.gain_gap: must be a finite number > 0 (got " << gain_gap << ")";
    return os.str();
  }
  if (switching != Switching::kSign)
    if (auto m = CheckBound(width, "width", true); !m.empty()) return m;
  if (shared_epsilon && (epsilon[0].fixed != epsilon[1].fixed || epsilon[0].lo != epsilon[1].lo ||
                         epsilon[0].hi != epsilon[1].hi || epsilon[0].value != epsilon[1].value))
    return "variables.epsilon: a shared epsilon needs the same bounds on both channels";
  if (type == ControllerType::kSmc)
    return "controller_type: tuning needs an adaptive controller (asmc or asmc-projected)";
  return {};
}

ParameterMap::ParameterMap(const TuningSpace& space) : space_(space) {
  if (std::string msg = space.Validate(); !msg.empty()) throw std::invalid_argument(msg);
  auto add = [this](Kind kind, int ch, const Bound& b, bool log, const std::string& name) {
    if (b.fixed) return;
    slots_.push_back({kind, ch, log && b.lo > 0.0});
    names_.push_back(name);
    lower_.push_back(slots_.back().log ? std::log(b.lo) : b.lo);
    upper_.push_back(slots_.back().log ? std::log(b.hi) : b.hi);
  };
  for (int i = 0; i < 2; ++i) add(Kind::kLambda, i, space.lambda[i], true, Name("lambda", i));
  for (int i = 0; i < 2; ++i) add(Kind::kGamma, i, space.gamma[i], false, Name("gamma", i));
  if (space.shared_epsilon)
    add(Kind::kEpsilon, -1, space.epsilon[0], true, "epsilon");
  else
    for (int i = 0; i < 2; ++i) add(Kind::kEpsilon, i, space.epsilon[i], true, Name("epsilon", i));
  for (int i = 0; i < 2; ++i) add(Kind::kKmin, i, space.k_min[i], false, Name("k_min", i));
  for (int i = 0; i < 2; ++i)
    if (!space.k_max[i].fixed)
      add(Kind::kKmaxFraction, i, Bound::Range(0.0, 1.0), false, Name("k_max", i) + "_fraction");
  for (int i = 0; i < 2; ++i)
    if (!space.k_init[i].fixed)
      add(Kind::kKinitFraction, i, Bound::Range(0.0, 1.0), false, Name("k_init", i) + "_fraction");
  if (space.switching != Switching::kSign) add(Kind::kWidth, -1, space.width, true, "width");
}

ControllerConfig ParameterMap::Decode(const std::vector<double>& x, const ControllerConfig& base) const {
  if (x.size() != slots_.size()) throw std::invalid_argument("decision vector has the wrong size");
  ControllerConfig c = base;
  c.type = space_.type;
  c.switching = space_.switching;
  double kmax_fraction[2] = {0.0, 0.0}, kinit_fraction[2] = {0.0, 0.0};
  for (int i = 0; i < 2; ++i) {
    // Fixed values first; free ones are overwritten below.
    c.lambda[i] = Lo(space_.lambda[i]);
    c.gamma[i] = Lo(space_.gamma[i]);
    c.epsilon[i] = Lo(space_.epsilon[i]);
    c.k_min[i] = Lo(space_.k_min[i]);
  }
  if (space_.switching != Switching::kSign) c.width = Lo(space_.width);
  for (std::size_t j = 0; j < slots_.size(); ++j) {
    const Slot& s = slots_[j];
    const double v = s.log ? std::exp(x[j]) : x[j];
    switch (s.kind) {
      case Kind::kLambda:
        c.lambda[s.channel] = v;
        break;
      case Kind::kGamma:
        c.gamma[s.channel] = v;
        break;
      case Kind::kEpsilon:
        if (s.channel < 0)
          c.epsilon = {v, v};
        else
          c.epsilon[s.channel] = v;
        break;
      case Kind::kKmin:
        c.k_min[s.channel] = v;
        break;
      case Kind::kKmaxFraction:
        kmax_fraction[s.channel] = std::clamp(v, 0.0, 1.0);
        break;
      case Kind::kKinitFraction:
        kinit_fraction[s.channel] = std::clamp(v, 0.0, 1.0);
        break;
      case Kind::kWidth:
        c.width = v;
        break;
    }
  }
  for (int i = 0; i < 2; ++i) {
    if (space_.k_max[i].fixed) {
      c.k_max[i] = space_.k_max[i].value;
    } else {
      const double lo = std::max(space_.k_max[i].lo, c.k_min[i] + space_.gain_gap);
      c.k_max[i] = lo + kmax_fraction[i] * (space_.k_max[i].hi - lo);
    }
    c.k_init[i] = space_.k_init[i].fixed ? space_.k_init[i].value
                                         : c.k_min[i] + kinit_fraction[i] * (c.k_max[i] - c.k_min[i]);
  }
  return c;
}

std::vector<double> ParameterMap::Encode(const ControllerConfig& c) const {
  std::vector<double> x(slots_.size());
  for (std::size_t j = 0; j < slots_.size(); ++j) {
    const Slot& s = slots_[j];
    const int ch = s.channel < 0 ? 0 : s.channel;
    double v = 0.0;
    switch (s.kind) {
      case Kind::kLambda:
        v = c.lambda[ch];
        break;
      case Kind::kGamma:
        v = c.gamma[ch];
        break;
      case Kind::kEpsilon:
        v = c.epsilon[ch];
        break;
      case Kind::kKmin:
        v = c.k_min[ch];
        break;
      case Kind::kKmaxFraction: {
        const double kmin = std::clamp(c.k_min[ch], Lo(space_.k_min[ch]), Hi(space_.k_min[ch]));
        const double lo = std::max(space_.k_max[ch].lo, kmin + space_.gain_gap);
        v = space_.k_max[ch].hi > lo ? (c.k_max[ch] - lo) / (space_.k_max[ch].hi - lo) : 0.0;
        break;
      }
      case Kind::kKinitFraction:
        v = c.k_max[ch] > c.k_min[ch] ? (c.k_init[ch] - c.k_min[ch]) / (c.k_max[ch] - c.k_min[ch]) : 0.0;
        break;
      case Kind::kWidth:
        v = c.width;
        break;
    }
    if (s.log) v = std::log(std::max(v, 1e-300));
    x[j] = std::clamp(v, lower_[j], upper_[j]);
  }
  return x;
}

std::vector<VariableReport> ParameterMap::Report(const ControllerConfig& c) const {
  std::vector<VariableReport> out;
  auto add = [&out](const std::string& name, const char* unit, double v, const Bound& b, bool log) {
    VariableReport r{name, unit, v, Lo(b), Hi(b), b.fixed, 0};
    if (!b.fixed && r.hi > r.lo) {
      const bool use_log = log && r.lo > 0.0 && v > 0.0;
      const double u = use_log ? (std::log(v) - std::log(r.lo)) / (std::log(r.hi) - std::log(r.lo))
                               : (v - r.lo) / (r.hi - r.lo);
      r.at_bound = u <= 0.01 ? -1 : (u >= 0.99 ? 1 : 0);
    }
    out.push_back(r);
  };
  for (int i = 0; i < 2; ++i) {
    add(Name("lambda", i), "1/s", c.lambda[i], space_.lambda[i], true);
    add(Name("gamma", i), "1/m", c.gamma[i], space_.gamma[i], false);
    add(Name("epsilon", i), "m/s", c.epsilon[i], space_.epsilon[i], true);
    add(Name("k_min", i), "m/s^2", c.k_min[i], space_.k_min[i], false);
    Bound kmax = space_.k_max[i];
    if (!kmax.fixed) kmax.lo = std::max(kmax.lo, c.k_min[i] + space_.gain_gap);
    add(Name("k_max", i), "m/s^2", c.k_max[i], kmax, false);
    add(Name("k_init", i), "m/s^2", c.k_init[i],
        space_.k_init[i].fixed ? space_.k_init[i] : Bound::Range(c.k_min[i], c.k_max[i]), false);
  }
  if (space_.switching != Switching::kSign) add("width", "m/s", c.width, space_.width, true);
  return out;
}

}  // namespace asmc::tuning
