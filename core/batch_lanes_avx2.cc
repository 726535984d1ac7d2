// The lock-step loop compiled for AVX2: two ymm registers to a Lanes<8> (core/batch_lanes.h).
#include "core/batch_lanes.h"

namespace asmc::batch {

__attribute__((ASMC_LANES_FLATTEN target("avx2"))) void RunLanesAvx2(const LoopConfig& config,
                                                                     const LawVariant& law,
                                                                     const Trajectory& trajectory,
                                                                     const LaneJob* jobs, int count,
                                                                     bool no_coriolis, RunMetrics* results) {
  ASMC_RUN_LANES_BODY(kBatchLanes);
}

}  // namespace asmc::batch
