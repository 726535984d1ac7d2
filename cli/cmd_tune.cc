/// `asmc tune`: robust tuning of the ASMC gains across an ensemble of
/// uncertain plants, optionally enlarged by an adversary or swept into a
/// trade-off front, with progress, checkpoints, resume and clean stops. The
/// gain file records the whole problem it was tuned on (its conditions).

#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "cluster/cluster.h"
#include "cli/commands.h"
#include "app/errors.h"
#include "app/file_io.h"
#include "app/gains_io.h"
#include "app/job_io.h"
#include "app/signals.h"
#include "cli/plot.h"
#include "cli/options.h"
#include "cli/report.h"
#include "app/run_output.h"
#include "app/tune_config.h"
#include "core/format.h"
#include "core/laws.h"
#include "tuning/candidates.h"
#include "tuning/robust.h"

namespace asmc::app {
namespace {

namespace fs = std::filesystem;

nlohmann::json ScoreToJson(const tuning::Score& s, const tuning::ObjectiveSpec& spec) {
  nlohmann::json breakdown;
  for (int j = 0; j < tuning::kMetricCount; ++j) {
    breakdown[tuning::kMetrics[j].name] = {
        {"weight", spec.weights[j]},
        {"mean", std::isfinite(s.mean[j]) ? nlohmann::json(s.mean[j]) : nlohmann::json("inf")},
        {"contribution", s.contribution[j]},
        {"unit", tuning::kMetrics[j].unit}};
  }
  return {{"value", s.penalised},
          {"cost", s.cost},
          {"constraints", s.constraints},
          {"limits", spec.LimitTexts()},
          {"diverged_members", s.diverged},
          {"failing_members", s.failures},
          {"worst_member_cost", s.worst_cost},
          {"breakdown_of_mean", breakdown}};
}

nlohmann::json VariablesToJson(const std::vector<tuning::VariableReport>& vars) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& v : vars)
    out.push_back({{"name", v.name},
                   {"unit", v.unit},
                   {"value", v.value},
                   {"range", {v.lo, v.hi}},
                   {"fixed", v.fixed},
                   {"at_bound", v.at_bound < 0 ? "lower" : (v.at_bound > 0 ? "upper" : "none")}});
  return out;
}

/// A member: the parameters its ensemble draws (the registry's keys), its
/// control period and noise seed.
nlohmann::json MemberToJson(const EnsembleMember& m, const EnsembleSpec& spec) {
  nlohmann::json j = DrawnParameters(m.plant, spec);
  j["label"] = m.label;
  j["control_period"] = m.control_period;
  j["noise_seed"] = m.noise_seed;
  return j;
}

/// What --pareto names: "A,B", two metrics.
tuning::ParetoOptions ParsePareto(const std::string& text, int points) {
  const std::size_t comma = text.find(',');
  if (comma == std::string::npos || text.find(',', comma + 1) != std::string::npos)
    throw InputError("--pareto: expected two metrics A,B, e.g. tail_rms,chattering (metrics: " +
                     tuning::MetricNameList() + "; got '" + text + "')");
  tuning::ParetoOptions p;
  p.points = points;
  const std::string a = text.substr(0, comma), b = text.substr(comma + 1);
  p.a = tuning::MetricIndex(a);
  p.b = tuning::MetricIndex(b);
  for (const auto& [name, idx] : {std::pair{a, p.a}, std::pair{b, p.b}})
    if (idx < 0)
      throw InputError("--pareto: unknown metric '" + name + "' (one of " + tuning::MetricNameList() + ")");
  if (std::string m = p.Validate(); !m.empty()) throw InputError(m);
  return p;
}

/// The tuning problem a gain file records: the scenario as tuned (noise,
/// delay, limits, control periods, box, horizon, trajectory), the failure
/// criteria, the long-horizon check and the objective.
nlohmann::json ConditionsToJson(const LoadedScenario& loaded, const std::string& config,
                                const tuning::TuneOptions& o) {
  std::string how = loaded.source;
  if (!config.empty()) how += " + " + config;
  return {{"format", kConditionsFormat},
          {"scenario_source", loaded.source},
          {"tuned_with", how},
          {"scenario", ScenarioDocument(loaded.scenario)},
          {"criteria", CriteriaToJson(o.objective.criteria)},
          {"long_horizon", {{"duration", o.long_horizon.duration}, {"members", o.long_horizon.members}}},
          {"objective", o.objective.Text()},
          {"limits", o.objective.LimitTexts()}};
}

/// The indices of the front's points whose sets break a bound they were
/// tuned under.
std::vector<int> BrokenPoints(const tuning::ParetoResult& front) {
  std::vector<int> out;
  for (std::size_t i = 0; i < front.points.size(); ++i)
    if (!front.points[i].broken.empty()) out.push_back(static_cast<int>(i));
  return out;
}

void WriteFront(const std::string& out, const tuning::ParetoResult& front, const tuning::ParetoOptions& p) {
  const auto& a = tuning::kMetrics[p.a];
  const auto& b = tuning::kMetrics[p.b];
  std::ostringstream csv;
  csv.precision(10);
  // The gain columns are the tuned law's own.
  const std::vector<tuning::VariableReport> columns =
      front.points.empty() ? std::vector<tuning::VariableReport>{} : front.points.front().tune.variables;
  csv << "point," << a.name << "," << b.name << ",bound_" << b.name << ",dominated,knee,breaks_bound";
  for (const auto& v : columns) csv << "," << v.name;
  csv << "\n";
  std::ostringstream data, broken;
  data.precision(10);
  broken.precision(10);
  nlohmann::json points = nlohmann::json::array();
  for (std::size_t i = 0; i < front.points.size(); ++i) {
    const auto& pt = front.points[i];
    const ControllerConfig& c = pt.tune.best;
    csv << i << "," << pt.a << "," << pt.b << ","
        << (std::isfinite(pt.level) ? std::to_string(pt.level) : "none") << "," << pt.dominated << ","
        << (static_cast<int>(i) == front.knee) << "," << !pt.broken.empty();
    for (const auto& v : pt.tune.variables) csv << "," << v.value;
    csv << "\n";
    if (!pt.dominated) data << pt.b << " " << pt.a << " " << i << "\n";
    if (!pt.broken.empty()) broken << pt.b << " " << pt.a << " " << i << "\n";
    const nlohmann::json g = GainsToJson(c);
    points.push_back({{"point", i},
                      {a.name, pt.a},
                      {b.name, pt.b},
                      {"bound", std::isfinite(pt.level) ? nlohmann::json(pt.level) : nlohmann::json("none")},
                      {"dominated", pt.dominated},
                      {"knee", static_cast<int>(i) == front.knee},
                      {"breaks_bound", !pt.broken.empty()},
                      {"broken_bounds", pt.broken},
                      {"gains", g}});
  }
  const std::string csv_path = Beside(out, ".front.csv");
  WriteTextAtomically(csv_path, csv.str());
  WriteJson(Beside(out, ".front.json"),
            {{"a", a.name},
             {"b", b.name},
             {"knee", front.knee},
             {"method", "epsilon-constraint: minimise a with the aggregate of b bounded"},
             {"points_breaking_their_bound", BrokenPoints(front)},
             {"complete", front.defect.empty()},
             {"points", points}});
  const fs::path png(Beside(out, ".front.png"));
  const std::string dir = png.parent_path().empty() ? "." : png.parent_path().string();
  const TempDataFile file(dir, png.stem().string(), data.str());
  const std::string src = GnuplotQuote(file.path());
  const std::string broken_text = broken.str();
  const TempDataFile broken_file(dir, png.stem().string() + ".broken", broken_text.empty() ? "nan nan 0\n" : broken_text);
  const std::string bsrc = GnuplotQuote(broken_file.path());
  std::ostringstream knee;
  if (front.knee >= 0) {
    const auto& k = front.points[static_cast<std::size_t>(front.knee)];
    knee << "set label 1 'knee' at " << k.b << "," << k.a << " point pt 7 ps 2 lc rgb '#d62728' offset 1,1\n";
  }
  RenderFigures(dir, {{png.filename().string(),
                       "set title 'trade-off front (epsilon-constraint)'\nset xlabel " +
                           GnuplotLiteral(std::string(b.name) + " [" + b.unit + "]") + "\nset ylabel " +
                           GnuplotLiteral(std::string(a.name) + " [" + a.unit + "]") + "\n" + knee.str() +
                           "plot " + src + " u 1:2 w lp pt 7 lw 2 t 'non-dominated tuned sets', " + src +
                           " u 1:2:(sprintf('%d', $3)) w labels offset 0,1 notitle" +
                           (broken_text.empty() ? std::string()
                                                : ", " + bsrc +
                                                      " u 1:2 w p pt 2 ps 3 lw 3 lc rgb '#d62728' t 'breaks its bound'")}});
}

/// Everything a tuning run needs, checked before anything is written.
struct TuneJob {
  TuneConfig cfg;
  LoadedScenario loaded;
  bool pareto = false, adversarial = false;
  tuning::ParetoOptions front_options;
  tuning::AdversarialOptions adv;
  std::vector<std::string> candidates;  ///< --controller auto: the laws compared, in order
  std::vector<std::string> nested;      ///< --nested: the contained law, then the law tuned
  nlohmann::json job_json;  ///< the options as the checkpoint fingerprints them
};

/// The key a validation problem names, traced to where its value came from:
/// a flag, the config, or the defaults (a per-channel variable may have been
/// set for both channels).
std::string SourceOf(const Problem& problem, const Provenance& prov, const TuneArgs& args) {
  const std::string key = problem.BaseKey();
  auto where = prov.find(key);
  if (where == prov.end() && !key.empty() && std::isdigit(static_cast<unsigned char>(key.back())))
    where = prov.find(key.substr(0, key.size() - 1));
  if (where != prov.end()) return where->second;
  return args.config.empty() ? "tuning defaults" : args.config;
}

TuneJob PrepareTune(const TuneArgs& args) {
  if (args.out.empty()) throw InputError("--out: a path for the gain set is required");
  if (args.checkpoint_every && args.checkpoint.empty())
    throw InputError("--checkpoint-every: needs --checkpoint FILE");
  if (args.resume && args.checkpoint.empty())
    throw InputError("--resume: needs --checkpoint FILE to resume from");
  if (!args.pareto.empty() && args.adversarial)
    throw InputError(
        "--pareto: cannot be combined with --adversarial (a front of adversarial rounds is not built)");

  TuneJob job;
  job.cfg = DefaultTuneConfig();
  Provenance prov;
  if (!args.config.empty()) ApplyTuneConfigFile(args.config, job.cfg, prov);
  args.keys.ApplyTo(TuneConfigSchema(), job.cfg, prov);
  ScenarioRequest request = args.request;
  if (job.cfg.scenario) request.layers.push_back({job.cfg.scenario, args.config, "scenario."});
  job.loaded = LoadScenario(request);
  const Scenario& sc = job.loaded.scenario;

  auto& o = job.cfg.options;
  if (args.controller == "auto") {
    if (!args.pareto.empty() || args.adversarial)
      throw InputError("--controller auto: cannot be combined with --pareto or --adversarial (tune the recommended "
                       "law with them afterwards)");
    job.candidates = tuning::AutoCandidates();
    o.space.type = job.candidates.front();
    prov["controller_type"] = "--controller";
  } else if (!args.controller.empty()) {
    if (!IsLawName(args.controller))
      throw InputError("--controller: must be one of " + LawNameList() + ", or auto (got '" + args.controller + "')");
    o.space.type = args.controller;
    prov["controller_type"] = "--controller";
  }
  ResolveFixedFromScenario(job.cfg, sc.controller);
  if (const Problem problem = o.Validate())
    throw MakeInputError(SourceOf(problem, prov, args), problem.Text());
  for (const std::string& law : job.candidates)
    if (const Problem problem = tuning::OptionsForLaw(o, law).Validate())
      throw MakeInputError(SourceOf(problem, prov, args), "for " + law + ": " + problem.Text());

  job.pareto = !args.pareto.empty();
  job.adversarial = args.adversarial.has_value();
  if (job.pareto) job.front_options = ParsePareto(args.pareto, static_cast<int>(args.pareto_points));
  if (job.adversarial) {
    job.adv.rounds = static_cast<int>(*args.adversarial);
    job.adv.stress.search.seed = o.search.seed;
    if (std::string m = job.adv.Validate(); !m.empty()) throw InputError(m);
    // The adversary needs a box: fail now, not after the first round.
    Scenario probe = sc;
    try {
      tuning::Adversary check(probe, o.objective, job.adv.stress);
    } catch (const std::invalid_argument& e) {
      throw MakeInputError("--adversarial", e.what());
    }
  }
  job.job_json = TuneOptionsToJson(o);
  if (job.adversarial) job.job_json["adversarial"] = {{"rounds", job.adv.rounds}, {"margin", job.adv.margin}};
  if (job.pareto) job.job_json["pareto"] = {{"metrics", args.pareto}, {"points", job.front_options.points}};
  // Nesting: on by default (the config's `nested`), for a plain job of a
  // law that contains another; asked for by --nested, it must apply.
  const std::string inner = tuning::NestedLaw(o.space.type);
  const bool nested_asked = prov.count("nested") && prov["nested"] == "--nested";
  if (nested_asked) {
    if (!job.candidates.empty())
      throw InputError("--nested: --controller auto starts every law from the law it contains already");
    if (job.pareto || job.adversarial) throw InputError("--nested: cannot be combined with --pareto or --adversarial");
    if (inner.empty())
      throw InputError("--nested: " + o.space.type + " contains no other law (the ASMC laws contain smc, "
                       "adaptive-super-twisting contains super-twisting)");
  }
  const bool nest = job.cfg.nested && !inner.empty() && job.candidates.empty();
  if (nest && (job.pareto || job.adversarial)) {
    job.loaded.notes.push_back(std::string(job.pareto ? "--pareto" : "--adversarial") + " searches " +
                               o.space.type + " alone, not also from the " + inner + " optimum");
  } else if (nest) {
    if (const Problem problem = tuning::OptionsForLaw(o, inner).Validate())
      throw MakeInputError(SourceOf(problem, prov, args), "for " + inner + ": " + problem.Text());
    job.nested = {inner, o.space.type};
    job.job_json["nested"] = job.nested;
  } else if (!inner.empty() && job.candidates.empty() && !job.pareto && !job.adversarial) {
    job.job_json["nested"] = false;  // the gain file says the law was searched alone
  }
  if (!job.candidates.empty()) job.job_json["auto"] = job.candidates;
  return job;
}

/// Progress lines and a checkpoint every --checkpoint-every seconds (5), per search job.
class Recorder {
 public:
  Recorder(const TuneArgs& args, Checkpoint& ck, Progress& progress, double time_offset)
      : args_(args), ck_(ck), progress_(progress), time_offset_(time_offset),
        every_(std::chrono::duration<double>(args.checkpoint_every.value_or(kCheckpointEverySeconds))) {}

  void Evaluated(int job, const tuning::EvalRecord& r, const tuning::SearchResult& so_far) {
    if (job != current_job_) {
      if (current_job_ >= 0) done_.push_back(std::move(current_));
      current_.clear();
      current_job_ = job;
    }
    current_.push_back(r);
    progress_.Update(r, so_far, job);
    if (args_.checkpoint.empty() || std::chrono::steady_clock::now() - last_ < every_) return;
    ck_.jobs = done_;
    ck_.jobs.push_back(current_);
    ck_.elapsed = time_offset_ + r.time_s;
    WriteCheckpoint(args_.checkpoint, ck_);
    last_ = std::chrono::steady_clock::now();
  }

 private:
  const TuneArgs& args_;
  Checkpoint& ck_;
  Progress& progress_;
  double time_offset_;
  std::chrono::duration<double> every_;
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
  std::vector<std::vector<tuning::EvalRecord>> done_;
  std::vector<tuning::EvalRecord> current_;
  int current_job_ = -1;
};

/// What the run made: the chosen tuning, every search job's records, and the
/// rounds or the front when asked for.
struct TuneOutcome {
  tuning::TuneSummary summary;
  std::vector<std::vector<tuning::EvalRecord>> jobs;
  tuning::AdversarialResult rounds;
  tuning::ParetoResult front;
  tuning::CandidateResult laws;  ///< --controller auto
  /// The options of the law whose set is written (the recommended one).
  tuning::TuneOptions chosen;
  /// A nested job stopped before the law asked for was searched: the set
  /// written is the contained law's, embedded.
  bool inner_only = false;
};

TuneOutcome RunJobs(const TuneJob& job, const tuning::JobHooks& hooks, double time_offset) {
  const Scenario& sc = job.loaded.scenario;
  const auto& o = job.cfg.options;
  TuneOutcome out;
  out.chosen = o;
  if (!job.candidates.empty()) {
    out.laws = tuning::TuneCandidates(sc, o, job.candidates, hooks);
    const auto& best = out.laws.candidates[static_cast<std::size_t>(out.laws.chosen)];
    out.summary = best.tune;
    out.chosen = tuning::OptionsForLaw(o, best.law);
    for (const auto& c : out.laws.candidates) out.jobs.push_back(c.tune.search.records);
    if (hooks.on_progress) hooks.on_progress("recommended: " + out.laws.reason);
  } else if (!job.nested.empty()) {
    // The contained law first, then the law asked for, from its optimum too:
    // the set written is the law asked for, whichever scores lower.
    out.laws = tuning::TuneCandidates(sc, o, job.nested, hooks);
    if (out.laws.candidates.size() < 2) {  // stopped in the contained law's search
      out.summary = tuning::EmbedNestedSummary(out.laws.candidates[0].tune, o);
      out.inner_only = true;
    } else {
      out.summary = out.laws.candidates[1].tune;
    }
    for (const auto& c : out.laws.candidates) out.jobs.push_back(c.tune.search.records);
  } else if (job.adversarial) {
    out.rounds = tuning::TuneAdversarially(sc, o, job.adv, hooks);
    out.summary = out.rounds.rounds[static_cast<std::size_t>(out.rounds.chosen)].tune;
    for (const auto& r : out.rounds.rounds) out.jobs.push_back(r.tune.search.records);
  } else if (job.pareto) {
    out.front = tuning::TradeOffFront(sc, o, job.front_options, hooks);
    out.summary = out.front.points[static_cast<std::size_t>(std::max(0, out.front.knee))].tune;
    for (const auto& p : out.front.points) out.jobs.push_back(p.tune.search.records);
  } else {
    tuning::Tuner tuner(sc, o);
    tuner.stop_flag = hooks.stop_flag;
    tuner.context = hooks.context;
    tuner.on_evaluation = [&](const tuning::EvalRecord& r, const tuning::SearchResult& s) {
      hooks.on_evaluation(0, r, s);
    };
    out.summary =
        tuner.Run(hooks.replay.empty() ? std::vector<tuning::EvalRecord>{} : hooks.replay[0], time_offset);
    out.jobs.push_back(out.summary.search.records);
  }
  return out;
}

nlohmann::json RoundsToJson(const tuning::AdversarialResult& rounds, const EnsembleSpec& spec) {
  nlohmann::json list = nlohmann::json::array();
  for (std::size_t r = 0; r < rounds.rounds.size(); ++r) {
    const auto& rd = rounds.rounds[r];
    if (rd.tune.search.interrupted) {
      list.push_back({{"round", r}, {"members", rd.tune.members}, {"objective", rd.tune.best_score.penalised},
                      {"accepted", false}, {"adversary", "not run: the round's search was stopped"}});
      continue;
    }
    list.push_back({{"round", r},
                    {"members", rd.tune.members},
                    {"objective", rd.tune.best_score.penalised},
                    {"members_worst_cost", rd.members_worst},
                    {"adversary_worst_cost", rd.stress.worst.cost},
                    {"sampled_worst_cost", rd.stress.sampled_worst.cost},
                    {"worst_case", rd.worst},
                    {"accepted", rd.accepted},
                    {"adversary_member", MemberToJson(rd.stress.worst.member, spec)}});
  }
  return {{"rounds", list}, {"chosen_round", rounds.chosen}, {"stop_reason", rounds.stop_reason}};
}

/// The evidence of --controller auto: every law's tuned set on the same
/// members, and why the written one was chosen.
nlohmann::json RecommendationToJson(const tuning::CandidateResult& laws, const tuning::ObjectiveSpec& spec) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& c : laws.candidates) {
    nlohmann::json e = {{"law", c.law}, {"gains", GainsToJson(c.tune.best)},
                        {"evaluations", c.tune.search.evaluations}, {"complete", c.tune.complete}};
    if (!c.tune.best_runs.empty()) {
      e["objective"] = ScoreToJson(c.tune.best_score, spec);
      double tail = 0.0;
      for (const RunMetrics& m : c.tune.best_runs) tail += m.tail_rms_error;
      e["mean_tail_rms_error"] = tail / static_cast<double>(c.tune.best_runs.size());
    }
    if (!c.seeded_from.empty()) e["started_from"] = {{"law", c.seeded_from}, {"value", c.seed_cost}};
    e["findings"] = c.tune.findings;
    list.push_back(e);
  }
  const auto& chosen = laws.candidates[static_cast<std::size_t>(laws.chosen)];
  return {{"law", chosen.law}, {"reason", laws.reason}, {"complete", laws.complete},
          {"rule", "the lowest penalised objective on the same tuning members; a law that contains another "
                   "(every ASMC variant contains smc, adaptive-super-twisting contains super-twisting) also "
                   "started from that law's optimum"},
          {"candidates", list}};
}

/// The gain file: the gains with their evidence and their conditions.
nlohmann::json GainSetDocument(const TuneArgs& args, const TuneJob& job, const TuneOutcome& run,
                               const tuning::ParameterMap& map, const std::string& scenario_fp,
                               double time_offset, int replayed) {
  const Scenario& sc = job.loaded.scenario;
  const auto& o = job.cfg.options;
  const tuning::TuneSummary& summary = run.summary;
  nlohmann::json j = GainsToJson(summary.best);
  j["scenario"] = sc.name;
  j["scenario_source"] = job.loaded.source;
  j["scenario_fingerprint"] = scenario_fp;
  j["conditions"] = ConditionsToJson(job.loaded, args.config, o);
  const bool scored = !summary.best_runs.empty();  // else a stopped search's recorded value only
  j["objective"] = scored ? ScoreToJson(summary.best_score, o.objective)
                          : nlohmann::json{{"value", summary.best_score.penalised},
                                           {"cost", summary.best_score.cost},
                                           {"constraints", summary.best_score.constraints},
                                           {"limits", o.objective.LimitTexts()}};
  j["objective"]["spec"] = o.objective.Text();
  j["objective"]["aggregate"] = o.objective.AggregateText();
  if (summary.complete) j["objective"]["start_value"] = summary.start_score.penalised;
  j["variables"] = VariablesToJson(summary.variables);
  j["findings"] = summary.findings;
  if (scored) j["tuning_members_failing"] = summary.best_score.failures;
  if (!summary.complete) j["complete"] = false;  // stopped: see the last finding
  if (!summary.long_runs.empty())
    j["long_horizon_check"] = {{"duration", summary.long_duration},
                               {"members", summary.long_runs.size()},
                               {"failing", summary.long_failures}};
  j["ensemble"] = EnsembleToJson(tuning::Tuner::TuningEnsemble(sc, o));
  j["ensemble"]["members"] = summary.members;
  j["seed"] = o.search.seed;
  j["algorithm"] = {{"requested", o.search.algorithm}, {"stages", summary.search.stage_algorithms}};
  int evaluations = 0;
  for (const auto& records : run.jobs) evaluations += static_cast<int>(records.size());
  j["evaluations"] = evaluations;
  j["replayed_evaluations"] = std::min(replayed, evaluations);
  j["stop_reason"] = job.adversarial ? run.rounds.stop_reason : summary.search.stop_reason;
  j["wall_time_s"] = time_offset + summary.search.wall_time_s;
  j["evaluations_per_second"] = summary.EvaluationsPerSecond();
  j["simulated_steps_per_second"] = summary.StepsPerSecond();
  j["threads"] = o.threads;
  j["version"] = std::string("asmc ") + ASMC_VERSION;
  j["tuning"] = job.job_json;
  nlohmann::json vars;
  for (std::size_t k = 0; k < map.names().size(); ++k)
    vars[map.names()[k]] = {
        {"value", summary.search.best_x[k]}, {"lower", map.lower()[k]}, {"upper", map.upper()[k]}};
  j["decision_variables"] = vars;
  if (job.adversarial) j["adversarial"] = RoundsToJson(run.rounds, sc.ensemble);
  if (!job.candidates.empty()) j["recommendation"] = RecommendationToJson(run.laws, o.objective);
  if (!job.nested.empty()) {
    const auto& inner = run.laws.candidates[0];
    j["nested"] = {{"law", inner.law},
                   {"gains", GainsToJson(inner.tune.best)},
                   {"value", inner.tune.best_score.penalised},
                   {"note", run.inner_only
                                ? "the job was stopped while it tuned this law; the set written is its best "
                                  "so far, as " + job.nested[1] + " with its adaptation off"
                                : "tuned first on the same members; the search of " + job.nested[1] +
                                      " also started from its optimum, so it ends no higher"}};
  }
  if (job.pareto)
    j["pareto"] = {{"metrics", args.pareto},
                   {"knee", run.front.knee},
                   {"points_breaking_their_bound", BrokenPoints(run.front)},
                   {"complete", run.front.defect.empty()},
                   {"front", Beside(args.out, ".front.csv")},
                   {"note", "this gain set is the knee of the front"}};
  return j;
}

void PrintTuneSummary(const TuneArgs& args, const TuneJob& job, const TuneOutcome& run,
                      const std::string& trace, const std::string& png) {
  const tuning::TuneSummary& summary = run.summary;
  const auto& o = job.cfg.options;
  std::cout << "tuned " << job.loaded.scenario.name << " (" << summary.members << " members, seed "
            << o.search.seed << ", " << o.objective.Text() << ")\n";
  if (!job.candidates.empty()) {
    for (const auto& c : run.laws.candidates)
      std::cout << "  law:          " << c.law << ": objective "
                << (c.tune.best_runs.empty() ? std::string("(stopped)") : std::to_string(c.tune.best_score.penalised))
                << (c.seeded_from.empty() ? "" : ", started also from the " + c.seeded_from + " optimum") << "\n";
    std::cout << "  recommended:  " << run.laws.reason << "\n";
  }
  if (!job.nested.empty()) {
    const auto& inner = run.laws.candidates[0].tune;
    std::cout << "  nested:       " << job.nested[0] << " tuned first, objective "
              << (inner.best_runs.empty() ? std::string("(stopped)") : FormatNumber(inner.best_score.penalised, 4))
              << (run.inner_only ? "; stopped before " + job.nested[1] + " was searched"
                                 : "; " + job.nested[1] + " started also from its optimum")
              << "\n";
  }
  if (job.adversarial)
    std::cout << "  adversarial:  " << run.rounds.rounds.size() << " rounds, gains of round "
              << run.rounds.chosen << "; " << run.rounds.stop_reason << "\n";
  if (job.pareto) {
    std::cout << "  front:        " << run.front.points.size() << " points, knee = point " << run.front.knee
              << " (" << Beside(args.out, ".front.csv") << ")\n";
    for (int i : BrokenPoints(run.front))
      for (const std::string& b : run.front.points[static_cast<std::size_t>(i)].broken)
        std::cout << "  warning:      front point " << i << (i == run.front.knee ? " (the knee)" : "")
                  << " breaks its bound: " << b << "\n";
  }
  std::cout << summary.Report() << "  wrote:        " << args.out << ", " << trace << ", " << png
            << (args.checkpoint.empty() ? "" : ", " + args.checkpoint) << "\n";
}

}  // namespace

TuneProblem PrepareTuneProblem(const TuneArgs& args) {
  const TuneJob job = PrepareTune(args);
  return {job.loaded.scenario, job.cfg.options};
}

int RunTune(const TuneArgs& args) {
  cluster::SetRecovery(args.checkpoint.empty()
                           ? "the job keeps nothing (--checkpoint FILE keeps its evaluations); run it again"
                           : "the checkpoint keeps the evaluations it recorded before (resume with --resume)");
  // Every output against every input first, before any input is read;
  // then everything about the input, before anything is written.
  if (args.out.empty()) throw InputError("--out: a path for the gain set is required");
  const std::string trace = args.trace.empty() ? Beside(args.out, ".trace.csv") : args.trace;
  OutputPath figure{args.trace.empty() ? "--out" : "--trace", TraceFigure(trace)};
  figure.implied_by = args.trace.empty() ? args.out : args.trace;
  std::vector<OutputPath> written = {{"--out", args.out}, {"--trace", trace}, figure, {"--checkpoint", args.checkpoint},
                                     {"--report", args.report}};
  if (args.trace.empty()) written[1].flag = "--out", written[1].implied_by = args.out;
  if (!args.pareto.empty())
    for (const char* suffix : {".front.csv", ".front.json", ".front.png"}) {
      written.push_back({"--out", Beside(args.out, suffix)});
      written.back().implied_by = args.out;
    }
  std::vector<InputPath> inputs = ScenarioInputs(args.request);
  inputs.push_back({"--config", args.config});
  CheckOutputs(written, inputs);
  const TuneJob job = PrepareTune(args);
  const Scenario& sc = job.loaded.scenario;
  const auto& o = job.cfg.options;
  Checkpoint ck;
  ck.kind = "tune";
  ck.scenario_name = sc.name;
  ck.scenario_fp = Fingerprint(ScenarioDocument(sc));
  ck.job_fp = Fingerprint(job.job_json);
  tuning::JobHooks hooks;
  double time_offset = 0.0;
  if (args.resume) {
    const Checkpoint old = ReadCheckpoint(args.checkpoint, ck);
    hooks.replay = old.jobs;
    time_offset = old.elapsed;
  }

  // Every input is checked: now tell what the run will use.
  if (!args.quiet)
    for (const std::string& n : job.loaded.notes) std::cerr << "asmc: note: " << n << "\n";
  const StopOnSignal signals;
  hooks.stop_flag = signals.flag();
  hooks.context.stop = signals.flag();
  hooks.context.runner = cluster::Runner();
  Progress progress("tune",
                    o.search.budget *
                        static_cast<int>(std::max({std::size_t{1}, job.candidates.size(), job.nested.size()})),
                    args.quiet);
  Recorder recorder(args, ck, progress, time_offset);
  hooks.on_evaluation = [&](int j, const tuning::EvalRecord& r, const tuning::SearchResult& s) {
    recorder.Evaluated(j, r, s);
  };
  hooks.on_progress = [&](const std::string& line) { progress.Line(line); };
  const TuneOutcome run =
      RunSearch(progress, args.resume, args.checkpoint, [&] { return RunJobs(job, hooks, time_offset); });

  // Outputs: gain set with its evidence and its conditions, trace and its
  // plot, the front, the checkpoint.
  const tuning::ParameterMap map(run.chosen.space);
  int replayed = 0;
  for (const auto& records : hooks.replay) replayed += static_cast<int>(records.size());
  OutputTransaction outputs;  // every output, or none (the checkpoint is written at once)
  const nlohmann::json gain_file = GainSetDocument(args, job, run, map, ck.scenario_fp, time_offset, replayed);
  WriteJson(args.out, gain_file);
  const std::string png = TraceFigure(trace);
  // The trace follows the written set's search: the recommended law's, for auto.
  const std::vector<std::vector<tuning::EvalRecord>> traced =
      !job.candidates.empty()
          ? std::vector<std::vector<tuning::EvalRecord>>{run.jobs[static_cast<std::size_t>(run.laws.chosen)]}
          : (!job.nested.empty() ? std::vector<std::vector<tuning::EvalRecord>>{run.jobs.back()} : run.jobs);
  const tuning::ParameterMap trace_map(run.inner_only ? tuning::OptionsForLaw(o, job.nested[0]).space
                                                      : run.chosen.space);
  WriteTrace(trace, png, trace_map.names(), trace_map.lower(), trace_map.upper(), traced,
             job.adversarial ? "round" : (job.pareto ? "point" : "job"));
  if (job.pareto) WriteFront(args.out, run.front, job.front_options);
  if (!args.report.empty()) {
    ReportInputs page;
    page.gains = gain_file;
    page.gains_path = args.out;
    // The trace as written above (its file appears at the commit).
    int k = 0;
    for (std::size_t j = 0; j < traced.size(); ++j) {
      double best = 0.0;
      for (std::size_t i = 0; i < traced[j].size(); ++i) {
        const auto& rec = traced[j][i];
        if (i == 0 || rec.value.penalised < best) best = rec.value.penalised;
        page.trace.push_back({static_cast<double>(++k), static_cast<double>(j), static_cast<double>(rec.stage),
                              rec.time_s, rec.value.cost, rec.value.penalised, best});
      }
    }
    WriteJobReport(args.report, "tune", page);
  }
  if (!args.checkpoint.empty()) {
    ck.jobs = run.jobs;
    ck.elapsed = time_offset + run.summary.search.wall_time_s;
    WriteCheckpoint(args.checkpoint, ck);
  }
  outputs.Commit();

  const bool interrupted = signals.signal() != 0;
  if (!args.quiet) PrintTuneSummary(args, job, run, trace, png);
  if (!run.front.defect.empty()) {
    // The points finished before the defect are written; the defect is ours.
    std::cerr << "asmc: internal error: " << run.front.defect << "\n  This is a defect of asmc " << ASMC_VERSION
              << ", not of the input; the front's " << run.front.points.size()
              << " finished points are written. To report it, give this message and the command line.\n";
    return kExitInternal;
  }
  if (interrupted) {
    std::cerr << "asmc: tuning stopped by " << signals.SignalName()
              << "; the best gains so far and the checkpoint are written"
              << (args.checkpoint.empty() ? " (no --checkpoint given, so only the gains)" : "") << "\n";
    return signals.ExitStatus();
  }
  return kExitOk;
}

}  // namespace asmc::app
