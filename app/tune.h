#pragma once
/// The tune job: robust tuning of a law's gains across an ensemble of
/// uncertain plants (tuning/tuner.h), or of every law to recommend one
/// (--controller auto), optionally enlarged by an adversary or swept into a
/// trade-off front, with checkpoints and resume. Its document is the gain
/// file: the gains with their evidence and the whole problem they were
/// tuned on (their conditions). Keys of the config: docs/tuning.md.

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "app/fields.h"
#include "app/hooks.h"
#include "app/job_io.h"
#include "app/scenario_io.h"
#include "app/tune_config.h"
#include "tuning/candidates.h"
#include "tuning/robust.h"

namespace asmc::app {

struct TuneOptions {
  ScenarioRequest request;
  KeyFlags keys;  ///< the options that stand for keys of the tuning config (budget: search.budget, ...)
  std::string config;
  std::string controller;  ///< the law to tune (default: the config's controller_type); "auto": every law
  std::string checkpoint;
  std::optional<double> checkpoint_every;  ///< seconds between checkpoints (default 5; 0: every evaluation)
  bool resume = false;
  std::optional<long long> adversarial;  ///< rounds of adversarial enlargement
  std::string pareto;                    ///< "A,B": a trade-off front instead of one tuning job
  long long pareto_points = 7;
  std::vector<OptionRow> Rows();
  /// The rows' checks and what no row can see (a resume without a checkpoint).
  Problem Validate() const;
  /// Where the rows' Key options go (keys), with the config's defaults.
  KeyTable Keys();
};

/// Everything a tuning run needs, checked before anything runs.
struct PreparedTune {
  TuneConfig cfg;
  LoadedScenario loaded;
  bool pareto = false, adversarial = false;
  tuning::ParetoOptions front_options;
  tuning::AdversarialOptions adv;
  std::vector<std::string> candidates;  ///< --controller auto: the laws compared, in order
  std::vector<std::string> nested;      ///< nesting: the contained law, then the law tuned
  nlohmann::json job_json;  ///< the options as the checkpoint fingerprints them
};

/// What the run made: the chosen tuning, every search job's records, and the
/// rounds or the front when asked for.
struct TuneOutcome {
  tuning::TuneSummary summary;
  std::vector<std::vector<tuning::EvalRecord>> jobs;
  tuning::AdversarialResult rounds;
  tuning::ParetoResult front;
  tuning::CandidateResult laws;  ///< --controller auto, and nesting
  /// The options of the law whose set is written (the recommended one).
  tuning::TuneOptions chosen;
  /// A nested job stopped before the law asked for was searched: the set
  /// written is the contained law's, embedded.
  bool inner_only = false;
};

struct TuneSummary {
  PreparedTune job;
  TuneOutcome run;
  std::string config;       ///< the config file, as given
  std::string scenario_fp;  ///< the scenario's fingerprint
  double time_offset = 0.0;  ///< seconds the checkpoint's earlier runs took
  int replayed = 0;         ///< evaluations replayed from the checkpoint
  bool stopped = false;     ///< a stop request ended the search: the best so far

  /// The gain file. `out` names where the front's CSV goes beside it (with --pareto).
  nlohmann::json Document(const std::string& out = "gains.json") const;
  /// The evaluations the trace follows: the written set's search (the
  /// recommended law's for auto, the law asked for when nested).
  std::vector<std::vector<tuning::EvalRecord>> Traced() const;
  /// The decision variables of the traced search.
  tuning::ParameterMap TraceMap() const;
  std::string TraceLabel() const;  ///< "job", "round" or "point"
};

/// Runs the job; stopped by the hooks' stop request, it returns the best so
/// far (stopped). Writes the checkpoint every checkpoint_every seconds and
/// at the end. Throws InputError for bad options, files and checkpoints.
TuneSummary TuneJob(const TuneOptions& options, const Hooks& hooks = {});
/// The job checked and prepared, without running it.
PreparedTune PrepareTune(const TuneOptions& options);

/// The problem a tune sets (its scenario with the config's scenario
/// section, and the options after the config and the keys), as tune builds
/// it: the Python module's evaluate scores gain sets on it.
struct TuneProblem {
  Scenario scenario;
  tuning::TuneOptions options;
};
TuneProblem PrepareTuneProblem(const TuneOptions& options);

// Documents the jobs share.
nlohmann::json ScoreToJson(const tuning::Score& s, const tuning::ObjectiveSpec& spec);
nlohmann::json VariablesToJson(const std::vector<tuning::VariableReport>& vars);
/// A member: the parameters its ensemble draws (the registry's keys), its
/// control period and noise seed.
nlohmann::json MemberToJson(const EnsembleMember& m, const EnsembleSpec& spec);
/// The indices of the front's points whose sets break a bound they were tuned under.
std::vector<int> BrokenPoints(const tuning::ParetoResult& front);

}  // namespace asmc::app
