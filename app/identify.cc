#include "app/identify.h"

#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <sstream>

#include "app/errors.h"
#include "app/file_io.h"
#include "app/identify_module.h"
#include "app/meter.h"
#include "app/params_document.h"
#include "core/format.h"
#include "core/plant_registry.h"

namespace asmc::app {
namespace {

namespace fs = std::filesystem;
using ident::kParamCount;
using ident::kParamNames;



// The short names, and the names params.json records (ident::ToString).
constexpr std::array<Named<ident::Method>, 9> kMethods = {
    {{"ee", ident::Method::kEquationError},
     {"oe", ident::Method::kOutputError},
     {"both", ident::Method::kBoth},
     {"pe", ident::Method::kPredictionError},
     {"equation-error", ident::Method::kEquationError},
     {"output-error", ident::Method::kOutputError},
     {"equation-error+output-error", ident::Method::kBoth},
     {"prediction-error", ident::Method::kPredictionError},
     {"equation-error+prediction-error", ident::Method::kPredictionError}}};
constexpr std::array<Named<ident::Parametrisation>, 2> kModes = {
    {{"base", ident::Parametrisation::kBase}, {"physical", ident::Parametrisation::kPhysical}}};
constexpr const auto& kLosses = ident::kLossNames;
constexpr std::array<Named<bool>, 2> kSpreads = {{{"logs", true}, {"none", false}}};
constexpr std::array<Named<const char*>, 2> kSpeedUnits = {{{"rad/s", "rad/s"}, {"m/s", "m/s"}}};

ConfigSchema<IdentifyConfig> BuildSchema() {
  ConfigSchema<IdentifyConfig> s;
  using C = IdentifyConfig;
  using N = YAML::Node;
  s.Document({"columns.COLUMN"},
             "the log's column for `t`, `tau1`, `tau2`, `omega1`, `omega2` (or `theta1`, `theta2`: speeds "
             "from the angles)",
             "the same names");
  for (const char* c : kLogColumns) {
    const std::string key = c;
    s.Add("columns." + key, [key](C& cfg, const N& n) { cfg.read.columns[key] = ToText(n); });
  }
  s.Document({"speed_unit"},
             "the speed columns' unit: `rad/s`, or `m/s` (surface speed, divided by the wheel radius)");
  s.Add(
      "speed_unit", [](C& c, const N& n) { c.read.speed_unit = PickNamed(kSpeedUnits, ToText(n)); },
      [](const C& c) { return nlohmann::json(c.read.speed_unit); });
  s.Document({"wheel_radius", "half_track"},
             "the geometry [m]",
             "the scenario's `plant.r`, `plant.b`");
  s.Add("wheel_radius", [](C& c, const N& n) { c.ident.r = ToNumberIn(n, 0.0, 10.0, true), c.has_radius = true; });
  s.Add("half_track", [](C& c, const N& n) { c.ident.b = ToNumberIn(n, 0.0, 10.0, true), c.has_half_track = true; });
  s.Document({"current_to_torque"},
             "the torque columns hold motor current: `KT:GEAR:ETA:BIAS` (torque constant [N m/A], gear "
             "ratio, efficiency in (0, 1], current that does no work [A])",
             "none");
  s.Add("current_to_torque", [](C& c, const N& n) {
    try {
      c.read.current = ParseCurrentToTorque(ToText(n), "current_to_torque");
    } catch (const InputError& e) {
      throw ValueError(std::string(e.what()).substr(std::string("current_to_torque: ").size()));
    }
  });
  s.Document({"torque_limit", "speed_limit"},
             "the robot's limits per wheel [N m], [rad/s], recorded in params.json for `tune --plant` (0: "
             "the largest the training logs show)");
  AddNumber(s, "torque_limit", [](auto& c) -> auto& { return c.torque_limit; }, 0.0, 1e6, true);
  AddNumber(s, "speed_limit", [](auto& c) -> auto& { return c.speed_limit; }, 0.0, 1e6, true);
  s.Document({"unsigned_current"}, "the current is a magnitude: the torque takes the sign of the motion");
  AddBool(s, "unsigned_current", [](auto& c) -> auto& { return c.read.unsigned_current; });
  s.Document({"resample"}, "resample to this period [s] (0: only when the stamps are uneven)");
  AddNumber(s, "resample", [](auto& c) -> auto& { return c.read.resample; }, 0.0, 10.0);
  s.Document({"method"},
             "`ee` (equation error), `oe` (output error), `both` (ee, then oe from it), `pe` (ee, then the "
             "`prediction_horizon`-step prediction error)");
  AddChoice(s, "method", kMethods, [](auto& c) -> auto& { return c.ident.method; });
  s.Document({"parametrisation"}, "`base` (entries of H and friction) or `physical` (masses, inertias)");
  AddChoice(s, "parametrisation", kModes, [](auto& c) -> auto& { return c.ident.mode; });
  s.Document({"offsets"}, "fit a constant torque offset per wheel");
  AddBool(s, "offsets", [](auto& c) -> auto& { return c.offsets; });
  s.Document({"coulomb_width"}, "tanh smoothing of Coulomb friction in the fit [rad/s]");
  AddNumber(s, "coulomb_width", [](auto& c) -> auto& { return c.ident.coulomb_width; }, 0.0, 1e3, true);
  s.Document({"differentiator.window", "differentiator.order"},
             "equation error's derivative of the speed: Savitzky-Golay window [samples, odd] and polynomial "
             "order");
  s.Add(
      "differentiator.window",
      [](C& c, const N& n) {
        c.ident.differentiator.window = static_cast<int>(ToWholeIn(n, 3, 100001));
        if (c.ident.differentiator.window % 2 == 0) throw ValueError("must be an odd number of samples " + Got(n));
      },
      [](const C& c) { return nlohmann::json(c.ident.differentiator.window); });
  AddCount(s, "differentiator.order", 1, 10, [](auto& c) -> auto& { return c.ident.differentiator.order; });
  s.Document({"segment_length"}, "output error: the multiple-shooting segment [s] (at least 10 samples)");
  AddNumber(s, "segment_length", [](auto& c) -> auto& { return c.ident.segment_length; }, 0.0, 1e5, true);
  s.Document({"substeps"},
             "output error: least RK4 steps per sample (0: as the sample period and stability need)");
  AddCount(s, "substeps", 0, 500, [](auto& c) -> auto& { return c.ident.substeps; });
  s.Document({"prediction_horizon"}, "`pe`: the fit's horizon [samples]");
  AddCount(s, "prediction_horizon", 1, 100000, [](auto& c) -> auto& { return c.ident.prediction_horizon; });
  s.Document({"minima_cost_tolerance"},
             "output-error minima within this fraction of the best cost are compared with it in standard "
             "errors");
  AddNumber(s, "minima_cost_tolerance", [](auto& c) -> auto& { return c.ident.minima_cost_tolerance; });
  s.Document({"starts"}, "output error: space-filling starts beside the equation-error one");
  AddCount(s, "starts", 0, 1000, [](auto& c) -> auto& { return c.ident.extra_starts; });
  s.Document({"continuity_weight"}, "output error: the weight of the segment ends' continuity");
  AddNumber(s, "continuity_weight", [](auto& c) -> auto& { return c.ident.continuity_weight; });
  // "huber:SCALE" is the loss and its scale in one value (as --loss gives them).
  s.Document({"loss", "loss_scale"},
             "robust loss: `none`, `huber` or `cauchy` (or `huber:SCALE`), and its scale in residual units "
             "(N m, rad/s)");
  s.Add(
      "loss",
      [](C& c, const N& n) {
        const std::string text = ToText(n);
        const std::size_t colon = text.find(':');
        c.ident.loss = PickNamed(kLosses, text.substr(0, colon));
        if (colon != std::string::npos) c.ident.loss_scale = ToNumberIn(N(text.substr(colon + 1)), 0.0, 1e9, true);
      },
      [](const C& c) { return nlohmann::json(NameOf(kLosses, c.ident.loss)); });
  AddNumber(s, "loss_scale", [](auto& c) -> auto& { return c.ident.loss_scale; }, 0.0, 1e9, true);
  s.Document({"rank_tolerance"}, "relative singular value below which a direction is not identifiable");
  AddNumber(s, "rank_tolerance", [](auto& c) -> auto& { return c.ident.rank_tolerance; });
  s.Document({"holdout"}, "the share at the end of each log held out for validation, in [0, 1)");
  s.Add(
      "holdout",
      [](C& c, const N& n) {
        c.holdout = ToNumberIn(n, 0.0, 1.0);
        if (c.holdout >= 1.0) throw ValueError("must be a fraction in [0, 1), below 1 (the share held out) " + Got(n));
      },
      [](const C& c) { return nlohmann::json(c.holdout); });
  s.Document({"spread"},
             "`logs`: refit leaving out each training log (or block of one log) for the intervals; `none`");
  AddChoice(s, "spread", kSpreads, [](auto& c) -> auto& { return c.evidence.leave_one_out; });
  s.Document({"determined_threshold"},
             "a parameter whose 0.3x..3x scaling moves the held-out k-step fit by fewer points is not "
             "determined");
  AddNumber(s, "determined_threshold", [](auto& c) -> auto& { return c.evidence.threshold_points; }, 0.0, 100.0);
  s.Document({"restart_every"},
             "validation: the simulated run restarts from the measured speed this often [s]");
  AddNumber(s, "restart_every", [](auto& c) -> auto& { return c.restart_every; }, 0.0, 1e5, true);
  s.Document({"horizons"}, "k-step prediction horizons: seconds (`0.1s,0.5s,1.5s`) or samples (`1,3,10`)");
  s.Add(
      "horizons",
      [](C& c, const N& n) {
        if (!n.IsSequence()) return void(c.horizons = ToText(n));
        c.horizons.clear();
        for (const auto& h : n) c.horizons += (c.horizons.empty() ? "" : ",") + ToText(h);
      },
      [](const C& c) { return nlohmann::json(c.horizons); });
  s.Document({"validate_on"},
             "whole log files held out for validation, a list (instead of `holdout`)",
             "none");
  s.Add("validate_on", [](C& c, const N& n) {
    if (!n.IsSequence()) throw ValueError("must be a list of log files " + Got(n));
    c.validate_on.clear();
    for (const auto& f : n) c.validate_on.push_back(ToText(f));
  });
  s.Document({"threads"}, "threads of the fit (0: all cores)");
  AddCount(s, "threads", 0, static_cast<long>(kMaxThreads), [](auto& c) -> auto& { return c.ident.threads; });
  s.Document({"parameters.NAME.value", "parameters.NAME.fixed", "parameters.NAME.min", "parameters.NAME.max",
              "parameters.NAME.prior"},
             "a parameter of the fit (`H_sum`, `H_diff`, `F_v1`, ..., docs/identification.md): its start or "
             "fixed value, held or fitted, its bounds, a Gaussian prior `[mean, sd]`",
             "identify's start values and bounds for the parametrisation");
  for (int p = 0; p < kParamCount; ++p) {
    const std::string base = std::string("parameters.") + kParamNames[p];
    s.Add(base + ".value", [p](IdentifyConfig& c, const YAML::Node& n) {
      c.overrides[p].has_value = true;
      c.overrides[p].value = ToFiniteNumber(n);
    });
    s.Add(base + ".fixed", [p](IdentifyConfig& c, const YAML::Node& n) {
      c.overrides[p].has_fixed = true;
      c.overrides[p].fixed = ToBool(n);
    });
    s.Add(base + ".min", [p](IdentifyConfig& c, const YAML::Node& n) {
      c.overrides[p].has_lo = true;
      c.overrides[p].lo = ToFiniteNumber(n);
    });
    s.Add(base + ".max", [p](IdentifyConfig& c, const YAML::Node& n) {
      c.overrides[p].has_hi = true;
      c.overrides[p].hi = ToFiniteNumber(n);
    });
    s.Add(base + ".prior", [p](IdentifyConfig& c, const YAML::Node& n) {
      const auto pair = ToPair(n);
      if (!(pair[1] > 0.0)) throw ValueError("must be [mean, standard deviation > 0] " + Got(n));
      c.overrides[p].has_prior = true;
      c.overrides[p].mean = pair[0];
      c.overrides[p].sd = pair[1];
    });
  }
  return s;
}

const ConfigSchema<IdentifyConfig>& Schema() {
  static const ConfigSchema<IdentifyConfig> s = BuildSchema();
  return s;
}

int ParamOf(const std::string& name, const std::string& flag) {
  const int p = ident::ParamIndex(name);
  if (p < 0) {
    std::vector<std::string> names(std::begin(kParamNames), std::end(kParamNames));
    throw InputError(flag + ": '" + name + "' is not a parameter; did you mean '" + NearestKey(name, names) +
                     "'?");
  }
  return p;
}

double Number(const std::string& text, const std::string& flag) {
  double v = 0.0;
  if (!ParseFiniteNumber(text, &v))
    throw InputError(flag + ": '" + text + "' is not a finite number");
  return v;
}

}  // namespace

std::vector<std::string> SplitList(const std::vector<std::string>& items) {
  std::vector<std::string> out;
  for (const auto& item : items) {
    std::stringstream ss(item);
    for (std::string part; std::getline(ss, part, ',');)
      if (!part.empty()) out.push_back(part);
  }
  return out;
}

namespace {

/// name=VALUE, name=LO:HI or name=MEAN:SD, split at '=' and ':'.
std::pair<int, std::vector<double>> ParseAssignment(const std::string& item, const std::string& flag,
                                                    std::size_t parts) {
  const std::size_t eq = item.find('=');
  if (eq == std::string::npos)
    throw InputError(flag + ": '" + item + "' is not NAME=" + (parts == 1 ? "VALUE" : "A:B"));
  const int p = ParamOf(item.substr(0, eq), flag);
  std::vector<double> v;
  std::stringstream ss(item.substr(eq + 1));
  for (std::string part; std::getline(ss, part, ':');) v.push_back(Number(part, flag));
  if (v.size() != parts)
    throw InputError(flag + ": '" + item + "' needs " + (parts == 1 ? "one value" : "two values A:B"));
  return {p, v};
}

/// The configuration: the scenario's geometry, then the config file, then
/// the flags.
IdentifyConfig ResolveConfig(const IdentifyOptions& args, const PlatformParams& plant) {
  IdentifyConfig cfg;
  cfg.ident.r = plant.r;
  cfg.ident.b = plant.b;
  Provenance prov;
  if (!args.config.empty()) {
    const std::string text = ReadTextFile(args.config, "identification config");
    Schema().ApplyDocument(cfg, ParseYaml(text, args.config), args.config, prov);
  }
  args.keys.ApplyTo(Schema(), cfg, prov);
  if (!args.columns.empty())
    for (const auto& [k, v] : ParseColumnMap(args.columns, "--columns")) cfg.read.columns[k] = v;
  if (!args.validate_on.empty()) cfg.validate_on = SplitList(args.validate_on);
  // Who set a key: its flag, or "FILE: key"; the default has no source.
  auto source = [&](const std::string& key, const std::string& otherwise) {
    const auto where = prov.find(key);
    if (where == prov.end()) return otherwise;
    return where->second.rfind("--", 0) == 0 ? where->second : where->second + ": " + key;
  };
  cfg.holdout_source = source("holdout", "");
  cfg.horizons_source = source("horizons", "--horizons");
  if (!cfg.validate_on.empty() && !cfg.holdout_source.empty())
    throw InputError(cfg.holdout_source +
                     ": cannot be used with held-out files (--validate-on or validate_on): those files are the "
                     "held-out data; give one or the other");
  cfg.read.wheel_radius = cfg.ident.r;
  cfg.read.differentiator = cfg.ident.differentiator;
  return cfg;
}

/// The parameter specs: defaults for the parametrisation, then the config
/// file's overrides, then --fix, --free, --bound and --prior.
void ResolveParameters(IdentifyConfig& cfg, const IdentifyOptions& args, const PlatformParams& plant) {
  PlatformParams start = plant;
  start.r = cfg.ident.r;
  start.b = cfg.ident.b;
  cfg.ident.params = ident::DefaultParams(start, cfg.ident.mode);
  if (cfg.offsets)
    for (int p : {ident::kOff1, ident::kOff2}) cfg.ident.params[p].fixed = false;
  for (int p = 0; p < kParamCount; ++p) {
    const ParamOverride& o = cfg.overrides[p];
    ident::ParamSpec& s = cfg.ident.params[p];
    if (o.has_value) s.value = o.value;
    if (o.has_fixed) s.fixed = o.fixed;
    if (o.has_lo) s.lo = o.lo;
    if (o.has_hi) s.hi = o.hi;
    if (o.has_prior) s.has_prior = true, s.prior_mean = o.mean, s.prior_sd = o.sd;
  }
  std::vector<int> fixed_by_flag;
  for (const auto& item : SplitList(args.fix)) {
    const auto [p, v] = ParseAssignment(item, "--fix", 1);
    cfg.ident.params[p].fixed = true;
    cfg.ident.params[p].value = v[0];
    fixed_by_flag.push_back(p);
  }
  for (const auto& name : SplitList(args.free)) {
    const int p = ParamOf(name, "--free");
    if (std::find(fixed_by_flag.begin(), fixed_by_flag.end(), p) != fixed_by_flag.end())
      throw InputError("--free " + name + ": also given to --fix; a parameter is either fixed or free");
    cfg.ident.params[p].fixed = false;
  }
  for (const auto& item : SplitList(args.bound)) {
    const auto [p, v] = ParseAssignment(item, "--bound", 2);
    cfg.ident.params[p].lo = v[0];
    cfg.ident.params[p].hi = v[1];
  }
  for (const auto& item : SplitList(args.prior)) {
    const auto [p, v] = ParseAssignment(item, "--prior", 2);
    if (!(v[1] > 0.0))
      throw InputError("--prior: the standard deviation of " + std::string(kParamNames[p]) + " must be > 0");
    cfg.ident.params[p].has_prior = true;
    cfg.ident.params[p].prior_mean = v[0];
    cfg.ident.params[p].prior_sd = v[1];
  }
  // A parameter freed beyond the default model: that model's optimum is a
  // start of this fit too, so freeing a parameter never fits worse.
  const auto defaults = ident::DefaultParams(start, cfg.ident.mode);
  cfg.ident.nested_fixed.clear();
  for (int p = 0; p < kParamCount; ++p)
    if (!cfg.ident.params[p].fixed && defaults[p].fixed) cfg.ident.nested_fixed.push_back(p);
  // A start value outside its bounds moves inside them.
  for (auto& s : cfg.ident.params)
    if (!s.fixed && s.lo <= s.hi) s.value = std::clamp(s.value, s.lo, s.hi);
  if (std::string m = cfg.ident.Validate(); !m.empty())
    throw MakeInputError(args.config.empty() ? "identify" : args.config, "parameters." + m);
}


/// The horizons in samples of the first fitted log's period.
std::vector<int> Horizons(const IdentifyConfig& cfg, double dt) {
  try {
    return ident::ParseHorizons(cfg.horizons, dt);
  } catch (const std::invalid_argument& e) {
    throw InputError(cfg.horizons_source + ": " + e.what());
  }
}

/// Each log once: a file given twice (or fitted and held out at once)
/// would count its data twice or validate on what was fitted.
void RefuseRepeatedLogs(const IdentifyOptions& args, const IdentifyConfig& cfg) {
  std::vector<std::pair<std::string, std::string>> named;  // flag, path
  for (const auto& path : args.logs) named.emplace_back("a log argument", path);
  for (const auto& path : cfg.validate_on) named.emplace_back("a held-out log (--validate-on or validate_on)", path);
  for (std::size_t i = 0; i < named.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (IsSameFile(named[i].second, named[j].second))
        throw MakeInputError(named[i].second, "this log is given twice (as " + named[j].first + " '" +
                                                  named[j].second + "' and again as " + named[i].first +
                                                  "); give each log once");
}

/// Values whose squares overflow a double make the fit's sums infinite:
/// refused by name before any work.
void RefuseOverflowingValues(const ident::WheelLog& log) {
  constexpr double kLargest = 1e150;
  auto check = [&](const std::vector<double>& v, const char* column) {
    for (std::size_t k = 0; k < v.size(); ++k)
      if (std::abs(v[k]) > kLargest) {
        char line[160];
        std::snprintf(line, sizeof line,
                      ": column '%s', sample %zu: %g is too large to fit (allowed: |value| <= 1e150)", column,
                      k + 1, v[k]);
        throw InputError(log.name + line);
      }
  };
  check(log.omega[0], "omega1");
  check(log.omega[1], "omega2");
  check(log.tau[0], "tau1");
  check(log.tau[1], "tau2");
}

/// A wheel whose torque is constant in every training log: a warning (the
/// fit rests on its transient alone). No torque at all, or speeds that never
/// change, are refused by the fit's own checks (ident::Identify).
void NoteConstantTorque(LogSplit& d) {
  for (int i = 0; i < 2; ++i) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const auto& log : d.fit)
      for (double v : log.tau[i]) lo = std::min(lo, v), hi = std::max(hi, v);
    if (lo == hi) {
      char note[200];
      std::snprintf(note, sizeof note,
                    "tau%d is constant (%g N m) in every training log: wheel %d's friction and inertia rest on "
                    "its transient alone",
                    i + 1, lo, i + 1);
      d.notes.push_back(note);
    }
  }
}

LogSplit ReadLogs(const IdentifyOptions& args, const IdentifyConfig& cfg) {
  RefuseRepeatedLogs(args, cfg);
  LogSplit d;
  for (const auto& path : args.logs) d.fit.push_back(ReadWheelLog(path, cfg.read, &d.notes));
  for (const auto& [name, table] : args.tables) {
    try {
      d.fit.push_back(ident::AdaptLog(table, name, cfg.read, &d.notes));
    } catch (const std::invalid_argument& e) {
      throw MakeInputError(name, e.what());
    }
  }
  for (const auto& log : d.fit) RefuseOverflowingValues(log);
  // The fit's time and memory grow with the samples: bounded over all the
  // training logs as each log is (app/log_io.h).
  std::size_t samples = 0;
  for (const auto& log : d.fit) samples += log.size();
  if (samples > kMaxLogRows)
    throw InputError("the training logs hold " + std::to_string(samples) + " samples, above the " +
                     std::to_string(kMaxLogRows) + " a fit takes (within about a minute and 1 GB); keep every n-th "
                     "row, or fit fewer or shorter logs");
  NoteConstantTorque(d);
  d.horizons = Horizons(cfg, d.fit.front().dt);
  for (const auto& path : cfg.validate_on) d.held_out.push_back(ReadWheelLog(path, cfg.read, &d.notes));
  for (const auto& log : d.held_out) RefuseOverflowingValues(log);
  if (d.held_out.empty() && cfg.holdout > 0.0) {
    std::vector<ident::WheelLog> train;
    for (const auto& log : d.fit) {
      const auto cut =
          static_cast<std::size_t>(std::floor((1.0 - cfg.holdout) * static_cast<double>(log.size())));
      train.push_back(log.Slice(0, cut));
      d.held_out.push_back(log.Slice(cut, log.size()));
    }
    d.fit = std::move(train);
    char h[96];
    std::snprintf(h, sizeof h, "the last %.0f %% of each log", 100.0 * cfg.holdout);
    d.held_out_text = h;
  } else if (!d.held_out.empty()) {
    d.held_out_text = "whole files";
  }
  // A held-out slice too short to simulate says nothing.
  d.held_out.erase(
      std::remove_if(d.held_out.begin(), d.held_out.end(), [](const auto& l) { return l.size() < 2; }),
      d.held_out.end());
  for (const auto& log : d.fit) d.samples += static_cast<long>(log.size());
  int n_free = 0;
  for (int p = 0; p < kParamCount; ++p)
    n_free += ident::UsedBy(cfg.ident.mode, p) && !cfg.ident.params[p].fixed;
  if (d.samples <= n_free)
    throw InputError((args.logs.empty() ? args.tables.front().first : args.logs.front()) + ": " +
                     std::to_string(d.samples) +
                     " samples to fit, not more than the " + std::to_string(n_free) + " free parameters");
  return d;
}

/// The fit; what the data cannot support is the user's input, named by file.
ident::IdentResult Fit(const IdentifyOptions& args, const IdentifyConfig& cfg, const LogSplit& data) {
  std::string files;
  for (const auto& p : args.logs) files += (files.empty() ? "" : ", ") + p;
  for (const auto& t : args.tables) files += (files.empty() ? "" : ", ") + t.first;
  try {
    return ident::Identify(data.fit, cfg.ident);
  } catch (const ident::NotExcitedError& e) {
    throw InputError(files + ": " + e.what());
  } catch (const ident::FitError& e) {
    throw InputError(files + ": " + e.what());
  } catch (const std::invalid_argument& e) {
    throw InputError(files + ": " + e.what());
  }
}


Simulations Simulate(const IdentifyConfig& cfg, const ident::IdentResult& r, const LogSplit& data) {
  Simulations s;
  // Integrated as the fit was, or stably when equation error chose no step.
  s.substeps = cfg.ident.substeps > 0 ? cfg.ident.substeps : r.substeps;
  if (r.method == ident::Method::kEquationError && cfg.ident.substeps == 0) {
    double dt = 0.0;
    for (const auto* logs : {&data.fit, &data.held_out})
      for (const auto& log : *logs) dt = std::max(dt, log.dt);
    s.substeps =
        ident::StableSubsteps(r.theta, cfg.ident.mode, cfg.ident.r, cfg.ident.b, cfg.ident.coulomb_width, dt);
  }
  auto run = [&](const ident::WheelLog& log, double h) {
    return ident::SimulateFit(log, r.theta, cfg.ident.mode, cfg.ident.r, cfg.ident.b, cfg.ident.coulomb_width,
                              s.substeps, h);
  };
  const double horizon = cfg.restart_every;
  for (const auto& log : data.held_out) {
    s.held_out.push_back(run(log, 0.0));
    s.held_out_restarted.push_back(run(log, horizon));
  }
  s.train = run(data.fit.front(), 0.0);
  s.train_restarted = run(data.fit.front(), horizon);

  const std::vector<int>& horizons = data.horizons;
  s.predicted_on_training = data.held_out.empty();
  s.pooled.resize(horizons.size());
  for (std::size_t j = 0; j < horizons.size(); ++j) s.pooled[j].horizon = horizons[j];
  for (const auto& log : s.predicted_on_training ? data.fit : data.held_out) {
    s.predictions.push_back(ident::PredictAhead(log, r.theta, cfg.ident.mode, cfg.ident.r, cfg.ident.b,
                                                cfg.ident.coulomb_width, s.substeps, horizons));
    for (std::size_t j = 0; j < horizons.size(); ++j) s.pooled[j].Add(s.predictions.back()[j]);
  }
  return s;
}

nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json PredictionScoreJson(const ident::PredictionScore& p) {
  return {{"samples", p.horizon},
          {"seconds", p.seconds},
          {"predictions", p.count},
          {"diverged", p.diverged},
          {"fit_percent", number(p.FitPercent())},
          {"fit_percent_per_wheel", {number(p.FitPercent(0)), number(p.FitPercent(1))}},
          {"persistence_fit_percent", p.PersistenceFitPercent()},
          {"persistence_fit_percent_per_wheel", {p.PersistenceFitPercent(0), p.PersistenceFitPercent(1)}},
          {"rms_error_rad_s", number(p.RmsError())}};
}

/// The limits params.json records for `tune --plant`: the config's, or the
/// largest |tau| and |omega| the training logs show, the smaller wheel's
/// (the robot did at least that on both sides).
nlohmann::json RobotLimitsOf(const IdentifyConfig& cfg, const std::vector<ident::WheelLog>& logs) {
  double peak[2][2] = {{0.0, 0.0}, {0.0, 0.0}};  // [torque, speed][wheel]
  for (const ident::WheelLog& log : logs)
    for (int i = 0; i < 2; ++i)
      for (std::size_t k = 0; k < log.size(); ++k) {
        peak[0][i] = std::max(peak[0][i], std::abs(log.tau[i][k]));
        peak[1][i] = std::max(peak[1][i], std::abs(log.omega[i][k]));
      }
  auto entry = [&](double given, const double* wheels, const char* unit) {
    if (given > 0.0) return nlohmann::json{{"value", given}, {"unit", unit}, {"from", "the identification config"}};
    return nlohmann::json{{"value", std::min(wheels[0], wheels[1])},
                          {"unit", unit},
                          {"from", "the largest the training logs show (the smaller wheel's)"}};
  };
  return {{"torque", entry(cfg.torque_limit, peak[0], "N m")}, {"speed", entry(cfg.speed_limit, peak[1], "rad/s")}};
}

nlohmann::json PredictionsToJson(const LogSplit& data, const Simulations& sim) {
  const auto& logs = sim.predicted_on_training ? data.fit : data.held_out;
  nlohmann::json j;
  j["data"] = sim.predicted_on_training ? "training" : "held-out";
  j["pooled"] = nlohmann::json::array();
  for (const auto& p : sim.pooled) j["pooled"].push_back(PredictionScoreJson(p));
  j["logs"] = nlohmann::json::array();
  for (std::size_t k = 0; k < logs.size(); ++k) {
    nlohmann::json per = nlohmann::json::array();
    for (const auto& p : sim.predictions[k]) per.push_back(PredictionScoreJson(p));
    j["logs"].push_back({{"log", logs[k].name}, {"horizons", per}});
  }
  return j;
}

/// The k-step table: pooled first, then each log, model beside persistence.
/// A fit percentage, or "diverges" where the prediction is not finite.

/// Findings on the identified model's predictions: a prediction that is not
/// finite on some log is said in words, in the report and in params.json.
std::vector<std::string> PredictionFindings(const LogSplit& data, const Simulations& sim) {
  std::vector<std::string> findings;
  const auto& logs = sim.predicted_on_training ? data.fit : data.held_out;
  for (std::size_t k = 0; k < logs.size() && k < sim.predictions.size(); ++k)
    for (const auto& p : sim.predictions[k])
      if (p.count > 0 && !std::isfinite(p.FitPercent())) {
        findings.push_back("the model's " + std::to_string(p.horizon) + "-sample prediction on " +
                           fs::path(logs[k].name).filename().string() +
                           " is not finite (the identified model diverges on these data): do not use it");
        break;
      }
  for (std::size_t k = 0; k < sim.held_out.size(); ++k)
    if (sim.held_out[k].diverged)
      findings.push_back("the free-run simulation of held-out " + fs::path(data.held_out[k].name).filename().string() +
                         " diverges");
  return findings;
}

nlohmann::json EvidenceToJson(const ident::Evidence& ev) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& p : ev.params) {
    nlohmann::json e;
    e["local_std_error"] = p.local_se;
    e["leave_one_log_out"] = {{"folds", ev.folds},
                              {"left_out", ev.blocks ? "blocks of the one training log" : "training logs"},
                              {"estimates", p.fold_estimates},
                              {"outside_the_fit_interval", p.folds_outside},
                              {"largest_relative_difference", p.refit_disagreement},
                              {"std_error", p.fold_estimates.size() >= 2 ? number(p.spread_se) : nullptr}};
    e["interval_from"] = p.held_refits ? "the leave-one-log-out refits (widened to hold each)"
                         : p.widened   ? "leave-one-log-out spread"
                                       : "local standard error";
    e["prediction_sensitivity"] = {{"horizon_samples", ev.horizon},
                                   {"scales", ev.scales},
                                   {"fit_percent_at_estimate", number(ev.base_fit)},
                                   {"fit_percent_scaled", {number(p.scaled_fit[0]), number(p.scaled_fit[1])}},
                                   {"change_points", number(p.fit_change)},
                                   {"threshold_points", ev.threshold_points}};
    e["determined"] = p.determined;
    j[kParamNames[p.param]] = e;
  }
  return j;
}

}  // namespace

const ConfigSchema<IdentifyConfig>& IdentifyConfigSchema() { return Schema(); }

std::string Percent(double v) {
  if (!std::isfinite(v)) return "diverges";
  char text[32];
  std::snprintf(text, sizeof text, "%.1f %%", v);
  return text;
}


std::string IdentifyDefaultsHere() {
  return nlohmann::json{{"defaults", Schema().ToDocument(IdentifyConfig{})},
                        {"keys", Schema().Keys()},
                        {"docs", KeyDocsToJson(Schema().Docs())}}
      .dump();
}

PlatformParams ConfiguredRobotHere(const std::string& config, const PlatformParams& start, RobotLimits* limits) {
  IdentifyOptions args;
  args.config = config;
  IdentifyConfig cfg = ResolveConfig(args, start);
  ResolveParameters(cfg, args, start);
  PlatformParams robot = start;
  robot.r = cfg.ident.r;
  robot.b = cfg.ident.b;
  robot.SetCoulombWidth(cfg.ident.coulomb_width);
  const bool base = cfg.ident.mode == ident::Parametrisation::kBase;
  for (int p = 0; p < kParamCount; ++p) {
    // The other parametrisation's entries do not describe this model.
    const PlantParameter* entry = FindPlantParameter(kParamNames[p]);
    if (entry && (base ? entry->physical_inertia : entry->base_inertia)) continue;
    SetNamedParameter(robot, kParamNames[p], cfg.ident.params[p].value);
  }
  if (std::string m = robot.Validate(); !m.empty())
    throw MakeInputError(config, "the robot its parameter values describe is not physical: " + m);
  if (limits) *limits = RobotLimits{cfg.torque_limit, cfg.speed_limit};
  return robot;
}

IdentifySummary IdentifyJob(const IdentifyOptions& args, const Hooks& hooks) {
  // The process's logging is the front end's to set: the solver's own
  // messages stay quiet, and this job reports trouble in one line.
  FLAGS_minloglevel = 3;
  FLAGS_stderrthreshold = 3;
  if (Problem p = args.Validate()) throw InputError(p.Text());
  const PlatformParams plant = LoadScenario(args.request).scenario.plant;
  IdentifySummary s;
  s.cfg = ResolveConfig(args, plant);
  ResolveParameters(s.cfg, args, plant);
  const IdentifyConfig& cfg = s.cfg;
  // Its stages: the fit and the evidence take the time.
  Meter meter(hooks, "identify", "stages", 4);
  meter.Set(0, "reading " + std::to_string(args.logs.size() + args.tables.size()) + " logs", -1, true);
  s.data = ReadLogs(args, cfg);
  meter.Set(1, "fitting " + std::to_string(s.data.samples) + " samples", -1, true);
  if (hooks.StopRequested()) throw Stopped();
  s.result = Fit(args, cfg, s.data);
  meter.Set(2, "simulating the fit", -1, true);
  s.sim = Simulate(cfg, s.result, s.data);
  for (std::string& finding : PredictionFindings(s.data, s.sim)) s.result.notes.push_back("Finding: " + finding + ".");
  meter.Set(3, "refits and sensitivity", -1, true);
  if (hooks.StopRequested()) throw Stopped();
  s.evidence = ident::AssessEvidence(s.data.fit, s.sim.predicted_on_training ? s.data.fit : s.data.held_out, cfg.ident,
                                     s.result, s.sim.substeps, s.data.horizons.empty() ? 0 : s.data.horizons.back(),
                                     cfg.evidence);
  ident::UseWiderErrors(s.evidence, s.result);
  meter.Finish();
  return s;
}

nlohmann::json IdentifySummary::Document(const std::vector<std::string>& figures) const {
  const double horizon = cfg.restart_every;
  ParamsEvidence ev;
  ev.substeps = sim.substeps;
  ev.training = FitToJson(sim.train, sim.train_restarted, horizon, data.fit.front().name, data.fit.front().size());
  for (std::size_t k = 0; k < sim.held_out.size(); ++k)
    ev.validation.push_back(FitToJson(sim.held_out[k], sim.held_out_restarted[k], horizon, data.held_out[k].name,
                                      data.held_out[k].size()));
  ev.held_out = data.held_out_text;
  ev.prediction = PredictionsToJson(data, sim);
  ev.parameter_evidence = EvidenceToJson(evidence);
  for (const auto& log : data.fit) ev.fit_logs.push_back(&log);
  ev.limits = RobotLimitsOf(cfg, data.fit);
  ev.notes = data.notes;
  ev.figures = figures;
  return ParamsDocument(result, cfg.ident, ev);
}

const IdentifyModule& IdentifyHere() {
  static const IdentifyModule m{kIdentifyModuleAbi, 0, nullptr, &IdentifyDefaultsHere, &ConfiguredRobotHere,
                                &IdentifyJob};
  return m;
}

}  // namespace asmc::app
