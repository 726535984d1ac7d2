/// `asmc validate`: scores a gain set on fresh ensemble members and states
/// the failure probability bound; optionally a baseline on the same members.

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include "cli/commands.h"
#include "cli/errors.h"
#include "cli/file_io.h"
#include "cli/gains_io.h"
#include "cli/run_output.h"
#include "cli/tune_config.h"
#include "tuning/validation.h"

namespace asmc::app {
namespace {

struct Candidate {
  std::string label;
  std::string source;
  ControllerConfig controller;
  tuning::ValidationReport report;
};

/// The gain file as JSON, when it is one (for the tuning seed and objective).
nlohmann::json ReadJsonOrNull(const std::string& path) {
  try {
    return nlohmann::json::parse(ReadTextFile(path, "gain file"));
  } catch (const nlohmann::json::exception&) {
    return nullptr;
  }
}

nlohmann::json StatsToJson(const tuning::Stats& s) {
  return {{"mean", s.mean}, {"median", s.median}, {"p90", s.p90}, {"worst", s.worst}};
}

nlohmann::json ReportToJson(const Candidate& c, const tuning::ObjectiveSpec& spec) {
  const auto& r = c.report;
  nlohmann::json metrics;
  for (int j = 0; j < tuning::kMetricCount; ++j) {
    metrics[tuning::kMetricNames[j]] = StatsToJson(r.stats[j]);
    metrics[tuning::kMetricNames[j]]["unit"] = tuning::kMetricUnits[j];
  }
  char statement[256];
  std::snprintf(statement, sizeof statement,
                "with %d independent members and %d failures, the failure probability is at most %.4g with "
                "confidence %.4g",
                r.members, r.failures, r.failure_bound, 1.0 - r.beta);
  return {
      {"label", c.label},
      {"gains", c.source},
      {"controller", GainsToJson(GainsOf(c.controller))},
      {"members", r.members},
      {"failures", r.failures},
      {"diverged", r.diverged},
      {"failure_share", r.failure_share},
      {"beta", r.beta},
      {"failure_probability_bound", r.failure_bound},
      {"statement", statement},
      {"objective", {{"spec", spec.Text()}, {"value", r.objective}, {"member_cost", StatsToJson(r.cost)}}},
      {"metrics", metrics}};
}

std::string Fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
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
      std::snprintf(line, sizeof line, " | %10s %10s %10s %10s", Fmt(s.mean).c_str(), Fmt(s.median).c_str(),
                    Fmt(s.p90).c_str(), Fmt(s.worst).c_str());
      os << line;
    }
    os << "\n";
  };
  row("objective per member", [](const tuning::ValidationReport& r) { return r.cost; });
  for (int j = 0; j < tuning::kMetricCount; ++j)
    row(std::string(tuning::kMetricNames[j]) + " [" + tuning::kMetricUnits[j] + "]",
        [j](const tuning::ValidationReport& r) { return r.stats[j]; });
  for (const auto& c : cs) {
    std::snprintf(
        line, sizeof line,
        "%s: objective %.5g; %d of %d members fail (%.1f %%, %d diverged); failure probability <= %.4g "
        "with confidence %.4g\n",
        c.label.c_str(), c.report.objective, c.report.failures, c.report.members,
        100.0 * c.report.failure_share, c.report.diverged, c.report.failure_bound, 1.0 - c.report.beta);
    os << line;
  }
  return os.str();
}

/// Markdown comparison of the gain set (and baseline) for results tables.
std::string Markdown(const std::vector<Candidate>& cs, const std::string& scenario, std::size_t members,
                     long long seed) {
  std::ostringstream md;
  md << "Held-out validation on " << members << " members of `" << scenario << "` (seed " << seed << "):\n\n";
  md << "| metric (ensemble mean) | unit";
  for (const auto& c : cs) md << " | " << c.label;
  if (cs.size() > 1) md << " | change";
  md << " |\n|---|---";
  for (std::size_t k = 0; k < cs.size() + (cs.size() > 1 ? 1 : 0); ++k) md << "|---";
  md << "|\n";
  auto row = [&](const std::string& name, const std::string& unit, double a, double b, bool has_b) {
    md << "| " << name << " | " << unit << " | " << Fmt(a);
    if (has_b) {
      md << " | " << Fmt(b) << " | ";
      if (b != 0.0) {
        char pct[32];
        std::snprintf(pct, sizeof pct, "%+.4g %%", 100.0 * (a - b) / std::abs(b));
        md << pct;
      } else {
        md << "-";
      }
    }
    md << " |\n";
  };
  const bool two = cs.size() > 1;
  row("objective (aggregated)", "-", cs[0].report.objective, two ? cs[1].report.objective : 0, two);
  for (int j = 0; j < tuning::kMetricCount; ++j)
    row(tuning::kMetricNames[j], tuning::kMetricUnits[j], cs[0].report.stats[j].mean,
        two ? cs[1].report.stats[j].mean : 0, two);
  row("worst tail max error", "m", cs[0].report.stats[static_cast<int>(tuning::Metric::kTailMax)].worst,
      two ? cs[1].report.stats[static_cast<int>(tuning::Metric::kTailMax)].worst : 0, two);
  md << "\n";
  for (const auto& c : cs) {
    char line[300];
    std::snprintf(
        line, sizeof line,
        "- %s (%s): %d of %d members fail (%d diverged); failure probability <= %.4g with confidence %.4g.\n",
        c.label.c_str(), c.source.c_str(), c.report.failures, c.report.members, c.report.diverged,
        c.report.failure_bound, 1.0 - c.report.beta);
    md << line;
  }
  return md.str();
}

}  // namespace

int RunValidate(const ValidateArgs& args) {
  if (args.gains.empty()) throw InputError("--gains: a gain file is required");
  if (args.ensemble < 1)
    throw InputError("--ensemble: must be at least 1 member (got " + std::to_string(args.ensemble) + ")");
  if (args.seed < 0)
    throw InputError("--seed: a held-out seed (a whole number >= 0, not the tuning seed) is required");
  if (!(args.beta > 0.0 && args.beta < 1.0)) throw InputError("--beta: must be in (0, 1)");
  tuning::FailureCriteria criteria;
  criteria.tail_tolerance = args.tail_tolerance;
  if (args.torque_limit > 0.0) criteria.torque_limit = args.torque_limit;
  if (args.torque_limit < 0.0) throw InputError("--torque-limit: must be > 0 (or 0 for none)");
  if (std::string m = criteria.Validate(); !m.empty()) throw InputError("--" + m);

  const LoadedScenario loaded = LoadScenario(args.request);
  const Scenario& sc = loaded.scenario;

  const GainSet gains = ReadGains(args.gains);
  const nlohmann::json meta = ReadJsonOrNull(args.gains);
  if (meta.is_object() && meta.contains("seed") && meta.contains("scenario") && meta["scenario"] == sc.name &&
      meta["seed"].is_number_unsigned() &&
      meta["seed"].get<unsigned long long>() == static_cast<unsigned long long>(args.seed))
    throw InputError("--seed: " + std::to_string(args.seed) + " is the seed " + args.gains +
                     " was tuned on; held-out validation needs another seed");

  tuning::ObjectiveSpec objective;
  if (!args.objective.empty()) {
    try {
      objective = tuning::ParseObjectiveSpec(args.objective);
    } catch (const std::invalid_argument& e) {
      throw InputError(std::string("--objective: ") + e.what());
    }
  } else if (meta.is_object() && meta.contains("objective") && meta["objective"].contains("spec")) {
    objective = tuning::ParseObjectiveSpec(meta["objective"]["spec"].get<std::string>());
  }

  std::vector<Candidate> candidates;
  Candidate tuned;
  tuned.label = "gains";
  tuned.source = args.gains;
  tuned.controller = sc.controller;
  ApplyGains(gains, tuned.controller);
  if (meta.is_object() && meta.contains("controller_type"))
    ParseControllerType(meta["controller_type"].get<std::string>(), &tuned.controller.type);
  candidates.push_back(tuned);
  if (!args.baseline.empty()) {
    Candidate base;
    base.label = "baseline";
    base.controller = sc.controller;
    if (args.baseline == "scenario") {
      base.source = "scenario " + sc.name + " (its own gains)";
    } else {
      base.source = args.baseline;
      ApplyGains(ReadGains(args.baseline), base.controller);
    }
    candidates.push_back(base);
  }

  EnsembleSpec spec = sc.ensemble;
  spec.size = args.ensemble;
  spec.seed = static_cast<std::uint64_t>(args.seed);
  spec.corners = args.corners;
  const std::vector<EnsembleMember> members = DrawEnsemble(sc.plant, spec);
  for (auto& c : candidates) {
    Scenario s = sc;
    s.controller = c.controller;
    if (std::string m = s.controller.Validate(); !m.empty()) throw MakeInputError(c.source, m);
    c.report = tuning::ValidateController(s, members, objective, criteria, args.threads, args.beta);
  }

  nlohmann::json j;
  j["scenario"] = sc.name;
  j["scenario_source"] = loaded.source;
  j["ensemble"] = EnsembleToJson(spec);
  j["ensemble"]["members"] = members.size();
  j["criteria"] = {
      {"tail_max_error_tolerance_m", criteria.tail_tolerance},
      {"torque_limit_Nm",
       std::isfinite(criteria.torque_limit) ? nlohmann::json(criteria.torque_limit) : nlohmann::json("none")},
      {"failure", "diverged, or tail max error above the tolerance, or peak torque above the limit"}};
  j["gains"] = ReportToJson(candidates[0], objective);
  if (candidates.size() > 1) {
    j["baseline"] = ReportToJson(candidates[1], objective);
    nlohmann::json change;
    for (int k = 0; k < tuning::kMetricCount; ++k) {
      const double a = candidates[0].report.stats[k].mean, b = candidates[1].report.stats[k].mean;
      change[tuning::kMetricNames[k]] =
          b != 0.0 ? nlohmann::json((a - b) / std::abs(b)) : nlohmann::json(nullptr);
    }
    j["relative_change_of_mean"] = change;
    j["objective_change"] = (candidates[0].report.objective - candidates[1].report.objective) /
                            std::abs(candidates[1].report.objective);
  }
  if (!args.out.empty()) WriteJson(args.out, j);
  if (!args.markdown.empty())
    WriteTextAtomically(args.markdown, Markdown(candidates, sc.name, members.size(), args.seed));
  if (!args.quiet) {
    std::cout << "validated " << args.gains << " on " << members.size() << " fresh members of " << sc.name
              << " (seed " << args.seed << ")\n"
              << Table(candidates);
    if (!args.out.empty()) std::cout << "report written to " << args.out << "\n";
  }
  return kExitOk;
}

}  // namespace asmc::app
