#include "tuning/adaptation_map.h"

#include <algorithm>
#include <limits>
#include <map>
#include <sstream>

#include "core/format.h"
#include "core/laws.h"

namespace asmc::tuning {

const std::vector<LawFamily>& AdaptiveFamilies() {
  static const std::vector<LawFamily> families = [] {
    std::vector<LawFamily> out;
    Laws::ForEach([&out](const auto* tag) {
      using L = std::remove_cv_t<std::remove_pointer_t<decltype(tag)>>;
      if (L::kContains == nullptr || L::kFamily == nullptr) return;
      LawFamily f{L::kFamily, L::kContains, {}};
      for (const char* n : L::kNames) f.adaptive.emplace_back(n);
      out.push_back(std::move(f));
    });
    return out;
  }();
  return families;
}

Scenario MapCell(const Scenario& sc, double events, double noise) {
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

AdaptationMap MapAdaptation(const Scenario& sc, const std::vector<std::string>& laws,
                            const std::vector<ControllerConfig>& controllers, const ObjectiveSpec& objective,
                            const AdaptationMapOptions& options, const JobHooks& hooks,
                            const std::function<void(std::size_t, const MapCellResult&)>& cell_done) {
  const std::vector<LawFamily>& families = AdaptiveFamilies();
  AdaptationMap map;
  // One cell at a time; every law on the same members within a cell, and
  // the same plants in every cell (only the events' sizes and the noise move).
  for (double e : options.events) {
    for (double n : options.noise) {
      hooks.context.ThrowIfStopped();
      const Scenario s = MapCell(sc, e, n);
      const std::vector<EnsembleMember> members = DrawHeldOut(s.plant, s.ensemble, options.members, options.seed);
      MapCellResult cell;
      cell.events = e, cell.noise = n;
      std::vector<ControllerConfig> tuned = controllers;
      if (options.retune) {
        const CandidateResult r = TuneCandidates(s, *options.retune, laws, hooks);
        for (std::size_t k = 0; k < r.candidates.size(); ++k) tuned[k] = r.candidates[k].tune.best;
        cell.tuned_here = true;
      }
      std::map<std::string, double> cost;
      for (std::size_t k = 0; k < laws.size(); ++k) {
        Scenario run = s;
        run.controller = tuned[k];
        const std::vector<RunMetrics> runs = EvaluateEnsemble(run, members, options.threads, nullptr, hooks.context);
        const Score score = ScoreEnsemble(objective, runs);
        cost[laws[k]] = score.cost;
        cell.laws.push_back({laws[k], score.cost,
                             score.mean[static_cast<std::size_t>(MetricIndex("tail_rms"))] * 1e3, score.failures,
                             score.diverged});
      }
      for (const LawFamily& fam : families) {
        MapFamilyRatio ratio{fam.name, "", fam.fixed, 0.0};
        double best = std::numeric_limits<double>::infinity();
        for (const std::string& a : fam.adaptive)
          if (cost.count(a) && cost[a] < best) best = cost[a], ratio.best_adaptive = a;
        // Below 1: the adaptive law costs less than its fixed-gain counterpart.
        if (cost.count(fam.fixed) && !ratio.best_adaptive.empty()) {
          ratio.ratio = best / cost[fam.fixed];
          ratio.present = true;
        }
        cell.families.push_back(ratio);
      }
      map.cells.push_back(cell);
      if (cell_done) cell_done(map.cells.size() - 1, map.cells.back());
    }
  }
  return map;
}

std::vector<std::vector<double>> AdaptationMap::Ratios() const {
  std::vector<std::vector<double>> out(AdaptiveFamilies().size(), std::vector<double>(cells.size(), 0.0));
  for (std::size_t c = 0; c < cells.size(); ++c)
    for (std::size_t f = 0; f < cells[c].families.size(); ++f) out[f][c] = cells[c].families[f].ratio;
  return out;
}

std::string AdaptationMap::Reading(const AdaptationMapOptions& options) const {
  const std::vector<LawFamily>& families = AdaptiveFamilies();
  const std::vector<std::vector<double>> gain = Ratios();
  std::ostringstream reading;
  for (std::size_t f = 0; f < families.size(); ++f) {
    int pays = 0, costs = 0;
    double best = 1e300, worst = 0.0;
    std::size_t best_at = 0;
    for (std::size_t c = 0; c < cells.size(); ++c) {
      const double r = gain[f][c];
      if (!(r > 0.0)) continue;
      pays += r < 0.98;
      costs += r > 1.02;
      if (r < best) best = r, best_at = c;
      worst = std::max(worst, r);
    }
    reading << (f ? " " : "") << families[f].name << ": adaptation lowers the objective by more than 2 % in " << pays
            << " of " << cells.size() << " cells and raises it by more than 2 % in " << costs << "; best ratio "
            << FormatNumber(best, 3) << " (events x" << options.events[best_at / options.noise.size()] << ", noise x"
            << options.noise[best_at % options.noise.size()] << "), worst " << FormatNumber(worst, 3) << ".";
  }
  return reading.str();
}

}  // namespace asmc::tuning
