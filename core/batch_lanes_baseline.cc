// The lock-step loop compiled for the x86-64 baseline (SSE2): four xmm registers
// to a Lanes<8> (core/batch_lanes.h). Not flattened, unlike the AVX2 and AVX-512
// builds: SSE2's 16 registers cannot hold the inlined step, whose spills made it
// slower (97 against 83 ms for 16 members) and took 80-110 s to compile instead of 6 s.
// Nothing here is flattened, so the start and end of a run stay inline, as
// they were before the flattened builds moved them out of line.
#define ASMC_LANES_COLD __attribute__((always_inline))
#include "core/batch_lanes.h"

namespace asmc::batch {

__attribute__((used)) void RunLanesBaseline(const LoopConfig& config, const LawVariant& law,
                                            const Trajectory& trajectory, const LaneJob* jobs, int count,
                                            bool no_coriolis, RunMetrics* results) {
  ASMC_RUN_LANES_BODY(kBatchLanes);
}

}  // namespace asmc::batch
