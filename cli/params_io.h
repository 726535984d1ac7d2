#pragma once
/// The identified-parameter file: `asmc identify --out params.json` writes
/// it, and it is read back wherever a plant is accepted (`--plant`,
/// `--nominal`). Both directions live here, so the two cannot drift apart.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/ensemble.h"
#include "core/platform.h"
#include "identification/identify.h"

namespace asmc::app {

inline constexpr const char* kParamsFormat = "asmc-params/1";

/// One log's agreement with the identified model: a free run and a run
/// restarted from the measured speed every `horizon_s`.
nlohmann::json FitToJson(const ident::FitReport& free_run, const ident::FitReport& restarted,
                         double horizon_s, const std::string& name, std::size_t samples);

/// What the file records beyond the estimate itself.
struct ParamsEvidence {
  int substeps = 1;                                     ///< RK4 steps per sample of the fit simulations
  nlohmann::json training;                              ///< FitToJson of the first training log
  nlohmann::json validation = nlohmann::json::array();  ///< FitToJson per held-out log
  std::string held_out = "none";                        ///< how the held-out data was chosen
  std::vector<const ident::WheelLog*> fit_logs;
  std::vector<std::string> notes;  ///< what reading the logs changed
  std::vector<std::string> figures;
};

/// The document `identify --out` writes: every parameter of identification's
/// vector with its registry unit, whether it was free and used, its prior,
/// standard error and 95 % interval; H's entries derived from H_sum and
/// H_diff; covariance, correlation, identifiability, the fit and its evidence.
nlohmann::json ParamsDocument(const ident::IdentResult& result, const ident::IdentOptions& options,
                              const ParamsEvidence& evidence);

/// Sets the plant from the file: geometry, the parameters of its
/// parametrisation (base entries of H, or the physical masses and
/// inertias), friction, offsets and the Coulomb smoothing. When `gaussian`
/// is given and the file has a covariance, it receives the estimate and its
/// covariance over the free parameters. Throws InputError naming the file.
void ApplyParamsFile(const std::string& path, PlatformParams& plant, GaussianUncertainty* gaussian);

}  // namespace asmc::app
