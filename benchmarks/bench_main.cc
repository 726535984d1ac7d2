// asmc_bench: microbenchmarks of the control loop (Google Benchmark).
//
// Every benchmark that claims an allocation-free loop counts heap
// allocations with a replaced global operator new and reports them as the
// counter `allocs_per_iter`; a nonzero count fails the benchmark, so the
// smoke run under ctest catches an allocation introduced into the step.

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/batch_simulator.h"
#include "core/controller.h"
#include "core/dynamics.h"
#include "core/ensemble.h"
#include "core/reference_cache.h"
#include "core/scenario.h"
#include "core/simulator.h"
#include "tests/allocation_counter.h"
#include "core/format.h"

namespace asmc {
namespace {

const Scenario& PaperInfinity() {
  static const Scenario sc = PaperScenario(TrajectoryType::kInfinity);
  return sc;
}

/// Fails the benchmark if the timed loop allocated.
void CheckNoAllocation(benchmark::State& state, long before) {
  const long allocs = asmc_testing::Allocations() - before;
  state.counters["allocs_per_iter"] =
      benchmark::Counter(static_cast<double>(allocs), benchmark::Counter::kAvgIterations);
  if (allocs != 0) state.SkipWithError("heap allocation inside the timed loop");
}

/// States and references met along a closed-loop run of paper-infinity with
/// the given switching (4096 of them, evenly spread over the 30 s), so the
/// step is timed over the states it really sees, transient and sliding.
struct RecordedStates {
  std::vector<std::array<double, kStateSize>> x;
  std::vector<ReferencePoint> ref;
};

RecordedStates Record(const ControllerConfig& cfg) {
  Scenario sc = PaperInfinity();
  sc.controller = cfg;
  std::vector<LogRow> log;
  RunScenario(sc, nullptr, 0, &log);
  const auto traj = MakeTrajectory(sc.trajectory);
  RecordedStates r;
  for (std::size_t k = 0; k < 4096; ++k) {
    const LogRow& row = log[k * log.size() / 4096];
    r.x.push_back({row[1], row[2], row[3], row[4], row[5], row[6], row[7]});
    r.ref.push_back(traj->Eval(row[0]));
  }
  return r;
}

void TimeControlStep(benchmark::State& state, const ControllerConfig& cfg) {
  const auto ctrl = MakeController(cfg, PaperInfinity().nominal);
  const RecordedStates rec = Record(cfg);
  ControllerState st;
  ctrl->Reset(st);
  ControlOutput out{};
  std::size_t i = 0;
  const long before = asmc_testing::Allocations();
  for (auto _ : state) {
    ctrl->Step(rec.x[i].data(), rec.ref[i], 1e-3, st, out);
    benchmark::DoNotOptimize(out);
    i = (i + 1) & 4095;
  }
  CheckNoAllocation(state, before);
}

// One ASMC control step: state in, torques out, gain adaptation included.
void BM_AsmcControlStep(benchmark::State& state, Switching sw) {
  ControllerConfig cfg = PaperInfinity().controller;
  cfg.switching = sw;
  TimeControlStep(state, cfg);
}
BENCHMARK_CAPTURE(BM_AsmcControlStep, sign, Switching::kSign);
BENCHMARK_CAPTURE(BM_AsmcControlStep, sat, Switching::kSat);
BENCHMARK_CAPTURE(BM_AsmcControlStep, tanh, Switching::kTanh);

void BM_SmcControlStep(benchmark::State& state) {
  ControllerConfig cfg = PaperInfinity().controller;
  cfg.type = "smc";
  TimeControlStep(state, cfg);
}
BENCHMARK(BM_SmcControlStep);

void BM_SuperTwistingControlStep(benchmark::State& state) {
  ControllerConfig cfg = PaperInfinity().controller;
  cfg.type = "super-twisting";
  cfg.switching = Switching::kSat;
  cfg.width = 0.3;
  TimeControlStep(state, cfg);
}
BENCHMARK(BM_SuperTwistingControlStep);

// One plant right-hand side and one RK4 step (1 ms, torque held).
void BM_PlantRhs(benchmark::State& state) {
  const WheelModel<double> m = MakeWheelModel(PaperInfinity().plant);
  double x[kStateSize] = {0.1, -0.05, 0.3, 1.0, 0.8, 2.0, 1.5}, dx[kStateSize];
  const double tau[2] = {12.0, -8.0};
  for (auto _ : state) {
    benchmark::DoNotOptimize(x);
    PlatformRhs(m, x, tau, dx);
    benchmark::DoNotOptimize(dx);
  }
}
BENCHMARK(BM_PlantRhs);

void BM_Rk4Step(benchmark::State& state) {
  const WheelModel<double> m = MakeWheelModel(PaperInfinity().plant);
  double x[kStateSize] = {0.1, -0.05, 0.3, 1.0, 0.8, 2.0, 1.5};
  const double tau[2] = {12.0, -8.0};
  for (auto _ : state) {
    Rk4Step(m, x, tau, 1e-3);
    benchmark::DoNotOptimize(x);
  }
}
BENCHMARK(BM_Rk4Step);

// A whole closed-loop run of paper-infinity: 30 s at 1 kHz, one thread.
void BM_ClosedLoopPaperInfinity(benchmark::State& state) {
  const Scenario& sc = PaperInfinity();
  const auto ctrl = MakeController(sc.controller, sc.nominal);
  const auto traj = MakeTrajectory(sc.trajectory);
  const WheelModel<double> plant = MakeWheelModel(sc.plant);
  long steps = 0;
  Simulate(plant, *ctrl, *traj, sc.simulation, sc.metrics, sc.initial);  // warm up
  const long before = asmc_testing::Allocations();
  for (auto _ : state) {
    const RunResult r = Simulate(plant, *ctrl, *traj, sc.simulation, sc.metrics, sc.initial);
    steps += r.metrics.steps;
    benchmark::DoNotOptimize(r);
  }
  // A run allocates nothing in its loop, and without a log nothing outside it either.
  CheckNoAllocation(state, before);
  state.counters["steps_per_s"] = benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ClosedLoopPaperInfinity)->Unit(benchmark::kMillisecond);

// Ensemble evaluation of N members of paper-infinity on 1 and 2 threads:
// the lock-step batch (EvaluateEnsemble), and the one-member loop it is
// measured against (EvaluateEnsembleScalar).
void TimeEnsemble(benchmark::State& state, bool lock_step, const RunContext& context = {}) {
  const int members = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  Scenario sc = PaperInfinity();
  EnsembleSpec spec = sc.ensemble;
  spec.size = members;
  const auto ms = DrawEnsemble(sc.plant, spec);
  long steps = 0;
  for (auto _ : state) {
    // Each evaluation from scratch, without the sampled references that a
    // tuning job's later evaluations read (BM_EnsembleField shows those).
    ClearReferenceCache();
    const auto runs = lock_step ? EvaluateEnsemble(sc, ms, threads, nullptr, context) : EvaluateEnsembleScalar(sc, ms, threads);
    for (const auto& r : runs) steps += r.steps;
    benchmark::DoNotOptimize(runs);
  }
  state.counters["members_per_s"] = benchmark::Counter(
      static_cast<double>(members) * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["steps_per_s"] = benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate);
}

void BM_Ensemble(benchmark::State& state) { TimeEnsemble(state, true); }

// The same ensemble size drawn from an identified estimate (a smooth Coulomb
// law, a Gaussian over inertia and friction), as tune --plant evaluates it:
// it runs in the lanes like the box ensemble above.
void BM_EnsembleIdentifiedPlant(benchmark::State& state) {
  const int members = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  Scenario sc = PaperInfinity();
  sc.plant.SetCoulombWidth(0.01);
  EnsembleSpec spec = sc.ensemble;
  spec.size = members;
  spec.gaussian.names = {"H_sum", "H_diff", "F_v1", "F_v2", "F_s1", "F_s2"};
  spec.gaussian.mean = {1.60, 3.20, 0.5, 0.5, 1.0, 1.0};
  spec.gaussian.covariance.assign(36, 0.0);
  for (int i = 0; i < 6; ++i) spec.gaussian.covariance[static_cast<std::size_t>(7 * i)] = 1e-4;
  const auto ms = DrawEnsemble(sc.plant, spec);
  long steps = 0;
  EnsemblePath path;
  for (auto _ : state) {
    ClearReferenceCache();
    const auto runs = EvaluateEnsemble(sc, ms, threads, &path);
    for (const auto& r : runs) steps += r.steps;
    benchmark::DoNotOptimize(runs);
  }
  if (path.lane_members != members) state.SkipWithError("the identified members did not run in the lanes");
  state.counters["members_per_s"] = benchmark::Counter(
      static_cast<double>(members) * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["steps_per_s"] = benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_EnsembleIdentifiedPlant)->Args({16, 1})->Args({16, 2})->Unit(benchmark::kMillisecond)->UseRealTime();

// The 16-member ensemble on one thread, with the lanes compiled for each
// instruction set this CPU has (docs/simd.md): baseline (SSE2), AVX2, AVX-512.
void BM_EnsembleIsa(benchmark::State& state, BatchIsa isa) {
  if (!CpuHas(isa)) {
    state.SkipWithError("this CPU lacks the instruction set");
    return;
  }
  RunContext context;
  context.isa = isa;
  TimeEnsemble(state, true, context);
}
BENCHMARK_CAPTURE(BM_EnsembleIsa, baseline, BatchIsa::kBaseline)->Args({16, 1})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_EnsembleIsa, avx2, BatchIsa::kAvx2)->Args({16, 1})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_EnsembleIsa, avx512, BatchIsa::kAvx512)
    ->Args({16, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_Ensemble)
    ->Args({16, 1})
    ->Args({16, 2})
    ->Args({32, 1})
    ->Args({32, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// 32 members under the field profile's conditions (scenarios/tune/field.yaml:
// noise, delay, torque limit, control periods drawn in [1, 5] ms), evaluated
// again and again as a tuning job does: with every evaluation from scratch
// (0), and with the sampled references kept from the second on (1), so that
// no lane evaluates the reference's sines (core/reference_cache.h).
void BM_EnsembleField(benchmark::State& state) {
  const bool keep = state.range(2) != 0;
  Scenario sc = PaperInfinity();
  sc.simulation.noise.position = 0.002;
  sc.simulation.noise.heading = 0.003;
  sc.simulation.noise.wheel_speed = 0.02;
  sc.simulation.delay = true;
  sc.simulation.torque_limit = 100.0;
  EnsembleSpec spec = sc.ensemble;
  spec.size = static_cast<int>(state.range(0));
  spec.control_period = {1e-3, 5e-3};
  const auto ms = DrawEnsemble(sc.plant, spec);
  const int threads = static_cast<int>(state.range(1));
  ClearReferenceCache();
  if (keep) EvaluateEnsemble(sc, ms, threads);  // the first evaluation only records the requests
  long steps = 0;
  for (auto _ : state) {
    if (!keep) ClearReferenceCache();
    const auto runs = EvaluateEnsemble(sc, ms, threads);
    for (const auto& r : runs) steps += r.steps;
    benchmark::DoNotOptimize(runs);
  }
  ClearReferenceCache();
  state.counters["steps_per_s"] = benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_EnsembleField)->Args({32, 1, 0})->Args({32, 1, 1})->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_EnsembleScalar(benchmark::State& state) { TimeEnsemble(state, false); }
BENCHMARK(BM_EnsembleScalar)->Args({16, 1})->Args({16, 2})->Unit(benchmark::kMillisecond)->UseRealTime();

// Deliberately allocates in the timed loop: registered only with
// --self-test-allocation-check, to prove the check fails (a ctest expects it).
void BM_AllocationCheckSelfTest(benchmark::State& state) {
  const long before = asmc_testing::Allocations();
  for (auto _ : state) {
    std::vector<double>* v = new std::vector<double>(4, 1.0);
    benchmark::DoNotOptimize(v);
    delete v;
  }
  CheckNoAllocation(state, before);
}

}  // namespace
}  // namespace asmc

namespace {

/// The display Google Benchmark's --benchmark_format asks for (console,
/// json or csv), plus the medians (or single runs) and whether any
/// benchmark failed, for --summary and the exit status.
class SummaryReporter : public benchmark::BenchmarkReporter {
 public:
  explicit SummaryReporter(const std::string& format) {
    if (format == "json")
      display_ = std::make_unique<benchmark::JSONReporter>();
    else if (format == "csv")
      csv_ = true;  // written at the end: Google's CSV reporter aborts when benchmarks differ in counters
    else
      display_ = std::make_unique<benchmark::ConsoleReporter>(
          isatty(STDOUT_FILENO) ? benchmark::ConsoleReporter::OO_ColorTabular : benchmark::ConsoleReporter::OO_Tabular);
  }
  bool ReportContext(const Context& context) override {
    if (csv_) {
      PrintBasicContext(&GetErrorStream(), context);
      return true;
    }
    return display_->ReportContext(context);
  }
  void Finalize() override {
    if (csv_)
      WriteCsv();
    else
      display_->Finalize();
  }
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (r.error_occurred) failed_ = true;
      const bool aggregate = r.run_type == Run::RT_Aggregate;
      if (aggregate && r.aggregate_name != "median") continue;
      if (!aggregate && r.repetitions > 1) continue;
      Row row;
      row.time = r.GetAdjustedRealTime();
      row.unit = benchmark::GetTimeUnitString(r.time_unit);
      row.error = r.error_occurred ? r.error_message : std::string();
      for (const auto& [k, c] : r.counters) row.counters[k] = c.value;
      std::string name = r.benchmark_name();
      if (aggregate) name = name.substr(0, name.size() - std::string("_median").size());
      rows_.emplace_back(name, row);
    }
    if (csv_)
      csv_runs_.insert(csv_runs_.end(), runs.begin(), runs.end());
    else
      display_->ReportRuns(runs);
  }
  bool failed() const { return failed_; }

  /// Markdown table: median, target, headroom against a 1 ms control period.
  std::string Markdown() const {
    std::ostringstream md;
    md << "| benchmark | median | counters | target | headroom vs 1 ms control period "
          "|\n|---|---|---|---|---|\n";
    for (const auto& [name, row] : rows_) {
      md << "| `" << name << "` | " << asmc::FormatNumber(row.time, 4) << " " << row.unit << " | ";
      for (const auto& [k, v] : row.counters) md << k << " " << asmc::FormatNumber(v, 4) << "; ";
      // A two-thread ensemble against the same ensemble on one thread.
      double one_thread = 0.0;
      if (const auto at = name.find("/2/real_time");
          name.rfind("BM_Ensemble/", 0) == 0 && at != std::string::npos)
        one_thread = Rate(name.substr(0, at) + "/1/real_time");
      md << " | " << Target(name, row, one_thread) << " | " << Headroom(name, row) << " |\n";
    }
    return md.str();
  }

 private:
  struct Row {
    double time = 0;
    std::string unit, error;
    std::map<std::string, double> counters;
  };
  static double Seconds(double t, const std::string& unit) {
    return unit == "ns" ? t * 1e-9 : unit == "us" ? t * 1e-6 : unit == "ms" ? t * 1e-3 : t;
  }
  double Rate(const std::string& name) const {
    for (const auto& [n, r] : rows_)
      if (n == name && r.counters.count("steps_per_s")) return r.counters.at("steps_per_s");
    return 0.0;
  }
  static std::string Target(const std::string& name, const Row& row, double one_thread) {
    const double s = Seconds(row.time, row.unit);
    if (name.rfind("BM_AsmcControlStep", 0) == 0)
      return std::string("<= 50 ns: ") + (s <= 50e-9 ? "met" : "NOT met");
    if (name.rfind("BM_ClosedLoopPaperInfinity", 0) == 0)
      return std::string(">= 5e6 steps/s (<= 6 ms): ") + (s <= 6e-3 ? "met" : "NOT met");
    if (name == "BM_IdentifyFit/EquationError60s")
      return std::string("<= 50 ms: ") + (s <= 50e-3 ? "met" : "NOT met");
    if (name == "BM_IdentifyFit/OutputError60s")
      return std::string("<= 1 s: ") + (s <= 1.0 ? "met" : "NOT met");
    if (one_thread > 0 && row.counters.count("steps_per_s")) {
      const double speedup = row.counters.at("steps_per_s") / one_thread;
      // Of 16 members, one thread runs all in the AVX-512 build's 16 lanes,
      // two threads 8 each in 8 lanes, which are slower per member
      // (docs/simd.md): the thread scaling is that of 32 members.
      if (name == "BM_Ensemble/16/2/real_time" && asmc::BestBatchIsa() == asmc::BatchIsa::kAvx512)
        return asmc::FormatNumber(speedup, 4) + "x one thread (16 lanes against 2 x 8)";
      return ">= 1.8x one thread: " + asmc::FormatNumber(speedup, 4) + "x, " + (speedup >= 1.8 ? "met" : "NOT met");
    }
    return "-";
  }
  static std::string Headroom(const std::string& name, const Row& row) {
    double per_step = Seconds(row.time, row.unit);  // one control step, unless a run or an ensemble
    if (row.counters.count("steps_per_s") && row.counters.at("steps_per_s") > 0) {
      per_step = 1.0 / row.counters.at("steps_per_s");
      if (name.rfind("BM_Ensemble", 0) == 0) return asmc::FormatNumber(1e-3 / per_step, 4) + "x (per member-step, all threads)";
    }
    if (name.rfind("BM_Ident", 0) == 0 || name.rfind("BM_EquationError", 0) == 0) return "-";
    return asmc::FormatNumber(1e-3 / per_step, 4) + "x";
  }
  /// Google Benchmark's CSV columns, then the union of every run's counters
  /// (empty where a benchmark has none of that name).
  void WriteCsv() {
    std::set<std::string> counters;
    for (const Run& r : csv_runs_)
      for (const auto& [k, c] : r.counters) counters.insert(k);
    std::ostream& out = GetOutputStream();
    out << "name,iterations,real_time,cpu_time,time_unit,bytes_per_second,items_per_second,label,error_occurred,"
           "error_message";
    for (const std::string& k : counters) out << ",\"" << k << "\"";
    out << "\n";
    out.precision(10);
    for (const Run& r : csv_runs_) {
      const bool aggregate = r.run_type == Run::RT_Aggregate;
      const bool share = aggregate && r.aggregate_unit == benchmark::StatisticUnit::kPercentage;  // cv: a fraction
      out << '"' << r.benchmark_name() << "\"," << (aggregate ? std::string() : std::to_string(r.iterations)) << ','
          << (share ? r.real_accumulated_time : r.GetAdjustedRealTime()) << ','
          << (share ? r.cpu_accumulated_time : r.GetAdjustedCPUTime()) << ','
          << (share ? "" : benchmark::GetTimeUnitString(r.time_unit)) << ",,,\"" << r.report_label << "\","
          << (r.error_occurred ? "true" : "") << ",\"" << r.error_message << '"';
      for (const std::string& k : counters) {
        out << ',';
        if (const auto it = r.counters.find(k); it != r.counters.end()) out << it->second.value;
      }
      out << "\n";
    }
  }

  std::unique_ptr<benchmark::BenchmarkReporter> display_;
  bool csv_ = false;
  std::vector<Run> csv_runs_;
  bool failed_ = false;
  std::vector<std::pair<std::string, Row>> rows_;
};

}  // namespace

int main(int argc, char** argv) {
  std::string summary;
  std::string format = "console";
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    // The display format is the reporter's to choose: Google Benchmark
    // honours --benchmark_format only for its own reporter.
    if (std::strncmp(argv[i], "--benchmark_format=", 19) == 0) {
      format = argv[i] + 19;
      if (format != "console" && format != "json" && format != "csv") {
        std::fprintf(stderr, "asmc_bench: --benchmark_format: must be one of console, json, csv (got '%s')\n",
                     format.c_str());
        return 2;
      }
    }
    if (std::strcmp(argv[i], "--self-test-allocation-check") == 0) {
      benchmark::RegisterBenchmark("BM_AllocationCheckSelfTest", asmc::BM_AllocationCheckSelfTest);
      continue;
    }
    if (std::strncmp(argv[i], "--summary=", 10) == 0) {
      summary = argv[i] + 10;
      continue;
    }
    args.push_back(argv[i]);
  }
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  if (benchmark::ReportUnrecognizedArguments(n, args.data())) return 2;
  SummaryReporter reporter(format);
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  if (!summary.empty()) {
    std::ofstream out(summary);
    out << reporter.Markdown();
  }
  // A failed benchmark (an allocation in a timed loop) fails the binary.
  return reporter.failed() ? 1 : 0;
}
