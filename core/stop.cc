#include "core/stop.h"

namespace asmc {
namespace {
std::atomic<const std::atomic<bool>*> g_watched{nullptr};
}  // namespace

void WatchStopFlag(const std::atomic<bool>* flag) { g_watched.store(flag); }

bool StopRequested() {
  const std::atomic<bool>* flag = g_watched.load(std::memory_order_relaxed);
  return flag != nullptr && flag->load(std::memory_order_relaxed);
}

}  // namespace asmc
