#include "app/adaptation_map.h"

#include <sstream>

#include "app/errors.h"
#include "app/gains_io.h"
#include "app/meter.h"
#include "app/tune_config.h"
#include "core/format.h"

namespace asmc::app {
namespace {

/// "0,0.5,1": scales >= 0, at least one, at most 12.
std::vector<double> ParseScales(const std::string& flag, const std::string& text) {
  std::vector<double> out;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');) {
    double v = 0.0;
    if (!ParseFiniteNumber(item, &v) || v < 0.0 || v > 100.0)
      throw InputError(flag + ": must be a comma-separated list of scales in [0, 100] (got '" + text + "')");
    out.push_back(v);
  }
  if (out.empty() || out.size() > 12) throw InputError(flag + ": must list 1 to 12 scales (got '" + text + "')");
  return out;
}

}  // namespace

std::vector<OptionRow> AdaptationMapOptions::Rows() {
  std::vector<OptionRow> rows = ScenarioRows(request, false);
  const std::vector<OptionRow> own = {
      {"--gains", "gain file written by tune --controller auto (its comparison of laws)", &gains, Path()},
      {"--events", "scales of the recorded load and terrain changes, comma-separated", &events},
      {"--noise", "scales of the recorded sensor noise, comma-separated", &noise},
      EnsembleRow(&ensemble, "the held-out members of each cell"),
      SeedRow(&seed, "of the members (not the tuning seed)"),
      ThreadsRow(&threads),
      {"--retune", "a tune config: tune every law again in each cell, from the gain file's seed", &retune, Path()},
      {"--budget", "evaluations of each law's tuning in each cell (with --retune; default 300)", &budget,
       Whole(1, 10000000)}};
  rows.insert(rows.end(), own.begin(), own.end());
  return rows;
}

Problem AdaptationMapOptions::Validate() const {
  AdaptationMapOptions copy = *this;
  if (Problem p = ValidateRows(copy.Rows())) return p;
  if (budget && retune.empty())
    return Problem("--budget", "needs --retune CONFIG (the evaluations of each law's tuning in each cell)");
  return {};
}

AdaptationMapSummary AdaptationMapJob(const AdaptationMapOptions& args, const Hooks& hooks) {
  if (args.gains.empty()) throw InputError("--gains: a gain file written by tune --controller auto is required");
  if (args.seed.empty()) throw InputError("--seed: the seed of the held-out members is required");
  if (Problem p = args.Validate()) throw InputError(p.Text());
  AdaptationMapSummary s;
  s.gains = args.gains;
  s.seed = args.seed;
  s.retune_config = args.retune;
  s.options.members = static_cast<int>(args.ensemble);
  s.options.seed = ToSeed(YAML::Node(args.seed));  // its row checked it
  s.options.threads = static_cast<int>(args.threads);
  s.options.events = ParseScales("--events", args.events);
  s.options.noise = ParseScales("--noise", args.noise);
  ScenarioRequest request = args.request;
  request.gains_file = args.gains;
  s.loaded = LoadScenario(request);
  const Scenario& sc = s.loaded.scenario;
  const GainsFile file = ReadGainsFile(args.gains);
  s.laws = ComparedLaws(file);
  if (s.laws.empty())
    throw MakeInputError("--gains", args.gains + " holds no comparison of laws (tune --controller auto writes one)");
  if (file.document.contains("seed") && file.document["seed"].is_number_unsigned() &&
      file.document["seed"].get<std::uint64_t>() == s.options.seed)
    throw InputError("--seed: " + args.seed + " is the seed " + args.gains +
                     " was tuned on; the map needs held-out members");
  s.objective = ResolveObjective(file, "");
  std::vector<ControllerConfig> controllers;
  for (const std::string& law : s.laws) {
    ControllerConfig c = sc.controller;
    ApplyCandidateGains(file, law, "--gains", c);
    if (std::string m = c.Validate(); !m.empty()) throw MakeInputError(args.gains + " (candidate " + law + ")", m);
    controllers.push_back(c);
  }
  // --retune CONFIG: in each cell every law is tuned again for that cell
  // (the config's options, --budget evaluations, the gain file's seed).
  if (!args.retune.empty()) {
    TuneConfig cfg = DefaultTuneConfig();
    Provenance prov;
    ApplyTuneConfigFile(args.retune, cfg, prov);
    ResolveFixedFromScenario(cfg, sc.controller);
    cfg.options.search.budget = static_cast<int>(args.budget.value_or(300));
    if (file.document.contains("seed") && file.document["seed"].is_number_unsigned())
      cfg.options.search.seed = file.document["seed"].get<std::uint64_t>();
    cfg.options.threads = static_cast<int>(args.threads);
    for (const std::string& law : s.laws)
      if (const Problem p = tuning::OptionsForLaw(cfg.options, law).Validate())
        throw MakeInputError(args.retune, "for " + law + ": " + p.Text());
    s.options.retune = cfg.options;
  }
  const std::size_t cells = s.options.events.size() * s.options.noise.size();
  std::string size_note;
  {
    // Each cell scores every law on its members (after tuning each again,
    // with --retune, on the tuning config's members).
    const double laws = static_cast<double>(s.laws.size()), members = static_cast<double>(s.options.members);
    const double tuning_runs =
        s.options.retune ? laws * s.options.retune->search.budget * s.options.retune->members : 0.0;
    const double steps_per_run = StepsPerRun(sc);
    size_note = CheckJobSize({"--ensemble", laws * members,
                              static_cast<double>(cells) * (laws * members + tuning_runs) * steps_per_run,
                              StepsPerCoreSecond(sc)});
  }
  for (const std::string& n : s.loaded.notes) hooks.Note(n);
  if (!size_note.empty()) hooks.Note(size_note);

  Meter meter(hooks, "adaptation-map", "cells", static_cast<long long>(cells));
  std::size_t at = 0;
  tuning::JobHooks jobs;
  jobs.context = hooks.Context();
  jobs.stop_flag = hooks.stop;
  jobs.on_evaluation = [&](int job, const tuning::EvalRecord&, const tuning::SearchResult& so) {
    meter.Set(static_cast<long long>(at),
              "tuning " + s.laws[static_cast<std::size_t>(job)] + ", evaluation " + std::to_string(so.evaluations));
  };
  const auto& families = tuning::AdaptiveFamilies();
  s.map = tuning::MapAdaptation(sc, s.laws, controllers, s.objective, s.options, jobs,
                                [&](std::size_t c, const tuning::MapCellResult& cell) {
                                  at = c + 1;
                                  std::string ratios;
                                  for (std::size_t f = 0; f < families.size(); ++f)
                                    ratios += (f ? ", " : "") + std::string(families[f].name) + "/" +
                                              families[f].fixed + " " + FormatNumber(cell.families[f].ratio, 4);
                                  meter.Line("cell " + std::to_string(at) + "/" + std::to_string(cells) +
                                             " (events x" + FormatNumber(cell.events) + ", noise x" +
                                             FormatNumber(cell.noise) + "): " + ratios);
                                  meter.Set(static_cast<long long>(at), "", -1, true);
                                });
  meter.Finish();
  return s;
}

nlohmann::json AdaptationMapSummary::Document() const {
  const Scenario& sc = loaded.scenario;
  nlohmann::json grid = nlohmann::json::array();
  for (const tuning::MapCellResult& c : map.cells) {
    nlohmann::json cell = {{"events", c.events}, {"noise", c.noise}};
    if (c.tuned_here) cell["tuned_here"] = true;
    for (const tuning::MapLawScore& l : c.laws)
      cell["laws"][l.law] = {
          {"objective", l.cost}, {"tail_rms_mm", l.tail_rms_mm}, {"failures", l.failures}, {"diverged", l.diverged}};
    for (const tuning::MapFamilyRatio& f : c.families)
      if (f.present)
        cell["families"][f.family] = {{"ratio", f.ratio}, {"best_adaptive", f.best_adaptive}, {"fixed", f.fixed}};
    grid.push_back(cell);
  }
  nlohmann::json j;
  j["scenario"] = sc.name;
  j["gains"] = gains;
  j["conditions"] = DescribeConditions(sc);
  j["laws"] = laws;
  j["events_scales"] = options.events;
  j["noise_scales"] = options.noise;
  j["members"] = static_cast<double>(options.members);  // a number as the map has always written it
  j["seed"] = options.seed;
  j["objective"] = objective.Text();
  j["ratio"] =
      "best adaptive law's mean objective over its fixed-gain counterpart's, on the same members: below 1, "
      "adaptation pays";
  j["retuned"] = options.retune.has_value();
  if (options.retune)
    j["retune"] = {{"config", retune_config},
                   {"budget", options.retune->search.budget},
                   {"seed", options.retune->search.seed}};
  j["cells"] = grid;
  j["reading"] = Reading();
  return j;
}

std::string AdaptationMapSummary::Markdown() const {
  const Scenario& sc = loaded.scenario;
  const auto& families = tuning::AdaptiveFamilies();
  const std::vector<std::vector<double>> gain = map.Ratios();
  const auto& events = options.events;
  const auto& noise = options.noise;
  std::ostringstream md;
  md << "# Where adaptation pays: " << sc.name << "\n\n"
     << (options.retune ? "Each law tuned again in every cell (`" + retune_config + "`, " +
                              std::to_string(options.retune->search.budget) + " evaluations each, the tuning seed of `" +
                              gains + "`), then"
                        : "Each law as tuned in `" + gains + "`,")
     << " scored on the same " << options.members << " held-out members (seed " << seed
     << ") in every cell; the events' sizes (load change and terrain "
     << "change) and the noise (position, heading) are scaled from the recorded conditions: " << DescribeConditions(sc)
     << ".\n\nA cell gives the best adaptive law's mean objective over its fixed-gain "
     << "counterpart's: below 1, adaptation pays.\n\n"
     << Reading() << "\n";
  for (std::size_t f = 0; f < families.size(); ++f) {
    md << "\n## " << families[f].name << " (adaptive over " << families[f].fixed << ")\n\n| events \\ noise |";
    for (double n : noise) md << " x" << n << " |";
    md << "\n|---|";
    for (std::size_t k = 0; k < noise.size(); ++k) md << "---|";
    md << "\n";
    for (std::size_t ei = 0; ei < events.size(); ++ei) {
      md << "| x" << events[ei] << " |";
      for (std::size_t ni = 0; ni < noise.size(); ++ni) md << " " << FormatNumber(gain[f][ei * noise.size() + ni], 3) << " |";
      md << "\n";
    }
  }
  return md.str();
}

}  // namespace asmc::app
