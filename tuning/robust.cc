#include "tuning/robust.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "core/stop.h"
#include "core/format.h"

namespace asmc::tuning {
namespace {

/// Runs one tuning job of a sequence with the hooks.
TuneSummary RunJob(Tuner& tuner, int job, const JobHooks& hooks) {
  tuner.stop_flag = hooks.stop_flag;
  tuner.context = hooks.context;
  if (hooks.on_evaluation)
    tuner.on_evaluation = [&hooks, job](const EvalRecord& r, const SearchResult& s) { hooks.on_evaluation(job, r, s); };
  const std::vector<EvalRecord> none;
  const auto& replay = job < static_cast<int>(hooks.replay.size()) ? hooks.replay[job] : none;
  return tuner.Run(replay);
}

bool Stopped(const JobHooks& hooks) { return hooks.stop_flag && hooks.stop_flag->load(); }

}  // namespace

Problem AdversarialOptions::Validate() const {
  if (rounds < 1 || rounds > 100) return {"--adversarial", "rounds must be a whole number in [1, 100]"};
  if (!(std::isfinite(margin) && margin >= 0.0)) return {"adversarial.margin", "must be a number >= 0"};
  if (Problem m = stress.Validate()) return m.In("stress");
  return {};
}

AdversarialResult TuneAdversarially(const Scenario& scenario, const TuneOptions& options,
                                    const AdversarialOptions& adv, const JobHooks& hooks) {
  if (Problem m = adv.Validate()) throw std::invalid_argument(m.Text());
  StressOptions stress = adv.stress;
  stress.target = StressTarget::kObjective;  // comparable with the members' costs
  stress.threads = options.threads;
  AdversarialResult result;
  std::vector<double> start;
  double accepted_worst = std::numeric_limits<double>::infinity();
  for (int round = 0; round <= adv.rounds; ++round) {
    Tuner tuner(scenario, options, result.added);
    if (!start.empty()) tuner.SetStartPoint(start);
    AdversarialRound r;
    try {
      r.tune = RunJob(tuner, round, hooks);
    } catch (const asmc::Stopped&) {  // before the round's first evaluation ended
      if (result.rounds.empty()) throw;  // nothing to report
      result.stop_reason = "interrupted";
      break;
    }
    r.members_worst = r.tune.best_score.worst_cost;
    if (r.tune.search.interrupted) {  // stopped: no adversary for this round
      result.rounds.push_back(r);
      result.stop_reason = "interrupted";
      break;
    }
    Scenario sc = scenario;
    sc.controller = r.tune.best;
    Adversary adversary(sc, options.objective, stress);
    adversary.stop_flag = hooks.stop_flag;
    adversary.context = hooks.context;
    if (!result.added.empty()) adversary.SetStart(result.added.back());
    r.stress = adversary.Run();
    r.worst = std::max(r.stress.worst.cost, r.members_worst);
    r.accepted = r.worst <= accepted_worst && !r.tune.search.interrupted;
    if (hooks.on_progress)
      hooks.on_progress("round " + std::to_string(round) + ": " + std::to_string(tuner.members().size()) +
                        " members, objective " + FormatNumber(r.tune.best_score.penalised, 4) + ", worst member " +
                        FormatNumber(r.members_worst, 4) + ", adversary's worst " + FormatNumber(r.stress.worst.cost, 4) +
                        (r.accepted ? "" : " (not accepted: worse than round " + std::to_string(result.chosen) + ")"));
    result.rounds.push_back(r);
    if (!r.accepted) {
      result.stop_reason = r.tune.search.interrupted ? "interrupted"
                                                     : "round " + std::to_string(round) +
                                                           " made the worst case worse; the gains of round " +
                                                           std::to_string(result.chosen) + " are kept";
      break;
    }
    result.chosen = round;
    accepted_worst = r.worst;
    if (r.stress.worst.cost <= r.members_worst * (1.0 + adv.margin)) {
      result.stop_reason = "the adversary found nothing worse than the tuning members' worst by more than " +
                           FormatNumber(100.0 * adv.margin, 4) + " %";
      break;
    }
    if (round == adv.rounds) {
      result.stop_reason = "after " + std::to_string(adv.rounds) + " rounds";
      break;
    }
    if (Stopped(hooks)) {
      result.stop_reason = "interrupted";
      break;
    }
    EnsembleMember worst = r.stress.worst.member;
    worst.label = "adversary round " + std::to_string(round);
    result.added.push_back(worst);
    start = r.tune.search.best_x;
  }
  return result;
}

Problem ParetoOptions::Validate() const {
  if (a < 0 || a >= kMetricCount || b < 0 || b >= kMetricCount) return {"--pareto", "unknown metric"};
  if (a == b) return {"--pareto", "needs two different metrics"};
  if (points < 2 || points > 50) return {"--pareto-points", "must be a whole number in [2, 50]"};
  return {};
}

void FinishFront(ParetoResult& result, std::vector<ParetoPoint> points) {
  std::stable_sort(points.begin(), points.end(), [](const ParetoPoint& x, const ParetoPoint& y) { return x.b < y.b; });
  auto same = [](double x, double y) { return x == y || std::abs(x - y) <= 1e-12 * std::max(std::abs(x), std::abs(y)); };
  for (std::size_t i = 0; i < points.size(); ++i)
    for (std::size_t j = 0; j < i && points[i].repeats < 0; ++j)
      if (same(points[i].a, points[j].a) && same(points[i].b, points[j].b)) points[i].repeats = static_cast<int>(j);
  for (auto& p : points)
    for (const auto& q : points)
      if (&p != &q && q.a <= p.a && q.b <= p.b && (q.a < p.a || q.b < p.b)) p.dominated = true;
  // Knee: in coordinates normalised to the front's extent, the point
  // farthest from the line through its two ends.
  std::vector<int> front;
  for (int i = 0; i < static_cast<int>(points.size()); ++i)
    if (!points[static_cast<std::size_t>(i)].dominated && points[static_cast<std::size_t>(i)].repeats < 0) front.push_back(i);
  if (front.size() >= 3) {
    const ParetoPoint& lo = points[static_cast<std::size_t>(front.front())];
    const ParetoPoint& hi = points[static_cast<std::size_t>(front.back())];
    const double da = std::max(std::abs(hi.a - lo.a), 1e-300), db = std::max(std::abs(hi.b - lo.b), 1e-300);
    double best = -1.0;
    for (int i : front) {
      const ParetoPoint& p = points[static_cast<std::size_t>(i)];
      const double x = (p.b - lo.b) / db, y = (p.a - lo.a) / da;
      const double ex = (hi.b - lo.b) / db, ey = (hi.a - lo.a) / da;
      const double dist = std::abs(ex * y - ey * x) / std::hypot(ex, ey);
      if (dist > best) best = dist, result.knee = i;
    }
  } else if (!front.empty()) {
    result.knee = front.front();
  }
  result.points = std::move(points);
}

ParetoResult TradeOffFront(const Scenario& scenario, const TuneOptions& options, const ParetoOptions& pareto,
                           const JobHooks& hooks) {
  if (Problem m = pareto.Validate()) throw std::invalid_argument(m.Text());
  ParetoResult result;
  // One job: minimise `weight_on` alone (scaled by `scale`), optionally with
  // the aggregate of b bounded.
  std::vector<double> start;
  int job = 0;
  auto solve = [&](int weight_on, double scale, double level) {
    TuneOptions o = options;
    o.objective.weights.fill(0.0);
    o.objective.weights[weight_on] = 1.0 / scale;
    if (std::isfinite(level)) o.objective.limits.push_back({pareto.b, LimitOf::kAggregate, level});
    Tuner tuner(scenario, o);
    if (!start.empty()) tuner.SetStartPoint(start);
    ParetoPoint p;
    p.level = level;
    const int index = job++;  // the search's number, as the trace and the front file give it
    p.search = index;
    p.tune = RunJob(tuner, index, hooks);
    const auto& runs = p.tune.best_runs;
    std::vector<double> av, bv;
    for (const RunMetrics& m : runs) {
      av.push_back(m.diverged ? std::numeric_limits<double>::infinity() : MetricValue(m, pareto.a));
      bv.push_back(m.diverged ? std::numeric_limits<double>::infinity() : MetricValue(m, pareto.b));
    }
    // A stopped job whose best was replayed has no runs here: off the front.
    const double inf = std::numeric_limits<double>::infinity();
    p.a = runs.empty() ? inf : AggregateCosts(o.objective, av);
    p.b = runs.empty() ? inf : AggregateCosts(o.objective, bv);
    if (!runs.empty()) p.broken = BrokenBounds(p.tune.best_score, o.objective);
    start = p.tune.search.best_x;
    if (hooks.on_progress) {
      // Points are numbered by increasing b once the front is complete; while
      // it is built, each is named by its search and what it minimised.
      const std::string what = std::isfinite(level)
                                   ? std::string(kMetrics[pareto.b].name) + " <= " + FormatNumber(level, 4)
                                   : std::string("the ") + kMetrics[weight_on].name + " end";
      hooks.on_progress("front search " + std::to_string(index) + " (" + std::to_string(index + 1) + " of " +
                        std::to_string(pareto.points) + ", " + what + "): " + kMetrics[pareto.a].name + " " + FormatNumber(p.a, 4) + " " + kMetrics[pareto.a].unit +
                        ", " + kMetrics[pareto.b].name + " " + FormatNumber(p.b, 4) + " " + kMetrics[pareto.b].unit);
    }
    return p;
  };
  const double inf = std::numeric_limits<double>::infinity();
  // Scales from the start point, so each job's cost is of order one.
  Tuner probe(scenario, options);
  probe.stop_flag = hooks.stop_flag;
  probe.context = hooks.context;
  const Score s0 = probe.ScoreOf(probe.StartPoint());
  auto scale_of = [&](int metric) { return std::max(std::abs(s0.mean[metric]), 1e-12); };
  ParetoPoint end_a = solve(pareto.a, scale_of(pareto.a), inf);
  start.clear();
  std::vector<ParetoPoint> points = {end_a};
  if (Stopped(hooks)) {
    result.points = std::move(points);
    result.knee = 0;
    return result;
  }
  // A stop before a job's first evaluation ended leaves the points so far.
  // A defect in a later point keeps the points finished before it.
  ParetoPoint end_b;
  try {
    end_b = solve(pareto.b, scale_of(pareto.b), inf);
  } catch (const asmc::Stopped&) {
    result.points = std::move(points);
    result.knee = 0;
    return result;
  } catch (const InternalError& e) {
    result.points = std::move(points);
    result.knee = 0;
    result.defect = e.what();
    return result;
  }
  result.no_trade_off = !(end_a.b > end_b.b);
  if (!result.no_trade_off) {
    start = end_a.tune.search.best_x;
    for (int k = 1; k + 1 < pareto.points && !Stopped(hooks); ++k) {
      const double level = end_a.b + (end_b.b - end_a.b) * k / (pareto.points - 1);
      try {
        points.push_back(solve(pareto.a, scale_of(pareto.a), level));
      } catch (const asmc::Stopped&) {
        break;
      } catch (const InternalError& e) {
        result.defect = e.what();
        break;
      }
    }
  }
  points.push_back(end_b);
  FinishFront(result, std::move(points));
  return result;
}

}  // namespace asmc::tuning
