/// asmc._core: the C++ side of the Python package (python/asmc/__init__.py),
/// bound to the jobs of app/ (app/jobs.h), not to the command line. Each
/// job's Options is a class whose attributes are its option rows (the
/// command line's flags, `checkpoint_every` for --checkpoint-every), set
/// with the rows' own checks; each job returns its Summary, whose
/// document() is the dict the command line writes as JSON. Dicts given as
/// a scenario, gain set or config travel as in-memory documents
/// (app/file_io.h, InlineDocuments): nothing is written to a temporary file.
/// Every job runs with the GIL released and SIGINT/SIGTERM as its stop
/// request; a stop ends in KeyboardInterrupt. Bad input raises
/// asmc.InputError with the command line's one-line message.

#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "app/errors.h"
#include "app/file_io.h"
#include "app/gains_io.h"
#include "app/identify_module.h"
#include "app/jobs.h"
#include "app/module.h"
#include "app/run_output.h"
#include "app/signals.h"
#include "contact/engine.h"
#include "core/ensemble.h"
#include "core/scenario.h"
#include "tuning/candidates.h"
#include "tuning/objective.h"
#include "tuning/tuner.h"

namespace py = pybind11;
using namespace asmc;
using namespace asmc::app;

namespace {

/// The Python exception of bad input (asmc.InputError, a ValueError).
PyObject* g_input_error = nullptr;

py::object FromJson(const nlohmann::json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

/// The hooks of a Python call: the callback `(label, done, total)` under
/// the GIL, and the stop flag of the call's signal handlers.
Hooks PythonHooks(const py::object& progress, const std::atomic<bool>* stop) {
  Hooks h;
  h.stop = stop;
  if (!progress.is_none()) {
    auto callback = std::make_shared<py::object>(progress);
    h.progress = [callback](const ProgressEvent& e) {
      if (e.finished) return;
      py::gil_scoped_acquire gil;
      try {
        (*callback)(e.label, e.done, e.total);
      } catch (py::error_already_set& error) {
        error.discard_as_unraisable("asmc progress callback");
      }
    };
  }
  return h;
}

/// Runs `f(hooks)` with the GIL released, SIGINT/SIGTERM as the stop
/// request and the call's in-memory documents; a stop becomes
/// KeyboardInterrupt. The hooks (and the callback they hold) are made and
/// dropped under the GIL.
template <typename F>
auto Guarded(const py::object& progress, const std::map<std::string, std::string>& documents, F f) {
  if (!progress.is_none() && !PyCallable_Check(progress.ptr()))
    throw InputError("progress: must be a callable (label, done, total), or None (got " +
                     std::string(py::str(py::type::of(progress).attr("__name__"))) + ")");
  Hooks hooks = PythonHooks(progress, nullptr);
  std::unique_ptr<StopOnSignal> stop;
  try {
    py::gil_scoped_release release;
    stop = std::make_unique<StopOnSignal>();
    hooks.stop = stop->flag();
    const InlineDocuments inline_documents(documents);
    auto out = f(static_cast<const Hooks&>(hooks));
    const bool stopped = stop->signal() != 0;
    stop.reset();
    if (stopped) throw Stopped();
    return out;
  } catch (const Stopped&) {
    PyErr_SetNone(PyExc_KeyboardInterrupt);
    throw py::error_already_set();
  }
}

/// A Python value as the text an option row takes.
std::string OptionText(const OptionRow& row, const py::handle& value) {
  const std::string flag = std::string(row.flag).substr(0, std::string(row.flag).find(','));
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  if (py::hasattr(value, "__fspath__")) return py::str(py::module_::import("os").attr("fspath")(value));
  if (py::isinstance<py::int_>(value) || py::isinstance<py::float_>(value) ||
      py::hasattr(value, "__index__") || py::hasattr(value, "__float__"))
    return py::str(py::repr(value));
  throw InputError(flag + ": must be " + row.check.TypeName() + " (got a " +
                   std::string(py::str(py::type::of(value).attr("__name__"))) + ")");
}

/// Sets the option `name` of `rows` from a Python value: None leaves it; a
/// bool only a switch (a count is never True); a list or tuple repeats a
/// repeatable option.
void SetFromPython(const std::vector<OptionRow>& rows, const KeyTable& keys, const std::string& name,
                   const py::handle& value) {
  const OptionRow* row = FindOption(rows, name);
  if (!row) {
    SetOption(rows, name, "", keys);  // the one line with the nearest name
    return;
  }
  const std::string flag = std::string(row->flag).substr(0, std::string(row->flag).find(','));
  if (value.is_none()) return;
  if (IsSwitch(*row)) {
    if (!py::isinstance<py::bool_>(value))
      throw InputError(flag + ": is a switch: True or False (got " + std::string(py::str(py::repr(value))) + ")");
    if (value.cast<bool>())
      SetSwitch(rows, name, keys);
    else if (bool* const* b = std::get_if<bool*>(&row->target))
      **b = false;
    return;
  }
  if (py::isinstance<py::bool_>(value))
    throw InputError(flag + ": must be " + row->check.TypeName() + ", not a bool (got " +
                     std::string(py::str(py::repr(value))) + ")");
  const bool repeatable = std::holds_alternative<std::vector<std::string>*>(row->target);
  if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value)) {
    if (!repeatable) throw InputError(flag + ": takes one value, not a list");
    for (const py::handle item : value) SetOption(rows, name, OptionText(*row, item), keys);
    return;
  }
  SetOption(rows, name, OptionText(*row, value), keys);
}

py::object OptionValue(const OptionRow& row, const KeyTable& keys) {
  struct Get {
    const OptionRow& row;
    const KeyTable& keys;
    py::object operator()(std::string* t) const { return py::str(*t); }
    py::object operator()(double* t) const { return py::float_(*t); }
    py::object operator()(bool* t) const { return py::bool_(*t); }
    py::object operator()(long long* t) const { return py::int_(*t); }
    py::object operator()(std::optional<double>* t) const { return *t ? py::object(py::float_(**t)) : py::none(); }
    py::object operator()(std::optional<std::string>* t) const { return *t ? py::object(py::str(**t)) : py::none(); }
    py::object operator()(std::optional<long long>* t) const { return *t ? py::object(py::int_(**t)) : py::none(); }
    py::object operator()(std::vector<std::string>* t) const { return py::cast(*t); }
    py::object operator()(const Key& key) const {
      if (keys.flags)
        for (const KeyFlags::Given& g : keys.flags->given)
          if (g.key == key.key) return py::str(g.value);
      return py::none();
    }
  };
  return std::visit(Get{row, keys}, row.target);
}

template <typename T>
KeyTable KeysOfOptions(T& o) {
  if constexpr (requires { o.Keys(); }) {
    return o.Keys();
  } else if constexpr (std::is_same_v<T, IdentifyOptions>) {
    return {&o.keys, {}, {}};
  } else {
    return {};
  }
}

/// The class of a job's Options: a keyword for every row, set with the
/// row's check; set(**options), keywords(), validate().
template <typename T>
void BindOptions(py::module_& m, const char* name, const char* doc) {
  py::class_<T> c(m, name, doc);
  c.def(py::init<>());
  T probe;
  for (const OptionRow& row : probe.Rows()) {
    const std::string keyword = row.Keyword();
    c.def_property(
        keyword.c_str(),
        [keyword](T& o) {
          const std::vector<OptionRow> rows = o.Rows();
          return OptionValue(*FindOption(rows, keyword), KeysOfOptions(o));
        },
        [keyword](T& o, const py::object& value) {
          const std::vector<OptionRow> rows = o.Rows();
          SetFromPython(rows, KeysOfOptions(o), keyword, value);
        },
        row.help.c_str());
  }
  c.def(
      "update",
      [](T& o, const py::kwargs& options) {
        const std::vector<OptionRow> rows = o.Rows();
        const KeyTable keys = KeysOfOptions(o);
        for (const auto& [k, v] : options) SetFromPython(rows, keys, py::cast<std::string>(k), v);
        return &o;
      },
      py::return_value_policy::reference_internal, "Set options by keyword (the command line's flags).");
  c.def_static("keywords", [] {
    T p;
    std::vector<std::string> out;
    for (const OptionRow& row : p.Rows()) out.push_back(row.Keyword());
    return out;
  });
  c.def("validate", [](const T& o) {
    if (Problem p = o.Validate()) throw InputError(p.Text());
  });
}

py::array_t<double> LogArray(const std::vector<LogRow>& log) {
  py::array_t<double> a({static_cast<py::ssize_t>(log.size()), static_cast<py::ssize_t>(std::tuple_size_v<LogRow>)});
  auto m = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < log.size(); ++i)
    for (std::size_t j = 0; j < log[i].size(); ++j) m(static_cast<py::ssize_t>(i), static_cast<py::ssize_t>(j)) = log[i][j];
  return a;
}

/// Per-member metrics as arrays (gain sets x members), with member_cost
/// and diverged.
py::dict MemberTable(const std::vector<std::vector<RunMetrics>>& runs, const std::vector<std::vector<double>>& costs) {
  const py::ssize_t n = static_cast<py::ssize_t>(runs.size());
  const py::ssize_t members = runs.empty() ? 0 : static_cast<py::ssize_t>(runs.front().size());
  py::dict metrics;
  for (int k = 0; k < tuning::kMetricCount; ++k) {
    py::array_t<double> a({n, members});
    auto w = a.mutable_unchecked<2>();
    for (py::ssize_t i = 0; i < n; ++i)
      for (py::ssize_t j = 0; j < members; ++j)
        w(i, j) = tuning::MetricValue(runs[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)], k);
    metrics[tuning::kMetrics[k].name] = a;
  }
  py::array_t<double> member_cost({n, members});
  py::array_t<bool> diverged({n, members});
  for (py::ssize_t i = 0; i < n; ++i)
    for (py::ssize_t j = 0; j < members; ++j) {
      const auto& cost = costs[static_cast<std::size_t>(i)];
      member_cost.mutable_at(i, j) = static_cast<std::size_t>(j) < cost.size() ? cost[static_cast<std::size_t>(j)] : 0.0;
      diverged.mutable_at(i, j) = runs[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)].diverged;
    }
  metrics["member_cost"] = member_cost;
  metrics["diverged"] = diverged;
  return metrics;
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

using Documents = std::map<std::string, std::string>;

/// A job bound as `_core.NAME(options, documents, progress) -> Summary`.
template <typename Options, typename Summary, typename Job>
void BindJob(py::module_& m, const char* name, Job job) {
  m.def(
      name,
      [job](const Options& options, const Documents& documents, const py::object& progress) {
        return Guarded(progress, documents, [&](const Hooks& hooks) { return job(options, hooks); });
      },
      py::arg("options"), py::arg("documents") = Documents{}, py::arg("progress") = py::none());
}

}  // namespace

namespace {

void BindAllOptions(py::module_& m) {
  // Options: one class per job.
  BindOptions<SimulateOptions>(m, "SimulateOptions", "Options of simulate (asmc simulate --help).");
  BindOptions<ReproduceOptions>(m, "ReproduceOptions", "Options of reproduce.");
  BindOptions<ExportOptions>(m, "ExportOptions", "Options of export.");
  BindOptions<ExciteOptions>(m, "ExciteOptions", "Options of excite.");
  BindOptions<HilOptions>(m, "HilOptions", "Options of hil.");
  BindOptions<PilOptions>(m, "PilOptions", "Options of pil.");
  BindOptions<PlantServerOptions>(m, "PlantServerOptions", "Options of plant-server.");
  BindOptions<IdentifyOptions>(m, "IdentifyOptions", "Options of identify.");
  BindOptions<TuneOptions>(m, "TuneOptions", "Options of tune (asmc tune --help).");
  BindOptions<ValidateOptions>(m, "ValidateOptions", "Options of validate.");
  BindOptions<StressOptions>(m, "StressOptions", "Options of stress.");
  BindOptions<AdaptationMapOptions>(m, "AdaptationMapOptions", "Options of adaptation-map.");

}

void BindSummaries(py::module_& m) {
  // Summaries: what each job gives back.
  py::class_<SimulateSummary>(m, "SimulateSummary")
      .def("document", [](const SimulateSummary& s) { return FromJson(s.Document()); })
      .def("text", &SimulateSummary::Text)
      .def_property_readonly("log", [](const SimulateSummary& s) { return LogArray(s.log); })
      .def_property_readonly("diverged", [](const SimulateSummary& s) { return s.result.metrics.diverged; });
  py::class_<ReproduceSummary>(m, "ReproduceSummary")
      .def("document", [](const ReproduceSummary& s) { return FromJson(s.Document()); })
      .def("markdown", &ReproduceSummary::Markdown);
  py::class_<ExportSummary>(m, "ExportSummary")
      .def_readonly("header", &ExportSummary::header)
      .def_readonly("replay", &ExportSummary::replay)
      .def_readonly("replay_counts", &ExportSummary::replay_counts)
      .def_property_readonly_static("replay_program", [](const py::object&) { return ExportSummary::ReplayProgram(); })
      .def("write", &ExportSummary::Write, py::arg("folder"),
           "Writes asmc_controller.h, asmc_replay.c, asmc_replay.csv and (a set tuned with encoders) "
           "asmc_replay_counts.csv into the folder, all or none; returns the paths.")
      .def("text", &ExportSummary::Text);
  py::class_<ExciteSummary>(m, "ExciteSummary")
      .def("csv", &ExciteSummary::Csv)
      .def("scenario", [](const ExciteSummary& s) { return FromJson(s.ScenarioDocument()); })
      .def("text", &ExciteSummary::Text);
  py::class_<PilSummary>(m, "PilSummary")
      .def("document", [](const PilSummary& s) { return FromJson(s.document); })
      .def("markdown", &PilSummary::Markdown)
      .def("text", &PilSummary::Text)
      .def_readonly("passed", &PilSummary::passed);
  py::class_<HilSummary>(m, "HilSummary")
      .def("document", [](const HilSummary& s) { return FromJson(s.document); })
      .def("markdown", &HilSummary::Markdown);
  py::class_<IdentifySummary>(m, "IdentifySummary")
      .def("document", [](const IdentifySummary& s) { return FromJson(s.Document()); });
  py::class_<TuneSummary>(m, "TuneSummary")
      .def("document", [](const TuneSummary& s) { return FromJson(s.Document()); })
      .def_readonly("stopped", &TuneSummary::stopped);
  py::class_<ValidateSummary>(m, "ValidateSummary")
      .def("document", [](const ValidateSummary& s) { return FromJson(s.Document()); })
      .def("markdown", &ValidateSummary::Markdown)
      .def("text", &ValidateSummary::Text)
      .def_property_readonly("members", [](const ValidateSummary& s) {
        std::vector<std::string> labels;
        for (const EnsembleMember& mem : s.members) labels.push_back(mem.label);
        return labels;
      })
      .def_property_readonly("labels", [](const ValidateSummary& s) {
        std::vector<std::string> labels;
        for (const auto& c : s.candidates) labels.push_back(c.label);
        return labels;
      })
      .def_property_readonly("metrics", [](const ValidateSummary& s) {
        std::vector<std::vector<RunMetrics>> runs;
        std::vector<std::vector<double>> costs;
        for (const auto& c : s.candidates) {
          runs.emplace_back(c.report.runs.begin(), c.report.runs.begin() + static_cast<std::ptrdiff_t>(s.members.size()));
          std::vector<double> cost;
          for (const RunMetrics& r : runs.back()) cost.push_back(tuning::MemberCost(s.objective, r));
          costs.push_back(cost);
        }
        return MemberTable(runs, costs);
      });
  py::class_<StressSummary>(m, "StressSummary")
      .def("document", [](const StressSummary& s) { return FromJson(s.Document()); })
      .def("markdown", &StressSummary::Markdown)
      .def("text", &StressSummary::Text);
  py::class_<AdaptationMapSummary>(m, "AdaptationMapSummary")
      .def("document", [](const AdaptationMapSummary& s) { return FromJson(s.Document()); })
      .def("markdown", &AdaptationMapSummary::Markdown);

}

void BindJobs(py::module_& m) {
  // The jobs.
  BindJob<SimulateOptions, SimulateSummary>(m, "simulate", SimulateJob);
  BindJob<ReproduceOptions, ReproduceSummary>(m, "reproduce", ReproduceJob);
  BindJob<ExportOptions, ExportSummary>(m, "export", ExportJob);
  BindJob<ExciteOptions, ExciteSummary>(m, "excite", ExciteJob);
  BindJob<HilOptions, HilSummary>(m, "hil", HilJob);
  BindJob<PilOptions, PilSummary>(m, "pil", PilJob);
  BindJob<PlantServerOptions, HilSummary>(m, "plant_server", [](const PlantServerOptions& o, const Hooks& h) {
    return PlantServerJob(o, h);
  });
  BindJob<TuneOptions, TuneSummary>(m, "tune", TuneJob);
  BindJob<ValidateOptions, ValidateSummary>(m, "validate", ValidateJob);
  BindJob<StressOptions, StressSummary>(m, "stress", StressJob);
  BindJob<AdaptationMapOptions, AdaptationMapSummary>(m, "adaptation_map", AdaptationMapJob);
  m.def(
      "identify",
      [](IdentifyOptions options, const std::vector<py::tuple>& tables, const Documents& documents,
         const py::object& progress) {
        // In-memory logs: (name, column names, rows as an N x k array).
        for (const py::tuple& t : tables) {
          if (t.size() != 3) throw InputError("logs: a table is (name, columns, rows)");
          ident::LogTable table;
          table.header = t[1].cast<std::vector<std::string>>();
          const auto rows = t[2].cast<py::array_t<double, py::array::c_style | py::array::forcecast>>();
          if (rows.ndim() != 2 || rows.shape(1) != static_cast<py::ssize_t>(table.header.size()))
            throw InputError(t[0].cast<std::string>() + ": the rows must be an (N, " +
                             std::to_string(table.header.size()) + ") array");
          auto r = rows.unchecked<2>();
          for (py::ssize_t i = 0; i < rows.shape(0); ++i) {
            std::vector<double> row(static_cast<std::size_t>(rows.shape(1)));
            for (py::ssize_t j = 0; j < rows.shape(1); ++j) row[static_cast<std::size_t>(j)] = r(i, j);
            table.rows.push_back(std::move(row));
            table.line.push_back(static_cast<long>(i) + 2);
          }
          options.tables.emplace_back(t[0].cast<std::string>(), std::move(table));
        }
        return Guarded(progress, documents, [&](const Hooks& hooks) { return IdentifyJob(options, hooks); });
      },
      py::arg("options"), py::arg("tables") = std::vector<py::tuple>{}, py::arg("documents") = Documents{},
      py::arg("progress") = py::none());

}

void BindEvaluate(py::module_& m) {
  m.def(
      "evaluate",
      [](const TuneOptions& options, const Documents& documents, const std::vector<std::string>& gain_docs,
         const std::vector<std::string>& variables, const py::object& matrix_object, const py::object& progress) {
        py::array_t<double, py::array::c_style | py::array::forcecast> matrix;
        if (!matrix_object.is_none()) {
          matrix = matrix_object.cast<py::array_t<double, py::array::c_style | py::array::forcecast>>();
          if (matrix.ndim() != 2)
            throw InputError("gain_sets: an array of gain sets must be (N, d), one row a set (got " +
                             std::to_string(matrix.ndim()) + " dimensions)");
        }
        struct Scored {
          std::vector<tuning::Score> scores;
          std::vector<std::vector<RunMetrics>> runs;
          std::vector<std::string> labels;
          std::string spec;
        };
        const Scored out = Guarded(progress, documents, [&](const Hooks& hooks) {
          const TuneProblem problem = PrepareTuneProblem(options);
          // One tuner per law: the members tune draws, the same for every law.
          std::map<std::string, std::unique_ptr<tuning::Tuner>> tuners;
          auto tuner = [&](const std::string& law) -> tuning::Tuner& {
            auto& t = tuners[law];
            if (!t) {
              t = std::make_unique<tuning::Tuner>(problem.scenario, tuning::OptionsForLaw(problem.options, law));
              t->stop_flag = hooks.stop;
            }
            return *t;
          };
          // The gain sets: documents (each names its law), or rows of named
          // variables on the tuner's base (its switching and fixed values).
          std::vector<ControllerConfig> sets;
          for (std::size_t i = 0; i < gain_docs.size(); ++i) {
            ControllerConfig c = problem.scenario.controller;
            ApplyGainsJson(nlohmann::json::parse(gain_docs[i]), "gain_sets[" + std::to_string(i) + "]", c);
            sets.push_back(c);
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
              sets.push_back(c);
            }
          }
          if (sets.empty()) throw InputError("gain_sets: give at least one gain set");
          Scored s;
          s.spec = problem.options.objective.Text();
          for (const ControllerConfig& c : sets) tuner(c.type);  // bad options fail before any run
          Meter meter(hooks, "evaluate", "gain sets", static_cast<long long>(sets.size()));
          for (std::size_t i = 0; i < sets.size(); ++i) {
            tuning::Tuner& t = tuner(sets[i].type);
            if (s.labels.empty())
              for (const EnsembleMember& mem : t.members()) s.labels.push_back(mem.label);
            s.runs.push_back(t.RunsOf(sets[i]));
            s.scores.push_back(tuning::ScoreEnsemble(t.options().objective, s.runs.back()));
            meter.Set(static_cast<long long>(i + 1));
          }
          meter.Finish();
          return s;
        });
        const py::ssize_t n = static_cast<py::ssize_t>(out.scores.size());
        py::array_t<double> objective(n), cost(n);
        std::vector<std::vector<double>> costs;
        for (py::ssize_t i = 0; i < n; ++i) {
          objective.mutable_at(i) = out.scores[static_cast<std::size_t>(i)].penalised;
          cost.mutable_at(i) = out.scores[static_cast<std::size_t>(i)].cost;
          costs.push_back(out.scores[static_cast<std::size_t>(i)].member_costs);
        }
        return py::make_tuple(objective, cost, MemberTable(out.runs, costs), out.labels, out.spec);
      },
      py::arg("options"), py::arg("documents"), py::arg("gain_docs"), py::arg("variables"), py::arg("matrix"),
      py::arg("progress") = py::none());
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "The C++ side of asmc (use the asmc package, not this module).";
  asmc::contact::RegisterEngines();
  g_input_error = PyErr_NewException("asmc.InputError", PyExc_ValueError, nullptr);
  m.attr("InputError") = py::handle(g_input_error);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      PyErr_SetString(g_input_error, e.what());
    } catch (const std::invalid_argument& e) {
      PyErr_SetString(g_input_error, e.what());
    } catch (const InstallError& e) {
      PyErr_SetString(PyExc_RuntimeError, e.what());
    }
  });
#ifdef ASMC_WITH_IDENTIFICATION
  SetIdentifyRunner(IdentifyHere());
#endif
  m.attr("version") = ASMC_VERSION;
  m.attr("log_columns") = std::string(kLogHeader);
  m.def("builtin_scenarios", &BuiltinScenarioNames);
  m.def("log_csv", [](const py::array_t<double, py::array::c_style | py::array::forcecast>& a) {
    if (a.ndim() != 2 || a.shape(1) != static_cast<py::ssize_t>(std::tuple_size_v<LogRow>))
      throw InputError("log: must be an array of shape (rows, 18)");
    std::vector<LogRow> log(static_cast<std::size_t>(a.shape(0)));
    auto r = a.unchecked<2>();
    for (std::size_t i = 0; i < log.size(); ++i)
      for (std::size_t j = 0; j < log[i].size(); ++j) log[i][j] = r(static_cast<py::ssize_t>(i), static_cast<py::ssize_t>(j));
    return LogToCsv(log);
  });

  BindAllOptions(m);
  BindSummaries(m);
  BindJobs(m);
  BindEvaluate(m);
}
