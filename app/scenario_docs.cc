#include "app/scenario_docs.h"

#include "core/metrics.h"

#include <algorithm>
#include <cctype>
#include <regex>
#include <sstream>

#include "app/scenario_io.h"
#include "core/format.h"

namespace asmc::app {

const std::vector<KeyDoc>& ScenarioKeyDocs() {
  static const std::vector<KeyDoc> rows = {
      {{"name", "description"}, "labels in reports", "`custom`, empty"},
      {{"plant.r", "plant.b", "plant.d"}, "wheel radius, half track, look-ahead distance [m]", ""},
      {{"plant.m_c", "plant.m_w"}, "chassis mass, mass of one wheel [kg]", ""},
      {{"plant.I_zzc", "plant.I_zzw", "plant.I_yy"},
       "chassis yaw inertia about P0, wheel vertical inertia, wheel spin inertia [kg m^2]", ""},
      {{"plant.a"}, "chassis centre of mass ahead of P0 [m]", ""},
      {{"plant.F_v", "plant.F_s"}, "viscous [N m s/rad] and Coulomb [N m] friction per wheel", ""},
      {{"plant.tau_offset"}, "constant torque lost per wheel, added to friction [N m]", ""},
      {{"plant.friction"},
       "the wheel friction model (docs/model.md): `coulomb` (`F_s sign(omega)`), `tanh` (`F_s tanh(omega / "
       "coulomb_width)`), `stribeck` (the level falls from `F_static` at rest to `F_s`)",
       ""},
      {{"plant.coulomb_width"},
       "the width of `tanh` [rad/s], used by it only; setting it > 0 selects `tanh`, 0 selects `coulomb` (files "
       "written before models were named)",
       ""},
      {{"plant.F_static", "plant.stribeck_speed"},
       "`stribeck`: the level at rest per wheel [N m], the Stribeck speed `omega_s` [rad/s]", ""},
      {{"plant.F_turn"}, "skid-steer turning resistance against the wheel-speed difference [N m] (docs/model.md)", ""},
      {{"plant.h11", "plant.h12", "plant.mca"},
       "the reduced inertia given directly (as identified); setting one makes `H` come from these instead of the "
       "masses",
       "from the masses"},
      {{"plant.engine"},
       "the plant's engine: `reduced` (the Euler-Lagrange model the tuner uses) or `mujoco` (a MuJoCo model with "
       "tyres that slip, casters and terrain; docs/contact.md)",
       "`reduced`"},
      {{"plant.mjcf", "plant.mjcf_wheels", "plant.mjcf_chassis"},
       "`mujoco`: a model file of your own (relative to the scenario file), its two hinge joints [right, left] and "
       "its chassis body (with a free joint); without a file the model is generated from `plant.*`",
       "generated; [`wheel1`, `wheel2`]; `chassis`"},
      {{"plant.mujoco.timestep", "plant.mujoco.integrator"},
       "`mujoco`: its step [s], a whole fraction of the control period (0: the largest at most 0.5 ms), and its "
       "integrator (`Euler`, `implicit`, `RK4`)",
       "0, `RK4`"},
      {{"plant.contact.tyre_friction", "plant.contact.rolling_friction", "plant.contact.caster_friction"},
       "`mujoco`: the tyres' sliding friction per wheel [-] (also the traction metric's `mu` on both engines), their "
       "rolling friction [m], the casters' sliding friction [-] (0: frictionless)",
       "[1, 1], 0, 0"},
      {{"plant.contact.solref_time", "plant.contact.solref_damping", "plant.contact.solimp_min",
        "plant.contact.solimp_max", "plant.contact.solimp_width"},
       "`mujoco`: the contacts' softness, MuJoCo's `solref` [s, -] and `solimp` [-, -, m]",
       "0.02, 1, 0.9, 0.95, 0.001"},
      {{"plant.contact.caster_distance", "plant.contact.caster_clearance"},
       "the casters ahead of and behind `P0` [m] (also the static load split of the traction metric), their height "
       "above flat ground at rest [m]",
       "0.3, 0.001"},
      {{"nominal.*"}, "the controller's model, same keys (not `plant.contact.*`, `plant.engine`, `plant.mjcf*`)",
       "Table 1 values, no friction; `r`, `b`, `d`, `a` default to the plant's"},
      {{"controller.type"},
       "`asmc` (paper, `mu` unbounded), `asmc-projected` (`mu` clamped too), `asmc-filtered`, `asmc-equivalent`, "
       "`smc` (fixed gains), `super-twisting`, `adaptive-super-twisting` (docs/model.md)",
       ""},
      {{"controller.lambda"}, "`Lambda` [1/s]", ""},
      {{"controller.gamma", "controller.epsilon"}, "adaptation rate [1/m], threshold on `|s|` [m/s]", ""},
      {{"controller.k_init", "controller.k_min", "controller.k_max"}, "`mu(0)`, `K_min`, `K_max` [m/s^2]", ""},
      {{"controller.k"}, "fixed gains of `smc` [m/s^2]", ""},
      {{"controller.s_filter"}, "time constant of the filter of `asmc-filtered` and `asmc-equivalent` [s]", ""},
      {{"controller.ueq_rate", "controller.ueq_margin", "controller.ueq_ratio"},
       "`asmc-equivalent`: the gain's rate [m/s^3], its margin above `|u_eq| / ratio` [m/s^2], the ratio in (0, 1)",
       ""},
      {{"controller.alpha", "controller.beta"}, "`super-twisting`: `k1` [m^0.5/s^1.5], `k2` [m/s^3]", ""},
      {{"controller.alpha_min", "controller.alpha_max", "controller.alpha_init", "controller.alpha_rate",
        "controller.ast_threshold", "controller.beta_ratio"},
       "`adaptive-super-twisting`: bounds and start of `alpha` [m^0.5/s^1.5], its rate [m^0.5/s^2.5], the "
       "threshold on `|s|` [m/s], `beta / alpha` [m^0.5/s^1.5]",
       ""},
      {{"controller.switching", "controller.width"},
       "`sign`, `sat` or `tanh`; boundary-layer width for `sat`/`tanh` [m/s]", ""},
      {{"controller.friction_compensation"}, "add `nominal.F_v omega + nominal.F_s sign(omega)`", ""},
      {{"trajectory.type"}, "`infinity`, `circle` or `waypoints`", ""},
      {{"trajectory.amplitude", "trajectory.period", "trajectory.center", "trajectory.start_time"},
       "`A` [m], `P` [s], centre [m], start [s]", ""},
      {{"trajectory.file"}, "waypoint CSV with columns `t,x,y` (relative to the scenario file)", "-"},
      {{"trajectory.waypoints"}, "the waypoints inline, `[[t, x, y], ...]` (what a gain file records)", "-"},
      {{"simulation.duration", "simulation.control_period", "simulation.substeps"},
       "`T` [s], `Ts` [s], RK4 steps per `Ts`", ""},
      {{"simulation.torque_limit"}, "per-wheel limit [N m], or `none`", ""},
      {{"simulation.delay"}, "samples between a command and its application (0 to 32; `true` is 1)", ""},
      {{"simulation.encoder.ticks", "simulation.encoder.bandwidth"},
       "wheel encoders: ticks per revolution (0: an ideal speed sensor), the first-order filter of their "
       "differenced speed [Hz] (0: none)",
       ""},
      {{"simulation.actuator.lag", "simulation.actuator.rate_limit"},
       "the drive: first-order time constant [s] (0: ideal), torque rate limit [N m/s] or `none`", ""},
      {{"simulation.events.load_time", "simulation.events.load_fraction"},
       "one run's load change: from this time [s] (`none`: no change) the cart's mass and inertia are `1 + "
       "fraction` times theirs",
       ""},
      {{"simulation.events.terrain_time", "simulation.events.terrain_coulomb", "simulation.events.terrain_viscous"},
       "one run's terrain change: from this time [s] both wheels' `F_s` [N m] and `F_v` [N m s] grow by these", ""},
      {{"simulation.noise.seed", "simulation.noise.position", "simulation.noise.heading",
        "simulation.noise.wheel_angle", "simulation.noise.wheel_speed"},
       "seeded Gaussian sensor noise, standard deviations [m, rad, rad, rad/s]", ""},
      {{"simulation.pose"},
       "where the controller's pose comes from: `truth` (the plant's, with `simulation.noise`) or `odometry` (dead "
       "reckoning from the wheel angles it reads, with `nominal.r` and `nominal.b`: slip becomes a pose error it "
       "cannot see)",
       "`truth`"},
      {{"simulation.divergence_bound", "simulation.speed_bound"},
       "`|e|` [m] and `|omega_i|` [rad/s] that end a run as diverged", ""},
      {{"initial.x", "initial.y", "initial.phi", "initial.omega"}, "initial pose of P0 and wheel speeds", ""},
      {{"metrics.convergence_tolerance", "metrics.reaching_tolerance"}, "see docs/metrics.md [m], [m/s]", ""},
      {{"ensemble.size", "ensemble.seed", "ensemble.corners"}, "random members, seed, add the 32 box corners", ""},
      {{"ensemble.m_c", "ensemble.I_zzc", "ensemble.I_yy", "ensemble.F_v", "ensemble.F_s"},
       "uniform ranges `[low, high]` (the paper's box); friction drawn per wheel", ""},
      {{"ensemble.tau_offset", "ensemble.F_turn", "ensemble.m_w", "ensemble.I_zzw", "ensemble.a", "ensemble.F_static"},
       "further uniform ranges `[low, high]` (per-wheel values drawn per wheel)", "not drawn"},
      {{"ensemble.contact.tyre_friction", "ensemble.contact.rolling_friction", "ensemble.contact.caster_friction",
        "ensemble.contact.solref_time", "ensemble.contact.solref_damping", "ensemble.contact.caster_clearance"},
       "the contact drawn per member, uniform ranges `[low, high]` (the tyre friction per wheel)", "not drawn"},
      {{"ensemble.control_period"},
       "a control period per member, drawn uniformly from `[low, high]` [s]; a number for one period; `none` for "
       "`simulation.control_period`",
       "none"},
      {{"ensemble.events.load_time", "ensemble.events.load_fraction", "ensemble.events.terrain_time",
        "ensemble.events.terrain_coulomb", "ensemble.events.terrain_viscous"},
       "events drawn per member, uniformly on `[low, high]` (a number for one value, `none` for no such event); "
       "they replace `simulation.events`",
       "none"},
      {{"ensemble.gaussian"},
       "an identified estimate and its covariance `{names, mean, covariance, source}` to draw plants from instead "
       "of the box (what `--plant params.json` sets)",
       "none"},
      {{"terrain.slope", "terrain.slope_heading"},
       "`mujoco`: the ground's inclination [deg, 0 to 45] and its uphill direction from the x axis [deg]", "0, 0"},
      {{"terrain.patches"},
       "`mujoco`: regions of their own tyre friction, `[[x_min, x_max, y_min, y_max, friction], ...]` [m, -] (an ice "
       "patch: friction 0.05)",
       "none"},
      {{"terrain.bumps.height", "terrain.bumps.spacing", "terrain.bumps.from", "terrain.bumps.to"},
       "`mujoco`: bumps across the x axis (cables, sills): their height [m] (0: none), spacing [m] and the x range "
       "they cover [m]",
       "0, 1, -5, 5"},
      {{"faults.loss", "faults.stale"},
       "`plant-server`, `hil`: the probability that a datagram (a state or a torque) is lost, and that a state "
       "repeats the last one sent [0, 1]",
       "0, 0"},
      {{"faults.jitter", "faults.jitter_distribution"},
       "`plant-server`, `hil`: the state's send delay [s], `uniform` on [0, jitter] or `exponential` of mean "
       "jitter (at most the period)",
       "0, `uniform`"},
      {{"faults.freeze_at", "faults.freeze_for", "faults.stick_at", "faults.stick_for"},
       "`plant-server`, `hil`: from a time [s], for a time [s] (0: never), the measurement sent stays the one "
       "before (frozen), and wheel 1's encoder count stops (stuck)",
       "0, 0, 0, 0"},
      {{"faults.controller_stop"},
       "`plant-server`, `hil`: from this time [s] the controller's torques are lost (it stopped answering; 0: never)",
       "0"},
      {{"faults.on_miss", "faults.decay_time", "faults.timeout"},
       "`plant-server`, `hil`: the drive's rule in a period without a command in time (`hold` the last, `zero`, "
       "`decay` with the time constant [s]), and after `timeout` [s] without one, zero torque (0: never)",
       "`hold`, 0.05, 0"},
      {{"record.excitation"},
       "`multisine`, `chirp`, `prbs` (open loop; `prbs`: a random sign per wheel held for 1 / (2 f_max)) or "
       "`closed-loop`, for `asmc simulate --record-log`",
       ""},
      {{"record.amplitude", "record.f_min", "record.f_max", "record.components", "record.offset"},
       "torque scale [N m], band [Hz], number of sines, constant torque per wheel [N m]", ""},
      {{"record.sample_rate", "record.duration", "record.substeps"},
       "log rate [Hz] (torque held between samples), length [s], RK4 steps per sample", ""},
      {{"record.encoder_counts", "record.speed_noise", "record.speed_quantum", "record.torque_noise", "record.seed"},
       "angle quantisation [counts/rev, 0 = none], Gaussian speed noise [rad/s], speed quantisation [rad/s], torque "
       "noise [N m], seed",
       ""},
  };
  return rows;
}

namespace {

/// paper-infinity's document, as the schema reads its values back.
const nlohmann::json& Defaults() {
  static const nlohmann::json doc = [] {
    ScenarioRequest request;
    request.scenario = "paper-infinity";
    return ScenarioDocument(LoadScenario(request).scenario);
  }();
  return doc;
}


std::string Shown(const nlohmann::json& v) {
  if (v.is_null()) return "none";
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_number()) return FormatNumber(v.get<double>(), 6);
  if (v.is_string()) return "`" + v.get<std::string>() + "`";
  if (v.is_array()) {
    std::string out;
    for (const auto& e : v) out += (out.empty() ? "" : ", ") + Shown(e);
    return "[" + out + "]";
  }
  return v.dump();
}

}  // namespace

std::string ScenarioKeysList() {
  std::ostringstream os;
  for (const std::string& key : ScenarioSchema().Keys()) os << key << " " << Shown(JsonAt(Defaults(), key)) << "\n";
  return os.str();
}

std::size_t RowDocuments(const KeyDoc& row, const std::string& key) {
  std::size_t best = 0;
  for (const std::string& k : row.keys) {
    if (k == key) return 1000000;  // named whole
    // A pattern: each word in capitals matches one name of letters, digits and '_'.
    std::string re;
    std::size_t fixed = 0;
    for (std::size_t i = 0; i < k.size();) {
      if (std::isupper(static_cast<unsigned char>(k[i]))) {
        while (i < k.size() && (std::isupper(static_cast<unsigned char>(k[i])) || k[i] == '_')) ++i;
        re += "[A-Za-z0-9_]+";
      } else {
        re += k[i] == '.' ? std::string("\\.") : std::string(1, k[i]);
        ++fixed;
        ++i;
      }
    }
    if (re != k && std::regex_match(key, std::regex(re))) best = std::max(best, fixed);
  }
  return best;
}

const KeyDoc* DocumentingRow(const std::vector<KeyDoc>& rows, const std::string& key, bool* ambiguous) {
  const KeyDoc* best = nullptr;
  std::size_t score = 0;
  bool tie = false;
  for (const KeyDoc& row : rows) {
    const std::size_t s = RowDocuments(row, key);
    if (s == 0) continue;
    if (s > score) best = &row, score = s, tie = false;
    else if (s == score) tie = true;
  }
  if (ambiguous) *ambiguous = tie;
  return tie ? nullptr : best;
}

std::string KeysMarkdown(const std::vector<KeyDoc>& rows, const nlohmann::json& defaults) {
  std::ostringstream os;
  os << "| key | meaning | default |\n|---|---|---|\n";
  for (const KeyDoc& row : rows) {
    std::string keys, values;
    const std::string first = row.keys.front();
    const std::size_t dot = first.rfind('.');
    const std::string section = dot == std::string::npos ? "" : first.substr(0, dot + 1);
    for (const std::string& k : row.keys) {
      const bool short_name = &k != &row.keys.front() && !section.empty() && k.rfind(section, 0) == 0;
      keys += (keys.empty() ? "`" : ", `") + (short_name ? k.substr(section.size() - 1) : k) + "`";
      values += (values.empty() ? "" : ", ") + Shown(JsonAt(defaults, k));
    }
    os << "| " << keys << " | " << row.meaning << " | " << (row.default_text.empty() ? values : row.default_text)
       << " |\n";
  }
  return os.str();
}

std::string ScenarioKeysMarkdown() { return KeysMarkdown(ScenarioKeyDocs(), Defaults()); }

std::string MetricsMarkdown() {
  std::string out =
      "| name | definition | unit | default weight |\n"
      "|---|---|---|---|\n";
  for (const MetricRow& r : kMetricRows) {
    const std::string definition = *r.definition ? r.definition : r.meaning;
    std::string weight = "-";
    if (r.scored) {
      std::ostringstream w;
      w << r.default_weight;
      weight = w.str();
    }
    out += std::string("| `") + r.name + "`" + (r.kind == MetricRow::Kind::kPair ? " (per wheel)" : "") + " | " +
           definition + " | " + r.unit + " | " + weight + " |\n";
  }
  return out;
}

}  // namespace asmc::app
