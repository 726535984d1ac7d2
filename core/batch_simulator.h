#pragma once
/// Lock-step simulation of ensemble members: 8 or 16 members (BatchLanes)
/// side by side in a structure of arrays, so that every step vectorises across
/// members. Each lane runs one member and takes the next one when it
/// finishes, so members of different control periods (and so of different
/// step counts) share the lanes without idling. The arithmetic is the one
/// closed-loop step of core/closed_loop.h that Simulate() runs, so each
/// member's metrics equal those of Simulate() on that member, bit for bit.

#include <atomic>
#include <cstdint>
#include <optional>
#include <vector>

#include "core/named.h"
#include "core/controller.h"
#include "core/metrics.h"
#include "core/platform.h"
#include "core/simulator.h"
#include "core/trajectory.h"

namespace asmc {

/// Members per lock-step batch: 8 in the baseline and AVX2 builds (two
/// vectors of 4 doubles to a value), 16 in the AVX-512 build (two vectors
/// of 8), so that each build has two independent chains of arithmetic in
/// flight (docs/simd.md). The AVX-512 build also runs 8 lanes, one vector
/// of 8 to a value, where they end sooner: at most 8 members, or runs of
/// different lengths.
inline constexpr int kBatchLanes = 8;
inline constexpr int kBatchLanesAvx512 = 16;

/// One member of a lock-step run.
struct BatchMember {
  const PlatformParams* plant = nullptr;
  std::uint64_t noise_seed = 1;
  double control_period = 0.0;  ///< Ts [s]; 0 = options.control_period
  const PlantEvents* events = nullptr;  ///< this member's events, or null: options.events
  /// The reference at n Ts for each of its steps (CachedReference), or
  /// null: the lanes then evaluate the trajectory.
  const std::vector<ReferencePoint>* reference = nullptr;
};

/// The instruction sets the lanes are compiled for (docs/simd.md). Every one
/// gives the same bits.
enum class BatchIsa { kBaseline = 0, kAvx2 = 1, kAvx512 = 2 };

/// Simulates `count` members (any number) through the lanes of the build
/// for `isa` (BatchLanes(isa)); results[i] belongs to members[i]. The
/// options, controller, nominal model, members' plants, control periods and
/// events must be valid (EvaluateEnsemble checks them once per call); only
/// the friction shape is checked here (BatchCompatible), an InternalError
/// when the plants differ. With `stop` set the lanes end early and it throws
/// Stopped.
void SimulateMembers(const BatchMember* members, int count, const ControllerConfig& controller,
                     const PlatformParams& nominal, const Trajectory& trajectory, const SimOptions& options,
                     const MetricsOptions& metrics, const InitialState& initial, RunMetrics* results,
                     BatchIsa isa, const std::atomic<bool>* stop = nullptr);

/// True when the plants can share lanes: one friction model with the same
/// constants (core/friction.h, SameFrictionShape).
bool BatchCompatible(const PlatformParams* const* plants, int count);

inline constexpr std::array<Named<BatchIsa>, 3> kBatchIsaNames = {
    {{"avx512", BatchIsa::kAvx512}, {"avx2", BatchIsa::kAvx2}, {"baseline", BatchIsa::kBaseline}}};
const char* ToString(BatchIsa isa);
/// True when this CPU runs code for `isa`: for kAvx512, AVX-512 F, DQ, VL
/// and BW, as every AVX-512 CPU since 2017 has.
bool CpuHas(BatchIsa isa);
/// Members side by side in the build for `isa`, at most.
inline int BatchLanes(BatchIsa isa) { return isa == BatchIsa::kAvx512 ? kBatchLanesAvx512 : kBatchLanes; }
/// The lanes the build for `isa` runs `count` runs of `steps` steps each
/// in: 8, or in the AVX-512 build 16 where 16 lanes end them sooner (at a
/// step cost of 1.7 times that of 8), which takes runs of equal length and
/// more than 8 of them.
int LanesFor(BatchIsa isa, const double* steps, int count);
/// The best this CPU has: what a RunContext without an isa runs.
BatchIsa BestBatchIsa();

}  // namespace asmc
