// The lock-step loop compiled for AVX-512F: its 32 registers hold more of the step (core/batch_lanes.h,
// docs/simd.md); the 4-double vectors stay ymm.
#include "core/batch_lanes.h"

namespace asmc::batch {

__attribute__((ASMC_LANES_FLATTEN target("avx512f"))) void RunLanesAvx512(
    const LoopConfig& config, const LawVariant& law, const Trajectory& trajectory, const LaneJob* jobs,
    int count, bool no_coriolis, RunMetrics* results) {
  ASMC_RUN_LANES_BODY;
}

}  // namespace asmc::batch
