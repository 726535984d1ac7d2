#pragma once
/// Lock-step simulation of several ensemble members at once: the same
/// controller and reference, one plant per lane, the state of all lanes in
/// a structure of arrays so that every step vectorises across members. The
/// arithmetic is that of Simulate() (core/step_math.h), so each member's
/// metrics equal those of Simulate() on that member, bit for bit.

#include <cstdint>
#include <vector>

#include "core/controller.h"
#include "core/metrics.h"
#include "core/platform.h"
#include "core/simulator.h"
#include "core/trajectory.h"

namespace asmc {

/// Members per lock-step batch.
inline constexpr int kBatchLanes = 8;

/// Simulates `count` (1..kBatchLanes) members; results[l] belongs to
/// plants[l], with sensor-noise seed noise_seeds[l]. Throws
/// std::invalid_argument on invalid options or plants, or when the plants
/// do not share one Coulomb law (BatchCompatible).
void SimulateBatch(const PlatformParams* plants, const std::uint64_t* noise_seeds, int count,
                   const ControllerConfig& controller, const PlatformParams& nominal,
                   const Trajectory& trajectory, const SimOptions& options, const MetricsOptions& metrics,
                   const InitialState& initial, RunMetrics* results);

/// True when the plants can share a batch (exact-sign Coulomb friction).
bool BatchCompatible(const PlatformParams* plants, int count);

}  // namespace asmc
