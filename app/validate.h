#pragma once
/// The validate job: a gain set scored on fresh ensemble members under the
/// conditions it was tuned for (recorded in the gain file), the failure
/// probability bound for its failure criteria, and baselines scored on the
/// same members (tuning/validation.h).

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "app/fields.h"
#include "app/hooks.h"
#include "app/scenario_io.h"
#include "tuning/validation.h"

namespace asmc::app {

struct ValidateOptions {
  ScenarioRequest request;
  std::string gains;                   ///< required: the gain set validated
  std::vector<std::string> baselines;  ///< "scenario[,key=value...]" or "FILE[,key=value...]"
  long long ensemble = 200;
  std::string seed;  ///< required: not the tuning seed
  bool corners = false;
  std::string objective;
  std::optional<double> tail_tolerance;  ///< default: as recorded (else 0.01 m)
  std::optional<double> torque_limit;    ///< default: as recorded; 0 = none
  std::vector<std::string> limits;       ///< METRIC=MAX|none
  std::optional<double> long_horizon;    ///< default: as recorded; 0 = no long-horizon check
  std::optional<long long> long_members;
  double beta = 1e-3;
  long long threads = 0;
  std::vector<OptionRow> Rows();
  Problem Validate() const;
};

struct ValidateSummary {
  struct Candidate {
    std::string label;
    std::string source;
    ControllerConfig controller;
    tuning::ValidationReport report;
  };
  LoadedScenario loaded;
  std::string gains, seed;
  std::vector<Candidate> candidates;  ///< the gain set, then each baseline
  std::vector<EnsembleMember> members;
  EnsembleSpec spec;
  tuning::ObjectiveSpec objective;
  tuning::FailureCriteria criteria;
  tuning::LongHorizon long_horizon;
  std::string conditions;  ///< one line on them (DescribeConditions)

  nlohmann::json Document() const;  ///< the --out report
  std::string Markdown() const;     ///< the comparison table (--markdown)
  std::string Text() const;         ///< what validate prints: the table of every metric
};

ValidateSummary ValidateJob(const ValidateOptions& options, const Hooks& hooks = {});

/// The gain file a --baseline names (empty for "scenario").
std::string BaselineFile(const std::string& spec);
/// The failure-criteria rows of validate and stress.
std::vector<OptionRow> CriteriaRows(std::string& objective, std::optional<double>& tail,
                                    std::optional<double>& torque, std::vector<std::string>& limits);

}  // namespace asmc::app
