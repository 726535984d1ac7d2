#include "app/validate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "app/errors.h"
#include "app/gains_io.h"
#include "app/meter.h"
#include "app/tune_config.h"
#include "core/format.h"

namespace asmc::app {
namespace {

namespace fs = std::filesystem;
using Candidate = ValidateSummary::Candidate;

nlohmann::json StatsToJson(const tuning::Stats& s) {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json("inf"); };
  return {{"mean", num(s.mean)}, {"median", num(s.median)}, {"p90", num(s.p90)}, {"worst", num(s.worst)}};
}

nlohmann::json ReportToJson(const Candidate& c, const tuning::ObjectiveSpec& spec) {
  const auto& r = c.report;
  nlohmann::json metrics, long_metrics;
  for (int j = 0; j < tuning::kMetricCount; ++j) {
    metrics[tuning::kMetrics[j].name] = StatsToJson(r.stats[j]);
    metrics[tuning::kMetrics[j].name]["unit"] = tuning::kMetrics[j].unit;
    if (r.long_members > 0) long_metrics[tuning::kMetrics[j].name] = StatsToJson(r.long_stats[j]);
  }
  char statement[320];
  std::snprintf(statement, sizeof statement,
                "with %d independent members and %d failures, the failure probability is at most %.4g with "
                "confidence %.4g",
                r.members, r.failures, r.failure_bound, 1.0 - r.beta);
  nlohmann::json j = {
      {"label", c.label},
      {"gains", c.source},
      {"controller", GainsToJson(c.controller)},
      {"controller_type", c.controller.type},
      {"members", r.members},
      {"failures", r.failures},
      {"failure_reasons", r.failure_reasons},
      {"diverged", r.diverged},
      {"failure_share", r.failure_share},
      {"worst_margin", r.worst_margin},
      {"beta", r.beta},
      {"failure_probability_bound", r.failure_bound},
      {"statement", statement},
      {"objective", {{"spec", spec.Text()}, {"value", r.objective}, {"member_cost", StatsToJson(r.cost)}}},
      {"metrics", metrics}};
  if (r.long_members > 0)
    j["long_horizon"] = {{"duration", r.long_duration},
                         {"members", r.long_members},
                         {"failures", r.long_failures},
                         {"metrics", long_metrics}};
  return j;
}

std::string Table(const std::vector<Candidate>& cs) {
  std::ostringstream os;
  char line[512];
  std::snprintf(line, sizeof line, "%-30s", "metric: mean median p90 worst");
  os << line;
  for (const auto& c : cs) {
    std::snprintf(line, sizeof line, " | %-44s", c.label.c_str());
    os << line;
  }
  os << "\n";
  auto row = [&](const std::string& name, auto get) {
    std::snprintf(line, sizeof line, "%-30s", name.c_str());
    os << line;
    for (const auto& c : cs) {
      const tuning::Stats s = get(c.report);
      std::snprintf(line, sizeof line, " | %10s %10s %10s %10s", FormatNumber(s.mean, 4).c_str(), FormatNumber(s.median, 4).c_str(),
                    FormatNumber(s.p90, 4).c_str(), FormatNumber(s.worst, 4).c_str());
      os << line;
    }
    os << "\n";
  };
  row("objective per member", [](const tuning::ValidationReport& r) { return r.cost; });
  for (int j = 0; j < tuning::kMetricCount; ++j)
    row(std::string(tuning::kMetrics[j].name) + " [" + tuning::kMetrics[j].unit + "]",
        [j](const tuning::ValidationReport& r) { return r.stats[j]; });
  if (!cs.empty() && cs[0].report.long_members > 0) {
    for (const char* name : {"gain_growth", "gain_at_max", "tail_max"}) {
      const int j = tuning::MetricIndex(name);
      row(std::string(name) + " @" + FormatNumber(cs[0].report.long_duration, 4) + " s",
          [j](const tuning::ValidationReport& r) { return r.long_stats[j]; });
    }
  }
  for (const auto& c : cs) {
    std::string reasons;
    for (const auto& [why, n] : c.report.failure_reasons)
      reasons += (reasons.empty() ? "" : ", ") + std::to_string(n) + " " + why;
    std::snprintf(line, sizeof line,
                  "%s: objective %.5g; %d of %d members fail (%.1f %%%s%s); failure probability <= %.4g with "
                  "confidence %.4g\n",
                  c.label.c_str(), c.report.objective, c.report.failures, c.report.members,
                  100.0 * c.report.failure_share, reasons.empty() ? "" : ": ", reasons.c_str(),
                  c.report.failure_bound, 1.0 - c.report.beta);
    os << line;
  }
  return os.str();
}

/// Markdown comparison of the gain set and its baselines for results tables.
std::string Markdown(const std::vector<Candidate>& cs, const std::string& conditions, std::size_t members,
                     const std::string& seed, const tuning::FailureCriteria& criteria) {
  std::ostringstream md;
  md << "Held-out validation on " << members << " members (seed " << seed << "), " << conditions << ".\n\n";
  md << "Failure: " << criteria.Text() << ".\n\n";
  md << "| metric (ensemble mean) | unit";
  for (const auto& c : cs) md << " | " << c.label;
  for (std::size_t k = 1; k < cs.size(); ++k) md << " | change vs baseline " << k;
  md << " |\n|---|---";
  for (std::size_t k = 0; k < 2 * cs.size() - 1; ++k) md << "|---";
  md << "|\n";
  auto row = [&](const std::string& name, const std::string& unit, auto get) {
    md << "| " << name << " | " << unit;
    for (const auto& c : cs) md << " | " << FormatNumber(get(c.report), 4);
    for (std::size_t k = 1; k < cs.size(); ++k) {
      const double a = get(cs[0].report), b = get(cs[k].report);
      char pct[32];
      std::snprintf(pct, sizeof pct, "%+.4g %%", 100.0 * (a - b) / std::abs(b));
      md << " | " << (b != 0.0 && std::isfinite(a) && std::isfinite(b) ? pct : "-");
    }
    md << " |\n";
  };
  row("objective (aggregated)", "-", [](const tuning::ValidationReport& r) { return r.objective; });
  for (int j = 0; j < tuning::kMetricCount; ++j)
    row(tuning::kMetrics[j].name, tuning::kMetrics[j].unit,
        [j](const tuning::ValidationReport& r) { return r.stats[j].mean; });
  row("worst tail max error", "m",
      [](const tuning::ValidationReport& r) { return r.stats[tuning::kTailMax].worst; });
  row("worst member's share of a limit", "-",
      [](const tuning::ValidationReport& r) { return r.worst_margin; });
  row("failing members", "-",
      [](const tuning::ValidationReport& r) { return static_cast<double>(r.failures); });
  row("diverged members", "-",
      [](const tuning::ValidationReport& r) { return static_cast<double>(r.diverged); });
  if (!cs.empty() && cs[0].report.long_members > 0) {
    const std::string at = " at " + FormatNumber(cs[0].report.long_duration, 4) + " s";
    const int growth = tuning::MetricIndex("gain_growth"), at_max = tuning::MetricIndex("gain_at_max");
    row("worst gain growth" + at, tuning::kMetrics[growth].unit,
        [=](const tuning::ValidationReport& r) { return r.long_stats[growth].worst; });
    row("worst share at K_max" + at, "-",
        [=](const tuning::ValidationReport& r) { return r.long_stats[at_max].worst; });
  }
  md << "\n";
  for (const auto& c : cs) {
    std::string reasons;
    for (const auto& [why, n] : c.report.failure_reasons)
      reasons += (reasons.empty() ? "" : ", ") + std::to_string(n) + " " + why;
    char line[400];
    std::snprintf(line, sizeof line,
                  "- %s (%s): %d of %d members fail (%d diverged%s%s); failure probability <= %.4g with "
                  "confidence %.4g.\n",
                  c.label.c_str(), c.source.c_str(), c.report.failures, c.report.members, c.report.diverged,
                  reasons.empty() ? "" : "; ", reasons.c_str(), c.report.failure_bound, 1.0 - c.report.beta);
    md << line;
  }
  return md.str();
}


/// "scenario[,key=value...]" or "FILE[,key=value...]": a baseline's gains
/// and controller keys changed on top of them.
Candidate ParseBaseline(const std::string& spec, const Scenario& sc, int index) {
  std::vector<std::string> parts;
  std::stringstream ss(spec);
  for (std::string p; std::getline(ss, p, ',');) parts.push_back(p);
  if (parts.empty() || parts[0].empty())
    throw InputError("--baseline: expected scenario or a gain file, then optional ,key=value (got '" + spec +
                     "')");
  Candidate c;
  c.label = "baseline " + std::to_string(index);
  Scenario s = sc;
  if (parts[0] == "scenario") {
    c.source = "the scenario's own gains";
  } else {
    c.source = parts[0];
    const auto gains = ReadGainsFile(parts[0]);
    // candidate=LAW picks one law of a `tune --controller auto` comparison.
    std::string law;
    for (std::size_t k = 1; k < parts.size(); ++k)
      if (parts[k].rfind("candidate=", 0) == 0) law = parts[k].substr(10);
    if (law.empty())
      gains.ApplyTo(s.controller);
    else
      ApplyCandidateGains(gains, law, "--baseline " + spec, s.controller);
  }
  Provenance prov;
  for (std::size_t k = 1; k < parts.size(); ++k) {
    if (parts[k].rfind("candidate=", 0) == 0) {
      c.source += ", " + parts[k];
      continue;
    }
    const std::string kv = parts[k].rfind("controller.", 0) == 0 ? parts[k] : "controller." + parts[k];
    ScenarioSchema().ApplyOverride(s, kv, "--baseline", prov);
    c.source += ", " + parts[k];
  }
  if (std::string m = s.controller.Validate(); !m.empty()) throw MakeInputError("--baseline " + spec, m);
  c.controller = s.controller;
  c.label +=
      " (" +
      (parts[0] == "scenario" ? std::string("scenario gains") : fs::path(parts[0]).filename().string()) +
      ", " + s.controller.type + ", " + ToString(s.controller.switching) + ")";
  return c;
}

}  // namespace

std::string BaselineFile(const std::string& spec) {
  const std::string head = spec.substr(0, spec.find(','));
  return head == "scenario" ? std::string() : head;
}

std::vector<OptionRow> CriteriaRows(std::string& objective, std::optional<double>& tail,
                                    std::optional<double>& torque, std::vector<std::string>& limits) {
  return {{"--objective", "objective spec (default: the one the gains were tuned with)", &objective},
          {"--tail-tolerance", "a member fails above this tail max error [m] (default: as recorded, else 0.01)",
           &tail, Number(0.0, 1e3, true)},
          {"--torque-limit", "a member fails above this peak torque [N m] (0 = none; default: as recorded)",
           &torque, Number(0.0, 1e9)},
          {"--limit", "METRIC=MAX (or METRIC=none): a member fails above it, e.g. chattering=2000 (repeatable)",
           &limits}};
}

std::vector<OptionRow> ValidateOptions::Rows() {
  std::vector<OptionRow> rows = ScenarioRows(request, false);
  std::vector<OptionRow> own = {
      {"--gains", "gain set to validate", &gains, Path(), true},
      {"--baseline",
       "a gain set scored on the same members: 'scenario' (the scenario's own gains) or a gain file, then optional "
       ",key=value controller changes, e.g. scenario,switching=sat, or ,candidate=LAW for one law of a tune "
       "--controller auto comparison (repeatable)",
       &baselines},
      EnsembleRow(&ensemble, "the fresh members drawn"),
      SeedRow(&seed, "of the members (not the tuning seed)", true),
      {"--corners", "add the 32 box corners", &corners}};
  const std::vector<OptionRow> criteria = CriteriaRows(objective, tail_tolerance, torque_limit, limits);
  own.insert(own.end(), criteria.begin(), criteria.end());
  const std::vector<OptionRow> rest = {
      {"--long-horizon",
       "also run the members this long [s] and fail them on windup there (0 = off; default: as recorded)",
       &long_horizon, Number(0.0, 1e5)},
      {"--long-members", "members of the long-horizon check (0 = all)", &long_members, Whole(0, kMaxMembers)},
      {"--beta", "confidence parameter of the failure bound, in (0, 1)", &beta, Number(0.0, 1.0, true)},
      ThreadsRow(&threads)};
  own.insert(own.end(), rest.begin(), rest.end());
  rows.insert(rows.end(), own.begin(), own.end());
  return rows;
}

Problem ValidateOptions::Validate() const {
  ValidateOptions copy = *this;
  if (Problem p = ValidateRows(copy.Rows())) return p;
  if (!(beta > 0.0 && beta < 1.0)) return Problem("--beta", "must be in (0, 1)");
  return {};
}

ValidateSummary ValidateJob(const ValidateOptions& options, const Hooks& hooks) {
  if (options.gains.empty()) throw InputError("--gains: a gain file is required");
  if (Problem p = options.Validate()) throw InputError(p.Text());
  const std::uint64_t seed = ToSeed(YAML::Node(options.seed));  // its row checked it
  ScenarioRequest request = options.request;
  request.gains_file = options.gains;
  const LoadedScenario loaded = LoadScenario(request);
  const Scenario& sc = loaded.scenario;
  const GainsFile file = ReadGainsFile(options.gains);
  const nlohmann::json& meta = file.document;
  if (meta.is_object() && meta.contains("seed") && meta.contains("scenario") && meta["scenario"] == sc.name &&
      meta["seed"].is_number_unsigned() && meta["seed"].get<std::uint64_t>() == seed)
    throw InputError("--seed: " + options.seed + " is the seed " + options.gains +
                     " was tuned on; held-out validation needs another seed");

  const tuning::ObjectiveSpec objective = ResolveObjective(file, options.objective);
  const tuning::FailureCriteria criteria =
      ResolveCriteria(loaded.recorded, options.gains, options.tail_tolerance, options.torque_limit, options.limits);
  tuning::LongHorizon long_horizon;
  // The recorded horizon, on every held-out member (the recorded member
  // count is the tuning's own check) unless --long-members.
  if (!loaded.recorded.is_null() && loaded.recorded.contains("long_horizon"))
    long_horizon.duration = loaded.recorded["long_horizon"].value("duration", 0.0);
  if (options.long_horizon) long_horizon.duration = *options.long_horizon;
  if (options.long_members)
    long_horizon.members = static_cast<int>(*options.long_members);
  if (std::string m = long_horizon.Validate(); !m.empty()) throw InputError("--" + m);

  std::vector<Candidate> candidates;
  Candidate tuned;
  tuned.label = "gains (" + sc.controller.type + ", " + ToString(sc.controller.switching) + ")";
  tuned.source = options.gains;
  tuned.controller = sc.controller;
  candidates.push_back(tuned);
  // The baselines' own gains over the scenario's: with recorded conditions,
  // the scenario is the one the gains were tuned on.
  Scenario base_scenario = sc;
  if (!loaded.recorded.is_null()) {
    Provenance prov;
    Scenario recorded;
    ScenarioSchema().ApplyDocument(recorded, YAML::Load(loaded.recorded["scenario"].dump()), options.gains,
                                   prov);
    base_scenario.controller = recorded.controller;
  } else {
    Scenario plain = LoadScenario([&] {
                       ScenarioRequest r = options.request;
                       r.gains_file.clear();
                       return r;
                     }())
                         .scenario;
    base_scenario.controller = plain.controller;
  }
  for (std::size_t k = 0; k < options.baselines.size(); ++k)
    candidates.push_back(ParseBaseline(options.baselines[k], base_scenario, static_cast<int>(k) + 1));

  // Every input is checked: now tell what the run will use.
  std::string size_note;
  {
    const double sets = static_cast<double>(candidates.size());
    const double runs = static_cast<double>(options.ensemble);
    const double longs = !long_horizon.Enabled() ? 0.0
                         : long_horizon.members > 0 ? std::min(runs, static_cast<double>(long_horizon.members))
                                                    : runs;
    const double per_second = StepsPerRun(sc) / sc.simulation.duration;
    size_note = CheckJobSize({"--ensemble", (runs + longs) * sets,
                              sets * (runs * sc.simulation.duration + longs * long_horizon.duration) * per_second,
                              StepsPerCoreSecond(sc)});
  }
  for (const std::string& n : loaded.notes) hooks.Note(n);
  if (!size_note.empty()) hooks.Note(size_note);
  EnsembleSpec spec = sc.ensemble;
  spec.size = static_cast<int>(options.ensemble);
  spec.seed = seed;
  spec.corners = options.corners;
  const std::vector<EnsembleMember> members = DrawEnsemble(sc.plant, spec);
  const std::size_t long_members =
      long_horizon.Enabled() ? (long_horizon.members > 0 ? std::min(members.size(), std::size_t(long_horizon.members))
                                                         : members.size())
                             : 0;
  const std::size_t per_set = members.size() + long_members;
  Meter meter(hooks, "validate", "member runs", static_cast<long long>(per_set * candidates.size()));
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    auto& c = candidates[k];
    Scenario s = sc;
    s.controller = c.controller;
    if (std::string m = s.controller.Validate(); !m.empty()) throw MakeInputError(c.source, m);
    const std::string which = k == 0 ? std::string("gains") : "baseline " + std::to_string(k);
    c.report = tuning::ValidateController(
        s, members, objective, criteria, static_cast<int>(options.threads), options.beta, long_horizon,
        meter.Wanted() ? std::function<void(std::size_t)>([&meter, k, per_set, which](std::size_t done) {
          meter.Set(static_cast<long long>(k * per_set + done), which);
        })
                      : std::function<void(std::size_t)>(),
        hooks.Context());
  }
  meter.Finish(std::to_string(candidates.size()) + " gain set" + (candidates.size() == 1 ? "" : "s") + " on " +
               std::to_string(members.size()) + " members in " + FormatNumber("%.2f", meter.Elapsed()) + " s");

  ValidateSummary s;
  s.loaded = loaded;
  s.gains = options.gains;
  s.seed = options.seed;
  s.candidates = std::move(candidates);
  s.members = members;
  s.spec = spec;
  s.objective = objective;
  s.criteria = criteria;
  s.long_horizon = long_horizon;
  s.conditions = DescribeConditions(sc);
  return s;
}

nlohmann::json ValidateSummary::Document() const {
  nlohmann::json j;
  j["scenario"] = loaded.scenario.name;
  j["scenario_source"] = loaded.source;
  j["conditions"] = conditions;
  j["notes"] = loaded.notes;
  j["ensemble"] = EnsembleToJson(spec);
  j["ensemble"]["members"] = members.size();
  j["criteria"] = {
      {"limits", CriteriaToJson(criteria)},
      {"failure", criteria.Text()},
      {"long_horizon", {{"duration", long_horizon.duration}, {"members", long_horizon.members}}}};
  j["gains"] = ReportToJson(candidates[0], objective);
  j["baselines"] = nlohmann::json::array();
  for (std::size_t k = 1; k < candidates.size(); ++k)
    j["baselines"].push_back(ReportToJson(candidates[k], objective));
  if (candidates.size() > 1) {
    j["baseline"] = j["baselines"][0];
    nlohmann::json change;
    for (int k = 0; k < tuning::kMetricCount; ++k) {
      const double a = candidates[0].report.stats[k].mean, b = candidates[1].report.stats[k].mean;
      change[tuning::kMetrics[k].name] = b != 0.0 && std::isfinite(a) && std::isfinite(b)
                                             ? nlohmann::json((a - b) / std::abs(b))
                                             : nlohmann::json();
    }
    j["relative_change_of_mean"] = change;
    j["objective_change"] = (candidates[0].report.objective - candidates[1].report.objective) /
                            std::abs(candidates[1].report.objective);
  }
  return j;
}

std::string ValidateSummary::Markdown() const {
  return app::Markdown(candidates, conditions, members.size(), seed, criteria);
}

std::string ValidateSummary::Text() const {
  std::ostringstream os;
  os << "validated " << gains << " on " << members.size() << " fresh members of " << loaded.scenario.name
     << " (seed " << seed << ")\n  conditions: " << conditions << "\n  failure: " << criteria.Text() << "\n"
     << Table(candidates);
  return os.str();
}

}  // namespace asmc::app
