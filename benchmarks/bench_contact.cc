// The plant engines side by side (docs/contact.md): one closed-loop control
// period of paper-infinity on the reduced model (RK4) and on MuJoCo (two
// 0.5 ms steps, contacts, the axle friction applied), and MuJoCo's plant
// period alone.

#include <benchmark/benchmark.h>

#include "contact/engine.h"
#include "core/scenario.h"

namespace asmc {
namespace {

Scenario OneSecond(PlantEngine engine) {
  Scenario sc = PaperScenario(TrajectoryType::kInfinity);
  sc.contact.engine = engine;
  sc.simulation.duration = 1.0;
  return sc;
}

// A 1 s run (1000 control periods); the counter is per control period.
void TimeMemberStep(benchmark::State& state, PlantEngine engine) {
  contact::RegisterEngines();
  const Scenario sc = OneSecond(engine);
  long steps = 0;
  for (auto _ : state) {
    const RunResult r = RunScenario(sc);
    steps += r.metrics.steps;
    benchmark::DoNotOptimize(r);
  }
  // Seconds per control period (printed with an SI prefix: 115u is 115 us).
  state.counters["s_per_period"] =
      benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
void BM_MemberStepReduced(benchmark::State& state) { TimeMemberStep(state, PlantEngine::kReduced); }
void BM_MemberStepMujoco(benchmark::State& state) { TimeMemberStep(state, PlantEngine::kMujoco); }
BENCHMARK(BM_MemberStepReduced)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MemberStepMujoco)->Unit(benchmark::kMillisecond);

// One control period of the MuJoCo plant alone, rolling at constant torque.
void BM_MujocoPlantPeriod(benchmark::State& state) {
  const Scenario sc = OneSecond(PlantEngine::kMujoco);
  contact::MujocoPlant plant(sc, sc.plant, 1e-3);
  plant.Reset(InitialState{});
  const WheelModel<double> friction = MakeWheelModel(sc.plant);
  const double tau[2] = {3.0, 2.0};
  double x[kStateSize];
  for (auto _ : state) {
    plant.Advance(tau, friction);
    plant.Read(x);
    benchmark::DoNotOptimize(x);
  }
  state.counters["mujoco_steps"] = plant.StepsPerPeriod();
}
BENCHMARK(BM_MujocoPlantPeriod)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace asmc
