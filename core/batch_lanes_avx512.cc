// The lock-step loop compiled for AVX-512 (F, DQ, VL, BW): 16 lanes in vectors of 8 doubles, two zmm
// registers to a value, of which AVX-512 has 32 (core/batch_lanes.h, docs/simd.md).
#define ASMC_LANE_WIDTH 8
#include "core/batch_lanes.h"

namespace asmc::batch {

__attribute__((ASMC_LANES_FLATTEN target("avx512f,avx512dq,avx512vl,avx512bw"))) void RunLanesAvx512(
    const LoopConfig& config, const LawVariant& law, const Trajectory& trajectory, const LaneJob* jobs,
    int count, bool no_coriolis, RunMetrics* results, int lanes) {
  // 16 lanes, two zmm to a value, or 8, one zmm to a value: batch_simulator.cc picks the one that ends
  // sooner.
  if (lanes == kBatchLanesAvx512)
    ASMC_RUN_LANES_BODY(kBatchLanesAvx512);
  else
    ASMC_RUN_LANES_BODY(kBatchLanesAvx512 / 2);
}

}  // namespace asmc::batch
