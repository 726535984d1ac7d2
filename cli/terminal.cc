#include "cli/terminal.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "cluster/cluster.h"

namespace asmc::app {
namespace {

/// The progress line on stderr, the process's one.
struct Line {
  bool drawn = false;
  std::chrono::steady_clock::time_point last{};
  void Clear() {
    if (!drawn) return;
    std::fprintf(stderr, "\r\033[K");
    std::fflush(stderr);
    drawn = false;
  }
};
Line& TheLine() {
  static Line line;
  return line;
}

void Draw(const ProgressEvent& e) {
  Line& line = TheLine();
  if (e.finished) return line.Clear();
  const auto now = std::chrono::steady_clock::now();
  if (!e.force && line.drawn && now - line.last < std::chrono::milliseconds(100) && e.done < e.total) return;
  line.last = now;
  const double rate = e.elapsed > 0.0 ? static_cast<double>(e.fresh < 0 ? e.done : e.fresh) / e.elapsed : 0.0;
  std::string bar;
  char left[64] = "";
  if (e.total > 0) {
    const int width = 24;
    const long long filled = std::min<long long>(width, width * std::max(0LL, e.done) / e.total);
    bar = "[" + std::string(static_cast<std::size_t>(filled), '#') +
          std::string(static_cast<std::size_t>(width - filled), '.') + "] ";
    if (rate > 0.0) std::snprintf(left, sizeof left, "  %.0f s left", std::max(0LL, e.total - e.done) / rate);
  }
  std::fprintf(stderr, "\r%s: %s%lld%s %s  %.3g/s%s%s%s   ", e.label.c_str(), bar.c_str(), e.done,
               e.total > 0 ? ("/" + std::to_string(e.total)).c_str() : "", e.unit.c_str(), rate, left,
               e.extra.empty() ? "" : "  ", e.extra.c_str());
  std::fflush(stderr);
  line.drawn = true;
}

/// Seconds between progress lines when stderr is no terminal: 5, or
/// ASMC_PROGRESS_EVERY (a number in (0, 3600]; 0: none, for a transcript
/// that is the same on every run).
double PrintEvery() {
  const char* text = std::getenv("ASMC_PROGRESS_EVERY");
  if (text == nullptr) return 5.0;
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  return end != text && *end == '\0' && v >= 0.0 && v <= 3600.0 ? v : 5.0;
}

/// Progress into a log or a pipe: a whole line every few seconds, nothing
/// at the end (the job's summary line says it).
void Print(const ProgressEvent& e) {
  static const double every = PrintEvery();
  static std::chrono::steady_clock::time_point last = std::chrono::steady_clock::now();
  if (e.finished || every == 0.0) return;
  const auto now = std::chrono::steady_clock::now();
  if (std::chrono::duration<double>(now - last).count() < every) return;
  last = now;
  const double rate = e.elapsed > 0.0 ? static_cast<double>(e.fresh < 0 ? e.done : e.fresh) / e.elapsed : 0.0;
  std::string of = e.total > 0 ? " of " + std::to_string(e.total) : "";
  char tail[96] = "";
  if (e.total > 0 && rate > 0.0)
    std::snprintf(tail, sizeof tail, " (%.0f %%), %.3g/s, %.0f s left", 100.0 * static_cast<double>(e.done) / e.total,
                  rate, std::max(0LL, e.total - e.done) / rate);
  std::fprintf(stderr, "%s: %lld%s %s%s after %.0f s%s%s\n", e.label.c_str(), e.done, of.c_str(), e.unit.c_str(), tail,
               e.elapsed, e.extra.empty() ? "" : "; ", e.extra.c_str());
  std::fflush(stderr);
}

}  // namespace

Hooks TerminalHooks(bool quiet, const std::atomic<bool>* stop) {
  Hooks h;
  const bool terminal = ::isatty(2) != 0;
  if (!quiet) h.progress = terminal ? Draw : Print;
  h.best_lines = terminal;
  if (!quiet)
    h.line = [](const std::string& text) {
      TheLine().Clear();
      std::fprintf(stderr, "%s\n", text.c_str());
    };
  h.stop = stop;
  h.runner = cluster::Runner();
  return h;
}

}  // namespace asmc::app
