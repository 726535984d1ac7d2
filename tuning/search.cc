#include "tuning/search.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <memory>
#include <nlopt.hpp>
#include <sstream>
#include <stdexcept>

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

SearchResult Search::Run(const EvaluateFn& evaluate, const std::vector<EvalRecord>& replay,
                         double time_offset) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  auto elapsed = [&]() { return time_offset + std::chrono::duration<double>(Clock::now() - start).count(); };
  const std::size_t n = lower_.size();
  SearchResult result;
  Stop stop = Stop::kNone;
  int stage = 0;
  int stage_cap = 0;
  bool stage_constrained = false;
  std::exception_ptr failure;  // an error inside a callback, rethrown after NLopt returns

  // The one place evaluations happen: replay, budget, time, interrupt, best.
  auto run_one = [&](const std::vector<double>& x) -> const Evaluation& {
    if (stop_flag && stop_flag->load()) {
      stop = Stop::kInterrupt;
      throw nlopt::forced_stop();
    }
    if (result.evaluations >= stage_cap) {
      stop = Stop::kBudget;
      throw nlopt::forced_stop();
    }
    EvalRecord rec;
    rec.x = x;
    rec.stage = stage;
    if (static_cast<std::size_t>(result.evaluations) < replay.size()) {
      const EvalRecord& old = replay[static_cast<std::size_t>(result.evaluations)];
      if (old.x.size() != x.size() || std::memcmp(old.x.data(), x.data(), x.size() * sizeof(double)) != 0 ||
          old.stage != stage)
        throw std::runtime_error("the checkpoint does not match this run at evaluation " +
                                 std::to_string(result.evaluations + 1) +
                                 " (different problem, options, seed or build)");
      rec.value = old.value;
      rec.time_s = old.time_s;
      ++result.replayed;
    } else {
      if (options_.max_time > 0.0 && elapsed() >= options_.max_time) {
        stop = Stop::kTime;
        throw nlopt::forced_stop();
      }
      rec.value = evaluate(x);
      rec.time_s = elapsed();
    }
    ++result.evaluations;
    result.records.push_back(std::move(rec));
    const EvalRecord& r = result.records.back();
    if (result.best_index < 0 || r.value.penalised < result.best.penalised) {
      result.best_index = result.evaluations - 1;
      result.best = r.value;
      result.best_x = r.x;
    }
    if (on_evaluation) on_evaluation(r, result);
    return r.value;
  };

  // NLopt may ask for f and each constraint at the same x: evaluate once.
  std::vector<double> cached_x;
  Evaluation cached_value;
  bool cached = false;
  auto lookup = [&](const double* x) -> const Evaluation& {
    if (cached && std::memcmp(cached_x.data(), x, n * sizeof(double)) == 0) return cached_value;
    cached_x.assign(x, x + n);
    cached = false;
    cached_value = run_one(cached_x);
    cached = true;
    return cached_value;
  };

  struct Ctx {
    decltype(lookup)* look;
    bool* constrained;
    std::exception_ptr* failure;
    int index;  ///< constraint index, -1 for the objective
  };
  // NLopt's C++ wrapper turns foreign exceptions into a bare "nlopt
  // failure"; keep ours and stop the run with forced_stop instead.
  auto callback = [](unsigned, const double* x, double*, void* data) -> double {
    auto* c = static_cast<Ctx*>(data);
    try {
      const Evaluation& e = (*c->look)(x);
      if (c->index < 0) return *c->constrained ? e.cost : e.penalised;
      return e.constraints.at(static_cast<std::size_t>(c->index));
    } catch (const nlopt::forced_stop&) {
      throw;
    } catch (...) {
      *c->failure = std::current_exception();
      throw nlopt::forced_stop();
    }
  };

  // Stages.
  std::vector<std::pair<std::string, int>> stages;
  if (options_.algorithm == "default") {
    const int global = std::max(1, static_cast<int>(std::floor(options_.global_share * options_.budget)));
    stages.emplace_back("GN_CRS2_LM", global);
    if (options_.budget - global > 0) stages.emplace_back(options_.local_algorithm, options_.budget - global);
  } else {
    stages.emplace_back(options_.algorithm, options_.budget);
  }

  nlopt::srand(options_.seed);
  std::uint64_t random_state = MixSeed(options_.seed, 77);
  for (std::size_t si = 0; si < stages.size() && stop == Stop::kNone; ++si) {
    stage = static_cast<int>(si);
    const auto& [name, evals] = stages[si];
    result.stage_algorithms.push_back(name);
    stage_cap = std::min(options_.budget, result.evaluations + evals);
    const int cap = stage_cap;
    cached = false;
    try {
      if (name == "RANDOM") {
        std::vector<double> x(n);
        while (result.evaluations < cap) {
          for (std::size_t i = 0; i < n; ++i)
            x[i] = lower_[i] + (upper_[i] - lower_[i]) * UniformUnit(random_state);
          run_one(x);
        }
        continue;
      }
      nlopt::opt opt(ToNlopt(name), static_cast<unsigned>(n));
      opt.set_lower_bounds(lower_);
      opt.set_upper_bounds(upper_);
      opt.set_maxeval(cap - result.evaluations);
      if (name == "GN_CRS2_LM" || name == "GN_ISRES" || name == "GN_ESCH") {
        // The default population (10 (n + 1) for CRS2, 20 (n + 1) for ISRES)
        // would spend a small budget on the initial sample alone.
        const int pop = std::clamp((cap - result.evaluations) / 3, static_cast<int>(n) + 2,
                                   10 * (static_cast<int>(n) + 1));
        opt.set_population(static_cast<unsigned>(pop));
      }
      stage_constrained = TakesConstraints(name) && constraint_count_ > 0;
      Ctx obj_ctx{&lookup, &stage_constrained, &failure, -1};
      std::vector<Ctx> con_ctx;
      con_ctx.reserve(static_cast<std::size_t>(constraint_count_));
      opt.set_min_objective(callback, &obj_ctx);
      if (stage_constrained) {
        for (int c = 0; c < constraint_count_; ++c) {
          con_ctx.push_back({&lookup, &stage_constrained, &failure, c});
          opt.add_inequality_constraint(callback, &con_ctx.back(), 1e-9);
        }
      }
      if (NeedsLocal(name)) {
        nlopt::opt local(ToNlopt(options_.local_algorithm), static_cast<unsigned>(n));
        local.set_xtol_rel(1e-4);
        local.set_maxeval(std::max(10, evals / 10));
        opt.set_local_optimizer(local);
      }
      std::vector<double> x = si == 0 || result.best_x.empty() ? x0_ : result.best_x;
      if (!IsGlobal(name)) {
        // A local stage after a global one explores around the best point.
        std::vector<double> step(n);
        for (std::size_t i = 0; i < n; ++i) step[i] = 0.1 * (upper_[i] - lower_[i]);
        opt.set_initial_step(step);
        opt.set_xtol_rel(1e-6);
      }
      double f = 0.0;
      opt.optimize(x, f);
    } catch (const nlopt::forced_stop&) {
      if (failure) std::rethrow_exception(failure);
      if (stop == Stop::kNone) throw InternalError("Search: NLopt stopped the run without a reason");
    } catch (const nlopt::roundoff_limited&) {
      // The best point so far stands.
    }
    if (failure) std::rethrow_exception(failure);
    if (stop == Stop::kBudget) stop = Stop::kNone;  // a stage's share is spent; the next one goes on
  }
  if (result.best_index < 0) throw InternalError("Search: no evaluation was made");
  switch (stop) {
    case Stop::kNone:
    case Stop::kBudget:
      result.stop_reason =
          result.evaluations >= options_.budget ? "evaluation budget spent" : "algorithms converged";
      break;
    case Stop::kTime:
      result.stop_reason = "wall-time budget spent";
      break;
    case Stop::kInterrupt:
      result.stop_reason = "interrupted";
      result.interrupted = true;
      break;
  }
  result.wall_time_s = elapsed() - time_offset;
  return result;
}

}  // namespace asmc::tuning
