#include "app/cleanup.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>

namespace asmc::app {
namespace {

constexpr int kSlots = 64;
constexpr std::size_t kPathBytes = 4096;

/// Slot states: 0 free, 1 being written, 2 holds a path.
std::array<std::atomic<int>, kSlots> g_state{};
std::array<std::array<char, kPathBytes>, kSlots> g_path{};
/// The same for folders, with the order they were registered in.
std::array<std::atomic<int>, kSlots> g_folder_state{};
std::array<std::array<char, kPathBytes>, kSlots> g_folder{};
std::array<std::atomic<long>, kSlots> g_folder_order{};
std::atomic<long> g_folder_next{0};

/// Claims a free slot of `state` and copies `path` into it; -1 when none is free.
int Claim(std::array<std::atomic<int>, kSlots>& state, std::array<std::array<char, kPathBytes>, kSlots>& paths,
          const std::string& path) {
  if (path.size() >= kPathBytes) return -1;  // not tracked: too long a path to hold
  for (int i = 0; i < kSlots; ++i) {
    int expected = 0;
    auto& st = state[static_cast<std::size_t>(i)];
    if (!st.compare_exchange_strong(expected, 1)) continue;
    std::memcpy(paths[static_cast<std::size_t>(i)].data(), path.c_str(), path.size() + 1);
    return i;
  }
  return -1;
}

/// Child processes to stop before the cleanup (0: a free slot).
constexpr int kChildSlots = 8;
std::array<std::atomic<int>, kChildSlots> g_child{};

/// Two buffers: the handler reads the one g_note points at while the other
/// is written.
constexpr std::size_t kNoteBytes = 1024;
std::array<std::array<char, kNoteBytes>, 2> g_notes{};
std::atomic<int> g_note{-1};

/// Nesting depth of DeferCleanupSignal, and the signal it held back.
std::atomic<int> g_defer{0};
std::atomic<int> g_deferred{0};

extern "C" void RemoveTemporariesAndDie(int sig) {
  if (g_defer.load() > 0) {
    g_deferred.store(sig);
    return;
  }
  const int note = g_note.load();
  if (note >= 0) {
    const char* head = sig == SIGINT ? "asmc: stopped by SIGINT " : "asmc: stopped by SIGTERM ";
    const char* text = g_notes[static_cast<std::size_t>(note)].data();
    ssize_t ignored = ::write(2, head, std::strlen(head));
    ignored = ::write(2, text, std::strlen(text));
    (void)ignored;
  }
  // A child that writes into an output folder is stopped first, and reaped,
  // so that nothing is written after the files are removed.
  for (auto& child : g_child)
    if (const int pid = child.load(); pid > 0) {
      ::kill(pid, SIGKILL);
      while (::waitpid(pid, nullptr, 0) < 0 && errno == EINTR) {
      }
    }
  for (int i = 0; i < kSlots; ++i)
    if (g_state[static_cast<std::size_t>(i)].load() == 2) ::unlink(g_path[static_cast<std::size_t>(i)].data());
  // Folders, the newest first (a folder inside another was made after it).
  for (;;) {
    int newest = -1;
    long order = -1;
    for (int i = 0; i < kSlots; ++i)
      if (g_folder_state[static_cast<std::size_t>(i)].load() == 2 &&
          g_folder_order[static_cast<std::size_t>(i)].load() > order) {
        newest = i;
        order = g_folder_order[static_cast<std::size_t>(i)].load();
      }
    if (newest < 0) break;
    ::rmdir(g_folder[static_cast<std::size_t>(newest)].data());
    g_folder_state[static_cast<std::size_t>(newest)].store(0);
  }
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

void SetSignalNote(const std::string& line) {
  if (line.empty()) {
    g_note.store(-1);
    return;
  }
  const int next = g_note.load() == 0 ? 1 : 0;
  auto& buf = g_notes[static_cast<std::size_t>(next)];
  const std::size_t n = std::min(line.size(), kNoteBytes - 2);
  std::memcpy(buf.data(), line.data(), n);
  buf[n] = '\n';
  buf[n + 1] = '\0';
  g_note.store(next);
}

DeferCleanupSignal::DeferCleanupSignal() { g_defer.fetch_add(1); }

DeferCleanupSignal::~DeferCleanupSignal() {
  if (g_defer.fetch_sub(1) == 1)
    if (const int sig = g_deferred.exchange(0)) RemoveTemporariesAndDie(sig);
}

ChildProcess::ChildProcess(int pid) {
  for (int i = 0; i < kChildSlots; ++i) {
    int expected = 0;
    if (g_child[static_cast<std::size_t>(i)].compare_exchange_strong(expected, pid)) {
      slot_ = i;
      return;
    }
  }
}

ChildProcess::~ChildProcess() {
  if (slot_ >= 0) g_child[static_cast<std::size_t>(slot_)].store(0);
}

TemporaryPath::TemporaryPath(const std::string& path) {
  slot_ = Claim(g_state, g_path, path);
  if (slot_ >= 0) g_state[static_cast<std::size_t>(slot_)].store(2);
}

TemporaryPath::~TemporaryPath() {
  if (slot_ >= 0) g_state[static_cast<std::size_t>(slot_)].store(0);
}

TemporaryFolder::TemporaryFolder(const std::string& path) {
  slot_ = Claim(g_folder_state, g_folder, path);
  if (slot_ < 0) return;
  g_folder_order[static_cast<std::size_t>(slot_)].store(g_folder_next.fetch_add(1));
  g_folder_state[static_cast<std::size_t>(slot_)].store(2);
}

TemporaryFolder::~TemporaryFolder() {
  if (slot_ >= 0) g_folder_state[static_cast<std::size_t>(slot_)].store(0);
}

}  // namespace asmc::app
