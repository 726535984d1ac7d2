#include "core/reference_cache.h"

#include <bit>
#include <cstdint>
#include <map>
#include <mutex>
#include <tuple>

namespace asmc {
namespace {

bool SameBits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

/// The same trajectory: type, shape and waypoints (the file name aside).
bool SameTrajectory(const TrajectoryConfig& a, const TrajectoryConfig& b) {
  const PeriodicShape &p = a.shape, &q = b.shape;
  return a.type == b.type && SameBits(p.amplitude, q.amplitude) && SameBits(p.period, q.period) &&
         SameBits(p.center[0], q.center[0]) && SameBits(p.center[1], q.center[1]) &&
         SameBits(p.start_time, q.start_time) && a.t == b.t && a.x == b.x && a.y == b.y;
}

/// (trajectory, bits of Ts, steps).
using Key = std::tuple<std::size_t, std::uint64_t, long>;

/// Requests recorded at most: a validation of many members asks once for
/// each, and a request costs a map node.
constexpr std::size_t kMaxRequests = std::size_t{1} << 16;

struct Cache {
  std::mutex mutex;
  std::vector<TrajectoryConfig> trajectories;                     ///< the distinct ones asked for
  std::map<Key, std::shared_ptr<const SampledReference>> tables;  ///< null: asked for once
  std::size_t bytes = 0;                                          ///< held and being built
  std::uint64_t generation = 0;                                   ///< counts ClearReferenceCache
};

Cache& TheCache() {
  static Cache cache;
  return cache;
}

}  // namespace

std::shared_ptr<const SampledReference> CachedReference(const TrajectoryConfig& config,
                                                        const Trajectory& trajectory, double ts, long steps,
                                                        std::size_t budget) {
  if (steps < 1 || static_cast<std::size_t>(steps) > budget / sizeof(ReferencePoint)) return nullptr;
  const std::size_t need = static_cast<std::size_t>(steps) * sizeof(ReferencePoint);
  Cache& cache = TheCache();
  Key key;
  std::uint64_t generation;
  {
    std::lock_guard<std::mutex> lock(cache.mutex);
    std::size_t which = 0;
    while (which < cache.trajectories.size() && !SameTrajectory(cache.trajectories[which], config)) ++which;
    if (which == cache.trajectories.size()) {
      if (cache.tables.size() >= kMaxRequests) return nullptr;
      cache.trajectories.push_back(config);
    }
    key = {which, std::bit_cast<std::uint64_t>(ts), steps};
    const auto it = cache.tables.find(key);
    if (it == cache.tables.end()) {
      if (cache.tables.size() < kMaxRequests) cache.tables.emplace(key, nullptr);
      return nullptr;  // the first request: evaluated in the loop
    }
    if (it->second) return it->second;
    if (cache.bytes + need > budget) return nullptr;
    cache.bytes += need;  // reserved while the table is built outside the lock
    generation = cache.generation;
  }
  auto table = std::make_shared<SampledReference>(static_cast<std::size_t>(steps));
  // t = n Ts as the loops form it (core/batch_lanes.h, core/simulator.cc).
  for (long n = 0; n < steps; ++n)
    (*table)[static_cast<std::size_t>(n)] = trajectory.Eval(static_cast<double>(n) * ts);
  std::lock_guard<std::mutex> lock(cache.mutex);
  if (generation != cache.generation) return table;  // cleared meanwhile: used once, not kept
  auto& held = cache.tables[key];
  if (held) {  // another thread built it meanwhile
    cache.bytes -= need;
    return held;
  }
  held = std::move(table);
  return held;
}

ReferenceCacheSize ReferenceCacheHeld() {
  Cache& cache = TheCache();
  std::lock_guard<std::mutex> lock(cache.mutex);
  ReferenceCacheSize s;
  for (const auto& [key, table] : cache.tables)
    if (table) ++s.tables, s.bytes += table->size() * sizeof(ReferencePoint);
  return s;
}

void ClearReferenceCache() {
  Cache& cache = TheCache();
  std::lock_guard<std::mutex> lock(cache.mutex);
  cache.trajectories.clear();
  cache.tables.clear();
  cache.bytes = 0;
  ++cache.generation;
}

}  // namespace asmc
