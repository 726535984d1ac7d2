#include "tuning/tuner.h"

#include <chrono>
#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace asmc::tuning {

std::string TuneOptions::Validate() const {
  if (std::string m = space.Validate(); !m.empty()) return m;
  if (std::string m = objective.Validate(); !m.empty()) return m;
  if (std::string m = search.Validate(); !m.empty()) return "search." + m;
  if (std::string m = ensemble.Validate(); !m.empty()) return "ensemble." + m;
  if (threads < 0) return "threads: must be >= 0 (0 = all cores)";
  return {};
}

double TuneSummary::EvaluationsPerSecond() const {
  const int fresh = search.evaluations - search.replayed;
  return fresh_time_s > 0.0 ? fresh / fresh_time_s : 0.0;
}

double TuneSummary::StepsPerSecond() const {
  return fresh_time_s > 0.0 ? static_cast<double>(simulated_steps) / fresh_time_s : 0.0;
}

std::string TuneSummary::Report() const {
  std::ostringstream os;
  char line[256];
  std::snprintf(line, sizeof line, "  best cost:    %.6g (start %.6g), %d evaluations (%d replayed), %s\n",
                best_score.penalised, start_score.penalised, search.evaluations, search.replayed,
                search.stop_reason.c_str());
  os << line;
  std::snprintf(line, sizeof line,
                "  speed:        %.1f evaluations/s, %.3g simulated steps/s (%d members each)\n",
                EvaluationsPerSecond(), StepsPerSecond(), members);
  os << line;
  std::snprintf(line, sizeof line,
                "  gains:        lambda [%.4g, %.4g], gamma [%.4g, %.4g], epsilon [%.4g, %.4g]\n"
                "                k_min [%.4g, %.4g], k_max [%.4g, %.4g], k_init [%.4g, %.4g], %s",
                best.lambda[0], best.lambda[1], best.gamma[0], best.gamma[1], best.epsilon[0],
                best.epsilon[1], best.k_min[0], best.k_min[1], best.k_max[0], best.k_max[1], best.k_init[0],
                best.k_init[1], ToString(best.switching));
  os << line;
  if (best.switching != Switching::kSign) {
    std::snprintf(line, sizeof line, " width %.4g", best.width);
    os << line;
  }
  os << "\n";
  return os.str();
}

Tuner::Tuner(const Scenario& scenario, const TuneOptions& options)
    : scenario_(scenario), options_(options), map_(options.space) {
  if (std::string m = scenario.Validate(); !m.empty()) throw std::invalid_argument(m);
  if (std::string m = options.Validate(); !m.empty()) throw std::invalid_argument(m);
  members_ = DrawEnsemble(scenario.plant, options.ensemble);
}

std::vector<double> Tuner::StartPoint() const { return map_.Encode(scenario_.controller); }

Score Tuner::ScoreOf(const std::vector<double>& x) const {
  Scenario sc = scenario_;
  sc.controller = map_.Decode(x, scenario_.controller);
  const std::vector<RunMetrics> runs = EvaluateEnsemble(sc, members_, options_.threads);
  long long steps = 0;
  for (const RunMetrics& r : runs) steps += r.steps;
  steps_ += steps;
  return ScoreEnsemble(options_.objective, runs);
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
  summary.search = search.Run(
      [&](const std::vector<double>& x) {
        const auto t0 = std::chrono::steady_clock::now();
        const Score s = ScoreOf(x);
        fresh_time += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        return Evaluation{s.cost, s.penalised, s.constraints};
      },
      replay, time_offset);
  summary.simulated_steps = steps_;
  summary.fresh_time_s = fresh_time;
  summary.best = map_.Decode(summary.search.best_x, scenario_.controller);
  summary.best_score = ScoreOf(summary.search.best_x);
  summary.start_score = ScoreOf(StartPoint());
  return summary;
}

}  // namespace asmc::tuning
