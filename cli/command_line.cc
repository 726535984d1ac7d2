/// asmc's command line (cli/command_line.h): every subcommand declares its
/// options as one table (cli/options.h) and runs through one dispatch.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <csignal>
#include <cstdio>
#include <functional>
#include <iostream>
#include <memory>
#include <string_view>
#include <utility>
#include <vector>

#include "cli/command_line.h"
#include "cluster/cluster.h"
#include "app/module.h"
#include "app/identify_module.h"
#include "cli/commands.h"
#include "app/config_schema.h"
#include "app/errors.h"
#include "cli/options.h"
#ifdef ASMC_WITH_TUNING
#include "app/job_io.h"
#include "app/tune_config.h"
#endif
#include "app/scenario_docs.h"
#include "app/signals.h"
#include "app/file_io.h"
#include "app/run_output.h"
#include "cli/terminal.h"
#include "app/scenario_io.h"
#include "core/format.h"
#include "core/laws.h"
#include "core/stop.h"

namespace {

using namespace asmc::app;

/// The --scenario options of each subcommand, to learn after parsing
/// whether --scenario was given.
std::vector<std::pair<CLI::Option*, ScenarioRequest*>> g_scenario_options;

/// A job's rows with the front end's own: `more` goes after the row of
/// flag `after` (the end when empty or not found).
std::vector<OptionRow> With(std::vector<OptionRow> rows, const std::string& after, std::vector<OptionRow> more) {
  auto at = rows.end();
  for (auto it = rows.begin(); it != rows.end(); ++it)
    if (!after.empty() && std::string(it->flag).substr(0, std::string(it->flag).find(',')) == after) at = it + 1;
  rows.insert(at, more.begin(), more.end());
  return rows;
}

/// The table of a job on a scenario (`req`, whose --scenario tells
/// whether it was given).
void AddJobTable(CLI::App* cmd, ScenarioRequest* req, const std::vector<OptionRow>& rows, const KeyTable& keys = {}) {
  AddOptionTable(cmd, rows, keys);
  if (req) g_scenario_options.emplace_back(cmd->get_option("--scenario"), req);
}

constexpr const char* kReportHelp = "also a self-contained HTML page of the job (inline SVG figures)";

/// What runs a subcommand once it is parsed.
using Runner = std::function<int()>;

/// A subcommand and what runs it once it is parsed.
struct Subcommand {
  CLI::App* cmd;
  Runner run;
};

/// A defect, not the input: a short report to file, and its own status.
/// A message as one printable line: control characters from the input
/// (a carriage return, a tab, a NUL) are shown as escapes.
std::string Printable(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (unsigned char c : text) {
    if (c == '\n') out += "\\n";
    else if (c == '\r') out += "\\r";
    else if (c == '\t') out += "\\t";
    else if (c < 0x20 || c == 0x7f) {
      char buf[5];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out;
}

int ReportInternalError(const char* what, int argc, char** argv) {
  std::cerr << "asmc: internal error: " << Printable(what) << "\n"
            << "  This is a defect of asmc " << ASMC_VERSION << ", not of the input. To report it, give this "
            << "message and the command line:\n ";
  for (int i = 0; i < argc; ++i) std::cerr << " " << argv[i];
  std::cerr << "\n";
  return kExitInternal;
}

Runner AddSimulate(CLI::App* cmd) {
  auto args = std::make_shared<SimulateArgs>();
  SimulateArgs& a = *args;
  AddJobTable(cmd, &a.job.request,
              With(a.job.Rows(), "",
                   {{"--out", "write the run log CSV here", &a.out_csv, Path()},
                    {"--metrics", "write the run metrics JSON here", &a.metrics_json, Path()},
                    {"--plot", "write figures (PNG) into this folder", &a.plot_dir, Path()},
                    {"--record-log",
                     "record a wheel log of the plant (record.* keys: excitation, rate, noise; docs/identification.md)",
                     &a.record_log, Path()},
                    QuietRow(&a.quiet)}));
  return [args] { return RunSimulate(*args); };
}

Runner AddReport(CLI::App* cmd) {
  auto args = std::make_shared<ReportArgs>();
  ReportArgs& a = *args;
  AddOptionTable(cmd, {{"--gains", "a gain file written by tune (its trace CSV beside it is drawn too)", &a.gains,
                        Path()},
                       {"--validation", "a validate --out document", &a.validation, Path()},
                       {"--stress", "a stress --out document", &a.stress, Path()},
                       {"--params", "an identify --out document (params.json)", &a.params, Path()},
                       {"--out", "the HTML page to write", &a.out, Path()},
                       QuietRow(&a.quiet)});
  return [args] { return RunReport(*args); };
}

Runner AddExport(CLI::App* cmd) {
  auto args = std::make_shared<ExportArgs>();
  ExportArgs& a = *args;
  AddJobTable(cmd, &a.job.request,
              With(With(a.job.Rows(), "--gains",
                        {{"--out", "folder for asmc_controller.h, asmc_replay.c and asmc_replay.csv", &a.out_dir, Path()}}),
                   "", {QuietRow(&a.quiet)}));
  return [args] { return RunExport(*args); };
}

#ifdef ASMC_WITH_TUNING
Runner AddAdaptationMap(CLI::App* cmd) {
  auto args = std::make_shared<AdaptationMapArgs>();
  AdaptationMapArgs& a = *args;
  AddJobTable(cmd, &a.job.request,
              With(a.job.Rows(), "",
                   {{"--out", "map JSON to write", &a.out, Path()},
                    {"--markdown", "also the map as markdown tables", &a.markdown, Path()},
                    {"--plot", "folder for adaptation-map.png", &a.plot_dir, Path()},
                    QuietRow(&a.quiet)}));
  return [args] { return RunAdaptationMap(*args); };
}
#endif

Runner AddPlantServer(CLI::App* cmd) {
  auto args = std::make_shared<PlantServerArgs>();
  PlantServerArgs& a = *args;
  AddJobTable(cmd, &a.job.request,
              With(a.job.Rows(), "",
                   {{"--out", "report JSON to write", &a.out, Path()},
                    {"--markdown", "also a markdown report here", &a.markdown, Path()},
                    QuietRow(&a.quiet)}));
  return [args] { return RunPlantServer(*args); };
}

Runner AddHil(CLI::App* cmd) {
  auto args = std::make_shared<HilArgs>();
  HilArgs& a = *args;
  AddJobTable(cmd, &a.job.request,
              With(With(a.job.Rows(), "--duration",
                        {{"--out", "report JSON to write", &a.out, Path()},
                         {"--markdown", "also a markdown report here", &a.markdown, Path()}}),
                   "", {QuietRow(&a.quiet)}));
  return [args] { return RunHil(*args); };
}

Runner AddExcite(CLI::App* cmd) {
  auto args = std::make_shared<ExciteArgs>();
  ExciteArgs& a = *args;
  AddJobTable(cmd, &a.job.request,
              With(a.job.Rows(), "",
                   {{"--out", "the input as CSV: t,tau1,tau2", &a.out, Path()},
                    {"--scenario-out",
                     "also the scenario with the input as its record.* keys: simulate --scenario FILE records a log "
                     "with it",
                     &a.scenario_out, Path()},
                    QuietRow(&a.quiet)}));
  return [args] { return RunExcite(*args); };
}

Runner AddReproduce(CLI::App* cmd) {
  auto args = std::make_shared<ReproduceArgs>();
  ReproduceArgs& a = *args;
  std::vector<OptionRow> rows = {{"--out", "output folder", &a.out_dir, Path()}};
  const std::vector<OptionRow> job = a.job.Rows();
  rows.insert(rows.end(), job.begin(), job.end());
  rows.push_back(QuietRow(&a.quiet));
  AddOptionTable(cmd, rows);
  return [args] { return RunReproduce(*args); };
}

#ifdef ASMC_WITH_TUNING
Runner AddTune(CLI::App* cmd) {
  auto args = std::make_shared<TuneArgs>();
  TuneArgs& a = *args;
  std::vector<OptionRow> rows = With(a.job.Rows(), "--gains", {{"--out", "gain set JSON to write", &a.out, Path()}});
  rows = With(rows, "--resume",
              {{"--report", kReportHelp, &a.report, Path()},
               {"--trace", "convergence trace CSV (default: next to --out)", &a.trace, Path()}});
  rows.push_back(QuietRow(&a.quiet));
  AddJobTable(cmd, &a.job.request, rows, a.job.Keys());
  return [args] { return RunTune(*args); };
}

Runner AddValidate(CLI::App* cmd) {
  auto args = std::make_shared<ValidateArgs>();
  ValidateArgs& a = *args;
  std::vector<OptionRow> rows =
      With(a.job.Rows(), "--corners",
           {{"--out", "report JSON to write", &a.out, Path()},
            {"--markdown", "also write a markdown comparison table here", &a.markdown, Path()},
            {"--report", kReportHelp, &a.report, Path()},
            {"--plot", "figures of the per-member distributions (tail error, torque, chattering) into this folder",
             &a.plot_dir, Path()}});
  rows.push_back(QuietRow(&a.quiet));
  AddJobTable(cmd, &a.job.request, rows);
  return [args] { return RunValidate(*args); };
}

Runner AddStress(CLI::App* cmd) {
  auto args = std::make_shared<StressArgs>();
  StressArgs& a = *args;
  std::vector<OptionRow> rows =
      With(a.job.Rows(), "--limit",
           {{"--out", "report JSON to write (the search trace goes beside it)", &a.out, Path()},
            {"--markdown", "also write a markdown summary here", &a.markdown, Path()},
            {"--plot", "figures of the worst member's run into this folder", &a.plot_dir, Path()}});
  rows = With(rows, "--checkpoint", {{"--report", kReportHelp, &a.report, Path()}});
  rows = With(rows, "--resume", {{"--trace", "search trace CSV (default: beside --out)", &a.trace, Path()}});
  rows.push_back(QuietRow(&a.quiet));
  AddJobTable(cmd, &a.job.request, rows, a.job.Keys());
  return [args] { return RunStress(*args); };
}
#endif

#ifdef ASMC_WITH_IDENTIFICATION
Runner AddIdentify(CLI::App* cmd) {
  auto args = std::make_shared<IdentifyArgs>();
  IdentifyArgs& a = *args;
  std::vector<OptionRow> rows = With(a.job.Rows(), "logs", {{"--out", "params.json to write", &a.out, Path()}});
  rows.front().required = true;  // the logs: the command line reads files
  rows = With(rows, "--determined-threshold",
              {{"--plot", "write fit figures into this folder", &a.plot_dir, Path()},
               {"--report", kReportHelp, &a.report, Path()}});
  rows.push_back(QuietRow(&a.quiet));
  const nlohmann::json config = IdentifyConfigDefaults();
  AddOptionTable(cmd, rows, {&a.job.keys, config.value("defaults", nlohmann::json::object()),
                             config.value("keys", std::vector<std::string>{})});
  cmd->get_option("--validate-on")->allow_extra_args(false)->take_all();
  return [args] { return RunIdentify(*args); };
}
#endif

/// The defaults document of a config file: "tune", "stress" or "identify".
nlohmann::json ConfigDefaults(const std::string& config) {
#ifdef ASMC_WITH_TUNING
  if (config == "tune") return TuneConfigSchema().ToDocument(DefaultTuneConfig());
  if (config == "stress") return StressConfigSchema().ToDocument(asmc::tuning::StressOptions{});
#endif
  if (config == "identify") return IdentifyConfigDefaults().value("defaults", nlohmann::json::object());
  return nlohmann::json::object();
}

/// The rows of a config file's key table, from its schema (identify's
/// through its module): "tune", "stress" or "identify".
std::vector<KeyDoc> ConfigDocs(const std::string& config) {
#ifdef ASMC_WITH_TUNING
  if (config == "tune") return TuneConfigSchema().Docs();
  if (config == "stress") return StressConfigSchema().Docs();
#endif
  if (config == "identify")
    return KeyDocsFromJson(IdentifyConfigDefaults().value("docs", nlohmann::json::array()));
  return {};
}

Runner AddScenarios(CLI::App* cmd) {
  auto show = std::make_shared<std::string>(), config = std::make_shared<std::string>();
  auto keys = std::make_shared<bool>(false), markdown = std::make_shared<bool>(false);
  auto metrics = std::make_shared<bool>(false);
  AddOptionTable(cmd, {{"--show", "print this built-in scenario's YAML", show.get()},
                       {"--keys", "print every scenario key with its default (paper-infinity's value)", keys.get()},
                       {"--markdown", "with --keys: the table of docs/scenario.md (keys, meanings, defaults)",
                        markdown.get()},
                       {"--config",
                        "with --keys --markdown: the table of a config file's keys instead: tune, stress "
                        "(docs/tuning.md) or identify (docs/identification.md)",
                        config.get(), Choice({"tune", "stress", "identify"})},
                       {"--metrics",
                        "print the table of docs/metrics.md: every run metric's one name, definition, unit and, for "
                        "those an objective can name, its default weight",
                        metrics.get()}});
  return [show, keys, markdown, config, metrics] {
    if (*metrics) {
      if (*keys || !show->empty()) throw InputError("--metrics: prints the metrics alone (no --keys, no --show)");
      std::cout << MetricsMarkdown();
      return kExitOk;
    }
    if (*markdown && !*keys) throw InputError("--markdown: goes with --keys");
    if (!config->empty() && !*markdown) throw InputError("--config: goes with --keys --markdown");
    if (*keys) {
      if (!show->empty()) throw InputError("--keys: prints every key; --show prints one scenario (give one)");
      if (!config->empty())
        std::cout << KeysMarkdown(ConfigDocs(*config), ConfigDefaults(*config));
      else
        std::cout << (*markdown ? ScenarioKeysMarkdown() : ScenarioKeysList());
      return kExitOk;
    }
    if (show->empty()) {
      for (const auto& n : BuiltinScenarioNames()) std::cout << n << "\n";
      return kExitOk;
    }
    const std::string text = BuiltinScenarioText(*show);
    if (text.empty()) throw InputError("--show: no built-in scenario '" + *show + "'");
    std::cout << text;
    return kExitOk;
  };
}

/// The front end of a job that needs no front end of its own: its rows,
/// then --out (its Document() as JSON), --markdown where the summary has a
/// Markdown(), and -q; it checks the outputs against the scenario's inputs,
/// runs the job with the terminal's hooks, writes all or none and prints
/// the summary's Text(). A new job needs only its row in kSubcommands:
/// {"name", "what it does", AddJob<NameOptions, NameJob>}.
template <typename Options, auto Job>
Runner AddJob(CLI::App* cmd) {
  struct Args {
    Options job;
    std::string out, markdown;
    bool quiet = false;
  };
  auto args = std::make_shared<Args>();
  Args& a = *args;
  using Summary = decltype(Job(a.job, Hooks{}));
  std::vector<OptionRow> rows = a.job.Rows();
  rows.push_back({"--out", "the job's document (JSON) to write", &a.out, Path()});
  if constexpr (requires(const Summary& s) { s.Markdown(); })
    rows.push_back({"--markdown", "also its tables as markdown", &a.markdown, Path()});
  rows.push_back(QuietRow(&a.quiet));
  ScenarioRequest* request = nullptr;
  if constexpr (requires { a.job.request; }) request = &a.job.request;
  AddJobTable(cmd, request, rows, [&a]() -> KeyTable {
    if constexpr (requires { a.job.Keys(); })
      return a.job.Keys();
    else
      return {};
  }());
  return [args, request] {
    const Args& a = *args;
    CheckOutputs({{"--out", a.out}, {"--markdown", a.markdown}},
                 request ? ScenarioInputs(*request) : std::vector<InputPath>{});
    const auto s = Job(a.job, TerminalHooks(a.quiet));
    OutputTransaction outputs;
    if (!a.out.empty()) WriteJson(a.out, s.Document());
    if constexpr (requires { s.Markdown(); })
      if (!a.markdown.empty()) WriteTextAtomically(a.markdown, s.Markdown());
    outputs.Commit();
    if constexpr (requires { s.Text(); })
      if (!a.quiet) std::cout << s.Text();
    if constexpr (requires { s.ExitStatus(); }) return s.ExitStatus();
    return kExitOk;
  };
}

/// The subcommands, in the order asmc --help lists them.
struct SubcommandSpec {
  const char* name;
  const char* description;
  Runner (*add)(CLI::App* cmd);  ///< declares its options, returns its runner
};
const SubcommandSpec kSubcommands[] = {
    {"simulate", "run one closed-loop simulation", AddSimulate},
    {"reproduce", "the paper's experiment on both scenarios, sign and sat switching", AddReproduce},
    {"export", "write a gain set's controller as dependency-free C99 (asmc_controller.h) with its replay proof",
     AddExport},
    {"plant-server", "run a gain file's plant in real time over UDP on loopback, for a controller process",
     AddPlantServer},
    {"hil", "run the exported controller against the real-time plant over UDP and report deadlines and tracking",
     AddHil},
    {"pil", "build the exported controller for a Cortex-M4F, replay the simulator's run through it on QEMU, report "
            "its error, size and instructions a step",
     AddJob<PilOptions, PilJob>},
#ifdef ASMC_WITH_TUNING
    {"tune", "tune a control law's gains (or choose the law: --controller auto) across an ensemble of uncertain plants",
     AddTune},
    {"validate", "score a gain set on fresh ensemble members", AddValidate},
    {"stress", "search the uncertainty box, control period and noise seed for a gain set's worst case",
     AddStress},
    {"adaptation-map", "score the laws of a tune --controller auto comparison over event size and noise level",
     AddAdaptationMap},
#endif
#ifdef ASMC_WITH_IDENTIFICATION
    {"identify", "identify friction and inertia from wheel logs (Ceres)", AddIdentify},
#endif
    {"excite", "design an open-loop torque input that makes a plant's parameters identifiable (Fisher information)",
     AddExcite},
    {"report", "one self-contained HTML page from the documents of tune, validate, stress and identify", AddReport},
    {"scenarios", "list the built-in scenarios, or print one", AddScenarios},
};

}  // namespace

namespace asmc::app {

int RunIdentify(const IdentifyArgs& args) {
  const IdentifyModule& m = IdentifyModuleTable();
  if (!m.command || m.args_size != sizeof(IdentifyArgs))
    throw InstallError("the identify module is of another asmc build; rebuild asmc");
  return m.command(args);
}

int RunArgs(const std::vector<std::string>& args) {
  std::vector<std::string> words = {"asmc"};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  const int argc = static_cast<int>(argv.size());
  g_scenario_options.clear();
  CLI::App app{"asmc: adaptive sliding mode control of differential-drive platforms"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("asmc ") + ASMC_VERSION);
  // Every subcommand is listed (asmc --help shows them all), but only a
  // subcommand whose name is on the command line gets its options:
  // declaring all of them took about 1 ms of a 6 ms start-up
  // (results/README.md, "Start-up"). A name that is only an option's value
  // declares one subcommand too many, which does no harm.
  std::vector<Subcommand> commands;
  for (const SubcommandSpec& spec : kSubcommands) {
    CLI::App* cmd = app.add_subcommand(spec.name, spec.description);
    const bool named = std::find(args.begin(), args.end(), spec.name) != args.end();
    commands.push_back({cmd, named ? spec.add(cmd) : Runner()});
  }
  // An empty name is no scenario (it would list them all and exit 0).
  if (CLI::Option* show = app.get_subcommand("scenarios")->get_option_no_throw("--show"))
    show->check(CLI::Validator(
        [](std::string& value) {
          return value.empty() ? std::string("must not be empty (a built-in scenario's name)") : std::string();
        },
        "NAME"));
  // --version answers alone: with anything else it is a mistake, not a version.
  if (!args.empty() && args[0] == "--version" && args.size() > 1)
    throw InputError("--version takes nothing after it (got '" + args[1] + "'; see asmc --help)");
  // A first word that is no subcommand: name the nearest one.
  if (!args.empty() && args[0].rfind('-', 0) != 0) {
    std::vector<std::string> names;
    for (const CLI::App* sub : app.get_subcommands({})) names.push_back(sub->get_name());
    if (std::find(names.begin(), names.end(), args[0]) == names.end())
      throw InputError("unknown subcommand '" + args[0] + "'; did you mean '" + NearestKey(args[0], names) +
                       "'? (see asmc --help)");
  }
  try {
    app.parse(argc, argv.data());
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    throw InputError(std::string(e.what()) + " (see asmc --help)");
  }
  for (auto& [option, request] : g_scenario_options) request->scenario_given = option->count() > 0;
  for (const CLI::App* sub : app.get_subcommands()) RecordGivenOptions(*sub);
  for (const Subcommand& c : commands)
    if (c.cmd->parsed()) return c.run();
  return kExitOk;
}

int RunCommandLine(int argc, char** argv) {
  try {
    return RunArgs(std::vector<std::string>(argv + 1, argv + argc));
  } catch (const InputError& e) {
    std::cerr << "asmc: error: " << Printable(e.what()) << "\n";
    return kExitBadInput;
  } catch (const cluster::RankFailure& e) {
    std::cerr << "asmc: error: " << Printable(e.what()) << "\n";
    return cluster::kExitRankFailed;
  } catch (const InstallError& e) {
    std::cerr << "asmc: error: " << Printable(e.what()) << "\n";
    return kExitUnavailable;
  } catch (const asmc::Stopped&) {
    const int sig = LastStopSignal() ? LastStopSignal() : SIGINT;
    std::cerr << "asmc: stopped by " << (sig == SIGTERM ? "SIGTERM" : "SIGINT")
              << " before its first evaluation ended; nothing is written\n";
    return 128 + sig;
  } catch (const asmc::InternalError& e) {
    return ReportInternalError(e.what(), argc, argv);
  } catch (const std::invalid_argument& e) {
    // The libraries' checks of what the user gave (scenario, options, logs).
    std::cerr << "asmc: error: " << Printable(e.what()) << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    return ReportInternalError(e.what(), argc, argv);
  }
}

}  // namespace asmc::app
