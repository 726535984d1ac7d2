// The step of the exported C controller (asmc export, docs/deploy.md), in
// double and in single precision, from a header generated at build time
// from benchmarks/export_gains.json and compiled as a user would (C99, -O2).

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstddef>
#include <vector>

extern "C" {
std::size_t asmc_bench_size_double(void);
void asmc_bench_init_double(void* c);
void asmc_bench_step_double(void* c, double ts, const double meas[5], const double ref[6], double tau[2]);
std::size_t asmc_bench_size_float(void);
void asmc_bench_init_float(void* c);
void asmc_bench_step_float(void* c, double ts, const double meas[5], const double ref[6], double tau[2]);
}

namespace {

using Size = std::size_t (*)();
using Init = void (*)(void*);
using Step = void (*)(void*, double, const double*, const double*, double*);

/// 1024 inputs along a path with small errors, cycled: the state, the
/// reference and the switching branch change from step to step.
struct Inputs {
  std::vector<double> meas, ref;
  Inputs() : meas(5 * 1024), ref(6 * 1024) {
    for (int k = 0; k < 1024; ++k) {
      const double t = 0.001 * k, e = 0.02 * std::sin(37.0 * t);
      const double m[5] = {std::cos(t) + e, std::sin(t) - e, t + 0.5 * e, 2.0 + e, 1.5 - e};
      const double r[6] = {std::cos(t) + 0.5, std::sin(t), -std::sin(t), std::cos(t), -std::cos(t), -std::sin(t)};
      for (int j = 0; j < 5; ++j) meas[5 * k + j] = m[j];
      for (int j = 0; j < 6; ++j) ref[6 * k + j] = r[j];
    }
  }
};

void Run(benchmark::State& state, Size size, Init init, Step step) {
  static const Inputs in;
  std::vector<unsigned char> storage(size() + 16);
  void* c = storage.data();
  init(c);
  double tau[2];
  std::size_t k = 0;
  for (auto _ : state) {
    step(c, 0.001, &in.meas[5 * k], &in.ref[6 * k], tau);
    benchmark::DoNotOptimize(tau);
    k = (k + 1) & 1023;
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_ExportedStepDouble(benchmark::State& state) {
  Run(state, asmc_bench_size_double, asmc_bench_init_double, asmc_bench_step_double);
}
void BM_ExportedStepFloat(benchmark::State& state) {
  Run(state, asmc_bench_size_float, asmc_bench_init_float, asmc_bench_step_float);
}

BENCHMARK(BM_ExportedStepDouble);
BENCHMARK(BM_ExportedStepFloat);

}  // namespace

BENCHMARK_MAIN();
