#include "app/stress.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>

#include "app/errors.h"
#include "app/file_io.h"
#include "app/gains_io.h"
#include "app/job_io.h"
#include "app/run_output.h"
#include "app/tune_config.h"
#include "app/validate.h"
#include "core/format.h"
#include "core/plant_registry.h"

namespace asmc::app {
namespace {

nlohmann::json PointToJson(const tuning::StressPoint& p, const tuning::FailureCriteria& criteria,
                           const EnsembleSpec& spec) {
  const auto& m = p.member;
  return {{"plant", DrawnParameters(m.plant, spec)},
          {"control_period", p.metrics.control_period},
          {"noise_seed", m.noise_seed},
          {"label", m.label},
          {"cost", p.cost},
          {"margin", p.margin},
          {"fails", p.margin > 1.0},
          {"why", criteria.Why(p.metrics)},
          {"metrics", MetricsToJson(p.metrics)}};
}

std::string PointLine(const char* what, const tuning::StressPoint& p, const EnsembleSpec& spec) {
  char head[120];
  std::snprintf(head, sizeof head, "  %-14s cost %.5g, margin %.4g: ", what, p.cost, p.margin);
  return head + DrawnParametersText(p.member.plant, spec) + ", Ts " +
         FormatNumber(p.metrics.control_period * 1e3, 3) + " ms\n";
}

std::string MarkdownOf(const tuning::StressResult& r, const std::string& gains, const std::string& conditions,
                     const tuning::StressOptions& o, const tuning::FailureCriteria& criteria,
                     const EnsembleSpec& spec) {
  std::ostringstream md;
  md << "Stress of `" << gains << "`, " << conditions << ".\n\n";
  md << "Target: " << ToString(o.target) << "; search " << r.search.evaluations << " evaluations ("
     << (r.search.stage_algorithms.empty() ? o.search.algorithm : r.search.stage_algorithms.front())
     << (r.search.stage_algorithms.size() > 1 ? " then " + r.search.stage_algorithms.back() : "") << ", "
     << r.search.wall_time_s << " s); sampled comparison " << r.sampled << " members (seed " << o.sampled_seed
     << "). Failure: " << criteria.Text() << ".\n\n";
  // The member's columns: the parameters the ensemble draws (the registry's).
  const std::vector<const PlantParameter*> drawn = DrawnParameterEntries(spec);
  md << "| | member cost | margin |";
  for (const PlantParameter* q : drawn) md << " " << q->key << " [" << q->unit << "] |";
  md << " Ts [ms] | tail_rms [m] | tail_max [m] | torque_rms [N m] | chattering [N m/s] |\n|---|---|---|";
  for (std::size_t k = 0; k < drawn.size(); ++k) md << "---|";
  md << "---|---|---|---|---|\n";
  auto row = [&](const char* what, const tuning::StressPoint& p) {
    md << "| " << what << " | " << FormatNumber(p.cost, 4) << " | " << FormatNumber(p.margin, 3) << " |";
    for (const PlantParameter* q : drawn) {
      if (q->per_wheel)
        md << " " << FormatNumber(q->get(p.member.plant, 0), 3) << ", " << FormatNumber(q->get(p.member.plant, 1), 3);
      else
        md << " " << FormatNumber(q->get(p.member.plant, 0), 4);
      md << " |";
    }
    md << " " << FormatNumber(p.metrics.control_period * 1e3, 3) << " | " << FormatNumber(p.metrics.tail_rms, 3)
       << " | " << FormatNumber(p.metrics.tail_max, 3) << " | " << FormatNumber(p.metrics.torque_rms, 4) << " | "
       << FormatNumber(p.metrics.chattering, 4) << " |\n";
  };
  row("adversary's worst", r.worst);
  row("worst sampled member", r.sampled_worst);
  char line[300];
  std::snprintf(line, sizeof line,
                "\nThe adversary's worst is %.3g times the worst of %d sampled members (%s); %d sampled members "
                "fail.%s\n",
                r.Ratio(), r.sampled, ToString(o.target), r.sampled_failures,
                r.worst.margin > 1.0 ? (" The adversary's member fails: " + criteria.Why(r.worst.metrics) + ".").c_str()
                                     : " The adversary's member does not fail.");
  md << line;
  return md.str();
}

}  // namespace

std::vector<OptionRow> StressOptions::Rows() {
  std::vector<OptionRow> rows = ScenarioRows(request, false);
  std::vector<OptionRow> own = {
      {"--gains", "gain set to stress", &gains, Path(), true},
      {"--config", "stress config YAML (target, search, sampled; docs/tuning.md)", &config, Path()},
      {"--target", "what to maximise: objective (member cost) or margin (failure margin)", Key{"target"}}};
  const std::vector<OptionRow> search = SearchRows();
  own.insert(own.end(), search.begin(), search.end());
  const std::vector<OptionRow> more = {
      {"--sampled", "members sampled from the box for the comparison", Key{"sampled.size"}, Whole(1, kMaxMembers)},
      {"--sampled-seed", "their seed", Key{"sampled.seed"}, Seed()}};
  own.insert(own.end(), more.begin(), more.end());
  const std::vector<OptionRow> criteria = CriteriaRows(objective, tail_tolerance, torque_limit, limits);
  own.insert(own.end(), criteria.begin(), criteria.end());
  own.push_back({"--checkpoint", "write a checkpoint here every few seconds", &checkpoint, Path()});
  own.push_back({"--resume", "continue the search recorded in --checkpoint", &resume});
  rows.insert(rows.end(), own.begin(), own.end());
  return rows;
}

KeyTable StressOptions::Keys() { return KeysOf(keys, StressConfigSchema(), tuning::StressOptions{}); }

Problem StressOptions::Validate() const {
  StressOptions copy = *this;
  if (Problem p = ValidateRows(copy.Rows())) return p;
  if (resume && checkpoint.empty()) return Problem("--resume", "needs --checkpoint FILE to resume from");
  return {};
}

StressSummary StressJob(const StressOptions& options, const Hooks& hooks) {
  if (options.gains.empty()) throw InputError("--gains: a gain file is required");
  if (Problem p = options.Validate()) throw InputError(p.Text());
  tuning::StressOptions o;
  Provenance prov;
  if (!options.config.empty()) {
    const std::string text = ReadTextFile(options.config, "stress config");
    StressConfigSchema().ApplyDocument(o, ParseYaml(text, options.config), options.config, prov);
  }
  options.keys.ApplyTo(StressConfigSchema(), o, prov);
  if (std::string m = o.Validate(); !m.empty()) throw MakeInputError(options.config.empty() ? "stress options" : options.config, m);

  ScenarioRequest request = options.request;
  request.gains_file = options.gains;
  const LoadedScenario loaded = LoadScenario(request);
  const Scenario& sc = loaded.scenario;
  const GainsFile file = ReadGainsFile(options.gains);
  tuning::ObjectiveSpec objective = ResolveObjective(file, options.objective);
  objective.criteria = ResolveCriteria(loaded.recorded, options.gains, options.tail_tolerance, options.torque_limit, options.limits);
  std::string size_note;
  {
    const double steps_per_run = StepsPerRun(sc);
    // One run an evaluation (a plant, a period, a noise seed), then the sample.
    const double held = static_cast<double>(o.sampled) + 1.0;
    size_note = CheckJobSize({"--sampled", held, (static_cast<double>(o.search.budget) + o.sampled) * steps_per_run,
                              StepsPerCoreSecond(sc)});
  }
  std::unique_ptr<tuning::Adversary> adversary;
  try {
    adversary = std::make_unique<tuning::Adversary>(sc, objective, o);
  } catch (const std::invalid_argument& e) {
    throw MakeInputError(loaded.source, e.what());
  }

  Checkpoint ck;
  ck.kind = "stress";
  ck.scenario_name = sc.name;
  ck.scenario_fp = Fingerprint(ScenarioDocument(sc));
  ck.job_fp = Fingerprint({{"target", ToString(o.target)},
                           {"algorithm", o.search.algorithm},
                           {"local", o.search.local_algorithm},
                           {"share", o.search.global_share},
                           {"budget", o.search.budget},
                           {"seed", o.search.seed},
                           {"noise_seeds", o.noise_seeds},
                           {"sampled", o.sampled},
                           {"sampled_seed", o.sampled_seed},
                           {"objective", objective.Text()},
                           {"criteria", CriteriaToJson(objective.criteria)}});
  std::vector<tuning::EvalRecord> replay;
  double time_offset = 0.0;
  if (options.resume) {
    const Checkpoint old = ReadCheckpoint(options.checkpoint, ck);
    if (!old.jobs.empty()) replay = old.jobs.front();
    time_offset = old.elapsed;
  }

  // Every input is checked: now tell what the run will use.
  for (const std::string& n : loaded.notes) hooks.Note(n);
  if (!size_note.empty()) hooks.Note(size_note);
  adversary->stop_flag = hooks.stop;
  adversary->context = hooks.Context();
  Progress progress(hooks, "stress", o.search.budget, /*maximise=*/true);
  auto last_checkpoint = std::chrono::steady_clock::now();
  adversary->on_evaluation = [&](const tuning::EvalRecord& r, const tuning::SearchResult& so_far) {
    progress.Update(r, so_far);
    if (!options.checkpoint.empty() && std::chrono::steady_clock::now() - last_checkpoint >
                                          std::chrono::duration<double>(kCheckpointEverySeconds)) {
      ck.jobs = {so_far.records};
      ck.elapsed = time_offset + r.time_s;
      WriteCheckpoint(options.checkpoint, ck);
      last_checkpoint = std::chrono::steady_clock::now();
    }
  };
  const tuning::StressResult result =
      RunSearch(progress, options.resume, options.checkpoint, [&] { return adversary->Run(replay, time_offset); });

  StressSummary s;
  s.loaded = loaded;
  s.gains = options.gains;
  s.options = o;
  s.objective = objective;
  s.result = result;
  s.conditions = DescribeConditions(sc);
  s.time_offset = time_offset;
  if (!options.checkpoint.empty()) {
    ck.jobs = {result.search.records};
    ck.elapsed = time_offset + result.search.wall_time_s;
    WriteCheckpoint(options.checkpoint, ck);
  }
  s.stopped = hooks.StopRequested();
  return s;
}

nlohmann::json StressSummary::Document() const {
  const tuning::StressResult& result = this->result;
  const std::string& conditions = this->conditions;
  nlohmann::json j;
  j["gains"] = gains;
  j["scenario"] = loaded.scenario.name;
  j["conditions"] = conditions;
  j["notes"] = loaded.notes;
  j["target"] = ToString(options.target);
  j["objective"] = objective.Text();
  j["failure"] = objective.criteria.Text();
  j["search"] = {{"evaluations", result.search.evaluations},
                 {"replayed", result.search.replayed},
                 {"stages", result.search.stage_algorithms},
                 {"stop_reason", result.search.stop_reason},
                 {"wall_time_s", time_offset + result.search.wall_time_s},
                 {"seed", options.search.seed},
                 {"variables", result.variable_names},
                 {"lower", result.lower},
                 {"upper", result.upper}};
  j["worst"] = PointToJson(result.worst, objective.criteria, loaded.scenario.ensemble);
  j["sampled"] = {{"members", result.sampled},
                  {"seed", options.sampled_seed},
                  {"failures", result.sampled_failures},
                  {"worst", PointToJson(result.sampled_worst, objective.criteria, loaded.scenario.ensemble)}};
  j["ratio_to_sampled_worst"] = result.Ratio();
  return j;
}

std::string StressSummary::Markdown() const {
  return MarkdownOf(result, gains, conditions, options, objective.criteria, loaded.scenario.ensemble);
}

std::string StressSummary::Text() const {
  const Scenario& sc = loaded.scenario;
  std::ostringstream os;
  os << "stressed " << gains << " (" << ToString(options.target) << ", " << result.search.evaluations
     << " evaluations, " << result.search.stop_reason << ")\n  conditions: " << conditions << "\n"
     << PointLine("adversary:", result.worst, sc.ensemble) << PointLine("sampled worst:", result.sampled_worst, sc.ensemble);
  char line[200];
  std::snprintf(line, sizeof line, "  ratio:         %.3g (adversary / worst of %d sampled members; %d of them fail)\n",
                result.Ratio(), result.sampled, result.sampled_failures);
  os << line;
  if (result.worst.margin > 1.0) os << "  the adversary's member fails: " << objective.criteria.Why(result.worst.metrics) << "\n";
  return os.str();
}

std::vector<LogRow> StressSummary::WorstRun() const {
  Scenario worst = loaded.scenario;
  worst.simulation.noise.seed = result.worst.member.noise_seed;
  if (result.worst.member.control_period > 0.0) worst.simulation.control_period = result.worst.member.control_period;
  std::vector<LogRow> log;
  RunScenario(worst, &result.worst.member.plant, result.worst.member.noise_seed, &log, &result.worst.member.events);
  return log;
}

}  // namespace asmc::app
