#pragma once
/// Sampled references kept across ensemble evaluations. A tuning job
/// evaluates the same members, and so the same control periods, at every
/// candidate gain set; with drawn control periods each lane evaluates its
/// own reference every step, which took 29 % of the field tuning's time
/// (glibc's sine and cosine). The table holds Eval(n Ts) for n < steps,
/// the same function of the same times, so the runs keep their bits.

#include <cstddef>
#include <memory>
#include <vector>

#include "core/scenario.h"
#include "core/trajectory.h"

namespace asmc {

using SampledReference = std::vector<ReferencePoint>;

/// What the tables may hold in all: 64 MB, 1.4 million reference points
/// (the field tuning of paper-infinity, 32 members, needs 19 MB).
inline constexpr std::size_t kReferenceCacheBytes = std::size_t{64} << 20;

/// The reference of `config` (made into `trajectory`) at n * ts for
/// n = 0 .. steps - 1, from the second request for the same config, ts and
/// steps on: one pass costs what evaluating it in the loop costs, so a job
/// that asks once for each control period (members of their own drawn
/// periods, evaluated once) builds none; members that share a period share
/// one table from the second on. Null on a first request, or when the
/// tables would hold more than `budget` bytes. Thread-safe.
std::shared_ptr<const SampledReference> CachedReference(const TrajectoryConfig& config,
                                                        const Trajectory& trajectory, double ts, long steps,
                                                        std::size_t budget = kReferenceCacheBytes);

/// The tables held and their bytes (for tests and reports).
struct ReferenceCacheSize {
  std::size_t tables = 0, bytes = 0;
};
ReferenceCacheSize ReferenceCacheHeld();

/// Forgets every table and request.
void ClearReferenceCache();

}  // namespace asmc
