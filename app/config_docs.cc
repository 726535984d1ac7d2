// The rows of the config files' key tables (app/scenario_docs.h): tune's and
// stress's in docs/tuning.md, identify's in docs/identification.md.

#include "app/errors.h"
#include "app/scenario_docs.h"
#include "core/laws.h"

namespace asmc::app {
namespace {

/// The search keys tune and stress share.
std::vector<KeyDoc> SearchKeyDocs(bool tune) {
  return {
      {{"search.algorithm"},
       "NLopt name (`GN_CRS2_LM`, `GN_ISRES`, `GN_DIRECT_L`, `LN_BOBYQA`, `LN_SBPLX`, `LN_COBYLA`, ...), `RANDOM`, "
       "or `default` (`GN_CRS2_LM`, then `LN_BOBYQA` from its best)",
       ""},
      {{"search.local_algorithm"}, "the polish of `default`, and the subsidiary of `AUGLAG`/`MLSL`", ""},
      {{"search.global_share"}, "budget share of the global stage of `default`", ""},
      {{"search.budget", "search.max_time", "search.seed"},
       tune ? "evaluations and wall time [s] (0 = none) of each search job (a nested job runs two, `--controller "
              "auto` one per law), and the seed of the search and of the tuning members"
            : "evaluations and wall time [s] (0 = none) of the search, and its seed",
       ""},
  };
}

std::vector<KeyDoc> TuneKeyDocs() {
  std::vector<KeyDoc> rows = {
      {{"variables.PARAM", "variables.PARAM1", "variables.PARAM2"},
       "the search range of a parameter of the law tuned (its `controller.*` keys, docs/scenario.md: `lambda`, "
       "`gamma`, `epsilon`, `k_min`, `k_max`, `k_init`, `k`, `alpha`, `beta`, ...), both channels or one: "
       "`[lo, hi]`, a number (fixed) or `scenario` (fixed at the scenario's value); `k_init` is free in "
       "`[K_min, K_max]` unless fixed",
       "per law: `lambda` [0.2, 5] 1/s, `gamma` [0, 50] 1/m, `epsilon` [0.002, 0.1] m/s, `k_min` [1, 40] and "
       "`k_max` [2, 80] m/s^2, `k_init` free"},
      {{"variables.shared_PARAM"}, "one value for both channels of the parameter", "false"},
      {{"variables.width"}, "the boundary layer's range (`sat` and `tanh` only) [m/s]", "[0.005, 0.5]"},
      {{"variables.gain_gap"}, "least `K_max - K_min` [m/s^2]", ""},
      {{"switching"}, "`sign`, `sat`, `tanh`", ""},
      {{"controller_type"}, "the law tuned: " + LawNameList(), ""},
      {{"nested"},
       "a law that contains another is tuned after it, from its optimum as well (\"Choosing the law\"); "
       "`--nested` / `--no-nested` win",
       ""},
      {{"objective.aggregate"}, "`mean`, `cvar:ALPHA`, `quantile:Q`, `worst` (and optional `,metric=weight` terms)",
       ""},
      {{"objective.weights.METRIC"}, "the weight of a metric (the table of \"Objective\")", "see \"Objective\""},
      {{"objective.divergence_penalty"}, "cost of a diverged member", ""},
      {{"criteria.METRIC"}, "a member fails above this value of the metric, or `none`",
       "`tail_max: 0.01`, `chattering: 10000`, `gain_at_max: 0.05`"},
      {{"constraints.METRIC_max"},
       "the worst member's value of a metric, or `none` (`torque_peak_max` [N m], `convergence_max` [s], ...)",
       "none"},
      {{"constraints.no_failures"}, "no tuning member fails the criteria", ""},
      {{"constraints.failure_margin"}, "with `no_failures`: every limited value below this share of its limit", ""},
      {{"constraints.penalty"},
       "cost per unit of relative violation when the algorithm takes no constraints", ""},
  };
  const std::vector<KeyDoc> search = SearchKeyDocs(true);
  rows.insert(rows.end(), search.begin(), search.end());
  const std::vector<KeyDoc> rest = {
      {{"ensemble.size", "ensemble.corners"}, "random tuning members, and the 32 box corners added", ""},
      {{"threads"}, "0 = all cores", ""},
      {{"scenario"},
       "a map of scenario keys (docs/scenario.md) applied on top of the scenario, before `--set`: noise, delay, "
       "torque limit, control periods, the box",
       "none"},
      {{"long_horizon.duration", "long_horizon.members"},
       "after the search, the tuned set runs this long [s] (0: off) on this many tuning members (0 = all); "
       "`validate` runs it on every held-out member",
       ""},
      {{"recommendation.members", "recommendation.seed"},
       "`--controller auto`: the held-out members every tuned set is scored on before a law is recommended, and "
       "their seed (\"Choosing the law\")",
       "200, 5001"},
      {{"recommendation.level", "recommendation.margin"},
       "`--controller auto`: a law is passed over only for one lower by `margin` (a share of its objective) with "
       "a Holm-adjusted one-sided Wilcoxon signed-rank p below `level`",
       "0.05, 0.02"},
      {{"recommendation.resamples"}, "`--controller auto`: resamples of the paired bootstrap interval (95 %)",
       "2000"},
  };
  rows.insert(rows.end(), rest.begin(), rest.end());
  return rows;
}

std::vector<KeyDoc> StressKeyDocs() {
  std::vector<KeyDoc> rows = {
      {{"target"}, "what the adversary maximises: `objective` (the member cost) or `margin` (the failure margin)",
       ""}};
  const std::vector<KeyDoc> search = SearchKeyDocs(false);
  rows.insert(rows.end(), search.begin(), search.end());
  const std::vector<KeyDoc> rest = {
      {{"noise_seeds"}, "noise seeds the search picks from", ""},
      {{"sampled.size", "sampled.seed"}, "members sampled from the box for the comparison, and their seed", ""},
      {{"threads"}, "0 = all cores", ""},
  };
  rows.insert(rows.end(), rest.begin(), rest.end());
  return rows;
}

std::vector<KeyDoc> IdentifyKeyDocs() {
  return {
      {{"columns.COLUMN"},
       "the log's column for `t`, `tau1`, `tau2`, `omega1`, `omega2` (or `theta1`, `theta2`: speeds from the "
       "angles)",
       "the same names"},
      {{"speed_unit"}, "the speed columns' unit: `rad/s`, or `m/s` (surface speed, divided by the wheel radius)", ""},
      {{"wheel_radius", "half_track"}, "the geometry [m]", "the scenario's `plant.r`, `plant.b`"},
      {{"current_to_torque"},
       "the torque columns hold motor current: `KT:GEAR:ETA:BIAS` (torque constant [N m/A], gear ratio, "
       "efficiency in (0, 1], current that does no work [A])",
       "none"},
      {{"unsigned_current"}, "the current is a magnitude: the torque takes the sign of the motion", ""},
      {{"resample"}, "resample to this period [s] (0: only when the stamps are uneven)", ""},
      {{"torque_limit", "speed_limit"},
       "the robot's limits per wheel [N m], [rad/s], recorded in params.json for `tune --plant` (0: the largest "
       "the training logs show)",
       ""},
      {{"method"},
       "`ee` (equation error), `oe` (output error), `both` (ee, then oe from it), `pe` (ee, then the "
       "`prediction_horizon`-step prediction error)",
       ""},
      {{"parametrisation"}, "`base` (entries of H and friction) or `physical` (masses, inertias)", ""},
      {{"offsets"}, "fit a constant torque offset per wheel", ""},
      {{"coulomb_width"}, "tanh smoothing of Coulomb friction in the fit [rad/s]", ""},
      {{"differentiator.window", "differentiator.order"},
       "equation error's derivative of the speed: Savitzky-Golay window [samples, odd] and polynomial order", ""},
      {{"segment_length"}, "output error: the multiple-shooting segment [s] (at least 10 samples)", ""},
      {{"substeps"}, "output error: least RK4 steps per sample (0: as the sample period and stability need)", ""},
      {{"prediction_horizon"}, "`pe`: the fit's horizon [samples]", ""},
      {{"starts"}, "output error: space-filling starts beside the equation-error one", ""},
      {{"minima_cost_tolerance"},
       "output-error minima within this fraction of the best cost are compared with it in standard errors", ""},
      {{"continuity_weight"}, "output error: the weight of the segment ends' continuity", ""},
      {{"loss", "loss_scale"},
       "robust loss: `none`, `huber` or `cauchy` (or `huber:SCALE`), and its scale in residual units (N m, rad/s)",
       ""},
      {{"rank_tolerance"}, "relative singular value below which a direction is not identifiable", ""},
      {{"holdout"}, "the share at the end of each log held out for validation, in [0, 1)", ""},
      {{"validate_on"}, "whole log files held out for validation, a list (instead of `holdout`)", "none"},
      {{"spread"}, "`logs`: refit leaving out each training log (or block of one log) for the intervals; `none`",
       ""},
      {{"determined_threshold"},
       "a parameter whose 0.3x..3x scaling moves the held-out k-step fit by fewer points is not determined", ""},
      {{"restart_every"}, "validation: the simulated run restarts from the measured speed this often [s]", ""},
      {{"horizons"}, "k-step prediction horizons: seconds (`0.1s,0.5s,1.5s`) or samples (`1,3,10`)", ""},
      {{"threads"}, "threads of the fit (0: all cores)", ""},
      {{"parameters.NAME.value", "parameters.NAME.fixed", "parameters.NAME.min", "parameters.NAME.max",
        "parameters.NAME.prior"},
       "a parameter of the fit (`H_sum`, `H_diff`, `F_v1`, ..., docs/identification.md): its start or fixed "
       "value, held or fitted, its bounds, a Gaussian prior `[mean, sd]`",
       "identify's start values and bounds for the parametrisation"},
  };
}

}  // namespace

const std::vector<KeyDoc>& ConfigKeyDocs(const std::string& config) {
  static const std::vector<KeyDoc> tune = TuneKeyDocs(), stress = StressKeyDocs(), identify = IdentifyKeyDocs();
  if (config == "tune") return tune;
  if (config == "stress") return stress;
  if (config == "identify") return identify;
  throw InputError("--config: one of tune, stress, identify (got '" + config + "')");
}

}  // namespace asmc::app
