#pragma once
/// The gain-set JSON that `asmc tune` writes and `asmc simulate --gains`,
/// `validate` and `stress` read: `controller_type` (the law; "asmc" when
/// absent), `lambda` (2 numbers), `switching`, `width`, and every
/// parameter the law declares (for the ASMC gamma, epsilon, k_min, k_max,
/// k_init, each 2 numbers). Beside them asmc tune records its evidence and,
/// under "conditions", the problem it was tuned on.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/controller.h"

namespace asmc::app {

/// The keys a gain set of this law holds (also the controller keys it sets).
std::vector<std::string> GainKeys(const std::string& type);

/// The gain set of a controller.
nlohmann::json GainsToJson(const ControllerConfig& config);
/// Sets the law, its parameters, lambda, switching and width of a gain-set
/// object on `config` (the rest, such as friction compensation, stays);
/// `source` names the file in errors. Throws InputError naming the key.
void ApplyGainsJson(const nlohmann::json& j, const std::string& source, ControllerConfig& config);

/// A gain file with everything asmc tune wrote beside the gains.
struct GainsFile {
  std::string path;
  nlohmann::json document;  ///< the whole file
  /// Sets its gains on a controller.
  void ApplyTo(ControllerConfig& config) const { ApplyGainsJson(document, path, config); }
  /// The recorded tuning problem ("conditions"), null for files written
  /// before conditions were recorded.
  const nlohmann::json& conditions() const;
  bool HasConditions() const { return !conditions().is_null(); }
};
/// Reads and checks a gain file; throws InputError naming the file and key.
GainsFile ReadGainsFile(const std::string& path);

/// The format tag of recorded conditions.
inline constexpr const char* kConditionsFormat = "asmc-conditions/1";

/// The laws of a `tune --controller auto` comparison the file holds, in
/// its order (empty when it holds none).
std::vector<std::string> ComparedLaws(const GainsFile& gains);
/// Applies the gains the comparison of `gains` records for `law`; throws
/// InputError (under `what`) when the file holds no comparison or no such law.
void ApplyCandidateGains(const GainsFile& gains, const std::string& law, const std::string& what,
                         ControllerConfig& config);

}  // namespace asmc::app
