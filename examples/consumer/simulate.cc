// The paper's scenario (circle or infinity) run through asmc::core; prints
// its tail RMS tracking error and peak torque, to 17 digits.
//   simulate circle|infinity

#include <asmc/core/scenario.h>

#include <cstdio>
#include <string>

int main(int argc, char** argv) {
  const std::string which = argc > 1 ? argv[1] : "circle";
  const asmc::Scenario sc =
      asmc::PaperScenario(which == "circle" ? asmc::TrajectoryType::kCircle : asmc::TrajectoryType::kInfinity);
  const asmc::RunResult run = asmc::RunScenario(sc);
  std::printf("tail_rms %.17g\ntorque_peak %.17g\n", run.metrics.tail_rms, run.metrics.torque_peak);
  return run.metrics.diverged ? 3 : 0;
}
