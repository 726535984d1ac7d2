// The lock-step loop compiled for AVX-512F: one zmm register to a Lanes<8> (core/batch_lanes.h).
#include "core/batch_lanes.h"

namespace asmc::batch {

__attribute__((ASMC_LANES_FLATTEN target("avx512f"))) void RunLanesAvx512(
    const LoopConfig& config, const LawVariant& law, const Trajectory& trajectory, const LaneJob* jobs,
    int count, bool no_coriolis, RunMetrics* results) {
  ASMC_RUN_LANES_BODY;
}

}  // namespace asmc::batch
