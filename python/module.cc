/// asmc._core: the C++ side of the Python package (python/asmc/__init__.py).
/// Every call releases the GIL while it runs, takes SIGINT and SIGTERM as a
/// stop request for that time (core/stop.h) and gives Python's handlers
/// back after; a stop ends in KeyboardInterrupt. Bad input raises
/// asmc.InputError with the command line's one-line message.

#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <csignal>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "cli/command_line.h"
#include "cli/commands.h"
#include "app/errors.h"
#include "app/gains_io.h"
#include "cli/identify_module.h"
#include "app/job_io.h"
#include "app/signals.h"
#include "app/meter.h"
#include "cli/module.h"
#include "app/run_output.h"
#include "app/scenario_io.h"
#include "app/tune_config.h"
#include "core/ensemble.h"
#include "core/scenario.h"
#include "core/stop.h"
#include "tuning/candidates.h"
#include "tuning/objective.h"
#include "tuning/tuner.h"

namespace py = pybind11;
using namespace asmc;
using namespace asmc::app;

namespace {

/// The Python exception of bad input (asmc.InputError, a ValueError).
PyObject* g_input_error = nullptr;

/// Runs `f` with the GIL released and SIGINT/SIGTERM as a stop request;
/// a stop becomes KeyboardInterrupt, a progress callback runs under the GIL.
template <typename F>
auto Guarded(const py::object& progress, F f) {
  if (!progress.is_none()) {
    SetProgressSink([progress](const std::string& label, long long done, long long total) {
      py::gil_scoped_acquire gil;
      try {
        progress(label, done, total);
      } catch (py::error_already_set& e) {
        e.discard_as_unraisable("asmc progress callback");
      }
    });
  }
  struct Reset {
    ~Reset() { SetProgressSink({}); }
  } reset;
  std::unique_ptr<StopOnSignal> stop;
  try {
    py::gil_scoped_release release;
    stop = std::make_unique<StopOnSignal>();
    auto out = f(stop->flag());
    const bool stopped = stop->signal() != 0;
    stop.reset();
    if (stopped) throw Stopped();
    return out;
  } catch (const Stopped&) {
    PyErr_SetNone(PyExc_KeyboardInterrupt);
    throw py::error_already_set();
  }
}

ScenarioRequest Request(const std::string& scenario, const std::string& gains, const std::vector<std::string>& sets,
                        const std::string& conditions) {
  ScenarioRequest r;
  if (!scenario.empty()) r.scenario = scenario, r.scenario_given = true;
  r.gains_file = gains;
  r.sets = sets;
  if (!conditions.empty()) r.conditions = conditions;
  return r;
}

py::array_t<double> LogArray(const std::vector<LogRow>& log) {
  py::array_t<double> a({static_cast<py::ssize_t>(log.size()), static_cast<py::ssize_t>(std::tuple_size_v<LogRow>)});
  auto m = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < log.size(); ++i)
    for (std::size_t j = 0; j < log[i].size(); ++j) m(static_cast<py::ssize_t>(i), static_cast<py::ssize_t>(j)) = log[i][j];
  return a;
}

/// A gain set given by variable names (lambda1, k_init2, width, gamma for
/// both channels) and values, on top of `base`.
void SetVariables(ControllerConfig& c, const std::vector<std::string>& names, const double* values) {
  for (std::size_t k = 0; k < names.size(); ++k) {
    const std::string& n = names[k];
    const bool channel = n.size() > 1 && (n.back() == '1' || n.back() == '2');
    bool ok = channel && SetControllerParameter(c, n.substr(0, n.size() - 1), n.back() - '1', values[k]);
    if (!ok) ok = SetControllerParameter(c, n, 0, values[k]) && (SetControllerParameter(c, n, 1, values[k]), true);
    if (!ok) throw InputError("variables: '" + n + "' is not a parameter of " + c.type);
  }
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "The C++ side of asmc (use the asmc package, not this module).";
  g_input_error = PyErr_NewException("asmc.InputError", PyExc_ValueError, nullptr);
  m.attr("InputError") = py::handle(g_input_error);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      PyErr_SetString(g_input_error, e.what());
    } catch (const std::invalid_argument& e) {
      PyErr_SetString(g_input_error, e.what());
    }
  });
#ifdef ASMC_WITH_IDENTIFICATION
  SetIdentifyRunner(*asmc_identify_module());
#endif
  m.attr("version") = ASMC_VERSION;
  m.attr("log_columns") = std::string(kLogHeader);

  m.def("builtin_scenarios", &BuiltinScenarioNames);

  m.def(
      "run",
      [](const std::vector<std::string>& args, const py::object& progress) {
        return Guarded(progress, [&](const std::atomic<bool>*) { return RunArgs(args); });
      },
      py::arg("args"), py::arg("progress") = py::none());

  m.def(
      "simulate",
      [](const std::string& scenario, const std::string& gains, const std::vector<std::string>& sets,
         const std::string& conditions, const py::object& progress) {
        const LoadedScenario loaded = LoadScenario(Request(scenario, gains, sets, conditions));
        std::vector<LogRow> log;
        const RunResult result = Guarded(progress, [&](const std::atomic<bool>* stop) {
          Meter meter("simulate", "steps", 0, true);
          const ProgressHook hook = [&meter, stop](long done, long total) {
            if (stop->load()) throw Stopped();
            meter.SetTotal(total);
            meter.Set(done);
          };
          return RunScenario(loaded.scenario, nullptr, 0, &log, nullptr, &hook);
        });
        nlohmann::json j;
        j["scenario"] = loaded.scenario.name;
        j["source"] = loaded.source;
        j["controller"] = loaded.scenario.controller.type;
        j["switching"] = ToString(loaded.scenario.controller.switching);
        j["metrics"] = MetricsToJson(result.metrics);
        return py::make_tuple(LogArray(log), j.dump());
      },
      py::arg("scenario"), py::arg("gains"), py::arg("sets"), py::arg("conditions"), py::arg("progress") = py::none());

  m.def("log_csv", [](const py::array_t<double, py::array::c_style | py::array::forcecast>& a) {
    if (a.ndim() != 2 || a.shape(1) != static_cast<py::ssize_t>(std::tuple_size_v<LogRow>))
      throw InputError("log: must be an array of shape (rows, 18)");
    std::vector<LogRow> log(static_cast<std::size_t>(a.shape(0)));
    auto r = a.unchecked<2>();
    for (std::size_t i = 0; i < log.size(); ++i)
      for (std::size_t j = 0; j < log[i].size(); ++j) log[i][j] = r(static_cast<py::ssize_t>(i), static_cast<py::ssize_t>(j));
    return LogToCsv(log);
  });

  m.def(
      "evaluate",
      [](const std::string& scenario, const std::vector<std::string>& sets, const std::string& config,
         const std::vector<std::pair<std::string, std::string>>& keys, const std::vector<std::string>& gain_docs,
         const std::vector<std::string>& variables,
         const py::array_t<double, py::array::c_style | py::array::forcecast>& matrix, const py::object& progress) {
        TuneArgs args;
        args.request = Request(scenario, "", sets, "");
        args.config = config;
        for (const auto& [key, value] : keys) args.keys.given.push_back({key, key, value});
        const TuneProblem problem = PrepareTuneProblem(args);
        // One tuner per law: the members tune draws, the same for every law.
        std::map<std::string, std::unique_ptr<tuning::Tuner>> tuners;
        auto tuner = [&](const std::string& law) -> tuning::Tuner& {
          auto& t = tuners[law];
          if (!t) t = std::make_unique<tuning::Tuner>(problem.scenario, tuning::OptionsForLaw(problem.options, law));
          return *t;
        };
        // The gain sets: documents (each names its law), or rows of named
        // variables on the tuner's base (its switching and fixed values).
        std::vector<ControllerConfig> sets_to_score;
        for (std::size_t i = 0; i < gain_docs.size(); ++i) {
          ControllerConfig c = problem.scenario.controller;
          ApplyGainsJson(nlohmann::json::parse(gain_docs[i]), "gain_sets[" + std::to_string(i) + "]", c);
          sets_to_score.push_back(c);
        }
        if (matrix.ndim() == 2 && matrix.shape(0) > 0) {
          if (matrix.shape(1) != static_cast<py::ssize_t>(variables.size()))
            throw InputError("gain_sets: an N x d array needs variables= naming its d columns (got " +
                             std::to_string(matrix.shape(1)) + " columns, " + std::to_string(variables.size()) +
                             " names)");
          tuning::Tuner& t = tuner(problem.options.space.type);
          const ControllerConfig base = t.map().Decode(t.StartPoint(), problem.scenario.controller);
          for (py::ssize_t i = 0; i < matrix.shape(0); ++i) {
            ControllerConfig c = base;
            SetVariables(c, variables, matrix.data(i, 0));
            if (std::string why = c.Validate(); !why.empty())
              throw InputError("gain_sets[" + std::to_string(i) + "]: " + why);
            sets_to_score.push_back(c);
          }
        }
        const std::size_t n = sets_to_score.size();
        std::vector<tuning::Score> scores(n);
        std::vector<std::vector<RunMetrics>> runs(n);
        std::vector<std::string> labels;
        for (const ControllerConfig& c : sets_to_score) tuner(c.type);  // bad options fail before any run
        Guarded(progress, [&](const std::atomic<bool>* stop) {
          Meter meter("evaluate", "gain sets", static_cast<long long>(n), true);
          for (std::size_t i = 0; i < n; ++i) {
            tuning::Tuner& t = tuner(sets_to_score[i].type);
            t.stop_flag = stop;
            if (labels.empty())
              for (const EnsembleMember& mem : t.members()) labels.push_back(mem.label);
            runs[i] = t.RunsOf(sets_to_score[i]);
            scores[i] = tuning::ScoreEnsemble(t.options().objective, runs[i]);
            meter.Set(static_cast<long long>(i + 1));
          }
          return 0;
        });
        const py::ssize_t members = static_cast<py::ssize_t>(labels.size());
        py::array_t<double> objective(static_cast<py::ssize_t>(n)), cost(static_cast<py::ssize_t>(n));
        py::dict metrics;
        for (int k = 0; k < tuning::kMetricCount; ++k) {
          py::array_t<double> a({static_cast<py::ssize_t>(n), members});
          auto w = a.mutable_unchecked<2>();
          for (std::size_t i = 0; i < n; ++i)
            for (py::ssize_t j = 0; j < members; ++j)
              w(static_cast<py::ssize_t>(i), j) = tuning::MetricValue(runs[i][static_cast<std::size_t>(j)], k);
          metrics[tuning::kMetrics[k].name] = a;
        }
        py::array_t<double> member_cost({static_cast<py::ssize_t>(n), members});
        py::array_t<bool> diverged({static_cast<py::ssize_t>(n), members});
        for (std::size_t i = 0; i < n; ++i) {
          objective.mutable_at(static_cast<py::ssize_t>(i)) = scores[i].penalised;
          cost.mutable_at(static_cast<py::ssize_t>(i)) = scores[i].cost;
          for (py::ssize_t j = 0; j < members; ++j) {
            member_cost.mutable_at(static_cast<py::ssize_t>(i), j) = scores[i].member_costs[static_cast<std::size_t>(j)];
            diverged.mutable_at(static_cast<py::ssize_t>(i), j) = runs[i][static_cast<std::size_t>(j)].diverged;
          }
        }
        metrics["member_cost"] = member_cost;
        metrics["diverged"] = diverged;
        return py::make_tuple(objective, cost, metrics, labels, problem.options.objective.Text());
      },
      py::arg("scenario"), py::arg("sets"), py::arg("config"), py::arg("keys"), py::arg("gain_docs"),
      py::arg("variables"), py::arg("matrix"), py::arg("progress") = py::none());
}
