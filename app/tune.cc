#include "app/tune.h"

#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "app/errors.h"
#include "app/file_io.h"
#include "app/gains_io.h"
#include "core/format.h"
#include "core/laws.h"

namespace asmc::app {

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

std::vector<int> BrokenPoints(const tuning::ParetoResult& front) {
  std::vector<int> out;
  for (std::size_t i = 0; i < front.points.size(); ++i)
    if (!front.points[i].broken.empty()) out.push_back(static_cast<int>(i));
  return out;
}

namespace {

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


/// The key a validation problem names, traced to where its value came from:
/// a flag, the config, or the defaults (a per-channel variable may have been
/// set for both channels).
std::string SourceOf(const Problem& problem, const Provenance& prov, const TuneOptions& args) {
  const std::string key = problem.BaseKey();
  auto where = prov.find(key);
  if (where == prov.end() && !key.empty() && std::isdigit(static_cast<unsigned char>(key.back())))
    where = prov.find(key.substr(0, key.size() - 1));
  if (where != prov.end()) return where->second;
  return args.config.empty() ? "tuning defaults" : args.config;
}

}  // namespace

PreparedTune PrepareTune(const TuneOptions& args) {
  if (Problem p = args.Validate()) throw InputError(p.Text());
  if (args.checkpoint_every && args.checkpoint.empty())
    throw InputError("--checkpoint-every: needs --checkpoint FILE");
  if (args.resume && args.checkpoint.empty())
    throw InputError("--resume: needs --checkpoint FILE to resume from");
  if (!args.pareto.empty() && args.adversarial)
    throw InputError(
        "--pareto: cannot be combined with --adversarial (a front of adversarial rounds is not built)");

  PreparedTune job;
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
      throw InputError("--nested: " + o.space.type + " contains no other law (" + tuning::ContainmentText() + ")");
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
  if (!job.candidates.empty()) {
    if (const Problem problem = job.cfg.recommend.Validate())
      throw MakeInputError(SourceOf(problem, prov, args), problem.Text());
    job.job_json["auto"] = job.candidates;
    const auto& rule = job.cfg.recommend;
    job.job_json["recommendation"] = {{"members", rule.members}, {"seed", rule.seed}, {"level", rule.level},
                                      {"margin", rule.margin}, {"resamples", rule.resamples}};
  }
  return job;
}

namespace {

/// Progress lines and a checkpoint every --checkpoint-every seconds (5), per search job.
class Recorder {
 public:
  Recorder(const TuneOptions& args, Checkpoint& ck, Progress& progress, double time_offset)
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
  const TuneOptions& args_;
  Checkpoint& ck_;
  Progress& progress_;
  double time_offset_;
  std::chrono::duration<double> every_;
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
  std::vector<std::vector<tuning::EvalRecord>> done_;
  std::vector<tuning::EvalRecord> current_;
  int current_job_ = -1;
};

TuneOutcome RunJobs(const PreparedTune& job, const tuning::JobHooks& hooks, double time_offset) {
  const Scenario& sc = job.loaded.scenario;
  const auto& o = job.cfg.options;
  TuneOutcome out;
  out.chosen = o;
  if (!job.candidates.empty()) {
    out.laws = tuning::TuneCandidates(sc, o, job.candidates, hooks);
    tuning::RecommendOnHeldOut(sc, o, job.cfg.recommend, &out.laws, hooks);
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
  for (std::size_t k = 0; k < laws.candidates.size(); ++k) {
    const auto& c = laws.candidates[k];
    nlohmann::json e = {{"law", c.law}, {"gains", GainsToJson(c.tune.best)},
                        {"evaluations", c.tune.search.evaluations}, {"complete", c.tune.complete}};
    if (!c.tune.best_runs.empty()) {
      e["objective"] = ScoreToJson(c.tune.best_score, spec);
      double tail = 0.0;
      for (const RunMetrics& m : c.tune.best_runs) tail += m.tail_rms;
      e["mean_tail_rms"] = tail / static_cast<double>(c.tune.best_runs.size());
    }
    if (laws.held_out && k < laws.held_out_runs.size() && !laws.held_out_runs[k].empty()) {
      const tuning::Score& h = laws.held_out_scores[k];
      double tail = 0.0;
      for (const RunMetrics& m : laws.held_out_runs[k]) tail += m.tail_rms;
      e["held_out"] = {{"objective", h.penalised},
                       {"cost", h.cost},
                       {"failures", h.failures},
                       {"mean_tail_rms", tail / static_cast<double>(laws.held_out_runs[k].size())}};
    }
    if (!c.seeded_from.empty()) e["started_from"] = {{"law", c.seeded_from}, {"value", c.seed_cost}};
    e["findings"] = c.tune.findings;
    list.push_back(e);
  }
  const auto& chosen = laws.candidates[static_cast<std::size_t>(laws.chosen)];
  nlohmann::json j = {{"law", chosen.law}, {"reason", laws.reason}, {"complete", laws.complete},
                      {"held_out", laws.held_out}, {"candidates", list},
                      {"tuned", "every law on the same tuning members; a law that contains another (every ASMC "
                                "variant contains smc, adaptive-super-twisting contains super-twisting) also "
                                "started from that law's optimum"}};
  if (laws.held_out) {
    const auto& r = laws.rule;
    j["rule"] = {{"text", r.Text()},       {"members", r.members},     {"seed", r.seed},
                 {"level", r.level},       {"margin", r.margin},       {"resamples", r.resamples},
                 {"test", "one-sided Wilcoxon signed-rank of the paired member costs, Holm-adjusted over every pair"},
                 {"interval", "95 % paired bootstrap (percentile) of the relative difference of the objectives"}};
    nlohmann::json pairs = nlohmann::json::array();
    for (const auto& c : laws.comparisons)
      pairs.push_back({{"simpler", laws.candidates[static_cast<std::size_t>(c.simpler)].law},
                       {"other", laws.candidates[static_cast<std::size_t>(c.other)].law},
                       {"other_contains_simpler", c.contains},
                       {"difference", c.difference},
                       {"interval", {c.interval.low, c.interval.high}},
                       {"lower", laws.candidates[static_cast<std::size_t>(c.other_lower ? c.other : c.simpler)].law},
                       {"members_differing", c.test.n},
                       {"signed_rank", c.test.statistic},
                       {"p", c.test.p_value},
                       {"p_holm", c.p_holm},
                       {"decisive", c.decisive}});
    j["comparisons"] = pairs;
    j["lowest_on_tuning_members"] = laws.candidates[static_cast<std::size_t>(laws.lowest_tuning)].law;
  } else {
    j["rule"] = {{"text", "the lowest penalised objective on the same tuning members (the held-out comparison was "
                          "stopped)"}};
  }
  return j;
}

/// The gain file: the gains with their evidence and their conditions.
}  // namespace

nlohmann::json TuneSummary::Document(const std::string& out) const {
  const tuning::ParameterMap map(run.chosen.space);
  const Scenario& sc = job.loaded.scenario;
  const auto& o = job.cfg.options;
  const tuning::TuneSummary& summary = run.summary;
  nlohmann::json j = GainsToJson(summary.best);
  j["scenario"] = sc.name;
  j["scenario_source"] = job.loaded.source;
  j["scenario_fingerprint"] = scenario_fp;
  j["conditions"] = ConditionsToJson(job.loaded, config, o);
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
    j["pareto"] = {{"metrics", job.job_json["pareto"]["metrics"]},
                   {"knee", run.front.knee},
                   {"points_breaking_their_bound", BrokenPoints(run.front)},
                   {"complete", run.front.defect.empty()},
                   {"front", Beside(out, ".front.csv")},
                   {"note", "this gain set is the knee of the front"}};
  return j;
}


std::vector<std::vector<tuning::EvalRecord>> TuneSummary::Traced() const {
  if (!job.candidates.empty())
    return std::vector<std::vector<tuning::EvalRecord>>{run.jobs[static_cast<std::size_t>(run.laws.chosen)]};
  if (!job.nested.empty()) return std::vector<std::vector<tuning::EvalRecord>>{run.jobs.back()};
  return run.jobs;
}

tuning::ParameterMap TuneSummary::TraceMap() const {
  return tuning::ParameterMap(run.inner_only ? tuning::OptionsForLaw(job.cfg.options, job.nested[0]).space
                                             : run.chosen.space);
}

std::string TuneSummary::TraceLabel() const { return job.adversarial ? "round" : (job.pareto ? "point" : "job"); }

TuneProblem PrepareTuneProblem(const TuneOptions& options) {
  const PreparedTune job = PrepareTune(options);
  return {job.loaded.scenario, job.cfg.options};
}

std::vector<OptionRow> TuneOptions::Rows() {
  std::vector<OptionRow> rows = ScenarioRows(request, true);
  const std::vector<OptionRow> own = {
      {"--config", "tuning config YAML (bounds, objective, search; docs/tuning.md)", &config, Path()},
      {"--controller", "the law to tune (" + LawNameList() + "), or auto: tune each and write the one with the lowest "
                       "objective, with the comparison (default: the config's controller_type, else asmc)",
       &controller},
      {"--nested",
       "a law that contains another (" + tuning::ContainmentText() +
           ") is tuned after it on the same members and starts from its optimum as well, so it ends no worse",
       Key{"nested", "true"}},
      {"--no-nested", "search the law alone, at half the cost (see --nested)", Key{"nested", "false"}}};
  rows.insert(rows.end(), own.begin(), own.end());
  const std::vector<OptionRow> search = SearchRows();
  rows.insert(rows.end(), search.begin(), search.end());
  const std::vector<OptionRow> rest = {
      EnsembleRow(Key{"ensemble.size"}, "the tuning members drawn"),
      {"--objective", "AGG[,metric=weight]..., AGG = mean | cvar:ALPHA | quantile:Q | worst",
       Key{"objective.aggregate"}},
      {"--checkpoint", "write a checkpoint here every few seconds", &checkpoint, Path()},
      {"--checkpoint-every",
       "seconds between checkpoints (default " + FormatNumber(kCheckpointEverySeconds) + "; 0: after every evaluation)",
       &checkpoint_every, Number(0.0, 86400.0)},
      {"--resume", "continue the job recorded in --checkpoint", &resume},
      {"--adversarial", "rounds of adversarial enlargement: tune, stress, add the worst member, tune again",
       &adversarial, Whole(1, 100)},
      {"--pareto", "A,B: a trade-off front (minimise A with B bounded), e.g. tail_rms,chattering", &pareto},
      {"--pareto-points", "points of the front, both ends included", &pareto_points, Whole(2, 50)}};
  rows.insert(rows.end(), rest.begin(), rest.end());
  return rows;
}

KeyTable TuneOptions::Keys() { return KeysOf(keys, TuneConfigSchema(), DefaultTuneConfig()); }

Problem TuneOptions::Validate() const {
  TuneOptions copy = *this;
  if (Problem p = ValidateRows(copy.Rows())) return p;
  if (checkpoint_every && checkpoint.empty()) return Problem("--checkpoint-every", "needs --checkpoint FILE");
  if (resume && checkpoint.empty()) return Problem("--resume", "needs --checkpoint FILE to resume from");
  if (!pareto.empty() && adversarial)
    return Problem("--pareto", "cannot be combined with --adversarial (a front of adversarial rounds is not built)");
  return {};
}

TuneSummary TuneJob(const TuneOptions& options, const Hooks& hooks) {
  TuneSummary out;
  out.job = PrepareTune(options);
  out.config = options.config;
  const PreparedTune& job = out.job;
  const Scenario& sc = job.loaded.scenario;
  const auto& o = job.cfg.options;
  Checkpoint ck;
  ck.kind = "tune";
  ck.scenario_name = sc.name;
  ck.scenario_fp = Fingerprint(ScenarioDocument(sc));
  ck.job_fp = Fingerprint(job.job_json);
  out.scenario_fp = ck.scenario_fp;
  tuning::JobHooks jobs;
  if (options.resume) {
    const Checkpoint old = ReadCheckpoint(options.checkpoint, ck);
    jobs.replay = old.jobs;
    out.time_offset = old.elapsed;
  }
  std::string size_note;
  {
    const double searches = static_cast<double>(std::max(
        {std::size_t{1}, job.candidates.size(), job.nested.size(),
         job.pareto ? static_cast<std::size_t>(job.front_options.points) : std::size_t{0},
         job.adversarial ? static_cast<std::size_t>(job.adv.rounds) : std::size_t{0}}));
    const double members = static_cast<double>(o.members);
    const double held_out = job.candidates.empty() ? 0.0 : static_cast<double>(job.cfg.recommend.members);
    const double steps_per_run = StepsPerRun(sc);
    size_note = CheckJobSize({"--ensemble", std::max(members, held_out),
                              (searches * o.search.budget * members + held_out * searches) * steps_per_run,
                              StepsPerCoreSecond(sc)});
  }
  // Every input is checked: now tell what the run will use.
  for (const std::string& n : job.loaded.notes) hooks.Note(n);
  if (!size_note.empty()) hooks.Note(size_note);
  jobs.stop_flag = hooks.stop;
  jobs.context = hooks.Context();
  Progress progress(hooks, "tune",
                    o.search.budget * static_cast<int>(std::max({std::size_t{1}, job.candidates.size(), job.nested.size()})));
  Recorder recorder(options, ck, progress, out.time_offset);
  jobs.on_evaluation = [&](int j, const tuning::EvalRecord& r, const tuning::SearchResult& s) {
    recorder.Evaluated(j, r, s);
  };
  jobs.on_progress = [&](const std::string& line) { progress.Line(line); };
  out.run = RunSearch(progress, options.resume, options.checkpoint, [&] { return RunJobs(job, jobs, out.time_offset); });
  for (const auto& records : jobs.replay) out.replayed += static_cast<int>(records.size());
  if (!options.checkpoint.empty()) {
    ck.jobs = out.run.jobs;
    ck.elapsed = out.time_offset + out.run.summary.search.wall_time_s;
    WriteCheckpoint(options.checkpoint, ck);
  }
  out.stopped = hooks.StopRequested();
  return out;
}

}  // namespace asmc::app
