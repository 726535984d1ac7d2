#pragma once
/// The gain-set JSON that `asmc tune` writes and `asmc simulate --gains`
/// reads: keys lambda, gamma, epsilon, k_min, k_max, k_init (each a
/// 2-element array), switching (string) and width (number). Other keys are
/// allowed and ignored when reading.

#include <nlohmann/json.hpp>
#include <string>

#include "core/controller.h"

namespace asmc::app {

/// The keys a gain file must have (also the controller keys it sets).
inline constexpr const char* kGainKeys[] = {"lambda", "gamma",  "epsilon",   "k_min",
                                            "k_max",  "k_init", "switching", "width"};

struct GainSet {
  std::array<double, 2> lambda{}, gamma{}, epsilon{}, k_min{}, k_max{}, k_init{};
  Switching switching = Switching::kSign;
  double width = 0.05;
};

GainSet GainsOf(const ControllerConfig& config);
void ApplyGains(const GainSet& gains, ControllerConfig& config);
nlohmann::json GainsToJson(const GainSet& gains);
/// Parses the JSON object; `source` names the file in errors.
GainSet GainsFromJson(const nlohmann::json& j, const std::string& source);
/// Reads and checks a gain file; throws InputError naming the file and key.
GainSet ReadGains(const std::string& path);

/// A gain file with everything asmc tune wrote beside the gains.
struct GainsFile {
  GainSet gains;
  nlohmann::json document;  ///< the whole file
  /// The recorded tuning problem ("conditions"), null for files written
  /// before conditions were recorded.
  const nlohmann::json& conditions() const;
  bool HasConditions() const { return !conditions().is_null(); }
};
GainsFile ReadGainsFile(const std::string& path);

/// The format tag of recorded conditions.
inline constexpr const char* kConditionsFormat = "asmc-conditions/1";

}  // namespace asmc::app
