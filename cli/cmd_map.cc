/// `asmc adaptation-map`: where adaptation pays. The laws of a `tune
/// --controller auto` comparison, as tuned, scored on the same held-out
/// members over a grid of event size and noise level; each adaptive law
/// family against its fixed-gain counterpart (docs/tuning.md, "Where
/// adaptation pays").

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>

#include "cluster/cluster.h"
#include "cli/commands.h"
#include "app/errors.h"
#include "app/file_io.h"
#include "app/gains_io.h"
#include "app/meter.h"
#include "cli/plot.h"
#include "app/run_output.h"
#include "app/scenario_io.h"
#include "app/tune_config.h"
#include "core/format.h"
#include "core/laws.h"
#include "core/stop.h"
#include "tuning/candidates.h"
#include "tuning/objective.h"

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
  if (out.empty() || out.size() > 12)
    throw InputError(flag + ": must list 1 to 12 scales (got '" + text + "')");
  return out;
}

/// The family comparisons of the map: an adaptive law's best member
/// against the fixed-gain law it contains.
struct Family {
  const char* name;
  const char* fixed;
  std::vector<std::string> adaptive;
};
/// Every law that contains another, with its names, against that law
/// (kContains, kFamily in core/law.h), in registry order.
std::vector<Family> BuildFamilies() {
  std::vector<Family> out;
  Laws::ForEach([&out](const auto* tag) {
    using L = std::remove_cv_t<std::remove_pointer_t<decltype(tag)>>;
    if (L::kContains == nullptr || L::kFamily == nullptr) return;
    Family f{L::kFamily, L::kContains, {}};
    for (const char* n : L::kNames) f.adaptive.emplace_back(n);
    out.push_back(std::move(f));
  });
  return out;
}
const std::vector<Family> kFamilies = BuildFamilies();

/// The scenario of one cell: the events' sizes and the noise scaled.
Scenario Cell(const Scenario& sc, double events, double noise) {
  Scenario s = sc;
  auto scale = [](Range& r, double k) { r = {r.lo * k, r.hi * k}; };
  scale(s.ensemble.load_fraction, events);
  scale(s.ensemble.terrain_coulomb, events);
  scale(s.ensemble.terrain_viscous, events);
  s.simulation.events.load_fraction *= events;
  s.simulation.events.terrain_coulomb *= events;
  s.simulation.events.terrain_viscous *= events;
  NoiseOptions& n = s.simulation.noise;
  n.position *= noise, n.heading *= noise, n.wheel_angle *= noise, n.wheel_speed *= noise;
  return s;
}

}  // namespace

int RunAdaptationMap(const AdaptationMapArgs& args) {
  cluster::SetRecovery("adaptation-map keeps nothing; run it again");
  if (args.gains.empty())
    throw InputError("--gains: a gain file written by tune --controller auto is required");
  const std::uint64_t seed = ToSeed(YAML::Node(args.seed));  // its option row checked it
  const std::vector<double> events = ParseScales("--events", args.events);
  const std::vector<double> noise = ParseScales("--noise", args.noise);
  std::vector<InputPath> inputs = ScenarioInputs(args.request);
  inputs.push_back({"--gains", args.gains});
  inputs.push_back({"--retune", args.retune});
  CheckOutputs({{"--out", args.out}, {"--markdown", args.markdown}, {"--plot", args.plot_dir, true}}, inputs);

  ScenarioRequest request = args.request;
  request.gains_file = args.gains;
  const LoadedScenario loaded = LoadScenario(request);
  const Scenario& sc = loaded.scenario;
  const GainsFile file = ReadGainsFile(args.gains);
  const std::vector<std::string> laws = ComparedLaws(file);
  if (laws.empty())
    throw MakeInputError("--gains",
                         args.gains + " holds no comparison of laws (tune --controller auto writes one)");
  if (file.document.contains("seed") && file.document["seed"].is_number_unsigned() &&
      file.document["seed"].get<std::uint64_t>() == seed)
    throw InputError("--seed: " + args.seed + " is the seed " + args.gains +
                     " was tuned on; the map needs held-out members");
  const tuning::ObjectiveSpec objective = ResolveObjective(file, "");
  std::vector<ControllerConfig> controllers;
  for (const std::string& law : laws) {
    ControllerConfig c = sc.controller;
    ApplyCandidateGains(file, law, "--gains", c);
    if (std::string m = c.Validate(); !m.empty())
      throw MakeInputError(args.gains + " (candidate " + law + ")", m);
    controllers.push_back(c);
  }
  // --retune CONFIG: in each cell every law is tuned again for that cell
  // (the config's options, --budget evaluations, the gain file's seed).
  std::optional<tuning::TuneOptions> retune;
  if (!args.retune.empty()) {
    TuneConfig cfg = DefaultTuneConfig();
    Provenance prov;
    ApplyTuneConfigFile(args.retune, cfg, prov);
    ResolveFixedFromScenario(cfg, sc.controller);
    cfg.options.search.budget = static_cast<int>(args.budget);
    if (file.document.contains("seed") && file.document["seed"].is_number_unsigned())
      cfg.options.search.seed = file.document["seed"].get<std::uint64_t>();
    cfg.options.threads = static_cast<int>(args.threads);
    for (const std::string& law : laws)
      if (const Problem p = tuning::OptionsForLaw(cfg.options, law).Validate())
        throw MakeInputError(args.retune, "for " + law + ": " + p.Text());
    retune = cfg.options;
  } else if (args.budget_given) {
    throw InputError("--budget: needs --retune CONFIG (the evaluations of each law's tuning in each cell)");
  }
  if (!args.quiet)
    for (const std::string& n : loaded.notes) std::cerr << "asmc: note: " << n << "\n";

  // One cell at a time; every law on the same members within a cell, and
  // the same plants in every cell (only the events' sizes and the noise move).
  const std::size_t cells = events.size() * noise.size();
  nlohmann::json grid = nlohmann::json::array();
  std::vector<std::vector<double>> gain(std::size(kFamilies), std::vector<double>(cells, 0.0));
  std::size_t at = 0;
  Meter meter("adaptation-map", "cells", static_cast<long long>(cells), args.quiet);
  for (double e : events) {
    for (double n : noise) {
      const Scenario s = Cell(sc, e, n);
      EnsembleSpec spec = s.ensemble;
      spec.size = static_cast<int>(args.ensemble);
      spec.seed = seed;
      spec.corners = false;
      const std::vector<EnsembleMember> members = DrawEnsemble(s.plant, spec);
      nlohmann::json cell = {{"events", e}, {"noise", n}};
      std::vector<ControllerConfig> tuned = controllers;
      if (retune) {
        tuning::JobHooks hooks;
        hooks.context.runner = cluster::Runner();
        hooks.on_evaluation = [&meter, &laws, at](int job, const tuning::EvalRecord&, const tuning::SearchResult& so) {
          meter.Set(static_cast<long long>(at),
                    "tuning " + laws[static_cast<std::size_t>(job)] + ", evaluation " + std::to_string(so.evaluations));
        };
        const tuning::CandidateResult r = tuning::TuneCandidates(s, *retune, laws, hooks);
        for (std::size_t k = 0; k < r.candidates.size(); ++k) tuned[k] = r.candidates[k].tune.best;
        cell["tuned_here"] = true;
      }
      std::map<std::string, double> cost;
      for (std::size_t k = 0; k < laws.size(); ++k) {
        Scenario run = s;
        run.controller = tuned[k];
        const std::vector<RunMetrics> runs = EvaluateEnsemble(run, members, static_cast<int>(args.threads), nullptr,
                                                              RunContext{cluster::Runner()});
        const tuning::Score score = tuning::ScoreEnsemble(objective, runs);
        cost[laws[k]] = score.cost;
        cell["laws"][laws[k]] = {
            {"objective", score.cost},
            {"tail_rms_mm", score.mean[static_cast<std::size_t>(tuning::MetricIndex("tail_rms"))] * 1e3},
            {"failures", score.failures},
            {"diverged", score.diverged}};
      }
      for (std::size_t f = 0; f < std::size(kFamilies); ++f) {
        const Family& fam = kFamilies[f];
        double best = std::numeric_limits<double>::infinity();
        std::string best_law;
        for (const std::string& a : fam.adaptive)
          if (cost.count(a) && cost[a] < best) best = cost[a], best_law = a;
        if (!cost.count(fam.fixed) || best_law.empty()) continue;
        // Below 1: the adaptive law costs less than its fixed-gain counterpart.
        gain[f][at] = best / cost[fam.fixed];
        cell["families"][fam.name] = {
            {"ratio", gain[f][at]}, {"best_adaptive", best_law}, {"fixed", fam.fixed}};
      }
      grid.push_back(cell);
      ++at;
      std::string ratios;
      for (std::size_t f = 0; f < kFamilies.size(); ++f)
        ratios += (f ? ", " : "") + std::string(kFamilies[f].name) + "/" + kFamilies[f].fixed + " " +
                  FormatNumber(gain[f][at - 1], 4);
      meter.Line("cell " + std::to_string(at) + "/" + std::to_string(cells) + " (events x" + FormatNumber(e) +
                 ", noise x" + FormatNumber(n) + "): " + ratios);
      meter.Set(static_cast<long long>(at), "", -1, true);
    }
  }

  meter.Finish();
  // The reading, whatever it shows.
  std::ostringstream reading;
  for (std::size_t f = 0; f < std::size(kFamilies); ++f) {
    int pays = 0, costs = 0;
    double best = 1e300, worst = 0.0;
    std::size_t best_at = 0;
    for (std::size_t c = 0; c < cells; ++c) {
      const double r = gain[f][c];
      if (!(r > 0.0)) continue;
      pays += r < 0.98;
      costs += r > 1.02;
      if (r < best) best = r, best_at = c;
      worst = std::max(worst, r);
    }
    reading << (f ? " " : "") << kFamilies[f].name << ": adaptation lowers the objective by more than 2 % in "
            << pays << " of " << cells << " cells and raises it by more than 2 % in " << costs
            << "; best ratio " << FormatNumber(best, 3) << " (events x" << events[best_at / noise.size()]
            << ", noise x" << noise[best_at % noise.size()] << "), worst " << FormatNumber(worst, 3) << ".";
  }

  nlohmann::json j;
  j["scenario"] = sc.name;
  j["gains"] = args.gains;
  j["conditions"] = DescribeConditions(sc);
  j["laws"] = laws;
  j["events_scales"] = events;
  j["noise_scales"] = noise;
  j["members"] = args.ensemble;
  j["seed"] = seed;
  j["objective"] = objective.Text();
  j["ratio"] =
      "best adaptive law's mean objective over its fixed-gain counterpart's, on the same members: below 1, "
      "adaptation pays";
  j["retuned"] = retune.has_value();
  if (retune)
    j["retune"] = {{"config", args.retune}, {"budget", retune->search.budget}, {"seed", retune->search.seed}};
  j["cells"] = grid;
  j["reading"] = reading.str();

  std::ostringstream md;
  md << "# Where adaptation pays: " << sc.name << "\n\n"
     << (retune ? "Each law tuned again in every cell (`" + args.retune + "`, " +
                      std::to_string(retune->search.budget) + " evaluations each, the tuning seed of `" +
                      args.gains + "`), then"
                : "Each law as tuned in `" + args.gains + "`,")
     << " scored on the same " << args.ensemble << " held-out members (seed " << args.seed
     << ") in every cell; the events' sizes (load change and terrain "
     << "change) and the noise (position, heading) are scaled from the recorded conditions: "
     << DescribeConditions(sc)
     << ".\n\nA cell gives the best adaptive law's mean objective over its fixed-gain "
     << "counterpart's: below 1, adaptation pays.\n\n"
     << reading.str() << "\n";
  for (std::size_t f = 0; f < std::size(kFamilies); ++f) {
    md << "\n## " << kFamilies[f].name << " (adaptive over " << kFamilies[f].fixed
       << ")\n\n| events \\ noise |";
    for (double n : noise) md << " x" << n << " |";
    md << "\n|---|";
    for (std::size_t k = 0; k < noise.size(); ++k) md << "---|";
    md << "\n";
    for (std::size_t ei = 0; ei < events.size(); ++ei) {
      md << "| x" << events[ei] << " |";
      for (std::size_t ni = 0; ni < noise.size(); ++ni)
        md << " " << FormatNumber(gain[f][ei * noise.size() + ni], 3) << " |";
      md << "\n";
    }
  }

  OutputTransaction outputs;
  if (!args.out.empty()) WriteJson(args.out, j);
  if (!args.markdown.empty()) WriteTextAtomically(args.markdown, md.str());
  if (!args.plot_dir.empty()) {
    EnsureDirectory(args.plot_dir);
    std::ostringstream data;
    data.precision(6);
    for (std::size_t f = 0; f < std::size(kFamilies); ++f) {
      for (std::size_t ei = 0; ei < events.size(); ++ei)
        for (std::size_t ni = 0; ni < noise.size(); ++ni)
          data << ni << ' ' << ei << ' ' << gain[f][ei * noise.size() + ni] << '\n';
      data << "\n\n";
    }
    const TempDataFile tmp(args.plot_dir, "map", data.str());
    const std::string src = GnuplotQuote(tmp.path());
    std::string xt, yt;
    for (std::size_t k = 0; k < noise.size(); ++k)
      xt += (k ? ", " : "") + std::string("'x") + FormatNumber(noise[k], 4) + "' " + std::to_string(k);
    for (std::size_t k = 0; k < events.size(); ++k)
      yt += (k ? ", " : "") + std::string("'x") + FormatNumber(events[k], 4) + "' " + std::to_string(k);
    std::string script =
        "set multiplot layout 1,2 title " +
        GnuplotLiteral("where adaptation pays: " + sc.name +
                       " (best adaptive / fixed-gain objective; below 1 pays)") +
        "\nset palette defined (0.6 '#1a9850', 1 '#ffffbf', 1.4 '#d73027')\nset cbrange [0.6:1.4]\n"
        "set xlabel 'noise level (scale of the recorded noise)'\nset ylabel 'event size (scale of load and "
        "terrain "
        "changes)'\nset xtics (" +
        xt + ")\nset ytics (" + yt + ")\nset xrange [-0.5:" + std::to_string(noise.size() - 0.5) +
        "]\nset yrange [-0.5:" + std::to_string(events.size() - 0.5) + "]\nunset key\n";
    for (std::size_t f = 0; f < std::size(kFamilies); ++f) {
      script += "set title " +
                GnuplotLiteral(std::string(kFamilies[f].name) + " family against " + kFamilies[f].fixed) +
                "\nplot " + src + " index " + std::to_string(f) + " u 1:2:3 w image, " + src + " index " +
                std::to_string(f) + " u 1:2:(sprintf('%.3f', $3)) w labels font ',10'\n";
    }
    script += "unset multiplot\n";
    RenderFigures(args.plot_dir, {{"adaptation-map.png", script, "1300,560"}});
  }
  outputs.Commit();
  if (!args.quiet) {
    std::cout << "adaptation map of " << args.gains << " over " << cells << " cells (" << args.ensemble
              << " members each, seed " << args.seed << ")\n  " << reading.str() << "\n";
    if (!args.out.empty()) std::cout << "  written to " << args.out << "\n";
  }
  return kExitOk;
}

}  // namespace asmc::app
