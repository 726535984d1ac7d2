#include "tuning/tuner.h"

#include <chrono>
#include <cstdio>
#include <sstream>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "core/stop.h"
#include "core/format.h"
#include "core/plant_registry.h"

namespace asmc::tuning {

Problem TuneOptions::Validate() const {
  if (Problem m = space.Validate()) return m;
  if (Problem m = objective.Validate()) return m;
  if (Problem m = search.Validate()) return m.In("search");
  if (members < 0 || members > 10000000 || (members == 0 && !corners))
    return {"ensemble.size",
            "must be a whole number in [1, 10000000] (0 with corners) (got " + std::to_string(members) + ")"};
  if (Problem m = long_horizon.Validate()) return m;
  if (threads < 0) return {"threads", "must be >= 0 (0 = all cores)"};
  return {};
}

double TuneSummary::EvaluationsPerSecond() const {
  const int fresh = search.evaluations - search.replayed;
  return fresh_time_s > 0.0 ? fresh / fresh_time_s : 0.0;
}

double TuneSummary::StepsPerSecond() const {
  return fresh_time_s > 0.0 ? static_cast<double>(simulated_steps) / fresh_time_s : 0.0;
}

namespace {

double PlantParameterValue(const PlatformParams& p, const std::string& name) {
  int wheel = 0;
  const PlantParameter* entry = FindPlantParameter(name, &wheel);
  return entry ? entry->get(p, wheel) : 0.0;
}

}  // namespace

std::string TuneSummary::Report() const {
  std::ostringstream os;
  char line[256];
  const std::string start = complete ? FormatNumber("start %.6g", start_score.penalised) : "start not evaluated";
  std::snprintf(line, sizeof line, "  best cost:    %.6g (%s), %d evaluations (%d replayed), %s\n",
                best_score.penalised, start.c_str(), search.evaluations, search.replayed,
                search.stop_reason.c_str());
  os << line;
  std::snprintf(line, sizeof line,
                "  speed:        %.1f evaluations/s, %.3g simulated steps/s (%d members each)\n",
                EvaluationsPerSecond(), StepsPerSecond(), members);
  os << line;
  os << "  tuned set (" << best.type << ", " << ToString(best.switching) << " switching):\n";
  for (const VariableReport& v : variables) {
    std::snprintf(line, sizeof line, "    %-8s %10.4g %-6s", v.name.c_str(), v.value, v.unit.c_str());
    os << line;
    if (v.fixed) {
      os << "  fixed\n";
      continue;
    }
    std::snprintf(line, sizeof line, "  in [%.4g, %.4g]%s\n", v.lo, v.hi,
                  v.at_bound < 0 ? "  AT LOWER BOUND" : (v.at_bound > 0 ? "  AT UPPER BOUND" : ""));
    os << line;
  }
  for (const std::string& f : findings) os << "  note: " << f << "\n";
  return os.str();
}

std::vector<std::string> TuningFindings(const TuneSummary& s, const Scenario& scenario,
                                        const ObjectiveSpec& objective) {
  std::vector<std::string> out;
  for (const VariableReport& v : s.variables) {
    if (v.fixed || v.at_bound == 0 || !v.order_high.empty()) continue;
    out.push_back(v.name + " = " + FormatNumber("%.4g", v.value) + " " + v.unit + " sits at its " +
                  (v.at_bound < 0 ? "lower" : "upper") + " bound (" + FormatNumber("%.4g", v.at_bound < 0 ? v.lo : v.hi) +
                  "): the optimum may lie beyond it; widen the range or state why not");
  }
  const ControllerConfig& c = s.best;
  const bool adapts = VisitLaw(c.Active(), [](const auto& law) { return law.Adapts(); });
  if (adapts) {
    const LawVariant law = c.Active();
    for (int i = 0; i < 2; ++i) {
      const double floor = VisitLaw(law, [i](const auto& l) { return l.GainFloor(i); });
      const double ceiling = VisitLaw(law, [i](const auto& l) { return l.GainCeiling(i); });
      const double range = std::max(1e-12, ceiling - floor);
      // Measured: how far the gain moved over the run on any member.
      double moved = 0.0;
      for (const RunMetrics& m : s.best_runs) moved = std::max(moved, m.k_highest[i] - m.k_lowest[i]);
      if (!s.best_runs.empty() && moved < 0.01 * range)
        out.push_back("channel " + std::to_string(i + 1) + ": adaptation is effectively off: k moved by at most " +
                      FormatNumber("%.3g", moved) + " m/s^2 on any member, under 1 % of its range [" + FormatNumber("%.4g", floor) +
                      ", " + FormatNumber("%.4g", ceiling) + "]");
    }
  }
  // A parameter placed between two others that sits at one of them.
  for (const VariableReport& v : s.variables) {
    if (v.fixed || v.order_high.empty() || v.at_bound == 0) continue;
    out.push_back(v.name + " = " + FormatNumber("%.4g", v.value) + " " + v.unit + " sits at " +
                  (v.at_bound > 0 ? v.order_high : v.order_low) + (v.at_bound > 0 ? " (its upper end)" : " (its lower end)") +
                  (v.at_bound > 0 && adapts ? ": the gain can only fall from there" : ""));
  }
  // The peak torque and when it happens.
  double peak = 0.0, peak_t = 0.0;
  for (const RunMetrics& m : s.best_runs)
    if (m.torque_peak > peak) peak = m.torque_peak, peak_t = m.torque_peak_time;
  if (!s.best_runs.empty() && peak_t <= 0.05) {
    const ReferencePoint r0 = MakeTrajectory(scenario.trajectory)->Eval(0.0);
    const double e0 = std::hypot(scenario.initial.x + scenario.nominal.d * std::cos(scenario.initial.phi) - r0.p[0],
                                 scenario.initial.y + scenario.nominal.d * std::sin(scenario.initial.phi) - r0.p[1]);
    out.push_back("the peak torque (" + FormatNumber("%.4g", peak) + " N m, worst member) comes at t = " +
                  FormatNumber("%.3g", peak_t) + " s: it is set by the initial error (|e(0)| = " + FormatNumber("%.3g", e0) +
                  " m, scaled by lambda and the gains), not by tracking; a torque limit, a smaller lambda or a "
                  "start on the path lowers it");
  }
  // Boundary-layer slope.
  if (c.switching != Switching::kSign && !s.best_runs.empty()) {
    double slope = 0.0;
    for (const RunMetrics& m : s.best_runs) slope = std::max(slope, m.layer_slope);
    // s(n+1) = s(n) - g s(n-d) is stable for g < 2 sin(pi / (2 (2d + 1)))
    // and free of oscillation for g <= d^d / (d + 1)^(d + 1): 2 and 1
    // without a delay, 1 and 0.25 with one sample.
    const int d = scenario.simulation.delay;
    const double limit = 2.0 * std::sin(std::numbers::pi / (2.0 * (2.0 * d + 1.0)));
    const double monotone = std::pow(static_cast<double>(d), d) / std::pow(d + 1.0, d + 1.0);
    out.push_back("discrete-time boundary-layer slope k Ts rho / w: up to " + FormatNumber("%.3g", slope) +
                  " over the members (stable below " + FormatNumber("%.3g", limit) +
                  (d > 0 ? " with the " + std::to_string(d) + "-sample delay" : std::string()) +
                  ", oscillation-free below " + FormatNumber("%.3g", monotone) + ")");
  }
  // Windup at the long horizon, or over the tail of the tuning horizon: a
  // gain at K_max for more than 5 % of the run, or one that would reach it
  // within that horizon again at the tail's pace.
  const std::vector<RunMetrics>& runs = s.long_runs.empty() ? s.best_runs : s.long_runs;
  if (!runs.empty() && adapts) {
    double rate = 0.0, at_max = 0.0, growth = 0.0;
    for (const RunMetrics& m : runs) {
      rate = std::max(rate, m.windup_rate);
      growth = std::max(growth, m.gain_growth);
      at_max = std::max({at_max, m.gain_at_max[0], m.gain_at_max[1]});
    }
    const double horizon = s.long_runs.empty() ? scenario.simulation.duration : s.long_duration;
    const std::string where = s.long_runs.empty() ? "over the tuning horizon"
                                                  : "at the long horizon (" + FormatNumber("%.0f", s.long_duration) + " s)";
    if (at_max > 0.05 || rate * horizon > 1.0)
      out.push_back("gain windup " + where + ": k sits at K_max up to " + FormatNumber("%.1f", 100.0 * at_max) +
                    " % of the time" +
                    (rate > 0.0 ? ", and a rising gain would reach it in " + FormatNumber("%.3g", 1.0 / rate) + " s" : "") +
                    " (an epsilon below the noise floor of |s| lets the gain only grow)");
    else
      out.push_back("no gain windup " + where + ": k at K_max at most " + FormatNumber("%.1f", 100.0 * at_max) +
                    " % of the time; the fastest rise (" + FormatNumber("%.3g", growth) + " m/s^2 per s) would take " +
                    (rate > 0.0 ? FormatNumber("%.3g", 1.0 / rate) + " s" : std::string("forever")) + " to reach K_max");
  }
  if (!s.best_runs.empty())
    for (const std::string& b : BrokenBounds(s.best_score, objective))
      out.push_back("the tuned set breaks a bound it was tuned under: " + b);
  if (!s.best_runs.empty() && (objective.criteria.Text() != "diverged" || s.best_score.failures > 0)) {
    out.push_back(std::to_string(s.best_score.failures) + " of " + std::to_string(s.members) +
                  " tuning members fail (" + objective.criteria.Text() + ")" +
                  (s.long_runs.empty() ? ""
                                       : "; at the long horizon " + std::to_string(s.long_failures) + " of " +
                                             std::to_string(s.long_runs.size())));
  }
  return out;
}

Tuner::Tuner(const Scenario& scenario, const TuneOptions& options, std::vector<EnsembleMember> extra)
    : scenario_(scenario), options_(options), map_(options.space) {
  if (std::string m = scenario.Validate(); !m.empty()) throw std::invalid_argument(m);
  if (std::string m = options.Validate(); !m.empty()) throw std::invalid_argument(m);
  members_ = DrawEnsemble(scenario.plant, TuningEnsemble(scenario, options));
  for (EnsembleMember& m : extra) {
    if (std::string msg = m.plant.Validate(); !msg.empty()) throw std::invalid_argument("extra member: " + msg);
    members_.push_back(std::move(m));
  }
}

EnsembleSpec Tuner::TuningEnsemble(const Scenario& scenario, const TuneOptions& options) {
  EnsembleSpec spec = scenario.ensemble;
  spec.size = options.members;
  spec.seed = options.search.seed;
  spec.corners = options.corners;
  return spec;
}

std::vector<double> Tuner::StartPoint() const { return start_.empty() ? map_.Encode(scenario_.controller) : start_; }

RunContext Tuner::Evaluations() const {
  RunContext c = context;
  if (c.stop == nullptr) c.stop = stop_flag;
  return c;
}

std::vector<RunMetrics> Tuner::RunsOf(const ControllerConfig& controller, double duration) const {
  Scenario sc = scenario_;
  sc.controller = controller;
  if (duration > 0.0) sc.simulation.duration = duration;
  std::vector<RunMetrics> runs = EvaluateEnsemble(sc, members_, options_.threads, nullptr, Evaluations());
  long long steps = 0;
  for (const RunMetrics& r : runs) steps += r.steps;
  steps_ += steps;
  return runs;
}

Score Tuner::ScoreOf(const std::vector<double>& x) const {
  return ScoreEnsemble(options_.objective, RunsOf(map_.Decode(x, scenario_.controller)));
}

TuneSummary Tuner::Run(const std::vector<EvalRecord>& replay, double time_offset) {
  TuneSummary summary;
  summary.variable_names = map_.names();
  summary.members = static_cast<int>(members_.size());
  steps_ = 0;
  double fresh_time = 0.0;
  Search search(map_.lower(), map_.upper(), StartPoint(), options_.objective.ConstraintCount(),
                options_.search);
  search.on_evaluation = on_evaluation;
  search.stop_flag = stop_flag;
  search.seeds = seeds_;
  // The best evaluation this process made, with its runs: what a stopped
  // search reports without evaluating again.
  std::vector<double> kept_x;
  std::vector<RunMetrics> kept_runs;
  Score kept_score;
  summary.search = search.Run(
      [&](const std::vector<double>& x) {
        const auto t0 = std::chrono::steady_clock::now();
        std::vector<RunMetrics> runs = RunsOf(map_.Decode(x, scenario_.controller));
        const Score s = ScoreEnsemble(options_.objective, runs);
        fresh_time += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (kept_x.empty() || s.penalised < kept_score.penalised) {
          kept_x = x;
          kept_runs = std::move(runs);
          kept_score = s;
        }
        return Evaluation{s.cost, s.penalised, s.constraints};
      },
      replay, time_offset);
  summary.simulated_steps = steps_;
  summary.fresh_time_s = fresh_time;
  summary.best = map_.Decode(summary.search.best_x, scenario_.controller);
  summary.variables = map_.Report(summary.best);
  // A stop request (during the search, or while the tuned set is run
  // again): report at once, from what the search has.
  auto stopped = [&] {
    summary.complete = false;
    summary.start_score = Score{};
    summary.long_runs.clear();
    summary.long_failures = 0;
    if (kept_x == summary.search.best_x) {
      summary.best_runs = std::move(kept_runs);
      summary.best_score = kept_score;
    } else {  // the best is a replayed evaluation: its value only
      summary.best_runs.clear();
      summary.best_score = Score{};
      summary.best_score.cost = summary.search.best.cost;
      summary.best_score.penalised = summary.search.best.penalised;
      summary.best_score.constraints = summary.search.best.constraints;
    }
    summary.findings = TuningFindings(summary, scenario_, options_.objective);
    summary.findings.push_back(
        "the job was stopped: the start point and the long horizon were not evaluated" +
        std::string(summary.best_runs.empty() ? ", nor the tuned set's runs (its value is the recorded one)" : "") +
        "; resume from the checkpoint to complete them, or validate the gains");
    return summary;
  };
  if (summary.search.interrupted) return stopped();
  try {
    summary.best_runs = RunsOf(summary.best);
    summary.best_score = ScoreEnsemble(options_.objective, summary.best_runs);
    summary.start_score = ScoreOf(StartPoint());
    if (options_.long_horizon.Enabled()) {
      Scenario sc = scenario_;
      sc.simulation.duration = options_.long_horizon.duration;
      sc.controller = summary.best;
      const std::size_t n = options_.long_horizon.members > 0
                                ? std::min(members_.size(), static_cast<std::size_t>(options_.long_horizon.members))
                                : members_.size();
      summary.long_runs = EvaluateEnsemble(
          sc, std::vector<EnsembleMember>(members_.begin(), members_.begin() + static_cast<std::ptrdiff_t>(n)),
          options_.threads, nullptr, Evaluations());
      summary.long_duration = options_.long_horizon.duration;
      for (const RunMetrics& m : summary.long_runs) summary.long_failures += options_.objective.criteria.Fails(m);
    }
  } catch (const Stopped&) {
    summary.search.interrupted = true;
    summary.search.stop_reason = "interrupted";
    return stopped();
  }
  summary.findings = TuningFindings(summary, scenario_, options_.objective);
  if (std::string blame = RangeThatFails(summary); !blame.empty()) summary.findings.push_back(std::move(blame));
  return summary;
}

std::string Tuner::RangeThatFails(const TuneSummary& s) const {
  const GaussianUncertainty& g = scenario_.ensemble.gaussian;
  if (s.best_runs.empty() || s.best_score.failures == 0 || !g.Enabled()) return "";
  Scenario sc = scenario_;
  sc.controller = s.best;
  // The failures of the tuning members with the drawn parameters `which`
  // held at their estimates (a member the holding makes unphysical keeps
  // its own values).
  auto failures_holding = [&](const std::vector<std::size_t>& which) {
    std::vector<EnsembleMember> held = members_;
    for (EnsembleMember& m : held) {
      PlatformParams p = m.plant;
      for (std::size_t i : which) SetNamedParameter(p, g.names[i], g.mean[i]);
      if (p.Validate().empty()) m.plant = p;
    }
    int failures = 0;
    for (const RunMetrics& r : EvaluateEnsemble(sc, held, options_.threads, nullptr, Evaluations())) failures += options_.objective.criteria.Fails(r);
    return failures;
  };
  std::size_t best = g.names.size();
  int best_failures = s.best_score.failures;
  double lo = 0.0, hi = 0.0;
  for (std::size_t i = 0; i < g.names.size(); ++i) {
    const int failures = failures_holding({i});
    if (failures >= best_failures) continue;
    best = i, best_failures = failures, lo = hi = g.mean[i];
    for (const EnsembleMember& m : members_) {
      lo = std::min(lo, PlantParameterValue(m.plant, g.names[i]));
      hi = std::max(hi, PlantParameterValue(m.plant, g.names[i]));
    }
  }
  const std::string n = std::to_string(s.members);
  // No one range accounts for every failure: hold them all. Failures that
  // remain are the estimated robot's own, not its uncertainty's.
  std::string all;
  if (best_failures > 0) {
    std::vector<std::size_t> every(g.names.size());
    for (std::size_t i = 0; i < every.size(); ++i) every[i] = i;
    const int failures = failures_holding(every);
    all = failures == 0 ? "; with every drawn parameter held at its estimate it passes: the ranges together keep it "
                          "from passing; narrow them with data that excite them (asmc excite) or priors (identify "
                          "--prior)"
                        : "; with every drawn parameter held at its estimate it still fails " +
                              std::to_string(failures) + ": the estimated robot itself, not its uncertainty, "
                              "fails under these limits, this reference and this law";
  }
  if (best == g.names.size())
    return "the tuned set fails " + std::to_string(s.best_score.failures) + " of " + n + " members drawn from " +
           g.source + ", and holding any one drawn parameter at its estimate fails as many" + all;
  const std::string head = "the tuned set fails " + std::to_string(s.best_score.failures) + " of " + n +
                           " members drawn from " + g.source + "; with " + g.names[best] + " held at its estimate " +
                           FormatNumber("%.4g", g.mean[best]) + " (drawn over [" + FormatNumber("%.4g", lo) + ", " +
                           FormatNumber("%.4g", hi) + "]) it fails " + std::to_string(best_failures);
  if (best_failures > 0) return head + ", the fewest of any one parameter held" + all;
  return head + ": the range of " + g.names[best] +
         " is what keeps this gain set from passing; narrow it with data that excite it (asmc excite) or a prior "
         "(identify --prior)";
}

}  // namespace asmc::tuning
