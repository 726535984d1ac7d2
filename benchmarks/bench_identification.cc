// Identification on a 60 s log at 1 kHz: the cost and Jacobian evaluation
// of equation error and output error (the inner loop of every Ceres
// iteration), and whole fits (Identify) of each method from the paper's
// nominal plant, one start, as `asmc identify --starts 0` runs them.

#include <benchmark/benchmark.h>

#include <deque>
#include <memory>

#include "core/log_recorder.h"
#include "identification/differentiator.h"
#include "identification/identify.h"
#include "identification/residuals.h"

namespace asmc::ident {
namespace {

struct IdentProblem {
  std::vector<WheelLog> logs;
  std::vector<std::array<std::vector<double>, 2>> omega_dot;
  IdentOptions options;
  std::array<double, kParamCount> theta{};
  detail::Packing pack;  // before the problem: its residuals point here
  std::array<double, kParamCount> x{};
  std::deque<std::array<double, 2>> states;
  detail::ResidualSet set;
  ceres::Problem problem;
};

std::vector<int> FreeOf(const IdentOptions& o) {
  std::vector<int> free;
  for (int p = 0; p < kParamCount; ++p)
    if (UsedBy(o.mode, p) && !o.params[p].fixed) free.push_back(p);
  return free;
}

std::unique_ptr<IdentProblem> Make(bool output_error) {
  auto p = std::make_unique<IdentProblem>();
  PlatformParams plant = PaperUpperPlatform();
  plant.F_v = {0.5, 0.7};
  plant.F_s = {1.0, 1.3};
  RecordOptions rec;
  rec.duration = 60.0;
  rec.sample_rate = 1000.0;
  rec.speed_noise = 0.02;
  const std::vector<LogSample> samples = RecordOpenLoop(MakeWheelModel(plant), rec, InitialState{});
  WheelLog log;
  log.name = "bench";
  log.dt = 1e-3;
  for (const LogSample& s : samples) {
    log.t.push_back(s.t);
    for (int i = 0; i < 2; ++i) {
      log.omega[i].push_back(s.omega[i]);
      log.tau[i].push_back(s.tau[i]);
    }
  }
  p->logs.push_back(std::move(log));
  p->options.params = DefaultParams(plant, Parametrisation::kBase);
  p->options.substeps = 1;
  p->theta = ThetaOf(plant);
  p->omega_dot.resize(1);
  for (int i = 0; i < 2; ++i)
    p->omega_dot[0][i] = SmoothDerivative(p->logs[0].omega[i], 1e-3, p->options.differentiator);
  p->pack = detail::Packing(p->theta, FreeOf(p->options));
  p->x = p->pack.Pack(p->theta);
  // The per-sample equation error: what every iteration costs with a robust
  // loss (without one, the samples are compressed once; see below).
  if (output_error)
    detail::AddOutputError(p->problem, p->x.data(), p->pack, p->logs, p->options, 1.0, p->states, p->set);
  else
    detail::AddEquationErrorPerSample(p->problem, p->x.data(), p->pack, p->logs, p->omega_dot, p->options, 1.0,
                                      p->set);
  return p;
}

void BM_IdentCost(benchmark::State& state, bool output_error, bool jacobian) {
  const auto p = Make(output_error);
  double cost = 0.0;
  ceres::CRSMatrix crs;
  for (auto _ : state) {
    p->problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr,
                        jacobian ? &crs : nullptr);
    benchmark::DoNotOptimize(cost);
  }
  state.counters["residuals"] = static_cast<double>(p->set.data_residuals);
}
BENCHMARK_CAPTURE(BM_IdentCost, EquationErrorCost60s, false, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_IdentCost, EquationErrorJacobian60s, false, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_IdentCost, OutputErrorCost60s, true, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_IdentCost, OutputErrorJacobian60s, true, true)->Unit(benchmark::kMillisecond);

/// Compressing a 60 s log into the equation error's 11 residuals: the
/// per-sample work of an equation-error fit without a robust loss.
void BM_EquationErrorCompress60s(benchmark::State& state) {
  const auto p = Make(false);
  for (auto _ : state) {
    detail::ResidualSet set;
    ceres::Problem problem;
    detail::AddEquationError(problem, p->x.data(), p->pack, p->logs, p->omega_dot, p->options, 1.0, set);
    benchmark::DoNotOptimize(set.data_residuals);
  }
}
BENCHMARK(BM_EquationErrorCompress60s)->Unit(benchmark::kMillisecond);

/// A whole fit: excitation check, the method, identifiability and the
/// covariance. Targets: equation error <= 50 ms, output error <= 1 s.
void BM_IdentifyFit(benchmark::State& state, Method method) {
  const auto p = Make(false);
  IdentOptions o;
  o.params = DefaultParams(PaperNominalPlatform(), Parametrisation::kBase);
  o.method = method;
  o.threads = 1;
  int iterations = 0;
  for (auto _ : state) {
    const IdentResult r = Identify(p->logs, o);
    benchmark::DoNotOptimize(r.theta);
    iterations = r.iterations;
  }
  state.counters["iterations"] = iterations;
  state.counters["samples"] = static_cast<double>(p->logs[0].size());
}
BENCHMARK_CAPTURE(BM_IdentifyFit, EquationError60s, Method::kEquationError)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_IdentifyFit, OutputError60s, Method::kBoth)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace asmc::ident
