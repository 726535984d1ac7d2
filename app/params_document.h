#pragma once
/// Writing the identified-parameter file (`asmc identify --out
/// params.json`); app/params_io.h reads it back.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/params_io.h"
#include "identification/identify.h"

namespace asmc::app {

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
  nlohmann::json prediction;                            ///< k-step-ahead scores beside persistence
  nlohmann::json parameter_evidence;  ///< per free parameter name: spread, interval basis, sensitivity
  std::vector<const ident::WheelLog*> fit_logs;
  std::vector<std::string> notes;  ///< what reading the logs changed
  std::vector<std::string> figures;
  nlohmann::json limits;  ///< the robot's torque and speed limits per wheel, for `tune --plant`
};

/// The document `identify --out` writes: every parameter of identification's
/// vector with its registry unit, whether it was free and used, its prior,
/// standard error and 95 % interval; H's entries derived from H_sum and
/// H_diff; covariance, correlation, identifiability, the fit and its evidence.
nlohmann::json ParamsDocument(const ident::IdentResult& result, const ident::IdentOptions& options,
                              const ParamsEvidence& evidence);

}  // namespace asmc::app
