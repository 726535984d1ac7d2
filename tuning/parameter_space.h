#pragma once
/// What `asmc tune` searches: Lambda, gamma, epsilon, K_min, K_max, k_init
/// per channel and the switching width, each with bounds or fixed, mapped
/// to and from the NLopt decision vector. Orderings K_min < K_max and
/// K_min <= k_init <= K_max hold for every decision vector by
/// reparametrisation (docs/tuning.md):
///   K_max  = lo + u (K_max_hi - lo),  lo = max(K_max_lo, K_min + gap), u in [0, 1]
///   k_init = K_min + v (K_max - K_min),                               v in [0, 1]
/// Lambda, epsilon and the width are searched on a log scale.

#include <array>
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

/// The tunable variables, per channel (index 0, 1), with defaults that suit
/// the MODEL.md platform (units as in ControllerConfig).
struct TuningSpace {
  std::array<Bound, 2> lambda{Bound::Range(0.2, 5.0), Bound::Range(0.2, 5.0)};       ///< [1/s]
  std::array<Bound, 2> gamma{Bound::Range(0.0, 50.0), Bound::Range(0.0, 50.0)};      ///< [1/m]
  std::array<Bound, 2> epsilon{Bound::Range(0.002, 0.1), Bound::Range(0.002, 0.1)};  ///< [m/s]
  std::array<Bound, 2> k_min{Bound::Range(1.0, 40.0), Bound::Range(1.0, 40.0)};      ///< [m/s^2]
  std::array<Bound, 2> k_max{Bound::Range(2.0, 60.0), Bound::Range(2.0, 60.0)};      ///< [m/s^2]
  /// k_init ranges over [K_min, K_max] of each candidate unless fixed;
  /// its lo/hi are not used.
  std::array<Bound, 2> k_init{Bound::Range(0.0, 0.0), Bound::Range(0.0, 0.0)};
  Bound width = Bound::Range(0.005, 0.5);  ///< [m/s]; ignored for sign switching
  bool shared_epsilon = false;             ///< one epsilon for both channels
  double gain_gap = 0.5;                   ///< K_max >= K_min + gain_gap [m/s^2]
  Switching switching = Switching::kSat;   ///< the switching function being tuned
  ControllerType type = ControllerType::kAsmc;

  /// Empty when consistent, else "variables.NAME: what is wrong".
  std::string Validate() const;
};

/// A tuned variable in physical units, for reports.
struct VariableReport {
  std::string name, unit;
  double value = 0.0, lo = 0.0, hi = 0.0;  ///< value and its search range
  bool fixed = false;
  int at_bound = 0;  ///< -1 at the lower bound, +1 at the upper, 0 inside (within 1 % of the range)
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
  /// range it was searched in (K_max from K_min + gap, k_init in [K_min, K_max]).
  std::vector<VariableReport> Report(const ControllerConfig& config) const;
  const TuningSpace& space() const { return space_; }

 private:
  enum class Kind { kLambda, kGamma, kEpsilon, kKmin, kKmaxFraction, kKinitFraction, kWidth };
  struct Slot {
    Kind kind;
    int channel;  ///< 0 or 1; -1 for both (shared epsilon, width)
    bool log;
  };
  TuningSpace space_;
  std::vector<Slot> slots_;
  std::vector<std::string> names_;
  std::vector<double> lower_, upper_;
};

}  // namespace asmc::tuning
