#include "cli/cleanup.h"

#include <unistd.h>

#include <array>
#include <atomic>
#include <csignal>
#include <cstring>

namespace asmc::app {
namespace {

constexpr int kSlots = 64;
constexpr std::size_t kPathBytes = 4096;

/// Slot states: 0 free, 1 being written, 2 holds a path.
std::array<std::atomic<int>, kSlots> g_state{};
std::array<std::array<char, kPathBytes>, kSlots> g_path{};

extern "C" void RemoveTemporariesAndDie(int sig) {
  for (int i = 0; i < kSlots; ++i)
    if (g_state[static_cast<std::size_t>(i)].load() == 2) ::unlink(g_path[static_cast<std::size_t>(i)].data());
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

}  // namespace

void InstallCleanupOnSignal() {
  struct sigaction sa {};
  sa.sa_handler = RemoveTemporariesAndDie;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

TemporaryPath::TemporaryPath(const std::string& path) {
  if (path.size() >= kPathBytes) return;  // not tracked: too long a path to hold
  for (int i = 0; i < kSlots; ++i) {
    int expected = 0;
    auto& state = g_state[static_cast<std::size_t>(i)];
    if (!state.compare_exchange_strong(expected, 1)) continue;
    std::memcpy(g_path[static_cast<std::size_t>(i)].data(), path.c_str(), path.size() + 1);
    state.store(2);
    slot_ = i;
    return;
  }
}

TemporaryPath::~TemporaryPath() {
  if (slot_ >= 0) g_state[static_cast<std::size_t>(slot_)].store(0);
}

}  // namespace asmc::app
