#include "tuning/search.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <nlopt.hpp>
#include <sstream>
#include <stdexcept>

#include "core/stop.h"
#include "core/ensemble.h"

namespace asmc::tuning {
namespace {

bool NeedsLocal(const std::string& n) {
  return n == "AUGLAG" || n == "AUGLAG_EQ" || n == "G_MLSL" || n == "G_MLSL_LDS" || n == "LN_AUGLAG" ||
         n == "LN_AUGLAG_EQ" || n == "GN_MLSL" || n == "GN_MLSL_LDS";
}

bool IsGlobal(const std::string& n) { return n.rfind("GN_", 0) == 0 || n.rfind("G_", 0) == 0; }

nlopt::algorithm ToNlopt(const std::string& name) {
  return static_cast<nlopt::algorithm>(nlopt_algorithm_from_string(name.c_str()));
}

/// Why an evaluation loop stopped early.
enum class Stop { kNone, kBudget, kTime, kInterrupt };

}  // namespace

std::vector<std::string> AlgorithmNames() {
  std::vector<std::string> names = {"default", "RANDOM"};
  for (int a = 0; a < NLOPT_NUM_ALGORITHMS; ++a) {
    const char* s = nlopt_algorithm_to_string(static_cast<nlopt_algorithm>(a));
    if (!s) continue;
    const std::string n = s;
    if (n.rfind("LD_", 0) == 0 || n.rfind("GD_", 0) == 0) continue;  // need gradients
    names.push_back(n);
  }
  return names;
}

std::string CheckAlgorithm(const std::string& name) {
  const auto names = AlgorithmNames();
  if (std::find(names.begin(), names.end(), name) != names.end()) return {};
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
  const bool gradient = name.rfind("LD_", 0) == 0 || name.rfind("GD_", 0) == 0;
  return "'" + name + "' is not " +
         (gradient ? "usable (it needs gradients, which a simulation does not give)" : "an algorithm") +
         "; valid: " + list;
}

bool TakesConstraints(const std::string& n) {
  return n == "GN_ISRES" || n == "LN_COBYLA" || n == "GN_ORIG_DIRECT" || n == "GN_ORIG_DIRECT_L" ||
         n == "GN_AGS" || n == "AUGLAG" || n == "LN_AUGLAG" || n == "AUGLAG_EQ" || n == "LN_AUGLAG_EQ";
}

Problem SearchOptions::Validate() const {
  std::ostringstream os;
  if (std::string m = CheckAlgorithm(algorithm); !m.empty()) return {"algorithm", m};
  if (std::string m = CheckAlgorithm(local_algorithm);
      !m.empty() || IsGlobal(local_algorithm) || local_algorithm == "default" || local_algorithm == "RANDOM")
    return {"local_algorithm",
            "must be a local derivative-free NLopt algorithm (LN_*), got '" + local_algorithm + "'"};
  if (budget < 1) {
    os << "must be at least 1 evaluation (got " << budget << ")";
    return {"budget", os.str()};
  }
  if (!(global_share > 0.0 && global_share <= 1.0)) {
    os << "must be in (0, 1] (got " << global_share << ")";
    return {"global_share", os.str()};
  }
  if (!(std::isfinite(max_time) && max_time >= 0.0)) {
    os << "must be a number of seconds >= 0 (got " << max_time << ")";
    return {"max_time", os.str()};
  }
  return {};
}

Search::Search(std::vector<double> lower, std::vector<double> upper, std::vector<double> x0,
               int constraint_count, SearchOptions options)
    : lower_(std::move(lower)),
      upper_(std::move(upper)),
      x0_(std::move(x0)),
      constraint_count_(constraint_count),
      options_(std::move(options)) {
  if (std::string m = options_.Validate(); !m.empty()) throw std::invalid_argument(m);
  if (lower_.empty()) throw std::invalid_argument("nothing to tune: every variable is fixed");
  if (lower_.size() != upper_.size() || x0_.size() != lower_.size())
    throw InternalError("Search: bounds and start point differ in size");
  for (std::size_t i = 0; i < lower_.size(); ++i) {
    if (!(lower_[i] <= upper_[i])) throw std::invalid_argument("lower bound above upper bound");
    x0_[i] = std::clamp(x0_[i], lower_[i], upper_[i]);
  }
}

namespace {

/// The stages of a run: "default" is a global CRS2 share then the local polish.
std::vector<std::pair<std::string, int>> Stages(const SearchOptions& o) {
  std::vector<std::pair<std::string, int>> stages;
  if (o.algorithm == "default") {
    const int global = std::max(1, static_cast<int>(std::floor(o.global_share * o.budget)));
    stages.emplace_back("GN_CRS2_LM", global);
    if (o.budget - global > 0) stages.emplace_back(o.local_algorithm, o.budget - global);
  } else {
    stages.emplace_back(o.algorithm, o.budget);
  }
  return stages;
}

std::string StopReason(Stop stop, const SearchResult& r, int budget) {
  switch (stop) {
    case Stop::kTime:
      return "wall-time budget spent";
    case Stop::kInterrupt:
      return "interrupted";
    case Stop::kNone:
    case Stop::kBudget:
      break;
  }
  return r.evaluations >= budget ? "evaluation budget spent" : "algorithms converged";
}

}  // namespace

/// One run of a Search: the evaluation gate (replay, budget, time,
/// interrupt, best), the cache NLopt's repeated calls at one x hit, and the
/// stages.
class Search::RunState {
 public:
  RunState(const Search& search, const EvaluateFn& evaluate, const std::vector<EvalRecord>& replay,
           double time_offset)
      : search_(search), evaluate_(evaluate), replay_(replay), time_offset_(time_offset),
        spot_checks_(SpotChecks(replay)) {}

  SearchResult Run() {
    const SearchOptions& o = search_.options_;
    const auto stages = Stages(o);
    nlopt::srand(o.seed);
    random_state_ = MixSeed(o.seed, 77);
    if (!search_.seeds.empty()) {
      // The seeds belong to the first stage, within its share of the budget.
      stage_ = 0;
      stage_cap_ = std::min(o.budget, stages.empty() ? o.budget : stages[0].second);
      try {
        for (std::vector<double> x : search_.seeds) {
          if (x.size() != search_.lower_.size()) throw InternalError("Search: a seed of the wrong size");
          for (std::size_t i = 0; i < x.size(); ++i) x[i] = std::clamp(x[i], search_.lower_[i], search_.upper_[i]);
          Evaluate(x);
        }
      } catch (const nlopt::forced_stop&) {
        if (failure_) std::rethrow_exception(failure_);
      }
      if (stop_ == Stop::kBudget) stop_ = Stop::kNone;
    }
    for (std::size_t si = 0; si < stages.size() && stop_ == Stop::kNone; ++si) {
      stage_ = static_cast<int>(si);
      result_.stage_algorithms.push_back(stages[si].first);
      stage_cap_ = std::min(o.budget, result_.evaluations + stages[si].second);
      cached_ = false;
      RunStage(stages[si].first, stages[si].second, si == 0);
      if (failure_) std::rethrow_exception(failure_);
      if (stop_ == Stop::kBudget) stop_ = Stop::kNone;  // a stage's share is spent; the next one goes on
    }
    // Stopped before its first evaluation completed: nothing to report.
    if (result_.best_index < 0 && stop_ == Stop::kInterrupt) throw Stopped();
    if (result_.best_index < 0) throw InternalError("Search: no evaluation was made");
    result_.stop_reason = StopReason(stop_, result_, o.budget);
    result_.interrupted = stop_ == Stop::kInterrupt;
    result_.wall_time_s = Elapsed() - time_offset_;
    return std::move(result_);
  }

 private:
  double Elapsed() const {
    return time_offset_ + std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

  [[noreturn]] void StopWith(Stop why) {
    stop_ = why;
    throw nlopt::forced_stop();
  }

  /// One call of the evaluation function; a stop request during it gives
  /// the evaluation up (it is not recorded) and stops the run.
  Evaluation EvaluateOnce(const std::vector<double>& x) {
    try {
      return evaluate_(x);
    } catch (const Stopped&) {
      StopWith(Stop::kInterrupt);
    }
  }

  /// The one place evaluations happen.
  const Evaluation& Evaluate(const std::vector<double>& x) {
    if (search_.stop_flag && search_.stop_flag->load()) StopWith(Stop::kInterrupt);
    if (result_.evaluations >= stage_cap_) StopWith(Stop::kBudget);
    EvalRecord rec;
    rec.x = x;
    rec.stage = stage_;
    if (static_cast<std::size_t>(result_.evaluations) < replay_.size()) {
      const EvalRecord& old = replay_[static_cast<std::size_t>(result_.evaluations)];
      if (old.x.size() != x.size() || std::memcmp(old.x.data(), x.data(), x.size() * sizeof(double)) != 0 ||
          old.stage != stage_)
        throw std::runtime_error("the checkpoint does not match this run at evaluation " +
                                 std::to_string(result_.evaluations + 1) +
                                 " (different problem, options, seed or build)");
      if (std::binary_search(spot_checks_.begin(), spot_checks_.end(),
                             static_cast<std::size_t>(result_.evaluations))) {
        const Evaluation fresh = EvaluateOnce(x);
        if (!SameBits(fresh, old.value))
          throw std::runtime_error("the checkpoint does not match this run: evaluation " +
                                   std::to_string(result_.evaluations + 1) + " is recorded with " +
                                   Difference(old.value, fresh) +
                                   " (an edited checkpoint, or another build); run without --resume");
        ++result_.spot_checked;
      }
      rec.value = old.value;
      rec.time_s = old.time_s;
      ++result_.replayed;
    } else {
      const double max_time = search_.options_.max_time;
      if (max_time > 0.0 && Elapsed() >= max_time) StopWith(Stop::kTime);
      rec.value = EvaluateOnce(x);
      rec.time_s = Elapsed();
    }
    ++result_.evaluations;
    result_.records.push_back(std::move(rec));
    const EvalRecord& r = result_.records.back();
    if (result_.best_index < 0 || r.value.penalised < result_.best.penalised) {
      result_.best_index = result_.evaluations - 1;
      result_.best = r.value;
      result_.best_x = r.x;
    }
    if (search_.on_evaluation) search_.on_evaluation(r, result_);
    return r.value;
  }

  /// NLopt may ask for f and each constraint at the same x: evaluate once.
  const Evaluation& Lookup(const double* x) {
    const std::size_t n = search_.lower_.size();
    if (cached_ && std::memcmp(cached_x_.data(), x, n * sizeof(double)) == 0) return cached_value_;
    cached_x_.assign(x, x + n);
    cached_ = false;
    cached_value_ = Evaluate(cached_x_);
    cached_ = true;
    return cached_value_;
  }

  struct Callback {
    RunState* run;
    int index;  ///< constraint index, -1 for the objective
  };
  /// NLopt's C++ wrapper turns foreign exceptions into a bare "nlopt
  /// failure"; keep ours and stop the run with forced_stop instead.
  static double Call(unsigned, const double* x, double*, void* data) {
    auto* c = static_cast<Callback*>(data);
    // NLopt may call again after a forced stop (CRS finishes its initial
    // population): the first error is the one to report.
    if (c->run->failure_) throw nlopt::forced_stop();
    try {
      const Evaluation& e = c->run->Lookup(x);
      if (c->index < 0) return c->run->constrained_ ? e.cost : e.penalised;
      return e.constraints.at(static_cast<std::size_t>(c->index));
    } catch (const nlopt::forced_stop&) {
      throw;
    } catch (...) {
      c->run->failure_ = std::current_exception();
      throw nlopt::forced_stop();
    }
  }

  void RunStage(const std::string& name, int evals, bool first) {
    try {
      if (name == "RANDOM")
        RandomStage();
      else
        NloptStage(name, evals, first);
    } catch (const nlopt::forced_stop&) {
      if (failure_) std::rethrow_exception(failure_);
      if (stop_ == Stop::kNone) throw InternalError("Search: NLopt stopped the run without a reason");
    } catch (const nlopt::roundoff_limited&) {
      // The best point so far stands.
    }
  }

  void RandomStage() {
    const auto &lo = search_.lower_, &hi = search_.upper_;
    std::vector<double> x(lo.size());
    while (result_.evaluations < stage_cap_) {
      for (std::size_t i = 0; i < x.size(); ++i) x[i] = lo[i] + (hi[i] - lo[i]) * UniformUnit(random_state_);
      Evaluate(x);
    }
  }

  void NloptStage(const std::string& name, int evals, bool first) {
    const std::size_t n = search_.lower_.size();
    const int left = stage_cap_ - result_.evaluations;
    nlopt::opt opt(ToNlopt(name), static_cast<unsigned>(n));
    opt.set_lower_bounds(search_.lower_);
    opt.set_upper_bounds(search_.upper_);
    opt.set_maxeval(left);
    if (name == "GN_CRS2_LM" || name == "GN_ISRES" || name == "GN_ESCH") {
      // The default population (10 (n + 1) for CRS2, 20 (n + 1) for ISRES)
      // would spend a small budget on the initial sample alone.
      const int pop = std::clamp(left / 3, static_cast<int>(n) + 2, 10 * (static_cast<int>(n) + 1));
      opt.set_population(static_cast<unsigned>(pop));
    }
    const int constraints = search_.constraint_count_;
    constrained_ = TakesConstraints(name) && constraints > 0;
    Callback objective{this, -1};
    std::vector<Callback> limits;
    limits.reserve(static_cast<std::size_t>(constraints));
    opt.set_min_objective(Call, &objective);
    if (constrained_) {
      for (int c = 0; c < constraints; ++c) {
        limits.push_back({this, c});
        opt.add_inequality_constraint(Call, &limits.back(), 1e-9);
      }
    }
    if (NeedsLocal(name)) {
      nlopt::opt local(ToNlopt(search_.options_.local_algorithm), static_cast<unsigned>(n));
      local.set_xtol_rel(1e-4);
      local.set_maxeval(std::max(10, evals / 10));
      opt.set_local_optimizer(local);
    }
    std::vector<double> x = first || result_.best_x.empty() ? search_.x0_ : result_.best_x;
    if (!IsGlobal(name)) {
      // A local stage after a global one explores around the best point.
      std::vector<double> step(n);
      for (std::size_t i = 0; i < n; ++i) step[i] = 0.1 * (search_.upper_[i] - search_.lower_[i]);
      opt.set_initial_step(step);
      opt.set_xtol_rel(1e-6);
    }
    double f = 0.0;
    opt.optimize(x, f);
  }

  /// The replayed evaluations that are evaluated again and must match bit
  /// for bit: the first, the best, the last and three drawn from the
  /// record itself (so an edit cannot know them in advance without
  /// changing them), sorted.
  static std::vector<std::size_t> SpotChecks(const std::vector<EvalRecord>& replay) {
    std::vector<std::size_t> picks;
    if (replay.empty()) return picks;
    std::size_t best = 0;
    std::uint64_t h = 0x9e3779b97f4a7c15ULL ^ replay.size();
    for (std::size_t i = 0; i < replay.size(); ++i) {
      if (replay[i].value.penalised < replay[best].value.penalised) best = i;
      std::uint64_t bits = 0;
      std::memcpy(&bits, &replay[i].value.penalised, sizeof bits);
      h = (h ^ bits) * 0x100000001b3ULL;
    }
    picks = {0, best, replay.size() - 1};
    for (int k = 0; k < 3; ++k) {
      h = MixSeed(h, static_cast<std::uint64_t>(k) + 1);
      picks.push_back(static_cast<std::size_t>(h % replay.size()));
    }
    std::sort(picks.begin(), picks.end());
    picks.erase(std::unique(picks.begin(), picks.end()), picks.end());
    return picks;
  }

  /// The first field in which a recorded evaluation and a fresh one differ,
  /// both values in full (17 digits; bit patterns where they print alike).
  static std::string Difference(const Evaluation& recorded, const Evaluation& fresh) {
    auto same = [](double x, double y) { return std::memcmp(&x, &y, sizeof x) == 0; };
    auto both = [](const std::string& what, double a, double b) {
      std::ostringstream os;
      os.precision(17);
      os << what << " " << a << " and evaluates to " << b;
      std::ostringstream sa, sb;
      sa.precision(17);
      sb.precision(17);
      sa << a;
      sb << b;
      if (sa.str() == sb.str()) {
        std::uint64_t ba = 0, bb = 0;
        std::memcpy(&ba, &a, sizeof ba);
        std::memcpy(&bb, &b, sizeof bb);
        os << std::hex << " (bits 0x" << ba << " against 0x" << bb << ")";
      }
      return os.str();
    };
    if (!same(recorded.cost, fresh.cost)) return both("cost", recorded.cost, fresh.cost);
    if (!same(recorded.penalised, fresh.penalised))
      return both("penalised cost", recorded.penalised, fresh.penalised);
    if (recorded.constraints.size() != fresh.constraints.size())
      return std::to_string(recorded.constraints.size()) + " constraints and evaluates to " +
             std::to_string(fresh.constraints.size());
    for (std::size_t i = 0; i < recorded.constraints.size(); ++i)
      if (!same(recorded.constraints[i], fresh.constraints[i]))
        return both("constraint " + std::to_string(i + 1), recorded.constraints[i], fresh.constraints[i]);
    return "the same values";
  }

  static bool SameBits(const Evaluation& a, const Evaluation& b) {
    auto same = [](double x, double y) { return std::memcmp(&x, &y, sizeof x) == 0; };
    if (!same(a.cost, b.cost) || !same(a.penalised, b.penalised) || a.constraints.size() != b.constraints.size())
      return false;
    for (std::size_t i = 0; i < a.constraints.size(); ++i)
      if (!same(a.constraints[i], b.constraints[i])) return false;
    return true;
  }

  const Search& search_;
  const EvaluateFn& evaluate_;
  const std::vector<EvalRecord>& replay_;
  const double time_offset_;
  const std::vector<std::size_t> spot_checks_;
  const std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  SearchResult result_;
  Stop stop_ = Stop::kNone;
  int stage_ = 0, stage_cap_ = 0;
  bool constrained_ = false;
  std::exception_ptr failure_;  ///< an error inside a callback, rethrown after NLopt returns
  std::uint64_t random_state_ = 0;
  std::vector<double> cached_x_;
  Evaluation cached_value_;
  bool cached_ = false;
};

SearchResult Search::Run(const EvaluateFn& evaluate, const std::vector<EvalRecord>& replay,
                         double time_offset) {
  return RunState(*this, evaluate, replay, time_offset).Run();
}

}  // namespace asmc::tuning
