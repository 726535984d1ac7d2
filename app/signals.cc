#include "app/signals.h"

#include <csignal>

namespace asmc::app {
namespace {

std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};
struct sigaction g_old_int {}, g_old_term{};

extern "C" void OnStopSignal(int sig) {
  g_signal.store(sig);
  g_stop.store(true);
}

}  // namespace

StopOnSignal::StopOnSignal() {
  g_stop = false;
  g_signal = 0;
  struct sigaction sa {};
  sa.sa_handler = OnStopSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, &g_old_int);
  sigaction(SIGTERM, &sa, &g_old_term);
}

StopOnSignal::~StopOnSignal() {
  sigaction(SIGINT, &g_old_int, nullptr);
  sigaction(SIGTERM, &g_old_term, nullptr);
}

const std::atomic<bool>* StopOnSignal::flag() const { return &g_stop; }
int StopOnSignal::signal() const { return g_signal.load(); }
int LastStopSignal() { return g_signal.load(); }
int StopOnSignal::ExitStatus() const { return 128 + (signal() ? signal() : SIGINT); }
const char* StopOnSignal::SignalName() const { return signal() == SIGTERM ? "SIGTERM" : "SIGINT"; }

}  // namespace asmc::app
