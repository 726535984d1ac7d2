#include "cli/scenario_io.h"

#include <filesystem>
#include <limits>

#include "cli/builtin_scenarios.h"
#include "cli/errors.h"
#include "cli/file_io.h"
#include "cli/gains_io.h"
#include "cli/params_io.h"

namespace asmc::app {
namespace {

namespace fs = std::filesystem;

using Schema = ConfigSchema<Scenario>;

template <typename Get>
void AddNumber(Schema& s, const std::string& key, Get get) {
  s.Add(key, [get](Scenario& sc, const YAML::Node& n) { get(sc) = ToFiniteNumber(n); });
}
template <typename Get>
void AddPair(Schema& s, const std::string& key, Get get) {
  s.Add(key, [get](Scenario& sc, const YAML::Node& n) { get(sc) = ToPair(n); });
}
template <typename Get>
void AddRange(Schema& s, const std::string& key, Get get) {
  s.Add(key, [get](Scenario& sc, const YAML::Node& n) {
    if (!n.IsSequence() || n.size() != 2) throw ValueError("must be a list [low, high] " + Got(n));
    get(sc) = Range{ToFiniteNumber(n[0]), ToFiniteNumber(n[1])};
  });
}

void AddPlatform(Schema& s, const std::string& section, PlatformParams Scenario::*which) {
  struct Num {
    const char* key;
    double PlatformParams::*member;
  };
  const Num nums[] = {
      {"r", &PlatformParams::r},         {"b", &PlatformParams::b},       {"d", &PlatformParams::d},
      {"m_c", &PlatformParams::m_c},     {"m_w", &PlatformParams::m_w},   {"I_zzc", &PlatformParams::I_zzc},
      {"I_zzw", &PlatformParams::I_zzw}, {"I_yy", &PlatformParams::I_yy}, {"a", &PlatformParams::a}};
  for (const Num& n : nums) {
    auto member = n.member;
    AddNumber(s, section + "." + n.key,
              [which, member](Scenario& sc) -> double& { return (sc.*which).*member; });
  }
  AddPair(s, section + ".F_v", [which](Scenario& sc) -> std::array<double, 2>& { return (sc.*which).F_v; });
  AddPair(s, section + ".F_s", [which](Scenario& sc) -> std::array<double, 2>& { return (sc.*which).F_s; });
  AddPair(s, section + ".tau_offset",
          [which](Scenario& sc) -> std::array<double, 2>& { return (sc.*which).tau_offset; });
  AddNumber(s, section + ".coulomb_width",
            [which](Scenario& sc) -> double& { return (sc.*which).coulomb_width; });
  // Base inertia, as asmc identify writes it: setting any of these makes H
  // come from them instead of from the masses.
  for (const char* name : {"h11", "h12", "mca"}) {
    const std::string key = name;
    s.Add(section + "." + key, [which, key](Scenario& sc, const YAML::Node& n) {
      SetNamedParameter(sc.*which, key, ToFiniteNumber(n));
    });
  }
}

Schema BuildSchema() {
  Schema s;
  s.Add("name", [](Scenario& sc, const YAML::Node& n) { sc.name = ToText(n); });
  s.Add("description", [](Scenario& sc, const YAML::Node& n) { sc.description = ToText(n); });
  AddPlatform(s, "plant", &Scenario::plant);
  AddPlatform(s, "nominal", &Scenario::nominal);

  s.Add("controller.type", [](Scenario& sc, const YAML::Node& n) {
    if (!ParseControllerType(ToText(n), &sc.controller.type))
      throw ValueError("must be one of asmc, asmc-projected, smc " + Got(n));
  });
  AddPair(
      s, "controller.lambda", [](Scenario & sc) -> auto& { return sc.controller.lambda; });
  AddPair(
      s, "controller.gamma", [](Scenario & sc) -> auto& { return sc.controller.gamma; });
  AddPair(
      s, "controller.epsilon", [](Scenario & sc) -> auto& { return sc.controller.epsilon; });
  AddPair(
      s, "controller.k_init", [](Scenario & sc) -> auto& { return sc.controller.k_init; });
  AddPair(
      s, "controller.k_min", [](Scenario & sc) -> auto& { return sc.controller.k_min; });
  AddPair(
      s, "controller.k_max", [](Scenario & sc) -> auto& { return sc.controller.k_max; });
  AddPair(
      s, "controller.k", [](Scenario & sc) -> auto& { return sc.controller.k; });
  s.Add("controller.switching", [](Scenario& sc, const YAML::Node& n) {
    if (!ParseSwitching(ToText(n), &sc.controller.switching))
      throw ValueError("must be one of sign, sat, tanh " + Got(n));
  });
  AddNumber(
      s, "controller.width", [](Scenario & sc) -> auto& { return sc.controller.width; });
  s.Add("controller.friction_compensation",
        [](Scenario& sc, const YAML::Node& n) { sc.controller.friction_compensation = ToBool(n); });

  s.Add("trajectory.type", [](Scenario& sc, const YAML::Node& n) {
    if (!ParseTrajectoryType(ToText(n), &sc.trajectory.type))
      throw ValueError("must be one of infinity, circle, waypoints " + Got(n));
  });
  AddNumber(
      s, "trajectory.amplitude", [](Scenario & sc) -> auto& { return sc.trajectory.shape.amplitude; });
  AddNumber(
      s, "trajectory.period", [](Scenario & sc) -> auto& { return sc.trajectory.shape.period; });
  AddNumber(
      s, "trajectory.start_time", [](Scenario & sc) -> auto& { return sc.trajectory.shape.start_time; });
  s.Add("trajectory.center", [](Scenario& sc, const YAML::Node& n) {
    const auto p = ToPair(n);
    sc.trajectory.shape.center[0] = p[0];
    sc.trajectory.shape.center[1] = p[1];
  });
  s.Add("trajectory.file", [](Scenario& sc, const YAML::Node& n) { sc.trajectory.file = ToText(n); });

  AddNumber(
      s, "simulation.duration", [](Scenario & sc) -> auto& { return sc.simulation.duration; });
  AddNumber(
      s, "simulation.control_period", [](Scenario & sc) -> auto& { return sc.simulation.control_period; });
  s.Add("simulation.substeps", [](Scenario& sc, const YAML::Node& n) {
    const long v = ToInteger(n);
    if (v < 1 || v > 10000) throw ValueError("must be a whole number in [1, 10000] " + Got(n));
    sc.simulation.substeps = static_cast<int>(v);
  });
  s.Add("simulation.torque_limit", [](Scenario& sc, const YAML::Node& n) {
    if (n.IsNull() || (n.IsScalar() && (n.Scalar() == "none" || n.Scalar() == "~"))) {
      sc.simulation.torque_limit = std::numeric_limits<double>::infinity();
      return;
    }
    const double v = ToFiniteNumber(n);
    if (!(v > 0.0)) throw ValueError("must be a number > 0, or none for no limit " + Got(n));
    sc.simulation.torque_limit = v;
  });
  s.Add("simulation.delay", [](Scenario& sc, const YAML::Node& n) { sc.simulation.delay = ToBool(n); });
  AddNumber(
      s, "simulation.divergence_bound",
      [](Scenario & sc) -> auto& { return sc.simulation.divergence_bound; });
  AddNumber(
      s, "simulation.speed_bound", [](Scenario & sc) -> auto& { return sc.simulation.speed_bound; });
  s.Add("simulation.noise.seed", [](Scenario& sc, const YAML::Node& n) {
    const long v = ToInteger(n);
    if (v < 0) throw ValueError("must be a whole number >= 0 " + Got(n));
    sc.simulation.noise.seed = static_cast<std::uint64_t>(v);
  });
  AddNumber(
      s, "simulation.noise.position", [](Scenario & sc) -> auto& { return sc.simulation.noise.position; });
  AddNumber(
      s, "simulation.noise.heading", [](Scenario & sc) -> auto& { return sc.simulation.noise.heading; });
  AddNumber(
      s, "simulation.noise.wheel_angle",
      [](Scenario & sc) -> auto& { return sc.simulation.noise.wheel_angle; });
  AddNumber(
      s, "simulation.noise.wheel_speed",
      [](Scenario & sc) -> auto& { return sc.simulation.noise.wheel_speed; });

  AddNumber(
      s, "initial.x", [](Scenario & sc) -> auto& { return sc.initial.x; });
  AddNumber(
      s, "initial.y", [](Scenario & sc) -> auto& { return sc.initial.y; });
  AddNumber(
      s, "initial.phi", [](Scenario & sc) -> auto& { return sc.initial.phi; });
  s.Add("initial.omega", [](Scenario& sc, const YAML::Node& n) {
    const auto p = ToPair(n);
    sc.initial.omega[0] = p[0];
    sc.initial.omega[1] = p[1];
  });

  AddNumber(
      s, "metrics.convergence_tolerance",
      [](Scenario & sc) -> auto& { return sc.metrics.convergence_tolerance; });
  AddNumber(
      s, "metrics.reaching_tolerance", [](Scenario & sc) -> auto& { return sc.metrics.reaching_tolerance; });

  s.Add("ensemble.size", [](Scenario& sc, const YAML::Node& n) {
    const long v = ToInteger(n);
    if (v < 0 || v > 1000000) throw ValueError("must be a whole number in [0, 1000000] " + Got(n));
    sc.ensemble.size = static_cast<int>(v);
  });
  s.Add("ensemble.seed", [](Scenario& sc, const YAML::Node& n) {
    const long v = ToInteger(n);
    if (v < 0) throw ValueError("must be a whole number >= 0 " + Got(n));
    sc.ensemble.seed = static_cast<std::uint64_t>(v);
  });
  s.Add("ensemble.corners", [](Scenario& sc, const YAML::Node& n) { sc.ensemble.corners = ToBool(n); });
  AddRange(
      s, "ensemble.m_c", [](Scenario & sc) -> auto& { return sc.ensemble.box.m_c; });
  AddRange(
      s, "ensemble.I_zzc", [](Scenario & sc) -> auto& { return sc.ensemble.box.I_zzc; });
  AddRange(
      s, "ensemble.I_yy", [](Scenario & sc) -> auto& { return sc.ensemble.box.I_yy; });
  AddRange(
      s, "ensemble.F_v", [](Scenario & sc) -> auto& { return sc.ensemble.box.F_v; });
  AddRange(
      s, "ensemble.F_s", [](Scenario & sc) -> auto& { return sc.ensemble.box.F_s; });

  s.Add("record.excitation", [](Scenario& sc, const YAML::Node& n) {
    if (!ParseExcitationType(ToText(n), &sc.record.excitation))
      throw ValueError("must be one of multisine, chirp, closed-loop " + Got(n));
  });
  AddNumber(s, "record.amplitude", [](Scenario& sc) -> double& { return sc.record.amplitude; });
  AddNumber(s, "record.f_min", [](Scenario& sc) -> double& { return sc.record.f_min; });
  AddNumber(s, "record.f_max", [](Scenario& sc) -> double& { return sc.record.f_max; });
  s.Add("record.components", [](Scenario& sc, const YAML::Node& n) {
    const long v = ToInteger(n);
    if (v < 1 || v > 1000) throw ValueError("must be a whole number in [1, 1000] " + Got(n));
    sc.record.components = static_cast<int>(v);
  });
  s.Add("record.offset", [](Scenario& sc, const YAML::Node& n) {
    const auto p = ToPair(n);
    sc.record.offset[0] = p[0];
    sc.record.offset[1] = p[1];
  });
  AddNumber(s, "record.sample_rate", [](Scenario& sc) -> double& { return sc.record.sample_rate; });
  AddNumber(s, "record.duration", [](Scenario& sc) -> double& { return sc.record.duration; });
  s.Add("record.substeps", [](Scenario& sc, const YAML::Node& n) {
    const long v = ToInteger(n);
    if (v < 1 || v > 10000) throw ValueError("must be a whole number in [1, 10000] " + Got(n));
    sc.record.substeps = static_cast<int>(v);
  });
  AddNumber(s, "record.encoder_counts", [](Scenario& sc) -> double& { return sc.record.encoder_counts; });
  AddNumber(s, "record.speed_noise", [](Scenario& sc) -> double& { return sc.record.speed_noise; });
  AddNumber(s, "record.speed_quantum", [](Scenario& sc) -> double& { return sc.record.speed_quantum; });
  AddNumber(s, "record.torque_noise", [](Scenario& sc) -> double& { return sc.record.torque_noise; });
  s.Add("record.seed", [](Scenario& sc, const YAML::Node& n) {
    const long v = ToInteger(n);
    if (v < 0) throw ValueError("must be a whole number >= 0 " + Got(n));
    sc.record.seed = static_cast<std::uint64_t>(v);
  });
  return s;
}

/// The key of a Validate() message "section.key[1]: ...", without the index.
std::string KeyOfMessage(const std::string& message) {
  std::string key = message.substr(0, message.find(':'));
  if (const std::size_t br = key.find('['); br != std::string::npos) key.erase(br);
  return key;
}

YAML::Node ParseYaml(const std::string& text, const std::string& source) {
  try {
    return YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw InputError(source + ":" + std::to_string(e.mark.line + 1) + ":" +
                     std::to_string(e.mark.column + 1) + ": YAML syntax error: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw InputError(source + ": cannot read YAML: " + e.msg);
  }
}

}  // namespace

const ConfigSchema<Scenario>& ScenarioSchema() {
  static const Schema schema = BuildSchema();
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

LoadedScenario LoadScenario(const ScenarioRequest& request) {
  LoadedScenario loaded;
  std::string text = BuiltinScenarioText(request.scenario);
  std::string base_dir = fs::current_path().string();
  if (!text.empty()) {
    loaded.source = "builtin:" + request.scenario;
  } else {
    std::error_code ec;
    if (!fs::exists(request.scenario, ec)) {
      std::string names;
      for (const auto& n : BuiltinScenarioNames()) names += (names.empty() ? "" : ", ") + n;
      throw MakeInputError(request.scenario,
                           "no such scenario file, and not a built-in scenario (built-in: " + names + ")");
    }
    text = ReadTextFile(request.scenario, "scenario file");
    loaded.source = request.scenario;
    base_dir = fs::absolute(request.scenario).parent_path().string();
  }

  Scenario& sc = loaded.scenario;
  const Schema& schema = ScenarioSchema();
  schema.ApplyDocument(sc, ParseYaml(text, loaded.source), loaded.source, loaded.provenance);
  if (!request.gains_file.empty()) {
    ApplyGains(ReadGains(request.gains_file), sc.controller);
    for (const char* key : kGainKeys)
      loaded.provenance[std::string("controller.") + key] = request.gains_file;
  }
  for (const auto& set : request.sets) schema.ApplyOverride(sc, set, "--set", loaded.provenance);
  if (!request.plant_file.empty()) {
    ApplyParamsFile(request.plant_file, sc.plant, &sc.ensemble.gaussian);
    for (const char* key : {"r", "b"}) loaded.provenance[std::string("plant.") + key] = request.plant_file;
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

  if (sc.trajectory.type == TrajectoryType::kWaypoints) {
    if (sc.trajectory.file.empty())
      throw MakeInputError(loaded.source, "trajectory.file: required when trajectory.type is waypoints");
    const auto where = loaded.provenance.find("trajectory.file");
    fs::path file(sc.trajectory.file);
    if (file.is_relative() && where != loaded.provenance.end() && where->second != "--set")
      file = fs::path(base_dir) / file;
    LoadWaypoints(file.string(), sc.trajectory);
  }

  if (std::string msg = sc.Validate(); !msg.empty()) {
    const auto where = loaded.provenance.find(KeyOfMessage(msg));
    const std::string source = where != loaded.provenance.end() ? where->second : loaded.source;
    throw MakeInputError(source, msg);
  }
  return loaded;
}

}  // namespace asmc::app
