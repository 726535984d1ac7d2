/// `asmc stress`: the adversarial worst case of a gain set. NLopt searches
/// the uncertainty box, the control period and the noise seed for the member
/// that maximises the member cost (or the failure margin), and the result is
/// set beside the worst of members sampled from the same box.

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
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
#include "core/plant_registry.h"
#include "tuning/stress.h"

namespace asmc::app {
namespace {

namespace fs = std::filesystem;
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

std::string Markdown(const tuning::StressResult& r, const std::string& gains, const std::string& conditions,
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
    md << " " << FormatNumber(p.metrics.control_period * 1e3, 3) << " | " << FormatNumber(p.metrics.tail_rms_error, 3)
       << " | " << FormatNumber(p.metrics.tail_max_error, 3) << " | " << FormatNumber(p.metrics.torque_rms, 4) << " | "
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

int RunStress(const StressArgs& args) {
  cluster::SetRecovery(args.checkpoint.empty()
                           ? "the job keeps nothing (--checkpoint FILE keeps its evaluations); run it again"
                           : "the checkpoint keeps the evaluations it recorded before (resume with --resume)");
  if (args.gains.empty()) throw InputError("--gains: a gain file is required");
  if (args.resume && args.checkpoint.empty()) throw InputError("--resume: needs --checkpoint FILE to resume from");
  const std::string trace = args.trace.empty() && !args.out.empty() ? Beside(args.out, ".trace.csv") : args.trace;
  std::vector<InputPath> inputs = ScenarioInputs(args.request);
  inputs.push_back({"--gains", args.gains});
  inputs.push_back({"--config", args.config});
  CheckOutputs({{"--out", args.out},
                {"--markdown", args.markdown},
                {"--plot", args.plot_dir, true},
                {"--checkpoint", args.checkpoint},
                {"--report", args.report},
                {args.trace.empty() ? "--out" : "--trace", trace, false, {}, args.trace.empty() ? args.out : ""},
                {args.trace.empty() ? "--out" : "--trace", trace.empty() ? trace : TraceFigure(trace), false, {},
                 args.trace.empty() ? args.out : args.trace}},
               inputs);
  tuning::StressOptions o;
  Provenance prov;
  if (!args.config.empty()) {
    const std::string text = ReadTextFile(args.config, "stress config");
    StressConfigSchema().ApplyDocument(o, ParseYaml(text, args.config), args.config, prov);
  }
  args.keys.ApplyTo(StressConfigSchema(), o, prov);
  if (std::string m = o.Validate(); !m.empty()) throw MakeInputError(args.config.empty() ? "stress options" : args.config, m);

  ScenarioRequest request = args.request;
  request.gains_file = args.gains;
  const LoadedScenario loaded = LoadScenario(request);
  const Scenario& sc = loaded.scenario;
  const GainsFile file = ReadGainsFile(args.gains);
  tuning::ObjectiveSpec objective = ResolveObjective(file, args.objective);
  objective.criteria = ResolveCriteria(loaded.recorded, args.gains, args.tail_tolerance, args.torque_limit, args.limits);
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
  if (args.resume) {
    const Checkpoint old = ReadCheckpoint(args.checkpoint, ck);
    if (!old.jobs.empty()) replay = old.jobs.front();
    time_offset = old.elapsed;
  }

  // Every input is checked: now tell what the run will use.
  if (!args.quiet)
    for (const std::string& n : loaded.notes) std::cerr << "asmc: note: " << n << "\n";
  const StopOnSignal signals;
  adversary->stop_flag = signals.flag();
  adversary->context.stop = signals.flag();
  adversary->context.runner = cluster::Runner();
  Progress progress("stress", o.search.budget, args.quiet, /*maximise=*/true);
  auto last_checkpoint = std::chrono::steady_clock::now();
  adversary->on_evaluation = [&](const tuning::EvalRecord& r, const tuning::SearchResult& so_far) {
    progress.Update(r, so_far);
    if (!args.checkpoint.empty() && std::chrono::steady_clock::now() - last_checkpoint >
                                          std::chrono::duration<double>(kCheckpointEverySeconds)) {
      ck.jobs = {so_far.records};
      ck.elapsed = time_offset + r.time_s;
      WriteCheckpoint(args.checkpoint, ck);
      last_checkpoint = std::chrono::steady_clock::now();
    }
  };
  const tuning::StressResult result =
      RunSearch(progress, args.resume, args.checkpoint, [&] { return adversary->Run(replay, time_offset); });

  const std::string conditions = DescribeConditions(sc);
  nlohmann::json j;
  j["gains"] = args.gains;
  j["scenario"] = sc.name;
  j["conditions"] = conditions;
  j["notes"] = loaded.notes;
  j["target"] = ToString(o.target);
  j["objective"] = objective.Text();
  j["failure"] = objective.criteria.Text();
  j["search"] = {{"evaluations", result.search.evaluations},
                 {"replayed", result.search.replayed},
                 {"stages", result.search.stage_algorithms},
                 {"stop_reason", result.search.stop_reason},
                 {"wall_time_s", time_offset + result.search.wall_time_s},
                 {"seed", o.search.seed},
                 {"variables", result.variable_names},
                 {"lower", result.lower},
                 {"upper", result.upper}};
  j["worst"] = PointToJson(result.worst, objective.criteria, sc.ensemble);
  j["sampled"] = {{"members", result.sampled},
                  {"seed", o.sampled_seed},
                  {"failures", result.sampled_failures},
                  {"worst", PointToJson(result.sampled_worst, objective.criteria, sc.ensemble)}};
  j["ratio_to_sampled_worst"] = result.Ratio();
  OutputTransaction outputs;  // every output, or none (the checkpoint is written at once)
  if (!args.out.empty()) WriteJson(args.out, j);
  {
    ReportInputs page;
    page.stress = j;
    WriteJobReport(args.report, "stress", page);
  }
  if (!args.markdown.empty())
    WriteTextAtomically(args.markdown, Markdown(result, args.gains, conditions, o, objective.criteria, sc.ensemble));
  if (!trace.empty()) {
    WriteTrace(trace, TraceFigure(trace), result.variable_names, result.lower, result.upper, {result.search.records}, "job", true);
  }
  if (!args.plot_dir.empty()) {
    Scenario worst = sc;
    worst.simulation.noise.seed = result.worst.member.noise_seed;
    if (result.worst.member.control_period > 0.0) worst.simulation.control_period = result.worst.member.control_period;
    std::vector<LogRow> log;
    RunScenario(worst, &result.worst.member.plant, result.worst.member.noise_seed, &log,
                &result.worst.member.events);
    const GainBounds bounds = GainBounds::Of(sc.controller);
    PlotRun(log, args.plot_dir,
            sc.name + " worst case (" + sc.controller.type + ", " + ToString(sc.controller.switching) + ")", bounds);
  }
  if (!args.checkpoint.empty()) {
    ck.jobs = {result.search.records};
    ck.elapsed = time_offset + result.search.wall_time_s;
    WriteCheckpoint(args.checkpoint, ck);
  }
  outputs.Commit();
  const bool interrupted = signals.signal() != 0;
  if (!args.quiet) {
    std::cout << "stressed " << args.gains << " (" << ToString(o.target) << ", " << result.search.evaluations
              << " evaluations, " << result.search.stop_reason << ")\n  conditions: " << conditions << "\n"
              << PointLine("adversary:", result.worst, sc.ensemble) << PointLine("sampled worst:", result.sampled_worst, sc.ensemble);
    std::printf("  ratio:         %.3g (adversary / worst of %d sampled members; %d of them fail)\n", result.Ratio(),
                result.sampled, result.sampled_failures);
    if (result.worst.margin > 1.0)
      std::cout << "  the adversary's member fails: " << objective.criteria.Why(result.worst.metrics) << "\n";
    std::fflush(stdout);
  }
  if (interrupted) {
    std::cerr << "asmc: stress stopped by " << signals.SignalName() << "; the worst case so far"
              << (args.checkpoint.empty() ? "" : " and the checkpoint") << " are written\n";
    return signals.ExitStatus();
  }
  return kExitOk;
}

}  // namespace asmc::app
