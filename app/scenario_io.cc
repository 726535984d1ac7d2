#include "app/scenario_io.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <sstream>
#include <type_traits>

#include "app/builtin_scenarios.h"
#include "app/errors.h"
#include "app/file_io.h"
#include "app/gains_io.h"
#include "app/params_io.h"
#include "core/format.h"
#include "core/plant_registry.h"
#include "core/reference_demand.h"

namespace asmc::app {
namespace {

namespace fs = std::filesystem;

using ScenarioKeys = ConfigSchema<Scenario>;

template <typename Get>
void AddRange(ScenarioKeys& s, const std::string& key, Get get) {
  s.Add(
      key,
      [get](Scenario& sc, const YAML::Node& n) {
        if (!n.IsSequence() || n.size() != 2) throw ValueError("must be a list [low, high] " + Got(n));
        get(sc) = Range{ToFiniteNumber(n[0]), ToFiniteNumber(n[1])};
      },
      [get](const Scenario& sc) { return nlohmann::json::array({get(sc).lo, get(sc).hi}); });
}
nlohmann::json LimitToJson(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json("none");
}

/// A number (> 0, or >= 0 with `zero`), or none (~, null) for infinity: a
/// limit that is not there, an event that does not happen.
template <typename Get>
void AddLimit(ScenarioKeys& s, const std::string& key, Get get, bool zero, const char* allowed) {
  s.Add(
      key,
      [get, zero, allowed](Scenario& sc, const YAML::Node& n) {
        if (n.IsNull() || (n.IsScalar() && (n.Scalar() == "none" || n.Scalar() == "~")))
          return void(get(sc) = std::numeric_limits<double>::infinity());
        const double v = ToFiniteNumber(n);
        if (!(zero ? v >= 0.0 : v > 0.0)) throw ValueError(std::string("must be ") + allowed + " " + Got(n));
        get(sc) = v;
      },
      [get](const Scenario& sc) { return LimitToJson(get(sc)); });
}

/// A choice among an enum's named values (core/named.h), left out of
/// documents at `fallback`: a key that is new reads as before at its default.
template <typename E, std::size_t N, typename Get>
void AddChoiceUnlessDefault(ScenarioKeys& s, const std::string& key, const std::array<Named<E>, N>& table, E fallback,
                            Get get) {
  s.Add(
      key, [get, &table](Scenario& sc, const YAML::Node& n) { get(sc) = PickNamed(table, ToText(n)); },
      [get, &table, fallback](const Scenario& sc) {
        return get(sc) == fallback ? nlohmann::json(nullptr) : nlohmann::json(NameOf(table, get(sc)));
      });
}

/// Every plant parameter of the registry (core/plant_registry.h) under a
/// section: numbers, pairs (per wheel), the base inertia (written only when
/// the plant has one), and the friction model's name.
void AddPlatform(ScenarioKeys& s, const std::string& section, PlatformParams Scenario::*which) {
  const bool nominal = which == &Scenario::nominal;
  for (const PlantParameter& p : PlantParameters()) {
    if (p.derived) continue;  // H_sum, H_diff: h11 and h12 say it
    if (p.contact && nominal) continue;  // the ground is the plant's, not the controller's model
    const PlantParameter* entry = &p;
    const std::string key = section + "." + p.key;
    // A contact key at its default is left out of documents: a scenario of
    // the reduced engine reads as before.
    auto at_default = [entry](const PlatformParams& q) {
      static const PlatformParams defaults;
      return entry->contact && entry->get(q, 0) == entry->get(defaults, 0) &&
             (!entry->per_wheel || entry->get(q, 1) == entry->get(defaults, 1));
    };
    if (p.per_wheel) {
      s.Add(
          key,
          [which, entry](Scenario& sc, const YAML::Node& n) {
            const auto v = ToPair(n);
            for (int w = 0; w < 2; ++w) entry->set(sc.*which, w, v[static_cast<std::size_t>(w)]);
          },
          [which, entry, at_default](const Scenario& sc) {
            if (at_default(sc.*which)) return nlohmann::json(nullptr);
            return nlohmann::json::array({entry->get(sc.*which, 0), entry->get(sc.*which, 1)});
          });
      continue;
    }
    s.Add(
        key, [which, entry](Scenario& sc, const YAML::Node& n) { entry->set(sc.*which, 0, ToFiniteNumber(n)); },
        [which, entry, at_default](const Scenario& sc) {
          if (entry->base_inertia && !(sc.*which).has_base_inertia) return nlohmann::json(nullptr);
          if (at_default(sc.*which)) return nlohmann::json(nullptr);
          return nlohmann::json(entry->get(sc.*which, 0));
        });
  }
  s.Add(
      section + ".friction",
      [which](Scenario& sc, const YAML::Node& n) {
        const std::string name = ToText(n);
        bool known = false;
        ForEachFrictionModel([&](const auto* tag) { known = known || name == std::remove_pointer_t<decltype(tag)>::kName; });
        if (!known) throw ValueError("must be one of " + FrictionNameList() + " " + Got(n));
        (sc.*which).friction = name;
      },
      [which](const Scenario& sc) { return nlohmann::json((sc.*which).friction); });
}

/// The plant engine (core/contact.h): plant.engine, plant.mjcf*,
/// plant.mujoco.*. Each is left out of documents at its default, so that a
/// reduced-engine scenario's document is what it was before the engine
/// existed.
void AddEngine(ScenarioKeys& s) {
  const ContactModel model;
  s.Document({"plant.engine"},
             "the plant's engine: `reduced` (the Euler-Lagrange model the tuner uses) or `mujoco` (a MuJoCo "
             "model with tyres that slip, casters and terrain; docs/contact.md)",
             "`reduced`");
  s.Document({"plant.mjcf", "plant.mjcf_wheels", "plant.mjcf_chassis"},
             "`mujoco`: a model file of your own (relative to the scenario file), its two hinge joints "
             "[right, left] and its chassis body (with a free joint); without a file the model is generated "
             "from `plant.*`",
             "generated; [`wheel1`, `wheel2`]; `chassis`");
  s.Document({"plant.mujoco.timestep", "plant.mujoco.integrator"},
             "`mujoco`: its step [s], a whole fraction of the control period (0: the largest at most 0.5 "
             "ms), and its integrator (`Euler`, `implicit`, `RK4`)",
             "0, `RK4`");
  AddChoiceUnlessDefault(s, "plant.engine", kPlantEngineNames, PlantEngine::kReduced,
                         [](auto& sc) -> auto& { return sc.contact.engine; });
  s.Add(
      "plant.mjcf", [](Scenario& sc, const YAML::Node& n) { sc.contact.mjcf = ToText(n); },
      [](const Scenario& sc) { return sc.contact.mjcf.empty() ? nlohmann::json(nullptr) : nlohmann::json(sc.contact.mjcf); });
  s.Add(
      "plant.mjcf_wheels",
      [](Scenario& sc, const YAML::Node& n) {
        if (!n.IsSequence() || n.size() != 2 || !n[0].IsScalar() || !n[1].IsScalar())
          throw ValueError("must be the two wheel joints' names [right, left] " + Got(n));
        sc.contact.wheel_joints = {n[0].Scalar(), n[1].Scalar()};
      },
      [model](const Scenario& sc) {
        if (sc.contact.wheel_joints == model.wheel_joints) return nlohmann::json(nullptr);
        return nlohmann::json::array({sc.contact.wheel_joints[0], sc.contact.wheel_joints[1]});
      });
  s.Add(
      "plant.mjcf_chassis", [](Scenario& sc, const YAML::Node& n) { sc.contact.chassis = ToText(n); },
      [model](const Scenario& sc) {
        return sc.contact.chassis == model.chassis ? nlohmann::json(nullptr) : nlohmann::json(sc.contact.chassis);
      });
  s.Add(
      "plant.mujoco.timestep", [](Scenario& sc, const YAML::Node& n) { sc.contact.timestep = ToFiniteNumber(n); },
      [](const Scenario& sc) { return sc.contact.timestep == 0.0 ? nlohmann::json(nullptr) : nlohmann::json(sc.contact.timestep); });
  s.Add(
      "plant.mujoco.integrator", [](Scenario& sc, const YAML::Node& n) { sc.contact.integrator = ToText(n); },
      [model](const Scenario& sc) {
        return sc.contact.integrator == model.integrator ? nlohmann::json(nullptr) : nlohmann::json(sc.contact.integrator);
      });
}

/// The ground, for the MuJoCo engine (core/contact.h): terrain.*, each
/// left out of documents at its default (flat).
void AddTerrain(ScenarioKeys& s) {
  const TerrainOptions flat;
  s.Document({"terrain.slope", "terrain.slope_heading"},
             "`mujoco`: the ground's inclination [deg, 0 to 45] and its uphill direction from the x axis "
             "[deg]",
             "0, 0");
  s.Document({"terrain.patches"},
             "`mujoco`: regions of their own tyre friction, `[[x_min, x_max, y_min, y_max, friction], ...]` "
             "[m, -] (an ice patch: friction 0.05)",
             "none");
  s.Document({"terrain.bumps.height", "terrain.bumps.spacing", "terrain.bumps.from", "terrain.bumps.to"},
             "`mujoco`: bumps across the x axis (cables, sills): their height [m] (0: none), spacing [m] "
             "and the x range they cover [m]",
             "0, 1, -5, 5");
  // The ground: numbers left out at their defaults.
  const std::pair<const char*, double TerrainOptions::*> numbers[] = {
      {"terrain.slope", &TerrainOptions::slope},           {"terrain.slope_heading", &TerrainOptions::slope_heading},
      {"terrain.bumps.height", &TerrainOptions::bump_height}, {"terrain.bumps.spacing", &TerrainOptions::bump_spacing},
      {"terrain.bumps.from", &TerrainOptions::bump_from},     {"terrain.bumps.to", &TerrainOptions::bump_to}};
  for (const auto& entry : numbers) {
    const auto field = entry.second;
    const double fallback = flat.*field;
    s.Add(
        entry.first, [field](Scenario& sc, const YAML::Node& n) { sc.terrain.*field = ToFiniteNumber(n); },
        [field, fallback](const Scenario& sc) {
          return sc.terrain.*field == fallback ? nlohmann::json(nullptr) : nlohmann::json(sc.terrain.*field);
        });
  }
  s.Add(
      "terrain.patches",
      [](Scenario& sc, const YAML::Node& n) {
        if (!n.IsSequence()) throw ValueError("must be a list of [x_min, x_max, y_min, y_max, friction] " + Got(n));
        sc.terrain.patches.clear();
        for (const auto& row : n) {
          if (!row.IsSequence() || row.size() != 5)
            throw ValueError("each patch must be [x_min, x_max, y_min, y_max, friction] " + Got(row));
          sc.terrain.patches.push_back({ToFiniteNumber(row[0]), ToFiniteNumber(row[1]), ToFiniteNumber(row[2]),
                                        ToFiniteNumber(row[3]), ToFiniteNumber(row[4])});
        }
      },
      [](const Scenario& sc) {
        if (sc.terrain.patches.empty()) return nlohmann::json(nullptr);
        nlohmann::json rows = nlohmann::json::array();
        for (const FrictionPatch& p : sc.terrain.patches) rows.push_back({p.x_min, p.x_max, p.y_min, p.y_max, p.friction});
        return rows;
      });
}

/// The real-time link's faults (core/faults.h): faults.*, each left out of
/// documents at its default (none).
void AddFaults(ScenarioKeys& s) {
  s.Document({"faults.loss", "faults.stale"},
             "`plant-server`, `hil`: the probability that a datagram (a state or a torque) is lost, and "
             "that a state repeats the last one sent [0, 1]",
             "0, 0");
  s.Document({"faults.jitter", "faults.jitter_distribution"},
             "`plant-server`, `hil`: the state's send delay [s], `uniform` on [0, jitter] or `exponential` "
             "of mean jitter (at most the period)",
             "0, `uniform`");
  s.Document({"faults.freeze_at", "faults.freeze_for", "faults.stick_at", "faults.stick_for"},
             "`plant-server`, `hil`: from a time [s], for a time [s] (0: never), the measurement sent stays "
             "the one before (frozen), and wheel 1's encoder count stops (stuck)",
             "0, 0, 0, 0");
  s.Document({"faults.controller_stop"},
             "`plant-server`, `hil`: from this time [s] the controller's torques are lost (it stopped "
             "answering; 0: never)",
             "0");
  s.Document({"faults.on_miss", "faults.decay_time", "faults.timeout"},
             "`plant-server`, `hil`: the drive's rule in a period without a command in time (`hold` the "
             "last, `zero`, `decay` with the time constant [s]), and after `timeout` [s] without one, zero "
             "torque (0: never)",
             "`hold`, 0.05, 0");
  const FaultOptions none;
  const std::pair<const char*, double FaultOptions::*> numbers[] = {
      {"faults.loss", &FaultOptions::loss},
      {"faults.jitter", &FaultOptions::jitter},
      {"faults.stale", &FaultOptions::stale},
      {"faults.freeze_at", &FaultOptions::freeze_at},
      {"faults.freeze_for", &FaultOptions::freeze_for},
      {"faults.stick_at", &FaultOptions::stick_at},
      {"faults.stick_for", &FaultOptions::stick_for},
      {"faults.controller_stop", &FaultOptions::controller_stop},
      {"faults.decay_time", &FaultOptions::decay_time},
      {"faults.timeout", &FaultOptions::timeout}};
  for (const auto& entry : numbers) {
    const auto field = entry.second;
    const double fallback = none.*field;
    s.Add(
        entry.first, [field](Scenario& sc, const YAML::Node& n) { sc.faults.*field = ToFiniteNumber(n); },
        [field, fallback](const Scenario& sc) {
          return sc.faults.*field == fallback ? nlohmann::json(nullptr) : nlohmann::json(sc.faults.*field);
        });
  }
  AddChoiceUnlessDefault(s, "faults.jitter_distribution", kJitterNames, JitterDistribution::kUniform,
                         [](auto& sc) -> auto& { return sc.faults.jitter_distribution; });
  AddChoiceUnlessDefault(s, "faults.on_miss", kMissRuleNames, MissRule::kHold,
                         [](auto& sc) -> auto& { return sc.faults.on_miss; });
}

ScenarioKeys BuildScenarioKeys() {
  ScenarioKeys s;
  s.Add(
      "name", [](Scenario& sc, const YAML::Node& n) { sc.name = ToText(n); },
      [](const Scenario& sc) { return nlohmann::json(sc.name); });
  s.Add(
      "description", [](Scenario& sc, const YAML::Node& n) { sc.description = ToText(n); },
      [](const Scenario& sc) { return sc.description.empty() ? nlohmann::json() : nlohmann::json(sc.description); });
  s.Document({"name", "description"},
             "labels in reports",
             "`custom`, empty");
  // The plant parameters of the registry (core/plant_registry.h).
  s.Document({"plant.r", "plant.b", "plant.d"}, "wheel radius, half track, look-ahead distance [m]");
  s.Document({"plant.m_c", "plant.m_w"}, "chassis mass, mass of one wheel [kg]");
  s.Document({"plant.I_zzc", "plant.I_zzw", "plant.I_yy"},
             "chassis yaw inertia about P0, wheel vertical inertia, wheel spin inertia [kg m^2]");
  s.Document({"plant.a"}, "chassis centre of mass ahead of P0 [m]");
  s.Document({"plant.F_v", "plant.F_s"}, "viscous [N m s/rad] and Coulomb [N m] friction per wheel");
  s.Document({"plant.tau_offset"}, "constant torque lost per wheel, added to friction [N m]");
  s.Document({"plant.friction"},
             "the wheel friction model (docs/model.md): `coulomb` (`F_s sign(omega)`), `tanh` (`F_s "
             "tanh(omega / coulomb_width)`), `stribeck` (the level falls from `F_static` at rest to `F_s`)");
  s.Document({"plant.coulomb_width"},
             "the width of `tanh` [rad/s], used by it only; setting it > 0 selects `tanh`, 0 selects "
             "`coulomb` (files written before models were named)");
  s.Document({"plant.F_static", "plant.stribeck_speed"},
             "`stribeck`: the level at rest per wheel [N m], the Stribeck speed `omega_s` [rad/s]");
  s.Document({"plant.F_turn"},
             "skid-steer turning resistance against the wheel-speed difference [N m] (docs/model.md)");
  s.Document({"plant.h11", "plant.h12", "plant.mca"},
             "the reduced inertia given directly (as identified); setting one makes `H` come from these "
             "instead of the masses",
             "from the masses");
  s.Document({"plant.contact.tyre_friction", "plant.contact.rolling_friction",
              "plant.contact.caster_friction"},
             "`mujoco`: the tyres' sliding friction per wheel [-] (also the traction metric's `mu` on both "
             "engines), their rolling friction [m], the casters' sliding friction [-] (0: frictionless)",
             "[1, 1], 0, 0");
  s.Document({"plant.contact.solref_time", "plant.contact.solref_damping", "plant.contact.solimp_min",
              "plant.contact.solimp_max", "plant.contact.solimp_width"},
             "`mujoco`: the contacts' softness, MuJoCo's `solref` [s, -] and `solimp` [-, -, m]",
             "0.02, 1, 0.9, 0.95, 0.001");
  s.Document({"plant.contact.caster_distance", "plant.contact.caster_clearance"},
             "the casters ahead of and behind `P0` [m] (also the static load split of the traction metric), "
             "their height above flat ground at rest [m]",
             "0.3, 0.001");
  AddPlatform(s, "plant", &Scenario::plant);
  AddEngine(s);
  s.Document({"nominal.*"},
             "the controller's model, same keys (not `plant.contact.*`, `plant.engine`, `plant.mjcf*`)",
             "Table 1 values, no friction; `r`, `b`, `d`, `a` default to the plant's");
  AddPlatform(s, "nominal", &Scenario::nominal);

  s.Document({"controller.type"},
             "`asmc` (paper, `mu` unbounded), `asmc-projected` (`mu` clamped too), `asmc-filtered`, "
             "`asmc-equivalent`, `smc` (fixed gains), `super-twisting`, `adaptive-super-twisting` "
             "(docs/model.md)");
  s.Add(
      "controller.type",
      [](Scenario& sc, const YAML::Node& n) {
        const std::string t = ToText(n);
        if (!IsLawName(t)) throw ValueError("must be one of " + LawNameList() + " " + Got(n));
        sc.controller.type = t;
      },
      [](const Scenario& sc) { return nlohmann::json(sc.controller.type); });
  AddPair(s, "controller.lambda", [](auto& sc) -> auto& { return sc.controller.lambda; });
  s.Document({"controller.lambda"}, "`Lambda` [1/s]");
  s.Document({"controller.gamma", "controller.epsilon"}, "adaptation rate [1/m], threshold on `|s|` [m/s]");
  s.Document({"controller.k_init", "controller.k_min", "controller.k_max"},
             "`mu(0)`, `K_min`, `K_max` [m/s^2]");
  s.Document({"controller.k"}, "fixed gains of `smc` [m/s^2]");
  s.Document({"controller.s_filter"},
             "time constant of the filter of `asmc-filtered` and `asmc-equivalent` [s]");
  s.Document({"controller.ueq_rate", "controller.ueq_margin", "controller.ueq_ratio"},
             "`asmc-equivalent`: the gain's rate [m/s^3], its margin above `|u_eq| / ratio` [m/s^2], the "
             "ratio in (0, 1)");
  s.Document({"controller.alpha", "controller.beta"}, "`super-twisting`: `k1` [m^0.5/s^1.5], `k2` [m/s^3]");
  s.Document({"controller.alpha_min", "controller.alpha_max", "controller.alpha_init",
              "controller.alpha_rate", "controller.ast_threshold", "controller.beta_ratio"},
             "`adaptive-super-twisting`: bounds and start of `alpha` [m^0.5/s^1.5], its rate [m^0.5/s^2.5], "
             "the threshold on `|s|` [m/s], `beta / alpha` [m^0.5/s^1.5]");
  // Every law's parameters, from its declarations (core/law.h).
  Laws::ForEach([&s](const auto* tag) {
    using L = std::remove_cv_t<std::remove_pointer_t<decltype(tag)>>;
    for (const auto& p : L::kParameters) {
      const auto member = p.value;
      AddPair(s, std::string("controller.") + p.name,
              [member](auto& sc) -> auto& { return sc.controller.template law<L>().*member; });
    }
  });
  s.Document({"controller.switching", "controller.width"},
             "`sign`, `sat` or `tanh`; boundary-layer width for `sat`/`tanh` [m/s]");
  AddChoice(s, "controller.switching", kSwitchingNames, [](auto& sc) -> auto& { return sc.controller.switching; });
  AddNumber(s, "controller.width", [](auto& sc) -> auto& { return sc.controller.width; });
  s.Document({"controller.friction_compensation"}, "add `nominal.F_v omega + nominal.F_s sign(omega)`");
  AddBool(s, "controller.friction_compensation",
          [](auto& sc) -> auto& { return sc.controller.friction_compensation; });

  s.Document({"trajectory.type"}, "`infinity`, `circle` or `waypoints`");
  s.Document({"trajectory.amplitude", "trajectory.period", "trajectory.center", "trajectory.start_time"},
             "`A` [m], `P` [s], centre [m], start [s]");
  AddChoice(s, "trajectory.type", kTrajectoryTypeNames, [](auto& sc) -> auto& { return sc.trajectory.type; });
  AddNumber(s, "trajectory.amplitude", [](auto& sc) -> auto& { return sc.trajectory.shape.amplitude; });
  AddNumber(s, "trajectory.period", [](auto& sc) -> auto& { return sc.trajectory.shape.period; });
  AddNumber(s, "trajectory.start_time", [](auto& sc) -> auto& { return sc.trajectory.shape.start_time; });
  s.Add(
      "trajectory.center",
      [](Scenario& sc, const YAML::Node& n) {
        const auto p = ToPair(n);
        sc.trajectory.shape.center[0] = p[0];
        sc.trajectory.shape.center[1] = p[1];
      },
      [](const Scenario& sc) {
        return nlohmann::json::array({sc.trajectory.shape.center[0], sc.trajectory.shape.center[1]});
      });
  s.Add("trajectory.file", [](Scenario& sc, const YAML::Node& n) { sc.trajectory.file = ToText(n); });
  s.Document({"trajectory.file"},
             "waypoint CSV with columns `t,x,y` (relative to the scenario file)",
             "-");
  s.Document({"trajectory.waypoints"},
             "the waypoints inline, `[[t, x, y], ...]` (what a gain file records)",
             "-");
  // The waypoints themselves, so that a document needs no waypoint file.
  s.Add(
      "trajectory.waypoints",
      [](Scenario& sc, const YAML::Node& n) {
        if (!n.IsSequence() || n.size() < 2) throw ValueError("must be a list of at least 2 [t, x, y] " + Got(n));
        auto& tr = sc.trajectory;
        tr.t.clear(), tr.x.clear(), tr.y.clear();
        for (const auto& row : n) {
          if (!row.IsSequence() || row.size() != 3) throw ValueError("each waypoint must be [t, x, y] " + Got(row));
          tr.t.push_back(ToFiniteNumber(row[0]));
          tr.x.push_back(ToFiniteNumber(row[1]));
          tr.y.push_back(ToFiniteNumber(row[2]));
          if (tr.t.size() > 1 && !(tr.t.back() > tr.t[tr.t.size() - 2]))
            throw ValueError("waypoint times must increase " + Got(row[0]));
        }
      },
      [](const Scenario& sc) {
        if (sc.trajectory.type != TrajectoryType::kWaypoints) return nlohmann::json(nullptr);
        nlohmann::json rows = nlohmann::json::array();
        for (std::size_t k = 0; k < sc.trajectory.t.size(); ++k)
          rows.push_back({sc.trajectory.t[k], sc.trajectory.x[k], sc.trajectory.y[k]});
        return rows;
      });

  s.Document({"simulation.duration", "simulation.control_period", "simulation.substeps"},
             "`T` [s], `Ts` [s], RK4 steps per `Ts`");
  AddNumber(s, "simulation.duration", [](auto& sc) -> auto& { return sc.simulation.duration; });
  AddNumber(s, "simulation.control_period", [](auto& sc) -> auto& { return sc.simulation.control_period; });
  AddCount(s, "simulation.substeps", 1, 10000, [](auto& sc) -> auto& { return sc.simulation.substeps; });
  s.Document({"simulation.torque_limit"}, "per-wheel limit [N m], or `none`");
  AddLimit(s, "simulation.torque_limit", [](auto& sc) -> auto& { return sc.simulation.torque_limit; }, false,
           "a number > 0, or none for no limit");
  s.Document({"simulation.delay"}, "samples between a command and its application (0 to 32; `true` is 1)");
  // A delay in whole samples; true and false stay as 1 and 0.
  s.Add(
      "simulation.delay",
      [](Scenario& sc, const YAML::Node& n) {
        if (n.IsScalar() && (n.Scalar() == "true" || n.Scalar() == "false")) {
          sc.simulation.delay = n.Scalar() == "true" ? 1 : 0;
          return;
        }
        long v = -1;
        try {
          v = ToInteger(n);
        } catch (const ValueError&) {
        }
        if (v < 0 || v > kMaxDelay)
          throw ValueError("must be a whole number of samples in [0, " + std::to_string(kMaxDelay) +
                           "], or true (1) / false (0) " + Got(n));
        sc.simulation.delay = static_cast<int>(v);
      },
      [](const Scenario& sc) { return nlohmann::json(sc.simulation.delay); });
  s.Document({"simulation.encoder.ticks", "simulation.encoder.bandwidth"},
             "wheel encoders: ticks per revolution (0: an ideal speed sensor), the first-order filter of "
             "their differenced speed [Hz] (0: none)");
  AddCount(s, "simulation.encoder.ticks", 0, 100000000, [](auto& sc) -> auto& { return sc.simulation.encoder.ticks; });
  AddNumber(s, "simulation.encoder.bandwidth", [](auto& sc) -> auto& { return sc.simulation.encoder.bandwidth; });
  s.Document({"simulation.actuator.lag", "simulation.actuator.rate_limit"},
             "the drive: first-order time constant [s] (0: ideal), torque rate limit [N m/s] or `none`");
  AddNumber(s, "simulation.actuator.lag", [](auto& sc) -> auto& { return sc.simulation.actuator.lag; });
  AddLimit(s, "simulation.actuator.rate_limit", [](auto& sc) -> auto& { return sc.simulation.actuator.rate_limit; },
           false, "a number > 0 N m/s, or none for no limit");
  s.Document({"simulation.events.load_time", "simulation.events.load_fraction"},
             "one run's load change: from this time [s] (`none`: no change) the cart's mass and inertia are "
             "`1 + fraction` times theirs");
  // One run's events: a time, or none for no event.
  AddLimit(s, "simulation.events.load_time", [](auto& sc) -> auto& { return sc.simulation.events.load_time; }, true,
           "a time >= 0 s, or none for no event");
  AddNumber(s, "simulation.events.load_fraction", [](auto& sc) -> auto& { return sc.simulation.events.load_fraction; });
  s.Document({"simulation.events.terrain_time", "simulation.events.terrain_coulomb",
              "simulation.events.terrain_viscous"},
             "one run's terrain change: from this time [s] both wheels' `F_s` [N m] and `F_v` [N m s] grow "
             "by these");
  AddLimit(s, "simulation.events.terrain_time", [](auto& sc) -> auto& { return sc.simulation.events.terrain_time; },
           true, "a time >= 0 s, or none for no event");
  AddNumber(s, "simulation.events.terrain_coulomb",
            [](auto& sc) -> auto& { return sc.simulation.events.terrain_coulomb; });
  AddNumber(s, "simulation.events.terrain_viscous",
            [](auto& sc) -> auto& { return sc.simulation.events.terrain_viscous; });
  s.Document({"simulation.divergence_bound", "simulation.speed_bound"},
             "`|e|` [m] and `|omega_i|` [rad/s] that end a run as diverged");
  AddNumber(s, "simulation.divergence_bound", [](auto& sc) -> auto& { return sc.simulation.divergence_bound; });
  AddNumber(s, "simulation.speed_bound", [](auto& sc) -> auto& { return sc.simulation.speed_bound; });
  s.Document({"simulation.noise.seed", "simulation.noise.position", "simulation.noise.heading",
              "simulation.noise.wheel_angle", "simulation.noise.wheel_speed"},
             "seeded Gaussian sensor noise, standard deviations [m, rad, rad, rad/s]");
  AddSeed(s, "simulation.noise.seed", [](auto& sc) -> auto& { return sc.simulation.noise.seed; });
  AddNumber(s, "simulation.noise.position", [](auto& sc) -> auto& { return sc.simulation.noise.position; });
  AddNumber(s, "simulation.noise.heading", [](auto& sc) -> auto& { return sc.simulation.noise.heading; });
  AddNumber(s, "simulation.noise.wheel_angle", [](auto& sc) -> auto& { return sc.simulation.noise.wheel_angle; });
  AddNumber(s, "simulation.noise.wheel_speed", [](auto& sc) -> auto& { return sc.simulation.noise.wheel_speed; });

  s.Document({"simulation.pose"},
             "where the controller's pose comes from: `truth` (the plant's, with `simulation.noise`) or "
             "`odometry` (dead reckoning from the wheel angles it reads, with `nominal.r` and `nominal.b`: "
             "slip becomes a pose error it cannot see)",
             "`truth`");
  AddChoiceUnlessDefault(s, "simulation.pose", kPoseSourceNames, PoseSource::kTruth,
                         [](auto& sc) -> auto& { return sc.simulation.pose; });
  s.Document({"initial.x", "initial.y", "initial.phi", "initial.omega"},
             "initial pose of P0 and wheel speeds");
  AddNumber(s, "initial.x", [](auto& sc) -> auto& { return sc.initial.x; });
  AddNumber(s, "initial.y", [](auto& sc) -> auto& { return sc.initial.y; });
  AddNumber(s, "initial.phi", [](auto& sc) -> auto& { return sc.initial.phi; });
  s.Add(
      "initial.omega",
      [](Scenario& sc, const YAML::Node& n) {
        const auto p = ToPair(n);
        sc.initial.omega[0] = p[0];
        sc.initial.omega[1] = p[1];
      },
      [](const Scenario& sc) { return nlohmann::json::array({sc.initial.omega[0], sc.initial.omega[1]}); });

  s.Document({"metrics.convergence_tolerance", "metrics.reaching_tolerance"},
             "see docs/metrics.md [m], [m/s]");
  AddNumber(s, "metrics.convergence_tolerance", [](auto& sc) -> auto& { return sc.metrics.convergence_tolerance; });
  AddNumber(s, "metrics.reaching_tolerance", [](auto& sc) -> auto& { return sc.metrics.reaching_tolerance; });

  s.Document({"ensemble.size", "ensemble.seed", "ensemble.corners"},
             "random members, seed, add the 32 box corners");
  AddCount(s, "ensemble.size", 0, 1000000, [](auto& sc) -> auto& { return sc.ensemble.size; });
  AddSeed(s, "ensemble.seed", [](auto& sc) -> auto& { return sc.ensemble.seed; });
  AddBool(s, "ensemble.corners", [](auto& sc) -> auto& { return sc.ensemble.corners; });
  s.Document({"ensemble.m_c", "ensemble.I_zzc", "ensemble.I_yy", "ensemble.F_v", "ensemble.F_s"},
             "uniform ranges `[low, high]` (the paper's box); friction drawn per wheel");
  s.Document({"ensemble.tau_offset", "ensemble.F_turn", "ensemble.m_w", "ensemble.I_zzw", "ensemble.a",
              "ensemble.F_static"},
             "further uniform ranges `[low, high]` (per-wheel values drawn per wheel)",
             "not drawn");
  s.Document({"ensemble.contact.tyre_friction", "ensemble.contact.rolling_friction",
              "ensemble.contact.caster_friction", "ensemble.contact.solref_time",
              "ensemble.contact.solref_damping", "ensemble.contact.caster_clearance"},
             "the contact drawn per member, uniform ranges `[low, high]` (the tyre friction per wheel)",
             "not drawn");
  // A box range for any parameter of the registry a box can draw, or none.
  for (const PlantParameter& p : PlantParameters()) {
    if (!p.in_box) continue;
    const std::string key = p.key;
    const bool contact = p.contact;  // left out of documents when not drawn
    s.Add(
        "ensemble." + key,
        [key](Scenario& sc, const YAML::Node& n) {
          if (n.IsNull() || (n.IsScalar() && n.Scalar() == "none")) {
            sc.ensemble.box.ranges.erase(key);
            return;
          }
          if (!n.IsSequence() || n.size() != 2) throw ValueError("must be a list [low, high], or none " + Got(n));
          sc.ensemble.box.ranges[key] = Range{ToFiniteNumber(n[0]), ToFiniteNumber(n[1])};
        },
        [key, contact](const Scenario& sc) {
          const Range* r = sc.ensemble.box.Find(key);
          if (!r && contact) return nlohmann::json(nullptr);
          return r ? nlohmann::json::array({r->lo, r->hi}) : nlohmann::json("none");
        });
  }
  s.Document({"ensemble.control_period"},
             "a control period per member, drawn uniformly from `[low, high]` [s]; a number for one period; "
             "`none` for `simulation.control_period`",
             "none");
  // Per-member control period: [low, high] drawn uniformly, a number for one
  // period, or none for the simulation's.
  s.Add(
      "ensemble.control_period",
      [](Scenario& sc, const YAML::Node& n) {
        if (n.IsNull() || (n.IsScalar() && n.Scalar() == "none")) {
          sc.ensemble.control_period = {0.0, 0.0};
        } else if (n.IsScalar()) {
          const double v = ToFiniteNumber(n);
          sc.ensemble.control_period = {v, v};
        } else if (n.IsSequence() && n.size() == 2) {
          sc.ensemble.control_period = {ToFiniteNumber(n[0]), ToFiniteNumber(n[1])};
        } else {
          throw ValueError("must be [low, high] in s, a number, or none " + Got(n));
        }
      },
      [](const Scenario& sc) {
        const Range& r = sc.ensemble.control_period;
        return sc.ensemble.DrawsControlPeriod() ? nlohmann::json::array({r.lo, r.hi}) : nlohmann::json(nullptr);
      });
  s.Document({"ensemble.events.load_time", "ensemble.events.load_fraction", "ensemble.events.terrain_time",
              "ensemble.events.terrain_coulomb", "ensemble.events.terrain_viscous"},
             "events drawn per member, uniformly on `[low, high]` (a number for one value, `none` for no "
             "such event); they replace `simulation.events`",
             "none");
  // Events drawn per member: [low, high], or none for no such event.
  const std::pair<const char*, Range EnsembleSpec::*> event_ranges[] = {
      {"load_time", &EnsembleSpec::load_time},
      {"load_fraction", &EnsembleSpec::load_fraction},
      {"terrain_time", &EnsembleSpec::terrain_time},
      {"terrain_coulomb", &EnsembleSpec::terrain_coulomb},
      {"terrain_viscous", &EnsembleSpec::terrain_viscous}};
  for (const auto& entry : event_ranges) {
    // A copy: clang 14 cannot capture a structured binding.
    const auto field = entry.second;
    const char* name = entry.first;
    const bool is_time = std::string(name).ends_with("_time");
    s.Add(
        std::string("ensemble.events.") + name,
        [field](Scenario& sc, const YAML::Node& n) {
          if (n.IsNull() || (n.IsScalar() && n.Scalar() == "none")) {
            sc.ensemble.*field = {0.0, 0.0};
          } else if (n.IsScalar()) {
            const double v = ToFiniteNumber(n);
            sc.ensemble.*field = {v, v};
          } else if (n.IsSequence() && n.size() == 2) {
            sc.ensemble.*field = {ToFiniteNumber(n[0]), ToFiniteNumber(n[1])};
          } else {
            throw ValueError("must be [low, high], a number, or none " + Got(n));
          }
        },
        [field, is_time](const Scenario& sc) {
          const Range& r = sc.ensemble.*field;
          if (is_time ? !(r.hi > 0.0) : (r.lo == 0.0 && r.hi == 0.0)) return nlohmann::json(nullptr);
          return nlohmann::json::array({r.lo, r.hi});
        });
  }
  s.Document({"ensemble.gaussian"},
             "an identified estimate and its covariance `{names, mean, covariance, source}` to draw plants "
             "from instead of the box (what `--plant params.json` sets)",
             "none");
  // An identified estimate and its covariance (asmc identify), inline.
  s.Add(
      "ensemble.gaussian",
      [](Scenario& sc, const YAML::Node& n) {
        if (!n.IsMap()) throw ValueError("must be a map with names, mean, covariance " + Got(n));
        GaussianUncertainty g;
        try {
          g.names = n["names"].as<std::vector<std::string>>();
          g.mean = n["mean"].as<std::vector<double>>();
          g.covariance = n["covariance"].as<std::vector<double>>();
          if (n["source"]) g.source = n["source"].as<std::string>();
        } catch (const YAML::Exception&) {
          throw ValueError("must be a map with names (text list), mean and covariance (number lists)");
        }
        if (std::string m = g.Validate(); !m.empty()) throw ValueError(m);
        sc.ensemble.gaussian = g;
      },
      [](const Scenario& sc) {
        const GaussianUncertainty& g = sc.ensemble.gaussian;
        if (!g.Enabled()) return nlohmann::json(nullptr);
        return nlohmann::json{{"names", g.names}, {"mean", g.mean}, {"covariance", g.covariance}, {"source", g.source}};
      });

  AddTerrain(s);
  AddFaults(s);

  s.Document({"record.excitation"},
             "`multisine`, `chirp`, `prbs` (open loop; `prbs`: a random sign per wheel held for 1 / (2 "
             "f_max)) or `closed-loop`, for `asmc simulate --record-log`");
  AddChoice(s, "record.excitation", kExcitationTypeNames, [](auto& sc) -> auto& { return sc.record.excitation; });
  s.Document({"record.amplitude", "record.f_min", "record.f_max", "record.components", "record.offset"},
             "torque scale [N m], band [Hz], number of sines, constant torque per wheel [N m]");
  AddNumber(s, "record.amplitude", [](auto& sc) -> auto& { return sc.record.amplitude; });
  AddNumber(s, "record.f_min", [](auto& sc) -> auto& { return sc.record.f_min; });
  AddNumber(s, "record.f_max", [](auto& sc) -> auto& { return sc.record.f_max; });
  AddCount(s, "record.components", 1, 1000, [](auto& sc) -> auto& { return sc.record.components; });
  s.Add(
      "record.offset",
      [](Scenario& sc, const YAML::Node& n) {
        const auto p = ToPair(n);
        sc.record.offset[0] = p[0];
        sc.record.offset[1] = p[1];
      },
      [](const Scenario& sc) { return nlohmann::json::array({sc.record.offset[0], sc.record.offset[1]}); });
  s.Document({"record.sample_rate", "record.duration", "record.substeps"},
             "log rate [Hz] (torque held between samples), length [s], RK4 steps per sample");
  AddNumber(s, "record.sample_rate", [](auto& sc) -> auto& { return sc.record.sample_rate; });
  AddNumber(s, "record.duration", [](auto& sc) -> auto& { return sc.record.duration; });
  AddCount(s, "record.substeps", 1, 10000, [](auto& sc) -> auto& { return sc.record.substeps; });
  s.Document({"record.encoder_counts", "record.speed_noise", "record.speed_quantum", "record.torque_noise",
              "record.seed"},
             "angle quantisation [counts/rev, 0 = none], Gaussian speed noise [rad/s], speed quantisation "
             "[rad/s], torque noise [N m], seed");
  AddNumber(s, "record.encoder_counts", [](auto& sc) -> auto& { return sc.record.encoder_counts; });
  AddNumber(s, "record.speed_noise", [](auto& sc) -> auto& { return sc.record.speed_noise; });
  AddNumber(s, "record.speed_quantum", [](auto& sc) -> auto& { return sc.record.speed_quantum; });
  AddNumber(s, "record.torque_noise", [](auto& sc) -> auto& { return sc.record.torque_noise; });
  AddSeed(s, "record.seed", [](auto& sc) -> auto& { return sc.record.seed; });
  return s;
}


}  // namespace

const ConfigSchema<Scenario>& ScenarioSchema() {
  static const ScenarioKeys schema = BuildScenarioKeys();
  return schema;
}

std::vector<std::string> BuiltinScenarioNames() {
  std::vector<std::string> names;
  for (const auto& b : BuiltinScenarios()) names.emplace_back(b.name);
  return names;
}

std::string BuiltinScenarioText(const std::string& name) {
  for (const auto& b : BuiltinScenarios())
    if (name == b.name) return b.text;
  return {};
}

void LoadWaypoints(const std::string& path, TrajectoryConfig& config) {
  const CsvTable table = ReadCsv(path, "waypoint file");
  const int ct = table.Column("t"), cx = table.Column("x"), cy = table.Column("y");
  if (ct < 0 || cx < 0 || cy < 0)
    throw MakeInputError(path, "waypoint file needs columns t, x, y (found: " + table.HeaderList() + ")");
  if (table.rows.size() < 2) throw MakeInputError(path, "waypoint file needs at least 2 rows");
  config.t.clear();
  config.x.clear();
  config.y.clear();
  for (std::size_t k = 0; k < table.rows.size(); ++k) {
    const auto& row = table.rows[k];
    if (k > 0 && !(row[ct] > config.t.back()))
      throw MakeInputError(path, "line " + std::to_string(table.line[k]) +
                                     ": time must increase (t = " + std::to_string(row[ct]) + " after " +
                                     std::to_string(config.t.back()) + ")");
    config.t.push_back(row[ct]);
    config.x.push_back(row[cx]);
    config.y.push_back(row[cy]);
  }
}

nlohmann::json ScenarioDocument(const Scenario& scenario) { return ScenarioSchema().ToDocument(scenario); }

std::string DescribeConditions(const Scenario& sc) {
  std::ostringstream os;
  os.precision(4);
  const auto& n = sc.simulation.noise;
  os << "scenario " << sc.name << ": ";
  if (n.Enabled())
    os << "noise " << n.position * 1e3 << " mm / " << n.heading << " rad / " << n.wheel_angle << " rad / "
       << n.wheel_speed << " rad/s";
  else
    os << "no noise";
  const SimOptions& sim = sc.simulation;
  if (sim.delay == 0)
    os << ", no delay";
  else
    os << ", " << (sim.delay == 1 ? std::string("one") : std::to_string(sim.delay)) << "-sample delay";
  if (sim.encoder.Enabled()) {
    os << ", encoders " << sim.encoder.ticks << " ticks/rev";
    if (sim.encoder.bandwidth > 0.0) os << " filtered at " << sim.encoder.bandwidth << " Hz";
  }
  if (sim.actuator.lag > 0.0) os << ", drive lag " << sim.actuator.lag * 1e3 << " ms";
  if (std::isfinite(sim.actuator.rate_limit)) os << ", torque rate limit " << sim.actuator.rate_limit << " N m/s";
  const EnsembleSpec& ens = sc.ensemble;
  if (ens.DrawsLoad())
    os << ", load change [" << ens.load_fraction.lo * 100 << ", " << ens.load_fraction.hi * 100 << "] % at ["
       << ens.load_time.lo << ", " << ens.load_time.hi << "] s";
  else if (std::isfinite(sim.events.load_time))
    os << ", load change " << sim.events.load_fraction * 100 << " % at " << sim.events.load_time << " s";
  if (ens.DrawsTerrain())
    os << ", terrain change F_s +[" << ens.terrain_coulomb.lo << ", " << ens.terrain_coulomb.hi << "] N m at ["
       << ens.terrain_time.lo << ", " << ens.terrain_time.hi << "] s";
  else if (std::isfinite(sim.events.terrain_time))
    os << ", terrain change F_s +" << sim.events.terrain_coulomb << " N m at " << sim.events.terrain_time << " s";
  os << ", torque limit ";
  if (std::isfinite(sc.simulation.torque_limit))
    os << sc.simulation.torque_limit << " N m";
  else
    os << "none";
  if (sc.ensemble.DrawsControlPeriod())
    os << ", Ts drawn from [" << sc.ensemble.control_period.lo * 1e3 << ", " << sc.ensemble.control_period.hi * 1e3
       << "] ms";
  else
    os << ", Ts " << sc.simulation.control_period * 1e3 << " ms";
  if (sc.ensemble.gaussian.Enabled()) {
    os << ", plants from the identified estimate " << sc.ensemble.gaussian.source;
  } else {
    for (const auto& [p, r] : sc.ensemble.box.Ordered())
      if (!p->contact) os << ", " << p->key << " [" << r.lo << ", " << r.hi << "]" << (p->key == "m_c" ? " kg" : "");
  }
  os << ", horizon " << sc.simulation.duration << " s";
  // The engine every figure comes from, when it is not the tuner's own.
  if (sc.contact.engine != PlantEngine::kReduced) {
    const ContactParams& k = sc.plant.contact;
    os << "; plant engine " << ToString(sc.contact.engine);
    if (!sc.contact.mjcf.empty())
      os << " (model " << sc.contact.mjcf << ")";
    else
      os << " (tyre friction " << k.tyre_friction[0] << " / " << k.tyre_friction[1] << ", caster friction "
         << k.caster_friction << ")";
    const TerrainOptions& g = sc.terrain;
    if (g.slope > 0.0) os << ", slope " << g.slope << " deg";
    if (!g.patches.empty()) os << ", " << g.patches.size() << " friction patch" << (g.patches.size() > 1 ? "es" : "");
    if (g.bump_height > 0.0) os << ", bumps " << g.bump_height * 1e3 << " mm every " << g.bump_spacing << " m";
    for (const auto& [p, r] : sc.ensemble.box.Ordered())
      if (p->contact) os << ", " << p->key << " [" << r.lo << ", " << r.hi << "]";
  }
  if (sc.simulation.pose != PoseSource::kTruth) os << "; pose from odometry";
  return os.str();
}

namespace {

/// The value at a dotted key of a document, null when absent.
nlohmann::json AtKey(const nlohmann::json& doc, const std::string& key) {
  const nlohmann::json* node = &doc;
  std::size_t start = 0;
  for (;;) {
    const std::size_t dot = key.find('.', start);
    const std::string part = key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (!node->is_object() || !node->contains(part)) return nullptr;
    node = &(*node)[part];
    if (dot == std::string::npos) return *node;
    start = dot + 1;
  }
}

std::string Show(const nlohmann::json& v) { return v.is_null() ? "unset" : v.dump(); }

/// The recorded conditions of a gain file, or null; checks a --scenario
/// named beside them against the scenario they were recorded for.
nlohmann::json RecordedConditions(const ScenarioRequest& request, const GainsFile& gains) {
  if (!gains.HasConditions() || request.conditions == "scenario") return nullptr;
  const nlohmann::json& c = gains.conditions();
  if (request.scenario_given) {
    const std::string name = c["scenario"].value("name", "");
    const std::string source = c.value("scenario_source", "");
    if (request.scenario != name && request.scenario != source && "builtin:" + request.scenario != source)
      throw MakeInputError("--scenario", "'" + request.scenario + "' conflicts with the conditions " +
                                             request.gains_file + " was tuned under (scenario '" + name +
                                             "'); drop --scenario to use them, or add --conditions scenario "
                                             "to use '" + request.scenario + "' as it is");
  }
  return c;
}

}  // namespace

namespace {

/// --inflate: the Gaussian of an identified plant widened K times; and a
/// note when some parameter's spread is far below what a real platform's
/// plausibly is (under 1 % of its value: effectively a single plant).
void InflateEnsemble(const ScenarioRequest& request, GaussianUncertainty& g, std::vector<std::string>& notes) {
  if (!g.Enabled()) return;
  const std::size_t n = g.names.size();
  if (request.inflate) {
    const double k = *request.inflate;
    if (!(k > 0.0 && k <= 1e6))
      throw InputError("--inflate: must be a number in (0, 1000000] (got " + FormatNumber(k) + ")");
    for (double& c : g.covariance) c *= k * k;
    char text[64];
    std::snprintf(text, sizeof text, " (standard deviations x %g)", k);
    g.source += text;
  }
  std::string narrow;
  for (std::size_t i = 0; i < n; ++i) {
    const double sd = std::sqrt(std::max(0.0, g.covariance[i * n + i]));
    const double rel = std::abs(g.mean[i]) > 0.0 ? sd / std::abs(g.mean[i]) : 1.0;
    if (rel < 0.01) {
      char item[128];
      std::snprintf(item, sizeof item, "%s%s %.2g %%", narrow.empty() ? "" : ", ", g.names[i].c_str(), 100.0 * rel);
      narrow += item;
    }
  }
  if (!narrow.empty())
    notes.push_back("the ensemble from " + request.plant_file +
                    " is nearly a single plant: standard deviation / value " + narrow +
                    "; a real platform's parameters plausibly vary far more (load, tyres, floor): widen it with "
                    "--inflate K");
}

/// `--plant` without recorded conditions: the problem around the identified
/// robot. The controller's model is its estimate (unless --nominal), the
/// torque limit its own (unless --set), and the reference's time is
/// stretched where exact tracking by the estimate would ask more than half
/// its speed limit or half the torque its Coulomb floor leaves (unless --set
/// names the period, the waypoints or the duration).
void FitToRobot(const ScenarioRequest& request, const RobotLimits& limits, LoadedScenario& loaded) {
  Scenario& sc = loaded.scenario;
  const std::string& file = request.plant_file;
  auto by_set = [&](const char* key) {
    const auto where = loaded.provenance.find(key);
    return where != loaded.provenance.end() && where->second == "--set";
  };
  if (request.nominal_file.empty()) {
    const double d = sc.nominal.d;
    ApplyParamsFile(file, sc.nominal, nullptr);
    sc.nominal.d = d;
    for (const PlantParameter& p : PlantParameters())
      if (!p.derived) loaded.provenance["nominal." + std::string(p.key)] = file;
    loaded.notes.push_back("the controller's model is the estimate in " + file + " (--nominal gives another)");
  }
  if (limits.torque > 0.0 && !by_set("simulation.torque_limit") && sc.simulation.torque_limit > limits.torque) {
    sc.simulation.torque_limit = limits.torque;
    loaded.provenance["simulation.torque_limit"] = file;
  }
  if (by_set("trajectory.period") || by_set("trajectory.waypoints") || by_set("trajectory.file") ||
      by_set("simulation.duration"))
    return;
  if (const Problem problem = sc.Validate()) return;  // reported by the caller, keyed
  double s = 1.0;
  try {
    s = TimeScaleFor(sc, sc.plant, limits);
  } catch (const std::invalid_argument& e) {
    throw MakeInputError(file, std::string("the identified robot cannot follow scenario '") + sc.name +
                                   "' within its limits: " + e.what());
  }
  ScaleTime(sc, s);
  for (const char* key : {"trajectory.period", "trajectory.start_time", "trajectory.waypoints", "simulation.duration"})
    loaded.provenance[key] = file;
  const ReferenceDemand demand = DemandOf(sc, sc.plant);
  loaded.notes.push_back(
      "the reference is fitted to the robot in " + file + ": its time x " + FormatNumber("%.3g", s) +
      " (duration " + FormatNumber("%.4g", sc.simulation.duration) + " s); exact tracking by the estimate peaks at " +
      FormatNumber("%.3g", std::max(demand.PeakSpeed(0), demand.PeakSpeed(1))) + " rad/s (limit " +
      (limits.speed > 0.0 ? FormatNumber("%.3g", limits.speed) : std::string("none")) + ") and " +
      FormatNumber("%.3g", std::max(demand.PeakTorque(0), demand.PeakTorque(1))) + " N m (limit " +
      (limits.torque > 0.0 ? FormatNumber("%.3g", limits.torque) : std::string("none")) +
      "); --set trajectory.period (or trajectory.waypoints, or simulation.duration) keeps a time of your own");
}

}  // namespace

std::vector<OptionRow> ScenarioRows(ScenarioRequest& req, bool with_gains) {
  std::vector<OptionRow> rows = {
      {"--scenario",
       "built-in scenario name (paper-infinity, paper-circle) or YAML file; with a gain file that records its "
       "conditions, those are the scenario",
       &req.scenario, Path()},
      {"--conditions", "with a gain file: recorded (its tuning conditions, the default) or scenario (--scenario as is)",
       &req.conditions},
      {"--set", "override a scenario key, e.g. --set controller.switching=sat (repeatable)", &req.sets},
      {"--engine",
       "the plant's engine: reduced (the tuner's model) or mujoco (contact physics, docs/contact.md); the same as "
       "--set plant.engine=NAME",
       &req.engine},
      {"--plant", "identified params.json as the true plant (and its covariance as the ensemble)", &req.plant_file,
       Path()},
      {"--inflate", "with --plant: the ensemble's standard deviations times K (default: as identified, K = 1)",
       &req.inflate, Number(0.0, 1e6, true)},
      {"--nominal", "identified params.json as the controller's model", &req.nominal_file, Path()},
  };
  if (with_gains) rows.push_back({"--gains", "gain-set JSON (as written by asmc tune)", &req.gains_file, Path()});
  return rows;
}

std::vector<OptionRow> FaultRows(ScenarioRequest& req) {
  static const std::vector<std::array<const char*, 3>> kFlags = {
      {"--loss", "faults.loss", "probability that a datagram (the state, or the torque back) is lost"},
      {"--jitter", "faults.jitter", "the state leaves late by up to this delay [s] (below the period)"},
      {"--jitter-distribution", "faults.jitter_distribution", "uniform on [0, jitter], or exponential of mean jitter"},
      {"--stale", "faults.stale", "probability that the state sent repeats the one before"},
      {"--freeze-at", "faults.freeze_at", "time [s] from which the measurement sent stays the one before"},
      {"--freeze-for", "faults.freeze_for", "for this long [s]"},
      {"--stick-at", "faults.stick_at", "time [s] from which wheel 1's encoder count stops"},
      {"--stick-for", "faults.stick_for", "for this long [s]"},
      {"--controller-stop", "faults.controller_stop", "time [s] from which the controller's torques are lost"},
      {"--on-miss", "faults.on_miss", "the drive's rule in a period without a command in time: hold, zero or decay"},
      {"--decay-time", "faults.decay_time", "with --on-miss decay: its time constant [s]"},
      {"--timeout", "faults.timeout", "after this long [s] without a command in time, zero torque until one comes"}};
  std::vector<OptionRow> rows;
  for (const auto& [flag, key, help] : kFlags) {
    auto& slot = req.key_flags[flag];
    slot.first = key;
    rows.push_back({flag, std::string(help) + " (the scenario key " + key + ")", &slot.second});
  }
  return rows;
}

std::vector<InputPath> ScenarioInputs(const ScenarioRequest& request) {
  const bool builtin = !BuiltinScenarioText(request.scenario).empty();
  return {{"--scenario", builtin ? std::string() : request.scenario},
          {"--gains", request.gains_file},
          {"--plant", request.plant_file},
          {"--nominal", request.nominal_file}};
}

LoadedScenario LoadScenario(const ScenarioRequest& request) {
  if (request.conditions != "recorded" && request.conditions != "scenario")
    throw InputError("--conditions: must be recorded or scenario (got '" + request.conditions + "')");
  LoadedScenario loaded;
  GainsFile gains;
  if (!request.gains_file.empty()) gains = ReadGainsFile(request.gains_file);
  loaded.recorded = RecordedConditions(request, gains);
  const ScenarioKeys& schema = ScenarioSchema();
  std::string base_dir = fs::current_path().string();
  Scenario& sc = loaded.scenario;
  if (!loaded.recorded.is_null()) {
    loaded.source = request.gains_file + " (recorded conditions)";
    schema.ApplyDocument(sc, ParseYaml(loaded.recorded["scenario"].dump(), loaded.source), loaded.source,
                         loaded.provenance, "conditions.scenario.");
    loaded.notes.push_back("using the conditions " + request.gains_file + " records (scenario '" + sc.name +
                           "' as tuned: noise, delay, torque limit, control periods, box); --conditions scenario "
                           "sets them aside");
  } else {
    std::string text = BuiltinScenarioText(request.scenario);
    if (!text.empty()) {
      loaded.source = "builtin:" + request.scenario;
    } else {
      std::error_code ec;
      const bool inline_document = InlineDocuments::Find(request.scenario) != nullptr;
      if (!inline_document && !fs::exists(request.scenario, ec)) {
        std::string names;
        for (const auto& n : BuiltinScenarioNames()) names += (names.empty() ? "" : ", ") + n;
        throw MakeInputError(request.scenario,
                             "no such scenario file, and not a built-in scenario (built-in: " + names + ")");
      }
      text = ReadTextFile(request.scenario, "scenario file");
      loaded.source = request.scenario;
      if (!inline_document) base_dir = fs::absolute(request.scenario).parent_path().string();
    }
    schema.ApplyDocument(sc, ParseYaml(text, loaded.source), loaded.source, loaded.provenance);
    if (gains.HasConditions())
      loaded.notes.push_back("--conditions scenario: the conditions " + request.gains_file +
                             " records are set aside; this is scenario '" + sc.name + "' as it is");
    else if (!request.gains_file.empty())
      loaded.notes.push_back(request.gains_file + " records no tuning conditions (an older gain file): using '" +
                             sc.name + "' as it is");
  }
  for (const ScenarioLayer& layer : request.layers)
    schema.ApplyDocument(sc, layer.document, layer.source, loaded.provenance, layer.shown);
  if (!request.gains_file.empty()) {
    gains.ApplyTo(sc.controller);
    loaded.provenance["controller.type"] = request.gains_file;
    for (const std::string& key : GainKeys(sc.controller.type))
      loaded.provenance["controller." + key] = request.gains_file;
  }
  const nlohmann::json before = loaded.recorded.is_null() ? nlohmann::json() : ScenarioDocument(sc);
  for (const auto& set : request.sets) schema.ApplyOverride(sc, set, "--set", loaded.provenance);
  std::vector<std::string> overrides = request.sets;
  if (!request.engine.empty()) {
    schema.ApplyOverride(sc, "plant.engine=" + request.engine, "--engine", loaded.provenance);
    overrides.push_back("plant.engine=" + request.engine);
  }
  for (const auto& [flag, keyed] : request.key_flags) {
    if (keyed.second.empty()) continue;
    schema.ApplyOverride(sc, keyed.first + "=" + keyed.second, flag, loaded.provenance);
    overrides.push_back(keyed.first + "=" + keyed.second);
  }
  if (!loaded.recorded.is_null()) {
    const nlohmann::json after = ScenarioDocument(sc);
    for (const auto& set : overrides) {
      const std::string key = set.substr(0, set.find('='));
      loaded.notes.push_back("override of the recorded conditions: " + key + " = " + Show(AtKey(after, key)) +
                             " (recorded " + Show(AtKey(before, key)) + ")");
    }
    if (!request.plant_file.empty())
      loaded.notes.push_back("override of the recorded conditions: the plant and its ensemble come from " +
                             request.plant_file);
    if (!request.nominal_file.empty())
      loaded.notes.push_back("override of the recorded conditions: the controller's model comes from " +
                             request.nominal_file);
  }
  if (request.inflate && request.plant_file.empty())
    throw InputError("--inflate: widens the ensemble of an identified plant; give --plant params.json too");
  RobotLimits limits;
  if (!request.plant_file.empty()) {
    ApplyParamsFile(request.plant_file, sc.plant, &sc.ensemble.gaussian, &limits);
    for (const char* key : {"r", "b"}) loaded.provenance[std::string("plant.") + key] = request.plant_file;
    InflateEnsemble(request, sc.ensemble.gaussian, loaded.notes);
  }
  if (!request.nominal_file.empty()) {
    ApplyParamsFile(request.nominal_file, sc.nominal, nullptr);
    for (const char* key : {"r", "b"})
      loaded.provenance[std::string("nominal.") + key] = request.nominal_file;
  }

  // The controller's geometry defaults to the plant's: a nominal model that
  // does not say otherwise describes the same wheels and tracked point.
  const std::pair<const char*, double PlatformParams::*> geometry[] = {{"r", &PlatformParams::r},
                                                                       {"b", &PlatformParams::b},
                                                                       {"d", &PlatformParams::d},
                                                                       {"a", &PlatformParams::a}};
  for (const auto& [key, member] : geometry)
    if (!loaded.provenance.count(std::string("nominal.") + key)) sc.nominal.*member = sc.plant.*member;

  if (sc.trajectory.type == TrajectoryType::kWaypoints && !loaded.provenance.count("trajectory.waypoints")) {
    if (sc.trajectory.file.empty())
      throw MakeInputError(loaded.source,
                           "trajectory.file: required when trajectory.type is waypoints (or trajectory.waypoints)");
    const auto where = loaded.provenance.find("trajectory.file");
    fs::path file(sc.trajectory.file);
    if (file.is_relative() && where != loaded.provenance.end() && where->second != "--set")
      file = fs::path(base_dir) / file;
    LoadWaypoints(file.string(), sc.trajectory);
  }
  if (!sc.contact.mjcf.empty()) {
    // A model file is relative to the scenario file that names it.
    const auto where = loaded.provenance.find("plant.mjcf");
    fs::path file(sc.contact.mjcf);
    if (file.is_relative() && where != loaded.provenance.end() && where->second != "--set")
      file = fs::path(base_dir) / file;
    sc.contact.mjcf = file.string();
  }
  if (!request.plant_file.empty() && loaded.recorded.is_null()) FitToRobot(request, limits, loaded);

  auto source_of = [&loaded](const std::string& key) {
    const auto where = loaded.provenance.find(key);
    return where != loaded.provenance.end() ? where->second : loaded.source;
  };
  if (const Problem problem = sc.Validate()) throw MakeInputError(source_of(problem.BaseKey()), problem.Text());
  if (sc.contact.engine != PlantEngine::kReduced) {
    // The engine loads its model now, so that a file it cannot read, or a
    // joint it does not have, is refused before any job starts.
    const std::string key = sc.contact.mjcf.empty() ? "plant.engine" : "plant.mjcf";
    try {
      PlantEngineOf(sc.contact.engine).check(sc);
    } catch (const std::invalid_argument& e) {
      throw MakeInputError(source_of(key), e.what());
    }
  }
  return loaded;
}

std::vector<const PlantParameter*> DrawnParameterEntries(const EnsembleSpec& spec) {
  std::vector<const PlantParameter*> out;
  if (spec.gaussian.Enabled()) {
    for (const std::string& name : spec.gaussian.names)
      if (const PlantParameter* p = FindPlantParameter(name); p && std::find(out.begin(), out.end(), p) == out.end())
        out.push_back(p);
  } else {
    for (const auto& [p, range] : spec.box.Ordered()) out.push_back(p);
  }
  return out;
}

nlohmann::json DrawnParameters(const PlatformParams& plant, const EnsembleSpec& spec) {
  nlohmann::json j = nlohmann::json::object();
  for (const PlantParameter* p : DrawnParameterEntries(spec))
    j[p->key] = p->per_wheel ? nlohmann::json({p->get(plant, 0), p->get(plant, 1)}) : nlohmann::json(p->get(plant, 0));
  return j;
}

std::string DrawnParametersText(const PlatformParams& plant, const EnsembleSpec& spec) {
  std::ostringstream out;
  bool first = true;
  for (const PlantParameter* p : DrawnParameterEntries(spec)) {
    out << (first ? "" : ", ") << p->key << " ";
    first = false;
    if (p->per_wheel)
      out << "[" << FormatNumber(p->get(plant, 0), 4) << ", " << FormatNumber(p->get(plant, 1), 4) << "]";
    else
      out << FormatNumber(p->get(plant, 0), 4);
    if (!p->unit.empty() && p->unit != "-") out << " " << p->unit;
  }
  return out.str();
}

}  // namespace asmc::app
