#pragma once
/// What `asmc tune` searches: the surface's Lambda (per channel) and
/// boundary-layer width, and every parameter the tuned law declares
/// (core/law.h), each with bounds or fixed, mapped to and from the NLopt
/// decision vector. A law's declared orderings hold for every decision
/// vector by reparametrisation (docs/tuning.md), e.g. for the ASMC:
///   K_max  = lo + u (K_max_hi - lo),  lo = max(K_max_lo, K_min + gap), u in [0, 1]
///   k_init = K_min + v (K_max - K_min),                               v in [0, 1]
/// Parameters declared on a log scale (Lambda, epsilon, the width) are
/// searched on it.

#include <array>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "core/controller.h"

namespace asmc::tuning {

/// One tunable scalar: a range, or fixed at a value.
struct Bound {
  double lo = 0.0, hi = 0.0;
  bool fixed = false;
  double value = 0.0;  ///< when fixed
  static Bound Range(double lo, double hi) { return {lo, hi, false, 0.0}; }
  static Bound Fixed(double v) { return {v, v, true, v}; }
};

/// A parameter the space can search, as the surface or a law declares it.
struct SpaceParameter {
  std::string name, unit;
  ParamSign sign = ParamSign::kAny;
  double lo = 0.0, hi = 0.0;  ///< default search range
  ParamScale scale = ParamScale::kLinear;
  ParamOrder order = ParamOrder::kNone;
  std::string other, other2;
  bool per_channel = true;  ///< false for the width: one value
};

/// The parameters of the surface (lambda first, width last) around those
/// of a law, in the order of the decision vector. Throws for an unknown law.
std::vector<SpaceParameter> SpaceParameters(const std::string& law, Switching switching);

/// The tunable variables of one law, per channel (index 0, 1), with the
/// defaults its declarations give (units as declared).
struct TuningSpace {
  std::string type = "asmc";              ///< the law being tuned
  Switching switching = Switching::kSat;  ///< the switching function being tuned
  /// Bounds by parameter name; a parameter not listed has its declared range.
  std::map<std::string, std::array<Bound, 2>> bounds;
  /// Parameters searched as one value for both channels.
  std::set<std::string> shared;
  double gain_gap = 0.5;  ///< a kAbove parameter is at least the other + this

  /// The bounds of a parameter's channel (the declared default when not set).
  Bound At(const std::string& name, int channel) const;
  /// Sets them for one channel (0, 1) or both (-1); the other keeps its own.
  void Set(const std::string& name, int channel, const Bound& bound);
  /// Empty when consistent, else the problem keyed variables.NAME.
  Problem Validate() const;
};

/// A tuned variable in physical units, for reports.
struct VariableReport {
  std::string name, unit;
  double value = 0.0, lo = 0.0, hi = 0.0;  ///< value and its search range
  bool fixed = false;
  int at_bound = 0;  ///< -1 at the lower bound, +1 at the upper, 0 inside (within 1 % of the range)
  std::string order_low, order_high;  ///< for a kBetween parameter: the parameters it lies between
};

/// The map between decision vectors and controller configs for one space.
class ParameterMap {
 public:
  /// Throws std::invalid_argument when the space is invalid.
  explicit ParameterMap(const TuningSpace& space);

  std::size_t size() const { return names_.size(); }
  const std::vector<std::string>& names() const { return names_; }
  const std::vector<double>& lower() const { return lower_; }
  const std::vector<double>& upper() const { return upper_; }

  /// The controller a decision vector describes, on top of `base` (which
  /// supplies everything not tuned, such as friction compensation).
  ControllerConfig Decode(const std::vector<double>& x, const ControllerConfig& base) const;
  /// A decision vector for a config, each entry clamped into its bounds.
  std::vector<double> Encode(const ControllerConfig& config) const;
  /// Every variable of the space for a config, in physical units, with the
  /// range it was searched in (a kAbove one from the other + gap, a
  /// kBetween one between its two others).
  std::vector<VariableReport> Report(const ControllerConfig& config) const;
  const TuningSpace& space() const { return space_; }

 private:
  struct Slot {
    std::size_t param;  ///< index into params_
    int channel;        ///< 0 or 1; -1 for both (shared, or the width)
    bool log;
    bool fraction;  ///< kAbove / kBetween: a fraction of the allowed interval
  };
  double Get(const ControllerConfig& c, std::size_t param, int channel) const;
  void Set(ControllerConfig& c, std::size_t param, int channel, double v) const;
  std::size_t Index(const std::string& name) const;
  TuningSpace space_;
  std::vector<SpaceParameter> params_;
  std::vector<Slot> slots_;
  std::vector<std::string> names_;
  std::vector<double> lower_, upper_;
};

}  // namespace asmc::tuning
